"""Riemann (Godunov) SPH: continuity, momentum and energy from pairwise Riemann problems, the
MUSCL reconstruction of the pair states, and the one-sided Riemann wall.

Each pair (i, j) carries a one-dimensional Riemann problem along e_ij = (x_j - x_i)/|x_j - x_i|,
from i (left) to j (right). Its solution (p*, u*) replaces the pair mean of the pressure and the
velocity in the SPH equations (Vila 1999; review eqs. 16-20), so the numerical dissipation comes
from the Riemann solver instead of an artificial viscosity. The pair solver is a function
(rho_L, u_L, p_L, rho_R, u_R, p_R) -> (p*, u*) from `torchsph.riemann`: the limited acoustic
solver for liquids, the exact ideal-gas solver for gases (chosen by the scheme builder).
"""
from __future__ import annotations

from typing import Callable, Sequence

import torch
from torch import Tensor

from .. import riemann
from ..bodies import FLUID_FLUID, Relation
from ..operators import PairCache, PairRate, dot, scatter, small_adjugate, sum_to_i
from ..state import State
from .base import RateTerm, SetTerm
from .diffusion import _symmetric_columns

PairSolver = Callable[[Tensor, Tensor, Tensor, Tensor, Tensor, Tensor], tuple[Tensor, Tensor]]


class PrimitiveGradients(SetTerm):
    """Renormalised gradients of rho, p and v for the MUSCL reconstruction:
    <grad f>_i = L_i sum_j V_j (f_j - f_i) grad_i W_ij, L_i = [sum_j V_j grad_i W_ij (x) (x_j - x_i)]^-1
    (Randles & Libersky 1996; review eq. 15 uses the same renormalisation for delta-SPH), exact for
    linear fields. Sums run over fluid neighbours only (the one-sided Riemann wall gives walls no
    state of their own); where L_i^-1 is near-singular the gradients are zero, so the reconstruction
    falls back to first order there. grad_v is the Jacobian (N, d, d), [a, b] = d v_a / d x_b.
    """

    name = "primitive_gradients"
    relation = FLUID_FLUID  # fluid neighbours only: the walls' states are the Riemann wall's
    reads = ("rho", "p", "v", "m")
    writes = ("grad_rho", "grad_p", "grad_v")

    def __init__(self, det_min: float = 1e-2):
        self.det_min = det_min

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (p_i, p_j), (v_i, v_j), (m_i, m_j) = (pc.gather(k) for k in ("rho", "p", "v", "m"))
        rij, g, d, n = pc.pairs.rij, pc["gradW"], state.dim, state.n
        ff = pc.relation_mask.unsqueeze(-1) if pc.relation_mask is not None else torch.ones_like(g[:, :1])
        # renormalised gradient (Randles & Libersky 1996): the moment grad_i W_ij (x) (x_j - x_i)
        # (upper-triangle entries), then the raw difference sums
        upper = [-g[:, k:k + 1] * rij[:, k:] for k in range(d)]
        jac = ((v_j - v_i).unsqueeze(-1) * g.unsqueeze(1)).reshape(-1, d * d)
        q = ff * torch.cat(upper + [(rho_j - rho_i).unsqueeze(-1) * g, (p_j - p_i).unsqueeze(-1) * g, jac], 1)
        # the j end sees the same q (both factors change sign) with its neighbour's volume V_i
        sums = scatter(n, pc.pairs, (m_j / rho_j).unsqueeze(-1) * q, (m_i / rho_i).unsqueeze(-1) * q)
        k0 = d * (d + 1) // 2
        moment = sums[:, _symmetric_columns(d, g.device)].view(-1, d, d)
        adj, det = small_adjugate(moment)
        fluid = state.destinations(self.relation)
        ok = (det.abs() > self.det_min) & fluid
        inverse = adj / torch.where(ok, det, torch.ones_like(det))[:, None, None]
        inverse = inverse * ok.to(g.dtype)[:, None, None]  # zero gradients where L_i is unusable
        raw_rho, raw_p = sums[:, k0:k0 + d], sums[:, k0 + d:k0 + 2 * d]
        raw_v = sums[:, k0 + 2 * d:].view(-1, d, d)
        return {"grad_rho": (inverse @ raw_rho.unsqueeze(-1)).squeeze(-1),
                "grad_p": (inverse @ raw_p.unsqueeze(-1)).squeeze(-1),
                "grad_v": raw_v @ inverse}  # L symmetric: row a of J is L (sum dv_a grad W)


