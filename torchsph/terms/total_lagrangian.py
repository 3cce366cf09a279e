"""Total-Lagrangian SPH for elastic solids (review section 2.2.3.2, eq. 46 and Table 2; Bonet & Kulasegaram
2000; Vignjevic, Reveles & Campbell 2006; Ganzenmueller 2015, CMAME 286, 87-106).

A total-Lagrangian body (bodies.Body.formulation = "tl") takes its neighbours, kernel gradients and
volumes from the reference configuration X: the pairs are found once from the initial positions and
never rebuilt (the solver's second pair source, bodies.Relation.reference), and the corrected
reference gradient L0_i grad0 W_ij is computed once. Every step the deformation gradient F follows
from the current positions, the first Piola-Kirchhoff stress P from F by the body's stored energy
(materials.ElasticSolid.hyperelastic) and the momentum equation takes the divergence of P in the
reference frame. The neighbours never change, so a stretched body cannot clump: there is no tensile
instability, and no artificial stress is needed. What remains is the rank deficiency of collocation
(zero-energy modes), which HourglassControl removes.

In 2-D the body is in plane strain (F_zz = 1); in 1-D in uniaxial strain. The fields F and P are the
in-plane d x d blocks.
"""
from __future__ import annotations

import torch
from torch import Tensor

from ..bodies import Relation
from ..corrections import make_operator
from ..fields import Field, register
from ..operators import PairCache, PairRate, dot, scatter, small_adjugate
from ..state import State
from .base import RateTerm, SetTerm

# a total-Lagrangian solid with its reference neighbours in its own piece (the body and those it bonds with)
TL_RELATION = Relation(dest=("solid",), src=("solid",), formulation="tl", reference=True, pieces="within")
# the total-Lagrangian bodies that yield (hypoelastic-plastic), and those of each plastic return
TL_PLASTIC = Relation(dest=("solid",), src=(), material="plastic", formulation="tl")
TL_LINEAR_HARDENING = Relation(dest=("solid",), src=(), material="linear_hardening", formulation="tl")
TL_JOHNSON_COOK = Relation(dest=("solid",), src=(), material="johnson_cook", formulation="tl")

register(Field("F", "tensor", "1", "deformation_gradient", role="auxiliary"))
register(Field("P", "tensor", "Pa", "first_piola_kirchhoff_stress", role="auxiliary"))


def _eye(state: State) -> Tensor:
    x = state["x"]
    return torch.eye(state.dim, dtype=x.dtype, device=x.device)


def reference_gradients(state: State, pc: PairCache) -> tuple[Tensor, Tensor, Tensor]:
    """(V0, g_i, g_j): the reference volumes V0 = m / rho0 (N,) and the corrected reference kernel
    gradients of each pair seen from each end (P, d), g_i = L0_i grad0 W_ij and g_j = -L0_j grad0 W_ij,
    L0_i = [sum_j V0_j (X_j - X_i) (x) grad0 W_ij]^-1 (Bonet & Lok 1999; review eq. 15). They depend on
    the reference configuration only, so the reference pair cache computes them once for the run; the
    reference configuration is data (V0 is taken detached: a gradient with respect to m does not see it)."""
    return _reference_operator(state, pc)[:3]


def _reference_operator(state: State, pc: PairCache) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """reference_gradients and (N,) bool: where the correction fell back (its matrix is singular: a particle
    that lost its bonds, terms.fracture)."""
    def build():
        volume = state["m"].detach() / torch.where(state.destinations(TL_RELATION), state.constant("rho0"), 1.0)
        op = make_operator("kgc", volume, pc)
        return (volume, *op.pair_gradW(), op.level < 2)
    return pc.fixed("tl_reference_gradients", build)


