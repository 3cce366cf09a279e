"""Bad configs stop before anything runs, with one line that names the key and what is allowed."""
import hashlib

import pytest
import torch
from clirun import TINY, torchsph

CASES = [
    (["scene.foo=1"], ["scene.foo", "dx"]),                 # unknown key, allowed keys listed
    (["foo=1"], ["foo", "t_end"]),
    (["scene=nowhere"], ["scene=nowhere", "dam_break_2d", "hydrostatic_tank"]),  # missing scene
    (["kernel=spline"], ["kernel=spline", "wendland"]),
    (["scheme=sph"], ["scheme=sph", "delta_sph", "wcsph"]),
    (["scene.dx=-0.01"], ["scene.dx", "positive"]),        # negative spacing
    (["t_end=-1"], ["t_end", "positive"]),                 # negative time
    (["output.every=-0.1"], ["output.every", "positive"]),
    (["dtype=float16"], ["dtype", "float32", "float64"]),
    (["seed=abc"], ["seed", "integer"]),
    (["device=tpu"], ["device=tpu", "cpu"]),
    (["output.probes={a:[1.0]}"], ["output.probes.a", "2 coordinates"]),
    (["restart=/nonexistent/checkpoint.pt"], ["restart", "no such"]),
    (["effects=[foam]"], ["effects", "transport_velocity", "shifting"]),
    (["t_end=inf"], ["t_end=inf", "finite"]),               # inf used to pass every positive-number check
    (["scene.dx=inf"], ["scene.dx=inf", "finite"]),
    (["scene.rho0=-1000"], ["scene.rho0", "positive"]),
    (["scene.c0=0"], ["scene.c0", "positive"]),             # c0 = 0 used to be replaced silently
    (["scene.column=0"], ["scene.column", "positive"]),
    (["scene.wall_layers=0"], ["scene.wall_layers", "integer >= 1"]),
    (["scene.wall_layers=2.5"], ["scene.wall_layers", "integer"]),
    (["scheme=wcsph", "scheme.alpha=abc"], ["scheme.alpha", "number"]),
    (["scheme=wcsph", "scheme.alpha=nan"], ["scheme.alpha", "finite"]),
    (["compile=yes"], ["compile", "true or false"]),
    (["output.quiet=maybe"], ["output.quiet", "true or false"]),
    (["kernel.h_over_dx=0.3"], ["kernel.h_over_dx", "support"]),
    (["kernel.h_over_dx=20"], ["kernel.h_over_dx", "support"]),
    (["integrator.cfl_acoustic=3"], ["integrator.cfl_acoustic", "stability"]),
    (["scene.dx=1e-5"], ["scene.dx=1e-05", "particles", "GiB", "larger spacing"]),  # refused before allocating
    (["scene.dx=5"], ["scene.dx=5", "no particle fits"]),  # used to end in a reshape traceback
    (["scheme=transport_velocity"], ["transport_velocity", "free surface"]),  # incompatible combinations
    (["scene=droplet", "scene.dx=0.1"], ["droplet", "delta_density_diffusion", "scheme=wcsph"]),
    (["scene=heated_tank", "scene.wall_material=brass"], ["brass", "aluminium", "copper", "steel"]),  # named materials
    (["scene=heated_tank", "scene.fluid_material=steel"], ["fluid_material='steel'", "not a fluid"]),
    (["scene.dx=[1"], ["cannot parse", "quote"]),  # Hydra's parse error, in one line
    (["output.probes={a:[1.0,nan]}"], ["output.probes.a", "finite"]),
    (["output.probes={a:[100.0,0.5]}"], ["output.probes.a", "outside"]),
    (["output.probe_fields=rho"], ["output.probe_fields", "list"]),  # used to be read as letters
    (["output.probe_fields=[]"], ["output.probe_fields", "non-empty"]),
]
if not torch.cuda.is_available():
    CASES.append((["device=cuda"], ["device=cuda", "cpu"]))  # a device that is not present


