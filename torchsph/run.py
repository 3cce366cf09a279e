"""One run as the command line makes it: build the scene and solver from a resolved config, write
frames (HDF5, ParaView), probes, diagnostics and checkpoints as it goes, plot and summarise at the end.

Hydra-free: `run(cfg, out_dir)` takes the resolved config as a nested dict (see conf/) and returns
an exit code (EXIT_OK, EXIT_CONFIG, EXIT_UNSTABLE); torchsph.cli wraps it in the Hydra app. It hands the
run to the config's stepper (torchsph.steppers; `run_sph` is the built-in one). What another stepper
builds on: build, FixedTimeStep, RunFiles, wrap_up_files, write_failure, summarise, summary_text,
write_summary and the EXIT_* codes.
"""
from __future__ import annotations

import contextlib
import importlib
import json
import math
import os
import shutil
import signal
import sys
import threading
import time
from pathlib import Path

import torch
import yaml

from . import __version__
from .config import DTYPES, SCENE_DEFAULTED, ConfigError, check, check_probes
from .diagnostics import SimulationError, body_totals
from .fields import FIELDS
from .progress import Progress
from .scenes import make_scene
from .solver import Solver
from .state import Kind

EXIT_OK, EXIT_CONFIG, EXIT_UNSTABLE, EXIT_WRITE, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 2, 3, 4, 130, 143
STATUS = {EXIT_OK: "ok", EXIT_UNSTABLE: "unstable", EXIT_WRITE: "write_failed"}  # else "interrupted"
WRAP_UP_RESERVE = 16 << 20  # bytes kept free for the wrap-up's CSV, plots and summary
FRAMES_BY_DEFAULT, CHECKPOINTS_BY_DEFAULT = 50, 4
KIND_NAMES = {int(k): k.name.lower() for k in Kind}


class FixedTimeStep:
    """A constant time step (`integrator.dt`) in place of the adaptive controller, so that a frame is
    a fixed number of steps (datasets for learned simulators). `limits` still reports the adaptive
    limits, so a dt above them can be seen in diagnostics; an unstable run stops as usual."""

    def __init__(self, dt: float, adaptive):
        self.dt, self.adaptive = float(dt), adaptive

    def limits(self, state) -> dict[str, float]:
        return self.adaptive.limits(state)

    def __call__(self, state) -> float:
        return self.dt


def build(cfg: dict) -> Solver:
    """Scene and solver from a checked config."""
    dtype = DTYPES[cfg["dtype"]]
    scene_cfg = {k: v for k, v in cfg["scene"].items() if k != "name" and v is not None}
    if cfg.get("t_end") is not None:
        scene_cfg["t_end"] = cfg["t_end"]
    try:
        scene = make_scene(cfg["scene"]["name"], dtype=dtype, device=cfg["device"], **scene_cfg)
    except ValueError as err:  # impossible geometry: no particle fits, or too many for the memory
        raise ConfigError(f"scene {cfg['scene']['name']} (scene.dx={cfg['scene'].get('dx')}): {err}") from None
    integ = cfg["integrator"]
    solver = Solver(scene, scheme=cfg["scheme"]["name"], kernel=cfg["kernel"]["name"],
                    h_over_dx=cfg["kernel"]["h_over_dx"], dtype=dtype, device=cfg["device"], skin=integ["skin"],
                    effects=tuple(cfg.get("effects") or ()),
                    physics={**{k: v for k, v in cfg["scheme"].items()
                                if k != "name" and not (v is None and k in SCENE_DEFAULTED)},
                           "operator": cfg.get("operator", "sph")},
                    cfl={k: integ[k] for k in ("cfl_acoustic", "cfl_force", "cfl_viscous")},
                    check_every=integ["check_every"], compile=cfg.get("compile", False))
    if integ.get("dt") is not None:
        solver.timestep = FixedTimeStep(integ["dt"], solver.timestep)
    return solver