class DeformationGradient(SetTerm):
    """F_i = sum_j V0_j (x_j - x_i) (x) L0_i grad0 W_ij (review eq. 46's F; Vignjevic et al. 2006 eq. 12), the
    corrected reference gradient of the current positions: exact for any affine motion x = A X + b. The
    density follows as rho_i = rho0 / det F_i (mass conservation in the reference frame), in place of
    integrating the continuity equation. fracture: the sums run over the intact bonds (terms.fracture), and
    a particle whose bonds no longer span the space (its corrected gradient's matrix is singular) takes
    F = I: it carries no stress."""

    name = "deformation_gradient"
    reads = ("x", "m")
    writes = ("F", "rho")
    constants = ("rho0",)
    from_positions = ("rho",)
    relation = TL_RELATION

    def __init__(self, fracture: bool = False):
        self.fracture = fracture
        if fracture:  # after the bonds of this evaluation broke
            self.reads = self.reads + ("bond",)

    def __call__(self, state: State, pc: PairCache):
        _, _, _, singular = _reference_operator(state, pc)
        F = reference_gradient(state, pc, "x")
        tl = state.destinations(self.relation)
        if self.fracture:
            tl = tl & ~singular
        F = torch.where(tl[:, None, None], F, _eye(state))
        _, J = small_adjugate(F)
        rho = state.constant("rho0") / torch.where(tl, J, 1.0)
        return {"F": F, "rho": torch.where(tl, rho, state["rho"])}


def reference_gradient(state: State, pc: PairCache, field: str) -> Tensor:
    """(N, d, d) sum_j V0_j (f_j - f_i) (x) L0_i grad0 W_ij: the corrected reference gradient of a vector
    field (of the positions: F; of the velocities: dF/dt)."""
    volume, g_i, g_j = reference_gradients(state, pc)
    p = pc.pairs
    df = -pc.difference(field)  # f_j - f_i
    outer = lambda a, b: a.unsqueeze(-1) * b.unsqueeze(-2)
    return scatter(state.n, p, volume[p.j, None, None] * outer(df, g_i), -volume[p.i, None, None] * outer(df, g_j))


class ReferenceVelocityGradient(SetTerm):
    """grad v = dF/dt F^-1, dF/dt = sum_j V0_j (v_j - v_i) (x) L0_i grad0 W_ij (the time derivative of
    DeformationGradient's sum): the spatial velocity gradient of a total-Lagrangian body from its
    reference neighbours, which the Jaumann rate and the plastic returns of a yielding body read
    (terms.solids.HookeStressRate, terms.plasticity); on the other bodies it is left as it is."""

    name = "reference_velocity_gradient"
    reads = ("v", "F", "m")
    writes = ("grad_v",)
    relation = TL_RELATION

    def __call__(self, state: State, pc: PairCache):
        rate = reference_gradient(state, pc, "v")
        F = state["F"]
        adj, J = small_adjugate(F)
        grad = rate @ (adj / J[:, None, None])
        tl = state.destinations(self.relation)
        return {"grad_v": torch.where(tl[:, None, None], grad, state["grad_v"] if "grad_v" in state else 0.0)}


def _inverse_transpose(F: Tensor) -> tuple[Tensor, Tensor]:
    """(F^-T, J): the inverse transpose and determinant of F (N, d, d); J must be positive."""
    adj, J = small_adjugate(F)
    return adj.transpose(-1, -2) / J[:, None, None], J


def neo_hookean(F: Tensor, mu: Tensor, lam: Tensor) -> tuple[Tensor, Tensor]:
    """Compressible Neo-Hookean (Bonet & Wood 2008, Nonlinear Continuum Mechanics, eqs. 6.27-6.28):
    Psi = mu/2 (tr C - 3) - mu ln J + lam/2 (ln J)^2, P = mu (F - F^-T) + lam ln J F^-T. Returns P and
    the out-of-plane Cauchy stress sigma_zz = lam ln J / J (F_zz = 1)."""
    inv_t, J = _inverse_transpose(F)
    log_j = torch.log(J)
    P = mu[:, None, None] * (F - inv_t) + (lam * log_j)[:, None, None] * inv_t
    return P, lam * log_j / J


