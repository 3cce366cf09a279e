"""The tensile instability (Swegle et al. 1995) in the rubber rings of Gray, Monaghan & Swift (2001),
beside its cure: two elastic rings driven into each other at 0.059 c0, run through the collision and
rebound (9 ms), with a light artificial viscosity (scheme.solid_alpha = 0.1; at the default alpha = 1 the
viscosity alone holds these rings together at dx = 2 mm). Measured at dx = 2 mm (5 particles across a ring):
with the artificial stress (scheme=solid) the rings never come closer than 0.68 dx, no particle is ever
farther than 1.41 dx from its nearest neighbour of the same ring, and the left ring rebounds at -2.9 m/s;
without it (solid_plain) the rings interpenetrate to 0.06 dx, particles tear off to 3.2 dx, and at 9 ms
the left ring still moves into the other (+0.76 m/s). Conservative smoothing instead (solid_plain with
effects=[conservative_smoothing], alpha = 0.05 per step) also keeps them whole: 0.84 dx apart at the
closest, 1.29 dx to the loosest neighbour; it damps the collision more, and at 9 ms the left ring is still
slowing (+1.2 m/s) rather than rebounding. Total-Lagrangian rings (scene.formulation=tl, solid_plain: the
hourglass control, no artificial stress) hold together by their reference neighbours (the loosest
particle 1.010 dx from its nearest) and the penalty contact (terms.contact) keeps them 0.74 dx apart at the
closest; they rebound nearly elastically, the left ring at -6.0 m/s (it came in at +7.5). Without the
contact they pass through each other (0.05 dx at the closest sample) and the left ring keeps going
untouched (+7.52 m/s)."""
import dataclasses

import torch

from torchsph.scenes import make_scene
from torchsph.solver import Solver

DX = 0.002


def _collide(scheme, effects=(), formulation="ul", contact=True):
    scene = make_scene("rubber_rings", dx=DX, formulation=formulation)
    if not contact:
        scene = dataclasses.replace(scene, effects=tuple(e for e in scene.effects if e != "contact"))
    solver = Solver(scene, scheme=scheme, physics={"solid_alpha": 0.1}, effects=effects)
    closest, loosest = [], []
    for k in range(1, 19):
        state = solver.run(9e-3 * k / 18)
        x, left = state["x"], state.body == 0
        d = torch.cdist(x, x)
        d.fill_diagonal_(float("inf"))
        same = left[:, None] == left[None, :]
        closest.append(float(torch.where(same, float("inf"), d).min()) / DX)
        loosest.append(float(torch.where(same, d, float("inf")).min(1).values.max()) / DX)
    return min(closest), max(loosest), float(solver.state["v"][solver.state.body == 0, 0].mean())


def test_with_the_artificial_stress_the_rings_rebound_whole():
    closest, loosest, v_left = _collide("solid")
    assert closest > 0.5 and loosest < 1.6 and v_left < -2.0, (closest, loosest, v_left)


def test_without_it_they_interpenetrate_and_tear():
    closest, loosest, v_left = _collide("solid_plain")
    assert closest < 0.2 and loosest > 2.5 and v_left > 0.0, (closest, loosest, v_left)


def test_with_conservative_smoothing_they_stay_whole():
    closest, loosest, _ = _collide("solid_plain", ("conservative_smoothing",))
    assert closest > 0.5 and loosest < 1.6, (closest, loosest)


def test_total_lagrangian_rings_with_contact_rebound_whole():
    closest, loosest, v_left = _collide("solid_plain", formulation="tl")
    assert 0.6 < closest < 0.9 and loosest < 1.03 and -6.5 < v_left < -5.5, (closest, loosest, v_left)


def test_total_lagrangian_rings_without_contact_pass_through_each_other():
    closest, loosest, v_left = _collide("solid_plain", formulation="tl", contact=False)
    assert closest < 0.2 and v_left > 5.0, (closest, loosest, v_left)
