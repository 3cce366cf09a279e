"""Part 3 of scripts/accuracy_vs_time.py: the fluid schemes against each other (imported from there).

    dam   dam break on a wall (scene dam_break_wall_pressure: a column 2H x H in a closed tank 5.366 H
          long; Buchner 2002, Marrone et al. 2011) to t sqrt(g/H) = 8, float32: the mechanical energy
          E = sum 1/2 m |v|^2 + g sum m z over the fluid, normalised by its initial value, against
          t sqrt(g/H), one line per scheme (the comparison of Fig. 5 of the SPH review of Xu et al. 2023);
          reported: 1 - E(t_end)/E0 and the wall time of each run. wcsph, delta_sph, delta_plus_sph,
          riemann, riemann_first_order, each with its default coefficients.
    tg    Taylor-Green vortex (Re = 100, float64), physics background_pressure = 0 (and alpha_delta = 0
          for delta_sph and delta_plus_sph), to t = 0.5: |rate / exact - 1| of the kinetic-energy decay
          rate (least-squares slope of ln E_kin over 11 frames, as tests/validation/test_taylor_green.py)
          against the wall time; the dam-break schemes plus riemann with the transport velocity and the
          scheme transport_velocity (both for confined flows, so not run on the dam break).
Writes schemes_dam_energy.png and schemes_tg_error_vs_time.png; returns the numbers and the Markdown section.
"""
from __future__ import annotations

import datetime
import os
import sys

import numpy as np
import torch

from torchsph.diagnostics import SimulationError
from torchsph.plots import new_figure, save_figure
from torchsph.scenes import make_scene
from torchsph.solver import Solver
from torchsph.state import Kind

# label -> (scheme, extra effects)
SCHEMES = {
    "wcsph": ("wcsph", ()),
    "delta_sph": ("delta_sph", ()),
    "delta_plus_sph": ("delta_plus_sph", ()),
    "riemann": ("riemann", ()),
    "riemann_first_order": ("riemann_first_order", ()),
    "riemann+transport_velocity": ("riemann", ("transport_velocity",)),
    "transport_velocity": ("transport_velocity", ()),
}
DAM_SCHEMES = ("wcsph", "delta_sph", "delta_plus_sph", "riemann", "riemann_first_order")  # free surface
TG_ONLY = ("riemann+transport_velocity", "transport_velocity")  # confined flows only
DEFAULTS = {"dam": (12,), "dam_end": 8.0, "dam_every": 0.05, "tg": (25, 50), "tg_end": 0.5}
QUICK = {"dam": (6,), "dam_end": 3.0, "dam_every": 0.05, "tg": (25,), "tg_end": 0.2}
DAM_WINDOW = 1.0  # the last unit of t sqrt(g/H), over which E/E0 is also averaged
TANK_LENGTH = 5.366  # the tank of dam_break_wall_pressure, in column heights H (scenes/fluids.py)
COLOURS = {"wcsph": "tab:gray", "delta_sph": "tab:blue", "delta_plus_sph": "tab:green", "riemann": "tab:red",
           "riemann_first_order": "tab:orange", "riemann+transport_velocity": "tab:purple",
           "transport_velocity": "tab:brown"}
MARKERS = {"wcsph": "o", "delta_sph": "s", "delta_plus_sph": "D", "riemann": "^", "riemann_first_order": "v",
           "riemann+transport_velocity": "P", "transport_velocity": "X"}


def add_arguments(ap) -> None:
    ap.add_argument("--schemes-part3", default=",".join(SCHEMES),
                    help="part 3 schemes, comma-separated, from: " + ", ".join(SCHEMES)
                    + f" (the last {len(TG_ONLY)} on Taylor-Green only)")
    ap.add_argument("--no-schemes", action="store_true", help="skip part 3 (fluid schemes)")
    ap.add_argument("--scheme-dam", default=None, help="part 3 dam break H/dx values, e.g. 12 (empty: none)")
    ap.add_argument("--scheme-tg", default=None, help="part 3 Taylor-Green L/dx values, e.g. 25,50 (empty: none)")