def saint_venant_kirchhoff(F: Tensor, mu: Tensor, lam: Tensor) -> tuple[Tensor, Tensor]:
    """St Venant-Kirchhoff (Bonet & Wood 2008 eq. 6.9): S = lam tr(E) I + 2 mu E with the Green strain E =
    (F^T F - I) / 2, P = F S. Returns P and sigma_zz = lam tr(E) / J (plane strain: E_zz = 0)."""
    eye = torch.eye(F.shape[-1], dtype=F.dtype, device=F.device)
    E = 0.5 * (F.transpose(-1, -2) @ F - eye)
    trace = E.diagonal(dim1=-2, dim2=-1).sum(-1)
    S = (lam * trace)[:, None, None] * eye + 2.0 * mu[:, None, None] * E
    _, J = small_adjugate(F)
    return F @ S, lam * trace / J


def neo_hookean_energy(F: Tensor, mu: Tensor, lam: Tensor) -> Tensor:
    """Psi = mu/2 (tr C - 3) - mu ln J + lam/2 (ln J)^2 per unit reference volume (Bonet & Wood 2008 eq.
    6.27), with the out-of-plane stretch 1 (tr C - 3 = tr C_d - d)."""
    _, J = small_adjugate(F)
    trace = (F * F).sum((-1, -2))
    return 0.5 * mu * (trace - F.shape[-1]) - mu * torch.log(J) + 0.5 * lam * torch.log(J).square()


def saint_venant_kirchhoff_energy(F: Tensor, mu: Tensor, lam: Tensor) -> Tensor:
    """Psi = lam/2 (tr E)^2 + mu E : E (Bonet & Wood 2008 eq. 6.8)."""
    E = 0.5 * (F.transpose(-1, -2) @ F - torch.eye(F.shape[-1], dtype=F.dtype, device=F.device))
    return 0.5 * lam * E.diagonal(dim1=-2, dim2=-1).sum(-1).square() + mu * E.square().sum((-1, -2))


# stored energy name -> (its first Piola-Kirchhoff stress, its energy density)
MODELS = {"neo_hookean": (neo_hookean, neo_hookean_energy),
          "saint_venant_kirchhoff": (saint_venant_kirchhoff, saint_venant_kirchhoff_energy)}


def _model_masks(state: State):
    """(model name, its functions, the (N,) mask of its particles) for each stored energy the state's
    total-Lagrangian bodies have."""
    for model, functions in MODELS.items():
        chosen = torch.tensor([b.formulation == "tl" and getattr(b.material, "hyperelastic", None) == model
                               and not getattr(b.material, "plastic", 0.0) for b in state.bodies])
        if bool(chosen.any()):
            yield model, functions, state.of_bodies(chosen)


def stored_energy(state: State) -> Tensor:
    """The elastic energy of the total-Lagrangian bodies, sum_i V0_i Psi(F_i), V0 = m / rho0."""
    F = state["F"]
    mu, lam = state.constant("shear_modulus"), state.constant("lame_lambda")
    total = F.new_zeros(())
    for _, (_, energy), mask in _model_masks(state):
        psi = energy(torch.where(mask[:, None, None], F, _eye(state)), mu, lam)
        volume = state["m"] / torch.where(mask, state.constant("rho0"), 1.0)
        total = total + torch.where(mask, volume * psi, 0.0).sum()
    return total


