"""The step is built from effects: only requested terms run, inputs are checked, invariants hold."""
import pytest
import torch

from helpers import periodic_box
from torchsph import schemes
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind
from torchsph.terms import RateTerm


def test_scene_without_viscosity_never_builds_or_allocates_it():
    solver = Solver(make_scene("dam_break_2d", dx=0.1), scheme="delta_sph")
    solver.run(t_end=0.0, max_steps=3)
    names = {t.name for t in solver.terms}
    assert "laminar_viscosity" not in names and "wall_ghost_velocity" not in names
    assert "laminar_viscosity" not in solver.term_report()
    assert "v_ghost" not in solver.state.fields
    assert not any("v_ghost" in q for q in solver.pair_quantities)  # never gathered either
    assert {"continuity", "pressure_force", "gravity", "density_diffusion"} <= set(solver.term_report())


def test_viscosity_with_no_slip_walls_adds_ghost_velocity():
    scene = make_scene("dam_break_2d", dx=0.1)
    scene.effects = scene.effects + ("viscosity",)
    solver = Solver(scene, scheme="wcsph", physics={"nu": 1e-3, "slip": "no_slip"})
    solver.run(t_end=1.0, max_steps=2)
    assert {"laminar_viscosity", "wall_ghost_velocity"} <= set(solver.term_report())
    assert "v_ghost" in solver.state.fields
    wall = solver.state.is_kind(Kind.WALL)
    assert torch.isfinite(solver.state["v_ghost"][wall]).all()


def test_wcsph_does_not_run_delta_terms():
    solver = Solver(make_scene("dam_break_2d", dx=0.1), scheme="wcsph")
    assert "grad_rho" not in solver.state.fields
    assert {t.effect for t in solver.terms} == {"core", "walls", "gravity", "splash_tension_release", "artificial_viscosity"}


class NeedsTemperature(RateTerm):
    name = "heat_conduction"
    reads = ("T",)
    writes = ("dT",)


def test_missing_input_field_is_refused_with_its_name(monkeypatch):
    monkeypatch.setitem(schemes.EFFECTS, "heat", lambda ph, walls: [NeedsTemperature()])
    scene = make_scene("hydrostatic_tank", dx=0.1)
    scene.effects = scene.effects + ("heat",)
    with pytest.raises(ValueError, match=r"field 'T' is read by term 'heat_conduction' \(effect 'heat'\)"):
        Solver(scene)


def test_fields_not_needed_are_not_allocated():
    scene = make_scene("hydrostatic_tank", dx=0.1)
    scene.fields["T"] = torch.zeros(scene.n, dtype=torch.float64)  # given, but no term reads it
    assert "T" not in Solver(scene).state.fields


@pytest.mark.parametrize("bad, match", [
    ({"scheme": "nope"}, "unknown scheme 'nope'"),
    ({"kernel": "nope"}, "nope"),
    ({"physics": {"viscosity": 1.0}}, r"unknown physics parameter\(s\) \['viscosity'\]"),
])
def test_bad_names_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        Solver(make_scene("hydrostatic_tank", dx=0.1), **bad)


def test_bad_scene_parameters_are_refused():
    with pytest.raises(ValueError, match="unknown scene"):
        make_scene("nope")
    with pytest.raises(ValueError, match="dx must be positive"):
        make_scene("dam_break_2d", dx=-0.1)


def test_the_step_leaves_masses_and_kinds_alone():
    """Particle masses are constant by construction (mass conservation is not something a run can
    break); what can break is the step writing m or a particle changing kind."""
    solver = Solver(make_scene("dam_break_2d", dx=0.1), scheme="delta_sph")
    m0 = solver.totals()["mass"].item()
    n_fluid = int(solver.state.is_kind(Kind.FLUID).sum())
    solver.run(t_end=10.0, max_steps=100)
    assert solver.totals()["mass"].item() == m0
    assert int(solver.state.is_kind(Kind.FLUID).sum()) == n_fluid


@pytest.mark.parametrize("scheme", ["wcsph", "delta_sph"])
@pytest.mark.parametrize("dim", [2, 3])
def test_momentum_is_conserved_to_round_off_in_a_closed_box(scheme, dim):
    scene = periodic_box(n=8 if dim == 2 else 7, dim=dim, effects=("viscosity",))
    solver = Solver(scene, scheme=scheme)
    p0 = solver.totals()["momentum"]
    scale = (solver.state["m"].unsqueeze(-1) * solver.state["v"].abs()).sum()
    solver.run(t_end=10.0, max_steps=50)
    drift = (solver.totals()["momentum"] - p0).abs().max()
    assert drift < 1e-13 * scale
    assert solver.state["v"].std() > 0.01  # the flow did evolve


def test_step_reports_terms_and_time():
    solver = Solver(make_scene("hydrostatic_tank", dx=0.1))
    solver.run(t_end=1.0, max_steps=5)
    rep = solver.term_report()
    assert rep["pressure_force"]["calls"] == 6  # initial evaluation + 5 steps
    assert all(r["seconds"] >= 0 for r in rep.values())
    assert "pressure_force" in solver.report()


