"""Riemann SPH pieces: the acoustic solver and its limiter, MUSCL reconstruction, Toro's exact
ideal-gas solver, the energy rate in the integrator, and the riemann schemes' terms."""
import pytest
import torch

from helpers import periodic_box
from torchsph import riemann
from torchsph.eos import IdealGas
from torchsph.integrators import KickDriftKick
from torchsph.kernels import get_kernel
from torchsph.neighbours import Box, find_pairs
from torchsph.operators import PairCache, dot
from torchsph.scenes import make_scene
from torchsph.scenes.geometry import lattice
from torchsph.solver import Solver
from torchsph.state import Kind, State
from torchsph.terms import Muscl, PrimitiveGradients

F64 = torch.float64


def _random_states(n=200, seed=0):
    gen = torch.Generator().manual_seed(seed)
    r = lambda lo, hi: lo + (hi - lo) * torch.rand(n, generator=gen, dtype=F64)  # noqa: E731
    return r(900.0, 1100.0), r(-2.0, 2.0), r(-1e4, 1e4), r(900.0, 1100.0), r(-2.0, 2.0), r(-1e4, 1e4)


# ---- acoustic solver ----

def test_plain_acoustic_solver_is_the_exact_linear_solution():
    rho_l, u_l, p_l, rho_r, u_r, p_r = _random_states()
    c = 30.0
    p, u = riemann.acoustic(rho_l, u_l, p_l, rho_r, u_r, p_r, c, eta=None)
    z = 0.5 * (rho_l + rho_r) * c
    # the Riemann invariants of linear acoustics, p + Z u (from the left) and p - Z u (from the right)
    torch.testing.assert_close(p + z * u, p_l + z * u_l, rtol=1e-13, atol=1e-8)
    torch.testing.assert_close(p - z * u, p_r - z * u_r, rtol=1e-13, atol=1e-8)


def test_acoustic_solver_matches_the_exact_gas_solution_for_small_jumps():
    """For jumps eps the exact nonlinear Riemann solution differs from the acoustic one by O(eps^2)."""
    gamma, rho0, p0 = 1.4, 1.0, 1.0
    c0 = (gamma * p0 / rho0) ** 0.5
    errors = []
    for eps in (1e-2, 1e-3):
        states = (torch.tensor(rho0 * (1 + eps), dtype=F64), torch.tensor(0.3 * eps * c0, dtype=F64),
                  torch.tensor(p0 * (1 + 2 * eps), dtype=F64), torch.tensor(rho0, dtype=F64),
                  torch.tensor(-0.5 * eps * c0, dtype=F64), torch.tensor(p0 * (1 - eps), dtype=F64))
        pa, ua = riemann.acoustic(*states, c0, eta=None)
        pe, ue = riemann.star_state(*states, gamma)
        errors.append(max(abs(pa - pe).item() / (eps * p0), abs(ua - ue).item() / (eps * c0)))
    assert errors[0] < 0.05 and errors[1] < 0.005  # relative error ~ eps: second order in the jump
    assert errors[1] < 0.2 * errors[0]


@pytest.mark.parametrize("solver", ["acoustic", "limited", "exact_gas"])
def test_equal_states_give_the_state_and_mirrored_states_the_mirror(solver):
    gen = torch.Generator().manual_seed(1)
    rho = 0.5 + torch.rand(50, generator=gen, dtype=F64)
    u = torch.randn(50, generator=gen, dtype=F64) * 0.1
    p = 0.5 + torch.rand(50, generator=gen, dtype=F64)
    solve = {"acoustic": lambda *s: riemann.acoustic(*s, 2.0, eta=None),
             "limited": lambda *s: riemann.acoustic(*s, 2.0, eta=3.0),
             "exact_gas": lambda *s: riemann.star_state(*s, 1.4)}[solver]
    p_star, u_star = solve(rho, u, p, rho, u, p)
    torch.testing.assert_close(p_star, p, rtol=1e-12, atol=0)
    torch.testing.assert_close(u_star, u, rtol=1e-12, atol=1e-14)
    # left and right swapped and velocities reversed: the same pressure, the opposite velocity
    rho2, u2, p2 = rho.flip(0), u.flip(0) - 0.05, p.flip(0)
    pa, ua = solve(rho, u, p, rho2, u2, p2)
    pb, ub = solve(rho2, -u2, p2, rho, -u, p)
    torch.testing.assert_close(pa, pb, rtol=1e-12, atol=1e-14)
    torch.testing.assert_close(ua, -ub, rtol=1e-12, atol=1e-14)


