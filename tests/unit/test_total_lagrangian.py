"""Total-Lagrangian solids (terms.total_lagrangian): the reference pair source, the deformation gradient,
the hyperelastic stresses, the Piola force as the exact derivative of the stored energy, the hourglass
control, and a step that mixes updated- and total-Lagrangian bodies."""
import dataclasses
import math

import pytest
import torch

from torchsph.bodies import Body
from torchsph.materials import ElasticSolid
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.terms.total_lagrangian import neo_hookean, saint_venant_kirchhoff, stored_energy

SMALL = dict(dx=0.004, length=0.04, thickness=0.02, formulation="tl")  # a 10 x 5 plate and a 4 x 5 clamp


def _solver(hourglass=0.0, hyperelastic="neo_hookean", **scene):
    sc = make_scene("oscillating_plate", **dict(SMALL, **scene))
    if hyperelastic != "neo_hookean":
        bodies = tuple(dataclasses.replace(b, material=b.material.replace(hyperelastic=hyperelastic)) for b in sc.bodies)
        sc = dataclasses.replace(sc, bodies=bodies)
    return Solver(sc, scheme="solid_plain", physics={"operator": "kgc", "hourglass_alpha": hourglass})


def _at(solver, x):
    """The set fields and rates at positions x, at rest (so the artificial viscosity adds nothing)."""
    return solver.evaluate(solver.state.replace(fields={"x": x, "v": torch.zeros_like(x)}))


def _rotation(angle, dtype=torch.float64):
    c, s = math.cos(angle), math.sin(angle)
    return torch.tensor([[c, -s], [s, c]], dtype=dtype)


def test_a_total_lagrangian_scene_searches_no_neighbours_and_keeps_its_reference_pairs():
    solver = _solver()
    pairs = solver._reference[0]
    assert pairs.count > 0 and not solver._searches
    x0 = solver.state["x"].clone()
    solver.state = solver.state.replace(fields={"x": x0 * 1.3})  # every pair now farther apart than the support
    solver.run(t_end=solver.state.time + 1e-5)
    assert solver._reference[0] is pairs and "neighbours" not in solver.timings
    assert "reference: tl_reference_gradients" in solver.pair_quantities


@pytest.mark.parametrize("hyperelastic", ["neo_hookean", "saint_venant_kirchhoff"])
def test_the_deformation_gradient_is_exact_for_an_affine_motion_and_a_rotation_is_stress_free(hyperelastic):
    """x = A X + b gives F = A on every particle, the free surface and corners included (the corrected
    reference gradient); a rigid rotation then has no stress and no force, hourglass control included."""
    solver = _solver(hourglass=10.0, hyperelastic=hyperelastic)
    X = solver.state["x"]
    A = torch.tensor([[1.1, 0.2], [-0.05, 0.95]], dtype=X.dtype)
    out = _at(solver, X @ A.T + torch.tensor([0.3, -0.1], dtype=X.dtype))
    assert torch.allclose(out["F"], A.expand_as(out["F"]), atol=1e-12)
    assert torch.allclose(out["rho"], 1000.0 / torch.linalg.det(A).expand(X.shape[0]), rtol=1e-12)
    R = _rotation(0.7)
    out = _at(solver, X @ R.T)
    assert out["P"].abs().max() < 1e-14 * 2e6 and out["dv"].abs().max() < 1e-8  # round-off of E = 2 MPa


