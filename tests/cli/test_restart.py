"""Checkpoints, restarts, killed runs and unstable runs, through the real command line."""
import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
import torch
from clirun import torchsph

pytestmark = pytest.mark.slow  # real runs killed, interrupted and restarted

RUN = ["scene.dx=0.1", "dtype=float64", "output=minimal", "output.every=0.02"]


def _final_fields(run_dir):
    last = sorted((run_dir / "checkpoints").glob("step_*.pt"))[-1]
    body = torch.load(last, weights_only=True)["body"]["solver"]
    return body["fields"], body["time"], body["step"]


def test_restart_continues_bit_for_bit(tmp_path):
    whole, first, second = tmp_path / "whole", tmp_path / "first", tmp_path / "second"
    torchsph(*RUN, "t_end=0.2", f"output.dir={whole}", check=0)
    # stop at t = 0.1 (an end checkpoint), then continue to 0.2 from that folder
    torchsph(*RUN, "t_end=0.1", f"output.dir={first}", check=0)
    torchsph(*RUN, "t_end=0.2", f"restart={first}", f"output.dir={second}", check=0)
    a, ta, sa = _final_fields(whole)
    b, tb, sb = _final_fields(second)
    assert (ta, sa) == (tb, sb)
    assert set(a) == set(b)
    for name in a:
        assert torch.equal(a[name], b[name]), f"{name} differs after the restart"
    with h5py.File(whole / "trajectory.h5") as fa, h5py.File(second / "trajectory.h5") as fb:
        assert np.allclose(fb["time"][:], np.arange(0.1, 0.2001, 0.02))
        assert np.array_equal(fa["position"][-1], fb["position"][-1])


def test_an_unstable_run_continues_with_a_smaller_step(tmp_path):
    """Only the physics must match a checkpoint, not the integrator's safety settings: a run that blew
    up with a fixed step too large continues from its last good checkpoint with the adaptive step."""
    run, again = tmp_path / "run", tmp_path / "again"
    torchsph("scene.dx=0.1", "t_end=0.5", "integrator.dt=0.005", "output=minimal",
             f"output.dir={run}", check=3)
    proc = torchsph("scene.dx=0.1", "t_end=0.5", "integrator.cfl_acoustic=0.1", "output=minimal", f"restart={run}",
                    f"output.dir={again}", check=0)
    assert json.loads((again / "summary.json").read_text())["status"] == "ok", proc.stderr


