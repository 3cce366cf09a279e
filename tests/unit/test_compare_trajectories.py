"""scripts/compare_trajectories.py: two recordings of the same code agree bit for bit, and a change
of one value in one field is reported (the net that the multi-body redesign is checked with)."""
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = [sys.executable, str(ROOT / "scripts" / "compare_trajectories.py")]


def test_recordings_repeat_and_a_change_is_caught(tmp_path):
    for name in ("a.npz", "b.npz"):
        subprocess.run([*SCRIPT, "record", str(tmp_path / name), "--only", "couette wcsph"], check=True,
                       capture_output=True, cwd=ROOT)
    same = subprocess.run([*SCRIPT, "compare", str(tmp_path / "a.npz"), str(tmp_path / "b.npz")],
                          capture_output=True, text=True, cwd=ROOT)
    assert same.returncode == 0, same.stdout
    assert "| couette wcsph | 0.0e+00 | 0.0e+00 | 0.0e+00 | 0.0e+00 |" in same.stdout
    kept = dict(np.load(tmp_path / "b.npz"))
    assert sorted({k.split("|")[2] for k in kept}, key=int) == ["0", "50", "100", "150", "200"]
    kept["couette wcsph|v|200"] = kept["couette wcsph|v|200"] * (1 + 1e-8)
    np.savez(tmp_path / "c.npz", **kept)
    changed = subprocess.run([*SCRIPT, "compare", str(tmp_path / "a.npz"), str(tmp_path / "c.npz")],
                             capture_output=True, text=True, cwd=ROOT)
    assert changed.returncode == 1 and "above: [('couette wcsph', 'v')]" in changed.stdout, changed.stdout