def config(args, ap) -> tuple[dict, list[str]]:
    """The part-3 configuration and scheme labels from the parsed arguments."""
    cfg = dict(QUICK if args.quick else DEFAULTS)
    for key, flag in (("dam", args.scheme_dam), ("tg", args.scheme_tg)):
        if flag is not None:
            cfg[key] = tuple(int(v) for v in flag.split(",") if v.strip())
    schemes = [s for s in args.schemes_part3.split(",") if s]
    for s in schemes:
        if s not in SCHEMES:
            ap.error(f"unknown part-3 scheme {s!r}; choose from {', '.join(SCHEMES)}")
    return cfg, schemes


# ============================================================================ runs

def mechanical_energy(state, g: float) -> float:
    """Kinetic + potential energy of the fluid (z from the tank floor), in float64."""
    fluid = state.is_kind(Kind.FLUID)
    m, v, z = state["m"][fluid].double(), state["v"][fluid].double(), state["x"][fluid, -1].double()
    return float(0.5 * (m * v.square().sum(-1)).sum() + g * (m * z).sum())


def dam_run(label: str, n: int, cfg: dict) -> dict:
    scheme, effects = SCHEMES[label]
    dt = torch.float32
    scene = make_scene("dam_break_wall_pressure", dx=1.0 / n, dtype=dt)
    solver = Solver(scene, scheme=scheme, dtype=dt, effects=effects)
    H, T, g = scene.scales["L"], scene.scales["T"], 9.81
    frames = []
    try:
        solver.run(cfg["dam_end"] * T, every=cfg["dam_every"] * T,
                   on_frame=lambda s: frames.append((s.time / T, mechanical_energy(s, g))))
        failed = None
    except SimulationError as exc:
        failed = f"unstable at t sqrt(g/H) = {solver.state.time / T:.3g}: {str(exc).split(';')[0]}"
    t, energy = np.array(frames).T
    ratio = energy / energy[0]
    fluid = solver.state.is_kind(Kind.FLUID)
    mass = float(solver.state["m"][fluid].double().sum())
    area = mass / scene.fluid.rho0
    # the lowest mechanical energy: the fluid at rest in a layer over the whole floor
    rest = g * mass * 0.5 * area / (TANK_LENGTH * H) / energy[0]
    loss = None if failed else float(1.0 - ratio[-1])
    # E/E0 over the last unit of t sqrt(g/H): a scheme whose energy oscillates has an end value that
    # depends on the frame, so the mean (and the range) over the window is reported beside it
    window = None
    if not failed:
        inside = t >= t[-1] - DAM_WINDOW - 1e-9
        last = ratio[inside]
        trend = np.polyval(np.polyfit(t[inside], last, 1), t[inside])
        window = {"mean": float(last.mean()), "min": float(last.min()), "max": float(last.max()),
                  "scatter": float(np.abs(last - trend).max())}  # the largest distance from the trend line
    return {"scheme": label, "n": n, "particles": int(fluid.sum()), "steps": solver.state.step,
            "wall_s": solver.wall_time, "t": t.tolist(), "energy_ratio": ratio.tolist(), "loss": loss,
            "last_window": window, "loss_mean": None if failed else 1.0 - window["mean"],
            "loss_of_available": None if failed else (1.0 - window["mean"]) / (1.0 - rest), "rest_ratio": rest,
            "max_rise": float(ratio.max() - 1.0), "t_max_rise": float(t[int(ratio.argmax())]), "failed": failed}


def tg_physics(label: str) -> dict:
    physics = {"background_pressure": 0.0}
    if SCHEMES[label][0] in ("delta_sph", "delta_plus_sph"):
        physics["alpha_delta"] = 0.0  # its velocity diffusion would add viscosity, ~15 % of nu here
    return physics


