"""Small scenes for tests, and where the reference data lie."""
from pathlib import Path

import torch

from torchsph.bodies import Body
from torchsph.materials import Fluid
from torchsph.scenes.base import Scene
from torchsph.scenes.geometry import lattice
from torchsph.state import Kind

# published reference data: the validation tests read the team's shared folder beside the repository
# when it is there (what every developer and CI hold), else the copy shipped in the package
# (torchsph/data, used by the plots of a run); tests/unit/test_reference_data.py checks the two agree
SHARED_REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference"
PACKAGE_REFERENCE = Path(__file__).resolve().parents[1] / "torchsph" / "data"


def periodic_box(n: int = 8, dim: int = 2, jitter: float = 0.1, speed: float = 0.5, effects=(),
                 seed: int = 0, dtype=torch.float64) -> Scene:
    """An n^d block of fluid filling a periodic unit box, jittered, with random velocities."""
    gen = torch.Generator().manual_seed(seed)
    dx = 1.0 / n
    x = lattice([0.0] * dim, [1.0] * dim, dx, dtype)
    x = x + jitter * dx * (torch.rand(x.shape, generator=gen, dtype=dtype) - 0.5)
    v = speed * (torch.rand(x.shape, generator=gen, dtype=dtype) - 0.5)
    rho = 1000.0 * (1.0 + 0.01 * (torch.rand(x.shape[0], generator=gen, dtype=dtype) - 0.5))
    return Scene(name="periodic_box", dx=dx, fields={"x": x, "v": v, "rho": rho, "m": torch.full_like(rho, 1000.0 * dx ** dim)},
                 body=torch.zeros(x.shape[0], dtype=torch.long), bodies=(Body("fluid", "fluid", Fluid(1000.0, c0=10.0, nu=1e-3)),),
                 box_lo=[0.0] * dim, box_hi=[1.0] * dim, periodic=[True] * dim, effects=tuple(effects),
                 physics={"g": [0.0] * dim})


def row_profile(state, dx: float) -> tuple[torch.Tensor, torch.Tensor]:
    """(y, v_x) averaged over the rows of fluid particles (rows of height dx from y = 0): the channel
    velocity profile of a Poiseuille or Couette run."""
    fluid = state.is_kind(Kind.FLUID)
    y, vx = state["x"][fluid, 1], state["v"][fluid, 0]
    rows = torch.round(y / dx - 0.5).long()
    count = torch.bincount(rows).to(y.dtype)
    return (torch.zeros_like(count).index_add_(0, rows, y) / count,
            torch.zeros_like(count).index_add_(0, rows, vx) / count)
