"""Conserved quantities and health checks of a state."""
from __future__ import annotations

import torch

from .state import State


class SimulationError(RuntimeError):
    """A run became unphysical; the message names the step, time, particle count and likely cause."""


def body_totals(state: State, g) -> dict[str, torch.Tensor]:
    """Mass, linear momentum, kinetic and potential energy of the bodies that move (the fluid, a
    deformable solid; tensors, no sync); with an internal energy field e (a gas) also the internal
    energy sum m e, and with a deviatoric stress S (a solid) its elastic energy, both counted in the
    total; with heat conduction the heat sum C T of every conducting body ("thermal", not in the total).
    A solid's stress points (terms.stress_points) carry its stress, not its mass or motion: their m is
    the volume weight of their density, and they count only in the elastic energy."""
    moving = state.moving() & ~state.of_roles(("stress_point",))
    m, v, x = state["m"][moving], state["v"][moving], state["x"][moving]
    gt = torch.as_tensor(g, dtype=x.dtype, device=x.device)
    kinetic = 0.5 * (m * v.square().sum(-1)).sum()
    potential = -(m * (x * gt).sum(-1)).sum()
    out = {"mass": m.sum(), "momentum": (m.unsqueeze(-1) * v).sum(0), "kinetic": kinetic,
           "potential": potential, "total": kinetic + potential}
    if "e" in state:
        out["internal"] = (m * state["e"][moving]).sum()
        out["total"] = out["total"] + out["internal"]
    if "S" in state and "e" not in state:  # with an energy equation e holds the stresses' work
        out["elastic"] = elastic_energy(state)
    if "F" in state:  # total-Lagrangian solids: their stored energy
        from .terms.total_lagrangian import stored_energy
        out["elastic"] = out.get("elastic", 0.0) + stored_energy(state)
    if "elastic" in out:
        out["total"] = out["total"] + out["elastic"]
    if "heat_capacity" in state:  # heat conduction: the heat of every conducting body, fluid or not (J, from 0 K)
        out["thermal"] = (state["heat_capacity"] * state["T"] * (state["conductivity"] > 0)).sum()
    return out


def elastic_energy(state: State) -> torch.Tensor:
    """The strain energy of the updated-Lagrangian elastic bodies (and yielding total-Lagrangian ones), sum_i V_i (S_i : S_i / (4 G) + p_i^2 / (2 K))
    with V = m / rho (Hooke's law; materials.ElasticSolid), S : S of the 3-D deviator
    (terms.solids.deviator_square)."""
    from .terms.solids import deviator_square

    G, K = state.constant("shear_modulus"), state.constant("bulk_modulus")
    # and the yielding total-Lagrangian ones, whose stress is the same hypoelastic S and p
    solid = (G > 0) & state.of_bodies(torch.tensor([b.formulation == "ul" or bool(getattr(b.material, "plastic", 0.0))
                                                    for b in state.bodies]))
    density = deviator_square(state["S"]) / (4.0 * torch.where(solid, G, 1.0)) + state["p"].square() / (2.0 * torch.where(solid, K, 1.0))
    return torch.where(solid, state["m"] / state["rho"] * density, 0.0).sum()


def check_health(state: State, lo: torch.Tensor, hi: torch.Tensor, periodic: torch.Tensor,
                 sound_speed: float | torch.Tensor | None = None) -> None:
    """Raise SimulationError on NaN/Inf, particles outside the box on non-periodic axes, or (given the
    sound speed c0, one number or one per particle) a particle faster than its c0: a weakly compressible
    model holds for Mach numbers well below 1, so a supersonic particle is a run that has blown up (in a
    periodic box, where nothing can leave the domain, that is what shows it)."""
    x, v = state["x"], state["v"]
    bad = ~(torch.isfinite(x).all(-1) & torch.isfinite(v).all(-1) & torch.isfinite(state["rho"]))
    outside = (((x < lo) | (x > hi)) & ~periodic).any(-1)
    fast = (v.square().sum(-1) > sound_speed ** 2) & ~bad if sound_speed is not None else torch.zeros_like(bad)
    n_bad, n_out, n_fast = (int(c) for c in torch.stack([bad.sum(), outside.sum(), fast.sum()]).tolist())
    where = f"at step {state.step}, t = {state.time:.6g} s"
    if n_bad:
        raise SimulationError(
            f"{n_bad} particle(s) have NaN/Inf position, velocity or density {where}; likely cause: the "
            f"time step is too large for the sound speed or forces (lower the CFL numbers) or the "
            f"particles clumped (tensile instability; try scheme=delta_sph)")
    if n_out:
        first = x[outside][0].tolist()
        raise SimulationError(
            f"{n_out} particle(s) left the domain {where} (one at {[round(c, 4) for c in first]}, box "
            f"{[round(c, 4) for c in lo.tolist()]} to {[round(c, 4) for c in hi.tolist()]}); likely cause: "
            f"particles passed through a wall "
            f"(wall too thin for the kernel support, or impact speed too high for the sound speed c0)")
    if n_fast:
        speeds = v.norm(dim=-1)
        first = int(torch.where(fast, speeds, -1.0).argmax())
        top = float(speeds[first])
        c0 = float(torch.as_tensor(sound_speed).expand(speeds.shape)[first])
        raise SimulationError(
            f"{n_fast} particle(s) move faster than the sound speed c0 = {c0:.4g} m/s {where} (up to "
            f"{top:.3g} m/s): the run has blown up; likely cause: a time step too large for c0 (a fixed "
            f"integrator.dt or CFL numbers) or a sound speed too low for the flow's speeds")
