"""Lid-driven cavity at Re = 100 against Ghia, Ghia & Shin (1982): centreline velocities of the steady flow.

L = 1 m, U = 1 m/s, nu = U L / Re, rho0 = 1, c0 = 10 U, no gravity; the lid's wall particles carry
v = (U, 0), all walls no-slip (Adami). delta_sph with alpha_delta = 0 (the physical viscosity alone) and
the scene's background pressure rho0 U^2, at L/dx = 50. The kinetic energy levels off after about
8 L/U (it varies by 1.69 % over t = 8-10 L/U). u on x = L/2 and v on y = L/2, Shepard-interpolated over
the fluid at Ghia's interior points and averaged over the frames at t = 8, 9, 10 L/U, are within 2.05 %
(u) and 3.24 % (v) of U of Ghia's values (re-measured 2026-12-21 at a365270 and at the multi-body step,
bit-identical; the CI machine gave 0.67 % spread, 2.57 % and 2.18 % for the same code: the energy
still oscillates by 1-2 % there, and the CPUs' round-off differs over 14 600 steps). The bounds below are
1.5x this machine's figures and hold both.
Coarser runs measured the same way: L/dx = 40 4.8 % and 2.2 % (single frames up to 5.7 %); the
largest single-frame error at t = 7-12 L/U is 5.0-9.5 % at L/dx = 30 and 7.5-15 % at L/dx = 25.
delta_plus_sph is not used: its shifting, without the convective correction of the density, lets
the mean pressure of the closed cavity climb (from 1 to 16 rho0 U^2 by t = 14 L/U at L/dx = 25).
"""
import numpy as np
import pytest
import torch

from torchsph.reference import cavity_centrelines, ghia_1982_re100
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind


def test_ghia_tables_hold_the_interior_points(reference_dir):
    ghia = ghia_1982_re100(data_dir=reference_dir)
    assert ghia["u"].shape == (15, 2) and ghia["v"].shape == (15, 2)
    assert np.all(np.diff(ghia["u"][:, 0]) > 0) and np.all(np.diff(ghia["v"][:, 0]) > 0)
    # the primary vortex: u most negative below mid-height, v changes sign across the centre
    assert ghia["u"][:, 1].min() == pytest.approx(-0.2109)
    assert ghia["v"][:, 1].max() == pytest.approx(0.17527) and ghia["v"][:, 1].min() == pytest.approx(-0.24533)
    walls = ghia_1982_re100(interior=False, data_dir=reference_dir)
    assert walls["u"][-1].tolist() == [1.0, 1.0] and walls["v"][0].tolist() == [0.0, 0.0]


def test_the_lid_slides_and_drives_the_vortex():
    """Scene set-up, and a short start (L/dx = 20, t = 0.5 L/U): the lid drags the top fluid along +x."""
    scene = make_scene("lid_driven_cavity", dx=0.05)
    x, v, wall = scene.fields["x"], scene.fields["v"], scene.kind == Kind.WALL
    lid = wall & (x[:, 1] > 1.0)
    assert lid.sum() == 3 * (20 + 6)  # three layers over the whole width, the corners included
    assert torch.all(v[lid] == torch.tensor([1.0, 0.0], dtype=v.dtype)) and torch.all(v[~lid] == 0)
    assert scene.physics["slip"] == "no_slip" and scene.fluid.nu == pytest.approx(0.01)
    solver = Solver(scene, scheme="delta_sph", physics={"alpha_delta": 0.0})
    solver.run(0.5)
    st = solver.state
    fluid = st.is_kind(Kind.FLUID)
    top = fluid & (st["x"][:, 1] > 0.95)
    assert st["v"][top, 0].mean() > 0.3
    torch.testing.assert_close(st["v"][~fluid], v[~fluid])  # the walls keep their velocities
    torch.testing.assert_close(st["x"][~fluid], x[~fluid])  # and their places


@pytest.mark.slow
def test_steady_centrelines_match_ghia(reference_dir):
    """About 14 600 steps of 3 136 particles."""
    ghia = ghia_1982_re100(data_dir=reference_dir)
    solver = Solver(make_scene("lid_driven_cavity", dx=0.02), scheme="delta_sph", dtype=torch.float64,
                    physics={"alpha_delta": 0.0})
    kinetic, profiles = {}, []

    def on_frame(state):
        fluid = state.is_kind(Kind.FLUID)
        kinetic[round(state.time)] = float(0.5 * (state["m"][fluid] * state["v"][fluid].square().sum(-1)).sum())
        if state.time > 7.5:
            profiles.append(cavity_centrelines(state, solver.kernel, solver.h, 1.0, ghia["u"][:, 0], ghia["v"][:, 0]))

    solver.run(10.0, every=1.0, on_frame=on_frame)
    steady = [kinetic[t] for t in (8, 9, 10)]
    assert max(steady) / min(steady) - 1.0 < 0.0253, kinetic  # levelled off (measured 1.69 % spread)
    assert kinetic[10] > 1.4 * kinetic[1]  # after the spin-up
    assert len(profiles) == 3
    u = np.mean([p[0] for p in profiles], 0)
    v = np.mean([p[1] for p in profiles], 0)
    err_u, err_v = np.abs(u - ghia["u"][:, 1]).max(), np.abs(v - ghia["v"][:, 1]).max()
    # measured 2.05 % and 3.24 % of U: the bounds are 1.5x those
    assert err_u < 0.0307 and err_v < 0.0487, f"u {100 * err_u:.2f} %, v {100 * err_v:.2f} % of U"
