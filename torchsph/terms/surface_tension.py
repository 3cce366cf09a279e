"""Surface tension between two fluids told apart by a colour field: the continuum surface force (CSF).

Brackbill, Kothe & Zemach (1992, JCP 100, "A continuum method for modeling surface tension") turn the
interface force into a volume force F = sigma kappa grad c / [c], with c a colour that jumps by [c]
across the interface, n = grad c the (unnormalised) normal, |n| the smeared surface delta and
kappa = -div(n / |n|) the curvature. Morris (2000, Int. J. Numer. Meth. Fluids 33, 333-353,
"Simulating surface tension with smoothed particle hydrodynamics") gives its SPH form, in three steps
that are three terms here, run in this order:

1. `ColourGradient` (set term): n_i = sum_j V_j (c_j - c_i) grad_i W_ij;
2. `InterfaceCurvature` (set term): kappa_i = -div(n^)_i over the neighbours with a reliable normal,
   normalised by how much of the kernel those neighbours fill (Morris's correction);
3. `SurfaceTensionForce` (rate term): dv_i = sigma kappa_i n_i / rho_i.

The equation numbers of Morris (2000) quoted below are those PySPH's `pysph/sph/surface_tension.py`
gives (colour gradient eq. 17, the reliable-normal correction of the curvature eqs. 22-24, the force
eq. 25); they could not be checked against the paper here.

Signs: with c = 1 inside a drop and 0 outside, n points into the drop, n^ = -e_r on a circle of
radius R, div n^ = -1/R (2-D) and kappa = +1/R, so the force sigma kappa n pushes the interface
inwards and the pressure inside exceeds the outside by sigma kappa (Laplace's law).

The colour is a passive particle label ("colour", (N,), 0 or 1) that the scene provides; the two
fluids have the same density and viscosity, so no other term needs to know about it. Fields
written: "colour_gradient" (N, d) in 1/m and "curvature" (N,) in 1/m. The CSF force is per particle,
not pair-antisymmetric: momentum is conserved only as well as the force integrates to zero over a
closed interface (to the discretisation error).
"""
from __future__ import annotations

import torch
from torch import Tensor

from ..bodies import FLUID_FLUID, FLUID_RELATION, Relation
from ..operators import PairCache, dot, scatter
from ..state import State
from .base import RateTerm, SetTerm, Term

# Morris (2000) keeps a normal only where |n_i| exceeds a small eps / h (far from the interface the
# colour gradient is a few stray neighbours' noise); eps = 0.01 is what PySPH's square_droplet example
# uses with Morris's method
NORMAL_THRESHOLD = 0.01


def _pair_mask(pc: PairCache) -> Tensor | None:
    """The relation's pairs: fluid-fluid only where walls are present (walls carry no colour)."""
    return pc.relation_mask


def unit_normal(grad_c: Tensor, h: float, eps: float = NORMAL_THRESHOLD) -> tuple[Tensor, Tensor]:
    """(n^, valid): n / |n| where |n| > eps / h (Morris 2000's reliable normals), 0 elsewhere; valid
    (N,) in the tensor's dtype (1 or 0). The division is guarded, so no NaN gradients flow."""
    size = grad_c.norm(dim=-1)
    valid = size > eps / h
    safe = torch.where(valid, size, torch.ones_like(size))
    n_hat = torch.where(valid.unsqueeze(-1), grad_c / safe.unsqueeze(-1), torch.zeros_like(grad_c))
    return n_hat, valid.to(grad_c.dtype)


class ColourGradient(SetTerm):
    """n_i = sum_j V_j (c_j - c_i) grad_i W_ij, V_j = m_j / rho_j: the colour gradient, exact for a
    constant colour (Morris 2000, eq. (17) as PySPH cites it, unchecked; the difference form of the
    review's eq. 3), the normal n = grad c of the CSF model (Brackbill et al. 1992). Zero on non-fluid
    particles; with walls, wall neighbours are left out.
    """

    name = "colour_gradient"
    reads = ("colour", "rho", "m")
    writes = ("colour_gradient",)

    def __init__(self, relation: Relation = FLUID_RELATION):
        self.relation = relation  # FLUID_FLUID with walls

    def __call__(self, state: State, pc: PairCache):
        (c_i, c_j), (rho_i, rho_j), (m_i, m_j) = pc.gather("colour"), pc.gather("rho"), pc.gather("m")
        # (c_j - c_i) grad_i W_ij seen from j is (c_i - c_j) grad_j W_ji: the same vector, other volume
        s = c_j - c_i
        mask = _pair_mask(pc)
        if mask is not None:
            s = s * mask
        g = s.unsqueeze(-1) * pc["gradW"]
        n = scatter(state.n, pc.pairs, (m_j / rho_j).unsqueeze(-1) * g, (m_i / rho_i).unsqueeze(-1) * g)
        fluid = state.destinations(self.relation).unsqueeze(-1)
        return {"colour_gradient": torch.where(fluid, n, torch.zeros_like(n))}