class HyperelasticStress(SetTerm):
    """The first Piola-Kirchhoff stress P = dPsi/dF of each total-Lagrangian body's stored energy
    (materials.ElasticSolid.hyperelastic: neo_hookean or saint_venant_kirchhoff), with its material's
    Lame constants, and the pressure of its Cauchy stress sigma = P F^T / J, p = -tr(sigma) / 3 (the
    out-of-plane entries included), for output."""

    name = "hyperelastic_stress"
    reads = ("F",)
    writes = ("P", "p")
    constants = ("shear_modulus", "lame_lambda")
    uses_pairs = False
    relation = TL_RELATION

    def __init__(self, plastic: bool = False):
        self.plastic = plastic
        if plastic:  # a yielding body's stress is its deviator S and the pressure of its density
            self.reads = self.reads + ("S", "rho")
            self.constants = self.constants + ("rho0", "bulk_modulus")

    def __call__(self, state: State, pc: PairCache | None):
        F, d = state["F"], state.dim
        tl = state.destinations(self.relation)
        mu, lam = state.constant("shear_modulus"), state.constant("lame_lambda")
        P, sigma_zz = torch.zeros_like(F), torch.zeros_like(mu)
        for _, (stress, _), mask in _model_masks(state):
            P_m, zz_m = stress(torch.where(mask[:, None, None], F, _eye(state)), mu, lam)
            P, sigma_zz = torch.where(mask[:, None, None], P_m, P), torch.where(mask, zz_m, sigma_zz)
        if self.plastic:
            P, sigma_zz = self._hypoelastic(state, P, sigma_zz)
        _, J = small_adjugate(F)
        in_plane = (P * F).sum((-1, -2)) / J  # tr(P F^T) / J
        p = -(in_plane + (3 - d) * sigma_zz) / 3.0
        return {"P": torch.where(tl[:, None, None], P, 0.0), "p": torch.where(tl, p, state["p"])}

    @staticmethod
    def _hypoelastic(state: State, P: Tensor, sigma_zz: Tensor) -> tuple[Tensor, Tensor]:
        """On the yielding bodies (TL_PLASTIC): the Cauchy stress sigma = S - p I of the deviator the Jaumann
        rate and the plastic return carry (terms.solids, terms.plasticity) and of the linear equation of
        state p = K (rho / rho0 - 1), rho = rho0 / J (review eq. 33, as the updated-Lagrangian solid), pulled
        back to P = J sigma F^-T (the Piola transformation); out of plane sigma_zz = -tr S / (3 - d) - p (S is
        traceless in 3-D)."""
        plastic = state.destinations(TL_PLASTIC)
        F, S = state["F"], state["S"]
        inv_t, J = _inverse_transpose(torch.where(plastic[:, None, None], F, _eye(state)))
        K, rho0 = state.constant("bulk_modulus"), state.constant("rho0")
        p = K * (state["rho"] / torch.where(plastic, rho0, 1.0) - 1.0)
        sigma = S - p[:, None, None] * _eye(state)
        P_plastic = J[:, None, None] * sigma @ inv_t
        zz = -S.diagonal(dim1=-2, dim2=-1).sum(-1) / max(3 - state.dim, 1) - p  # each out-of-plane entry
        return torch.where(plastic[:, None, None], P_plastic, P), torch.where(plastic, zz, sigma_zz)


class PiolaForce(RateTerm):
    """m_i dv_i/dt = sum_j V0_i V0_j (P_i L0_i + P_j L0_j) grad0 W_ij (review eq. 46; Bonet & Kulasegaram 2000;
    Ganzenmueller 2015 eq. 9): the divergence of P in the reference frame. It is the exact derivative of
    the discrete stored energy sum_i V0_i Psi(F_i) with F_i of DeformationGradient, so the elastic energy
    is conserved in the time-continuous limit, and the pair vector acts on i and j with opposite signs
    (momentum to round-off)."""

    name = "piola_force"
    reads = ("P", "m")
    writes = ("dv",)
    relation = TL_RELATION

    def __call__(self, state: State, pc: PairCache):
        volume, g_i, g_j = reference_gradients(state, pc)
        P_i, P_j = pc.gather("P")
        # P_i L0_i grad0 W_ij + P_j L0_j grad0 W_ij = P_i g_i - P_j g_j
        force = (P_i @ g_i.unsqueeze(-1) - P_j @ g_j.unsqueeze(-1)).squeeze(-1)
        p = pc.pairs
        m_i, m_j = pc.gather("m")
        pair = (volume[p.i] * volume[p.j]).unsqueeze(-1) * force
        return {"dv": PairRate(pair / m_i.unsqueeze(-1), -pair / m_j.unsqueeze(-1))}


