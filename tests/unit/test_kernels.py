"""Unit tests for torchsph.kernels (float64)."""

import itertools
import math

import numpy as np
import pytest
import torch

from torchsph.kernels import KERNELS, get_kernel

DIMS = (1, 2, 3)
CASES = list(itertools.product(KERNELS, DIMS))
H = 1.3  # a non-unit smoothing length exercises the h-scaling
KNOTS = {"wendland": (), "cubic": (1.0,), "gaussian": (1.0, 2.0), "quintic": (1.0, 2.0)}  # in units of h


def _surface(r, dim):
    return {1: 2.0 * np.ones_like(r), 2: 2 * np.pi * r, 3: 4 * np.pi * r**2}[dim]


def _radial_integral(kern, h, n=24):
    """int_0^support W(r) S_d(r) dr by Gauss-Legendre on pieces split at the kernel knots.

    Polynomial pieces (degree <= 7) are integrated exactly; the Gaussian is smooth on
    [0, 3h] and 24 nodes on each unit piece give machine precision.
    """
    x, wt = np.polynomial.legendre.leggauss(n)
    edges = [0.0, *KNOTS[kern.name], kern.support_factor]
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        a, b = a * h, b * h
        r = 0.5 * (b - a) * x + 0.5 * (b + a)
        wr = kern.w(torch.as_tensor(r, dtype=torch.float64), h).numpy()
        total += 0.5 * (b - a) * np.sum(wt * wr * _surface(r, kern.dim))
    return total


def _interior_r(kern, h, n=400):
    """Distances in (0, support), kept 1e-3 h away from the knots."""
    r = torch.linspace(0, kern.support_factor * h, n + 2, dtype=torch.float64)[1:-1]
    for k in KNOTS[kern.name]:
        r = r[(r - k * h).abs() > 1e-3 * h]
    return r


def test_quadrature_is_exact_enough():
    # sanity check of the quadrature itself on a known integral: int_0^3 4 pi r^2 e^{-r^2} dr
    x, wt = np.polynomial.legendre.leggauss(24)
    total = sum(0.5 * np.sum(wt * 4 * np.pi * r**2 * np.exp(-(r**2)))
                for r in (0.5 * x + a + 0.5 for a in (0.0, 1.0, 2.0)))
    exact = np.pi**1.5 * (math.erf(3.0) - 6 / math.sqrt(math.pi) * math.exp(-9.0))
    assert abs(total - exact) < 1e-13


@pytest.mark.parametrize("name,dim", CASES)
def test_normalisation(name, dim):
    kern = get_kernel(name, dim)
    assert abs(_radial_integral(kern, H) - 1.0) < 1e-6
    assert abs(_radial_integral(kern, 1.0) - 1.0) < 1e-12  # constants are exact (closed form)


@pytest.mark.parametrize("name,dim", CASES)
def test_dw_dr_matches_autograd(name, dim):
    kern = get_kernel(name, dim)
    r = _interior_r(kern, H).requires_grad_(True)
    (auto,) = torch.autograd.grad(kern.w(r, H).sum(), r)
    torch.testing.assert_close(kern.dw_dr(r, H), auto, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name,dim", CASES)
def test_zero_at_and_beyond_support(name, dim):
    kern = get_kernel(name, dim)
    s = kern.support(H)
    assert s == pytest.approx(kern.support_factor * H)
    r = torch.tensor([s, s * (1 + 1e-12), 1.5 * s, 10 * s, 1e6], dtype=torch.float64)
    assert torch.all(kern.w(r, H) == 0)
    assert torch.all(kern.dw_dr(r, H) == 0)


@pytest.mark.parametrize("name,dim", CASES)
def test_positive_and_monotone(name, dim):
    kern = get_kernel(name, dim)
    r = torch.linspace(0, kern.support(H), 3001, dtype=torch.float64)[:-1]
    w = kern.w(r, H)
    assert torch.all(w > 0)
    assert torch.all(torch.diff(w) <= 0)
    assert torch.all(kern.dw_dr(r, H) <= 0)
    assert kern.dw_dr(torch.zeros(1, dtype=torch.float64), H).item() == 0.0


@pytest.mark.parametrize("name,dim", CASES)
def test_grad_w(name, dim):
    kern = get_kernel(name, dim)
    gen = torch.Generator().manual_seed(0)
    rij = torch.randn(50, dim, generator=gen, dtype=torch.float64) * H
    rij[:3] = 0.0  # coincident pairs
    rij.requires_grad_(True)
    r = torch.linalg.vector_norm(rij, dim=-1)
    g = kern.grad_w(rij, r, H)
    assert g.shape == (50, dim)
    assert torch.all(g[:3] == 0)
    rd = r.detach()[3:]
    expected = (kern.dw_dr(rd, H) / rd).unsqueeze(-1) * rij.detach()[3:]
    torch.testing.assert_close(g[3:].detach(), expected, rtol=1e-12, atol=1e-14)
    g.pow(2).sum().backward()
    assert torch.isfinite(rij.grad).all()
    # r passed as an independent leaf: gradient w.r.t. r at r = 0 is finite too
    r0 = torch.zeros(4, dtype=torch.float64, requires_grad=True)
    g0 = kern.grad_w(torch.zeros(4, dim, dtype=torch.float64), r0, H)
    (gr,) = torch.autograd.grad(g0.sum() + kern.w(r0, H).sum(), r0)
    assert torch.all(g0 == 0) and torch.isfinite(gr).all()


@pytest.mark.parametrize("name", KERNELS)
def test_tensor_h_and_float32(name):
    kern = get_kernel(name, 3)
    r64 = torch.linspace(0, 1.2 * kern.support(H), 101, dtype=torch.float64)
    ref = kern.w(r64, H)
    h_t = torch.tensor(H, dtype=torch.float64, requires_grad=True)
    out = kern.w(r64, h_t)
    torch.testing.assert_close(out, ref)
    out.sum().backward()  # gradient w.r.t. h must not break
    assert torch.isfinite(h_t.grad)
    r32 = r64.float()
    w32 = kern.w(r32, H)
    assert w32.dtype == torch.float32 and kern.dw_dr(r32, H).dtype == torch.float32
    torch.testing.assert_close(w32.double(), ref, rtol=1e-5, atol=1e-6)


def test_bad_name_or_dim_raises():
    with pytest.raises(ValueError, match="wendland"):
        get_kernel("nope", 2)
    with pytest.raises(ValueError, match="1, 2 or 3"):
        get_kernel("cubic", 4)
    assert set(KERNELS) == {"wendland", "cubic", "gaussian", "quintic"}
