"""One solid step is differentiable (float64 gradcheck w.r.t. positions, velocities and stress): elastic,
with the plasticity effect's radial return, and with the Johnson-Cook return (whose bisection carries the
implicit-function gradient); and a plastic run that starts unstressed has a finite gradient."""
import pytest
import torch

from torchsph.scenes import make_scene
from torchsph.solver import Solver

BAR = dict(dx=0.001, length=0.004, width=0.002, poisson_ratio=0.3)  # two 4 x 2 bars: 16 particles


def _inputs(scene, stress, seed=0):
    """The scene's x, v jittered off the viscosity's kink (v_ij . r_ij = 0 inside a rigidly moving bar)
    and a random deviator of size `stress`."""
    gen = torch.Generator().manual_seed(seed)
    x, v = scene.fields["x"], scene.fields["v"]
    x = x + 0.05 * scene.dx * torch.randn(x.shape, generator=gen, dtype=x.dtype)
    v = v + torch.randn(v.shape, generator=gen, dtype=v.dtype)
    a = stress * torch.randn(x.shape[0], 2, 2, generator=gen, dtype=x.dtype)
    a = a + a.transpose(-1, -2)
    S = a - 0.5 * a.diagonal(dim1=-2, dim2=-1).sum(-1)[:, None, None] * torch.eye(2, dtype=x.dtype)
    return x, v, S


def _one_step(scene, operator, dt=2e-8):
    def step(x, v, S):  # inputs and outputs O(1) (x / dx, v, S / 1e8) for the finite differences
        scene.fields.update(x=x * scene.dx, v=v, S=S * 1e8)
        solver = Solver(scene, scheme="solid", physics={"operator": operator})
        out = solver.advance(solver.state, dt)
        extra = out["plastic_strain"] * 1e3 if "plastic_strain" in out.fields else out["rho"] / 7850.0
        return out["x"] / scene.dx, out["v"], out["S"] / 1e8, extra
    return step


@pytest.mark.parametrize("operator", ["sph", "kgc"])
@pytest.mark.parametrize("plastic", [False, True], ids=["elastic", "radial_return"])
def test_gradcheck_one_solid_step(operator, plastic):
    scene = make_scene("bar_impact_2d", **BAR, yield_stress=2e8 if plastic else None)
    x, v, S = _inputs(scene, 1e8)
    step = _one_step(scene, operator)
    if plastic:  # some particles yield in this step and some do not
        yielded = step(x / scene.dx, v, S / 1e8)[3] > 0
        assert 0 < int(yielded.sum()) < yielded.numel()
    args = tuple(t.clone().requires_grad_(True) for t in (x / scene.dx, v, S / 1e8))
    assert torch.autograd.gradcheck(step, args, eps=1e-6, atol=1e-5, rtol=1e-4)


def test_gradcheck_one_johnson_cook_step():
    """OFHC copper with damage: the plastic strain increment comes from a bisection, whose own gradient
    would be the secant's; the implicit-function gradient through the root is what gradcheck checks."""
    scene = make_scene("bar_impact_2d", **BAR, material="copper")
    x, v, S = _inputs(scene, 4e7, seed=1)
    step = _one_step(scene, "sph")
    yielded = step(x / scene.dx, v, S / 1e8)[3] > 0
    assert 0 < int(yielded.sum()) < yielded.numel()
    args = tuple(t.clone().requires_grad_(True) for t in (x / scene.dx, v, S / 1e8))
    assert torch.autograd.gradcheck(step, args, eps=1e-6, atol=1e-5, rtol=1e-4)


@pytest.mark.parametrize("material", ["steel", "copper"])
def test_a_plastic_run_from_rest_has_a_finite_gradient(material):
    """Every particle starts unstressed (S = 0, eps_p = 0), where sqrt(3 J2) and eps_p^n have infinite
    derivatives: the gradient of a three-step run's end state with respect to the impact speed is finite
    (the bars' far ends, moving rigidly, stay unstressed)."""
    scene = make_scene("bar_impact_2d", **dict(BAR, length=0.01), material=material)
    speed = torch.tensor(1.0, dtype=torch.float64, requires_grad=True)
    scene.fields["v"] = scene.fields["v"] * speed
    solver = Solver(scene, scheme="solid")
    state = solver.state
    for _ in range(3):
        state = solver.advance(state, 2e-8)
    loss = state["S"].square().sum() / 1e16 + state["v"].square().sum()
    (grad,) = torch.autograd.grad(loss, speed)
    assert torch.isfinite(grad) and float(grad) != 0.0


@pytest.mark.parametrize("principal", [(3.0, -1.0, 0.5), (2.0, 1.0, 1.0), (0.1, 0.1, 0.1), (-1.0, -1.0, 2.0)],
                         ids=["distinct", "axisymmetric", "isotropic", "repeated_compression"])
def test_the_3d_positive_part_has_its_derivative_at_repeated_principal_stresses(principal):
    """The artificial stress's sigma^+ in 3-D: gradcheck at distinct, repeated and zero principal values
    in a rotated frame (eigh's own backward is infinite at the repeated ones)."""
    from torchsph.terms.solids import positive_part

    gen = torch.Generator().manual_seed(3)
    Q, _ = torch.linalg.qr(torch.randn(3, 3, generator=gen, dtype=torch.float64))
    sigma = (Q @ torch.diag(torch.tensor(principal, dtype=torch.float64)) @ Q.T).unsqueeze(0)
    sigma.requires_grad_(True)
    assert torch.autograd.gradcheck(lambda s: positive_part(0.5 * (s + s.transpose(-1, -2))), (sigma,))


