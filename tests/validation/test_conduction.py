"""Heat conduction (terms.conduction) against analytic solutions: two slabs in contact (erf profiles,
Carslaw & Jaeger 1959, section 2.15), a square cooled by isothermal walls (its Fourier series) and a
slab heated through its face by a constant flux (section 2.9)."""
import math

import pytest

from torchsph import analytic
from torchsph.scenes import make_scene
from torchsph.solver import Solver

JUMP = 50.0  # K: the initial temperature difference of the scenes' defaults


def _slab_errors(name, **params):
    scene = make_scene(name, **params)
    solver = Solver(scene, scheme="wcsph")
    errors = []
    for fraction in (1 / 3, 2 / 3, 1.0):
        state = solver.run(fraction * scene.t_end)
        exact = analytic.contact_temperature(state["x"][:, 0], state.time, 350.0, 4.0, 1.0e6, 300.0, 1.0, 2.0e6)
        errors.append(float((state["T"] - exact).abs().max()) / JUMP)
    return errors, solver


# the largest error over the particles, relative to the 50 K jump, at t_end / 3, 2 t_end / 3 and t_end;
# measured 1-D (L/dx = 100): 0.98 %, 0.63 %, 0.50 %; 2-D at L/dx = 50: 1.92 %, 0.96 %, 0.69 %
@pytest.mark.parametrize("name,params,measured", [
    ("heat_slabs", {}, (0.0098, 0.0063, 0.0050)),
    ("heat_slabs_2d", {"dx": 0.002}, (0.0192, 0.0096, 0.0069)),
])
def test_two_slabs_in_contact_follow_the_erf_profiles(name, params, measured):
    errors, solver = _slab_errors(name, **params)
    for error, bound in zip(errors, measured):
        assert error < 1.5 * bound, (errors, measured)
    assert max(errors) < 0.02  # within 2 % of the jump at all three times
    e0, e1 = solver.initial_totals["thermal"], solver.totals()["thermal"]
    assert abs(float((e1 - e0) / e0)) < 1e-13  # the insulated pair keeps its heat


def test_the_square_cools_through_its_isothermal_walls_as_the_fourier_series():
    """Default scene (L/dx = 40); measured max error 0.88 %, 0.76 %, 0.97 % of the jump at t_end / 3,
    2 t_end / 3, t_end (4.1 % at t_end with walls at a constant T = T_w instead of the mirrored one)."""
    scene = make_scene("heat_square")
    solver = Solver(scene, scheme="wcsph")
    square = solver.state.body == 0
    for fraction, measured in zip((1 / 3, 2 / 3, 1.0), (0.0088, 0.0076, 0.0097)):
        state = solver.run(fraction * scene.t_end)
        x = state["x"]
        exact = analytic.square_cooling(x[:, 0], x[:, 1], state.time, 0.1, 1e-6, 350.0, 300.0)
        error = float((state["T"] - exact)[square].abs().max()) / JUMP
        assert error < 1.5 * measured, (fraction, error)
    # the walls show the square the mirrored temperature 2 T_w - T~ < T_w, and T_w where they see nothing
    wall_t = state["T"][~square]
    assert float(wall_t.min()) < 299.0 and float(wall_t.max()) == 300.0
    # the heat that left is what the series says left: the mean temperature of the square
    mean, exact_mean = float(state["T"][square].mean()), float(exact[square].mean())
    assert abs(mean - exact_mean) / JUMP < 0.01


def test_a_slab_heated_by_a_constant_flux_follows_the_semi_infinite_solution():
    """Default scene (L/dx = 100, q = 1000 W/m^2, k = 1 W/(m K)); measured: the largest error 1.33, 1.43
    and 1.47 % of the face's rise (2 q / k) sqrt(alpha t / pi) at t_end / 3, 2 t_end / 3, t_end (at the
    particle next to the face), and the heat gained 0.9984, 0.9997, 1.0002 q t."""
    scene = make_scene("heated_slab")
    solver = Solver(scene, scheme="wcsph")
    slab = solver.state.body == 0
    for fraction, measured in zip((1 / 3, 2 / 3, 1.0), (0.0133, 0.0143, 0.0147)):
        state = solver.run(fraction * scene.t_end)
        exact = analytic.flux_heating(state["x"][:, 0], state.time, 1000.0, 1.0, 1.0e6, 300.0)
        rise = 2000.0 * math.sqrt(1e-6 * state.time / math.pi)
        assert float((state["T"] - exact)[slab].abs().max()) / rise < 1.5 * measured, fraction
        heat = float((state["heat_capacity"] * (state["T"] - 300.0))[slab].sum())
        assert abs(heat / (1000.0 * state.time) - 1.0) < 0.0025  # measured 0.16 % at most
