"""delta-SPH density diffusion with the renormalised density gradient."""
from __future__ import annotations

import torch

from ..operators import PairCache, PairRate, dot, outer, scatter_all, small_adjugate
from ..state import Kind, State
from .base import RateTerm, SetTerm


class RenormalisedDensityGradient(SetTerm):
    """<grad rho>_i^L = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j with
    L_i = [sum_j grad_i W_ij (x) (x_j - x_i) V_j]^-1 (Randles & Libersky 1996; review eq. 15;
    Antuono et al. 2010 eq. 5). Sums run over fluid and wall neighbours: wall densities come from the
    wall model's extrapolation, so a hydrostatic field stays linear across the wall and its gradient
    is exact there. Where L_i^-1 is near-singular (few neighbours at a free surface) the plain
    difference gradient is used instead; `fallbacks` counts those particles.
    """

    name = "renormalised_density_gradient"
    reads = ("rho", "m")
    writes = ("grad_rho",)

    def __init__(self, det_min: float = 1e-2):
        self.det_min = det_min

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        g = pc["gradW"]
        vol_i, vol_j = m_i / rho_i, m_j / rho_j
        # grad_j W_ji (x) (x_i - x_j) = grad_i W_ij (x) (x_j - x_i): both ends get -g (x) r_ij
        gm = -outer(g, pc.pairs.rij)
        dg = (rho_j - rho_i).unsqueeze(-1) * g
        moment, raw = scatter_all(state.n, pc.pairs, [(vol_j[:, None, None] * gm, vol_i[:, None, None] * gm),
                                                      (vol_j.unsqueeze(-1) * dg, vol_i.unsqueeze(-1) * dg)])
        adj, det = small_adjugate(moment)
        ok = (det.abs() > self.det_min) & state.is_kind(Kind.FLUID)
        inverse = adj / torch.where(ok, det, torch.ones_like(det))[:, None, None]
        grad = (inverse @ raw.unsqueeze(-1)).squeeze(-1)
        self.fallbacks = (~ok & state.is_kind(Kind.FLUID)).sum()
        fluid = state.is_kind(Kind.FLUID).unsqueeze(-1)
        return {"grad_rho": torch.where(fluid, torch.where(ok.unsqueeze(-1), grad, raw), torch.zeros_like(raw))}


class DensityDiffusion(RateTerm):
    """drho_i/dt += delta h c0 sum_j psi_ij . grad_i W_ij V_j,
    psi_ij = 2 (rho_j - rho_i) (x_j - x_i) / |x_ij|^2 - (<grad rho>_i^L + <grad rho>_j^L)
    (review eq. 15; Antuono et al. 2010 eq. 4; Marrone et al. 2011). psi_ji = psi_ij and
    grad_j W_ji = -grad_i W_ij, so j receives the opposite sign with its own volume V_i.
    For a linear density field with exact gradients psi_ij . grad W_ij = 0 pair by pair, so wall
    neighbours (extrapolated densities) take part with the fluid partner's gradient: the term then
    vanishes for hydrostatics next to walls as well. Walls' own density rates are ignored.
    """

    name = "density_diffusion"
    reads = ("rho", "m", "grad_rho")
    writes = ("drho",)

    def __init__(self, delta: float, c0: float, h: float):
        self.coef = delta * h * c0

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (m_i, m_j), (gr_i, gr_j) = pc.gather("rho"), pc.gather("m"), pc.gather("grad_rho")
        f_i, f_j = (f.unsqueeze(-1) for f in pc.gather_kind(Kind.FLUID))
        grad_sum = torch.where(f_i, gr_i, gr_j) + torch.where(f_j, gr_j, gr_i)
        psi = (-2.0 * (rho_j - rho_i) / pc.pairs.r.square()).unsqueeze(-1) * pc.pairs.rij - grad_sum
        s = self.coef * dot(psi, pc["gradW"])
        return {"drho": PairRate(s * m_j / rho_j, -s * m_i / rho_i)}
