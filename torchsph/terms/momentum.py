"""Momentum: equation of state, pressure force and body force."""
from __future__ import annotations

from typing import Sequence

import torch

from ..bodies import Relation
from ..corrections import coefficient_fields, from_fields
from ..operators import PairCache, PairRate
from ..state import State
from .base import RateTerm, SetTerm


class EquationOfState(SetTerm):
    """p_i = p(rho_i) for every particle (review eq. 14), or p(rho_i, e_i) for an ideal gas (the
    fields the EOS reads, `eos.reads`); wall terms later overwrite wall pressure."""

    name = "equation_of_state"
    reads = ("rho",)
    writes = ("p",)
    uses_pairs = False

    def __init__(self, eos):
        self.eos = eos
        self.reads = tuple(getattr(eos, "reads", ("rho",)))

    def __call__(self, state: State, pc: PairCache | None):
        return {"p": self.eos.pressure(*(state[name] for name in self.reads))}


class PressureForce(RateTerm):
    """dv_i/dt = -sum_j m_j (p_i + p_j) / (rho_i rho_j) grad_i W_ij (review eq. 13b).

    The pair force is antisymmetric, so sum_i m_i dv_i = 0 to round-off (momentum conserved).
    operator: a corrected operator (corrections.OPERATORS) whose kernel gradients replace grad W, from
    the coefficients the step's GradientCorrection wrote; "sph": the plain kernel gradient.
    """

    name = "pressure_force"
    reads = ("p", "rho", "m")
    writes = ("dv",)

    def __init__(self, operator: str = "sph"):
        self.operator, self.corrected = operator, operator != "sph"
        if self.corrected:
            self.reads = ("p", "rho", "m", "operator_level") + coefficient_fields(operator)

    def __call__(self, state: State, pc: PairCache):
        (p_i, p_j), (rho_i, rho_j), (m_i, m_j) = pc.gather("p"), pc.gather("rho"), pc.gather("m")
        coef = ((p_i + p_j) / (rho_i * rho_j)).unsqueeze(-1)
        if self.corrected:
            # corrected kernel gradients grad~_i W_ij = L_i grad_i W_ij (Bonet & Lok 1999) seen from each
            # end; they are no longer antisymmetric, so momentum is conserved only to the correction
            g_i, g_j = from_fields(self.operator, state, pc).pair_gradW()
            return {"dv": PairRate(-m_j.unsqueeze(-1) * coef * g_i, -m_i.unsqueeze(-1) * coef * g_j)}
        f = coef * pc["gradW"]
        return {"dv": PairRate(-m_j.unsqueeze(-1) * f, m_i.unsqueeze(-1) * f)}


class ExternalForce(RateTerm):
    """dv_i/dt += a_ext_i: a load the scene gives per particle as an acceleration (review eq. 13b's body
    force, here of each particle: a cantilever's tip load P / (n m) on its tip column)."""

    name = "external_force"
    reads = ("a_ext",)
    writes = ("dv",)
    uses_pairs = False
    relation = Relation(dest=("solid",), src=())

    def __call__(self, state: State, pc: PairCache | None):
        return {"dv": torch.where(state.destinations(self.relation).unsqueeze(-1), state["a_ext"], 0.0)}


class Gravity(RateTerm):
    """dv_i/dt += g on fluid particles (review eq. 13b, body force)."""

    name = "gravity"
    writes = ("dv",)
    uses_pairs = False

    def __init__(self, g: Sequence[float]):
        self.g = tuple(float(c) for c in g)

    def __call__(self, state: State, pc: PairCache | None):
        x = state["x"]
        g = torch.tensor(self.g, dtype=x.dtype, device=x.device)
        return {"dv": state.destinations(self.relation).to(x.dtype).unsqueeze(-1) * g}
