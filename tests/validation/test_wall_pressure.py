"""Dam break on a wall (Buchner 2002; Marrone et al. 2011, sec. 5.1): the pressure at probe P1 on the
far wall against Buchner's experimental P1 series (torchsph/data/buchner_2002_p1.csv, the
TrixiParticles.jl digitisation; its header names the source), through scripts/wall_pressure.py as a
user runs it, at H/dx = 12 with --threads 1 (measured on a 2-core machine shared with other jobs:
1.5 to 3 minutes of solving, wcsph 19-46 s, delta_sph 28-59 s, riemann 43-75 s). The experiment's
first impact, impact peak and plateau are read from the CSV here, independently of the script, and
the cures (delta-SPH's density diffusion, the Riemann fluxes) are held to them, and to removing the
high-frequency pressure noise of plain WCSPH.

From the file: p / (rho g H) first exceeds 0.3 at t sqrt(g/H) = 2.573 (linear interpolation between
its points), the impact peak is 0.687 (t* = 2.77), the plateau (mean over 4 < t* < 5.5) 0.538.
Measured (H/dx = 12, float32; the same with --threads 1 and 2), in t* and p / (rho g H):
first impact 2.58 (wcsph), 2.54 (delta_sph), 2.42 (riemann); impact peak 3.64, 4.92, 2.09 (ratios to
the experiment 5.3, 7.2, 3.0); plateau 0.498, 0.581, 0.676 (-7 %, +8 %, +26 %); noise 1.36, 0.46, 0.29.
Plain wcsph's figures are the least repeatable: before splashes released their tension (terms.splash)
they were 2.66, 16.0, 0.583 and noise 2.43, and small changes of the splash's treatment gave a noise
of 1.9 to 6.6; delta_sph's and riemann's moved by under 1 %.
At H/dx = 20 (measured once): first impact 2.62, 2.64, 2.46; peak 5.76, 1.19, 2.14; plateau 0.626,
0.609, 0.682; noise 1.39, 0.17, 0.25.
The tolerances below are 1.5 times those measured errors at H/dx = 12, rounded down. delta_sph and
riemann reach P1 before the experiment (measured: by 0.03 and 0.15 in t*). That is the expected
direction: the runs release the column at once, the experiment's gate is lifted in a finite time,
which holds its front back (as for Martin & Moyce's fronts, test_dam_break.py); this cause is the
known one, not measured here. Only plain wcsph at H/dx = 12 arrives later (measured: by 0.09).
The experiment's sensor is centred at 0.267 H, the scene's probe at 0.2 H, lower, which by itself
raises the hydrostatic plateau by about 0.07 (estimated, not measured): part of riemann's +26 %.
"""
import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # three dam breaks to t sqrt(g/H) = 8 (about 2 minutes)

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "wall_pressure.py"
EXPERIMENT = ROOT / "torchsph" / "data" / "buchner_2002_p1.csv"  # the copy shipped in the package

# 1.5 x the error measured at H/dx = 12, rounded down: first impact |t* - experiment's|; impact
# peak between the experiment's and this multiple of it; plateau |relative error|
TOLERANCE = {"delta_sph": {"first_impact": 0.045, "peak_ratio": 10.0, "plateau": 0.11},
             "riemann": {"first_impact": 0.22, "peak_ratio": 4.0, "plateau": 0.38}}
# the cure's noise over plain wcsph's: 1.5 x the measured ratio (0.34 and 0.21), rounded down
NOISE_RATIO = {"delta_sph": 0.5, "riemann": 0.31}


def buchner_2002_p1() -> tuple[np.ndarray, np.ndarray]:
    with open(EXPERIMENT, newline="") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.lstrip().startswith("#")))
    return np.array([float(r["t_star"]) for r in rows]), np.array([float(r["p_star"]) for r in rows])


@pytest.fixture(scope="module")
def experiment() -> dict[str, float]:
    """The experiment's figures, from its points: the first crossing of 0.3 (linear interpolation),
    the largest point before t* = 4, the mean of the interpolated series over 4 < t* < 5.5."""
    t, p = buchner_2002_p1()
    i = int(np.argmax(p > 0.3))
    grid = np.linspace(4.0, 5.5, 1501)
    return {"first_impact": float(t[i - 1] + (0.3 - p[i - 1]) / (p[i] - p[i - 1]) * (t[i] - t[i - 1])),
            "peak": float(p[t < 4.0].max()),
            "plateau": float(np.interp(grid, t, p).mean())}


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    out = tmp_path_factory.mktemp("wall_pressure")
    subprocess.run([sys.executable, str(SCRIPT), "--dx", str(1.0 / 12), "--schemes", "wcsph,delta_sph,riemann",
                    "--threads", "1", "--out", str(out / "p1.png"), "--json", str(out / "p1.json")], check=True)
    assert (out / "p1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return json.loads((out / "p1.json").read_text())


def test_the_experimental_file_holds_the_published_series():
    t, p = buchner_2002_p1()
    assert len(t) == 98 and np.all(np.diff(t) > 0)
    assert (t[0], p[0], t[-1], p[-1]) == (2.02512, -0.01792, 7.29946, 0.41565)
    header = EXPERIMENT.read_text()
    assert "Buchner" in header and "Marrone" in header and "TrixiParticles.jl" in header


def test_the_script_reports_the_experiments_figures(figures, experiment):
    reported = figures["experiment"]  # from the file interpolated onto the runs' grid of 0.02
    assert abs(reported["first_impact"] - experiment["first_impact"]) <= 0.02, reported
    assert reported["peak"] == pytest.approx(experiment["peak"], rel=0.01), reported
    assert reported["plateau"] == pytest.approx(experiment["plateau"], rel=0.01), reported
    for scheme in ("wcsph", "delta_sph", "riemann"):
        versus = figures[scheme]["vs_experiment"]
        assert set(versus) == {"first_impact_dt", "peak_ratio", "plateau_error", "second_peak_ratio", "rms_error"}
        assert versus["first_impact_dt"] == pytest.approx(figures[scheme]["first_impact"] - reported["first_impact"])


@pytest.mark.parametrize("scheme", ["delta_sph", "riemann"])
def test_the_cures_remove_the_pressure_noise_of_plain_wcsph(figures, scheme):
    assert figures[scheme]["noise"] < NOISE_RATIO[scheme] * figures["wcsph"]["noise"], figures


@pytest.mark.parametrize("scheme", ["delta_sph", "riemann"])
def test_first_impact_against_the_experiment(figures, experiment, scheme):
    f = figures[scheme]
    assert abs(f["first_impact"] - experiment["first_impact"]) <= TOLERANCE[scheme]["first_impact"], (f, experiment)


@pytest.mark.parametrize("scheme", ["delta_sph", "riemann"])
def test_impact_peak_against_the_experiment(figures, experiment, scheme):
    ratio = figures[scheme]["peak"] / experiment["peak"]
    assert 1.0 <= ratio <= TOLERANCE[scheme]["peak_ratio"], (figures[scheme], experiment)


@pytest.mark.parametrize("scheme", ["delta_sph", "riemann"])
def test_plateau_against_the_experiment(figures, experiment, scheme):
    error = figures[scheme]["plateau"] / experiment["plateau"] - 1.0
    assert abs(error) <= TOLERANCE[scheme]["plateau"], (figures[scheme], experiment)