def test_limiter_removes_dissipation_between_separating_particles():
    rho_l, u_l, p_l, rho_r, u_r, p_r = _random_states()
    c = 30.0
    p, u = riemann.acoustic(rho_l, u_l, p_l, rho_r, u_r, p_r, c, eta=3.0)
    p_plain, u_plain = riemann.acoustic(rho_l, u_l, p_l, rho_r, u_r, p_r, c, eta=None)
    apart, du = u_l < u_r, u_l - u_r
    torch.testing.assert_close(p[apart], 0.5 * (p_l + p_r)[apart], rtol=1e-14, atol=0)  # no dissipation
    torch.testing.assert_close(u, u_plain, rtol=0, atol=0)  # u* is not limited (Zhang et al. 2017)
    # approaching: beta = 3 (u_L - u_R) < c here, so the dissipation is limited but positive
    near = ~apart
    extra = p[near] - 0.5 * (p_l + p_r)[near]
    assert (extra > 0).all() and (extra < p_plain[near] - 0.5 * (p_l + p_r)[near]).all()
    torch.testing.assert_close(extra, 1.5 * 0.5 * (rho_l + rho_r)[near] * du[near] ** 2, rtol=1e-12, atol=1e-9)
    # strong compression (3 du > c): the full acoustic dissipation
    p_hard, _ = riemann.acoustic(rho_l, u_l + 20.0, p_l, rho_r, u_r - 20.0, p_r, c, eta=3.0)
    p_full, _ = riemann.acoustic(rho_l, u_l + 20.0, p_l, rho_r, u_r - 20.0, p_r, c, eta=None)
    torch.testing.assert_close(p_hard, p_full, rtol=1e-14, atol=0)


# ---- MUSCL ----