class NumberVolume(SetTerm):
    """Particle volumes from the particle number density, V_i = 1 / sum_j W_ij (self term included;
    Hu & Adams 2006, J. Comput. Phys. 213), for every particle. They follow the particle spacing
    whatever the density field does, where m_i / rho_i follows the continuity equation: in a gas
    the Riemann dissipation of the continuity equation moves volume between neighbours at a shock,
    and with V = m / rho the SPH sums then compress the shocked gas too little (p 7 % low behind the
    Sod shock at every resolution tried). Not for free surfaces, where the truncated sum is too small.
    """

    name = "number_volume"
    writes = ("vol",)

    def __call__(self, state: State, pc: PairCache):
        w = pc["W"]
        w0 = pc.kernel.w(torch.zeros((), dtype=w.dtype, device=w.device), pc.h)
        return {"vol": 1.0 / (scatter(state.n, pc.pairs, w, w) + w0)}


def _volumes(pc: PairCache, volume: str) -> tuple[Tensor, Tensor]:
    """(V_i, V_j): m / rho (the review's) or the number-density volumes of `NumberVolume`."""
    if volume == "number":
        return pc.gather("vol")
    (m_i, m_j), (rho_i, rho_j) = pc.gather("m"), pc.gather("rho")
    return m_i / rho_i, m_j / rho_j


VOLUMES = ("mass", "number")


class FirstOrder:
    """Pair states are the particle values (the first-order Godunov scheme)."""

    reads: tuple[str, ...] = ()

    def __call__(self, pc: PairCache, e: Tensor, rho, u, p):
        return (rho[0], u[0], p[0]), (rho[1], u[1], p[1])


class Muscl:
    """Left and right states at the pair midpoint by limited linear reconstruction from the
    particle gradients (Vila 1999): rho, p and the velocity along e_ij (`riemann.muscl`)."""

    reads = ("grad_rho", "grad_p", "grad_v")

    def __init__(self, limiter: str = "van_leer"):
        riemann.limit(torch.ones(1), torch.ones(1), limiter)  # refuse an unknown limiter at build time
        self.limiter = limiter

    def __call__(self, pc: PairCache, e: Tensor, rho, u, p):
        dx = -pc.pairs.rij  # x_j - x_i
        (gr_i, gr_j), (gp_i, gp_j), (gv_i, gv_j) = (pc.gather(k) for k in self.reads)
        # slope of u = v . e along the pair: e . (grad v) (x_j - x_i)
        su_i = dot((gv_i @ dx.unsqueeze(-1)).squeeze(-1), e)
        su_j = dot((gv_j @ dx.unsqueeze(-1)).squeeze(-1), e)
        rho_l, rho_r = riemann.muscl(rho[0], rho[1], dot(gr_i, dx), dot(gr_j, dx), self.limiter)
        u_l, u_r = riemann.muscl(u[0], u[1], su_i, su_j, self.limiter)
        p_l, p_r = riemann.muscl(p[0], p[1], dot(gp_i, dx), dot(gp_j, dx), self.limiter)
        return (rho_l, u_l, p_l), (rho_r, u_r, p_r)


