"""Updated-Lagrangian SPH for elastic solids (review section 2.2.3.1; Gray, Monaghan & Swift 2001,
CMAME 190, 6641-6662; Libersky & Petschek 1991).

A solid body carries its density, velocity and deviatoric stress S; its pressure follows the linear
equation of state (or Mie-Grueneisen's, with the energy equation), S the Jaumann rate of Hooke's law from
the velocity gradient, and the momentum equation takes the Cauchy stress sigma = -p I + S. Material constants come from each particle's body
(materials.ElasticSolid), so several solids of different materials share one step.

In 2-D the solid is in plane strain: S holds the in-plane d x d block of the 3-D deviator, whose
out-of-plane entry is S_zz = -(S_xx + S_yy) (the deviatoric strain rate uses tr/3, as in 3-D).
"""
from __future__ import annotations

import torch
from torch import Tensor

from ..bodies import Relation
from ..corrections import make_operator
from ..eos import mie_gruneisen
from ..operators import PairCache, PairRate, scatter
from ..state import State
from .base import RateTerm, SetTerm

# an updated-Lagrangian solid with its updated-Lagrangian solid neighbours (all such bodies: the same
# equations hold across them, as in Gray et al. 2001's colliding rings)
SOLID_RELATION = Relation(dest=("solid",), src=("solid",), formulation="ul")
SOLID_OPERATORS = ("sph", "kgc")  # the velocity gradient's and stress force's kernel gradient


def deviator_square(S: Tensor) -> Tensor:
    """S : S of the 3-D deviator whose in-plane block is S (N, d, d): in 1-D and 2-D its out-of-plane
    diagonal sums to -tr S (plane strain; in 1-D uniaxial strain the two lateral entries are equal)."""
    d = S.shape[-1]
    contracted = S.square().sum((-1, -2))
    return contracted + S.diagonal(dim1=-2, dim2=-1).sum(-1).square() / (3 - d) if d < 3 else contracted


def _eye(state: State) -> Tensor:
    x = state["x"]
    return torch.eye(state.dim, dtype=x.dtype, device=x.device)


class SolidPressure(SetTerm):
    """p_i = c0^2 (rho_i - rho0) = K (rho_i / rho0 - 1) with c0^2 = K / rho0 (review eq. 33), K the bulk
    modulus of the particle's material; for a material with a Hugoniot slope the Mie-Grueneisen pressure
    (eos.mie_gruneisen, review eqs. 34-36; mie_gruneisen=True reads the internal energy e). damage: a
    failed particle (damage 1, terms.plasticity) holds no tension, p >= 0."""

    name = "solid_pressure"
    reads = ("rho",)
    writes = ("p",)
    constants = ("rho0", "bulk_modulus")
    uses_pairs = False
    relation = SOLID_RELATION

    def __init__(self, damage: bool = False, mie_gruneisen: bool = False, relation: Relation = SOLID_RELATION):
        self.damage, self.mie_gruneisen, self.relation = damage, mie_gruneisen, relation
        self.reads = ("rho",) + (("damage",) if damage else ()) + (("e",) if mie_gruneisen else ())
        if mie_gruneisen:
            self.constants = self.constants + ("mie_gruneisen", "c0", "gruneisen", "hugoniot_slope", "volume_correction")

    def __call__(self, state: State, pc: PairCache | None):
        solid = state.destinations(self.relation)
        rho0, K = state.constant("rho0"), state.constant("bulk_modulus")
        p = K * (state["rho"] / torch.where(solid, rho0, 1.0) - 1.0)
        if self.mie_gruneisen:
            hot = state.constant("mie_gruneisen") > 0
            mg = mie_gruneisen(state["rho"], state["e"], torch.where(solid, rho0, 1.0), state.constant("c0"),
                               state.constant("gruneisen"), torch.where(hot, state.constant("hugoniot_slope"), 2.0),
                               state.constant("volume_correction"))
            p = torch.where(hot, mg, p)
        if self.damage:
            p = torch.where(state["damage"] >= 1.0, p.clamp_min(0.0), p)
        return {"p": torch.where(solid, p, state["p"])}


