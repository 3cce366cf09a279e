"""Fracture of total-Lagrangian solids (terms.fracture): the bonds of the reference pairs, their critical
stretch, the pre-cracks that cut them, the corrected gradient recomputed on the intact ones, the damage
field, contact across a crack, and a checkpoint that carries the bonds."""
import math

import pytest
import torch

from torchsph.bodies import Body, assemble
from torchsph.materials import ElasticSolid
from torchsph.scenes import make_scene
from torchsph.scenes.base import Scene
from torchsph.scenes.fracture import crack_angle, critical_stretch_2d
from torchsph.scenes.geometry import lattice
from torchsph.solver import Solver
from torchsph.terms.fracture import crosses, initial_bonds

DX = 0.002
MATERIAL = dict(youngs_modulus=2e6, poisson_ratio=0.3)  # c_longitudinal about 54 m/s


def _strip(speed=0.0, critical_stretch=0.01, cracks=(), length=40 * DX, height=8 * DX, effects=("solid_mechanics", "fracture")):
    """A total-Lagrangian strip along x, its halves moving apart at +-speed."""
    material = ElasticSolid(1000.0, critical_stretch=critical_stretch, name="strip", **MATERIAL)
    x, body, bodies = assemble([(lattice([0.0, 0.0], [length, height], DX), Body("strip", "solid", material, moves=True,
                                                                              formulation="tl"))])
    v = torch.zeros_like(x)
    v[:, 0] = torch.where(x[:, 0] > 0.5 * length, speed, -speed)
    rho = torch.full((x.shape[0],), 1000.0, dtype=x.dtype)
    return Scene(name="strip", dx=DX, fields={"x": x, "v": v, "rho": rho, "m": rho * DX ** 2}, body=body, bodies=bodies,
                 box_lo=[-1.0, -1.0], box_hi=[1.0, 1.0], periodic=[False, False], effects=effects,
                 physics={"g": [0.0, 0.0]}, cracks=cracks)


def _solver(scene, **kw):
    return Solver(scene, scheme="solid_plain", **kw)


def test_segments_cross_only_properly():
    p = lambda *xy: torch.tensor(xy, dtype=torch.float64)
    assert bool(crosses(p(0, -1), p(0, 1), p(-1, 0), p(1, 0)))
    assert not bool(crosses(p(0, -1), p(0, 1), p(0.5, 0), p(1, 0)))  # the crack ends before the bond
    assert not bool(crosses(p(0, 0), p(0, 1), p(-1, 0), p(1, 0)))  # touching is not crossing
    assert not bool(crosses(p(0, 1), p(1, 1), p(-1, 0), p(1, 0)))  # parallel


def test_a_pre_crack_cuts_exactly_the_bonds_across_it():
    x0 = lattice([0.0, 0.0], [6 * DX, 6 * DX], DX)
    i, j = torch.triu_indices(x0.shape[0], x0.shape[0], 1)
    crack = ((-DX, 3 * DX), (3.1 * DX, 3 * DX))  # between rows 2 and 3, halfway in
    bond = initial_bonds(x0, i, j, 10 * DX, (crack,))
    below, above = x0[i, 1] < 3 * DX, x0[j, 1] < 3 * DX
    across = below != above
    # where a bond crosses the line y = 3 dx: it is cut when that point lies on the crack (x < 3 dx)
    t = (3 * DX - x0[i, 1]) / (x0[j, 1] - x0[i, 1]).where(across, torch.ones_like(x0[i, 1]))
    at = x0[i, 0] + t * (x0[j, 0] - x0[i, 0])
    assert torch.equal(bond == 0, across & (at < 3.1 * DX))
    with pytest.raises(ValueError, match="effect 'fracture'"):
        _solver(_strip(cracks=(crack,), effects=("solid_mechanics",)))


def test_an_affine_motion_keeps_f_exact_beside_a_crack():
    """L0 is recomputed on the intact bonds: a particle next to the crack, which sees half its neighbourhood,
    still has F = A for x = A X."""
    scene = _strip(cracks=(((-DX, 4 * DX), (20 * DX, 4 * DX)),))
    solver = _solver(scene)
    X = solver.state["x"]
    A = torch.tensor([[1.002, 0.001], [-0.0005, 0.999]], dtype=X.dtype)  # below the critical stretch
    out = solver.evaluate(solver.state.replace(fields={"x": X @ A.T, "v": torch.zeros_like(X)}))
    assert int((out["bond"] == 0).sum()) == int((solver.state["bond"] == 0).sum())  # nothing broke
    assert torch.allclose(out["F"], A.expand_as(out["F"]), atol=1e-12)
    beside = (X[:, 0] < 19 * DX) & ((X[:, 1] - 4 * DX).abs() < DX)
    assert bool((out["damage"][beside] > 0.3).all()) and bool((out["damage"][X[:, 0] > 30 * DX] < 1e-12).all())


