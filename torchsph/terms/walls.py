"""Fixed dummy-particle walls (Adami, Hu & Adams 2012, JCP 231)."""
from __future__ import annotations

from typing import Sequence

import torch

from ..operators import PairCache, dot, scatter_all
from ..state import Kind, State
from .base import SetTerm


def _fluid_to_wall(state: State, pc: PairCache):
    """Pair weights W_wf for (wall i, fluid j) and (fluid i, wall j) pairs, as two (P,) tensors."""
    (f_i, f_j), (w_i, w_j) = pc.gather_kind(Kind.FLUID), pc.gather_kind(Kind.WALL)
    w = pc["W"]
    return w * (w_i & f_j), w * (f_i & w_j)


class WallPressure(SetTerm):
    """p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf] / sum_f W_wf, r_wf = x_w - x_f
    (Adami et al. 2012, eq. 27; review eq. 24), and rho_w from the inverse equation of state.
    `wall_acceleration` is a_w, the prescribed acceleration of the walls (zero for a fixed tank).
    """

    name = "wall_pressure"
    reads = ("p", "rho")
    writes = ("p", "rho")

    def __init__(self, eos, g: Sequence[float], wall_acceleration: Sequence[float] | None = None):
        self.eos = eos
        a = wall_acceleration if wall_acceleration is not None else [0.0] * len(g)
        self.g_minus_a = tuple(float(gc) - float(ac) for gc, ac in zip(g, a))

    def __call__(self, state: State, pc: PairCache):
        x = state["x"]
        g = torch.tensor(self.g_minus_a, dtype=x.dtype, device=x.device)
        w_at_i, w_at_j = _fluid_to_wall(state, pc)  # wall at i (fluid j), wall at j (fluid i)
        (p_i, p_j), (rho_i, rho_j) = pc.gather("p"), pc.gather("rho")
        # r_wf . (g - a): for a wall at i, r_wf = r_ij; for a wall at j, r_wf = -r_ij
        rg = dot(pc.pairs.rij, g.expand_as(pc.pairs.rij))
        num, den = scatter_all(state.n, pc.pairs, [(w_at_i * (p_j + rho_j * rg), w_at_j * (p_i - rho_i * rg)),
                                                   (w_at_i, w_at_j)])
        is_wall = state.is_kind(Kind.WALL)
        p_wall = num / den.clamp_min(torch.finfo(den.dtype).tiny)
        p = torch.where(is_wall, p_wall, state["p"])
        rho = torch.where(is_wall, self.eos.density(p), state["rho"])
        return {"p": p, "rho": rho}


class WallGhostVelocity(SetTerm):
    """No-slip: walls show viscous terms the velocity 2 v_w - v~_w, v~_w = sum_f v_f W_wf / sum_f W_wf
    (Adami et al. 2012, eqs. 22-23). Fluid particles show their own velocity."""

    name = "wall_ghost_velocity"
    reads = ("v",)
    writes = ("v_ghost",)

    def __call__(self, state: State, pc: PairCache):
        w_at_i, w_at_j = _fluid_to_wall(state, pc)
        v_i, v_j = pc.gather("v")
        num, den = scatter_all(state.n, pc.pairs, [(w_at_i.unsqueeze(-1) * v_j, w_at_j.unsqueeze(-1) * v_i),
                                                   (w_at_i, w_at_j)])
        den = den.clamp_min(torch.finfo(v_i.dtype).tiny)
        v = state["v"]
        v_ghost = 2.0 * v - num / den.unsqueeze(-1)
        return {"v_ghost": torch.where(state.is_kind(Kind.WALL).unsqueeze(-1), v_ghost, v)}
