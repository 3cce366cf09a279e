"""torch.autograd.gradcheck of the kernels (float64)."""

import itertools

import pytest
import torch

from torchsph.kernels import KERNELS, get_kernel

CASES = list(itertools.product(KERNELS, (1, 2, 3)))
H = 1.1
KNOTS = {"wendland": (), "cubic": (1.0,), "gaussian": (1.0, 2.0), "quintic": (1.0, 2.0)}


def _r(name, support_factor, n=40):
    """Distances in (0, support) at least 0.02 h from the knots, the support and zero."""
    q = torch.linspace(0.02, support_factor - 0.02, n, dtype=torch.float64)
    for k in KNOTS[name]:
        q = q[(q - k).abs() > 0.02]
    return (q * H).requires_grad_(True)


@pytest.mark.parametrize("name,dim", CASES)
def test_gradcheck_w_and_dw_dr(name, dim):
    kern = get_kernel(name, dim)
    r = _r(name, kern.support_factor)
    assert torch.autograd.gradcheck(lambda x: kern.w(x, H), (r,))
    assert torch.autograd.gradcheck(lambda x: kern.dw_dr(x, H), (r,))
    assert torch.autograd.gradgradcheck(lambda x: kern.w(x, H), (r,))


@pytest.mark.parametrize("name,dim", CASES)
def test_gradcheck_grad_w(name, dim):
    kern = get_kernel(name, dim)
    r = _r(name, kern.support_factor, n=12).detach()
    gen = torch.Generator().manual_seed(1)
    u = torch.randn(r.numel(), dim, generator=gen, dtype=torch.float64)
    rij = (u / torch.linalg.vector_norm(u, dim=-1, keepdim=True) * r[:, None]).requires_grad_(True)

    def fn(x):
        return kern.grad_w(x, torch.linalg.vector_norm(x, dim=-1), H)

    assert torch.autograd.gradcheck(fn, (rij,))
    assert torch.autograd.gradgradcheck(fn, (rij,))
