"""Part 4 of scripts/accuracy_vs_time.py: what accuracy costs in time for the solids (imported from there,
or run alone: `python scripts/solid_study.py --plate 5,10,20 --cantilever 5,10 --taylor 6,8,10 --tension 1,0.5`).

    plate    the oscillating plate (Gray, Monaghan & Swift 2001) in its first mode, float64, from 0.45 of the
             thin-plate period T = 0.254 s on in steps of T/50 until the tip's first zero crossing (T/2 in
             theory; as tests/validation/test_oscillating_plate.py): |period / T - 1| against the
             wall time, over H/dx, for the velocity gradient and stress force plain or corrected (kgc),
             the kernel, and each tensile-instability remedy; at V_f = 0.001 and at 0.01; and total-Lagrangian.
    cantilever the plate under a static tip load (scene cantilever), float64, relaxed to rest: |deflection /
             Euler-Bernoulli - 1| against the wall time, over H/dx, total- and updated-Lagrangian.
    taylor   the Taylor bar (OFHC copper at 190 m/s, Johnson-Cook), float32, to rest: |final length /
             measured - 1| (Johnson & Cook 1983) against the wall time, over D0/dx, for the viscosity, the
             operator and each remedy.
    tension  the periodic bar in tension (bar_tension, float64, 10 wave periods, no viscosity): the growth of
             the noise (the tensile instability) and the wave's period error against the wall time, over dx
             in mm, collocated, with the artificial stress, conservative smoothing, or stress points.

Each variant is (scheme, kernel, h/dx, physics, extra effects, scene parameters); wall time is
`Solver.run`'s on one thread. Writes solids_error_vs_time.png; returns the numbers and the Markdown section.
"""
from __future__ import annotations

import argparse
import datetime
import math
import os
import shlex
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from torchsph.diagnostics import SimulationError  # noqa: E402
from torchsph.plots import new_figure, save_figure  # noqa: E402
from torchsph.reference import taylor_copper  # noqa: E402
from torchsph.scenes import make_scene  # noqa: E402
from torchsph.scenes.solids import StaticTip, TensionWave, TipDeflection  # noqa: E402
from torchsph.scenes.taylor_bar import TaylorBar  # noqa: E402
from torchsph.solver import Solver  # noqa: E402

# label -> (scheme, kernel, h/dx, physics, effects, scene parameters)
PLATE = {  # V_f = 0.001 unless named: the regime of thin-plate theory, stable with no remedy
    "kgc, wendland h=dx": ("solid_plain", "wendland", 1.0, {"operator": "kgc"}, (), {}),
    "sph, wendland h=1.5dx": ("solid_plain", "wendland", 1.5, {"operator": "sph"}, (), {}),
    "kgc, cubic h=dx": ("solid_plain", "cubic", 1.0, {"operator": "kgc"}, (), {}),
    "kgc, cubic h=1.5dx": ("solid_plain", "cubic", 1.5, {"operator": "kgc"}, (), {}),  # Swegle-neutral spacing
    "kgc, artificial stress": ("solid", "wendland", 1.0, {"operator": "kgc"}, (), {}),
    "kgc, conservative smoothing": ("solid_plain", "wendland", 1.0, {"operator": "kgc"}, ("conservative_smoothing",), {}),
    "V_f 0.01, kgc, artificial stress": ("solid", "wendland", 1.0, {"operator": "kgc"}, (), {"tip_speed": 0.01}),
    "V_f 0.01, kgc, no remedy": ("solid_plain", "wendland", 1.0, {"operator": "kgc"}, (), {"tip_speed": 0.01}),
    # total-Lagrangian (terms.total_lagrangian): the reference neighbours, the hourglass control's alpha = 10
    "tl, wendland h=dx": ("solid_plain", "wendland", 1.0, {}, (), {"formulation": "tl"}),
    "tl, wendland h=1.5dx": ("solid_plain", "wendland", 1.5, {}, (), {"formulation": "tl"}),
    "V_f 0.01, tl, wendland h=dx": ("solid_plain", "wendland", 1.0, {}, (), {"formulation": "tl", "tip_speed": 0.01}),
}
CANTILEVER = {  # the static tip load: total-Lagrangian unless named
    "tl, wendland h=1.5dx": ("solid_plain", "wendland", 1.5, {}, (), {}),
    "tl, wendland h=dx": ("solid_plain", "wendland", 1.0, {}, (), {}),
    "ul, kgc, wendland h=dx": ("solid_plain", "wendland", 1.0, {"operator": "kgc"}, (), {"formulation": "ul"}),
}
TAYLOR = {
    "sph, alpha 0.2": ("solid", "wendland", 1.5, {}, (), {}),
    "sph, alpha 1": ("solid", "wendland", 1.5, {"solid_alpha": 1.0}, (), {}),
    "kgc, alpha 0.2": ("solid", "wendland", 1.5, {"operator": "kgc"}, (), {}),
    "sph, no artificial stress": ("solid_plain", "wendland", 1.5, {}, (), {}),
    "sph, conservative smoothing": ("solid_plain", "wendland", 1.5, {}, ("conservative_smoothing",), {}),
}
TENSION = {
    "collocated": ("solid_plain", "wendland", 1.5, {}, (), {}),
    "artificial stress": ("solid", "wendland", 1.5, {}, (), {}),
    "conservative smoothing": ("solid_plain", "wendland", 1.5, {}, ("conservative_smoothing",), {}),
    "stress points": ("solid_plain", "wendland", 1.5, {}, (), {"stress_points": True}),
    "stress points, kgc": ("solid_plain", "wendland", 1.5, {"operator": "kgc"}, (), {"stress_points": True}),
}
TESTS = {"plate": PLATE, "cantilever": CANTILEVER, "taylor": TAYLOR, "tension": TENSION}
UNITS = {"plate": "H/dx", "cantilever": "H/dx", "taylor": "D0/dx", "tension": "dx (mm)"}
# the resolutions each variant runs at: the first variant of each test at all of them, the others at the
# first and the last (a remedy's cost and effect, not its convergence)
DEFAULTS = {"plate": (5, 8, 10), "cantilever": (5, 10), "taylor": (4, 6, 8), "tension": (1.0, 0.5)}
QUICK = {"plate": (3,), "cantilever": (3,), "taylor": (4,), "tension": (4.0,)}
PLATE_START, TAYLOR_SPEED = 0.45, 190.0


