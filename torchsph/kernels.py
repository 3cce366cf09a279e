"""SPH smoothing kernels W(r, h) and their derivatives.

Follows Xu et al. 2023 (review, eqs. 4-7 and Table 1) and the standard references
cited per constant below. Every kernel is written as

    W(r, h) = sigma_d / h**d * f(q),        q = r / h,
    dW/dr   = sigma_d / h**(d+1) * f'(q),

with f(q) = 0 for q >= support_factor. Shapes: ``r`` is any tensor of distances
(typically (P,) for P pairs), ``w`` and ``dw_dr`` return a tensor of the same shape;
``grad_w`` takes separation vectors ``rij`` (P, d) and their norms ``r`` (P,) and
returns (P, d). ``h`` is a Python float or a 0-d tensor. Only torch ops are used, so
everything runs on CPU/GPU, in float32/float64, and is differentiable by autograd.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

__all__ = ["Kernel", "WendlandC2", "CubicSpline", "Gaussian", "QuinticSpline", "get_kernel", "KERNELS"]


def _pos(x: Tensor) -> Tensor:
    """Truncated power base (x)_+ = max(x, 0)."""
    return torch.clamp(x, min=0.0)


class Kernel:
    """Base class: subclasses set ``name``, ``support_factor``, ``sigma`` (per dim) and f, df."""

    name: str = ""
    support_factor: float = 2.0
    sigma: dict[int, float] = {}  # normalisation constant (coefficient of h**-d) per dimension

    def __init__(self, dim: int):
        if dim not in (1, 2, 3):
            raise ValueError(f"kernel dim must be 1, 2 or 3, got {dim!r}")
        self.dim = dim

    def __repr__(self) -> str:
        return f"{type(self).__name__}(dim={self.dim})"

    def f(self, q: Tensor) -> Tensor:  # dimensionless shape function, valid for q < support_factor
        raise NotImplementedError

    def df(self, q: Tensor) -> Tensor:  # d f / d q, valid for q < support_factor
        raise NotImplementedError

    def support(self, h: float) -> float:
        """Support radius: W = 0 for r >= support(h)."""
        return self.support_factor * h

    def w(self, r: Tensor, h) -> Tensor:
        """W(r, h), elementwise; exactly zero for r >= support."""
        q = r / h
        val = torch.where(q < self.support_factor, self.f(q), torch.zeros_like(q))
        return self.sigma[self.dim] / h**self.dim * val

    def dw_dr(self, r: Tensor, h) -> Tensor:
        """dW/dr, elementwise; zero at r = 0 and for r >= support."""
        q = r / h
        val = torch.where(q < self.support_factor, self.df(q), torch.zeros_like(q))
        return self.sigma[self.dim] / h ** (self.dim + 1) * val

    def grad_w(self, rij: Tensor, r: Tensor, h) -> Tensor:
        """grad_i W = dW/dr * rij / r, shape (P, d); zero (with finite gradients) at r = 0."""
        nonzero = r > 0
        safe_r = torch.where(nonzero, r, torch.ones_like(r))
        factor = torch.where(nonzero, self.dw_dr(r, h) / safe_r, torch.zeros_like(r))
        return factor.unsqueeze(-1) * rij


class WendlandC2(Kernel):
    """Wendland C2 (Wendland 1995; Dehnen & Aly 2012), support 2h."""

    name = "wendland"
    support_factor = 2.0
    sigma = {
        1: 5.0 / 8.0,  # 1/int_{-2}^{2} (1-q/2)^3 (1.5q+1) dq = 1/1.6 (1-D Wendland psi_{1,1})
        2: 7.0 / (4.0 * math.pi),  # 1/(2pi int_0^2 q (1-q/2)^4 (2q+1) dq) = 1/(4pi/7) (Dehnen & Aly 2012)
        3: 21.0 / (16.0 * math.pi),  # 1/(4pi int_0^2 q^2 (1-q/2)^4 (2q+1) dq) = 1/(16pi/21) (Dehnen & Aly 2012)
    }

    def f(self, q):
        if self.dim == 1:
            return _pos(1 - q / 2) ** 3 * (1.5 * q + 1)
        return _pos(1 - q / 2) ** 4 * (2 * q + 1)

    def df(self, q):
        if self.dim == 1:
            return -3 * q * _pos(1 - q / 2) ** 2
        return -5 * q * _pos(1 - q / 2) ** 3


class CubicSpline(Kernel):
    """Cubic B-spline M4 (Monaghan & Lattanzio 1985), support 2h.

    f(q) = 1/4 (2-q)_+^3 - (1-q)_+^3  (= 1 - 1.5 q^2 + 0.75 q^3 for q < 1).
    """

    name = "cubic"
    support_factor = 2.0
    sigma = {
        1: 2.0 / 3.0,  # 1/(2 int_0^2 f dq) = 1/(2*3/4)  (Monaghan 1992)
        2: 10.0 / (7.0 * math.pi),  # 1/(2pi int_0^2 q f dq) = 1/(2pi*7/20)  (Monaghan 1992)
        3: 1.0 / math.pi,  # 1/(4pi int_0^2 q^2 f dq) = 1/(4pi*1/4)  (Monaghan 1992)
    }

    def f(self, q):
        return 0.25 * _pos(2 - q) ** 3 - _pos(1 - q) ** 3

    def df(self, q):
        return -0.75 * _pos(2 - q) ** 2 + 3 * _pos(1 - q) ** 2


class Gaussian(Kernel):
    """Gaussian exp(-q^2), truncated at 3h and renormalised to integrate to exactly 1."""

    name = "gaussian"
    support_factor = 3.0
    sigma = {
        # 1/pi^(d/2) divided by the mass of the untruncated Gaussian inside q < 3:
        1: 1.0 / (math.sqrt(math.pi) * math.erf(3.0)),  # int_{-3}^{3} e^{-q^2} dq / sqrt(pi) = erf(3)
        2: 1.0 / (math.pi * (1.0 - math.exp(-9.0))),  # 2 int_0^3 q e^{-q^2} dq = 1 - e^{-9}
        3: 1.0 / (math.pi**1.5 * (math.erf(3.0) - 6.0 / math.sqrt(math.pi) * math.exp(-9.0))),
        # 3-D: (4/sqrt(pi)) int_0^3 q^2 e^{-q^2} dq = erf(3) - (6/sqrt(pi)) e^{-9}
    }

    def f(self, q):
        return torch.exp(-q * q)

    def df(self, q):
        return -2 * q * torch.exp(-q * q)


class QuinticSpline(Kernel):
    """Quintic spline M6 (Morris, Fox & Zhu 1997), support 3h.

    f(q) = (3-q)_+^5 - 6 (2-q)_+^5 + 15 (1-q)_+^5.
    """

    name = "quintic"
    support_factor = 3.0
    sigma = {
        1: 1.0 / 120.0,  # 1/(2 int_0^3 f dq) = 1/(2*60)  (Morris et al. 1997)
        2: 7.0 / (478.0 * math.pi),  # 1/(2pi int_0^3 q f dq) = 1/(2pi*239/7)  (Morris et al. 1997)
        3: 1.0 / (120.0 * math.pi),  # 1/(4pi int_0^3 q^2 f dq) = 1/(4pi*30); NB the often-quoted 3/(359pi) is not exact
    }

    def f(self, q):
        return _pos(3 - q) ** 5 - 6 * _pos(2 - q) ** 5 + 15 * _pos(1 - q) ** 5

    def df(self, q):
        return -5 * (_pos(3 - q) ** 4 - 6 * _pos(2 - q) ** 4 + 15 * _pos(1 - q) ** 4)


_REGISTRY: dict[str, type[Kernel]] = {k.name: k for k in (WendlandC2, CubicSpline, Gaussian, QuinticSpline)}
KERNELS: tuple[str, ...] = tuple(_REGISTRY)


def get_kernel(name: str, dim: int) -> Kernel:
    """Kernel instance by name ("wendland", "cubic", "gaussian", "quintic") and dim (1, 2, 3)."""
    if name not in _REGISTRY:
        raise ValueError(f"unknown kernel {name!r}; allowed names: {', '.join(KERNELS)}")
    if dim not in (1, 2, 3):
        raise ValueError(f"kernel dim must be 1, 2 or 3, got {dim!r}")
    return _REGISTRY[name](dim)
