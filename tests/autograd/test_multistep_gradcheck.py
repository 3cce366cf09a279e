"""Whole runs are differentiable: float64 torch.autograd.gradcheck through 10 solver steps (5 for the
exhaustive check), with the neighbour list rebuilt at every step, w.r.t. positions, velocities and a
physical parameter (nu, c0 or sigma).

Set-up shared by every test (`Run`):
- the step: `Solver.advance(state, dt)` in a loop from the solver's initial state, the solver built
  inside the checked function from the inputs (as `_one_step` of test_step_gradcheck.py does);
- dt: half the solver's own adaptive step at the start, dt = 0.5 solver.timestep(state), fixed for all
  perturbed evaluations. `AdaptiveTimeStep` returns min(0.25 h / (c0 + |v|max), 0.25 sqrt(h / |a|max),
  0.125 h^2 / nu): the acoustic limit, CFL 0.25 already included, is the smallest in every case here,
  so dt = 0.125 h / (c0 + |v|max), i.e. 0.097-0.114 h / c0 (each test asserts the ratio it documents);
- skin = 0: `NeighbourList` rebuilds whenever any particle has moved at all (displacement > skin / 2 = 0),
  so every evaluation (the initial one and one per step) builds a new pair list; each test asserts
  n_builds = steps + 1, that the pair set at the end differs from the one at the start, and that the
  particles moved a noticeable fraction of dx (random speeds of about c0 / 10);
- outputs: the final x, v and rho / rho0 (O(1) outputs keep the finite differences accurate).

Tolerances (measured): the central differences (eps = 1e-7) carry a round-off of about
1e-16 / 1e-7 = 1e-9 per O(1) output. Full Jacobian (7 x 7 box, 5 steps, 245 x 197 entries, |J| <= 1.5):
largest error 6.1e-9, so FULL_ATOL = 2e-8, FULL_RTOL = 1e-7 (it fails at atol 3e-9). Fast mode compares
v^T J_analytical u with v^T J_numerical u for random unit u, v and scales atol by sum(u) sum(v), so atol
keeps its per-entry meaning: the largest |difference| / (sum(u) sum(v)) over four projections was
1.2e-9 (surface tension; 1.7e-10 to 8.5e-10 in the other cases), so FAST_ATOL = 5e-9, FAST_RTOL = 1e-7.

Fast mode (random projections of the Jacobian, 3-6 s a test) for the coverage tests; the exhaustive
Jacobian (every entry, ~45 s) for delta_sph only, marked slow. A failing fast check recomputes the full
Jacobians for its message (1-2 min).

Non-differentiable spots found (inputs chosen away from them, tolerances not loosened):
- scheme riemann (MUSCL) on a tank started on its lattice: the hydrostatic pressure is linear in y and
  the renormalised gradient is exact for linear fields, so every fluid pair's reconstructed slope equals
  its pair difference (ratio 1.0 to round-off) and the van Leer limiter sits exactly on its cap
  (`riemann.limit`: |2ab / (a + b)| > |b| ties at a = b, one-sided derivatives 1/2 and 0): gradcheck
  fails there (abs error 2.4e-4); the fluid particles are jittered by 0.2 dx here;
- surface tension: Morris's reliable-normal threshold |n| > 0.01 / h (`unit_normal`) switches the force
  of a particle on discontinuously; the test asserts no particle comes within a factor 1.25 of it;
- delta_plus_sph shifting: the cap |dr| <= 0.1 dx and the free-surface eigenvalue thresholds (0.4,
  0.6, 0.75) are kinks; the test asserts every shift stays below half the cap (the smallest eigenvalue
  of the moment matrix, measured, stays >= 0.93 in the periodic box).
"""
import pytest
import torch

from helpers import periodic_box
from torchsph.corrections import LEVELS
from torchsph.neighbours import find_pairs
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind

EPS = 1e-7
FAST_ATOL, FAST_RTOL = 5e-9, 1e-7
FULL_ATOL, FULL_RTOL = 2e-8, 1e-7
STEPS = 10


