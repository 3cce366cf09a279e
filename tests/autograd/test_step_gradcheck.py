"""One whole fluid step is differentiable: gradcheck w.r.t. positions, velocities and viscosity."""
import pytest
import torch

from helpers import periodic_box
from torchsph.operators import PairCache, divergence_difference, gradient_difference, laplacian_morris, scatter
from torchsph.kernels import get_kernel
from torchsph.neighbours import Box, find_pairs
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind, State


def _one_step(scene, scheme, dt):
    def step(x, v, nu):
        scene.fields["x"], scene.fields["v"] = x, v
        solver = Solver(scene, scheme=scheme, physics={"nu": nu}, skin=0.3)
        out = solver.advance(solver.state, dt)
        return out["x"], out["v"], out["rho"] / 1000.0  # O(1) outputs keep finite differences accurate
    return step


@pytest.mark.parametrize("scheme", ["wcsph", "delta_sph"])
def test_gradcheck_one_periodic_step(scheme):
    scene = periodic_box(n=8, dim=2, jitter=0.2, speed=0.5, effects=("viscosity",))
    x = scene.fields["x"].clone().requires_grad_(True)
    v = scene.fields["v"].clone().requires_grad_(True)
    nu = torch.tensor(1e-3, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(_one_step(scene, scheme, 1e-3), (x, v, nu), eps=1e-7, atol=1e-6, rtol=1e-5)


def test_gradcheck_one_step_with_walls_and_gravity():
    scene = make_scene("hydrostatic_tank", dx=0.25, depth=0.5, width=0.75)
    scene.effects = scene.effects + ("viscosity",)
    n_fluid = int((scene.kind == Kind.FLUID).sum())
    assert 5 <= n_fluid <= 20
    gen = torch.Generator().manual_seed(1)
    scene.fields["v"] = 0.1 * torch.randn(scene.fields["v"].shape, generator=gen, dtype=torch.float64) \
        * (scene.kind == Kind.FLUID).unsqueeze(-1)
    x = scene.fields["x"].clone().requires_grad_(True)
    v = scene.fields["v"].clone().requires_grad_(True)
    nu = torch.tensor(1e-2, dtype=torch.float64, requires_grad=True)
    scene.physics = dict(scene.physics, slip="no_slip")
    assert torch.autograd.gradcheck(_one_step(scene, "delta_sph", 1e-4), (x, v, nu), eps=1e-7, atol=1e-5, rtol=1e-4)


def test_gradcheck_pair_sums():
    x0 = torch.rand(30, 2, dtype=torch.float64)
    kern = get_kernel("wendland", 2)
    box = Box.from_bounds([0, 0], [1, 1], dtype=x0.dtype)
    pairs0 = find_pairs(x0, 0.4, box)

    def sums(x, f):
        rij = x[pairs0.i] - x[pairs0.j]
        pairs = type(pairs0)(pairs0.i, pairs0.j, rij, rij.norm(dim=-1), pairs0.n)
        cache = PairCache(pairs, State({"x": x}, torch.zeros(30, dtype=torch.long)), kern, 0.2)
        vol = torch.full((30,), 0.01, dtype=x.dtype)
        return (gradient_difference(f, vol, cache), divergence_difference(x * f.unsqueeze(-1), vol, cache),
                laplacian_morris(f, vol, cache), scatter(30, pairs, cache["W"] * f[pairs.j], cache["W"] * f[pairs.i]))

    x = x0.clone().requires_grad_(True)
    f = torch.rand(30, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(sums, (x, f))