def add_arguments(ap) -> None:
    ap.add_argument("--no-solids", action="store_true", help="skip part 4 (solids)")
    ap.add_argument("--plate", default=None, help="part 4 plate H/dx values, e.g. 5,10 (empty: none)")
    ap.add_argument("--cantilever", default=None, help="part 4 cantilever H/dx values, e.g. 5,10 (empty: none)")
    ap.add_argument("--taylor", default=None, help="part 4 Taylor bar D0/dx values, e.g. 4,6 (empty: none)")
    ap.add_argument("--tension", default=None, help="part 4 bar_tension dx values in mm, e.g. 1,0.5 (empty: none)")


def config(args, ap) -> dict:
    """The part-4 resolutions from the parsed arguments; a value that is not a positive number stops with
    the flag named (ap.error)."""
    cfg = dict(QUICK if args.quick else DEFAULTS)
    for test in TESTS:
        flag = getattr(args, test)
        if flag is None:
            continue
        try:
            values = tuple(float(v) if test == "tension" else int(v) for v in flag.split(",") if v.strip())
            if not all(v > 0 for v in values):
                raise ValueError(values)
        except ValueError:
            ap.error(f"--{test} {flag!r}: give positive {UNITS[test]} values, comma-separated (empty: none)")
        cfg[test] = values
    return cfg


def _solver(scene, variant, dtype=torch.float64):
    scheme, kernel, h, physics, effects, _ = variant
    return Solver(scene, scheme=scheme, kernel=kernel, h_over_dx=h, physics=dict(physics), effects=effects,
                  dtype=dtype)


def _timed(solver, t_end, hook) -> tuple[float, str | None]:
    t0 = time.perf_counter()
    try:
        solver.run(t_end, hooks=[hook])
    except SimulationError as err:
        return time.perf_counter() - t0, str(err).splitlines()[0]
    return time.perf_counter() - t0, None


def plate_run(label: str, across: int) -> dict:
    variant = PLATE[label]
    scene = make_scene("oscillating_plate", dx=0.02 / across, **variant[5])
    solver, tip, T = _solver(scene, variant), TipDeflection(scene), scene.scales["T"]
    wall, failed = _timed(solver, PLATE_START * T, tip)
    while not failed and math.isnan(tip.period()) and solver.state.time < T:  # on to the first crossing
        more, failed = _timed(solver, solver.state.time + 0.02 * T, tip)
        wall += more
    ratio = tip.period() / T
    return {"test": "plate", "variant": label, "n": across, "particles": scene.n, "steps": solver.state.step,
            "wall_s": wall, "failed": failed, "value": ratio,
            "error": None if failed or math.isnan(ratio) else abs(ratio - 1)}


def cantilever_run(label: str, across: int) -> dict:
    variant = CANTILEVER[label]
    scene = make_scene("cantilever", dx=0.02 / across, **variant[5])
    solver, tip = _solver(scene, variant), StaticTip(scene)
    wall, failed = _timed(solver, scene.t_end, tip)
    r = tip.summary()
    return {"test": "cantilever", "variant": label, "n": across, "particles": scene.n, "steps": solver.state.step,
            "wall_s": wall, "failed": failed, "value": r["deflection_over_euler_bernoulli"],
            "timoshenko": r["deflection_over_timoshenko"],
            "error": None if failed else abs(r["deflection_over_euler_bernoulli"] - 1)}