def test_a_uniform_stretch_breaks_every_bond_above_the_critical_stretch_and_none_below():
    solver = _solver(_strip(critical_stretch=0.01))
    X = solver.state["x"]
    pairs = solver._reference[0]
    assert solver.state["bond"].shape == (pairs.count,)
    for stretch, broken in ((1.009, False), (1.011, True)):
        out = solver.evaluate(solver.state.replace(fields={"x": X * stretch, "v": torch.zeros_like(X)}))
        bonded = pairs.r < 0.999999 * solver.kernel.support(solver.h)
        assert bool((out["bond"][bonded] == (0.0 if broken else 1.0)).all())
        # every particle lost all its bonds: a free fragment, with no stress
        assert bool((out["damage"] == (1.0 if broken else 0.0)).all())
        if broken:
            assert torch.equal(out["F"], torch.eye(2, dtype=X.dtype).expand_as(out["F"]))
            assert out["P"].abs().max() == 0


def test_a_strip_pulled_apart_breaks_in_the_middle_and_both_halves_fly_off_whole():
    """The halves move apart at 1.5 m/s: the tension at the middle (about v / c = 0.028) is above the
    critical stretch 0.01, the bonds across the middle break, and each half then moves off rigidly at
    its speed, intact; momentum is kept to round-off throughout. With an unbreakable strip the same
    start only rings."""
    scene = _strip(speed=1.5)
    solver = _solver(scene)
    t_end = 40 * DX / 54.0  # about one wave transit of the strip
    solver.run(t_end=t_end)
    X, x, v, m = scene.fields["x"], solver.state["x"], solver.state["v"], solver.state["m"]
    assert float((m[:, None] * v).sum(0).abs().max()) < 1e-12
    bond, pairs = solver.state["bond"], solver._reference[0]
    broken = (bond == 0) & (pairs.r < 0.999999 * solver.kernel.support(solver.h))
    mid = 0.5 * (X[pairs.i, 0] + X[pairs.j, 0])
    assert int(broken.sum()) > 0 and float((mid[broken] - 20 * DX).abs().max()) < 3.5 * DX  # a crack at the middle
    right = X[:, 0] > 20 * DX
    gap = float(x[right, 0].min() - x[~right, 0].max())
    assert gap > 2 * DX  # the halves are apart
    for half, sign in ((right, 1.0), (~right, -1.0)):  # each moves off as one piece, at its speed (1.4991)
        assert float(v[half, 0].mean()) == pytest.approx(1.5 * sign, abs=0.002)
        assert float(v[half, 0].std()) < 0.0015  # measured 0.00093
    damage = solver.state["damage"]
    assert float(damage[(X[:, 0] - 20 * DX).abs() > 5 * DX].max()) == 0.0
    whole = _solver(_strip(speed=1.5, critical_stretch=0.0, effects=("solid_mechanics",)))
    whole.run(t_end=t_end)
    xw = whole.state["x"]
    assert float(xw[right, 0].min() - xw[~right, 0].max()) < 1.5 * DX


def test_the_faces_of_a_crack_pushed_together_do_not_pass_through_each_other():
    """A strip cut through by a pre-crack, its halves driven into each other at 2 m/s: crack contact keeps
    the faces apart; without it (the crack contact term taken out) they interpenetrate."""
    cut = ((20 * DX, -DX), (20 * DX, 9 * DX))
    def closest(solver):
        X, x = solver.scene.fields["x"], solver.state["x"]
        right = X[:, 0] > 20 * DX
        return float(torch.cdist(x[right], x[~right]).min())
    runs = {}
    for contact in (True, False):
        solver = _solver(_strip(speed=-2.0, critical_stretch=0.5, cracks=(cut,)))
        if not contact:
            solver.stages = tuple(type(st)(st.name, tuple(t for t in st.terms if t.name != "crack_contact"), st.sets)
                                  for st in solver.stages)
        low = math.inf
        for k in range(1, 11):
            solver.run(t_end=k * 2e-4)
            low = min(low, closest(solver))
        runs[contact] = low
    assert runs[True] > 0.6 * DX and runs[False] < 0.3 * DX