def tg_run(label: str, n: int, cfg: dict) -> dict:
    scheme, effects = SCHEMES[label]
    dt = torch.float64
    scene = make_scene("taylor_green", dx=1.0 / n, dtype=dt)
    physics = tg_physics(label)
    solver = Solver(scene, scheme=scheme, dtype=dt, physics=physics, effects=effects)
    exact, t_end = scene.scales["decay_rate"], cfg["tg_end"]
    frames = []
    out = {"scheme": label, "n": n, "particles": solver.state.n, "physics": physics, "exact_rate": exact}
    try:
        solver.run(t_end, every=t_end / 10, on_frame=lambda s: frames.append(
            (s.time, float(0.5 * (s["m"] * s["v"].square().sum(-1)).sum()))))
        t, e = np.array(frames).T
        rate = float(-np.polyfit(t, np.log(e), 1)[0])
        # the vortex only decays: a kinetic energy that grows from one frame to the next is spurious
        growth = float(max(0.0, (e[1:] / e[:-1] - 1.0).max()))
        out.update(rate=rate, ratio=rate / exact, error=abs(rate / exact - 1.0), growth=growth, t=t.tolist(),
                   kinetic=e.tolist(), failed=None)
    except SimulationError as exc:
        out.update(rate=None, ratio=None, error=None, growth=None,
                   failed=f"unstable at t = {solver.state.time:.3g} s: {str(exc).split(';')[0]}")
    out.update(steps=solver.state.step, wall_s=solver.wall_time)
    return out


def run(cfg: dict, schemes, out_dir, command: str, threads: int) -> dict:
    """Every run, the two plots, and the part's own record (meta)."""
    import time
    wall0, load0 = time.perf_counter(), os.getloadavg()[0]
    dam_schemes = [s for s in schemes if s in DAM_SCHEMES]
    print(f"\npart 3: fluid schemes; dam break H/dx {list(cfg['dam'])} to t sqrt(g/H) = {cfg['dam_end']} "
          f"({', '.join(dam_schemes)}), Taylor-Green L/dx {list(cfg['tg'])} to t = {cfg['tg_end']} s "
          f"({', '.join(schemes)})", flush=True)
    dam = []
    for n in cfg["dam"]:
        for label in dam_schemes:
            r = dam_run(label, n, cfg)
            dam.append(r)
            lost = f"{100 * r['loss']:6.2f} %" if r["loss"] is not None else "failed"
            print(f"  dam H/dx={n:3d} {label:27s} N={r['particles']:5d} steps={r['steps']:6d} energy lost {lost}"
                  f"  max rise {100 * r['max_rise']:.3f} %  wall {r['wall_s']:7.2f} s"
                  f"{'  ' + r['failed'] if r['failed'] else ''}", flush=True)
    tg = []
    for n in cfg["tg"]:
        for label in schemes:
            r = tg_run(label, n, cfg)
            tg.append(r)
            err = f"{r['error']:.4f}" if r["error"] is not None else "failed"
            print(f"  tg  L/dx={n:3d} {label:27s} N={r['particles']:5d} steps={r['steps']:6d} |rate/exact - 1| "
                  f"{err}  wall {r['wall_s']:7.2f} s{'  ' + r['failed'] if r['failed'] else ''}", flush=True)
    plots = []
    if dam:
        plot_dam(dam, cfg, out_dir / "schemes_dam_energy.png")
        plots.append("schemes_dam_energy.png")
    if tg:
        plot_tg(tg, cfg, out_dir / "schemes_tg_error_vs_time.png")
        plots.append("schemes_tg_error_vs_time.png")
    elapsed = time.perf_counter() - wall0
    print(f"part 3 took {elapsed:.0f} s", flush=True)
    meta = {"command": command, "date": datetime.date.today().isoformat(), "torch": torch.__version__,
            "threads": threads, "load_start": load0, "load_end": os.getloadavg()[0], "time_s": elapsed,
            "cfg": {k: list(v) if isinstance(v, tuple) else v for k, v in cfg.items()}, "schemes": list(schemes),
            "plots": plots}
    return {"meta": meta, "dam": dam, "tg": tg}