def taylor_run(label: str, across: int) -> dict:
    variant = TAYLOR[label]
    scene = make_scene("taylor_bar", dx=0.00762 / across, velocity=TAYLOR_SPEED, **variant[5])
    solver, bar = _solver(scene, variant, torch.float32), TaylorBar(scene)
    wall, failed = _timed(solver, scene.t_end, bar)
    r = bar.summary()
    return {"test": "taylor", "variant": label, "n": across, "particles": scene.n, "steps": solver.state.step,
            "wall_s": wall, "failed": failed, "value": r["length_error"], "diameter_error": r["face_diameter_error"],
            "error": None if failed else abs(r["length_error"])}


def tension_run(label: str, dx_mm: float) -> dict:
    variant = TENSION[label]
    scene = make_scene("bar_tension", dx=1e-3 * dx_mm, **variant[5])
    solver, wave = _solver(scene, variant), TensionWave(scene)
    wall, failed = _timed(solver, scene.t_end, wave)
    r = wave.summary()
    period_error = r["wave_period_s"] / r["theory_period_s"] - 1
    return {"test": "tension", "variant": label, "n": dx_mm, "particles": scene.n, "steps": solver.state.step,
            "wall_s": wall, "failed": failed, "value": period_error, "growth": r["rest_growth"],
            "closest": r["closest_spacing_dx"], "error": None if failed or math.isnan(period_error) else abs(period_error)}


RUNS = {"plate": plate_run, "cantilever": cantilever_run, "taylor": taylor_run, "tension": tension_run}


def run(cfg: dict, out_dir: Path, command: str, threads: int) -> dict:
    wall0, load0 = time.perf_counter(), os.getloadavg()[0]
    print(f"\npart 4: solids; plate H/dx {list(cfg['plate'])}, cantilever H/dx {list(cfg['cantilever'])}, Taylor bar "
          f"D0/dx {list(cfg['taylor'])}, bar in tension dx {list(cfg['tension'])} mm", flush=True)
    rows = []
    for test, variants in TESTS.items():
        sizes = cfg[test]
        for k, label in enumerate(variants):
            for n in (sizes if k == 0 else dict.fromkeys((sizes[0], sizes[-1])) if sizes else ()):
                r = RUNS[test](label, n)
                rows.append(r)
                shown = "failed: " + r["failed"] if r["failed"] else "no period" if r["error"] is None else \
                    f"error {r['error']:.4f}"
                extra = f"  noise x{r['growth']:.3g}" if test == "tension" else ""
                print(f"  {test:8s} {UNITS[test]}={n:<5g} {label:30s} N={r['particles']:6d} steps={r['steps']:6d} "
                      f"{shown}{extra}  wall {r['wall_s']:7.1f} s", flush=True)
    plots = []
    if rows:
        plot(rows, out_dir / "solids_error_vs_time.png")
        plots.append("solids_error_vs_time.png")
    elapsed = time.perf_counter() - wall0
    print(f"part 4 took {elapsed:.0f} s", flush=True)
    meta = {"command": command, "date": datetime.date.today().isoformat(), "torch": torch.__version__,
            "threads": threads, "load_start": load0, "load_end": os.getloadavg()[0], "time_s": elapsed,
            "cfg": {k: list(v) for k, v in cfg.items()}, "plots": plots}
    return {"meta": meta, "rows": rows}


def keep_unrun(part4: dict, old: dict | None, out_dir: Path) -> dict:
    """part4 with the rows of the tests it did not run (no resolutions given) taken from an earlier part 4
    (`old`, results.json's), each test's run named in meta["kept"]; the plot is drawn again from them all."""
    if not old:
        return part4
    unrun = [t for t in TESTS if not part4["meta"]["cfg"][t]]
    kept = [r for r in old["rows"] if r["test"] in unrun]
    if not kept:
        return part4
    meta = dict(part4["meta"], kept={t: old["meta"].get("kept", {}).get(t, f"{old['meta']['date']}, `{old['meta']['command']}`")
                                     for t in unrun if any(r["test"] == t for r in kept)})
    rows = part4["rows"] + kept
    plot(rows, out_dir / "solids_error_vs_time.png")
    return {"meta": meta, "rows": rows}


