"""Time integration: kick-drift-kick leapfrog and the adaptive time step."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import torch

from .fields import FIELDS
from .operators import dot
from .state import State


class KickDriftKick:
    """Leapfrog in kick-drift-kick form with one rate evaluation per step (Monaghan 2005,
    Rep. Prog. Phys. 68, section 9):

        v^{n+1/2} = v^n + dt/2 a^n,   rho^{n+1/2} = rho^n + dt/2 drho^n,   x^{n+1} = x^n + dt v^{n+1/2}
        rates at (x^{n+1}, v^{n+1/2} + dt/2 a^n, rho^{n+1/2} + dt/2 drho^n)   [predicted end-of-step values]
        v^{n+1} = v^{n+1/2} + dt/2 a^{n+1},   rho^{n+1} = rho^{n+1/2} + dt/2 drho^{n+1}

    For forces that depend on positions only this is velocity Verlet: symplectic and time reversible.
    What it advances comes from the field registry (torchsph.fields): every rate in the state (dv, drho,
    de, ...) kicks the field it is the rate `of` on the particle kinds that integrate it, exactly as drho
    kicks rho; positions drift with v^{n+1/2} on the bodies that move, plus half a step of each drift rate
    and each drift velocity (XSPH's, from the last evaluation);
    position corrections (particle shifting) and velocity corrections (conservative smoothing) are
    added after the step, and then `constrain` corrects the end-of-step state (the step's constraint
    stage: plasticity's radial return). The constraint corrects the predicted state too, before its
    evaluation: the rates must see stresses on the yield surface, not the elastic trial (which overshoots
    it by 3 G eps_dot dt and made an impact far too stiff); the `constrained` fields (those the constraint
    writes) then end at their corrected prediction plus dt/2 of the change of their rate,
    u~ + dt/2 (du^{n+1} - du^n) (the trapezoid where the constraint changed nothing), and the end-of-step
    constraint returns what that correction added. The rates of the last evaluation are kept in the
    state so a restarted run continues exactly.

    Transport velocity (Adami, Hu & Adams 2013, JCP 241, eqs. (14)-(17), as numbered by PySPH's
    TransportVelocityStep): the drift rate ``dv_bg`` moves particles with v~^{n+1/2} = v^{n+1/2} +
    dt/2 dv_bg^n (eq. (15)) instead of v^{n+1/2} (eq. (16)), and the evaluation sees v~ - v of that drift
    as ``v_transport`` = v + dt/2 dv_bg^n (for the artificial stress). One difference from eqs.
    (14)-(17): the rates are evaluated with the predicted end-of-step velocity v^{n+1/2} + dt/2 a^n, not
    with v^{n+1/2}; measured on the Taylor-Green vortex (L/dx = 25) it changes the fitted decay rate by
    under 1 % (lattice start 1.66x vs 1.68x, relaxed start 1.119x vs 1.120x with p_b = rho0 c0^2).

    set_fields: (field, relation) of the fields a set term computes from the positions (``rho`` by
    summation density on the fluid, from det F on total-Lagrangian solids): on the relation's
    destinations the step ends with the evaluation's value instead of advancing them by their rate.
    """

    def __init__(self, set_fields: tuple = ()):
        self.set_fields = tuple(set_fields)

    def step(self, state: State, dt: float, evaluate: Callable[[State], State], wrap=None,
             constrain: Callable[[State], State] | None = None, constrained: tuple[str, ...] = ()) -> State:
        half = 0.5 * dt
        present = [FIELDS[n] for n in state.fields if n in FIELDS]
        rates = [f for f in present if f.role == "rate"]
        drifts = [f for f in present if f.role == "drift"]
        drift_velocities = [f for f in present if f.role == "drift_velocity"]
        corrections = [f for f in present if f.role == "position_correction"]
        smoothing = [f for f in present if f.role == "velocity_correction"]
        kicked = {r.name: state.integrating(r.of, r.integrated_by) for r in rates}  # (N,) bool: who integrates it
        weights = {r.name: _broadcast(kicked[r.name], state[r.of]) for r in rates}
        halves = {r.of: state[r.of] + half * state[r.name] * weights[r.name] for r in rates}
        predicted = {r.of: halves[r.of] + half * state[r.name] * weights[r.name] for r in rates}
        moving = _broadcast(state.moving(), state["x"])  # what drifts: the bodies that move (Body.moves)
        velocity = halves["v"]
        if drifts:  # v~ - v: the drift's offset from the velocity
            offset = half * state[drifts[0].name] * moving
            for d in drifts[1:]:
                offset = offset + half * state[d.name] * moving
            velocity = velocity + offset
            predicted.update({f.name: predicted["v"] + offset for f in FIELDS.values()
                              if f.start == "v" and f.name in state})
        for f in drift_velocities:  # XSPH: the positions move with the smoothed velocity
            velocity = velocity + state[f.name]
        x_new = state["x"] + dt * velocity * moving
        predicted["x"] = wrap(x_new) if wrap is not None else x_new
        guess = state.replace(fields=predicted)
        out = evaluate(constrain(guess) if constrain is not None else guess)
        ends = {r.of: torch.where(_broadcast(kicked[r.name], out[r.of], bool),
                                  out[r.of] + half * (out[r.name] - state[r.name]) if r.of in constrained
                                  else halves[r.of] + half * out[r.name],
                                  out[r.of]) for r in rates}
        for name, relation in self.set_fields:  # computed from the positions on these bodies
            if name in ends:
                ends[name] = torch.where(_broadcast(state.destinations(relation), out[name], bool), out[name], ends[name])
        if corrections:  # a displacement after the step (terms.shifting)
            shift = out[corrections[0].name]
            for c in corrections[1:]:
                shift = shift + out[c.name]
            x_corrected = out["x"] + shift * moving
            ends["x"] = wrap(x_corrected) if wrap is not None else x_corrected
        for f in smoothing:  # a velocity change after the step, on the particles that integrate v
            ends["v"] = ends["v"] + out[f.name] * weights["dv"]
        # time, step and dt are the caller's bookkeeping (kept out of compiled graphs)
        end = out.replace(fields=ends)
        return constrain(end) if constrain is not None else end


def _broadcast(mask: torch.Tensor, like: torch.Tensor, dtype=None) -> torch.Tensor:
    """The (N,) mask as `dtype` (like's, by default), shaped to broadcast against like (N, ...)."""
    return mask.to(dtype or like.dtype).reshape(mask.shape + (1,) * (like.dim() - 1))


@dataclass
class AdaptiveTimeStep:
    """dt = min(CFL_a h / max(c + |v|), CFL_f sqrt(h / |a|max), CFL_v h^2 / nu) over the particles that
    integrate their velocity, c the fastest wave speed of each particle's material (a fluid's c0, a
    solid's longitudinal wave; materials.Material.wave_speed) (Monaghan 1992; Morris et al. 1997 eqs.
    9-10; Adami et al. 2012 eq. 29; Gray et al. 2001 for solids), and the limits the step's terms give
    (heat conduction's h^2 / alpha)."""

    h: float
    nu: float = 0.0
    cfl_acoustic: float = 0.25
    cfl_force: float = 0.25
    cfl_viscous: float = 0.125
    dt_max: float = math.inf
    # terms with a stability limit of their own (a method time_step_limit(state) -> {name: dt})
    terms: tuple = ()

    def limits(self, state: State) -> dict[str, float]:
        moving = state.integrating("v", FIELDS["dv"].integrated_by)
        v2 = torch.where(moving, dot(state["v"], state["v"]), 0.0)
        signal = torch.where(moving, state.constant("wave_speed") + v2.sqrt(), 0.0).max()
        amax = torch.where(moving, dot(state["dv"], state["dv"]), 0.0).max().sqrt().clamp_min(1e-30)
        both = torch.stack([self.cfl_acoustic * self.h / signal,
                            self.cfl_force * torch.sqrt(self.h / amax)]).tolist()  # one sync per step
        nu = float(self.nu)
        out = {"acoustic": both[0], "force": both[1],
               "viscous": self.cfl_viscous * self.h ** 2 / nu if nu > 0 else math.inf}
        for term in self.terms:
            out.update(term.time_step_limit(state))
        return out

    def __call__(self, state: State) -> float:
        return min(min(self.limits(state).values()), self.dt_max)