def test_the_checkpoint_carries_the_bonds_and_a_restart_continues_exactly():
    scene = _strip(speed=1.5)
    a = _solver(scene)
    a.run(t_end=2e-4)
    saved = a.state_dict()
    assert int((saved["fields"]["bond"] == 0).sum()) > 0
    b = _solver(scene)
    b.load_state_dict(saved)
    a.run(t_end=4e-4)
    b.run(t_end=4e-4)
    assert torch.equal(a.state["bond"], b.state["bond"]) and torch.equal(a.state["x"], b.state["x"])


def test_johnson_cook_damage_breaks_the_bonds_of_the_particles_that_failed():
    """A total-Lagrangian copper strip (Johnson-Cook, a failure strain d1 = 0.05 so that it fails soon) pulled
    apart at +-60 m/s: the middle yields, its damage D reaches 1, the bonds of the failed particles break
    (and only those: no critical stretch), and the two halves separate; the damage field is Johnson-Cook's D."""
    import dataclasses

    from torchsph.materials import named

    copper = dataclasses.replace(named("copper"), jc_d1=0.05, jc_d2=0.0, jc_d3=0.0, jc_d4=0.0, jc_d5=0.0)
    scene = _strip(speed=60.0, effects=("solid_mechanics", "plasticity", "fracture"))
    scene = dataclasses.replace(scene, bodies=tuple(dataclasses.replace(b, material=copper) for b in scene.bodies),
                                fields=dict(scene.fields, T=torch.full_like(scene.fields["rho"], 298.0),
                                            rho=torch.full_like(scene.fields["rho"], copper.rho0),
                                            m=torch.full_like(scene.fields["rho"], copper.rho0 * DX ** 2)))
    solver = _solver(scene)
    assert "reference_johnson_cook_return" in [t.name for t in solver.terms]
    solver.run(t_end=40 * DX / copper.wave_speed)
    state, pairs = solver.state, solver._reference[0]
    failed = state["damage"] >= 1.0
    assert 0 < int(failed.sum()) < state.n
    broken = state["bond"] == 0
    bonded = pairs.r < 0.999999 * solver.kernel.support(solver.h)
    ends_failed = failed[pairs.i] | failed[pairs.j]
    assert bool((broken[bonded] == ends_failed[bonded]).all())  # broken exactly where an end failed
    X, x = scene.fields["x"], state["x"]
    right = X[:, 0] > 20 * DX
    assert float(x[right & ~failed, 0].min() - x[~right & ~failed, 0].max()) > 2 * DX  # the halves are apart


def test_fracture_needs_a_breakable_total_lagrangian_body():
    with pytest.raises(ValueError, match="critical stretch"):
        _solver(_strip(critical_stretch=0.0))
    with pytest.raises(ValueError, match="scene.formulation=tl"):
        Solver(make_scene("oscillating_plate", dx=0.005), scheme="solid_plain", effects=("fracture",))
    with pytest.raises(ValueError, match="critical_stretch"):
        ElasticSolid(1000.0, critical_stretch=-0.1, **MATERIAL)


def test_the_crack_angle_is_the_line_through_the_tip():
    x0 = lattice([0.0, 0.0], [40 * DX, 40 * DX], DX)
    tip = (10 * DX, 10 * DX)
    d = x0 - torch.tensor(tip, dtype=x0.dtype)
    along = torch.tensor([math.cos(math.radians(65)), math.sin(math.radians(65))], dtype=x0.dtype)
    on_line = ((d @ along) > 0) & ((d[:, 0] * along[1] - d[:, 1] * along[0]).abs() < 0.6 * DX) & (d.norm(dim=-1) < 20 * DX)
    angle, length = crack_angle(x0, on_line.double(), tip, 1.0, DX)
    assert angle == pytest.approx(65.0, abs=1.5) and length == pytest.approx(20 * DX, abs=DX)
    assert math.isnan(crack_angle(x0, torch.zeros(x0.shape[0]), tip, 1.0, DX)[0])
    # Ha & Bobaru's 2-D critical stretch
    assert critical_stretch_2d(2.213e4, 190e9, 0.006) == pytest.approx(math.sqrt(4 * math.pi * 2.213e4 / (9 * 190e9 * 0.006)))