class InterfaceCurvature(SetTerm):
    """kappa_i = sum_j N_ij V_j (n^_i - n^_j) . grad_i W_ij / sum_j N_ij V_j W_ij: the curvature
    kappa = -div(n^) of the CSF model (Brackbill et al. 1992) with Morris's (2000) correction for
    neighbours without a reliable normal (eqs. (22)-(24) there as PySPH cites them, unchecked).

    N_ij = min(N_i, N_j) is 1 when both normals are reliable (|n| > eps / h, `unit_normal`) and 0
    otherwise. The numerator is the difference-form divergence -div(n^)_i over those neighbours only;
    the denominator, the kernel sum over the same neighbours and i itself (V_i W(0)), is ~1 with a
    full support and less where part of it lacks normals, which would otherwise bias kappa low at the
    edges of the interface band. kappa = 0 where n_i is not reliable.
    """

    name = "interface_curvature"
    reads = ("colour_gradient", "rho", "m")
    writes = ("curvature",)

    def __init__(self, h: float, eps: float = NORMAL_THRESHOLD, relation: Relation = FLUID_RELATION):
        self.h, self.eps, self.relation = h, eps, relation  # FLUID_FLUID with walls

    def __call__(self, state: State, pc: PairCache):
        p = pc.pairs
        n_hat, valid = unit_normal(state["colour_gradient"], self.h, self.eps)
        both = valid[p.i] * valid[p.j]
        mask = _pair_mask(pc)
        if mask is not None:
            both = both * mask
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        vol_i, vol_j = m_i / rho_i, m_j / rho_j
        # (n^_i - n^_j) . grad_i W_ij is the same seen from j ((n^_j - n^_i) . grad_j W_ji)
        div = both * dot(n_hat[p.i] - n_hat[p.j], pc["gradW"])
        w = both * pc["W"]
        sums = scatter(state.n, p, torch.stack([vol_j * div, vol_j * w], -1),
                       torch.stack([vol_i * div, vol_i * w], -1))
        w0 = pc.kernel.w(torch.zeros((), dtype=w.dtype, device=w.device), pc.h)
        shepard = sums[:, 1] + valid * state["m"] / state["rho"] * w0
        ok = valid > 0
        kappa = sums[:, 0] / torch.where(ok, shepard, torch.ones_like(shepard))
        return {"curvature": torch.where(ok, kappa, torch.zeros_like(kappa))}


class SurfaceTensionForce(RateTerm):
    """dv_i/dt = sigma kappa_i n_i / rho_i: the continuum surface force per unit mass, with |n_i| as
    the surface delta and a unit colour jump (Brackbill, Kothe & Zemach 1992, F = sigma kappa grad c / [c];
    Morris 2000, eq. (25) there as PySPH cites it, unchecked). sigma in N/m; fluid particles only."""

    name = "surface_tension_force"
    reads = ("colour_gradient", "curvature", "rho")
    writes = ("dv",)
    uses_pairs = False

    def __init__(self, sigma):
        self.sigma = sigma

    def __call__(self, state: State, pc: PairCache | None):
        fluid = state.destinations(self.relation).to(state["rho"].dtype)
        coef = self.sigma * state["curvature"] * fluid / state["rho"]
        return {"dv": coef.unsqueeze(-1) * state["colour_gradient"]}


def surface_tension_terms(sigma, h: float, walls: bool = False) -> list[Term]:
    """The terms of the effect "surface_tension", in order; refuses a coefficient sigma <= 0."""
    if not float(torch.as_tensor(sigma).detach()) > 0.0:  # a tensor sigma (for gradients) is checked too
        raise ValueError(f"effect 'surface_tension' needs a positive surface tension coefficient sigma "
                         f"(N/m), got sigma={sigma!r}; set it in the scene's physics (scene.sigma=... for the droplet "
                         f"scene, +scheme.sigma=... on the command line, physics={{'sigma': ...}} in Python), "
                         f"or leave the effect out")
    relation = FLUID_FLUID if walls else FLUID_RELATION  # walls carry no colour
    return [ColourGradient(relation), InterfaceCurvature(h, relation=relation), SurfaceTensionForce(sigma)]