@pytest.mark.parametrize("operator", ["sph", "kgc"])
def test_gradcheck_one_stress_point_step(operator):
    """The periodic bar with stress points (terms.stress_points; 8 particles, 8 stress points), jittered so
    the stress points sit off the middle: one step w.r.t. positions, velocities and stresses."""
    scene = make_scene("bar_tension", dx=0.001, length=0.008, stress_points=True)
    gen = torch.Generator().manual_seed(2)
    n = scene.fields["x"].shape[0]
    x0 = scene.fields["x"] + 0.1 * scene.dx * torch.randn(n, 1, generator=gen, dtype=torch.float64)
    v0 = torch.randn(n, 1, generator=gen, dtype=torch.float64)
    S0 = scene.fields["S"] + 1e8 * torch.randn(n, 1, 1, generator=gen, dtype=torch.float64)

    def step(x, v, S):
        scene.fields.update(x=x * scene.dx, v=v, S=S * 1e8)
        solver = Solver(scene, scheme="solid_plain", physics={"operator": operator})
        out = solver.advance(solver.state, 2e-8)
        return out["x"] / scene.dx, out["v"], out["S"] / 1e8, out["rho"] / 7850.0

    args = tuple(t.clone().requires_grad_(True) for t in (x0 / scene.dx, v0, S0 / 1e8))
    assert torch.autograd.gradcheck(step, args, eps=1e-6, atol=1e-5, rtol=1e-4)


def _gradcheck_tl_plate(scene, seed):
    """gradcheck of one step of a small total-Lagrangian plate w.r.t. its current positions and velocities
    (jittered off the lattice); the reference configuration is data."""
    solver = Solver(scene, scheme="solid_plain", physics={"operator": "kgc"})
    gen = torch.Generator().manual_seed(seed)
    X = scene.fields["x"]
    x = X + 0.05 * scene.dx * torch.randn(X.shape, generator=gen, dtype=X.dtype)
    v = torch.randn(X.shape, generator=gen, dtype=X.dtype)

    def step(x, v):
        state = solver.state.replace(fields={"x": x * scene.dx, "v": v})
        out = solver.advance(solver.state.replace(fields=solver.evaluate(state).fields), 1e-5)
        if "bond" in out:
            assert torch.equal(out["bond"], solver.state["bond"])  # no bond broke
        return out["x"] / scene.dx, out["v"], out["rho"] / 1000.0, out["P"] / 1e6

    args = (x / scene.dx).requires_grad_(True), v.clone().requires_grad_(True)
    assert torch.autograd.gradcheck(step, args, eps=1e-6, atol=1e-5, rtol=1e-4)
    return solver


@pytest.mark.parametrize("hyperelastic", ["neo_hookean", "saint_venant_kirchhoff"])
def test_gradcheck_one_total_lagrangian_step(hyperelastic):
    """A total-Lagrangian step (deformation gradient, hyperelastic stress, Piola force, hourglass control,
    the artificial viscosity on the reference pairs) w.r.t. the current positions and velocities; the
    reference configuration is data (its pairs and corrected gradients, fixed at the start)."""
    import dataclasses

    scene = make_scene("oscillating_plate", dx=0.004, length=0.016, thickness=0.008, formulation="tl")  # 8 + 8 particles
    scene = dataclasses.replace(scene, bodies=tuple(dataclasses.replace(b, material=b.material.replace(
        hyperelastic=hyperelastic)) for b in scene.bodies))
    _gradcheck_tl_plate(scene, seed=2)


def test_gradcheck_one_total_lagrangian_step_with_bonds_and_a_pre_crack():
    """A fracturing total-Lagrangian plate before any bond breaks in the step (a critical stretch of 0.5): the
    bonds a pre-crack cut weigh W and grad W and the corrected reference gradient is that of the intact
    ones; the step is differentiable through all of it (the bonds themselves are data)."""
    import dataclasses

    scene = make_scene("oscillating_plate", dx=0.004, length=0.016, thickness=0.008, formulation="tl")
    bodies = tuple(dataclasses.replace(b, material=b.material.replace(critical_stretch=0.5)) for b in scene.bodies)
    scene = dataclasses.replace(scene, bodies=bodies, effects=scene.effects + ("fracture",),
                                cracks=(((0.006, -0.001), (0.006, 0.0041)),))
    solver = _gradcheck_tl_plate(scene, seed=3)
    assert int((solver.state["bond"] == 0).sum()) > 0


def test_gradcheck_one_total_lagrangian_plastic_step():
    """Two total-Lagrangian bars that yield (J2 in the reference frame: grad v = dF/dt F^-1, the Jaumann rate,
    the radial return, P = J sigma F^-T), some particles yielding in the step, meeting by contact."""
    scene = make_scene("bar_impact_2d", **BAR, yield_stress=2e8, formulation="tl")
    x, v, S = _inputs(scene, 1e8)
    solver = Solver(scene, scheme="solid_plain")  # the reference configuration: the scene's lattice (data)

    def step(x, v, S):
        state = solver.state.replace(fields={"x": x * scene.dx, "v": v, "S": S * 1e8})
        out = solver.advance(solver.state.replace(fields=solver.evaluate(state).fields), 2e-8)
        return out["x"] / scene.dx, out["v"], out["S"] / 1e8, out["plastic_strain"] * 1e3

    yielded = step(x / scene.dx, v, S / 1e8)[3] > 0
    assert 0 < int(yielded.sum()) < yielded.numel()
    args = tuple(t.clone().requires_grad_(True) for t in (x / scene.dx, v, S / 1e8))
    assert torch.autograd.gradcheck(step, args, eps=1e-6, atol=1e-5, rtol=1e-4)
