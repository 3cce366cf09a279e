"""scripts/accuracy_vs_time.py --quick: it runs end to end, writes its tables and plots, and its numbers
say what the corrected operators are for (FPM reproduces what plain SPH cannot) and what the fluid
schemes do (part 3: every scheme dissipates the dam break's energy; shifting keeps the Taylor-Green decay)."""
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from torchsph.corrections import OPERATORS
from torchsph.kernels import KERNELS

pytestmark = pytest.mark.slow  # the study's quick version, twice (about 2 minutes)

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "accuracy_vs_time.py"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FILES = ("results.md", "results.json", "error_vs_time.png", "error_vs_resolution.png", "runs_error_vs_time.png",
         "schemes_dam_energy.png", "schemes_tg_error_vs_time.png")
DAM_SCHEMES = {"wcsph", "delta_sph", "delta_plus_sph", "riemann", "riemann_first_order"}
TG_SCHEMES = DAM_SCHEMES | {"riemann+transport_velocity", "transport_velocity"}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("accuracy")
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--no-solids", "--out", str(out)], check=False,
                          capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, json.loads((out / "results.json").read_text()), proc.stdout


def test_writes_the_tables_and_plots(study):
    out, _, stdout = study
    for name in FILES:
        path = out / name
        assert path.is_file() and path.stat().st_size > 500, name
        if name.endswith(".png"):
            assert path.read_bytes()[:8] == PNG_MAGIC, name
    md = (out / "results.md").read_text()
    assert "## Part 1" in md and "## Part 2" in md and "## Part 3: fluid schemes" in md and "Morris" in md
    assert "total time" in stdout  # the script reports its run time


def test_one_entry_per_operator_and_kernel(study):
    _, res, _ = study
    part1 = res["part1"]
    assert set(part1) == set(OPERATORS)
    for op in OPERATORS:
        assert set(part1[op]) == set(KERNELS), op
        for kernel in KERNELS:
            for case in res["cases"]:
                rec = part1[op][kernel][case]
                assert len(rec["n"]) == len(rec["time_ms"]) >= 2
                assert all(t > 0 for t in rec["time_ms"])
    # whole runs: each test, each operator, with an error or a recorded failure and a wall time
    runs = res["part2"]
    for test in ("tank", "dam", "tg"):
        mine = [r for r in runs if r["test"] == test]
        assert {r["operator"] for r in mine} == set(OPERATORS), test
        for r in mine:
            assert r["wall_s"] > 0 and (r["error"] is not None or r["failed"])


def test_fpm_gradient_far_below_plain_sph_on_the_regular_lattice(study):
    _, res, _ = study
    for kernel in KERNELS:
        sph = res["part1"]["sph"][kernel]["regular"]["fields"]["quadratic"]["L2"]["gradient"]
        fpm = res["part1"]["fpm"][kernel]["regular"]["fields"]["quadratic"]["L2"]["gradient"]
        # FPM is exact for linear gradients (and the quadratic part cancels on a symmetric lattice); plain
        # SPH carries the lattice moment error, 0.1-0.7 % at a 3 dx support. The truncated Gaussian does not
        # vanish at its support, which lies on lattice distances (3 dx), so rounding keeps some of those
        # neighbours and drops others: its neighbourhoods are not exactly symmetric
        for s, f in zip(sph, fpm):
            assert s > 1e-4 and f < (0.05 * s if kernel == "gaussian" else 1e-10), (kernel, s, f)
        # and on the free boundary FPM's gradient of the smooth field is several times better
        trig_sph = res["part1"]["sph"][kernel]["free"]["fields"]["trig"]["L2"]["gradient"][-1]
        trig_fpm = res["part1"]["fpm"][kernel]["free"]["fields"]["trig"]["L2"]["gradient"][-1]
        assert trig_fpm < 0.5 * trig_sph, (kernel, trig_sph, trig_fpm)