class OutOfSpace(OSError):
    """The disk of the run's folder is about to be full: raised before a frame or checkpoint is written
    that might not fit, so every file already there stays whole and the wrap-up still has room."""


class RunFiles:
    """Everything a run writes into its folder, frame by frame.

    Before each frame and checkpoint the free space of the folder's disk is compared with what the write
    needs (the state's bytes: a trajectory row and a ParaView file per frame, the whole state per
    checkpoint) plus what the wrap-up needs (a checkpoint and WRAP_UP_RESERVE); too little raises
    OutOfSpace, which the run turns into a clean stop (EXIT_WRITE)."""

    def __init__(self, out_dir: Path, cfg: dict, solver: Solver):
        from .io.hdf5 import TrajectoryWriter
        from .probes import ProbeRecorder

        self.dir, self.cfg, self.solver = out_dir, cfg, solver
        out = cfg["output"]
        state = solver.state
        probes = dict(solver.scene.probes, **(out.get("probes") or {}))
        check_probes(probes, state.dim, solver.box.lo.tolist(), solver.box.hi.tolist())
        missing = [f for f in out["probe_fields"] if f not in state] if probes else []
        if missing:
            raise ConfigError(f"output.probe_fields: {missing[0]!r} is not a field of this run; allowed: "
                              f"{', '.join(solver.fields)}")
        # the constants are written once; a step's internal coefficients not at all
        self.saved = [FIELDS[k] for k in solver.fields if FIELDS[k].role != "static" and FIELDS[k].saved]
        fields = {f.output: (tuple(state[f.name].shape[1:]), f.unit) for f in self.saved}
        # the body of each particle and the scene's other constants (conductivity, ...), written once
        static = {"body": (state.body, "1")} | {FIELDS[k].output: (state[k], FIELDS[k].unit) for k in solver.fields
                                                 if FIELDS[k].role == "static" and k != "m"}
        attrs = {"config": yaml.safe_dump(cfg, sort_keys=False), "version": __version__, "dim": state.dim,
                 "scene": solver.scene.name, "scheme": solver.scheme_name, "kernel": solver.kernel.name,
                 "dx": solver.scene.dx, "h": solver.h,
                 "bodies": json.dumps([{"name": b.name, "role": b.role} for b in solver.scene.bodies])}
        self.trajectory = TrajectoryWriter(out_dir / "trajectory.h5", state.kind, state["m"], fields, attrs,
                                           particle_type_names=KIND_NAMES, static=static)
        self.vtk, self.skipped = None, []  # skipped: what an uninstalled optional library leaves unwritten
        if out["vtk"] and _installed("pyvista", "paraview/", "vtk", self.skipped):
            from .io.vtk import ParaViewSeries
            self.vtk = ParaViewSeries(out_dir / "paraview", "frames",
                                      static={"particle_type": state.kind, "mass": state["m"],
                                              **{k: v for k, (v, _) in static.items()}})
        self.plots = bool(out["plots"]) and _installed("matplotlib", "the PNG plots", "plots", self.skipped)
        self.probes = ProbeRecorder(list(probes), list(probes.values()), list(out["probe_fields"]),
                                    out_dir / "probes.csv", solver.kernel, solver.h, solver.box) if probes else None
        self.rows: list[dict] = []
        self.hooks = [make(solver.scene) for make in solver.scene.hooks]  # on_frame, finish: the scene's own
        self.checkpoints: list[Path] = []
        self.next_checkpoint = math.inf
        self.last_written = -math.inf
        self.signals_held = contextlib.nullcontext  # the run's signal handling sets its own (run_sph)

    def _state_bytes(self, state) -> int:
        return sum(t.numel() * t.element_size() for t in state.fields.values())

    def _need(self, nbytes: int, what: str) -> None:
        free = shutil.disk_usage(self.dir).free
        if free < nbytes + self._state_bytes(self.solver.state) + WRAP_UP_RESERVE:
            raise OutOfSpace(f"the disk of {self.dir} is nearly full ({free / 2**20:.1f} MiB left, {what} needs "
                             f"{nbytes / 2**20:.1f} MiB and the wrap-up {WRAP_UP_RESERVE / 2**20:.0f} MiB more); "
                             f"free space or choose an output.dir on another disk")

    def frame(self, state) -> None:
        with self.signals_held():  # a stop signal waits until the frame (and its checkpoint) is whole
            self._frame(state)

    def _frame(self, state) -> None:
        if state.time <= self.last_written:
            return
        self._need(2 * self._state_bytes(state) * (2 if self.vtk is not None else 1), "a frame")
        self.last_written = state.time
        self.trajectory.write(state.time, {f.output: state[f.name] for f in self.saved})
        if self.vtk is not None:
            self.vtk.write(state.time, state["x"], {f.output: state[f.name] for f in self.saved if f.name != "x"})
        fluid = state.is_kind(Kind.FLUID)
        if self.probes is not None:
            self.probes.record(state.time, state["x"], state.fields, state["m"] / state["rho"], fluid)
        totals = {k: float(v) for k, v in body_totals(state, self.solver.physics.g).items() if k != "momentum"}
        totals.update(self.solver.diagnostics(state))  # what the step's terms report per frame
        # dt: the adaptive controller's step at this state (the step taken was shortened to hit the frame)
        self.rows.append({"time": state.time, "step": state.step, "dt": self.solver.timestep(state), **totals})
        for hook in self.hooks:
            hook.on_frame(state)
        if state.time >= self.next_checkpoint - 1e-12:
            self.checkpoint()
            self.next_checkpoint += self.checkpoint_every

    def schedule_checkpoints(self, every: float, t_start: float) -> None:
        self.checkpoint_every, self.next_checkpoint = every, t_start + every

    def checkpoint(self, final: bool = False) -> Path:
        """Save the solver's state; the final one (at the wrap-up) may use the space kept for it."""
        from .io import checkpoint
        state = self.solver.state
        path = self.dir / "checkpoints" / f"step_{state.step:08d}.pt"
        if not self.checkpoints or self.checkpoints[-1] != path:
            if not final:
                self._need(self._state_bytes(state), "a checkpoint")
            checkpoint.save(path, self.solver.state_dict(), self.cfg)
            self.checkpoints.append(path)
        return path

    def finish(self) -> None:
        """Close the series and draw the plots (after a failure too: what was recorded is shown)."""
        from . import plots
        self.trajectory.close()
        plots.diagnostics_csv(self.rows, self.dir / "diagnostics.csv")
        for hook in self.hooks:
            hook.finish(self.dir, self.plots)
        if not self.plots:
            return
        scene, state = self.solver.scene, self.solver.state
        plots.diagnostics_png(self.rows, self.dir / "diagnostics.png", title=scene.name)
        name, roles = scene.snapshot
        coloured = torch.tensor([b.role in roles for b in scene.bodies], device=state.body.device)[state.body]
        plots.snapshot_png(state["x"], state[name], (~coloured).long(), self.dir / "snapshot.png",
                           label=f"{name} ({FIELDS[name].unit})", title=f"{scene.name}, t = {state.time:.4g} s")
        if self.probes is not None:
            self.probes.plot(self.dir / "probes.png", scene.scales)