class Run:
    """`steps` solver steps from a scene as a function (x, v, parameter) -> (x, v, rho / rho0) at the end.

    The scene's x and v are the values at which gradcheck evaluates; `param` names the physics
    parameter that is the third input (given to the solver as physics={param: value})."""

    def __init__(self, scene, scheme, param, value, steps=STEPS, physics=None, rho0=1000.0, **solver_kw):
        self.scene, self.scheme, self.param, self.steps = scene, scheme, param, steps
        self.physics, self.rho0, self.solver_kw = dict(physics or {}), rho0, solver_kw
        self.x0, self.v0 = scene.fields["x"].clone(), scene.fields["v"].clone()
        self.value = torch.tensor(value, dtype=torch.float64)
        solver = self.solver(self.x0, self.v0, self.value)
        limits = solver.timestep.limits(solver.state)
        assert min(limits, key=limits.get) == "acoustic", limits
        self.dt = 0.5 * solver.timestep(solver.state)  # half the CFL step (CFL 0.25 included)
        self.dt_over_acoustic = self.dt * float(solver.physics.fluid.c0) / solver.h  # dt / (h / c0)

    def solver(self, x, v, p) -> Solver:
        self.scene.fields["x"], self.scene.fields["v"] = x, v
        return Solver(self.scene, scheme=self.scheme, skin=0.0, physics={**self.physics, self.param: p},
                      **self.solver_kw)

    def states(self, x, v, p):
        """(solver, [initial state, state after each step])."""
        solver = self.solver(x, v, p)
        states = [solver.state]
        for _ in range(self.steps):
            states.append(solver.advance(states[-1], self.dt))
        return solver, states

    def __call__(self, x, v, p):
        _, states = self.states(x, v, p)
        end = states[-1]
        return end["x"], end["v"], end["rho"] / self.rho0

    def inputs(self):
        return (self.x0.clone().requires_grad_(True), self.v0.clone().requires_grad_(True),
                self.value.clone().requires_grad_(True))

    def check_rebuilt(self, min_move=0.05):
        """Asserts the pair list was rebuilt at every evaluation and changed between the first and the
        last step, and that the fluid moved at least min_move dx; returns (solver, states) of that run."""
        with torch.no_grad():
            solver, states = self.states(self.x0, self.v0, self.value)
        assert solver.neighbours.n_builds == self.steps + 1
        first, last = (find_pairs(s["x"], solver.neighbours.radius, solver.box, solver.neighbours.links)
                       for s in (states[0], states[-1]))
        changed = set(zip(first.i.tolist(), first.j.tolist())) ^ set(zip(last.i.tolist(), last.j.tolist()))
        assert len(changed) > 0, "the pair list did not change within the steps"
        fluid = states[0].is_kind(Kind.FLUID)
        moved = solver.box.minimum_image(states[-1]["x"] - states[0]["x"])[fluid].norm(dim=-1).max()
        assert moved > min_move * self.scene.dx, float(moved / self.scene.dx)
        return solver, states

    def gradcheck(self, fast=True):
        atol, rtol = (FAST_ATOL, FAST_RTOL) if fast else (FULL_ATOL, FULL_RTOL)
        return torch.autograd.gradcheck(self, self.inputs(), eps=EPS, atol=atol, rtol=rtol, fast_mode=fast)


def _box(dim=2, n=8, speed=2.0):
    """An n^d periodic box (dx = 1 / n), jittered by 0.2 dx, random speeds up to |v| ~ c0 / 10 (c0 = 10)."""
    return periodic_box(n=n, dim=dim, jitter=0.2, speed=speed, effects=("viscosity",))


# scheme, physics overrides, differentiated parameter and its value
PERIODIC = {
    "wcsph": ("wcsph", {}, "c0", 10.0),
    "delta_sph": ("delta_sph", {}, "nu", 1e-2),
    "transport_velocity": ("transport_velocity", {}, "nu", 1e-2),
    "kgc": ("delta_sph", {"operator": "kgc"}, "nu", 1e-2),
    "cspm": ("wcsph", {"operator": "cspm"}, "c0", 10.0),
    "fpm": ("delta_sph", {"operator": "fpm"}, "nu", 1e-2),
}


