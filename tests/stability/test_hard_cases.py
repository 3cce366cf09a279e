"""The stability suite: hard cases run long enough to break a naive scheme, each asserting it did not
break, and each beside the same case without the cure, to show what the cure buys."""
import math

import pytest
import torch

from torchsph.diagnostics import SimulationError
from torchsph.hooks import SettlingDamping
from torchsph.operators import PairCache, interpolate
from torchsph.run import FixedTimeStep
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind

pytestmark = pytest.mark.slow  # the stability suite runs long (about 20 minutes on two cores)


def _run(scene, scheme, t_end, every, dtype=torch.float32, **physics):
    solver = Solver(scene, scheme=scheme, dtype=dtype, physics=physics)
    frames = []
    solver.run(t_end, every=every, on_frame=frames.append)
    return solver, frames


# ---- a water jet hitting a wall at 20 m/s (ten times the dam break's speeds) ----
JET_DX = 0.02


@pytest.mark.parametrize("scheme", ["delta_sph", "riemann"])
def test_jet_impact_with_the_adaptive_step(scheme):
    """The adaptive step follows the impact. The controller's step (acoustic, force and viscous limits;
    not the steps cut short to land on a frame) shrinks by 7.6 % (delta_sph) and 5.6 % (riemann) as the
    jet spreads over the wall (measured): the acoustic limit h / (c0 + |v|max) rules throughout, c0 being
    10 times the jet's speed, and the force limit never binds. (An earlier figure of a threefold
    shrink counted the steps cut short to land on a frame.)"""
    scene = make_scene("jet_impact", dx=JET_DX)
    solver = Solver(scene, scheme=scheme, dtype=torch.float32)
    frames, steps = [], []
    solver.run(scene.t_end, every=scene.t_end / 20, on_frame=frames.append,
               progress=lambda s: steps.append(solver.timestep(s)))
    first_wall_layer = 0.05 + 0.5 * JET_DX  # the face of the wall plus half a spacing
    for s in frames:
        fluid = s.kind == Kind.FLUID
        assert torch.isfinite(s["x"]).all() and torch.isfinite(s["v"]).all()
        assert s["x"][fluid, 0].max() < first_wall_layer, "a particle passed into the wall"
    print(f"{scheme}: {len(steps)} steps, controller dt from {min(steps):.3g} to {max(steps):.3g} s, "
          f"ratio {max(steps) / min(steps):.2f}")
    assert 1.0 - min(steps) / max(steps) > 0.035, (min(steps), max(steps))  # 1/1.5 of riemann's 5.6 %
    assert solver.state.time == pytest.approx(scene.t_end)


def test_jet_impact_with_a_step_sized_for_the_dam_break_blows_up():
    """Without the adaptive step: a fixed step sized for a sound speed of 20 m/s (the dam break's)."""
    scene = make_scene("jet_impact", dx=JET_DX)
    solver = Solver(scene, scheme="delta_sph", dtype=torch.float32)
    solver.timestep = FixedTimeStep(0.25 * solver.h / 20.0, solver.timestep)
    with pytest.raises(SimulationError):
        solver.run(scene.t_end)


# ---- Taylor-Green at Re = 1000: clumping without shifting ----
def _smallest_gap_and_kernel_sum(solver, frames):
    gap, ksum = math.inf, math.inf
    for s in frames[1:]:
        pairs = solver.neighbours.pairs(s["x"])
        volume_sum = interpolate(torch.ones_like(s["rho"]), s["m"] / s["rho"], PairCache(pairs, s, solver.kernel, solver.h))
        gap, ksum = min(gap, float(pairs.r.min())), min(ksum, float(volume_sum.min()))
    return gap / solver.scene.dx, ksum


def test_taylor_green_re1000_with_shifting_neither_clumps_nor_opens_voids():
    scene = make_scene("taylor_green", dx=0.04, re=1000.0, dtype=torch.float64)
    solver, frames = _run(scene, "delta_plus_sph", 2.0, 0.1, torch.float64, alpha_delta=0.0, background_pressure=0.0)
    gap, ksum = _smallest_gap_and_kernel_sum(solver, frames)
    assert gap > 0.5, gap  # measured 0.58 dx
    assert ksum > 0.925, ksum  # sum_j V_j W_ij, measured above 0.95: a void in the support takes it well below 1


def test_taylor_green_re1000_without_shifting_clumps():
    scene = make_scene("taylor_green", dx=0.04, re=1000.0, dtype=torch.float64)
    solver, frames = _run(scene, "delta_sph", 2.0, 0.1, torch.float64, alpha_delta=0.0, background_pressure=0.0)
    gap, _ = _smallest_gap_and_kernel_sum(solver, frames)
    assert gap < 0.18, gap  # measured 0.12 dx: the pairing instability


