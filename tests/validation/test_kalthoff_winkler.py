"""Kalthoff & Winkler's edge-impacted plate (scene kalthoff_winkler, terms.fracture), run as a user runs it
(its defaults: dx = 2 mm, to 80 us, scheme=solid_plain), in float64. The crack path at this resolution is
sensitive to round-off and to the time step (a bond breaks or not at a threshold): one crack's angle moves
by several degrees between runs that differ in the last bits. So the test runs three time steps
(cfl_acoustic 0.2, 0.25, 0.3) and asserts on their six cracks: all grow from the notch tips and run most
of the way to the plate's edge (measured 70.6-75.9 mm), their mean angle is within 10 degrees of the measured
70 (the issue's bound) and within 1.5x of what was measured (65.1), and none is more than 16 degrees off
(the farthest measured: 55.6). Beside it the case without the cure: at the hourglass coefficient the other
solids use (10) the control's springs hold the crack tips shut and the cracks stall."""
import math

import pytest
import torch

from torchsph.scenes import make_scene
from torchsph.scenes.fracture import MEASURED_CRACK_ANGLE_DEG, CrackPath
from torchsph.solver import Solver

pytestmark = pytest.mark.slow  # about 75 s on one core


def _cracks(cfl=0.25, **physics):
    scene = make_scene("kalthoff_winkler")
    solver = Solver(scene, scheme="solid_plain", dtype=torch.float64, physics=physics, cfl={"cfl_acoustic": cfl})
    hook = CrackPath(scene)
    solver.run(t_end=scene.t_end)
    hook.on_frame(solver.state)
    assert bool(torch.isfinite(solver.state["x"]).all()) and bool(torch.isfinite(solver.state["v"]).all())
    return hook.paths()


def test_the_cracks_grow_from_the_notches_at_seventy_degrees():
    paths = [path for cfl in (0.2, 0.25, 0.3) for path in _cracks(cfl)]
    angles = [angle for angle, _ in paths]
    mean = sum(angles) / len(angles)
    assert abs(mean - MEASURED_CRACK_ANGLE_DEG) < 10.0
    assert abs(mean - MEASURED_CRACK_ANGLE_DEG) < 1.5 * 4.9, paths  # measured 65.1
    assert all(abs(a - MEASURED_CRACK_ANGLE_DEG) < 16.0 for a in angles), paths
    assert all(length > 0.06 for _, length in paths), paths


def test_at_the_default_hourglass_coefficient_the_cracks_stall():
    paths = _cracks(hourglass_alpha=10.0)
    assert all(math.isnan(angle) or length < 0.028 for angle, length in paths), paths  # measured 19 mm
