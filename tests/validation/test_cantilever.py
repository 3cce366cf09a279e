"""A cantilever under a static tip load (scene cantilever: the oscillating plate's L = 0.2 m, H = 0.02 m
plate, E = 2 MPa, nu = 0.3975, plane strain, clamped by four columns, P = 1 N/m on its tip column), relaxed
to rest by critical damping of its first mode over two of its periods: the tip's deflection against
Euler-Bernoulli's P a^3 / (3 E' I). Total-Lagrangian SPH as `torchsph scene=cantilever scheme=solid_plain`
runs it (Wendland at the default h = 1.5 dx, the corrected reference gradient, the hourglass control),
float64."""
import pytest

from torchsph.scenes import make_scene
from torchsph.scenes.solids import StaticTip
from torchsph.solver import Solver

pytestmark = pytest.mark.slow  # about a minute on one core


def _deflection_ratio(dx: float, formulation: str = "tl", **physics) -> tuple[float, float]:
    scene = make_scene("cantilever", dx=dx, formulation=formulation)
    solver = Solver(scene, scheme="solid_plain", kernel="wendland", physics={"operator": "kgc", **physics})
    tip = StaticTip(scene)
    solver.run(scene.t_end, hooks=[tip])
    out = tip.summary()
    return out["deflection_over_euler_bernoulli"], out["deflection_over_timoshenko"]


def test_the_tip_deflection_against_euler_bernoulli():
    """H/dx = 5: measured 1.0405 of Euler-Bernoulli (1.0300 of Timoshenko, whose shear adds 1.0 %); at
    H/dx = 10 1.0264 (1.0162), within 3 % (about 4 minutes: scripts/solid_study.py --cantilever 10). The
    updated-Lagrangian plate at h = dx and H/dx = 5 is 1.141 (scripts/solid_study.py; 1.0170 at H/dx = 10, where it converges faster): its period there is 8 % long
    as well."""
    euler_bernoulli, timoshenko = _deflection_ratio(0.004)
    assert abs(euler_bernoulli - 1.0405) < 0.5 * 0.0405, euler_bernoulli
    assert abs(timoshenko - 1.0300) < 0.5 * 0.0300, timoshenko