def test_the_stresses_have_hookes_small_strain_limit_and_their_closed_forms():
    material = ElasticSolid(1000.0, youngs_modulus=2e6, poisson_ratio=0.3)
    mu, lam = torch.tensor([material.shear_modulus]), torch.tensor([material.lame_lambda])
    mu, lam = mu.double(), lam.double()
    eps = torch.tensor([[[1e-6, 3e-7], [3e-7, -2e-6]]], dtype=torch.float64)
    hooke = lam * eps.diagonal(dim1=-2, dim2=-1).sum(-1)[:, None, None] * torch.eye(2) + 2 * mu * eps
    for model in (neo_hookean, saint_venant_kirchhoff):
        P, _ = model(torch.eye(2, dtype=torch.float64) + eps, mu, lam)
        assert torch.allclose(P, hooke, rtol=1e-4, atol=1e-6 * float(mu))
    # a uniaxial stretch s (plane strain): SVK P_xx = s (lam + 2 mu) (s^2 - 1) / 2; NH P_xx = mu (s - 1/s) + lam ln s / s
    s = 1.3
    F = torch.diag(torch.tensor([s, 1.0], dtype=torch.float64)).unsqueeze(0)
    P, zz = saint_venant_kirchhoff(F, mu, lam)
    assert float(P[0, 0, 0]) == pytest.approx(s * float(lam + 2 * mu) * (s * s - 1) / 2, rel=1e-12)
    assert float(zz[0]) == pytest.approx(float(lam) * (s * s - 1) / 2 / s, rel=1e-12)
    P, zz = neo_hookean(F, mu, lam)
    assert float(P[0, 0, 0]) == pytest.approx(float(mu) * (s - 1 / s) + float(lam) * math.log(s) / s, rel=1e-12)
    assert float(P[0, 1, 1]) == pytest.approx(float(lam) * math.log(s), rel=1e-12)
    assert float(zz[0]) == pytest.approx(float(lam) * math.log(s) / s, rel=1e-12)


def _stored_energy(F, mu, lam, model):
    J = torch.linalg.det(F)
    C = F.transpose(-1, -2) @ F
    if model == "neo_hookean":  # Bonet & Wood eq. 6.27, plane strain (C_zz = 1)
        return mu / 2 * (C.diagonal(dim1=-2, dim2=-1).sum(-1) - 2) - mu * torch.log(J) + lam / 2 * torch.log(J) ** 2
    E = 0.5 * (C - torch.eye(2, dtype=F.dtype))
    tr = E.diagonal(dim1=-2, dim2=-1).sum(-1)
    return lam / 2 * tr ** 2 + mu * (E * E).sum((-1, -2))


@pytest.mark.parametrize("hyperelastic", ["neo_hookean", "saint_venant_kirchhoff"])
def test_the_piola_force_is_minus_the_gradient_of_the_discrete_stored_energy(hyperelastic):
    """m_i dv_i = -d/dx_i sum_k V0_k Psi(F_k): the form conserves energy, and a wrong sign, a missing end
    or the uncorrected gradient on one side would fail it. Momentum and angular momentum sum to zero."""
    solver = _solver(hyperelastic=hyperelastic)
    X = solver.state["x"]
    gen = torch.Generator().manual_seed(3)
    x = (X @ torch.tensor([[1.05, 0.1], [0.0, 0.97]], dtype=X.dtype).T
         + 0.05 * 0.004 * torch.randn(X.shape, generator=gen, dtype=X.dtype)).requires_grad_(True)
    out = _at(solver, x)
    state = solver.state
    mu, lam = state.constant("shear_modulus"), state.constant("lame_lambda")
    volume = state["m"] / state.constant("rho0")
    energy = (volume * _stored_energy(out["F"], mu, lam, hyperelastic)).sum()
    assert float(stored_energy(out).detach()) == pytest.approx(float(energy.detach()), rel=1e-12)  # body_totals'
    (grad,) = torch.autograd.grad(energy, x)
    force = state["m"].unsqueeze(-1) * out["dv"].detach()
    assert torch.allclose(force, -grad, atol=1e-10 * float(grad.abs().max()))
    assert float(force.abs().max()) > 0
    assert float(force.sum(0).abs().max()) < 1e-12 * float(force.abs().max())
    xd = x.detach()
    torque = (xd[:, 0] * force[:, 1] - xd[:, 1] * force[:, 0]).sum()
    assert abs(float(torque)) < 1e-11 * float(force.abs().max())