# ============================================================================ plots

def plot_dam(rows, cfg, path) -> None:
    fig = new_figure((8.0, 5.0))
    ax = fig.subplots()
    sizes = sorted({r["n"] for r in rows})
    styles = ("-", "--", ":", "-.")
    for r in rows:
        ls = styles[sizes.index(r["n"]) % len(styles)]
        lost = (f"{100 * r['loss']:.1f} % lost at the end, {100 * r['loss_mean']:.1f} % over the last unit"
                if r["loss"] is not None else "unstable")
        ax.plot(r["t"], r["energy_ratio"], color=COLOURS[r["scheme"]], ls=ls, lw=1.4,
                label=f"{r['scheme']}" + (f", H/dx = {r['n']}" if len(sizes) > 1 else "") + f" ({lost})")
    ax.axhline(1.0, color="k", lw=0.6)
    ax.axvspan(cfg["dam_end"] - DAM_WINDOW, cfg["dam_end"], color="k", alpha=0.06, lw=0)  # the averaging window
    ax.set_xlim(0.0, cfg["dam_end"])
    ax.set_xlabel("t sqrt(g/H)")
    ax.set_ylabel("mechanical energy E(t) / E0 (fluid: kinetic + potential)")
    ax.set_title("Dam break on a wall" + (f", H/dx = {sizes[0]}" if len(sizes) == 1 else "")
                 + f": energy dissipation of the schemes (E_rest/E0 = {rows[0]['rest_ratio']:.3f})", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    save_figure(fig, path)


def plot_tg(rows, cfg, path) -> None:
    fig = new_figure((8.0, 5.5))
    ax = fig.subplots()
    for label in dict.fromkeys(r["scheme"] for r in rows):
        mine = sorted([r for r in rows if r["scheme"] == label and r["error"] is not None], key=lambda r: r["n"])
        if not mine:
            continue
        t, err = [r["wall_s"] for r in mine], [max(r["error"], 1e-5) for r in mine]
        ax.plot(t, err, color=COLOURS[label], marker=MARKERS[label], ms=7, lw=1.0, label=label)
        for r, x, y in zip(mine, t, err):
            ax.annotate(f"{r['n']}", (x, y), textcoords="offset points", xytext=(5, 4), fontsize=7,
                        color=COLOURS[label])
    from matplotlib.ticker import FuncFormatter, LogLocator
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):  # plain labels at 1, 2 and 5 times powers of ten
        axis.set_major_locator(LogLocator(base=10.0))
        axis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.grid(True, which="both", alpha=0.25)
    ax.set_xlabel("wall time of the run (s)")
    ax.set_ylabel("|decay rate / exact - 1|")
    ax.set_title(f"Taylor-Green, Re = 100, to t = {cfg['tg_end']} s: decay-rate error against wall time "
                 "(labels: L/dx)", fontsize=10)
    failed = [f"{r['scheme']} L/dx = {r['n']}" for r in rows if r["error"] is None]
    if failed:
        ax.text(0.01, 0.01, "unstable (not shown): " + ", ".join(failed), transform=ax.transAxes, fontsize=7,
                color="tab:red")
    ax.legend(fontsize=8)
    save_figure(fig, path)


# ============================================================================ Markdown

def _table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _pct(v, sign=False) -> str:
    return "-" if v is None else (f"{100 * v:+.2f} %" if sign else f"{100 * v:.2f} %")


