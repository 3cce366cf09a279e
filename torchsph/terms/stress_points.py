"""Stress points: the solid's stress carried by a second set of points between its particles (Dyka &
Ingel 1995, Comput. Struct. 57, 573-580; Dyka, Randles & Ingel 1997, IJNME 40, 2325-2341; Randles &
Libersky 2000, IJNME 48, 1445-1462; review eqs. 40-41).

The solid's own particles become velocity points: they carry mass and velocity and feel the stress
divergence. The stress points (role stress_point) carry density, pressure and deviatoric stress; they
sit between the velocity points and move with the velocity interpolated there. The velocity gradient
at a stress point comes from the velocity points around it, and the force on a velocity point from the
stresses of the stress points around it:

    v_s = sum_i V_i v_i W_si / sum_i V_i W_si                                  (the stress point's velocity)
    (grad v)_s = sum_i V_i (v_i - v_s) (x) grad_s W_si                          (eq. 40: strain rate at s)
    drho_s/dt = -rho_s tr(grad v)_s,  dS_s/dt: Hooke's law (terms.solids.HookeStressRate)
    m_i dv_i/dt = sum_s V_s sigma_s . (V_i grad_i W_is + phi_si g_s),  sigma = -p I + S   (eq. 41: force at i)

with V = m / rho, phi_si = V_i W_si / sum_k V_k W_sk, g_s = sum_k V_k grad_s W_sk (zero midway between
velocity points; the force is the one whose work is the strain work, StressPointForce), and the
velocity point's density rho_i = m_i / V_i from the volumes of its stress points, V_i = sum_s V_s W_is /
sum_s W_is. A collocated particle sees its neighbours symmetrically, so a zig-zag velocity (every other
particle moving the other way) has no gradient at the particles and no stress resists it; the tensile
instability grows from that mode. A stress point between two velocity points sees their difference, so
the mode is resisted; how strongly depends on the kernel (with Wendland at h = 1.5 dx its gradient is
2.3 % of the two-point difference 2 / dx, as the farther particles alternate in sign). With a kernel
that moves with the particles (Eulerian) stress points reduce the tensile instability but do not remove
it (Belytschko & Xiao 2002, Comput. Math. Appl. 43, 329-350; scene bar_tension). On a uniform lattice sum_i V_i grad_s W_si = 0 at
every stress point and sum_s V_s grad_i W_is = 0 at every velocity point: a uniform stress exerts no
force. Momentum is kept exactly, and the strain work is exactly the kinetic energy lost.

Built by scheme effect `stress_points` on scenes that place the points (scene.stress_points=true on
bar_tension); the other solid terms then act on the stress points instead of the particles.
"""
from __future__ import annotations

import torch

from ..bodies import Relation
from ..operators import PairCache, sum_to_i
from ..state import State
from .base import RateTerm, SetTerm

# stress point i <- its velocity points j, and velocity point i <- its stress points j
STRESS_POINTS = Relation(dest=("stress_point",), src=("solid",), formulation="ul")
VELOCITY_POINTS = Relation(dest=("solid",), src=("stress_point",), formulation="ul")
# the stress points alone (per-particle terms: the equation of state, the stress rate)
ON_STRESS_POINTS = Relation(dest=("stress_point",), src=())


class VelocityPointDensity(SetTerm):
    """rho_i = m_i / V_i at the velocity points, V_i = sum_s V_s W_is / sum_s W_is the mean volume of the
    stress points around i (V_s = m_s / rho_s): the velocity points' volumes follow their stress points'
    densities, which are integrated, so the velocity-point bodies hold rho out of the integration
    (Body.fixed)."""

    name = "velocity_point_density"
    reads = ("rho", "m")
    writes = ("rho",)
    relation = VELOCITY_POINTS

    def __call__(self, state: State, pc: PairCache):
        (_, rho_s), (_, m_s) = pc.gather("rho"), pc.gather("m")
        w = pc["W"]
        num, den = sum_to_i(state.n, pc.pairs, torch.stack([w * m_s / rho_s, w], dim=-1)).unbind(-1)
        velocity_point = state.destinations(self.relation)
        volume = num / torch.where(velocity_point, den, 1.0)
        return {"rho": torch.where(velocity_point, state["m"] / torch.where(velocity_point, volume, 1.0), state["rho"])}