# ---- the dam break to t sqrt(g/H) = 8: wall impact and plunging wave ----
# the energy lost by t sqrt(g/H) = 7-8, as the accuracy study's part 3 measures it (the same runs: 1 - the mean
# of E/E0 over the frames of that last unit; docs/accuracy/results.md)
ENERGY_LOST = {"wcsph": 0.358, "delta_sph": 0.308, "delta_plus_sph": 0.312, "riemann": 0.255, "riemann_first_order": 0.30}


@pytest.mark.parametrize("scheme", list(ENERGY_LOST))
def test_dam_break_through_the_impact_and_the_plunging_wave(scheme):
    """The mechanical energy never rises more than 0.14 % above its start (1.5x the largest rise
    measured, H/dx = 12, float32: 0.097 % (wcsph), 0.096 % (delta_sph), 0.096 % (delta_plus_sph),
    0.091 % (riemann) and 0.078 % (riemann_first_order), all at t = 0.032 s); over the last unit of
    t sqrt(g/H) it has lost the README's figure to within 2 points (measured 35.8, 30.8, 31.2, 25.5 and
    30.0 %)."""
    # the study's run exactly (scripts/scheme_study.py, dam_run): a float32 scene, frames every 0.05 sqrt(H/g)
    scene = make_scene("dam_break_wall_pressure", dx=1.0 / 12, dtype=torch.float32)
    solver, frames = _run(scene, scheme, 8.0 * scene.scales["T"], 0.05 * scene.scales["T"])  # no particle leaves
    e0 = float(solver.initial_totals["total"])
    g, last = 9.81, []
    for s in frames:
        fluid = s.kind == Kind.FLUID
        assert torch.isfinite(s["x"]).all() and torch.isfinite(s["v"]).all()
        m, v, z = s["m"][fluid].double(), s["v"][fluid].double(), s["x"][fluid, 1].double()
        mechanical = float(0.5 * (m * v.square().sum(-1)).sum() + g * (m * z).sum())
        assert mechanical <= e0 * 1.0014, f"mechanical energy rose {100 * (mechanical / e0 - 1):.2f} % at t = {s.time:.3f}"
        if s.time >= 7.0 * scene.scales["T"] - 1e-9:
            last.append(mechanical / e0)
    lost = 1.0 - sum(last) / len(last)
    assert abs(lost - ENERGY_LOST[scheme]) < 0.02, f"{scheme} lost {100 * lost:.1f} %"


def test_dam_break_without_artificial_viscosity_fails():
    """Plain WCSPH with no cure at all (alpha = 0: no artificial viscosity, no density diffusion, no
    Riemann dissipation): the impact's pressure noise is never damped. Measured (H/dx = 12, float32):
    the mechanical energy rises at most 0.10 % above its start up to t = 1.0 s (the impact), then climbs
    to +67 % at the last good frame (t = 1.48 s), and at t = 1.488 s (t sqrt(g/H) = 4.7) a particle
    of the splash leaves the tank through its bottom corner. (Before splashes released their tension,
    terms.splash, it failed at 1.688 s at +315 %.) Asserted: the failure between 1.3 and 2.2 s, the
    energy gain past +44 % (1/1.5 of the measured) before it, and no gain above 1 % before the impact."""
    scene = make_scene("dam_break_wall_pressure", dx=1.0 / 12)
    solver = Solver(scene, scheme="wcsph", dtype=torch.float32, physics={"alpha": 0.0})
    e0, energy = float(solver.initial_totals["total"]), []

    def mechanical(s):
        fluid = s.kind == Kind.FLUID
        m, v, z = s["m"][fluid], s["v"][fluid], s["x"][fluid, 1]
        energy.append((s.time, float(0.5 * (m * v.square().sum(-1)).sum() + 9.81 * (m * z).sum()) / e0 - 1.0))

    with pytest.raises(SimulationError, match="faster than the sound speed|left the domain"):
        solver.run(8.0 * scene.scales["T"], every=0.02, on_frame=mechanical)
    failed_at = solver.state.time  # the last state that passed its check
    assert 1.3 < failed_at < 2.2, failed_at
    assert max(gain for t, gain in energy if t <= 1.0) < 0.01, energy
    assert max(gain for _, gain in energy) > 0.44, energy


# ---- a hydrostatic tank for 100 acoustic periods ----
DEPTH, G = 1.0, 9.81


def _settled_tank(scheme, h_over_dx=None, settle=3.0, **physics):
    """Water at rest in the hydrostatic tank (H/dx = 20, float64) after a damped settling of
    `settle` sqrt(H/g) (hooks.SettlingDamping: the damping rate ramps down, so the release is gradual)."""
    solver = Solver(make_scene("hydrostatic_tank", dx=DEPTH / 20, depth=DEPTH), scheme=scheme, dtype=torch.float64,
                    h_over_dx=h_over_dx, physics=physics)
    t_settle = settle * math.sqrt(DEPTH / G)
    solver.run(t_settle, hooks=[SettlingDamping.of(solver, t_settle)])
    return solver


def _periods(solver, n):
    """The time of n periods 4 H / c0 of the tank's slowest acoustic mode."""
    return n * 4.0 * DEPTH / solver.physics.fluid.c0


