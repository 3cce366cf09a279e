"""Particle shifting of delta+-SPH: small position corrections that keep the particle distribution
uniform (no clumping, no voids), limited at the free surface so the surface is not diffused."""
from __future__ import annotations

import torch

from ..operators import PairCache, scatter
from ..state import State
from .base import SetTerm


class ParticleShifting(SetTerm):
    """Shift of each fluid particle, applied by the integrator after the step (field ``shift``):

        dr_i = -C (2h)^2 sum_j [1 + R (W_ij / W(dx))^n] grad_i W_ij V_j,   R = 0.2, n = 4,

    with C = CFL Ma = cfl U / c0 (Sun, Colagrossi, Marrone & Zhang 2017, CMAME 315, the delta+-SPH
    shifting law; the R-term is the anti-clumping correction of Monaghan 2000). Wall particles take
    part as neighbours (they push fluid off the wall) but do not move.

    Free surface (Marrone et al. 2010, CMAME 199): lambda_i, the smallest eigenvalue of the moment
    matrix B_i = sum_j (x_j - x_i) (x) grad_i W_ij V_j, is about 1 inside the fluid and drops towards
    the surface. Where lambda_i < lambda_surface the shift keeps only its component tangent to the
    surface, (I - n n) dr_i with n_i = -sum_j grad_i W_ij V_j / |.| (Sun et al. 2017), and so does
    every fluid particle with a clear surface particle (lambda_j < lambda_region) in its support (the
    surface region; inside a disordered flow lambda dips towards 0.75 (measured: at least 0.8 in the Taylor-Green
    vortex at t = 0.1-0.5), while the surface layer of a dam break has 0.25-0.58); where
    lambda_i < lambda_free (isolated or splashing particles) there is no shift at all. The
    convective (ALE) corrections of the shifted fields are neglected, as in Sun et al. 2017.
    max_shift caps |dr_i| at that fraction of dx.

    Walls (the sources of its relation that are not destinations): a fluid particle with a wall
    neighbour is not shifted, and the shift of the particles beyond is scaled by 1 - a_i,
    a_i = sum_j w_j W_ij V_j / sum_j W_ij V_j the kernel-weighted share of such wall-near particles
    among i's fluid neighbours, so it fades in smoothly. Next to Adami
    walls the pressure equilibrium of the first layers is not the arrangement the shifting law calls
    uniform (measured in the settled tank: the concentration sum_j V_j W_ij of the first layer is
    0.06 % below the interior's with V_w = m_w / rho_w, 0.2 % above with V_w = dx^d), so the shift
    pushes those particles off (or into) the wall every step, the pressure pushes them back, and
    they keep a velocity -dr/dt into the wall that the continuity equation sees and the particles
    do not follow (measured: in the hydrostatic tank, dx = H / 20, corner particles held at
    v = 0.085 sqrt(gH) into the bottom by shifts of 2.6e-3 dx per step, until one leaked at t = 3.6 s;
    geometric wall volumes dx^d, or only dropping the wall-normal component, failed the same way).
    """

    name = "particle_shifting"
    reads = ("rho", "m")
    writes = ("shift",)

    def __init__(self, h: float, dx: float, coefficient: float, r: float = 0.2, n: int = 4,
                 lambda_surface: float = 0.75, lambda_free: float = 0.4, max_shift: float = 0.1,
                 lambda_region: float = 0.6):
        self.h, self.dx, self.coefficient, self.r, self.n = h, dx, coefficient, r, n
        self.max_shift = max_shift * dx
        self.lambda_surface, self.lambda_free, self.lambda_region = lambda_surface, lambda_free, lambda_region

    def _has_walls(self, state: State) -> bool:
        """Whether the relation has sources that are not destinations among the state's bodies (matched
        once per set of bodies, not every step)."""
        if getattr(self, "_walls_of", None) is not state.bodies:
            dest, src = self.relation.ends(state.bodies)
            self._walls_of, self._walls = state.bodies, bool((src & ~dest).any())
        return self._walls

    def __call__(self, state: State, pc: PairCache):
        p, g, d = pc.pairs, pc["gradW"], state.dim
        w_dx = pc.kernel.w(torch.tensor(self.dx, dtype=g.dtype, device=g.device), self.h)
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        vol_i, vol_j = (m_i / rho_i).unsqueeze(-1), (m_j / rho_j).unsqueeze(-1)
        weight = (1.0 + self.r * (pc["W"] / w_dx) ** self.n).unsqueeze(-1)
        # moment matrix entries: (x_j - x_i) (x) grad_i W_ij = -r_ij (x) grad_i W_ij, the same from j
        moment = (-p.rij.unsqueeze(-1) * g.unsqueeze(-2)).reshape(-1, d * d)
        # grad_j W_ji = -grad_i W_ij: the weighted sum and the kernel-gradient sum take opposite signs at j
        per_pair_i = torch.cat([weight * g, g, moment], dim=1) * vol_j
        per_pair_j = torch.cat([-weight * g, -g, moment], dim=1) * vol_i
        sums = scatter(state.n, p, per_pair_i, per_pair_j)
        push, grad_sum, b = sums[:, :d], sums[:, d:2 * d], sums[:, 2 * d:].view(-1, d, d)
        shift = -self.coefficient * (2.0 * self.h) ** 2 * push
        # a safety cap of max_shift per step (not part of the law; it only acts on violent impacts)
        size = shift.norm(dim=-1, keepdim=True)
        shift = shift * (self.max_shift / size.clamp_min(1e-30)).clamp_max(1.0)
        lam = torch.linalg.eigvalsh(0.5 * (b + b.transpose(-1, -2)))[:, 0]
        normal = -grad_sum / grad_sum.norm(dim=-1, keepdim=True).clamp_min(1e-30)
        tangential = shift - (shift * normal).sum(-1, keepdim=True) * normal
        # the surface region: surface particles and every fluid particle with one in its support, as in
        # Sun et al. 2017 (a full shift just below the surface pushes particles up into it: measured, the
        # dam break's mechanical energy rose 0.75 % in its first 0.15 s, 0.08 % with the region)
        surface = (lam < self.lambda_region).to(g.dtype)
        fluid_i, fluid_j = pc.gather_destinations(self.relation)
        fluid_pair = (fluid_i & fluid_j).to(g.dtype)
        near = scatter(state.n, p, (surface[p.j] * fluid_pair).unsqueeze(-1), (surface[p.i] * fluid_pair).unsqueeze(-1))
        region = (lam < self.lambda_surface) | (near.squeeze(-1) > 0)
        shift = torch.where(region.unsqueeze(-1), tangential, shift)
        keep = (lam >= self.lambda_free) & state.destinations(self.relation)
        if self._has_walls(state):  # no shift next to them, faded in beyond (see the docstring)
            wall_pair = 1.0 - fluid_pair.unsqueeze(-1)
            wall_near = (scatter(state.n, p, wall_pair, wall_pair).squeeze(-1) > 0).to(g.dtype)
            w = pc["W"].unsqueeze(-1) * fluid_pair.unsqueeze(-1)
            share = scatter(state.n, p, torch.cat([w * wall_near[p.j].unsqueeze(-1), w], 1) * vol_j,
                            torch.cat([w * wall_near[p.i].unsqueeze(-1), w], 1) * vol_i)
            fade = (1.0 - share[:, 0] / share[:, 1].clamp_min(1e-30)).clamp(0.0, 1.0) * (1.0 - wall_near)
            shift = shift * fade.unsqueeze(-1)
        return {"shift": torch.where(keep.unsqueeze(-1), shift, torch.zeros_like(shift))}