def test_hourglass_control_pulls_back_a_zero_energy_mode_and_leaves_an_affine_motion_alone():
    """A checkerboard displacement (+-e in y, alternating by column and row) is what the deformation gradient
    barely sees; the hourglass force opposes it, grows with alpha, and vanishes for a uniform stretch."""
    base = _solver(hourglass=0.0)
    X = base.state["x"]
    k = torch.round(X / 0.004).long()
    mode = torch.zeros_like(X)
    mode[:, 1] = torch.where((k[:, 0] + k[:, 1]) % 2 == 0, 1.0, -1.0) * 1e-5
    without = _at(base, X + mode)["dv"]
    forces = {}
    for alpha in (10.0, 20.0):
        hg = _solver(hourglass=alpha)
        forces[alpha] = (_at(hg, X + mode)["dv"] - without) * hg.state["m"].unsqueeze(-1)
        assert float((forces[alpha] * mode).sum()) < 0  # it does negative work on the mode
    assert torch.allclose(forces[20.0], 2 * forces[10.0], rtol=0, atol=1e-9 * float(forces[20.0].abs().max()))
    stretched = X @ torch.tensor([[1.02, 0.0], [0.0, 0.99]], dtype=X.dtype).T
    assert torch.allclose(_at(_solver(hourglass=10.0), stretched)["dv"], _at(base, stretched)["dv"], atol=1e-9)


def test_updated_and_total_lagrangian_plates_run_in_one_scene_as_they_run_alone():
    """Two plates, one of each formulation, side by side in one scene: each moves as in a scene of its own
    (the relations keep them apart) to round-off."""
    from torchsph.bodies import assemble

    kw = dict(dx=0.004, length=0.04, thickness=0.02, tip_speed=0.01)
    ul, tl = make_scene("oscillating_plate", **kw), make_scene("oscillating_plate", formulation="tl", **kw)
    shift = torch.tensor([0.0, 0.1], dtype=torch.float64)

    def bodies(scene, suffix):
        out = []
        for index, b in enumerate(scene.bodies):
            mask = scene.body == index
            out.append((mask, dataclasses.replace(b, name=b.name + suffix, bonds=tuple(n + suffix for n in b.bonds))))
        return out
    parts = [(ul.fields["x"][m], b) for m, b in bodies(ul, "_ul")] + \
            [(tl.fields["x"][m] + shift, b) for m, b in bodies(tl, "_tl")]
    x, body, all_bodies = assemble(parts)
    order = [torch.nonzero(ul.body == k).flatten() for k in range(2)]
    order += [torch.nonzero(tl.body == k).flatten() + ul.n for k in range(2)]
    order = torch.cat(order)
    fields = {k: torch.cat([ul.fields[k], tl.fields[k]])[order] for k in ("v", "rho", "m")}
    both = dataclasses.replace(ul, name="two_plates", fields={"x": x, **fields}, body=body, bodies=all_bodies,
                               box_lo=[-0.1, -0.1], box_hi=[0.1, 0.2])
    options = dict(scheme="solid_plain", physics={"operator": "kgc"}, h_over_dx=1.0)
    pair = Solver(both, **options)
    assert {t.name for t in pair.terms} >= {"solid_velocity_gradient", "deformation_gradient", "hourglass_control"}
    alone = {"ul": Solver(ul, **options), "tl": Solver(tl, **options)}
    dt = 0.5 * min(s.timestep(s.state) for s in (pair, *alone.values()))
    for _ in range(20):
        pair.state = pair.advance(pair.state, dt)
        for s in alone.values():
            s.state = s.advance(s.state, dt)
    n_ul = ul.n
    ul_x = alone["ul"].state["x"][order[:n_ul]]
    tl_x = alone["tl"].state["x"][order[n_ul:] - n_ul] + shift
    assert torch.allclose(pair.state["x"][:n_ul], ul_x, atol=1e-15, rtol=0)
    assert torch.allclose(pair.state["x"][n_ul:], tl_x, atol=1e-15, rtol=0)
    moved = (alone["tl"].state["x"] - tl.fields["x"]).abs().max()
    assert float(moved) > 1e-7


def test_total_lagrangian_bodies_refuse_what_they_do_not_carry():
    with pytest.raises(ValueError, match="formulation must be one of"):
        make_scene("oscillating_plate", formulation="lagrangian")
    with pytest.raises(ValueError, match="total-Lagrangian formulation is a solid's"):
        Body("water", "fluid", formulation="tl")
    scene = make_scene("oscillating_plate", **SMALL)
    with pytest.raises(ValueError, match="'stress_points' acts on updated-Lagrangian solids.*scene.formulation=ul"):
        Solver(scene, scheme="solid_plain", effects=("stress_points",))
    with pytest.raises(ValueError, match="Johnson-Cook damage constants.*add the effect fracture"):
        Solver(make_scene("bar_impact", dx=0.005, material="copper", speed=100.0, formulation="tl"), scheme="solid_plain")
    with pytest.raises(ValueError, match="hyperelastic must be one of"):
        ElasticSolid(1000.0, youngs_modulus=1e6, poisson_ratio=0.3, hyperelastic="mooney")


