"""The Taylor-Green scene's initial fields (the pressure that balances the vortex) and its two starts,
the lattice and the relaxed particle set (torchsph.scenes.relax)."""
import math

import pytest
import torch

from torchsph.eos import Tait
from torchsph.scenes import make_scene
from torchsph.scenes.relax import relaxed_lattice
from torchsph.solver import Solver

DX = 0.04


def grid(field, n):
    """A lattice field (N, ...) as an (n, n, ...) grid, x the first axis (scenes.geometry.lattice)."""
    return field.reshape(n, n, *field.shape[1:])


def ddx(f, axis, dx):
    """Central difference on the periodic grid."""
    return (torch.roll(f, -1, dims=axis) - torch.roll(f, 1, dims=axis)) / (2.0 * dx)


def test_the_initial_pressure_balances_the_convective_term():
    """Steady Euler balance of the vortex: grad p = -rho (u . grad) u, checked by central differences of
    the scene's fields on its lattice (differencing error 3 % at L/dx = 25; p with the wrong sign misses by 200 %)."""
    scene = make_scene("taylor_green", dx=DX, background_pressure=0.0)
    n = round(scene.scales["L"] / DX)
    rho0, c0 = scene.fluid.rho0, scene.fluid.c0
    p = grid(Tait(rho0, c0).pressure(scene.fields["rho"]), n)
    u = grid(scene.fields["v"], n)
    grad_p = torch.stack([ddx(p, 0, DX), ddx(p, 1, DX)], dim=-1)
    convective = u[..., :1] * ddx(u, 0, DX) + u[..., 1:] * ddx(u, 1, DX)  # (u . grad) u
    balance = grad_p + rho0 * convective
    scale = rho0 * convective.abs().max()  # rho0 U^2 k / 2
    assert float(scale) == pytest.approx(0.5 * rho0 * 2.0 * math.pi, rel=0.02)
    assert float(balance.abs().max() / scale) < 0.06  # measured 0.031
    # the masses carry the same pressure field into a summation density: m = rho dx^2
    torch.testing.assert_close(scene.fields["m"], scene.fields["rho"] * DX ** 2, rtol=1e-14, atol=0)


def test_the_sph_pressure_force_drives_the_analytic_acceleration():
    """At t = 0 the inviscid vortex is steady, so its particles accelerate as Du/Dt = (u . grad) u =
    -grad p / rho; the SPH rate of the scene's initial state (delta-SPH, nu = 0) matches it to 11 % of its
    amplitude U^2 k / 2 at L/dx = 25 (the kernel's smoothing of the pressure wave, wavelength 12.5 dx);
    the opposite pressure would miss by twice the amplitude."""
    scene = make_scene("taylor_green", dx=DX)
    solver = Solver(scene, scheme="delta_sph", dtype=torch.float64, physics={"nu": 0.0, "alpha": 0.0, "alpha_delta": 0.0})
    x, u = scene.fields["x"], scene.fields["v"]
    k = 2.0 * math.pi / scene.scales["L"]
    exact = 0.5 * k * torch.stack([-torch.sin(2 * k * x[:, 0]), -torch.sin(2 * k * x[:, 1])], dim=-1)  # (u . grad) u
    n = round(scene.scales["L"] / DX)
    fd = grid(u, n)[..., :1] * ddx(grid(u, n), 0, DX) + grid(u, n)[..., 1:] * ddx(grid(u, n), 1, DX)
    torch.testing.assert_close(fd.reshape(-1, 2), exact, rtol=0, atol=0.02 * k)  # the formula above
    err = (solver.state["dv"] - exact).norm(dim=-1).max() / (0.5 * k)
    assert float(err) < 0.2, float(err)


def test_the_relaxed_start_is_deterministic_and_leaves_the_global_rng_alone():
    before = torch.get_rng_state()
    a = relaxed_lattice([0.0, 0.0], [1.0, 1.0], 0.1, seed=3, settle=20.0)
    assert torch.equal(torch.get_rng_state(), before)
    b = relaxed_lattice([0.0, 0.0], [1.0, 1.0], 0.1, seed=3, settle=20.0)
    c = relaxed_lattice([0.0, 0.0], [1.0, 1.0], 0.1, seed=4, settle=20.0)
    assert torch.equal(a, b) and not torch.allclose(a, c)
    assert a.shape == (100, 2) and bool(((a >= 0.0) & (a < 1.0)).all())


def test_the_scene_samples_the_vortex_on_the_relaxed_set():
    scene = make_scene("taylor_green", dx=0.1, start="relaxed", relax_seed=1)
    x = scene.fields["x"]
    assert torch.equal(x, relaxed_lattice([0.0, 0.0], [1.0, 1.0], 0.1, seed=1))
    k = 2.0 * math.pi
    torch.testing.assert_close(scene.fields["v"], torch.stack(
        [-torch.cos(k * x[:, 0]) * torch.sin(k * x[:, 1]), torch.sin(k * x[:, 0]) * torch.cos(k * x[:, 1])], dim=-1))
    p = -0.25 * (torch.cos(2 * k * x[:, 0]) + torch.cos(2 * k * x[:, 1]))
    torch.testing.assert_close(scene.fields["rho"], Tait(1.0, 10.0).density(p))
    torch.testing.assert_close(scene.fields["m"], scene.fields["rho"] * 0.01)
    with pytest.raises(ValueError, match="start"):
        make_scene("taylor_green", dx=0.1, start="glass")


def test_the_relaxed_start_is_a_scene_option_of_the_command_line():
    from torchsph.cli import validate
    from torchsph.run import build
    cfg = validate(["scene=taylor_green", "scene.dx=0.1", "scene.start=relaxed", "scene.relax_seed=2",
                    "scheme=transport_velocity", "dtype=float64"])
    assert cfg["scene"]["start"] == "relaxed" and cfg["scene"]["relax_seed"] == 2
    solver = build(cfg)
    assert torch.equal(solver.scene.fields["x"], relaxed_lattice([0.0, 0.0], [1.0, 1.0], 0.1, seed=2))
    assert validate(["scene=taylor_green"])["scene"]["start"] == "lattice"
