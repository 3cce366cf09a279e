"""delta-SPH pieces: the renormalised density gradient is exact for linear fields, and the
density diffusion vanishes for them (Antuono et al. 2010), also next to walls and on disorder."""
import torch

from torchsph.kernels import get_kernel
from torchsph.neighbours import Box, find_pairs
from torchsph.operators import PairCache, scatter
from torchsph.scenes.geometry import lattice
from torchsph.state import Kind, State
from torchsph.terms import DensityDiffusion, RenormalisedDensityGradient


def _linear_density(dim, jitter=0.25, seed=0):
    gen = torch.Generator().manual_seed(seed)
    dx = 0.1
    x = lattice([0.0] * dim, [1.0] * dim, dx)
    x = x + jitter * dx * (torch.rand(x.shape, generator=gen, dtype=x.dtype) - 0.5)
    slope = torch.tensor([3.0, -2.0, 1.5][:dim], dtype=x.dtype)
    rho = 1000.0 + x @ slope
    # the outermost layer plays the wall (fields continue linearly into it, as the wall model makes them)
    kind = torch.where(((x < 0.1) | (x > 0.9)).any(-1), int(Kind.WALL), int(Kind.FLUID))
    state = State({"x": x, "rho": rho, "m": torch.full_like(rho, 1000.0 * dx ** dim)}, kind)
    kern = get_kernel("wendland", dim)
    h = 1.5 * dx
    pairs = find_pairs(x, kern.support(h), Box.from_bounds([0.0] * dim, [1.0] * dim, dtype=x.dtype))
    return state, PairCache(pairs, state, kern, h), slope


def test_renormalised_gradient_is_exact_for_linear_density_on_disorder():
    for dim in (2, 3):
        state, cache, slope = _linear_density(dim)
        grad = RenormalisedDensityGradient()(state, cache)["grad_rho"]
        fluid = state.is_kind(Kind.FLUID)
        torch.testing.assert_close(grad[fluid], slope.expand(int(fluid.sum()), dim), rtol=0, atol=1e-10)
        assert (grad[~fluid] == 0).all()


def test_density_diffusion_vanishes_for_linear_density():
    state, cache, _ = _linear_density(2)
    state = state.replace(fields=RenormalisedDensityGradient()(state, cache))
    cache.refresh(state, ["grad_rho"])
    rate = DensityDiffusion(delta=0.1, c0=20.0, h=0.15)(state, cache)["drho"]
    drho = scatter(state.n, cache.pairs, rate.to_i, rate.to_j)
    assert drho[state.is_kind(Kind.FLUID)].abs().max() < 1e-9
    # while a density bump diffuses: the peak loses density
    bump = state["rho"] + 5.0 * torch.exp(-((state["x"] - 0.5) ** 2).sum(-1) / 0.01)
    state = state.replace(fields={"rho": bump})
    cache.refresh(state, ["rho"])
    state = state.replace(fields=RenormalisedDensityGradient()(state, cache))
    cache.refresh(state, ["grad_rho"])
    rate = DensityDiffusion(delta=0.1, c0=20.0, h=0.15)(state, cache)["drho"]
    drho = scatter(state.n, cache.pairs, rate.to_i, rate.to_j)
    centre = ((state["x"] - 0.5) ** 2).sum(-1).argmin()
    assert drho[centre] < 0