class RiemannFlux(RateTerm):
    """Riemann SPH between fluid particles (review eqs. 16-20; Zhang, Hu & Adams 2017):

        drho_i/dt = 2 rho_i sum_j V_j (v_i - v*_ij) . grad_i W_ij
        dv_i/dt   = -(2/m_i) sum_j V_i V_j p*_ij grad_i W_ij
        de_i/dt   = (2/m_i) sum_j V_i V_j p*_ij (v_i - v*_ij) . grad_i W_ij   (gas only)

    with v*_ij = u* e_ij + (v_i + v_j)/2 - (u_L + u_R)/2 e_ij. grad_i W_ij = |dW/dr| e_ij, so only
    u* = v*_ij . e_ij enters. (p*, u*) is the same for i and j: momentum is exchanged with opposite
    signs (conserved to round-off), and the energy equation (the GSPH form of Inutsuka 2002, written
    with the momentum equation's pair weights) makes the pair's kinetic plus internal energy change
    sum to zero. Fluid-wall pairs are left to the wall term (`RiemannWall`).
    `volume`: V = m / rho ("mass", the review's) or V = 1 / sum_j W_ij ("number", `NumberVolume`).
    """

    name = "riemann_flux"

    relation = FLUID_FLUID  # fluid-wall pairs: RiemannWall

    def __init__(self, solve: PairSolver, reconstruction=None, energy: bool = False,
                 name: str = "riemann_flux", volume: str = "mass"):
        if volume not in VOLUMES:
            raise ValueError(f"riemann_volume must be one of {VOLUMES}, got {volume!r}")
        self.solve, self.reconstruct, self.energy, self.volume = solve, reconstruction or FirstOrder(), energy, volume
        self.name = name
        self.reads = ("rho", "v", "p", "m") + (("vol",) if volume == "number" else ()) + tuple(self.reconstruct.reads)
        self.writes = ("drho", "dv") + (("de",) if energy else ())

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (v_i, v_j), (p_i, p_j), (m_i, m_j) = (pc.gather(k) for k in ("rho", "v", "p", "m"))
        e = -pc.pairs.rij / pc.pairs.r.clamp_min(1e-30).unsqueeze(-1)  # from i to j
        u_i, u_j = dot(v_i, e), dot(v_j, e)
        left, right = self.reconstruct(pc, e, (rho_i, rho_j), (u_i, u_j), (p_i, p_j))
        # interface state of the pair's Riemann problem (review eq. 21, or the exact gas solver)
        p_star, u_star = self.solve(*left, *right)
        g = -pc["dWdr"]  # |grad W| (fluid-fluid pairs: the relation; fluid-wall pairs: see RiemannWall)
        vol_i, vol_j = _volumes(pc, self.volume)
        # continuity, review eqs. 16-20: 2 rho_i V_j (u_i - u*) |grad W| (j: grad_j W_ji = -grad_i W_ij)
        out = {"drho": PairRate(2.0 * rho_i * vol_j * (u_i - u_star) * g, 2.0 * rho_j * vol_i * (u_star - u_j) * g)}
        f = 2.0 * vol_i * vol_j * p_star * g  # 2 V_i V_j p* |grad W|, divided by m_i for i and m_j for j
        # momentum, review eqs. 16-20: -(2/m_i) V_i V_j p* grad_i W_ij, opposite for j
        out["dv"] = PairRate(-(f / m_i).unsqueeze(-1) * e, (f / m_j).unsqueeze(-1) * e)
        if self.energy:
            # energy, GSPH form (Inutsuka 2002) with the momentum's weights: (2/m_i) V_i V_j p* (u_i - u*) |grad W|
            out["de"] = PairRate(f / m_i * (u_i - u_star), f / m_j * (u_star - u_j))
        return out