def test_contact_acts_between_pieces_and_is_the_gradient_of_its_potential():
    """Total-Lagrangian rings: the reference pairs stay inside each ring and the search keeps only pairs
    of the two rings; two particles closer than dx repel with kappa E* (1 - r/dx) dx^(d-1), minus the
    gradient of kappa E* dx^d (1 - r/dx)^2 / 2. A plate and the clamp it bonds with are one piece:
    the contact effect builds nothing there."""
    from torchsph.terms.contact import PenaltyContact

    solver = Solver(make_scene("rubber_rings", dx=0.004, formulation="tl"), scheme="solid_plain")
    body = solver.state.body
    ref = solver._reference[0]
    assert bool((body[ref.i] == body[ref.j]).all())
    assert solver.links.tolist() == [[False, True], [True, False]]
    contact = next(t for t in solver.terms if isinstance(t, PenaltyContact))
    x = solver.state["x"].clone()
    left, right = torch.nonzero(body == 0).flatten(), torch.nonzero(body == 1).flatten()
    a = left[x[left, 0].argmax()]
    b = right[(x[right] - x[a]).square().sum(-1).argmin()]
    ends = torch.stack([a, b])
    x = x.clone()
    x[b] = x[a] + torch.tensor([0.7 * 0.004, 0.1 * 0.004], dtype=x.dtype)  # 0.71 dx apart
    x = x.requires_grad_(True)
    state = solver.state.replace(fields={"x": x})
    out = solver.evaluate(state)
    r = (x[a] - x[b]).norm()
    E = 1e7 / 2  # E* of two rubber particles
    potential = 1.0 * E * 0.004 ** 2 * (1 - r / 0.004) ** 2 / 2
    (grad,) = torch.autograd.grad(potential, x)
    force = out["dv"].detach() * solver.state["m"].unsqueeze(-1)
    without = Solver(dataclasses.replace(make_scene("rubber_rings", dx=0.004, formulation="tl"), effects=("solid_mechanics",)),
                     scheme="solid_plain").evaluate(state.replace(fields={"x": x.detach()}))["dv"]
    contact_force = force - without * solver.state["m"].unsqueeze(-1)
    assert torch.allclose(contact_force[ends], -grad[ends], rtol=1e-10, atol=0)
    assert float(contact_force.abs().sum()) == pytest.approx(float(contact_force[ends].abs().sum()), rel=1e-12)
    assert contact.time_step_limit(solver.state)["contact"] > 0
    plate = Solver(make_scene("oscillating_plate", **SMALL), scheme="solid_plain", effects=("contact",))
    assert "penalty_contact" not in [t.name for t in plate.terms] and not plate._searches


def test_without_viscosity_and_hourglass_control_the_plate_keeps_its_energy():
    """The oscillating plate at H/dx = 4 (V_f = 0.001, h = dx), no viscosity, alpha = 0: the kinetic plus
    stored energy over half a period, at three times, stays within 5.7e-6 of its start (measured; the
    leapfrog's error on a force that is the exact gradient of the stored energy)."""
    scene = make_scene("oscillating_plate", dx=0.005, formulation="tl")
    solver = Solver(scene, scheme="solid_plain", h_over_dx=1.0, physics={"solid_alpha": 0.0, "hourglass_alpha": 0.0})
    e0 = float(solver.initial_totals["total"])
    drifts = []
    for t in (0.02, 0.06, 0.127):
        solver.run(t)
        totals = solver.totals()
        drifts.append(float(totals["total"]) / e0 - 1)
        assert float(totals["elastic"]) > 0.01 * e0
    assert max(abs(d) for d in drifts) < 1.5 * 5.7e-6, drifts