def test_orders_are_finite(study):
    _, res, _ = study
    for op in OPERATORS:
        for kernel in KERNELS:
            for case in res["cases"]:
                fields = res["part1"][op][kernel][case]["fields"]
                # the smooth periodic field is never reproduced exactly: every order is fitted
                for norm, orders in fields["trig"]["order"].items():
                    for q, order in orders.items():
                        assert order is not None and math.isfinite(order), (op, kernel, case, norm, q)
                for orders in fields["quadratic"]["order"].values():
                    assert all(o is None or math.isfinite(o) for o in orders.values())
    # fpm2 reproduces the quadratic: its errors are round-off, so no order is fitted
    fpm2 = res["part1"]["fpm2"]["wendland"]["jitter20"]["fields"]["quadratic"]
    assert all(v < 1e-10 for v in fpm2["L2"]["laplacian"])
    assert fpm2["order"]["L2"]["laplacian"] is None


def _finite(*values):
    return all(v is not None and math.isfinite(v) for v in values)


def test_part3_one_entry_per_scheme(study):
    _, res, _ = study
    part3 = res["part3"]
    dam, tg = part3["dam"], part3["tg"]
    assert sorted(r["scheme"] for r in dam) == sorted(DAM_SCHEMES)  # --quick: one resolution
    assert sorted(r["scheme"] for r in tg) == sorted(TG_SCHEMES)
    for r in dam:
        assert r["failed"] is None, r["failed"]
        assert r["wall_s"] > 0 and r["steps"] > 0
        assert _finite(r["loss"], r["loss_mean"], r["loss_of_available"], r["max_rise"], *r["energy_ratio"], *r["t"])
        w = r["last_window"]
        assert w["min"] <= w["mean"] <= w["max"] and w["min"] <= r["energy_ratio"][-1] <= w["max"]
        assert 0.0 <= w["scatter"] < 0.5
        assert len(r["t"]) == len(r["energy_ratio"]) > 10 and r["energy_ratio"][0] == 1.0
    for r in tg:
        assert r["failed"] is None, r["failed"]
        assert r["wall_s"] > 0 and r["steps"] > 0 and _finite(r["rate"], r["error"], r["exact_rate"], r["growth"])
        assert len(r["t"]) == len(r["kinetic"]) == 11


def test_part3_physics(study):
    _, res, _ = study
    dam = res["part3"]["dam"]
    for r in dam:
        # walls and viscosity only take energy out: at the end every scheme is below its start, above the
        # fluid at rest on the floor, and it never rose more than the ~0.1 % of the first frames
        assert r["rest_ratio"] < r["energy_ratio"][-1] < 1.0, (r["scheme"], r["energy_ratio"][-1])
        assert r["rest_ratio"] < r["last_window"]["min"] and r["last_window"]["max"] < 1.0, r["last_window"]
        assert r["max_rise"] < 0.005, (r["scheme"], r["max_rise"])
        assert r["loss"] > 0.02, (r["scheme"], r["loss"])  # the impact at t sqrt(g/H) ~ 2.4 dissipates
    tg = {r["scheme"]: r for r in res["part3"]["tg"]}
    for r in tg.values():
        assert 0.0 < r["rate"] and r["exact_rate"] == tg["wcsph"]["exact_rate"]
    for scheme in DAM_SCHEMES:  # without the transport velocity the vortex's kinetic energy only decays
        assert tg[scheme]["growth"] < 1e-3, (scheme, tg[scheme]["growth"])
    # plain WCSPH (artificial viscosity, no shifting) lets the vortex degrade; delta+-SPH's shifting keeps it
    assert tg["wcsph"]["error"] > 3.0 * tg["delta_plus_sph"]["error"], (tg["wcsph"], tg["delta_plus_sph"])
    assert tg["delta_plus_sph"]["error"] < 0.25, tg["delta_plus_sph"]
    assert tg["delta_sph"]["error"] > tg["delta_plus_sph"]["error"]  # the same scheme without shifting