@pytest.mark.parametrize("case", list(PERIODIC))
def test_gradcheck_ten_steps_periodic(case):
    """10 steps of dt = 0.5 x the CFL step (0.111 h / c0) on the 8 x 8 periodic box, pair list rebuilt
    each step (the pair set changes by ~100 of ~840 pairs; fluid moves up to 0.2 dx); fast mode.
    Schemes wcsph, delta_sph, transport_velocity, and the corrected operators kgc, cspm, fpm (all
    particles keep the operator asked for: no fallback). Inputs x, v and nu (c0 for wcsph and cspm).
    Measured: 2-5 s each."""
    scheme, physics, param, value = PERIODIC[case]
    run = Run(_box(), scheme, param, value, physics=physics)
    assert abs(run.dt_over_acoustic - 0.111) < 0.001, run.dt_over_acoustic
    _, states = run.check_rebuilt(min_move=0.15)
    if "operator" in physics:
        level = LEVELS[physics["operator"]]
        assert all(bool((s["operator_level"] == level).all()) for s in states)
    assert run.gradcheck()


def test_gradcheck_ten_steps_delta_plus_shifting():
    """delta_plus_sph: delta-SPH plus particle shifting, 10 steps of dt = 0.5 x CFL (0.111 h / c0) on the
    8 x 8 periodic box, pair list rebuilt each step; inputs x, v, nu; fast mode. The shift is active at
    every step (mean |dr| >= 0.005 dx; measured 0.008-0.015 dx) and stays below half its cap of 0.1 dx
    (measured <= 0.035 dx), away from the cap's kink. Measured: ~5 s."""
    run = Run(_box(), "delta_plus_sph", "nu", 1e-2)
    assert abs(run.dt_over_acoustic - 0.111) < 0.001, run.dt_over_acoustic
    solver, states = run.check_rebuilt(min_move=0.15)
    assert any(t.name == "particle_shifting" for t in solver.terms)
    dx = run.scene.dx
    for s in states:
        size = s["shift"].norm(dim=-1)
        assert size.mean() > 0.005 * dx and size.max() < 0.05 * dx, (float(size.mean() / dx), float(size.max() / dx))
    assert run.gradcheck()


def test_gradcheck_ten_steps_surface_tension():
    """CSF surface tension (effect surface_tension, Morris 2000): the droplet scene at dx = 1/8 (a 4 x 4
    drop in an 8 x 8 periodic box, colour 1 inside), jittered by 0.2 dx, random speeds up to 1.5 U
    (U = sqrt(sigma / (rho0 R)) = c0 / 10); scheme wcsph, 10 steps of dt = 0.5 x CFL (0.114 h / c0),
    pair list rebuilt each step; inputs x, v and sigma; fast mode. Every particle stays clear of the
    reliable-normal threshold |n| = 0.01 / h, where the force switches on discontinuously (measured:
    |n| h / 0.01 <= 0.022 or >= 1.59); at least 50 of the 64 particles carry a curvature. Measured: ~3 s."""
    scene = make_scene("droplet", dx=0.125)
    gen = torch.Generator().manual_seed(0)
    x = scene.fields["x"]
    scene.fields["x"] = x + 0.2 * scene.dx * (torch.rand(x.shape, generator=gen, dtype=x.dtype) - 0.5)
    scene.fields["v"] = 3.0 * (torch.rand(x.shape, generator=gen, dtype=x.dtype) - 0.5)
    assert scene.fields["colour"].sum() == 16 and 3.0 / 2 ** 0.5 < 1.5 * scene.scales["U"]
    run = Run(scene, "wcsph", "sigma", 1.0, rho0=1.0)
    assert abs(run.dt_over_acoustic - 0.114) < 0.001, run.dt_over_acoustic
    solver, states = run.check_rebuilt(min_move=0.1)
    threshold = 0.01 / solver.h
    for s in states:
        ratio = s["colour_gradient"].norm(dim=-1) / threshold
        assert bool(((ratio < 0.8) | (ratio > 1.25)).all()), ratio
        assert int((s["curvature"] != 0).sum()) >= 50
    assert run.gradcheck()


