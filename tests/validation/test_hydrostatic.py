"""A tank of water at rest stays at rest with the hydrostatic pressure (Adami et al. 2012, section 5.1)."""
import math

import pytest
import torch

from torchsph.hooks import SettlingDamping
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
    """The water starts at the uniform density rho0 (zero pressure everywhere, not the hydrostatic
    answer the scene would give it): it falls into its hydrostatic state under gravity, damped for
    3 sqrt(H/g), then 5 sqrt(H/g) free. Measured: the bottom pressure 1.19 % (wcsph) and 1.03 %
    (delta_sph) below rho g H, the largest speed 0.42 % and 0.44 % of sqrt(gH); asserted: 1.8 % and
    0.66 % (1.5x the larger)."""
    depth, g, rho0 = 1.0, 9.81, 1000.0
    scene = make_scene("hydrostatic_tank", dx=depth / 20, depth=depth)
    fluid = scene.kind == Kind.FLUID
    scene.fields["rho"] = torch.where(fluid, rho0, scene.fields["rho"])
    solver = Solver(scene, scheme=scheme)
    assert solver.state["p"][solver.state.is_kind(Kind.FLUID)].abs().max() < 1e-9 * rho0 * g * depth
    t_ref = math.sqrt(depth / g)
    solver.run(t_end=8.0 * t_ref, hooks=[SettlingDamping.of(solver, 3.0 * t_ref)])
    state = solver.state
    fluid = state.is_kind(Kind.FLUID)
    assert abs(bottom_pressure(state, depth) / (rho0 * g * depth) - 1.0) < 0.018
    assert state["v"][fluid].norm(dim=-1).max().item() < 0.0066 * math.sqrt(g * depth)