def test_mismatched_and_damaged_checkpoints_are_refused(tmp_path):
    run = tmp_path / "run"
    torchsph(*RUN, "t_end=0.02", f"output.dir={run}", check=0)
    ckpt = sorted((run / "checkpoints").glob("step_*.pt"))[-1]
    proc = torchsph(*RUN, "scene.dx=0.125", "t_end=0.1", f"restart={ckpt}", f"output.dir={tmp_path / 'a'}", check=2)
    assert "different set-up" in proc.stderr and "scene" in proc.stderr and "Traceback" not in proc.stderr
    proc = torchsph(*RUN, "scheme=wcsph", "t_end=0.1", f"restart={ckpt}", f"output.dir={tmp_path / 'b'}", check=2)
    assert "scheme" in proc.stderr
    damaged = tmp_path / "damaged.pt"
    damaged.write_bytes(ckpt.read_bytes()[: ckpt.stat().st_size // 2])
    proc = torchsph(*RUN, "t_end=0.1", f"restart={damaged}", f"output.dir={tmp_path / 'c'}", check=2)
    assert "damaged" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    flipped = bytearray(ckpt.read_bytes())
    flipped[len(flipped) // 2] ^= 0xFF  # one byte inside the tensor data
    damaged.write_bytes(bytes(flipped))
    proc = torchsph(*RUN, "t_end=0.1", f"restart={damaged}", f"output.dir={tmp_path / 'd'}", check=2)
    assert "damaged" in proc.stderr and "Traceback" not in proc.stderr
    proc = torchsph(*RUN, "t_end=0.01", f"restart={ckpt}", f"output.dir={tmp_path / 'e'}", check=2)
    assert "t_end" in proc.stderr and "restart" in proc.stderr


def test_a_killed_run_leaves_a_readable_trajectory(tmp_path):
    run = tmp_path / "run"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-m", "torchsph", "scene.dx=0.1", "t_end=5", "output.every=0.005",
                             "output.quiet=true", f"output.dir={run}"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while len(list((run / "paraview").glob("*.vtp"))) < 6 and time.time() < deadline:
            time.sleep(0.2)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        proc.kill()
    with h5py.File(run / "trajectory.h5", "r") as f:
        frames = f["time"].shape[0]
        assert frames >= 5
        assert f["position"].shape[0] >= frames and f["pressure"].shape[0] >= frames
        assert np.isfinite(f["position"][frames - 1]).all()
        assert np.allclose(f["time"][:], 0.005 * np.arange(frames))


def test_an_unstable_run_stops_with_a_message_and_keeps_the_last_good_state(tmp_path):
    run = tmp_path / "run"
    # a fixed time step about 16 times the acoustic limit: the pressure waves blow up within a few steps
    proc = torchsph("scene.dx=0.1", "t_end=0.5", "integrator.dt=0.01", "integrator.check_every=1", f"output.dir={run}")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "unstable" in proc.stderr and "step" in proc.stderr and "likely cause" in proc.stderr
    with h5py.File(run / "trajectory.h5", "r") as f:
        assert f["time"].shape[0] >= 1
        assert np.isfinite(f["position"][-1]).all() and np.isfinite(f["density"][-1]).all()
        t_last = f["time"][-1]
    ckpt = sorted((run / "checkpoints").glob("step_*.pt"))[-1]
    body = torch.load(ckpt, weights_only=True)["body"]["solver"]
    assert body["time"] == t_last and all(torch.isfinite(v).all() for v in body["fields"].values())
    assert (run / "diagnostics.png").is_file()


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_sigint_stop_gracefully(tmp_path, sig, code):
    """SIGTERM (what Slurm sends) stops a run as Ctrl-C does: last frame, checkpoint and summary written,
    no traceback; a second signal during the wrap-up is ignored."""
    run = tmp_path / "run"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-m", "torchsph", "scene.dx=0.1", "t_end=5", "output.every=0.005",
                             "output.quiet=true", f"output.dir={run}"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 120
        while len(list((run / "paraview").glob("*.vtp"))) < 4 and time.time() < deadline:
            time.sleep(0.2)
        proc.send_signal(sig)
        time.sleep(0.05)
        proc.send_signal(sig)  # a second one, during the wrap-up
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == code, err
    assert "Traceback" not in err and "stopped" in err, err
    summary = json.loads((run / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["exit_code"] == code
    assert summary["message"] == f"stopped by {signal.Signals(sig).name}"
    ckpt = sorted((run / "checkpoints").glob("step_*.pt"))[-1]
    with h5py.File(run / "trajectory.h5", "r") as f:
        t_last = f["time"][-1]
        assert np.isfinite(f["position"][-1]).all()
    assert torch.load(ckpt, weights_only=True)["body"]["solver"]["time"] == t_last


def test_a_signal_while_a_frame_is_written_waits_for_the_frame(tmp_path, monkeypatch):
    """The signal lands inside the trajectory write of the third frame (as it can under load): the frame
    is finished first, so the trajectory and the last checkpoint end at the same state."""
    from torchsph.cli import validate
    from torchsph.io.hdf5 import TrajectoryWriter
    from torchsph.run import run

    real, calls = TrajectoryWriter.write, []

    def write_then_signal(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            os.kill(os.getpid(), signal.SIGTERM)  # delivered before the write below returns
            time.sleep(0.05)
        return real(self, *args, **kwargs)

    monkeypatch.setattr(TrajectoryWriter, "write", write_then_signal)
    out = tmp_path / "run"
    cfg = validate(["scene.dx=0.1", "t_end=1", "output.every=0.01", "output.quiet=true", "output.vtk=false",
                    "output.plots=false", f"output.dir={out}"])
    assert run(cfg, out) == 143
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["message"] == "stopped by SIGTERM"
    with h5py.File(out / "trajectory.h5", "r") as f:
        times = f["time"][:]
    ckpt = sorted((out / "checkpoints").glob("step_*.pt"))[-1]
    assert len(times) == 3 and abs(times[-1] - 0.02) < 1e-12
    assert torch.load(ckpt, weights_only=True)["body"]["solver"]["time"] == times[-1]
