"""Hooks a scene or a study adds to the run loop: the surge front and the settling damping."""
import math

import torch

from torchsph.hooks import DAMPING_RAMP, SettlingDamping, SurgeFront
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind, State


def test_the_surge_front_ignores_walls_and_draws_its_plot(tmp_path):
    x = torch.tensor([[0.1, 0.0], [0.4, 0.2], [0.3, 0.1], [2.0, 0.0], [-1.0, 0.0]], dtype=torch.float64)
    kind = torch.tensor([Kind.FLUID, Kind.FLUID, Kind.FLUID, Kind.WALL, Kind.WALL])
    front = SurgeFront(make_scene("dam_break_2d", dx=0.1))
    front.on_frame(State({"x": x}, kind, time=0.5))
    front.on_frame(State({"x": x[3:]}, kind[3:], time=0.6))  # no fluid at all
    assert front.times == [0.5, 0.6] and front.fronts[0] == 0.4 and math.isnan(front.fronts[1])
    front.finish(tmp_path, plots=False)
    assert not (tmp_path / "front.png").exists()
    front.finish(tmp_path, plots=True)
    assert (tmp_path / "front.png").stat().st_size > 1000


def test_only_the_dam_breaks_track_a_front():
    assert make_scene("dam_break_2d", dx=0.1).hooks == (SurgeFront,)
    assert make_scene("hydrostatic_tank", dx=0.1).hooks == ()


def test_settling_damping_ramps_down_and_stops_at_its_end():
    solver = Solver(make_scene("hydrostatic_tank", dx=0.1), dtype=torch.float64)
    damping = SettlingDamping.of(solver, until=2.0)
    omega0 = math.pi * solver.physics.fluid.c0 / (2.0 * solver.scene.scales["L"])
    v = torch.ones(4, 2, dtype=torch.float64)
    state = State({"v": v}, torch.zeros(4, dtype=torch.long))
    dt = 1e-3
    for t, rate in ((0.0, omega0), (1.0, omega0 * DAMPING_RAMP ** 0.5), (2.0, omega0 * DAMPING_RAMP)):
        out = damping.on_step(state.replace(time=t), dt)
        assert torch.allclose(out["v"], v * math.exp(-rate * dt), rtol=1e-15, atol=0)
    assert damping.on_step(state.replace(time=2.0 + 1e-9), dt)["v"] is v
