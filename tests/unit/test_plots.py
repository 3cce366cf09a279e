"""Unit tests for torchsph.plots: files are written, are PNGs, CSVs round-trip, the front is the fluid's."""

import csv
import math

import numpy as np
import pytest
import torch
from matplotlib._pylab_helpers import Gcf

from torchsph import plots
from torchsph.state import Kind

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def assert_png(path):
    assert path.is_file() and path.stat().st_size > 1000
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert Gcf.get_num_fig_managers() == 0  # nothing registered with pyplot, so nothing accumulates


def diag_rows(n=6):
    rows = []
    for k in range(n):
        t = 0.01 * k
        rows.append({"time": t, "step": k, "dt": 0.0 if k == 0 else 1e-3 * (1 + k),
                     "kinetic": 0.5 * k, "potential": 10.0 - 0.5 * k, "total": 10.0 - 1e-3 * k,
                     "mass": torch.tensor(2.0 + 1e-9 * k, dtype=torch.float64)})
    return rows


def test_diagnostics_csv_round_trip(tmp_path):
    rows = diag_rows()
    rows[2]["extra"] = 4.5  # keys beyond the standard ones get their own column
    path = tmp_path / "out" / "diagnostics.csv"
    plots.diagnostics_csv(rows, path)
    with open(path, newline="") as fh:
        back = list(csv.DictReader(fh))
    assert list(back[0]) == ["time", "step", "dt", "kinetic", "potential", "total", "mass", "extra"]
    assert len(back) == len(rows)
    for r, b in zip(rows, back):
        assert int(b["step"]) == r["step"]
        for key in ("time", "dt", "kinetic", "potential", "total", "mass"):
            assert float(b[key]) == float(r[key])  # full precision
    assert float(back[2]["extra"]) == 4.5 and back[0]["extra"] == ""


def test_diagnostics_png(tmp_path):
    path = tmp_path / "diagnostics.png"
    plots.diagnostics_png(diag_rows(), path, title="dam break")
    assert_png(path)


def test_front_png_default_and_custom_reference(tmp_path):
    L, g = 0.057, 9.81
    T = math.sqrt(L / (2 * g))
    t = np.linspace(0.0, 3 * T, 20)
    front = torch.tensor(L * (1 + 0.5 * (t / T) ** 2))
    path = tmp_path / "front.png"
    plots.front_png(t, front, path, L=L, T=T)
    assert_png(path)
    ref = tmp_path / "ref.csv"
    ref.write_text("# comment\na_inch,T,Z_over_a\n1.125,1.0,1.5\n2.25,2.0,2.5\n")
    plots.front_png(torch.tensor(t), front, tmp_path / "front2.png", L=L, T=T, reference_csv=ref)
    assert_png(tmp_path / "front2.png")


def test_martin_moyce_reference_has_both_column_sizes():
    ref = plots._read_martin_moyce(plots.MARTIN_MOYCE_CSV)
    assert sorted(ref) == [1.125, 2.25]
    for pts in ref.values():
        assert pts.shape[1] == 2 and len(pts) >= 10
        assert np.all(np.diff(pts[:, 0]) > 0) and np.all(np.diff(pts[:, 1]) > 0)  # the front only advances


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_snapshot_png(tmp_path, dim):
    gen = torch.Generator().manual_seed(dim)
    x = torch.rand(300, dim, dtype=torch.float64, generator=gen)
    kind = torch.zeros(300, dtype=torch.int64)
    kind[:40] = Kind.WALL
    p = 1000.0 * x[:, -1]
    path = tmp_path / f"snap{dim}.png"
    plots.snapshot_png(x, p, kind, path, title=f"{dim}-D")
    assert_png(path)


def test_snapshot_png_numpy_input(tmp_path):
    x = np.random.default_rng(0).random((50, 2))
    plots.snapshot_png(x, x[:, 0], np.zeros(50, dtype=int), tmp_path / "np.png", label="rho")
    assert_png(tmp_path / "np.png")