class RiemannWall(RateTerm):
    """One-sided Riemann problem between a fluid particle f and a wall particle w (review eqs. 25-27;
    Zhang, Hu & Adams 2017), posed along the wall normal n_w (the scene's field `wall_normal`, unit,
    pointing into the fluid): the left state is the fluid's, (rho_f, u_L = -v_f . n_w, p_f), and the
    right state is its mirror image in the wall,

        rho_R = rho_f,   u_R = 2 u_w - u_L (u_w = -v_w . n_w),   p_R = p_f + rho_f (g - a_w) . (x_w - x_f),

    the last term the hydrostatic pressure change to the wall particle. The mirrored velocity is
    2 v_w - v_f, so the pair's mean velocity is v_w and its interface velocity v* = v_w - (u* - u_w) n_w.
    p* then acts along e = (x_w - x_f)/|x_w - x_f| with the wall particle's own volume V_w = m_w / rho_w,
    and the continuity and energy equations use (v_f - v*) . e, as in RiemannFlux; the wall receives
    nothing. This replaces the Adami wall pressure (`WallPressure`): the wall state is built per pair
    from each fluid particle, so walls hold no extrapolated p or rho.

    Why the normal and not e: fluid sliding along a flat wall has no velocity towards it, but along e
    to a wall particle ahead of it, it has; a problem posed along e then sees an impact 2 v_f . e, and
    the limiter's dissipation brakes the flow (measured: the dam break's front never reached the far
    wall at H/dx = 12 and 12 % of the energy was gone before the impact, against 2.5 % with delta-SPH).

    With `limiter` (the MUSCL scheme) the pressures are reconstructed to the pair midpoint like the
    fluid pairs' (`riemann.muscl`): the fluid side with its own pressure gradient, the mirror side
    with the hydrostatic one, so a fluid at rest sees p_L = p_R there and no pressure-driven
    dissipation, as between its fluid neighbours (with first-order walls under MUSCL pairs the
    bottom of a resting tank compresses: +21 % pressure). Velocities stay first order: the jump
    2 (u_L - u_w) is the impact the limiter acts on.
    """

    name = "riemann_wall"
    relation = Relation(dest=("fluid",), src=("wall",))  # fluid i <- wall j

    def __init__(self, solve: PairSolver, g: Sequence[float], wall_acceleration: Sequence[float] | None = None,
                 energy: bool = False, volume: str = "mass", limiter: str | None = None,
                 name: str = "riemann_wall"):
        self.solve, self.energy, self.volume, self.limiter = solve, energy, volume, limiter
        self.name = name
        a = wall_acceleration if wall_acceleration is not None else [0.0] * len(g)
        self.g_minus_a = tuple(float(gc) - float(ac) for gc, ac in zip(g, a))
        self.reads = ("rho", "v", "p", "m", "wall_normal") + (("vol",) if volume == "number" else ()) + \
            (("grad_p",) if limiter is not None else ())
        self.writes = ("drho", "dv") + (("de",) if energy else ())

    def __call__(self, state: State, pc: PairCache):
        fw = pc  # fluid i, wall j, r_ij = x_f - x_w
        rwf, r = -fw.pairs.rij, fw.pairs.r
        e = rwf / r.clamp_min(1e-30).unsqueeze(-1)
        (rho_f, rho_w), (v_f, v_w), (m_f, m_w) = fw.gather("rho"), fw.gather("v"), fw.gather("m")
        p_f = fw.gather("p")[0]
        # the wall particle's own volume m_w / rho_w (the number sums of the outer wall layers are cut off)
        vol_w, vol_f = m_w / rho_w, _volumes(fw, self.volume)[0]
        gvec = torch.tensor(self.g_minus_a, dtype=rwf.dtype, device=rwf.device)
        into_wall = -fw.gather("wall_normal")[1]  # -n_w, from the fluid into the wall
        u_l, u_w = dot(v_f, into_wall), dot(v_w, into_wall)
        # mirrored wall state, review eqs. 25-27: rho_R = rho_f, u_R = 2 u_w - u_L, p_R = p_f + rho_f (g - a_w) . r_wf
        p_r = p_f + rho_f * dot(rwf, gvec.expand_as(rwf))
        p_l = p_f
        if self.limiter is not None:  # to the midpoint: the fluid's gradient, the mirror's hydrostatic one
            p_l, p_r = riemann.muscl(p_f, p_r, dot(fw.gather("grad_p")[0], rwf), p_r - p_f, self.limiter)
        p_star, u_star = self.solve(rho_f, u_l, p_l, rho_f, 2.0 * u_w - u_l, p_r)
        # (v_f - v*) . e with v* = v_w + (u* - u_w) (-n_w)
        du = dot(v_f - v_w, e) - (u_star - u_w) * dot(into_wall, e)
        g = -fw["dWdr"]
        f = 2.0 * vol_f * vol_w * p_star * g / m_f  # (2/m_f) V_f V_w p* |grad W|
        # the fluid side of review eqs. 16-20 with the wall's interface state
        rates = {"drho": 2.0 * rho_f * vol_w * du * g, "dv": -f.unsqueeze(-1) * e}
        if self.energy:
            rates["de"] = f * du
        return {k: sum_to_i(state.n, fw.pairs, v) for k, v in rates.items()}
