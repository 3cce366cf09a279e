"""The transport-velocity formulation (Adami, Hu & Adams 2013, JCP 241, 292-307, "A transport-velocity
formulation for smoothed particle hydrodynamics"): particles are advected with a transport velocity
v~ = v + dv, where dv comes from a constant background pressure p_b. A uniform p_b exerts no force on
the fluid, but on a disordered particle set its SPH gradient does not vanish, and moving the particles
with it restores a uniform distribution (no clumping, no voids, no tensile instability) without any
background pressure in the momentum equation. The momentum equation gains the divergence of the
artificial stress A = rho v (x) (v~ - v); the density is the summation density of the particles, which
move with v~. Meant for confined flows: at a free surface p_b has nothing to balance it.

Equation numbers (as PySPH's pysph/sph/wc/transport_velocity.py and JAX-SPH cite them; the paper itself
was not read): A under eq. (4), the momentum equation eq. (8), the background-pressure term eq. (13),
the time integration eqs. (14)-(17) (integrators.KickDriftKick, which drifts the particles with
v^{n+1/2} + dt/2 dv_bg and hands the next evaluation ``v_transport``). Adami et al.'s Taylor-Green
setting: p_b = rho0 c0^2, c0 = 10 U. Here the pressure force is terms.momentum's symmetric form and the
viscosity Morris's, not eqs. (6)-(8); the default p_b is 5 rho0 c0^2 (schemes.Physics).

Why a vortex started on a lattice bursts: the flow deforms a lattice affinely, and on any lattice
sum_j (V_i^2 + V_j^2) grad W_ij = 0 by point symmetry, so the background pressure cannot act, however
stretched the lattice is, until it buckles near t = 0.15 L/U. Taylor-Green, Re = 100, kinetic energy
against the analytic decay over t <= 0.3 L/U, L/dx = 25 (tests/validation/test_taylor_green.py): from
the lattice 0.69 min with p_b = rho0 c0^2, 1.20 max with 5 rho0 c0^2; from the scene's relaxed start
(start="relaxed", scenes.relax) 0.955 .. 1.006 with p_b = rho0 c0^2 (fitted rate 1.08x; 1.02x at
L/dx = 50), 1.00 .. 1.036 with 5 rho0 c0^2 (0.94x; 0.97x at 50).
"""
from __future__ import annotations

import math

import torch

from ..operators import PairCache, PairRate, dot, scatter
from ..state import State
from .base import RateTerm, SetTerm


class TransportVelocity(RateTerm):
    """The background-pressure acceleration that only moves particles (Adami et al. 2013, eq. (13): the
    transport velocity v~(t + dt) = v(t) + dt (dv/dt - grad p_b / rho), in their inter-particle averaged
    discretisation; the same sum as the pressure term of eq. (8) with p~_ij = p_b):

        dv_bg_i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij,   V = m / rho.

    Zero on any lattice, however deformed (point symmetry): it acts only on disorder.
    Wall particles take part as neighbours (they keep fluid particles off the wall) but do not move.
    """

    name = "transport_velocity"
    reads = ("rho", "m")
    writes = ("dv_bg",)

    def __init__(self, background_pressure: float):
        if not background_pressure > 0:
            raise ValueError(f"the transport-velocity formulation needs a positive background pressure "
                             f"p_b, got {background_pressure}; Adami et al. (2013) use p_b = rho0 c0^2")
        self.background_pressure = background_pressure  # as given: a tensor p_b (or c0) keeps its gradient

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        vol2 = ((m_i / rho_i).square() + (m_j / rho_j).square()).unsqueeze(-1)
        f = self.background_pressure * vol2 * pc["gradW"]
        return {"dv_bg": PairRate(-f / m_i.unsqueeze(-1), f / m_j.unsqueeze(-1))}