def dam_summary(rows) -> str:
    n = max(r["n"] for r in rows)
    ok = sorted([r for r in rows if r["n"] == n and r["loss"] is not None], key=lambda r: r["loss_mean"])
    if not ok:
        return "Every dam-break run was unstable."
    failed = [r["scheme"] for r in rows if r["n"] == n and r["loss"] is None]
    t_end = ok[0]["t"][-1]
    text = (f"At H/dx = {n} the mechanical energy over the last unit of t sqrt(g/H) ({t_end - DAM_WINDOW:g} to "
            f"{t_end:g}) averages from {ok[0]['last_window']['mean']:.3f} E0 ({ok[0]['scheme']}, the least "
            f"dissipative) to {ok[-1]['last_window']['mean']:.3f} E0 ({ok[-1]['scheme']}, the most); in order "
            f"of increasing loss: {', '.join(r['scheme'] for r in ok)}. ")
    wide = [f"{r['scheme']} (by up to {r['last_window']['scatter']:.3f} E0)" for r in ok
            if r["last_window"]["scatter"] > 0.02]
    if wide:
        text += ("Over that window E/E0 jumps from frame to frame about its straight-line trend with "
                 + ", ".join(wide) + ", so its value at t_end depends on the frame. ")
    text += (f"The energy rose above E0 by at most {100 * max(r['max_rise'] for r in ok):.3f} % (its largest "
             f"value at t sqrt(g/H) <= {max(r['t_max_rise'] for r in ok):.2f} in every run), and each run took "
             f"{min(r['wall_s'] for r in ok):.0f}-{max(r['wall_s'] for r in ok):.0f} s.")
    return text + (f" Unstable: {', '.join(failed)}." if failed else "")


def tg_summary(rows) -> str:
    n = max(r["n"] for r in rows)
    ok = sorted([r for r in rows if r["n"] == n and r["error"] is not None], key=lambda r: r["error"])
    if not ok:
        return "Every Taylor-Green run was unstable."
    good = [r["scheme"] for r in ok if r["error"] < 0.05]
    bad = [f"{r['scheme']} ({r['ratio']:.2f}x)" for r in ok if r["error"] >= 0.05]
    text = (f"At L/dx = {n} the decay rate is within 5 % of the analytic one with "
            f"{', '.join(good) if good else 'no scheme'}"
            + (f"; off by more with {', '.join(bad)}" if bad else "") + ". "
            f"Smallest error: {ok[0]['scheme']} ({ok[0]['error']:.2e} in {ok[0]['wall_s']:.1f} s); "
            f"cheapest run within 5 %: ")
    within = sorted([r for r in rows if r["error"] is not None and r["error"] < 0.05], key=lambda r: r["wall_s"])
    text += (f"{within[0]['scheme']} at L/dx = {within[0]['n']} ({within[0]['error']:.2e} in "
             f"{within[0]['wall_s']:.1f} s)." if within else "none.")
    grew = [f"{r['scheme']} at L/dx = {r['n']} (+{100 * r['growth']:.1f} %)" for r in rows if r.get("growth")]
    if grew:
        text += (" The kinetic energy of the decaying vortex grew from one frame to the next (spurious) with "
                 + ", ".join(grew) + ".")
    failed = [r["scheme"] for r in rows if r["n"] == n and r["error"] is None]
    return text + (f" Unstable: {', '.join(failed)}." if failed else "")


