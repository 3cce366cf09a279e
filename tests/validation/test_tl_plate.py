"""The oscillating plate with total-Lagrangian SPH (terms.total_lagrangian; `scene.formulation=tl`): the
reference neighbours never change, so there is no tensile instability and no artificial stress; the
kernel-gradient-corrected reference gradient, Neo-Hookean stress, Ganzenmueller's hourglass control
(alpha = 10), Wendland at h = dx, float64. Its period converges to thin-plate theory, does not depend
on the amplitude (where updated-Lagrangian SPH without a remedy softens by a fifth), and over ten
periods the energy never rises above its start, where updated-Lagrangian SPH without a remedy gains
energy in the first period."""
import math

import pytest

from torchsph.diagnostics import body_totals
from torchsph.hooks import Hook
from torchsph.scenes import make_scene
from torchsph.scenes.solids import TipDeflection
from torchsph.solver import Solver

pytestmark = pytest.mark.slow  # about 5 minutes on two cores


def _plate(dx: float, formulation: str = "tl", **scene_parameters):
    scene = make_scene("oscillating_plate", dx=dx, formulation=formulation, **scene_parameters)
    solver = Solver(scene, scheme="solid_plain", kernel="wendland", h_over_dx=1.0, physics={"operator": "kgc"})
    return solver, TipDeflection(scene), scene.scales["T"]


def _period_ratio(dx: float, **variant) -> float:
    """The period over thin-plate theory's from the tip's first zero crossing (T/2), run in steps of T/50
    from 0.45 T until the tip has crossed."""
    solver, tip, T = _plate(dx, **variant)
    solver.run(0.45 * T, hooks=[tip])
    while math.isnan(tip.period()) and solver.state.time < T:
        solver.run(solver.state.time + 0.02 * T, hooks=[tip])
    return tip.period() / T


class Energy(Hook):
    """Kinetic plus stored elastic energy every 50 steps."""

    def __init__(self):
        self.times, self.values = [], []

    def on_step(self, state, dt):
        if state.step % 50 == 0:
            totals = body_totals(state, [0.0, 0.0])
            self.times.append(state.time)
            self.values.append(float(totals["kinetic"] + totals["elastic"]))
        return state


# measured period / theory: the error halves with the spacing; the amplitude does not change it
MEASURED = {0.004: 1.0444, 0.002: 1.0215}


def test_the_total_lagrangian_plate_converges_to_thin_plate_theory():
    ratios = {dx: _period_ratio(dx) for dx in MEASURED}
    for dx, measured in MEASURED.items():
        assert abs(ratios[dx] - measured) < 0.5 * (measured - 1), ratios  # the error to within 1.5x
        assert ratios[dx] - 1 < 0.05, ratios  # within 5 % at both resolutions
    assert ratios[0.002] - 1 < 0.6 * (ratios[0.004] - 1), ratios


def test_the_period_does_not_depend_on_the_amplitude():
    """Ten times the amplitude (V_f = 0.01: the tip swings 11 % of L, 2 % strain) at H/dx = 5: the same period
    to 0.1 %; updated-Lagrangian SPH without a remedy is 1.197 T there and 1.142 T with the artificial
    stress (test_oscillating_plate.py)."""
    ratio = _period_ratio(0.004, tip_speed=0.01)
    assert abs(ratio - MEASURED[0.004]) < 1e-3, ratio


def _energy_over(periods: float, formulation: str) -> tuple[list[float], float]:
    solver, _, T = _plate(0.02 / 3, formulation, tip_speed=0.01)  # H/dx = 3
    energy = Energy()
    solver.run(periods * T, hooks=[energy])
    return [e / energy.values[0] for e in energy.values], T


def test_over_ten_periods_the_energy_never_rises_where_updated_lagrangian_gains():
    """V_f = 0.01 at H/dx = 3: total-Lagrangian, the kinetic plus elastic energy stays at or below its start
    for ten periods (measured: at most 1.00013, then falling by the viscosity's 0.5 % a period; its dips
    are the hourglass control's springs, which store and return energy); updated-Lagrangian without a
    remedy gains 12 % in its first period (the tensile instability's clumping)."""
    tl, _ = _energy_over(10.0, "tl")
    assert max(tl) < 1.0 + 2e-4 and min(tl) > 0.6, (max(tl), min(tl))
    assert max(tl[-len(tl) // 10:]) > 0.94  # the last period still holds 95.7 % (viscosity only)
    ul, _ = _energy_over(1.0, "ul")
    assert max(ul) > 1.08, max(ul)
