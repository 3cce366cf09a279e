"""The corrected-operator set term: builds the chosen correction once per step for the gradient terms."""
from __future__ import annotations

import torch

from ..corrections import LEVELS, coefficient_fields, make_operator
from ..operators import PairCache
from ..state import State
from .base import SetTerm


class GradientCorrection(SetTerm):
    """Builds the corrected operator `name` (corrections.OPERATORS) from V = m / rho over all pairs and
    writes its per-particle coefficients as declared fields (corrections.coefficient_fields), from which
    the pressure force and the density gradient rebuild it (corrections.from_fields), so both use the
    same corrected kernel gradients. Writes the operator level each particle used (corrections.LEVELS),
    so fallbacks at free surfaces are visible, and counts the fluid particle-steps that fell back
    (`counters`, which the run's summary reports) and those of each frame (`diagnostics`)."""

    name = "gradient_correction"
    reads = ("rho", "m")

    def __init__(self, operator: str):
        self.operator, self.level = operator, LEVELS[operator]
        self.writes = ("operator_level",) + coefficient_fields(operator)
        self.fallback_particle_steps = torch.zeros((), dtype=torch.long)  # a tensor: no sync per step

    def after_step(self, state: State) -> None:
        """Called by the run loop after each step: count the fluid particles whose operator fell back."""
        fell = (state["operator_level"] < self.level) & state.destinations(self.relation)
        self.fallback_particle_steps = self.fallback_particle_steps + fell.sum()

    def counters(self) -> dict:
        return {"fallback_particle_steps": self.fallback_particle_steps}

    def diagnostics(self, state: State) -> dict[str, int]:
        """The fluid particles of this state whose operator fell back to a simpler one."""
        return {"fallbacks": int(((state["operator_level"] < self.level) & state.destinations(self.relation)).sum())}

    def __call__(self, state: State, pc: PairCache):
        op = make_operator(self.operator, None, pc)
        return {"operator_level": op.level, **op.coefficients()}
