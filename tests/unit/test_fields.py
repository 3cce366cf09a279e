"""The field registry: every field of every step is declared once; the integrator advances whatever is
registered as a rate, on the kinds that integrate it; the writers take names and units from it."""
import json

import h5py
import pytest
import torch

from torchsph import schemes
from torchsph.fields import FIELDS, Field, declared, register
from torchsph.cli import validate
from torchsph.run import build
from torchsph.scenes import make_scene
from torchsph.schemes import SCHEMES
from torchsph.solver import Solver
from torchsph.state import Kind
from torchsph.terms import RateTerm

SCENES = {"dam_break_2d": 0.2, "taylor_green": 0.2, "poiseuille": 0.1, "sod_shock_tube": None, "droplet": 0.1,
          "oscillating_plate": 0.005, "kalthoff_winkler": 0.01}


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_every_field_of_every_step_is_declared(scheme):
    for name, dx in SCENES.items():
        try:
            solver = Solver(make_scene(name, **({"dx": dx} if dx else {})), scheme=scheme)
        except ValueError:  # a scene that refuses the scheme (named in its error)
            continue
        for field in solver.fields:
            assert declared(field).name == field
            assert tuple(solver.state[field].shape[1:]) == {"scalar": (), "index": (), "vector": (solver.scene.dim,),
                                                           "tensor": (solver.scene.dim,) * 2, "pair": ()}[FIELDS[field].shape]


def test_a_declaration_is_made_once():
    register(FIELDS["rho"])  # the same again: allowed
    with pytest.raises(ValueError, match="already declared"):
        register(Field("rho", "scalar", "kg/m^3", "rho"))
    with pytest.raises(ValueError, match="names the field it advances"):
        register(Field("dq", "scalar", "1/s", "dq", role="rate"))
    with pytest.raises(ValueError, match="not declared.*register"):
        declared("temperature_of_the_moon")


class Heating(RateTerm):
    """dT/dt = 2 K/s on every particle (a test term)."""

    name = "heating"
    reads = ("T",)
    writes = ("dT",)
    uses_pairs = False

    def __call__(self, state, pc):
        return {"dT": torch.full_like(state["T"], 2.0)}


def test_a_registered_rate_is_integrated_on_the_kinds_that_integrate_it(monkeypatch):
    monkeypatch.setitem(FIELDS, "T", Field("T", "scalar", "K", "temperature"))
    monkeypatch.setitem(FIELDS, "dT", Field("dT", "scalar", "K/s", "temperature_rate", role="rate", of="T",
                                            integrated_by=("fluid", "wall")))
    monkeypatch.setitem(schemes.EFFECTS, "heating", lambda ph, walls: [Heating()])
    scene = make_scene("hydrostatic_tank", dx=0.1)
    scene.fields["T"] = torch.full_like(scene.fields["rho"], 300.0)
    solver = Solver(scene, scheme="wcsph", effects=("heating",))
    assert "T" in solver.fields and "dT" in solver.state
    solver.run(0.05)
    t = solver.state.time
    assert torch.allclose(solver.state["T"], torch.full_like(solver.state["T"], 300.0 + 2.0 * t), rtol=1e-12)
    monkeypatch.setitem(FIELDS, "dT", Field("dT", "scalar", "K/s", "temperature_rate", role="rate", of="T"))
    solver = Solver(scene, scheme="wcsph", effects=("heating",))
    solver.run(0.05)
    fluid = solver.state.is_kind(Kind.FLUID)
    assert torch.allclose(solver.state["T"][fluid], torch.full_like(solver.state["T"][fluid], 300.0 + 2.0 * t))
    assert torch.equal(solver.state["T"][~fluid], torch.full_like(solver.state["T"][~fluid], 300.0))


def test_the_trajectory_takes_names_and_units_from_the_registry(tmp_path):
    from torchsph.run import RunFiles
    cfg = validate(["scene.dx=0.2", "output.vtk=false", "output.plots=false", f"output.dir={tmp_path}"])
    solver = build(cfg)
    files = RunFiles(tmp_path, cfg, solver)
    files.frame(solver.state)
    files.trajectory.close()
    with h5py.File(tmp_path / "trajectory.h5") as h5:
        units = json.loads(h5.attrs["units"])
        for field in solver.fields:
            f = FIELDS[field]
            if f.role != "static":
                assert h5[f.output].shape[1:] == (solver.state.n, *solver.state[field].shape[1:])
                assert units[f.output] == f.unit
        assert units["density"] == "kg/m^3" and units["acceleration"] == "m/s^2"