@pytest.mark.parametrize("limiter", ["van_leer", "minmod"])
def test_muscl_reproduces_linear_profiles_exactly(limiter):
    gen = torch.Generator().manual_seed(2)
    x_i, x_j = torch.rand(100, 2, generator=gen, dtype=F64), torch.rand(100, 2, generator=gen, dtype=F64)
    grad = torch.tensor([3.0, -1.5], dtype=F64)
    f = lambda x: 2.0 + x @ grad  # noqa: E731
    slope = (x_j - x_i) @ grad
    f_l, f_r = riemann.muscl(f(x_i), f(x_j), slope, slope, limiter)
    mid = f(0.5 * (x_i + x_j))
    torch.testing.assert_close(f_l, mid, rtol=1e-14, atol=1e-14)
    torch.testing.assert_close(f_r, mid, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("limiter", ["van_leer", "minmod"])
def test_muscl_creates_no_new_extrema(limiter):
    gen = torch.Generator().manual_seed(3)
    f_i, f_j = torch.randn(2000, generator=gen, dtype=F64), torch.randn(2000, generator=gen, dtype=F64)
    s_i, s_j = 3 * torch.randn(2000, generator=gen, dtype=F64), 3 * torch.randn(2000, generator=gen, dtype=F64)
    f_l, f_r = riemann.muscl(f_i, f_j, s_i, s_j, limiter)
    # f_i, f_L, f_R, f_j monotone along the pair: no value outside [f_i, f_j], no added variation
    sign, tol = torch.sign(f_j - f_i), 1e-14  # both capped at the pair mean: equal up to round-off
    assert ((f_l - f_i) * sign >= 0).all() and ((f_j - f_r) * sign >= 0).all()
    assert ((f_r - f_l) * sign >= -tol).all()
    tv = (f_l - f_i).abs() + (f_r - f_l).abs() + (f_j - f_r).abs()
    torch.testing.assert_close(tv, (f_j - f_i).abs(), rtol=1e-12, atol=1e-12)
    # a particle slope against the pair difference (an extremum) gives that side a zero slope
    against = s_i * (f_j - f_i) < 0
    assert against.any() and (f_l[against] == f_i[against]).all()


def test_muscl_with_particle_gradients_is_exact_for_linear_fields_on_disorder():
    """PrimitiveGradients (renormalised, fluid neighbours) + Muscl: midpoint states of linear rho, p
    and v fields are exact on a jittered lattice."""
    gen = torch.Generator().manual_seed(4)
    dx, dim = 0.1, 2
    x = lattice([0.0] * dim, [1.0] * dim, dx)
    x = x + 0.25 * dx * (torch.rand(x.shape, generator=gen, dtype=F64) - 0.5)
    a = torch.tensor([0.7, -0.4], dtype=F64)
    jac = torch.tensor([[0.5, -1.0], [2.0, 0.25]], dtype=F64)
    fields = {"x": x, "rho": 1000.0 + 10 * x @ a, "p": 50.0 - 20 * x @ a.flip(0), "v": x @ jac.T,
              "m": torch.full((x.shape[0],), 1000.0 * dx ** dim, dtype=F64)}
    state = State(fields, torch.full((x.shape[0],), int(Kind.FLUID), dtype=torch.long))
    kern, h = get_kernel("wendland", dim), 1.5 * dx
    cache = PairCache(find_pairs(x, kern.support(h), Box.from_bounds([0.0] * dim, [1.0] * dim, dtype=F64)),
                      state, kern, h)
    grads = PrimitiveGradients()(state, cache)
    torch.testing.assert_close(grads["grad_v"], jac.expand(x.shape[0], 2, 2), rtol=0, atol=1e-10)
    state = state.replace(fields=grads)
    cache.refresh(state, list(grads))
    rij, r = cache.pairs.rij, cache.pairs.r
    e = -rij / r.unsqueeze(-1)
    (v_i, v_j), (rho_i, rho_j), (p_i, p_j) = cache.gather("v"), cache.gather("rho"), cache.gather("p")
    left, right = Muscl("van_leer")(cache, e, (rho_i, rho_j), (dot(v_i, e), dot(v_j, e)), (p_i, p_j))
    mid = 0.5 * (x[cache.pairs.i] + x[cache.pairs.j])
    exact = (1000.0 + 10 * mid @ a, dot(mid @ jac.T, e), 50.0 - 20 * mid @ a.flip(0))
    for lv, rv, ev in zip(left, right, exact):
        torch.testing.assert_close(lv, ev, rtol=0, atol=1e-9)
        torch.testing.assert_close(rv, ev, rtol=0, atol=1e-9)


# ---- exact ideal-gas solver ----

@pytest.mark.parametrize("states, p_star, u_star", [
    ((1.0, 0.0, 1.0, 0.125, 0.0, 0.1), 0.30313, 0.92745),  # Sod; Toro 2009 test 1
    ((1.0, -2.0, 0.4, 1.0, 2.0, 0.4), 0.00189, 0.0),  # Toro test 2 (123 problem)
    ((1.0, 0.0, 1000.0, 1.0, 0.0, 0.01), 460.894, 19.5975),  # Toro test 3
    ((5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950), 1691.64, 8.68975),  # Toro test 5
])
def test_exact_solver_reproduces_published_star_states(states, p_star, u_star):
    p, u = riemann.star_state(*(torch.tensor(s, dtype=F64) for s in states), 1.4)
    assert abs(p.item() - p_star) <= 1e-4 * max(1.0, p_star)
    assert abs(u.item() - u_star) <= 1e-4 * max(1.0, abs(u_star))


def test_exact_sod_profile():
    """Sod at t = 0.2: star densities 0.42632 / 0.26557, shock at x = 0.5 + 1.75216 t, rarefaction
    head at 0.5 - c_L t, and the fan's isentropic relations."""
    t = 0.2
    x = torch.tensor([0.1, 0.5 - 1.1832 * t - 1e-3, 0.4, 0.6, 0.8, 0.5 + 1.75216 * t - 1e-3,
                      0.5 + 1.75216 * t + 1e-3, 0.95], dtype=F64)
    rho, u, p = riemann.sample((x - 0.5) / t, 1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 1.4)
    assert rho[0] == 1.0 and rho[1] == 1.0 and u[1] == 0.0 and rho[-1] == 0.125 and p[-1] == 0.1
    assert abs(rho[3].item() - 0.42632) < 1e-4 and abs(rho[4].item() - 0.26557) < 1e-4
    assert abs(rho[5].item() - 0.26557) < 1e-4 and rho[6] == 0.125
    assert abs(u[4].item() - 0.92745) < 1e-4 and abs(p[4].item() - 0.30313) < 1e-4
    # in the fan (x = 0.4): isentropic, and u + 2c/(gamma - 1) is the left state's invariant
    c = (1.4 * p[2] / rho[2]).sqrt()
    assert abs((p[2] / rho[2] ** 1.4).item() - 1.0) < 1e-12
    assert abs((u[2] + 5.0 * c).item() - 5.0 * 1.4 ** 0.5) < 1e-12


def test_ideal_gas_equation_of_state():
    eos = IdealGas(1.4)
    rho, p = torch.tensor([1.0, 0.125], dtype=F64), torch.tensor([1.0, 0.1], dtype=F64)
    e = eos.energy(rho, p)
    torch.testing.assert_close(e, torch.tensor([2.5, 2.0], dtype=F64))
    torch.testing.assert_close(eos.pressure(rho, e), p, rtol=1e-15, atol=0)
    torch.testing.assert_close(eos.sound_speed(rho, p), (1.4 * p / rho).sqrt())
    assert eos.reads == ("rho", "e") and not eos.barotropic
    with pytest.raises(ValueError, match="no density"):
        eos.density(p)


# ---- integrator and schemes ----

def test_energy_rate_advances_energy_like_density():
    x = torch.zeros(3, 1, dtype=F64)
    kind = torch.tensor([0, 0, 1])
    state = State({"x": x, "v": torch.zeros_like(x), "rho": torch.ones(3, dtype=F64), "e": torch.ones(3, dtype=F64),
                   "dv": torch.zeros_like(x), "drho": torch.tensor([1.0, 2.0, 3.0], dtype=F64),
                   "de": torch.tensor([1.0, 2.0, 3.0], dtype=F64)}, kind)
    out = KickDriftKick().step(state, 0.1, lambda s: s)  # rates stay the same
    assert torch.equal(out["e"], out["rho"])  # same arithmetic as rho, bit for bit
    torch.testing.assert_close(out["e"], torch.tensor([1.1, 1.2, 1.0], dtype=F64))  # walls keep e


def test_riemann_terms_replace_the_plain_ones():
    solver = Solver(make_scene("dam_break_2d", dx=0.2), scheme="riemann")
    names = [t.name for t in solver.terms]
    assert names == ["equation_of_state", "primitive_gradients", "gravity", "splash_tension_release", "riemann_flux_muscl",
                     "riemann_wall_muscl"]
    first = Solver(make_scene("dam_break_2d", dx=0.2), scheme="riemann_first_order")
    assert [t.name for t in first.terms] == ["equation_of_state", "gravity", "splash_tension_release", "riemann_flux",
                                            "riemann_wall"]
    assert "grad_p" not in first.state and "e" not in first.state and "de" not in first.state
    gas = Solver(make_scene("sod_shock_tube", dx=0.02), scheme="riemann", kernel="quintic", h_over_dx=2.5)
    assert {"e", "de", "grad_p", "grad_v"} <= set(gas.state.fields)
    assert "thermal_energy" not in [t.name for t in gas.terms]


def test_muscl_walls_leave_a_resting_tank_without_spurious_compression():
    """Fluid pairs reconstructed to their midpoints see no hydrostatic pressure jump; the MUSCL wall
    reconstructs the same way, so the bottom of a resting tank gets no pressure-driven compression
    (first-order walls under MUSCL pairs compressed it until the bottom pressure was 21 % high)."""
    rates = {}
    for scheme in ("riemann", "riemann_first_order"):
        state = Solver(make_scene("hydrostatic_tank", dx=0.1), scheme=scheme).state
        fluid = state.is_kind(Kind.FLUID)
        deep = fluid & (state["x"][:, 1] < 0.8)  # below the free-surface layers
        rates[scheme] = state["drho"][deep].abs().mean().item()
    assert rates["riemann"] < 0.25 * rates["riemann_first_order"], rates


def _sliding_slab(speed: float = 1.0):
    """Water between two free-slip plates (periodic along x, no gravity, no viscosity), all of it
    sliding along them at `speed`: the flow is an exact steady state."""
    scene = make_scene("poiseuille", dx=0.1, width=1.0, force=0.0, c0=10.0 * speed)
    scene.effects, scene.physics = (), {**scene.physics, "slip": "free_slip", "nu": 0.0}
    fluid = (scene.kind == Kind.FLUID).unsqueeze(-1)
    scene.fields["v"] = torch.where(fluid, torch.tensor([speed, 0.0], dtype=F64), 0.0)
    return scene


@pytest.mark.parametrize("scheme", ["riemann", "riemann_first_order"])
def test_riemann_walls_do_not_brake_a_flow_sliding_along_them(scheme):
    """The one-sided wall problem is posed along the wall normal, so fluid sliding along a flat
    free-slip wall sees no impact and keeps its speed. Posed along e_fw (the pair direction) it saw
    2 v . e_fw towards every wall particle ahead of it and the limiter's dissipation braked it
    (measured: the slab lost 19 % (MUSCL) and 20 % (first order) of its speed in 200 steps, and
    under 1e-5 with the normal). The fluid lattice passing over the wall lattice leaves a small
    vertical jitter (measured at most 1.3e-3 of the speed with MUSCL, 3.6e-2 with the pair direction)."""
    solver = Solver(_sliding_slab(), scheme=scheme, dtype=F64)
    solver.run(t_end=10.0, max_steps=200)
    fluid = solver.state.is_kind(Kind.FLUID)
    v = solver.state["v"][fluid]
    assert v[:, 0].mean().item() == pytest.approx(1.0, abs=1e-4)
    assert v[:, 1].abs().max().item() < 5e-3


def test_gas_with_adami_walls_and_muscl_alone_are_refused():
    with pytest.raises(ValueError, match="no density rho\\(p\\).*riemann"):
        Solver(make_scene("sod_shock_tube", dx=0.02), scheme="wcsph")
    scene = make_scene("hydrostatic_tank", dx=0.2)
    scene.effects = scene.effects + ("muscl",)
    with pytest.raises(ValueError, match="'muscl' reconstructs"):
        Solver(scene, scheme="wcsph")


@pytest.mark.parametrize("scheme", ["riemann", "riemann_first_order"])
def test_riemann_conserves_momentum_to_round_off(scheme):
    solver = Solver(periodic_box(n=8, dim=2), scheme=scheme)
    p0 = solver.totals()["momentum"]
    scale = (solver.state["m"].unsqueeze(-1) * solver.state["v"].abs()).sum()
    solver.run(t_end=10.0, max_steps=50)
    assert (solver.totals()["momentum"] - p0).abs().max() < 1e-13 * scale
    assert solver.state["v"].std() > 0.01


def test_riemann_gas_conserves_total_energy():
    """Kinetic plus internal energy: the pair energy rates balance the pair work exactly, so only the
    time integration drifts (second order in dt)."""
    scene = periodic_box(n=10, dim=2, speed=0.2)
    scene.effects = ("energy",)
    scene.physics = {"rho0": 1000.0, "c0": 1.2, "g": [0.0, 0.0], "eos": "ideal_gas", "gamma": 1.4}
    scene.fields["e"] = torch.full_like(scene.fields["rho"], 1.0 / (1.4 * 0.4))  # sound speed 1
    drifts = []
    for cfl in (0.2, 0.1):
        solver = Solver(scene, scheme="riemann", cfl={"cfl_acoustic": cfl, "cfl_force": cfl})
        start = solver.totals()
        solver.run(t_end=0.5)
        end = solver.totals()
        # most of the kinetic energy is dissipated into heat by the Riemann solver: it must reappear as e
        assert end["kinetic"] < 0.2 * start["kinetic"]
        drifts.append(abs(end["total"] - start["total"]).item() / start["kinetic"].item())
    assert drifts[0] < 0.01 and drifts[1] < 0.5 * drifts[0]