class VelocityGradient(SetTerm):
    """(grad v)_i^{ab} = dv^a/dx^b = sum_j V_j (v_j - v_i)^a d_b W_ij (review eq. 30, difference form, V_j =
    m_j / rho_j). operator="kgc" corrects the kernel gradient with L_i = [sum_j V_j (x_j - x_i) (x)
    grad_i W_ij]^-1 (Randles & Libersky 1996; Bonet & Lok 1999), so a linear velocity field has its exact
    gradient next to free surfaces and clamps, and writes L_i as `solid_L` for the stress force."""

    name = "solid_velocity_gradient"
    reads = ("v", "rho", "m")
    writes = ("grad_v",)
    relation = SOLID_RELATION

    def __init__(self, operator: str = "sph", relation: Relation = SOLID_RELATION):
        self.relation = relation
        if operator not in SOLID_OPERATORS:
            raise ValueError(f"the solid's velocity gradient takes operator {' or '.join(SOLID_OPERATORS)}, "
                             f"got {operator!r}")
        self.operator = operator
        if operator == "kgc":
            self.writes = ("grad_v", "solid_L")

    def __call__(self, state: State, pc: PairCache):
        op = make_operator(self.operator, None, pc)
        solid = state.destinations(self.relation)[:, None, None]
        out = {"grad_v": torch.where(solid, op.gradient("v"), state["grad_v"] if "grad_v" in state else 0.0)}
        if self.operator == "kgc":
            out["solid_L"] = torch.where(solid, op.L, _eye(state))
        return out


class HookeStressRate(RateTerm):
    """dS/dt = 2 G (eps_dot - tr(eps_dot) I / 3) + S Omega^T + Omega S (review eqs. 30-32; Gray et al. 2001
    eq. 2.5): the Jaumann rate of Hooke's law, with eps_dot = (grad v + grad v^T) / 2 and Omega =
    (grad v - grad v^T) / 2, G the shear modulus of the particle's material."""

    name = "hooke_stress_rate"
    reads = ("grad_v", "S")
    writes = ("dS",)
    constants = ("shear_modulus",)
    uses_pairs = False
    relation = SOLID_RELATION

    def __init__(self, relation: Relation = SOLID_RELATION):
        self.relation = relation

    def __call__(self, state: State, pc: PairCache | None):
        grad, S = state["grad_v"], state["S"]
        strain_rate = 0.5 * (grad + grad.transpose(-1, -2))
        spin = 0.5 * (grad - grad.transpose(-1, -2))
        trace = strain_rate.diagonal(dim1=-2, dim2=-1).sum(-1)
        deviator = strain_rate - (trace / 3.0)[:, None, None] * _eye(state)
        G = state.constant("shear_modulus")[:, None, None]
        rate = 2.0 * G * deviator + S @ spin.transpose(-1, -2) + spin @ S
        return {"dS": torch.where(state.destinations(self.relation)[:, None, None], rate, 0.0)}


class _PositivePart3(torch.autograd.Function):
    """Q max(Lambda, 0) Q^T by torch.linalg.eigh, with the spectral function's own derivative (Daleckii-
    Krein): dF = Q (K o Q^T dA Q) Q^T, K_ij = (f_i - f_j) / (l_i - l_j), or f'(l_i) where l_i = l_j. eigh's
    backward divides by l_i - l_j, which is infinite for the repeated principal stresses of an unstressed
    or axisymmetric solid, although f(A) is smooth there."""

    @staticmethod
    def forward(ctx, sigma):
        values, vectors = torch.linalg.eigh(sigma)
        ctx.save_for_backward(values, vectors)
        return (vectors * values.clamp_min(0.0).unsqueeze(-2)) @ vectors.transpose(-1, -2)

    @staticmethod
    def backward(ctx, grad):
        values, vectors = ctx.saved_tensors
        f = values.clamp_min(0.0)
        gap = values.unsqueeze(-1) - values.unsqueeze(-2)
        scale = values.abs().amax(-1, keepdim=True).unsqueeze(-1).clamp_min(torch.finfo(values.dtype).tiny)
        close = gap.abs() <= 1e3 * torch.finfo(values.dtype).eps * scale
        slope = 0.5 * ((values > 0).to(values.dtype).unsqueeze(-1) + (values > 0).to(values.dtype).unsqueeze(-2))
        K = torch.where(close, slope, (f.unsqueeze(-1) - f.unsqueeze(-2)) / torch.where(close, 1.0, gap))
        sym = 0.5 * (grad + grad.transpose(-1, -2))
        inner = vectors.transpose(-1, -2) @ sym @ vectors
        return vectors @ (K * inner) @ vectors.transpose(-1, -2)


