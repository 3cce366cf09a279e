"""Equations of state p(rho) and their inverses rho(p)."""
from __future__ import annotations

from dataclasses import dataclass

from torch import Tensor


@dataclass(frozen=True)
class Tait:
    """Tait equation p = B [(rho/rho0)^gamma - 1], B = rho0 c0^2 / gamma (review eq. 14; Monaghan 1994)."""

    rho0: float
    c0: float
    gamma: float = 7.0
    background: float = 0.0  # added to p (a background pressure keeps p > 0 in confined flows)

    @property
    def b(self) -> float:
        return self.rho0 * self.c0 ** 2 / self.gamma

    def pressure(self, rho: Tensor) -> Tensor:
        return self.b * ((rho / self.rho0) ** self.gamma - 1.0) + self.background

    def density(self, p: Tensor) -> Tensor:
        # the inverse of pressure(); clamped so a strong suction cannot give a negative base
        return self.rho0 * ((p - self.background) / self.b + 1.0).clamp_min(1e-6) ** (1.0 / self.gamma)


@dataclass(frozen=True)
class Linear:
    """Linear (stiffened) equation p = c0^2 (rho - rho0) + background, the gamma -> 1 limit of Tait."""

    rho0: float
    c0: float
    background: float = 0.0

    def pressure(self, rho: Tensor) -> Tensor:
        return self.c0 ** 2 * (rho - self.rho0) + self.background

    def density(self, p: Tensor) -> Tensor:
        return self.rho0 + (p - self.background) / self.c0 ** 2


EQUATIONS_OF_STATE = {"tait": Tait, "linear": Linear}