class ArtificialStress(RateTerm):
    """The divergence of the artificial stress A = rho v (x) (v~ - v) (Adami et al. 2013, A defined under
    eq. (4): d~v/dt = -grad p / rho + nu lap v + div A / rho, with d~/dt along v~), discretised as the
    second term of their eq. (8), the same inter-particle averaged form as their pressure term:

        dv_i += (1 / m_i) sum_j (V_i^2 + V_j^2) (A_i + A_j) / 2 . grad_i W_ij,
        (A . g) = rho v ((v~ - v) . g),

    antisymmetric in i and j, so momentum is conserved. Walls have v~ = v, hence A = 0. In the
    Taylor-Green vortex at L/dx = 25 with p_b = rho0 c0^2 it changed the kinetic energy by under 1 %
    (off or sign flipped), and the lattice burst came with it or without it (measured before the
    scene's pressure sign was fixed).
    """

    name = "artificial_stress"
    reads = ("v", "v_transport", "rho", "m")
    writes = ("dv",)

    def __call__(self, state: State, pc: PairCache):
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        (v_i, v_j), (vt_i, vt_j) = pc.gather("v"), pc.gather("v_transport")
        g = pc["gradW"]
        vol2 = (m_i / rho_i).square() + (m_j / rho_j).square()
        a_dot_g = 0.5 * ((rho_i * dot(vt_i - v_i, g)).unsqueeze(-1) * v_i
                         + (rho_j * dot(vt_j - v_j, g)).unsqueeze(-1) * v_j)
        f = vol2.unsqueeze(-1) * a_dot_g
        return {"dv": PairRate(f / m_i.unsqueeze(-1), -f / m_j.unsqueeze(-1))}


class SummationDensity(SetTerm):
    """rho_i = m_i sum_j W_ij over all neighbours, self included (Adami et al. 2013's summation density,
    the particle number density times the particle mass, with V_i = 1 / sum_j W_ij the volume of
    eqs. (8) and (13); its equation number was not confirmed), for fluid particles; walls count
    as neighbours, so a fluid particle next to a wall sees a full support, and keep their own density
    (set by the wall model). Replaces the continuity equation: the density is then a function of the
    positions alone, and the transport velocity, by making the particle distribution uniform, makes
    the density uniform too. Not for free surfaces, where the truncated sum is too small.

    The sum is divided by its value on the scene's lattice, dx^d sum_k W(k dx) (1.0051 for Wendland
    at h = 1.5 dx in 2-D), so particles on the lattice they start from have rho = m / dx^d exactly
    and no spurious pressure, rather than the kernel's quadrature error (Adami et al. do not normalise;
    their quintic kernel at h = dx has a lattice sum of 1.00006; unnormalised, the Wendland sum would add
    p = 0.5 rho0 U^2 at c0 = 10 U, which measured 1.82x instead of 1.64x the analytic Taylor-Green rate
    from the lattice, before the scene's pressure sign was fixed).
    A stretched lattice is off again (+0.37 % at aspect 25:16), which the normalisation cannot help."""

    name = "summation_density"
    reads = reads_own = ("m",)  # the neighbours' positions only: walls keep the density they have
    writes = ("rho",)
    from_positions = ("rho",)

    def __init__(self, dx: float):
        self.dx = float(dx)
        self._lattice_sum: float | None = None

    def lattice_sum(self, pc: PairCache, dim: int) -> float:
        """sum_k W(|k| dx) over the lattice points k in Z^d (the origin included), once per run."""
        if self._lattice_sum is None:
            reach = int(math.ceil(pc.kernel.support(pc.h) / self.dx))
            k = torch.arange(-reach, reach + 1, dtype=torch.float64)
            points = torch.cartesian_prod(*([k] * dim)).reshape(-1, dim) * self.dx
            self._lattice_sum = float(pc.kernel.w(points.norm(dim=-1), pc.h).sum())
        return self._lattice_sum

    def __call__(self, state: State, pc: PairCache):
        w = pc["W"]
        w0 = pc.kernel.w(torch.zeros((), dtype=w.dtype, device=w.device), pc.h)
        scale = 1.0 / (self.dx ** state.dim * self.lattice_sum(pc, state.dim))
        rho = state["m"] * scale * (scatter(state.n, pc.pairs, w, w) + w0)
        return {"rho": torch.where(state.destinations(self.relation), rho, state["rho"])}
