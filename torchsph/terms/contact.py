"""Contact between solid bodies: a penalty force between particles of different bodies that come closer
than the particle spacing (Wriggers 2006, Computational Contact Mechanics, sec. 2.1.3 and 6.3: the
penalty method, a linear spring on the gap; in SPH as in Ganzenmueller's SMD contact and the
particle-particle penalty of Monaghan's boundary forces).

Total-Lagrangian bodies interact only with their reference neighbours, so two bodies that meet would
pass through each other; this term keeps them apart. Bodies bonded in the reference configuration (a
clamp and its plate, bodies.Body.bonds) are one piece and are left out (bodies.Relation.pieces).
"""
from __future__ import annotations

import math

import torch
from torch import Tensor

from ..bodies import Relation
from ..operators import PairCache, PairRate
from ..state import State
from .base import RateTerm

# particles of two different total-Lagrangian bodies, found by the current neighbour search
CONTACT_RELATION = Relation(dest=("solid",), src=("solid",), formulation="tl", pieces="between")


class PenaltyContact(RateTerm):
    """f_i = -f_j = kappa E*_ij (1 - r_ij / dx) dx^(d-1) r_ij / |r_ij| for |r_ij| < dx: the contact pressure
    kappa E* times the overlap strain, on a particle's face dx^(d-1) (Wriggers 2006 eq. 2.30's penalty
    t_N = epsilon_N g_N, with epsilon_N = kappa E* / dx), E* = E_i E_j / (E_i + E_j) the two materials' springs
    in series. It is the gradient of the potential sum kappa E* dx^d (1 - r/dx)^2 / 2, so contact stores and
    returns energy, and it acts along the pair (momentum and angular momentum are kept). Its time step
    limit is 0.5 / omega with omega = sqrt(2 kappa E_max dx^(d-2) / m_min) (the stiffest contact spring on
    the lightest pair)."""

    name = "penalty_contact"
    reads = ("m",)
    writes = ("dv",)
    constants = ("youngs_modulus",)
    relation = CONTACT_RELATION

    def __init__(self, dx: float, stiffness: float = 1.0):
        if not dx > 0:
            raise ValueError(f"contact needs the particle spacing dx > 0, got {dx!r}")
        if not stiffness > 0:
            raise ValueError(f"the contact stiffness contact_stiffness must be above 0, got {stiffness!r}")
        self.dx, self.stiffness = float(dx), float(stiffness)

    def _separation(self, pc: PairCache) -> tuple[Tensor, Tensor]:
        """(r_ij, |r_ij|) now: the current search's pairs carry them."""
        return pc.pairs.rij, pc.pairs.r

    def __call__(self, state: State, pc: PairCache):
        p = pc.pairs
        rij, r = self._separation(pc)
        E = state.constant("youngs_modulus")
        E_i, E_j = E[p.i], E[p.j]
        spring = self.stiffness * E_i * E_j / (E_i + E_j).clamp_min(1e-30) * self.dx ** (state.dim - 1)
        overlap = torch.clamp(1.0 - r / self.dx, min=0.0)
        force = (spring * overlap / r.clamp_min(1e-30 * self.dx)).unsqueeze(-1) * rij
        m_i, m_j = pc.gather("m")
        return {"dv": PairRate(force / m_i.unsqueeze(-1), -force / m_j.unsqueeze(-1))}

    def time_step_limit(self, state: State) -> dict[str, float]:
        if not hasattr(self, "_limit"):  # the materials and masses do not change
            tl = state.destinations(self.relation)
            E = float(torch.where(tl, state.constant("youngs_modulus"), 0.0).max())
            m = float(torch.where(tl, state["m"], math.inf).min())
            self._limit = 0.5 / math.sqrt(2.0 * self.stiffness * E * self.dx ** (state.dim - 2) / m)
        return {"contact": self._limit}
