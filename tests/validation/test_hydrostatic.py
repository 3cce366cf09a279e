"""A tank of water at rest stays at rest with the hydrostatic pressure (Adami et al. 2012, section 5.1)."""
import math

import pytest
import torch

from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind


def bottom_pressure(state, depth: float) -> float:
    """p at the tank floor: least-squares line p(z) through the fluid below 0.75 H, evaluated at z = 0
    (the layers near the free surface carry the truncated-kernel error and are left out)."""
    fluid = state.is_kind(Kind.FLUID)
    z, p = state["x"][fluid, -1], state["p"][fluid]
    deep = z < 0.75 * depth
    a = torch.stack([torch.ones_like(z[deep]), z[deep]], 1)
    return torch.linalg.lstsq(a, p[deep].unsqueeze(1)).solution[0, 0].item()


@pytest.mark.parametrize("scheme", ["wcsph", "delta_sph"])
def test_tank_settles_to_hydrostatic_pressure(scheme):
    depth, g, rho0 = 1.0, 9.81, 1000.0
    scene = make_scene("hydrostatic_tank", dx=depth / 20, depth=depth)
    solver = Solver(scene, scheme=scheme)
    t_ref = math.sqrt(depth / g)
    # settle with damping for 3 t_ref (the lattice start is not in discrete equilibrium), then 5 t_ref free
    solver.run(t_end=8.0 * t_ref, damping_until=3.0 * t_ref)
    state = solver.state
    fluid = state.is_kind(Kind.FLUID)
    assert abs(bottom_pressure(state, depth) / (rho0 * g * depth) - 1.0) < 0.02
    assert state["v"][fluid].norm(dim=-1).max().item() < 0.01 * math.sqrt(g * depth)
    assert solver.totals()["mass"].item() == solver.initial_totals["mass"].item()
