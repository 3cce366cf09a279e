"""operator=... puts the corrected operators into the pressure and density gradients; sph costs nothing."""
import pytest
import torch

from torchsph.corrections import OPERATORS
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import State


def _solver(operator, scene="hydrostatic_tank", **kw):
    return Solver(make_scene(scene, dx=0.1, **kw), scheme="delta_sph", dtype=torch.float64,
                  physics={"operator": operator})


def test_sph_builds_nothing_extra():
    plain = _solver("sph")
    assert "gradient_correction" not in [t.name for t in plain.terms]
    assert "operator_level" not in plain.fields
    plain.run(0.01)
    assert "W" not in plain.pair_quantities  # the corrections need W; plain SPH never evaluates it


@pytest.mark.parametrize("operator", [o for o in OPERATORS if o != "sph"])
def test_corrected_run_stays_hydrostatic(operator):
    s = _solver(operator)
    names = [t.name for t in s.terms]
    assert names.index("wall_pressure") < names.index("gradient_correction") < names.index(
        "renormalised_density_gradient")
    s.run(0.3)
    fluid = s.state.kind == 0
    assert torch.isfinite(s.state["v"]).all()
    assert s.state["v"][fluid].norm(dim=-1).max() < 0.05 * (9.81 * 1.0) ** 0.5
    assert int(s.counters()["fallback_particle_steps"]) >= 0 and "operator_level" in s.state


def test_fpm_density_gradient_is_exact_for_a_linear_field_where_plain_renormalisation_is_not():
    """On a jittered block of fluid (no walls), FPM's gradient of a linear density is exact in the
    interior and at the free boundary; the default renormalised gradient is exact only in the interior."""
    from torchsph.operators import PairCache
    from torchsph.terms import GradientCorrection, RenormalisedDensityGradient
    s = _solver("fpm")
    x = s.state["x"]
    g = torch.Generator().manual_seed(1)
    x = x + 0.2 * 0.1 * (torch.rand(x.shape, generator=g, dtype=x.dtype) - 0.5)
    rho = 1000.0 + 3.0 * x[:, 0] - 2.0 * x[:, 1]
    state = State({"x": x, "rho": rho, "m": torch.full_like(rho, 10.0)}, torch.zeros_like(s.state.kind))
    pairs = s.neighbours.pairs(x)
    pc = PairCache(pairs, state, s.kernel, s.h)
    coefficients = GradientCorrection("fpm")(state, pc)
    level = coefficients["operator_level"]
    state = state.replace(fields=coefficients)
    exact = torch.tensor([3.0, -2.0], dtype=x.dtype)
    full = level == 3
    grad = RenormalisedDensityGradient(operator="fpm")(state, pc)["grad_rho"]
    assert full.float().mean() > 0.5  # the outer wall layers have truncated supports and may fall back
    assert (grad[full] - exact).abs().max() < 1e-9
    plain = RenormalisedDensityGradient()(state, PairCache(pairs, state, s.kernel, s.h))["grad_rho"]
    assert (plain - exact).abs().max() > 1e-3


def test_each_frame_reports_the_fluid_particles_whose_operator_fell_back():
    """A splash particle thrown clear of the dam break's column (no neighbours) falls back to plain
    SPH, and the frame's diagnostics count it; the lattice start has none; plain SPH reports nothing."""
    plain = _solver("sph", "dam_break_2d")
    assert plain.diagnostics(plain.state) == {}
    s = _solver("fpm", "dam_break_2d")
    assert s.diagnostics(s.state) == {"fallbacks": 0}
    x = s.state["x"].clone()
    top = int(torch.argmax(torch.where(s.state.kind == 0, x[:, 1], -1.0)))
    x[top] = torch.tensor([2.0, 2.5], dtype=x.dtype)  # above the column, far from every other particle
    assert s.diagnostics(s.evaluate(s.state.replace(fields={"x": x}))) == {"fallbacks": 1}