def test_periodic_box_smaller_than_twice_the_support_is_refused():
    with pytest.raises(ValueError, match="periodic axis 0 is 1 m long"):
        Solver(periodic_box(n=5, dim=2))


@pytest.mark.slow
def test_compiled_step_matches_eager():
    """torch.compile fuses the step; it must compute the same physics as the eager terms."""
    runs = {}
    for compile in (False, True):
        solver = Solver(make_scene("dam_break_2d", dx=0.1), scheme="delta_sph", compile=compile)
        solver.run(t_end=1.0, max_steps=8)
        runs[compile] = solver
    eager, fused = runs[False].state, runs[True].state
    # fused arithmetic may round differently, so the adaptive steps (and their sum) agree to round-off
    assert fused.step == eager.step == 8 and fused.time == pytest.approx(eager.time, rel=1e-12)
    for name in ("x", "v", "rho", "p"):
        torch.testing.assert_close(fused[name], eager[name], rtol=1e-10, atol=1e-10)
    assert "step (compiled)" in runs[True].term_report()


def test_instability_stops_with_a_message_and_keeps_the_last_good_state():
    from torchsph.diagnostics import SimulationError
    solver = Solver(make_scene("hydrostatic_tank", dx=0.1), scheme="wcsph",
                    cfl={"cfl_acoustic": 20.0, "cfl_force": 20.0}, check_every=1)
    with pytest.raises(SimulationError, match=r"at step \d+, t = "):
        solver.run(t_end=5.0)
    state = solver.state
    assert torch.isfinite(state["x"]).all() and torch.isfinite(state["v"]).all()
    solver.check(state)  # the kept state passes the checks that the next one failed


def test_between_checks_the_kept_state_is_the_last_one_checked():
    """With check_every = 5, a failure found at step 10 keeps step 5 (the last state that passed a check),
    not step 9, which was never checked and may already hold the particles that went wrong."""
    from torchsph.diagnostics import SimulationError
    solver = Solver(make_scene("hydrostatic_tank", dx=0.1), scheme="wcsph", check_every=5)
    checked, health = [], solver.check

    def check(state):
        checked.append(state.step)
        if state.step >= 10:
            raise SimulationError(f"injected failure at step {state.step}")
        health(state)

    solver.check = check
    with pytest.raises(SimulationError, match="injected failure at step 10"):
        solver.run(t_end=5.0)
    assert checked == [5, 10] and solver.state.step == 5


def test_a_supersonic_particle_in_a_periodic_box_is_an_instability():
    """In a periodic box nothing can leave the domain, so a blow-up shows as speeds: a particle faster
    than the sound speed c0 (Mach 1, far outside a weakly compressible model) stops the run."""
    from helpers import periodic_box

    from torchsph.diagnostics import SimulationError
    solver = Solver(periodic_box(n=8), scheme="wcsph")
    solver.check(solver.state)  # speeds of 0.25 m/s against c0 = 10 m/s: healthy
    v = solver.state["v"].clone()
    v[5] = torch.tensor([12.0, 0.0], dtype=v.dtype)
    with pytest.raises(SimulationError, match=r"1 particle\(s\) move faster than the sound speed c0 = 10"):
        solver.check(solver.state.replace(fields={"v": v}))


def test_progress_lines_in_a_log():
    """Without a terminal the progress is one line per interval: simulated time, steps/s, time left."""
    import io

    from torchsph.progress import Progress
    from torchsph.state import State
    stream = io.StringIO()
    progress = Progress(0.0, 2.0, interactive=False, interval=0.0, stream=stream)
    for step in (1, 2):
        progress.update(State({}, torch.zeros(1), time=0.5 * step, step=step, dt=0.5))
    progress.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 2 and "t = 1/2 s (50 %)" in lines[1] and "steps/s" in lines[1] and "left" in lines[1]
    quiet = io.StringIO()
    Progress(0.0, 2.0, quiet=True, interactive=False, interval=0.0, stream=quiet).update(
        State({}, torch.zeros(1), time=1.0, step=1))
    assert quiet.getvalue() == ""


def test_kind_masks_follow_a_new_kind_tensor():
    from torchsph.state import Kind, State
    kind = torch.tensor([Kind.FLUID, Kind.WALL, Kind.FLUID])
    state = State({"x": torch.zeros(3, 2)}, kind)
    assert state.is_kind(Kind.FLUID).tolist() == [True, False, True]
    same = state.replace(time=1.0)
    assert same.is_kind(Kind.FLUID) is state.is_kind(Kind.FLUID)  # the cache is shared while kind is
    changed = state.replace(kind=torch.tensor([Kind.WALL, Kind.WALL, Kind.FLUID]))
    assert changed.is_kind(Kind.FLUID).tolist() == [False, False, True]
    assert state.is_kind(Kind.FLUID).tolist() == [True, False, True]
