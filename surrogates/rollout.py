"""Autoregressive rollouts of a simulator and the metrics LagrangeBench reports for them.

A rollout starts from the first history + 1 true frames and feeds each predicted frame back as
input. Metrics, with errors taken by the minimum image on periodic axes:
- mse_N: the squared position error, averaged over fluid particles, axes and the first N steps;
- ekin_mse: squared error of the kinetic energy per unit mass, E(t) = 1/2 mean_i |v_i|^2 with
  v_i = (x_i(t) - x_i(t - 1)) / (dt write_every) in m/s, averaged over the rollout steps;
- sinkhorn: the Sinkhorn divergence between predicted and true fluid clouds (POT's
  empirical_sinkhorn_divergence, squared Euclidean cost, entropic regularisation `reg` in m^2),
  averaged over every `every`-th of the first `steps` steps; each predicted particle is first moved
  to the image nearest its true counterpart, so that a periodic wrap is not counted as transport.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from .data import FLUID


@torch.no_grad()
def rollout(sim, position: Tensor, ptype: Tensor, steps: int, start: int = 0) -> Tensor:
    """Predicted frames start + history + 1 ... start + history + steps, (steps, N, d).

    sim: an object with `cfg.history` and `step(window, ptype)` (a gns.Simulator, or any stand-in).
    position: the true frames (T, N, d); particles that are not fluid follow them where given."""
    h = sim.cfg.history
    window = position[start:start + h + 1]
    fluid = (ptype == FLUID).unsqueeze(-1)
    out = []
    for s in range(steps):
        x = sim.step(window, ptype)
        t = start + h + 1 + s
        if t < position.shape[0]:
            x = torch.where(fluid, x, position[t].to(x))
        out.append(x)
        window = torch.cat([window[1:], x.unsqueeze(0)])
    return torch.stack(out)


def kinetic_energy(frames: Tensor, previous: Tensor, fluid: Tensor, box, frame_dt: float) -> Tensor:
    """E(t) = 1/2 mean over fluid of |x(t) - x(t - 1)|^2 / frame_dt^2 for frames (S, N, d), previous (N, d)."""
    seq = torch.cat([previous.unsqueeze(0), frames])
    v = box.minimum_image(seq[1:] - seq[:-1])[:, fluid] / frame_dt
    return 0.5 * v.square().sum(-1).mean(-1)


def sinkhorn_divergence(pred: np.ndarray, true: np.ndarray, reg: float, max_particles: int | None = None,
                        iterations: int = 100, seed: int = 0) -> float:
    """Sinkhorn divergence between two clouds (N, d) of equal weights (POT); a random subset of
    max_particles (the same indices in both) when the clouds are larger."""
    try:
        import ot
    except ImportError:
        raise ImportError("the Sinkhorn metric needs POT, which is not installed: "
                          "pip install 'torchsph[surrogates]'") from None

    if max_particles is not None and pred.shape[0] > max_particles:
        keep = np.random.default_rng(seed).choice(pred.shape[0], max_particles, replace=False)
        pred, true = pred[keep], true[keep]
    value = ot.bregman.empirical_sinkhorn_divergence(pred.astype(np.float64), true.astype(np.float64), reg,
                                                     numIterMax=iterations, warn=False)
    return float(np.asarray(value).reshape(-1)[0])


def metrics(pred: Tensor, true: Tensor, previous: Tensor, ptype: Tensor, box, frame_dt: float,
            mse_steps: tuple[int, ...] = (5, 20), sinkhorn: dict | None = None) -> dict:
    """Metrics of one rollout: pred and true (S, N, d) are the same frames, previous (N, d) the true frame
    before the first. sinkhorn: {"reg", "steps", "every", "max_particles", "iterations"} or None."""
    fluid = ptype == FLUID
    err = box.minimum_image(pred.double() - true.double())[:, fluid]
    per_step = err.square().mean(dim=(1, 2))
    out = {"steps": int(pred.shape[0]), "mse_per_step": per_step.tolist()}
    for n in mse_steps:
        out[f"mse_{n}"] = float(per_step[:n].mean()) if pred.shape[0] >= n else None
    out["mse"] = float(per_step.mean())
    e_pred = kinetic_energy(pred.double(), previous.double(), fluid, box, frame_dt)
    e_true = kinetic_energy(true.double(), previous.double(), fluid, box, frame_dt)
    out["ekin_mse"] = float((e_pred - e_true).square().mean())
    out["ekin_pred"], out["ekin_true"] = e_pred.tolist(), e_true.tolist()
    if sinkhorn:
        steps = range(sinkhorn.get("every", 5) - 1, min(pred.shape[0], sinkhorn.get("steps", 20)),
                      sinkhorn.get("every", 5))
        values = []
        for s in steps:
            t = true[s, fluid].double()
            p = t + err[s]  # each predicted particle at the image nearest its true counterpart
            values.append(sinkhorn_divergence(p.cpu().numpy(), t.cpu().numpy(), sinkhorn.get("reg", 1e-3),
                                              sinkhorn.get("max_particles"), sinkhorn.get("iterations", 100)))
        out["sinkhorn"] = float(np.mean(values)) if values else None
    return out


def summarise(per_trajectory: list[dict]) -> dict:
    """Means over trajectories of the scalar metrics."""
    keys = [k for k, v in per_trajectory[0].items() if isinstance(v, float) or v is None]
    out = {}
    for k in keys:
        vals = [m[k] for m in per_trajectory if m.get(k) is not None]
        out[k] = float(np.mean(vals)) if vals else None
    return out
