"""The files of a run, as the README documents them, from the real command line."""
import json

import h5py
import numpy as np
import pyvista as pv
import yaml


def test_default_run_writes_every_file(default_run):
    out, proc = default_run
    for name in ("trajectory.h5", "paraview/frames.pvd", "probes.csv", "probes.png", "diagnostics.csv",
                 "diagnostics.png", "front.png", "snapshot.png", "summary.json", "timings.txt"):
        assert (out / name).is_file(), f"{name} missing; stdout:\n{proc.stdout}"
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted((out / "checkpoints").glob("step_*.pt")), "no checkpoint written"
    # the summary names the particles, steps, speed, drifts and where the files are
    for words in ("particles", "steps", "particle-steps/s", "mass drift", "energy drift", str(out)):
        assert words in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["exit_code"] == 0 and summary["mass_drift"] == 0.0


def test_trajectory_layout(default_run):
    out, _ = default_run
    with h5py.File(out / "trajectory.h5", "r") as f:
        t = f["time"][:]
        n = f["particle_type"].shape[0]
        assert np.allclose(t, np.arange(0.0, 0.0601, 0.01), atol=1e-9), t
        assert f["position"].shape == (len(t), n, 2) and f["velocity"].shape == (len(t), n, 2)
        assert f["density"].shape == (len(t), n) and f["pressure"].shape == (len(t), n)
        assert f["mass"].shape == (n,) and f["particle_type"].dtype == np.int32
        # LagrangeBench codes: 0 fluid, 1 fixed wall; names listed in an attribute
        assert set(np.unique(f["particle_type"][:])) == {0, 1}
        names = json.loads(f.attrs["particle_type_names"])
        assert names["0"] == "fluid" and names["1"] == "wall"
        cfg = yaml.safe_load(f.attrs["config"])
        assert cfg["scene"]["name"] == "dam_break_2d" and cfg["scene"]["dx"] == 0.1
        assert f.attrs["dim"] == 2 and f.attrs["version"]
        assert json.loads(f.attrs["units"])["pressure"] == "Pa"
        assert f["position"].attrs["units"] == "m"
        # the fluid falls: frame by frame, the fluid's mean height decreases
        fluid = f["particle_type"][:] == 0
        z = f["position"][:, fluid, 1].mean(axis=1)
        assert np.all(np.diff(z) < 0)
        # walls do not move; fluid pressure is positive and of order rho g H
        assert np.array_equal(f["position"][0, ~fluid], f["position"][-1, ~fluid])
        assert 0.2 * 1000 * 9.81 * 2 < f["pressure"][0, fluid].max() < 1.2 * 1000 * 9.81 * 2


def test_a_heat_run_writes_its_temperatures_bodies_and_materials(tmp_path):
    """A scene without fluid (two slabs in contact) runs from the command line; the files hold the
    temperature, each particle's body and the materials, and the summary reports the heat kept."""
    from clirun import torchsph
    out = tmp_path / "heat"
    proc = torchsph("scene=heat_slabs", "scene.dx=0.004", f"output.dir={out}", check=0)
    assert "heat change" in proc.stdout and "(0 fluid)" in proc.stdout
    with h5py.File(out / "trajectory.h5", "r") as f:
        assert f["temperature"].shape == (51, 50) and f["temperature"].attrs["units"] == "K"
        assert f["body"][:].tolist() == [0] * 25 + [1] * 25 and f["conductivity"][:].max() == 4.0
        assert json.loads(f.attrs["bodies"]) == [{"name": "hot", "role": "solid"}, {"name": "cold", "role": "solid"}]
        assert f["temperature"][0, 0] == 350.0 and 300.0 < f["temperature"][-1, 25] < 350.0  # heat has flowed
    mesh = pv.read(sorted((out / "paraview").glob("*.vtp"))[-1])
    assert "temperature" in mesh.point_data and "body" in mesh.point_data
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mass_drift"] is None and abs(summary["heat_change"]) < 1e-6  # float32 round-off
    assert (out / "snapshot.png").is_file()


def test_a_run_without_the_plotting_and_paraview_extras_writes_the_rest_and_says_so(tmp_path):
    """pyvista and matplotlib are extras: without them a run writes trajectory, checkpoints and summary,
    and the summary names what it left out and the install that brings it."""
    import subprocess
    import sys
    out = tmp_path / "bare"
    code = ("import sys; sys.modules['pyvista'] = None; sys.modules['matplotlib'] = None; "
            "from torchsph.cli import main; sys.argv = ['torchsph'] + sys.argv[1:]; main()")
    proc = subprocess.run([sys.executable, "-c", code, "scene=heat_slabs", "scene.dx=0.01", f"output.dir={out}"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (out / "trajectory.h5").is_file() and (out / "summary.json").is_file()
    assert not (out / "paraview").exists() and not list(out.glob("*.png"))
    assert "pip install 'torchsph[vtk]'" in proc.stdout and "pip install 'torchsph[plots]'" in proc.stdout
    assert len(json.loads((out / "summary.json").read_text())["not_written"]) == 2


def test_paraview_series_matches_hdf5(default_run):
    out, _ = default_run
    reader = pv.get_reader(str(out / "paraview" / "frames.pvd"))
    with h5py.File(out / "trajectory.h5", "r") as f:
        assert np.allclose(reader.time_values, f["time"][:])
        reader.set_active_time_point(len(reader.time_values) - 1)
        mesh = reader.read()[0]
        assert mesh.n_points == f["particle_type"].shape[0]
        for name in ("velocity", "density", "pressure", "particle_type", "mass"):
            assert name in mesh.point_data, f"{name} missing from the .vtp"
        assert np.allclose(mesh.points[:, :2], f["position"][-1], atol=1e-6)
        assert np.allclose(mesh.point_data["pressure"], f["pressure"][-1], rtol=1e-6)
        assert np.allclose(mesh.point_data["velocity"][:, :2], f["velocity"][-1], atol=1e-6)


def test_probes_and_diagnostics(default_run):
    out, _ = default_run
    probes = np.genfromtxt(out / "probes.csv", delimiter=",", names=True)
    assert "far_wall_p" in probes.dtype.names and len(probes) == 7
    # the far wall is dry until the surge arrives (t sqrt(2g/L) > 3): no fluid within the support
    assert np.isnan(probes["far_wall_p"]).all()
    diag = np.genfromtxt(out / "diagnostics.csv", delimiter=",", names=True)
    assert {"time", "step", "dt", "kinetic", "potential", "total", "mass"} <= set(diag.dtype.names)
    assert np.all(diag["mass"] == diag["mass"][0])
    assert diag["kinetic"][-1] > 0 and np.all(np.diff(diag["potential"]) < 0)


def test_quiet_prints_nothing(tmp_path):
    from clirun import TINY, torchsph
    proc = torchsph(*TINY, "output.quiet=true", f"output.dir={tmp_path / 'q'}", check=0)
    assert proc.stdout == "" and proc.stderr == ""


def test_an_added_unknown_key_is_refused(tmp_path):
    """+key adds to the config; a key no part of torchsph reads would be silently ignored, so it is refused."""
    from clirun import TINY, torchsph
    proc = torchsph(*TINY, "+output.colour=red", f"output.dir={tmp_path / 'p'}", check=2)
    assert "output.colour" in proc.stderr and "allowed" in proc.stderr
    assert not (tmp_path / "p" / "trajectory.h5").exists()
