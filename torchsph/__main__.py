"""Run a named scene from the command line and print a summary.

    python -m torchsph                                   # dam_break_2d, the default scene
    python -m torchsph hydrostatic_tank --dx 0.02 --t-end 2 --scheme wcsph
"""
from __future__ import annotations

import argparse
import sys
import time

import torch

from .diagnostics import SimulationError
from .kernels import KERNELS
from .scenes import SCENES, make_scene
from .schemes import SCHEMES
from .solver import Solver
from .state import Kind


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m torchsph", description="Run a torchsph scene.")
    ap.add_argument("scene", nargs="?", default="dam_break_2d", choices=sorted(SCENES))
    ap.add_argument("--dx", type=float, default=None, help="particle spacing in metres (scene default if unset)")
    ap.add_argument("--t-end", type=float, default=None, help="end time in seconds (scene default if unset)")
    ap.add_argument("--scheme", default="delta_sph", choices=sorted(SCHEMES))
    ap.add_argument("--kernel", default="wendland", choices=list(KERNELS))
    ap.add_argument("--dtype", default="float32", choices=["float32", "float64"])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--compile", action="store_true", help="fuse the step with torch.compile (pays off on long runs)")
    args = ap.parse_args(argv)

    dtype = getattr(torch, args.dtype)
    params = {"dtype": dtype} | ({"dx": args.dx} if args.dx is not None else {})
    try:
        scene = make_scene(args.scene, **params)
        solver = Solver(scene, scheme=args.scheme, kernel=args.kernel, dtype=dtype, device=args.device,
                        compile=args.compile)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    t_end = args.t_end if args.t_end is not None else scene.t_end
    n_fluid = int(solver.state.is_kind(Kind.FLUID).sum())
    print(f"{scene.name}: {solver.state.n} particles ({n_fluid} fluid), dx = {scene.dx:.4g} m, "
          f"scheme {args.scheme}, kernel {args.kernel}, t_end = {t_end:.4g} s")
    last = [time.perf_counter()]

    def progress(state):
        now = time.perf_counter()
        if now - last[0] > 5.0:
            last[0] = now
            print(f"  t = {state.time:.4f} / {t_end:.4g} s, step {state.step}, dt = {state.dt:.3g} s", flush=True)

    t0 = time.perf_counter()
    try:
        solver.run(t_end, progress=progress)
    except SimulationError as err:
        print(f"unstable: {err}", file=sys.stderr)
        return 3
    wall = time.perf_counter() - t0
    e0, e1 = solver.initial_totals, solver.totals()
    drift = (e1["total"] - e0["total"]).item() / max(abs(e0["potential"].item()), 1e-30)
    print(solver.report())
    print(f"{solver.state.step} steps in {wall:.1f} s: {solver.state.n * solver.state.step / wall / 1e6:.2f} M "
          f"particle-steps/s; mass drift {(e1['mass'] - e0['mass']).item():.3g} kg; mechanical energy change "
          f"{100 * drift:+.2f} % of the initial potential energy")
    return 0


if __name__ == "__main__":
    sys.exit(main())
