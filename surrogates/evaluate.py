"""`torchsph-eval`: rollouts of a trained model on a split, their metrics and an animation.

    torchsph-eval checkpoint=runs/train/DATE/model.pt                 # the test split of its dataset
    torchsph-eval checkpoint=runs/train/DATE split=valid steps=20 gif=null

Writes into out_dir (default: beside the checkpoint, eval_<split>/): `metrics.json` (the means over
trajectories of mse_5, mse_20, mse, ekin_mse and sinkhorn, see surrogates.rollout, plus every
trajectory's own, with the MSE per step) and `rollout_<split>_<NNNNN>.gif` (solver and surrogate
side by side). Exit codes: 0 done, 2 bad config.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

from torchsph.config import ConfigError

from .app import EXIT_CONFIG, EXIT_OK, compose, hydra_app, need, split_argv
from .data import FLUID, load_metadata, read_split
from .rollout import metrics, rollout, summarise
from .train import load_simulator


def animate(true: np.ndarray, pred: np.ndarray, ptype: np.ndarray, bounds, path: Path, fps: int = 10,
            every: int = 1, frame_dt: float = 1.0, title: str = "") -> Path:
    """A GIF of two panels, solver (true) and surrogate (pred), frames (T, N, 2) (the first two axes in 3-D)."""
    try:
        import matplotlib
    except ImportError:
        raise ImportError("the rollout animation needs matplotlib, which is not installed: "
                          "pip install 'torchsph[surrogates]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, axes = plt.subplots(1, 2, figsize=(8, 4.3), dpi=80)
    colours = np.where(ptype == FLUID, "tab:blue", "0.4")
    size = max(1.0, 4000.0 / max(len(ptype), 1))
    scatters = []
    for ax, name in zip(axes, ("solver (torchsph)", "surrogate (GNS)")):
        ax.set_xlim(*bounds[0])
        ax.set_ylim(*bounds[1])
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(name, fontsize=10)
        scatters.append(ax.scatter(true[0, :, 0], true[0, :, 1], s=size, c=colours, linewidths=0))
    label = fig.suptitle(title, fontsize=10)
    frames = list(range(0, true.shape[0], max(1, every)))

    def draw(k):
        for sc, data in zip(scatters, (true, pred)):
            sc.set_offsets(data[k, :, :2])
        label.set_text(f"{title}  t = {k * frame_dt:.3g} s (frame {k})")
        return scatters

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def _check(cfg: dict) -> None:
    if cfg.get("checkpoint") is None:
        raise ConfigError("checkpoint: give the trained model, checkpoint=OUT_DIR/model.pt (torchsph-train writes it)")
    if not Path(str(cfg["checkpoint"])).exists():
        raise ConfigError(f"checkpoint={cfg['checkpoint']}: no such file or folder")
    if cfg.get("split") not in ("train", "valid", "test"):
        raise ConfigError(f"split={cfg.get('split')!r}: allowed: train, valid, test")
    need(cfg, "trajectories", "int", 1, allow_none=True)
    need(cfg, "steps", "int", 1, allow_none=True)
    need(cfg, "threads", "int", 1, allow_none=True)
    if cfg.get("sinkhorn") is not None:
        need(cfg, "sinkhorn.reg", "number", 1e-300)
        for key in ("steps", "every", "iterations"):
            need(cfg, f"sinkhorn.{key}", "int", 1)
        need(cfg, "sinkhorn.max_particles", "int", 2, allow_none=True)
    if cfg.get("gif") is not None:
        for key in ("trajectory", "every", "fps"):
            need(cfg, f"gif.{key}", "int", 0 if key == "trajectory" else 1)
    from torchsph.config import check_device
    check_device(str(cfg["device"]))


def _check_dataset(data_meta: dict, model_meta: dict, data: Path) -> None:
    """The dataset must be of the model's world: dimension, periodic axes, box and particle spacing."""
    for key, what in (("dim", "dimension"), ("periodic_boundary_conditions", "periodic axes"), ("bounds", "box"),
                      ("dx", "particle spacing dx")):
        if data_meta.get(key) != model_meta.get(key):
            raise ConfigError(f"data={data}: its {what} {data_meta.get(key)} is not the model's "
                              f"{model_meta.get(key)}; evaluate on a dataset of the scene the model was trained on")