def test_gradcheck_ten_steps_riemann_walls():
    """Scheme riemann (MUSCL Riemann fluxes, one-sided Riemann walls) in the smallest walled tank
    (hydrostatic_tank, dx = 0.25, depth 0.5, width 0.75: 6 fluid and 39 wall particles) under gravity;
    fluid jittered by 0.2 dx (on the lattice the van Leer limiter sits on its cap: see the module
    docstring) with random speeds 2 m/s (c0 = 22 m/s); 10 steps of dt = 0.5 x CFL (0.114 h / c0), pair
    list rebuilt each step; inputs x, v (all particles) and c0 (equation of state and Riemann solver);
    fast mode. Measured: ~3 s."""
    scene = make_scene("hydrostatic_tank", dx=0.25, depth=0.5, width=0.75)
    fluid = (scene.kind == Kind.FLUID).unsqueeze(-1)
    assert int(fluid.sum()) == 6
    gen = torch.Generator().manual_seed(1)
    x = scene.fields["x"]
    scene.fields["x"] = x + 0.2 * scene.dx * (torch.rand(x.shape, generator=gen, dtype=x.dtype) - 0.5) * fluid
    scene.fields["v"] = 2.0 * torch.randn(x.shape, generator=gen, dtype=x.dtype) * fluid
    run = Run(scene, "riemann", "c0", scene.fluid.c0)
    assert abs(run.dt_over_acoustic - 0.097) < 0.001, run.dt_over_acoustic
    solver, states = run.check_rebuilt(min_move=0.1)
    assert {"riemann_flux_muscl", "riemann_wall_muscl"} <= {t.name for t in solver.terms}
    assert "wall_pressure" not in {t.name for t in solver.terms}
    assert run.gradcheck()


def test_gradcheck_ten_steps_3d():
    """3-D: a 5 x 5 x 5 periodic box (h = 1.2 dx, so that the support 2.4 dx fits the minimum image),
    delta_sph, 10 steps of dt = 0.5 x CFL (0.109 h / c0), pair list rebuilt each step; inputs x, v, nu;
    fast mode. Measured: ~5 s."""
    run = Run(_box(dim=3, n=5), "delta_sph", "nu", 1e-2, h_over_dx=1.2)
    assert abs(run.dt_over_acoustic - 0.109) < 0.001, run.dt_over_acoustic
    run.check_rebuilt(min_move=0.15)
    assert run.gradcheck()


@pytest.mark.slow
def test_gradcheck_five_steps_full_jacobian():
    """The exhaustive check (every Jacobian entry, fast_mode=False) for delta_sph: 5 steps of
    dt = 0.5 x CFL (0.111 h / c0) on a 7 x 7 periodic box, pair list rebuilt each step; inputs x, v, nu
    (197 numbers), outputs x, v, rho / rho0 (245). Measured: ~45 s."""
    run = Run(_box(n=7), "delta_sph", "nu", 1e-2, steps=5)
    assert abs(run.dt_over_acoustic - 0.111) < 0.001, run.dt_over_acoustic
    run.check_rebuilt(min_move=0.05)
    assert run.gradcheck(fast=False)


@pytest.mark.filterwarnings("error:Converting a tensor with requires_grad=True to a scalar")
def test_transport_velocity_gradient_wrt_c0():
    """transport_velocity, 10 steps of dt = 0.5 x CFL on the 8 x 8 periodic box: d(w . outputs)/dc0 by
    autograd against a central difference (eps = 1e-7 c0, w fixed random weights), to 1e-6 relative. The
    default p_b = 5 rho0 c0^2 was once stored as a float, detached from c0 (then: autograd -0.1975, finite
    difference -0.1750; the same check on wcsph agrees to 1e-8). ~1 s."""
    run = Run(_box(), "transport_velocity", "c0", 10.0)
    gen = torch.Generator().manual_seed(0)
    weights = [torch.rand(t.shape, generator=gen, dtype=t.dtype) for t in run(run.x0, run.v0, run.value)]

    def projected(c0):
        return sum((out * w).sum() for out, w in zip(run(run.x0, run.v0, c0), weights))

    c0 = run.value.clone().requires_grad_(True)
    (grad,) = torch.autograd.grad(projected(c0), c0)
    step = EPS * float(run.value)
    with torch.no_grad():
        fd = (projected(run.value + step) - projected(run.value - step)) / (2 * step)
    assert abs(float(grad) - float(fd)) <= 1e-6 * abs(float(fd)), (float(grad), float(fd))