def _largest_speeds_over_100_periods(solver):
    """The largest fluid speed over sqrt(gH), once per period over the next 100."""
    speeds = []
    solver.run(solver.state.time + _periods(solver, 100), every=_periods(solver, 1), on_frame=lambda s: speeds.append(
        float(s["v"][s.is_kind(Kind.FLUID)].norm(dim=-1).max()) / math.sqrt(G * DEPTH)))
    assert len(speeds) == 101
    return speeds


@pytest.mark.parametrize("scheme, physics, bound", [("wcsph", {}, 1.65e-4), ("delta_sph", {}, 9.9e-4),
                                                    ("riemann", {"riemann_eta": None}, 4.5e-4)])
def test_hydrostatic_tank_for_100_acoustic_periods_has_no_spurious_currents(scheme, physics, bound):
    """Water at rest (Adami walls) after a settling of 10 sqrt(H/g), then free for 100 periods with the
    wider kernel h = 2 dx: no particle ever moves faster than 1.5x the measured largest speed (checked
    once per period). Measured: at most 0.011 % for wcsph (0.0009 % at the end); 0.066 % for delta_sph, whose
    density diffusion keeps a slow creep by the free surface (0.035 % from 50 periods on, rising to
    0.058 % at the end). Without the ramped release of the settling damping the release alone gave
    0.06 % (wcsph) and 0.29 % (delta_sph). The riemann scheme holds it with the plain acoustic solver
    (riemann_eta = None: the dissipation rho c (u_L - u_R) / 2 at every speed), at most 0.030 %. With Zhang,
    Hu & Adams' low-dissipation limiter (the default) the dissipation vanishes with the velocity jump, so
    nothing damps small motions (test_hydrostatic_tank_currents_that_nothing_damps_stay_bounded)."""
    speeds = _largest_speeds_over_100_periods(_settled_tank(scheme, h_over_dx=2.0, settle=10.0, **physics))
    assert max(speeds) < bound, speeds


@pytest.mark.parametrize("scheme, bound", [("riemann", 6e-3), ("delta_plus_sph", 1.7e-2)])
def test_hydrostatic_tank_currents_that_nothing_damps_stay_bounded(scheme, bound):
    """The protocol above (h = 2 dx, settling 10 sqrt(H/g), 100 periods) with the two schemes that keep a
    current. riemann with Zhang, Hu & Adams' low-dissipation limiter (the default riemann_eta = 3): the
    dissipation vanishes with the velocity jump, so nothing damps small motions and a current grows,
    to 0.4 % of sqrt(gH) by the end (measured); delta_plus_sph's shifting keeps one of about 0.7 %, up
    to 1.15 % (measured). Asserted: never above 1.5x those peaks (0.6 % and 1.7 %). For delta_plus_sph this
    is also the test of shifting next to walls: before the shift was switched off there (terms.shifting),
    particles held off the walls kept a velocity into them and one leaked through a bottom corner at
    t = 3.66 s (measured at h = 1.5 dx, where the current now peaks at 3.4 % of sqrt(gH))."""
    speeds = _largest_speeds_over_100_periods(_settled_tank(scheme, h_over_dx=2.0, settle=10.0))
    print(scheme, f"largest {100 * max(speeds):.3f} %, last {100 * speeds[-1]:.3f} % of sqrt(gH)")
    assert max(speeds) < bound, speeds


def test_hydrostatic_tank_on_the_default_kernel_width_stays_near_rest():
    """At the default h = 1.5 dx the square lattice is unstable under the hydrostatic load: released,
    two convection cells grow by each side wall (about e-fold per 8 periods with c0 = 10 sqrt(gH),
    half as fast with c0 = 20 sqrt(gH), faster with less artificial viscosity, and not at all at
    h = 2 dx: measured) until the particles have rearranged; the current peaks at 0.34 % of sqrt(gH)
    about 25 periods in, and then decays (measured at most 0.019 % over the last 40 periods). The
    corrected gradient (operator=kgc) does not change it, so it is not the gradient's error but the
    lattice's instability under compression. Asserted: never above 0.5 % of sqrt(gH) and under
    0.0285 % over the last 40 periods (1.5x the measured figures), so a scheme that removed the
    rearrangement would pass too."""
    speeds = _largest_speeds_over_100_periods(_settled_tank("wcsph"))
    assert max(speeds) < 5e-3, speeds
    assert max(speeds[-41:]) < 2.85e-4, speeds


def test_hydrostatic_tank_without_artificial_viscosity_stirs_itself_up():
    """The same tank with alpha = 0 (plain WCSPH without its cure): nothing damps the release transient,
    it grows, and a particle is thrown over the tank's side before the 100 periods end (measured: at
    t = 8.1 s with the walls' fixed masses)."""
    solver = _settled_tank("wcsph", alpha=0.0)
    with pytest.raises(SimulationError, match="left the domain|NaN|time step|faster than the sound speed"):
        solver.run(solver.state.time + _periods(solver, 100))
