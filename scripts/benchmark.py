"""Throughput of the solver on named scenes: particles, pairs, ms per step split by term,
particle-steps per second, pair interactions per second and peak memory.

    python scripts/benchmark.py                       # dam_break_2d at ~10k/50k/200k, dam_break_3d ~50k
    python scripts/benchmark.py --sizes 10k --steps 50 --compare "bash other_code.sh"

Each configuration runs in its own subprocess so the peak memory is its own. The compiled step
(torch.compile, the default) is timed after warm-up; the per-term split comes from a few eager,
profiled steps of the same state. --compare runs an external command that prints one line
"particles steps wall_s particle_steps_per_s" and reports the ratio, measured in the same run.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

# dx giving about 10k, 50k and 200k particles (fluid + walls) for the unit dam break
SIZES_2D = {"10k": 1 / 65, "17k": 1 / 84, "50k": 1 / 150, "200k": 1 / 310}
SIZES_3D = {"50k": 1 / 19}


def measure(scene: str, dx: float, steps: int, dtype: str, device: str, compile: bool, threads: int,
            scheme: str, h_over_dx: float | None) -> dict:
    import torch

    from torchsph.scenes import make_scene
    from torchsph.solver import Solver

    torch.set_num_threads(threads)
    dt = getattr(torch, dtype)
    solver = Solver(make_scene(scene, dx=dx, dtype=dt), scheme=scheme, h_over_dx=h_over_dx, dtype=dt,
                    device=device, compile=compile)
    t_end = 1e9
    solver.run(t_end, max_steps=10)  # warm-up: compilation, first neighbour builds
    if device == "cuda":
        torch.cuda.synchronize()
        torch.cuda.reset_peak_memory_stats()
    builds0 = solver.neighbours.n_builds
    t0 = time.perf_counter()
    solver.run(t_end, max_steps=10 + steps)
    if device == "cuda":
        torch.cuda.synchronize()
    wall = time.perf_counter() - t0
    pairs = solver.last_pair_count
    rebuilds = solver.neighbours.n_builds - builds0
    # per-term split: a few eager, synchronised steps from the same state
    split_solver = Solver(make_scene(scene, dx=dx, dtype=dt), scheme=scheme, h_over_dx=h_over_dx, dtype=dt,
                          device=device, profile=True)
    split_solver.state = solver.state
    split_solver.timings.clear()
    split_solver.calls.clear()
    split_solver.run(t_end, max_steps=solver.state.step + 5)
    split = {k: 1e3 * v["seconds"] / max(v["calls"], 1) for k, v in split_solver.term_report().items()
             if k != "integrate"}
    peak = (torch.cuda.max_memory_allocated() / 2**20 if device == "cuda"
            else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    n = solver.state.n
    return {"scene": scene, "dx": dx, "device": device, "dtype": dtype, "compiled": compile, "particles": n,
            "pairs": pairs, "steps": steps, "rebuilds": rebuilds, "ms_per_step": 1e3 * wall / steps,
            "particle_steps_per_s": n * steps / wall, "pair_interactions_per_s": pairs * steps / wall,
            "peak_MiB": peak, "split_ms": split}


def run_external(cmd: str) -> dict:
    out = subprocess.run(cmd, shell=True, capture_output=True, text=True, check=True).stdout.split()
    particles, steps, wall, pps = (float(v) for v in out[-4:])
    return {"particles": int(particles), "steps": int(steps), "wall_s": wall, "particle_steps_per_s": pps}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="10k,50k,200k", help="2-D sizes among 10k,17k,50k,200k")
    ap.add_argument("--sizes-3d", default="50k", help="3-D sizes (empty for none)")
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--dtype", default="float32")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scheme", default="delta_sph")
    ap.add_argument("--h-over-dx", type=float, default=None, help="smoothing length / spacing (kernel default)")
    ap.add_argument("--eager", action="store_true", help="time the eager step instead of the compiled one")
    ap.add_argument("--compare", default=None, help="external command printing 'particles steps wall_s pps'")
    ap.add_argument("--json", default=None, help="also write the rows to this JSON file")
    ap.add_argument("--one", default=None, help=argparse.SUPPRESS)  # internal: one configuration
    args = ap.parse_args()

    if args.one:
        cfg = json.loads(args.one)
        print(json.dumps(measure(**cfg)))
        return

    import torch
    devices = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])
    configs = [("dam_break_2d", SIZES_2D[s]) for s in args.sizes.split(",") if s] + \
              [("dam_break_3d", SIZES_3D[s]) for s in args.sizes_3d.split(",") if s]
    rows = []
    for device in devices:
        for scene, dx in configs:
            cfg = dict(scene=scene, dx=dx, steps=args.steps, dtype=args.dtype, device=device,
                       compile=not args.eager, threads=args.threads, scheme=args.scheme,
                       h_over_dx=args.h_over_dx)
            res = subprocess.run([sys.executable, __file__, "--one", json.dumps(cfg)], capture_output=True,
                                 text=True)
            if res.returncode != 0:
                print(f"{scene} dx={dx:.4g} on {device} failed:\n{res.stderr[-2000:]}", file=sys.stderr)
                continue
            rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
            r = rows[-1]
            print(f"{r['scene']:13s} {r['device']:4s} N={r['particles']:7d} pairs={r['pairs']:8d} "
                  f"{r['ms_per_step']:8.2f} ms/step  {r['particle_steps_per_s']/1e6:6.2f} M particle-steps/s  "
                  f"{r['pair_interactions_per_s']/1e6:7.1f} M pairs/s  peak {r['peak_MiB']:7.0f} MiB", flush=True)

    print(f"\n{'scene':13s} {'dev':4s} {'particles':>9s} {'pairs':>9s} {'ms/step':>8s} {'Mpart-st/s':>10s} "
          f"{'Mpairs/s':>9s} {'peak MiB':>9s}  (torch {torch.__version__}, {args.dtype}, "
          f"{'eager' if args.eager else 'compiled'}, {args.threads} threads, {args.scheme})")
    for r in rows:
        print(f"{r['scene']:13s} {r['device']:4s} {r['particles']:9d} {r['pairs']:9d} {r['ms_per_step']:8.2f} "
              f"{r['particle_steps_per_s']/1e6:10.2f} {r['pair_interactions_per_s']/1e6:9.1f} {r['peak_MiB']:9.0f}")
    if rows:
        terms = list(rows[0]["split_ms"])
        print("\nms per step by term (eager, profiled):")
        print(f"{'scene':13s} {'particles':>9s} " + " ".join(f"{t[:14]:>14s}" for t in terms))
        for r in rows:
            print(f"{r['scene']:13s} {r['particles']:9d} " + " ".join(f"{r['split_ms'].get(t, 0):14.2f}" for t in terms))
    if args.compare:
        ext = run_external(args.compare)
        ours = min(rows, key=lambda r: abs(r["particles"] - ext["particles"]) if r["device"] == "cpu" else 1e12)
        print(f"\nexternal: {ext['particles']} particles, {ext['steps']} steps, {ext['wall_s']:.2f} s, "
              f"{ext['particle_steps_per_s']/1e6:.2f} M particle-steps/s")
        print(f"torchsph / external (particle-steps/s, nearest size {ours['particles']}): "
              f"{ours['particle_steps_per_s'] / ext['particle_steps_per_s']:.2f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