def plot(rows, path) -> None:
    from matplotlib.ticker import NullFormatter

    fig = new_figure((17.0, 4.2))
    axes = fig.subplots(1, len(TESTS))
    titles = {"plate": "oscillating plate: |T / T_thin plate - 1|",
              "cantilever": "cantilever, tip load: |delta / delta_Euler-Bernoulli - 1|",
              "taylor": f"Taylor bar {TAYLOR_SPEED:g} m/s: |L / L_measured - 1|",
              "tension": "bar in tension: noise growth over 10 periods"}
    for ax, test in zip(axes, TESTS):
        for k, label in enumerate(TESTS[test]):
            mine = [r for r in rows if r["test"] == test and r["variant"] == label and r["error"] is not None]
            y = [r["growth"] if test == "tension" else r["error"] for r in mine]
            if mine:
                ax.loglog([r["wall_s"] for r in mine], y, marker="os^Dv<>ph"[k % 9], color=f"C{k}", label=label)
                for r, v in zip(mine, y):
                    ax.annotate(f"{r['n']:g}", (r["wall_s"], v), fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.set_title(titles[test], fontsize=9)
        ax.set_xlabel(f"wall time (s), labels: {UNITS[test]}")
        ax.grid(alpha=0.3, which="both")
        ax.xaxis.set_minor_formatter(NullFormatter())  # the decade labels only: minor ones overlap
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.legend(fontsize=7)
    save_figure(fig, path)


def _cell(r, test) -> str:
    if r["failed"] or r["error"] is None:
        return "failed" if r["failed"] else "no period"
    if test == "tension":
        return f"x{r['growth']:.3g}, {100 * r['value']:+.2f} %"
    if test == "taylor":
        return f"{100 * r['value']:+.1f} % (D {100 * r['diameter_error']:+.1f} %)"
    if test == "cantilever":
        return f"{100 * (r['value'] - 1):+.2f} % (Timoshenko {100 * (r['timoshenko'] - 1):+.2f} %)"
    return f"{100 * (r['value'] - 1):+.2f} %"


def markdown(part4: dict) -> str:
    meta, rows = part4["meta"], part4["rows"]
    measured = taylor_copper()[TAYLOR_SPEED]
    s = ["## Part 4: solids\n",
         (f"Run by `{meta['command']}` on {meta['date']} (torch {meta['torch']}, {meta['threads']} thread(s); load "
          f"average {meta['load_start']:.1f} at the start, {meta['load_end']:.1f} at the end; {meta['time_s']:.0f} s "
          "for this part). Wall time of `Solver.run`. Plot: solids_error_vs_time.png.\n"),
         ("Oscillating plate (Gray, Monaghan & Swift 2001; float64, to just past the tip's first zero crossing): the "
          "period from that crossing over thin-plate theory's T = 0.254 s, at the tip speed V_f = 0.001 (small "
          "deflections, as the theory) unless a row names V_f = 0.01 (tip amplitude 11 % of L); `tl` rows are "
          "total-Lagrangian (scene.formulation=tl, the hourglass control at alpha = 10), the others updated-Lagrangian. "
          "Cantilever (the plate under a 1 N/m tip load, relaxed to rest over two first-mode periods, float64): the tip's "
          "deflection over Euler-Bernoulli's (over Timoshenko's, with shear, in brackets). Taylor bar (OFHC copper at "
          f"{TAYLOR_SPEED:g} m/s, float32, to rest): the final length against Johnson & Cook's {1e3 * measured[0]:.2f} mm "
          f"(face diameter against {1e3 * measured[1]:.2f} mm in brackets); `alpha` is `scheme.solid_alpha` (the "
          "scene's 0.2 by default). Bar in tension (bar_tension: 1e-3 stretch, 10 wave periods, no viscosity, "
          "float64): the noise's growth (the largest rms of the velocity's rest over its start) and the wave's "
          "period error.\n")]
    for test, run in meta.get("kept", {}).items():
        s.append(f"The {test} rows are kept from the run of {run}.\n")
    for test, variants in TESTS.items():
        mine = [r for r in rows if r["test"] == test]
        if not mine:
            continue
        sizes = sorted({r["n"] for r in mine}, reverse=test == "tension")
        s.append(f"| {test} | " + " | ".join(f"{UNITS[test]} = {n:g}" for n in sizes) + " | wall (s) at each |")
        s.append("| --- |" + " ---: |" * (len(sizes) + 1))
        for label in variants:
            cells = {r["n"]: r for r in mine if r["variant"] == label}
            if cells:
                s.append(f"| {label} | " + " | ".join(_cell(cells[n], test) if n in cells else "" for n in sizes)
                         + " | " + ", ".join(f"{cells[n]['wall_s']:.1f}" for n in sizes if n in cells) + " |")
        s.append("")
    return "\n".join(s)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one coarse resolution each")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "accuracy"))
    add_arguments(ap)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    import matplotlib
    matplotlib.use("Agg")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    part4 = run(config(args, ap), out, shlex.join(["python", "scripts/solid_study.py", *sys.argv[1:]]), args.threads)
    print("\n" + markdown(part4))


if __name__ == "__main__":
    main()
