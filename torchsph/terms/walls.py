"""Fixed dummy-particle walls (Adami, Hu & Adams 2012, JCP 231)."""
from __future__ import annotations

from typing import Sequence

import torch

from ..bodies import Relation
from ..operators import PairCache, dot, sum_to_i
from ..state import State
from .base import SetTerm

# the wall particles and their fluid neighbours (SPHinXsys's contact relation): wall i <- fluid j
WALL_FROM_FLUID = Relation(dest=("wall",), src=("fluid",))


class WallPressure(SetTerm):
    """p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf] / sum_f W_wf, r_wf = x_w - x_f
    (Adami et al. 2012, eq. 27; review eq. 24), and rho_w from the inverse equation of state.
    `wall_acceleration` is a_w, the prescribed acceleration of the walls (zero for a fixed tank).

    `volume`: the wall particles' own volume V_w (dx^d on the scenes' lattices). Their mass is then
    set to m_w = rho_w V_w, so that the pair sums, which weigh a neighbour with m_j / rho_j, see a
    wall particle as the fixed volume it fills, whatever density the extrapolation gives it. With a
    fixed mass rho0 V_w the wall volume shrinks as rho_w rises with depth (1 % at the
    bottom of a tank H = 1 m deep with c0 = 10 sqrt(gH)), and the walls hold the fluid with too little
    pressure. Measured on that tank (H/dx = 20, wcsph): the largest initial residual acceleration is
    0.08 g (0.18 g with the fixed mass), the mean after a damped settling 2.6e-4 g (4.8e-4 g), and
    the bottom layer's pressure is 0.78 % above hydrostatic (1.93 %).
    """

    name = "wall_pressure"
    relation = WALL_FROM_FLUID
    reads = ("p", "rho")
    writes = ("p", "rho")

    def __init__(self, eos, g: Sequence[float], wall_acceleration: Sequence[float] | None = None,
                 volume: float | None = None):
        self.eos, self.volume = eos, volume
        a = wall_acceleration if wall_acceleration is not None else [0.0] * len(g)
        self.g_minus_a = tuple(float(gc) - float(ac) for gc, ac in zip(g, a))
        if volume is not None:
            self.reads, self.writes = ("p", "rho", "m"), ("p", "rho", "m")

    def __call__(self, state: State, pc: PairCache):
        wf = pc  # wall i, fluid j, r_ij = r_wf
        g = torch.tensor(self.g_minus_a, dtype=wf.pairs.rij.dtype, device=wf.pairs.rij.device)
        w, p_f, rho_f = wf["W"], wf.gather("p")[1], wf.gather("rho")[1]
        rg = dot(wf.pairs.rij, g.expand_as(wf.pairs.rij))
        num = sum_to_i(state.n, wf.pairs, torch.stack([w * (p_f + rho_f * rg), w], dim=-1))
        num, den = num.unbind(-1)
        is_wall = state.destinations(self.relation)
        p_wall = num / den.clamp_min(torch.finfo(den.dtype).tiny)
        p = torch.where(is_wall, p_wall, state["p"])
        rho = torch.where(is_wall, self.eos.density(p), state["rho"])
        out = {"p": p, "rho": rho}
        if self.volume is not None:
            out["m"] = torch.where(is_wall, rho * self.volume, state["m"])
        return out


class WallGhostVelocity(SetTerm):
    """No-slip: walls show viscous terms the velocity 2 v_w - v~_w, v~_w = sum_f v_f W_wf / sum_f W_wf
    (Adami et al. 2012, eqs. 22-23). Fluid particles show their own velocity."""

    name = "wall_ghost_velocity"
    relation = WALL_FROM_FLUID
    reads = ("v",)
    writes = ("v_ghost",)

    def __call__(self, state: State, pc: PairCache):
        wf = pc
        w, v_f = wf["W"], wf.gather("v")[1]
        sums = sum_to_i(state.n, wf.pairs, torch.cat([w.unsqueeze(-1) * v_f, w.unsqueeze(-1)], dim=-1))
        num, den = sums[:, :-1], sums[:, -1].clamp_min(torch.finfo(v_f.dtype).tiny)
        v = state["v"]
        v_ghost = 2.0 * v - num / den.unsqueeze(-1)
        return {"v_ghost": torch.where(state.destinations(self.relation).unsqueeze(-1), v_ghost, v)}