def _rerun(out, *flags):
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(out), *flags], check=False,
                          capture_output=True, text=True, timeout=480)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return (out / "results.md").read_text(), json.loads((out / "results.json").read_text())


def test_part3_alone_keeps_parts_1_and_2(study, tmp_path):
    out, res, _ = study
    for name in ("results.md", "results.json"):
        shutil.copy(out / name, tmp_path / name)
    md = (out / "results.md").read_text()
    # nothing run: results.md is written again from results.json, identical
    same, kept = _rerun(tmp_path, "--no-part1", "--no-runs", "--no-schemes", "--no-solids")
    assert same == md and kept["part1"] == res["part1"] and kept["part3"] == res["part3"]
    # part 3 alone (one cheap run): parts 1 and 2 and the header unchanged, part 3 replaced
    new, merged = _rerun(tmp_path, "--no-part1", "--no-runs", "--schemes-part3", "wcsph", "--scheme-dam", "",
                         "--scheme-tg", "10", "--no-solids")
    head = md.split("## Part 3")[0]
    assert new.startswith(head) and "## Part 3" in new and "| wcsph | 10 |" in new
    assert merged["part1"] == res["part1"] and merged["part2"] == res["part2"] and merged["meta"] == res["meta"]
    assert [r["scheme"] for r in merged["part3"]["tg"]] == ["wcsph"] and merged["part3"]["dam"] == []
    assert (tmp_path / "schemes_tg_error_vs_time.png").is_file()


def test_part4_solids_alone_keeps_parts_1_to_3(study, tmp_path):
    """Part 4 (scripts/solid_study.py) at its quick sizes (plate H/dx = 3, Taylor bar D0/dx = 4, bar in tension
    dx = 4 mm), every variant once: its section after the kept parts, its plot, and what holds even this
    coarse: the corrected plate is stiffer than the plain one (its period nearer theory), the Taylor bar at
    the scheme's alpha = 1 longer than at the scene's 0.2."""
    out, res, _ = study
    for name in ("results.md", "results.json"):
        shutil.copy(out / name, tmp_path / name)
    md = (out / "results.md").read_text()
    new, merged = _rerun(tmp_path, "--no-part1", "--no-runs", "--no-schemes")
    assert new.startswith(md.rstrip("\n")) and "## Part 4: solids" in new and merged["part3"] == res["part3"]
    assert (tmp_path / "solids_error_vs_time.png").read_bytes()[:8] == PNG_MAGIC
    rows = {(r["test"], r["variant"]): r for r in merged["part4"]["rows"]}
    assert len(rows) == 24 and all(r["wall_s"] > 0 and r["failed"] is None for r in rows.values()), rows
    assert rows["plate", "kgc, wendland h=dx"]["error"] < rows["plate", "sph, wendland h=1.5dx"]["error"]
    # total-Lagrangian: the amplitude leaves the period alone; the cantilever nearer Euler-Bernoulli than UL
    assert abs(rows["plate", "V_f 0.01, tl, wendland h=dx"]["value"] - rows["plate", "tl, wendland h=dx"]["value"]) < 0.01
    assert rows["cantilever", "tl, wendland h=1.5dx"]["error"] < rows["cantilever", "ul, kgc, wendland h=dx"]["error"]
    assert rows["taylor", "sph, alpha 1"]["value"] > rows["taylor", "sph, alpha 0.2"]["value"] > 0
    assert all(r["growth"] >= 1 for (test, _), r in rows.items() if test == "tension")
    # part 4 with no resolutions: each test's rows are kept from the run before, and results.md says so
    again, kept = _rerun(tmp_path, "--no-part1", "--no-runs", "--no-schemes", "--plate", "", "--cantilever", "",
                         "--taylor", "", "--tension", "")
    assert kept["part4"]["rows"] == merged["part4"]["rows"]
    assert sorted(kept["part4"]["meta"]["kept"]) == ["cantilever", "plate", "taylor", "tension"]
    assert "The taylor rows are kept from the run of" in again and "| kgc, wendland h=dx |" in again