class StressPointVelocity(SetTerm):
    """v_s = sum_i V_i v_i W_si / sum_i V_i W_si: the stress point's velocity, interpolated from its
    velocity points (Shepard-normalised, so a uniform motion is exact); the stress points drift with it."""

    name = "stress_point_velocity"
    reads = ("v", "rho", "m")
    writes = ("v",)
    relation = STRESS_POINTS

    def __call__(self, state: State, pc: PairCache):
        (_, v_j), (_, rho_j), (_, m_j) = pc.gather("v"), pc.gather("rho"), pc.gather("m")
        weight = pc["W"] * m_j / rho_j
        sums = sum_to_i(state.n, pc.pairs, torch.cat([weight.unsqueeze(-1) * v_j, weight.unsqueeze(-1)], dim=-1))
        stress_point = state.destinations(self.relation)
        den = torch.where(stress_point, sums[:, -1], 1.0).unsqueeze(-1)
        return {"v": torch.where(stress_point.unsqueeze(-1), sums[:, :-1] / den, state["v"])}


class StressPointContinuity(RateTerm):
    """drho_s/dt = -rho_s tr(grad v)_s at the stress points, from the velocity gradient their velocity
    points give (the continuity equation in its strain-rate form, consistent with the stress rate)."""

    name = "stress_point_continuity"
    reads = ("rho", "grad_v")
    writes = ("drho",)
    uses_pairs = False
    relation = ON_STRESS_POINTS

    def __call__(self, state: State, pc: PairCache | None):
        divergence = state["grad_v"].diagonal(dim1=-2, dim2=-1).sum(-1)
        return {"drho": torch.where(state.destinations(self.relation), -state["rho"] * divergence, 0.0)}


class StressPointForce(RateTerm):
    """m_i dv_i/dt = sum_s V_s sigma_s . (V_i grad_i W_is + phi_si g_s), sigma_s = -p_s I + S_s: the momentum
    equation at the velocity points from the stresses of the stress points (eq. 41; Dyka et al. 1997,
    Randles & Libersky 2000), with phi_si = V_i W_si / sum_k V_k W_sk the weights of the stress point's
    velocity and g_s = sum_k V_k grad_s W_sk. It is the force whose work is exactly the strain work of the
    velocity gradient at the stress points: with v_s = sum_i phi_si v_i, (grad v)_s = sum_i v_i (x) (V_i
    grad_s W_si - phi_si g_s), and -sum_s V_s sigma_s : (grad v)_s = sum_i m_i v_i . dv_i/dt. Since sum_i
    phi_si = 1 the pair terms sum to zero: momentum is kept exactly. g_s vanishes at a stress point midway
    between its velocity points; the second term matters once the points drift off the middle (without
    it the work balance is off by sum_s V_s sigma_s : v_s (x) g_s, which a prestress makes large).
    corrected: the velocity gradient's kernel gradients are L_s grad W (operator kgc at the stress points,
    terms.solids.VelocityGradient), and so are the force's: every grad W and g_s above takes L_s, which
    keeps the work balance exact and makes the staggered sums exact for a linear field (the plain kernel's
    staggered gradient moment is not 1: about 2 % too stiff with Wendland at h = 1.5 dx)."""

    name = "stress_point_force"
    reads = ("p", "S", "rho", "m")
    writes = ("dv",)
    relation = VELOCITY_POINTS

    def __init__(self, corrected: bool = False):
        self.corrected = corrected
        if corrected:
            self.reads = self.reads + ("solid_L",)

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_s), (m_i, m_s), (_, p_s), (_, S_s) = pc.gather("rho"), pc.gather("m"), pc.gather("p"), pc.gather("S")
        grad_w, w = pc["gradW"], pc["W"]  # grad_i W_is = -grad_s W_si
        V_i = (m_i / rho_i).unsqueeze(-1)
        # at each stress point (the j ends): sum_k V_k W_sk and g_s = sum_k V_k grad_s W_sk
        at_s = torch.zeros(state.n, 1 + state.dim, dtype=w.dtype, device=w.device).index_add(
            0, pc.pairs.j, torch.cat([V_i * w.unsqueeze(-1), -V_i * grad_w], dim=-1))
        shepard, g = at_s[pc.pairs.j, :1].clamp_min(torch.finfo(w.dtype).tiny), at_s[pc.pairs.j, 1:]
        eye = torch.eye(state.dim, dtype=S_s.dtype, device=S_s.device)
        sigma = (m_s / rho_s)[:, None, None] * (S_s - p_s[:, None, None] * eye)  # V_s sigma_s
        direction = V_i * grad_w + V_i * w.unsqueeze(-1) / shepard * g
        if self.corrected:  # the corrected gradient L_s grad W at the stress point, as the velocity gradient's
            direction = (pc.gather("solid_L")[1] @ direction.unsqueeze(-1)).squeeze(-1)
        force = (sigma @ direction.unsqueeze(-1)).squeeze(-1) / m_i.unsqueeze(-1)
        return {"dv": torch.where(state.destinations(self.relation).unsqueeze(-1),
                                  sum_to_i(state.n, pc.pairs, force), 0.0)}