def positive_part(sigma: Tensor) -> Tensor:
    """The part of symmetric tensors (N, d, d) with their positive principal values: Q max(Lambda, 0) Q^T.
    1-D and 2-D in closed form (differentiable, no eigenvectors); 3-D by torch.linalg.eigh (_PositivePart3)."""
    d = sigma.shape[-1]
    if d == 1:
        return sigma.clamp_min(0.0)
    if d == 3:
        return _PositivePart3.apply(sigma)
    a, b, c = sigma[:, 0, 0], sigma[:, 0, 1], sigma[:, 1, 1]
    r2 = (0.5 * (a - c)).square() + b.square()
    distinct = r2 > torch.finfo(sigma.dtype).tiny  # else isotropic: any projector will do
    radius = torch.sqrt(torch.where(distinct, r2, 1.0))
    mean = 0.5 * (a + c)
    high, low = mean + torch.where(distinct, radius, 0.0), mean - torch.where(distinct, radius, 0.0)
    # the projector on the larger principal direction, P = (sigma - low I) / (high - low)
    eye = torch.eye(2, dtype=sigma.dtype, device=sigma.device)
    P = torch.where(distinct[:, None, None], (sigma - low[:, None, None] * eye) / (2.0 * radius)[:, None, None],
                    0.5 * eye)
    return high.clamp_min(0.0)[:, None, None] * P + low.clamp_min(0.0)[:, None, None] * (eye - P)


class TensileArtificialStress(SetTerm):
    """R_i = -epsilon sigma_i^+ / rho_i^2, the positive (tensile) principal part of the Cauchy stress,
    rotated back to the frame of the particles (Gray, Monaghan & Swift 2001 eqs. 3.6-3.9; Monaghan 2000;
    review eqs. 43-45). The momentum equation adds f_ij^n (R_i + R_j) with f_ij = W(r_ij) / W(dx): a
    repulsion that grows as tensile neighbours cluster, which removes the tensile instability."""

    name = "tensile_artificial_stress"
    reads = ("p", "S", "rho")
    writes = ("artificial_stress",)
    uses_pairs = False
    relation = SOLID_RELATION

    def __init__(self, epsilon: float = 0.3):
        self.epsilon = float(epsilon)

    def __call__(self, state: State, pc: PairCache | None):
        sigma = state["S"] - state["p"][:, None, None] * _eye(state)
        R = -self.epsilon * positive_part(sigma) / state["rho"].square()[:, None, None]
        return {"artificial_stress": torch.where(state.destinations(self.relation)[:, None, None], R, 0.0)}


class StressForce(RateTerm):
    """dv_i/dt = sum_j m_j (sigma_i / rho_i^2 + sigma_j / rho_j^2 + f_ij^n (R_i + R_j)) . grad_i W_ij with
    sigma = -p I + S (review eq. 28; Gray et al. 2001 eqs. 2.3 and 3.5). The pair vector is the same seen
    from i and j with grad W antisymmetric, so momentum is conserved to round-off.

    corrected: each end's stress acts through its own corrected kernel gradient, sigma_i L_i grad W +
    sigma_j L_j grad W (L from VelocityGradient(operator="kgc"); the symmetric corrected form of Bonet &
    Lok 1999, still conservative): the stress divergence then sees the free surface's missing
    neighbours, which the plain form takes as a softer surface layer.
    artificial_stress: add the tensile artificial stress R (TensileArtificialStress) with exponent n and
    f_ij = W(r_ij) / W(dx).
    """

    name = "stress_force"
    reads = ("p", "S", "rho", "m")
    writes = ("dv",)
    relation = SOLID_RELATION

    def __init__(self, artificial_stress: bool = False, exponent: float = 4.0, dx: float | None = None,
                 corrected: bool = False):
        self.artificial_stress, self.exponent, self.dx, self.corrected = artificial_stress, float(exponent), dx, corrected
        self._w_dx: float | None = None
        if artificial_stress:
            if not dx or dx <= 0:
                raise ValueError("the artificial stress needs the particle spacing dx > 0 for W(dx)")
            self.reads = self.reads + ("artificial_stress",)
        if corrected:
            self.reads = self.reads + ("solid_L",)

    def __call__(self, state: State, pc: PairCache):
        (p_i, p_j), (S_i, S_j) = pc.gather("p"), pc.gather("S")
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        eye = _eye(state)
        A_i = (S_i - p_i[:, None, None] * eye) / rho_i.square()[:, None, None]
        A_j = (S_j - p_j[:, None, None] * eye) / rho_j.square()[:, None, None]
        if self.corrected:
            L_i, L_j = pc.gather("solid_L")
            A_i, A_j = A_i @ L_i, A_j @ L_j
        A = A_i + A_j
        if self.artificial_stress:
            R_i, R_j = pc.gather("artificial_stress")
            if self._w_dx is None:  # W(dx), once
                self._w_dx = float(pc.kernel.w(torch.tensor(float(self.dx), dtype=torch.float64), pc.h))
            f = (pc["W"] / self._w_dx) ** self.exponent
            A = A + f[:, None, None] * (R_i + R_j)
        force = (A @ pc["gradW"].unsqueeze(-1)).squeeze(-1)
        return {"dv": PairRate(m_j.unsqueeze(-1) * force, -m_i.unsqueeze(-1) * force)}


