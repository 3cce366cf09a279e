"""delta-SPH density diffusion with the renormalised density gradient."""
from __future__ import annotations

import torch

from ..corrections import coefficient_fields, from_fields
from ..operators import PairCache, PairRate, dot, scatter, small_adjugate
from ..state import State
from .base import RateTerm, SetTerm


def _symmetric_columns(d: int, device) -> torch.Tensor:
    """For each entry (a, b) of a d x d symmetric matrix, its column among the triu_indices entries."""
    col = torch.zeros(d, d, dtype=torch.long)
    a, b = torch.triu_indices(d, d)
    col[a, b] = torch.arange(a.numel())
    col[b, a] = torch.arange(a.numel())
    return col.reshape(-1).to(device)


class RenormalisedDensityGradient(SetTerm):
    """<grad rho>_i^L = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j with
    L_i = [sum_j grad_i W_ij (x) (x_j - x_i) V_j]^-1 (Randles & Libersky 1996; review eq. 15;
    Antuono et al. 2010 eq. 5). Sums run over fluid and wall neighbours: wall densities come from the
    wall model's extrapolation, so a hydrostatic field stays linear across the wall and its gradient
    is exact there. Where L_i^-1 is near-singular (few neighbours at a free surface) the plain
    difference gradient is used instead. operator: a corrected operator (corrections.OPERATORS) in place
    of L_i, from the coefficients the step's GradientCorrection wrote.
    """

    name = "renormalised_density_gradient"
    reads = ("rho", "m")
    writes = ("grad_rho",)

    def __init__(self, det_min: float = 1e-2, operator: str = "sph"):
        self.det_min, self.operator = det_min, operator
        if operator != "sph":
            self.reads = ("rho", "m", "operator_level") + coefficient_fields(operator)

    def __call__(self, state: State, pc: PairCache):
        fluid = state.destinations(self.relation).unsqueeze(-1)
        if self.operator != "sph":
            grad = from_fields(self.operator, state, pc).gradient("rho")
            return {"grad_rho": torch.where(fluid, grad, torch.zeros_like(grad))}
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        rij, d = pc.pairs.rij, state.dim
        # grad_i W_ij (x) (x_j - x_i) = -F r_ij (x) r_ij is symmetric and the same seen from j, as is
        # (rho_j - rho_i) grad_i W_ij: one row per pair of the d(d+1)/2 moment entries and the d
        # gradient entries, scattered to both ends with the other end's volume
        g = pc["gradW"]
        # upper-triangle entries row by row, (0,0), (0,1), ..., as torch.triu_indices orders them
        upper = [-g[:, k:k + 1] * rij[:, k:] for k in range(d)]
        q = torch.cat(upper + [(rho_j - rho_i).unsqueeze(-1) * g], dim=1)
        sums = scatter(state.n, pc.pairs, (m_j / rho_j).unsqueeze(-1) * q, (m_i / rho_i).unsqueeze(-1) * q)
        moment = sums[:, _symmetric_columns(d, rij.device)].view(-1, d, d)
        raw = sums[:, d * (d + 1) // 2:]
        adj, det = small_adjugate(moment)
        ok = (det.abs() > self.det_min) & state.destinations(self.relation)
        inverse = adj / torch.where(ok, det, torch.ones_like(det))[:, None, None]
        grad = (inverse @ raw.unsqueeze(-1)).squeeze(-1)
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
        f_i, f_j = pc.gather_destinations(self.relation)
        rij = pc.pairs.rij
        gi, gj = dot(gr_i, rij), dot(gr_j, rij)
        # with grad_i W_ij = F_ij r_ij: psi_ij . grad_i W_ij = F_ij [-2 (rho_j - rho_i) - (g_i + g_j) . r_ij]
        s = self.coef * pc["F"] * (-2.0 * (rho_j - rho_i) - torch.where(f_i, gi, gj) - torch.where(f_j, gj, gi))
        return {"drho": PairRate(s * m_j / rho_j, -s * m_i / rho_i)}