def _installed(module: str, what: str, extra: str, skipped: list) -> bool:
    """Whether an optional library of the outputs imports; if not, note what is left unwritten and how
    to get it (plotting and ParaView are extras: the solver does not need them)."""
    try:
        importlib.import_module(module)
        return True
    except ImportError:
        skipped.append(f"{what} ({module} is not installed: pip install 'torchsph[{extra}]')")
        return False


def run(cfg: dict, out_dir, interactive: bool | None = None) -> int:
    """Run one config into out_dir with its stepper (torchsph.steppers); returns the exit code. A bad
    config -> one line on stderr, EXIT_CONFIG."""
    from .steppers import get
    try:
        check(cfg)  # the stepper's own settings included
        stepper = get(cfg.get("stepper", "sph"))
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_CONFIG
    return stepper.run(cfg, Path(out_dir), interactive=interactive)


def run_sph(cfg: dict, out_dir: Path, interactive: bool | None = None) -> int:
    """The SPH step's run: scene, solver and files from a checked config, frames to t_end, the wrap-up."""
    from .io.checkpoint import CheckpointError, load
    out_dir = Path(out_dir)
    try:
        if (out_dir / "trajectory.h5").exists():
            raise ConfigError(f"output.dir={out_dir} already holds a run (trajectory.h5); choose another "
                              f"output.dir, or restart=<that folder> to continue it into a new one")
        torch.manual_seed(cfg["seed"])
        solver = build(cfg)
        if cfg.get("restart") is not None:
            solver.load_state_dict(load(cfg["restart"], cfg))
        t_start = solver.state.time
        t_end = cfg["t_end"] if cfg.get("t_end") is not None else solver.scene.t_end
        if t_end <= t_start:
            raise ConfigError(f"t_end={t_end:.6g}: must be after the start time {t_start:.6g} s of the restart")
        out_dir.mkdir(parents=True, exist_ok=True)
        files = RunFiles(out_dir, cfg, solver)
    except (ConfigError, CheckpointError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_CONFIG

    out = cfg["output"]
    every = out["every"] or (t_end - t_start) / FRAMES_BY_DEFAULT
    files.schedule_checkpoints(out["checkpoint_every"] or (t_end - t_start) / CHECKPOINTS_BY_DEFAULT, t_start)
    quiet = out["quiet"]
    if not quiet:
        n_fluid = int(solver.state.is_kind(Kind.FLUID).sum())
        print(f"{solver.scene.name}: {solver.state.n} particles ({n_fluid} fluid), dx = {solver.scene.dx:.4g} m, "
              f"scheme {solver.scheme_name}, kernel {solver.kernel.name}, {cfg['dtype']} on {cfg['device']}, "
              f"t = {t_start:.4g} -> {t_end:.4g} s, frames every {every:.4g} s -> {out_dir}", flush=True)
    progress = Progress(t_start, t_end, quiet=quiet, interactive=interactive)
    step0, wall0, code, failure = solver.state.step, time.perf_counter(), EXIT_OK, None
    with _signals_as_interrupts() as received:
        files.signals_held = received["held"]
        try:
            solver.run(t_end, every=every, on_frame=files.frame, progress=progress.update, hooks=files.hooks)
        except SimulationError as err:
            code, failure = EXIT_UNSTABLE, str(err)
        except KeyboardInterrupt:
            code, failure = received.get("code", EXIT_INTERRUPTED), received.get("why", "interrupted by the user")
        except OSError as err:  # a full disk, a quota, a folder removed or made read-only during the run
            code, failure = EXIT_WRITE, write_failure(err, out_dir)
        received["wrapping_up"] = True  # from here on a signal is noted, not raised: the files get written
        return _wrap_up(solver, files, progress, out_dir, wall0, step0, code, failure, quiet)


class SPHStepper:
    """The built-in stepper (torchsph.steppers): config.check covers every setting of an SPH run."""

    @staticmethod
    def check_config(cfg: dict) -> None:
        pass

    run = staticmethod(run_sph)


SPH_STEPPER = SPHStepper()


@contextlib.contextmanager
def _signals_as_interrupts():
    """SIGTERM (what Slurm and most schedulers send) stops a run as Ctrl-C does: the loop ends, the last
    good frame, a checkpoint and the summary are written. A signal that comes while a frame is being
    written is held until the frame is whole (`received["held"]()`, RunFiles.frame), so the trajectory and
    the checkpoint always end at the same state. Once the wrap-up has begun a further signal is ignored
    rather than raised, so it cannot leave half-written files or a traceback. Yields a dict that records
    which signal came (its exit code and reason)."""
    received: dict = {"held": contextlib.nullcontext}
    if threading.current_thread() is not threading.main_thread():  # signals reach the main thread only
        yield received
        return

    def handler(signum, frame):
        if received.get("wrapping_up") or "code" in received:
            return
        received.update(code=EXIT_TERMINATED if signum == signal.SIGTERM else EXIT_INTERRUPTED,
                        why=f"stopped by {signal.Signals(signum).name}")
        if not received.get("holding"):
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def held():
        received["holding"] = True
        try:
            yield
        finally:
            received["holding"] = False
        if "code" in received and not received.get("wrapping_up"):
            raise KeyboardInterrupt

    received["held"] = held
    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield received
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def write_failure(err: OSError, out_dir: Path) -> str:
    """One line for a write that failed or would not fit."""
    if isinstance(err, OutOfSpace):
        return str(err)
    where = err.filename or out_dir
    return f"cannot write {where}: {err.strerror or err}; free space or choose another output.dir"


def wrap_up_files(solver, files: RunFiles, write_failed: bool) -> list[str]:
    """The last frame (unless writing is what failed), the final checkpoint, the CSV and plots, each
    tried on its own, so one that fails does not keep the others from being written; returns what failed."""
    steps = [("the last checkpoint", lambda: files.checkpoint(final=True)), ("the CSV and plots", files.finish)]
    if not write_failed:
        steps.insert(0, ("the last frame", lambda: files.frame(solver.state)))
    failed = []
    for what, step in steps:
        try:
            step()
        except OSError as err:
            failed.append(f"{what} ({err.strerror or err})")
    return failed


def write_summary(out_dir: Path, summary: dict, report: str) -> bool:
    """timings.txt and summary.json, each through a temporary file, so neither is ever left half written."""
    try:
        for name, text in (("timings.txt", report + "\n"), ("summary.json", json.dumps(summary, indent=2))):
            tmp = out_dir / f".{name}.tmp"
            try:
                tmp.write_text(text)
                os.replace(tmp, out_dir / name)
            finally:
                tmp.unlink(missing_ok=True)
        return True
    except OSError:
        return False


def _wrap_up(solver, files, progress, out_dir, wall0, step0, code, failure, quiet) -> int:
    """Write the run's last files and report; returns the exit code (EXIT_WRITE if a file of a run that
    had ended well could not be written)."""
    wall = time.perf_counter() - wall0
    progress.close(solver.state)
    unwritten = wrap_up_files(solver, files, code == EXIT_WRITE)
    if unwritten and code == EXIT_OK:
        code, failure = EXIT_WRITE, f"the run ended, but not every file could be written into {out_dir}"
    summary = summarise(solver, files, wall, solver.state.step - step0, code, failure, out_dir)
    if not write_summary(out_dir, summary, solver.report()):
        unwritten.append("summary.json")
    if failure is not None:
        kept = (f"checkpoint {files.checkpoints[-1]}" if files.checkpoints else "no checkpoint")
        lost = f"; not written: {', '.join(unwritten)}" if unwritten else ""
        if code == EXIT_WRITE:
            print(f"stopped: {failure}; kept: {files.trajectory.n_frames} frames in trajectory.h5 and {kept}{lost}",
                  file=sys.stderr)
        else:
            print(f"{'unstable' if code == EXIT_UNSTABLE else 'stopped'}: {failure}\n  the last good state "
                  f"(t = {solver.state.time:.6g} s) is the last frame of trajectory.h5 and {kept}{lost}",
                  file=sys.stderr)
    if not quiet:
        print(summary_text(summary))
    return code


def _driven(scene) -> bool:
    """Whether a body of the scene moves at a velocity it holds fixed (kalthoff_winkler's struck edge)."""
    return any(b.moves and "v" in b.fixed for b in scene.bodies)


def summarise(solver: Solver, files: RunFiles, wall: float, steps: int, code: int, failure, out_dir: Path) -> dict:
    """What summary.json holds for a run that took `steps` steps in `wall` seconds and ended with `code`."""
    e0, e1 = solver.initial_totals, solver.totals()
    mass0, energy0 = float(e0["mass"]), float(e0["total"])
    # a flow that starts at rest with no potential energy (Couette, the cavity, the droplet) has none to drift
    # from, nor a solid at rest whose strain energy is round-off (the cantilever, loaded from rest)
    energy_scale = max(abs(energy0), abs(float(e0["kinetic"])))
    energy_scale = energy_scale if energy_scale > 1e-6 * abs(float(e1["total"])) else 0.0
    if _driven(solver.scene):  # a body moved at a prescribed velocity does work: the energy is not kept
        energy_scale = 0.0
    state = solver.state
    return {
        "status": STATUS.get(code, "interrupted"),
        "exit_code": code, "message": failure, "scene": solver.scene.name, "scheme": solver.scheme_name,
        "kernel": solver.kernel.name, "h_over_dx": solver.h / solver.scene.dx, "dtype": str(solver.dtype).removeprefix("torch."),
        "formulations": {b.name: b.formulation for b in solver.scene.bodies if b.role == "solid"},
        "particles": state.n, "fluid_particles": int(state.is_kind(Kind.FLUID).sum()),
        "steps": steps, "time": state.time, "wall_s": wall,
        "particle_steps_per_s": state.n * steps / max(wall, 1e-9),
        "mass_drift": (float(e1["mass"]) - mass0) / mass0 if mass0 > 0 else None,
        "heat_change": (float(e1["thermal"]) - float(e0["thermal"])) / float(e0["thermal"]) if "thermal" in e0 else None,
        "energy_drift": (float(e1["total"]) - energy0) / energy_scale if energy_scale > 0 else None,
        "driven": _driven(solver.scene),
        "operator": solver.physics.operator, "fallback_particle_steps": int(solver.counters().get("fallback_particle_steps", 0)),
        "frames": files.trajectory.n_frames, "output_dir": str(out_dir),
        "files": sorted({p.name for p in out_dir.iterdir() if not p.name.startswith(".")} | {"summary.json"}),
        "checkpoints": [str(p) for p in files.checkpoints], "not_written": files.skipped,
        "results": {name: value for hook in files.hooks for name, value in hook.summary().items()},
    }


def summary_text(s: dict) -> str:
    """The summary printed at the end of a run, from summarise()'s dict."""
    return "\n".join([
        f"{s['scene']} {s['status']}: t = {s['time']:.4g} s after {s['steps']} steps",
        f"  particles     {s['particles']:,} ({s['fluid_particles']:,} fluid)",
        f"  wall time     {s['wall_s']:.1f} s, {s['particle_steps_per_s'] / 1e6:.3g} M particle-steps/s",
        *([f"  mass drift    {s['mass_drift']:+.3g} (relative)"] if s["mass_drift"] is not None else []),
        *([f"  heat change   {100 * s['heat_change']:+.3g} % of the initial heat (conserved unless a body holds T fixed)"]
          if s.get("heat_change") is not None else []),
        "  energy drift  - (a body driven at a prescribed velocity does work on the run)"
        if s["energy_drift"] is None and s.get("driven") else
        "  energy drift  - (the run starts with no mechanical energy)" if s["energy_drift"] is None
        else f"  energy drift  {100 * s['energy_drift']:+.3g} % of the initial mechanical energy",
        *([f"  operator      {s['operator']}: {s['fallback_particle_steps']:,} particle-steps fell back to a "
           f"simpler operator"] if s["operator"] != "sph" else []),
        *[f"  {name:<13} {value:.6g}" for name, value in s.get("results", {}).items() if value is not None],
        f"  files in      {s['output_dir']}: {', '.join(s['files'])}",
        *[f"  not written   {what}" for what in s.get("not_written", [])],
    ])