@pytest.mark.parametrize("overrides,words", CASES, ids=[c[0][-1] for c in CASES])
def test_bad_config_names_the_key(tmp_path, overrides, words):
    proc = torchsph(*TINY, *overrides, f"output.dir={tmp_path / 'run'}")
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0], lines[0]
    assert not (tmp_path / "run" / "trajectory.h5").exists()


def test_a_bad_value_inside_a_sweep_stops_the_sweep_before_it_starts(tmp_path):
    proc = torchsph("--multirun", *TINY, "scene.dx=0.1,-0.1", f"output.dir={tmp_path / 'sweep'}")
    assert proc.returncode == 2 and "scene.dx=-0.1" in proc.stderr
    assert not list(tmp_path.glob("sweep/*/trajectory.h5"))


def test_a_probe_outside_one_sweep_value_s_domain_stops_the_sweep_before_it_starts(tmp_path):
    """The probe lies in the default tank (4 L long) but not in the 2-D tank of scene.column=0.5 (2 L):
    caught for every value before the first run, not by the run that meets it."""
    proc = torchsph("--multirun", *TINY, "scene.column=1.0,0.5", "output.probes={far:[3.0,0.2]}",
                    f"output.dir={tmp_path / 'sweep'}")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "output.probes.far" in proc.stderr and "outside" in proc.stderr
    assert not (tmp_path / "sweep").exists()
    proc = torchsph("--multirun", *TINY, "scene=dam_break_3d,dam_break_2d", "scene.dx=0.25", "output.probes={a:[1.0,0.2]}",
                    f"output.dir={tmp_path / 'sweep'}")
    assert proc.returncode == 2 and "3-D" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert not (tmp_path / "sweep").exists()


def _digests(folder):
    return {p.relative_to(folder): hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.rglob("*") if p.is_file()}


def test_an_existing_run_is_never_overwritten(default_run):
    """Refused before Hydra starts: not even the run's .hydra/ files are rewritten."""
    out, _ = default_run
    before = _digests(out)
    proc = torchsph(*TINY, "scene.dx=0.125", f"output.dir={out}", check=2)
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()] and "output.dir" in proc.stderr
    assert "already exists" in proc.stderr and "restart=" in proc.stderr
    assert _digests(out) == before


def test_a_folder_that_is_not_a_run_is_left_alone(tmp_path):
    """A folder without trajectory.h5 (someone's notes, a half-deleted run) keeps its files."""
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "summary.json").write_text("mine")
    (folder / "diagnostics.csv").write_text("mine too")
    before = _digests(folder)
    proc = torchsph(*TINY, f"output.dir={folder}", check=2)
    assert "output.dir" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert _digests(folder) == before


def test_a_sweep_into_an_existing_sweep_folder_is_refused(tmp_path):
    sweep = tmp_path / "sweep"
    torchsph("--multirun", *TINY, "output=minimal", "scene.dx=0.1,0.125", f"output.dir={sweep}", check=0)
    before = _digests(sweep)
    proc = torchsph("--multirun", *TINY, "output=minimal", "scene.dx=0.1,0.125", f"output.dir={sweep}", check=2)
    assert "output.dir" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert _digests(sweep) == before


def test_a_sweep_into_hydra_sweep_dir_reports_its_own_runs(tmp_path):
    """hydra.sweep.dir=DIR (a standard Hydra override) puts the runs there; the exit code and the
    closing line come from those runs (it used to look in output.dir and end in a traceback)."""
    sweep = tmp_path / "elsewhere"
    proc = torchsph("--multirun", *TINY, "output=minimal", "scene.dx=0.1,0.125", f"hydra.sweep.dir={sweep}",
                    f"output.dir={tmp_path / 'unused'}", check=0)
    assert "Traceback" not in proc.stderr and "2 ok" in proc.stdout, proc.stdout + proc.stderr
    assert len(list(sweep.glob("*/trajectory.h5"))) == 2
