"""Splashes: a fluid particle that has left the bulk holds no tension."""
from __future__ import annotations

import torch

from ..operators import PairCache
from ..state import State
from .base import RateTerm

# a splash: fewer fluid neighbours than this within the kernel support (a particle inside the fluid has
# 28 in 2-D and about 110 in 3-D at h = 1.5 dx; one on a flat free surface about half as many)
SPLASH_NEIGHBOURS = 3


class SplashTensionRelease(RateTerm):
    """drho_i/dt += (c0 / h) max(rho0 - rho_i, 0) for a splash particle (fewer than SPLASH_NEIGHBOURS
    fluid neighbours in its support): a droplet that has left the bulk relaxes to the ambient pressure
    (p = 0 at rho0) within the time sound takes to cross it, h / c0 (about four time steps at the acoustic CFL number 0.25).

    Why: the continuity equation gives a particle with no fluid neighbours no way to change its density
    but its approach to walls, so a particle torn off the bulk keeps the tension it had at that moment.
    Measured on the wall-pressure dam break at H/dx = 50 (delta_sph, frames of 0.8-1.76 s): the splash
    particles with fewer than 3 fluid neighbours went as low as 880 kg/m^3 at t = 1.2 s and 684 kg/m^3
    at 1.6 s (p = -261 kPa, near the Tait equation's limit -rho0 c0^2 / 7 = -280 kPa); the Adami wall
    extrapolates that pressure, so every wall such a particle comes near pulls it (p_i + p_w < 0); the
    run-up's tip climbed the far wall glued to it, went into the roof at t = 1.24 s and left the tank
    through it at t = 1.78 s. With the release the run finishes (README, "Stability at the defaults").
    Only tension is
    released: a compressed splash keeps its density, so the walls and the fluid still push it away.
    The rate changes no mass (m is fixed) and acts on no particle with fluid around it.
    """

    name = "splash_tension_release"
    reads = ("rho",)
    writes = ("drho",)

    def __init__(self, rho0: float, c0: float, h: float, support: float):
        self.rho0, self.rate, self.support = float(rho0), float(c0) / float(h), float(support)

    def __call__(self, state: State, pc: PairCache):
        fluid_i, fluid_j = pc.gather_destinations(self.relation)
        # the pair list is a Verlet list (radius + skin): count only neighbours within the support
        both = (fluid_i & fluid_j & (pc.pairs.r < self.support)).to(torch.int32)
        count = torch.zeros(state.n, dtype=torch.int32, device=both.device)
        count = count.index_add(0, pc.pairs.i, both).index_add(0, pc.pairs.j, both)
        splash = state.destinations(self.relation) & (count < SPLASH_NEIGHBOURS)
        rho = state["rho"]
        return {"drho": torch.where(splash, self.rate * (self.rho0 - rho).clamp_min(0.0), torch.zeros_like(rho))}