def evaluate(cfg: dict) -> dict:
    """Roll out, measure, write metrics.json (and the GIF); returns the metrics."""
    _check(cfg)
    if cfg.get("threads"):
        torch.set_num_threads(cfg["threads"])
    device = torch.device(cfg["device"])
    sim, saved = load_simulator(cfg["checkpoint"], device)
    if not (cfg["data"] or saved.get("data")):
        raise ConfigError(f"checkpoint={cfg['checkpoint']} does not name its dataset; give data=DATASET_FOLDER")
    data = Path(cfg["data"] or saved["data"])
    meta = saved["metadata"]
    _check_dataset(load_metadata(data), meta, data)
    trajectories = read_split(data, cfg["split"], meta["dim"])
    if not trajectories:
        raise ConfigError(f"split={cfg['split']}: {data / (cfg['split'] + '.h5')} holds no trajectories")
    trajectories = trajectories[:cfg["trajectories"] or len(trajectories)]
    ckpt = Path(cfg["checkpoint"])
    out_dir = Path(cfg["out_dir"] or (ckpt if ckpt.is_dir() else ckpt.parent) / f"eval_{cfg['split']}")
    out_dir.mkdir(parents=True, exist_ok=True)
    frame_dt = meta["dt"] * meta["write_every"]
    start = sim.cfg.history + 1
    per = []
    wall0 = time.perf_counter()
    for n, tr in enumerate(trajectories):
        pos = torch.from_numpy(tr["position"]).to(device)
        ptype = torch.from_numpy(tr["particle_type"]).long().to(device)
        steps = min(cfg["steps"] or pos.shape[0], pos.shape[0] - start)
        t0 = time.perf_counter()
        pred = rollout(sim, pos, ptype, steps)
        rollout_s = time.perf_counter() - t0
        m = metrics(pred.cpu(), pos[start:start + steps].cpu(), pos[start - 1].cpu(), ptype.cpu(),
                    sim.box(pos.cpu()), frame_dt, sinkhorn=cfg.get("sinkhorn"))
        m.update({"trajectory": tr["name"], "rollout_s": rollout_s, "ms_per_step": 1e3 * rollout_s / max(steps, 1)})
        per.append(m)
        gif = cfg.get("gif")
        if gif is not None and gif["trajectory"] == n:
            true = torch.cat([pos[:start], pos[start:start + steps]]).cpu().numpy()
            full = torch.cat([pos[:start], pred]).cpu().numpy()
            m["gif"] = str(animate(true, full, tr["particle_type"], meta["bounds"],
                                   out_dir / f"rollout_{cfg['split']}_{tr['name']}.gif", gif["fps"], gif["every"],
                                   frame_dt, title=f"{meta.get('case', '')} {cfg['split']} {tr['name']}"))
    mean = summarise(per)
    result = {"checkpoint": str(cfg["checkpoint"]), "data": str(data), "split": cfg["split"],
              "trained_steps": saved.get("step"), "trajectories": len(per), "wall_s": time.perf_counter() - wall0,
              "mean": mean, "per_trajectory": per}
    (out_dir / "metrics.json").write_text(json.dumps(result, indent=1))
    result["out_dir"] = str(out_dir)
    return result


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    overrides, runs = split_argv(argv)
    if not runs:  # --help, --cfg ...: Hydra answers (the task never runs)
        hydra_app("eval", lambda cfg: None, argv, "torchsph-eval")
        return EXIT_OK
    try:
        cfg = compose("eval", overrides)
        result = evaluate(cfg)
    except (ConfigError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_CONFIG
    m = result["mean"]

    def fmt(v):
        return "-" if v is None else f"{v:.3e}"
    print(f"{result['split']}: {result['trajectories']} trajectories, MSE_5 {fmt(m.get('mse_5'))}, MSE_20 "
          f"{fmt(m.get('mse_20'))}, E_kin MSE {fmt(m.get('ekin_mse'))}, Sinkhorn {fmt(m.get('sinkhorn'))}, "
          f"{fmt(m.get('ms_per_step'))} ms per step -> {result['out_dir']}/metrics.json")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