class DeviatoricWork(RateTerm):
    """de_i/dt += S_i : eps_dot_i / rho_i, the deviatoric stress's work (review eq. 29; Gray et al. 2001 eq.
    2.4); the pressure's work is ThermalEnergy's on the solid relation, and the artificial viscosity adds
    its own heating (ArtificialViscosity(heating=True)), so that shocks dissipate into e."""

    name = "deviatoric_work"
    reads = ("S", "grad_v", "rho")
    writes = ("de",)
    uses_pairs = False
    relation = SOLID_RELATION

    def __call__(self, state: State, pc: PairCache | None):
        grad = state["grad_v"]
        work = (state["S"] * 0.5 * (grad + grad.transpose(-1, -2))).sum((-1, -2)) / state["rho"]
        return {"de": torch.where(state.destinations(self.relation), work, 0.0)}


class XSPH(RateTerm):
    """The XSPH drift velocity dx_i/dt = v_i + epsilon sum_j m_j / rho_ij (v_j - v_i) W_ij, rho_ij = (rho_i +
    rho_j) / 2 (Monaghan 1989, JCP 82, eq. 2.6): particles move with a velocity smoothed over their
    neighbours, which keeps them ordered; the momentum equation still advances v itself. The pair
    value is antisymmetric, so the drift adds no net momentum."""

    name = "xsph"
    reads = ("v", "rho", "m")
    writes = ("v_xsph",)
    relation = SOLID_RELATION

    def __init__(self, epsilon: float = 0.5):
        self.epsilon = float(epsilon)

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        f = (self.epsilon * 2.0 * pc["W"] / (rho_i + rho_j)).unsqueeze(-1) * pc.difference("v")  # W (v_i - v_j)
        return {self.writes[0]: PairRate(-m_j.unsqueeze(-1) * f, m_i.unsqueeze(-1) * f)}


class ConservativeSmoothing(XSPH):
    """Conservative smoothing of the velocity (Wen, Hicks & Swegle 1994; Balsara 1995, JCP 121, sec. 5;
    review eq. 42): after each step v_i += alpha sum_j 2 m_j / (rho_i + rho_j) (v_j - v_i) W_ij, XSPH's sum
    applied to the velocity itself. Each velocity relaxes toward its neighbours' by the fraction alpha
    per step, which damps the short waves the tensile instability grows from (a lattice's zig-zag mode
    fastest) and leaves uniform and linear velocity fields alone; the pair value is antisymmetric, so
    momentum is kept exactly. It is the velocity correction `v_smoothing`, evaluated with the step's
    predicted state and added to the end-of-step velocity (integrators.KickDriftKick)."""

    name = "conservative_smoothing"
    writes = ("v_smoothing",)


class SwegleCriterion(SetTerm):
    """Where the tensile instability can grow (Swegle, Hicks & Attaway 1995, JCP 116; review eq. 8): a pair
    is unstable when the stress along it is tensile and the kernel's second derivative there is
    positive, sigma_n W''(r_ij) > 0 with sigma_n = n . sigma . n, n = r_ij / |r_ij|, the mean of both ends.
    Writes each solid particle's count of unstable pairs as `tensile_unstable` (ParaView shows where) and
    reports the particles with any as a column of diagnostics.csv; it changes nothing in the step."""

    name = "swegle_criterion"
    reads = ("p", "S")
    writes = ("tensile_unstable",)
    relation = SOLID_RELATION

    def __call__(self, state: State, pc: PairCache):
        (p_i, p_j), (S_i, S_j) = pc.gather("p"), pc.gather("S")
        n = pc.pairs.rij / pc.pairs.r.clamp_min(1e-30).unsqueeze(-1)
        along = lambda S, p: (n.unsqueeze(-2) @ S @ n.unsqueeze(-1)).reshape(-1) - p
        tension = 0.5 * (along(S_i, p_i) + along(S_j, p_j))
        step = 1e-4 * pc.h  # W'' by a central difference of dW/dr
        curvature = (pc.kernel.dw_dr(pc.pairs.r + step, pc.h) - pc.kernel.dw_dr(pc.pairs.r - step, pc.h)) / (2 * step)
        unstable = ((tension > 0) & (curvature > 0)).to(tension.dtype)
        count = scatter(state.n, pc.pairs, unstable, unstable)
        return {"tensile_unstable": torch.where(state.destinations(self.relation), count, 0.0)}

    def diagnostics(self, state: State) -> dict[str, float]:
        return {"swegle_unstable_particles": float((state["tensile_unstable"] > 0).sum())}