class HourglassControl(RateTerm):
    """Ganzenmueller's (2015, CMAME 286, section 3) hourglass control: each end predicts the pair's current
    separation from its own deformation gradient, F_i (X_i - X_j), and the error of that prediction
    along the pair, delta_ij = (F_i X_ij - x_ij + F_j X_ij - x_ij) . x_ij / |x_ij|, is pulled back by
    the central force f_i = -f_j = (alpha / 2) V0_i V0_j W0_ij E_ij delta_ij / |X_ij|^2 x_ij / |x_ij|
    (X_ij = X_i - X_j, x_ij = x_i - x_j, E_ij the mean Young's modulus of both ends). An affine
    motion has no error, so the force acts only on the zero-energy modes that F cannot see; it
    conserves linear and angular momentum."""

    name = "hourglass_control"
    reads = ("F", "m")
    writes = ("dv",)
    constants = ("youngs_modulus",)
    relation = TL_RELATION

    def __init__(self, alpha: float):
        if not alpha >= 0:
            raise ValueError(f"the hourglass control's coefficient hourglass_alpha must be at least 0, got {alpha!r}")
        self.alpha = float(alpha)

    def __call__(self, state: State, pc: PairCache):
        volume, _, _ = reference_gradients(state, pc)
        p = pc.pairs
        X, x = p.rij, pc.difference("x")  # reference and current x_i - x_j
        F_i, F_j = pc.gather("F")
        r = torch.sqrt(dot(x, x)).clamp_min(1e-30)
        unit = x / r.unsqueeze(-1)
        predicted = ((F_i + F_j) @ X.unsqueeze(-1)).squeeze(-1) - 2.0 * x
        delta = dot(predicted, unit)
        E = state.constant("youngs_modulus")
        scale = 0.5 * self.alpha * volume[p.i] * volume[p.j] * pc["W"] * 0.5 * (E[p.i] + E[p.j]) / dot(X, X)
        pair = (scale * delta).unsqueeze(-1) * unit
        m_i, m_j = pc.gather("m")
        return {"dv": PairRate(pair / m_i.unsqueeze(-1), -pair / m_j.unsqueeze(-1))}


class ReferenceViscosity(RateTerm):
    """Monaghan's artificial viscosity on the reference neighbours (Monaghan 1992, eq. 4.1, with the
    reference kernel gradient as in Ganzenmueller 2015 section 2): dv_i/dt = -sum_j m_j Pi_ij grad0 W_ij,
    Pi_ij = -alpha c h mu_ij / rho0 for approaching pairs, mu_ij = v_ij . x_ij / (|x_ij|^2 + 0.01 h^2),
    c the longitudinal wave speed of the pair's materials; it damps the shocks and the noise of impacts
    and conserves momentum."""

    name = "reference_viscosity"
    reads = ("v", "m")
    writes = ("dv",)
    constants = ("rho0", "wave_speed")
    relation = TL_RELATION

    def __init__(self, alpha: float, h: float):
        self.alpha, self.h = float(alpha), float(h)

    def __call__(self, state: State, pc: PairCache):
        p = pc.pairs
        x, v = pc.difference("x"), pc.difference("v")
        vx = dot(v, x)
        mu = self.h * torch.clamp(vx, max=0.0) / (dot(x, x) + 0.01 * self.h ** 2)
        c, rho0 = state.constant("wave_speed"), state.constant("rho0")
        pi = -self.alpha * 0.5 * (c[p.i] + c[p.j]) * mu / (0.5 * (rho0[p.i] + rho0[p.j]))
        m_i, m_j = pc.gather("m")
        force = -pi.unsqueeze(-1) * pc["gradW"]
        return {"dv": PairRate(m_j.unsqueeze(-1) * force, -m_i.unsqueeze(-1) * force)}