def markdown(part3: dict) -> str:
    meta, dam, tg = part3["meta"], part3["dam"], part3["tg"]
    cfg = meta["cfg"]
    s = ["## Part 3: fluid schemes\n",
         (f"Run by `{meta['command']}` on {meta['date']} (torch {meta['torch']}, {meta['threads']} thread(s); load "
          f"average {meta['load_start']:.1f} at the start, {meta['load_end']:.1f} at the end; {meta['time_s']:.0f} s "
          "for this part). Wendland kernel, h = 1.5 dx, adaptive time step; wall time of `Solver.run` (frames "
          "included). Schemes with their default coefficients unless said; `riemann+transport_velocity` is "
          "`Solver(scene, scheme=\"riemann\", effects=(\"transport_velocity\",))`.\n")]
    if dam:
        s.append("### Dam break on a wall: energy dissipation\n")
        s.append(f"Scene `dam_break_wall_pressure` (a column 2H x H in a closed tank {TANK_LENGTH} H long, H = 1 m), "
                 f"float32, to t sqrt(g/H) = {cfg['dam_end']}, frames every {cfg['dam_every']} sqrt(H/g). "
                 "E = sum 1/2 m |v|^2 + g sum m z over the fluid (z from the tank floor), E0 its value at t = 0; "
                 "\"lost at t_end\" = 1 - E(t_end)/E0; \"last unit\": E/E0 over the frames of the last unit of "
                 f"t sqrt(g/H) ({cfg['dam_end'] - DAM_WINDOW:g} to {cfg['dam_end']:g}), mean (min-max), and "
                 "\"lost, mean\" = 1 - that mean; \"scatter\": the largest distance of a frame's E/E0 from the "
                 "straight line fitted over that window. The lowest E the fluid can reach is that of a layer at rest "
                 f"over the whole floor, E_rest = {dam[0]['rest_ratio']:.3f} E0, so \"of available\" = "
                 "(1 - mean) / (1 - E_rest/E0); \"max rise\": the largest E/E0 - 1 of any frame. The plot "
                 "is the comparison of Fig. 5 of the SPH review of Xu et al. (2023).\n")
        s.append(_table(["scheme", "H/dx", "fluid particles", "steps", "E(t_end)/E0", "lost at t_end",
                         "last unit: E/E0 mean (min-max)", "scatter", "lost, mean", "of available", "max rise",
                         "wall s", "note"],
                        [[r["scheme"], r["n"], r["particles"], r["steps"],
                          "-" if r["loss"] is None else f"{1 - r['loss']:.4f}", _pct(r["loss"])]
                         + (["-", "-"] if r["last_window"] is None else
                            [(f"{r['last_window']['mean']:.4f} ({r['last_window']['min']:.3f}-"
                              f"{r['last_window']['max']:.3f})"), f"{r['last_window']['scatter']:.3f}"])
                         + [_pct(r["loss_mean"]), _pct(r["loss_of_available"]), f"{100 * r['max_rise']:.3f} %",
                            f"{r['wall_s']:.1f}", r["failed"] or ""] for r in dam]) + "\n")
        s.append(dam_summary(dam) + "\n")
        s.append("![dam break: energy of the schemes](schemes_dam_energy.png)\n")
    if tg:
        s.append("### Taylor-Green vortex: decay-rate error against wall time\n")
        s.append(f"Scene `taylor_green` (Re = 100, periodic unit square, U = 1 m/s, c0 = 10 m/s), float64, "
                 f"physics background_pressure = 0 for every scheme and alpha_delta = 0 for delta_sph and "
                 f"delta_plus_sph (their velocity diffusion would add viscosity), to t = {cfg['tg_end']} s, 11 "
                 "frames; rate = least-squares slope of ln E_kin against t, as tests/validation/test_taylor_green.py, "
                 "against the analytic 16 pi^2 nu / L^2 (nu = 0.01 m^2/s). wcsph keeps its artificial viscosity "
                 "(alpha = 0.1). \"E_kin growth\": the largest rise of the kinetic energy from one frame to the "
                 "next (0 for a vortex that only decays, as it should).\n")
        s.append(_table(["scheme", "L/dx", "particles", "steps", "rate / exact", "abs(rate / exact - 1)",
                         "E_kin growth", "wall s", "note"],
                        [[r["scheme"], r["n"], r["particles"], r["steps"],
                          "-" if r["ratio"] is None else f"{r['ratio']:.4f}",
                          "-" if r["error"] is None else f"{r['error']:.2e}", _pct(r.get("growth")),
                          f"{r['wall_s']:.1f}", r["failed"] or ""] for r in tg]) + "\n")
        s.append(tg_summary(tg) + "\n")
        s.append("![Taylor-Green: error against time](schemes_tg_error_vs_time.png)\n")
    return "\n".join(s)


if __name__ == "__main__":
    sys.exit("scheme_study is part 3 of scripts/accuracy_vs_time.py: run that "
             "(e.g. --no-part1 --no-runs for part 3 alone)")
