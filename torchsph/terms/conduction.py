"""Heat conduction between and within bodies (Cleary & Monaghan 1999, J. Comput. Phys. 148, 227-264).

    C_i dT_i/dt = sum_j V_i V_j k_ij (T_i - T_j) r_ij . grad_i W_ij / (|r_ij|^2 + eta^2),
    k_ij = 4 k_i k_j / (k_i + k_j),   eta^2 = 0.01 h^2,   V = m / rho,   C_i = (rho c)_i V0_i.

The SPH Laplacian of Morris, Fox & Zhu (1997, JCP 136, eq. 10: the same pair form as
operators.laplacian_morris) with Cleary & Monaghan's conductivity k_ij, twice the harmonic mean of the
two conductivities, which keeps the heat flux continuous where the conductivity jumps (between two
bodies of different materials). Cleary & Monaghan divide by m_i c_i; here C_i (the field
heat_capacity, J/K) is the particle's heat capacity from its body's material, rho c times its initial
volume: for a fluid or a solid that is m_i c_i, and for a wall it is the wall material's (the mass
and density of a wall's dummy particles are the fluid's, set by the wall model). The pair flux is
antisymmetric, so the heat sum_i C_i T_i is conserved to round-off. The term couples every pair of
bodies whose materials give a conductivity (walls and solids too). A body that holds "T" fixed
(bodies.Body.fixed) is a boundary: at the temperature it prescribes (Body.boundary) an isothermal
one, whose particles show the conduction term the mirrored temperature 2 T_w - T~ (IsothermalWall),
or with a heat_flux one that puts that flux through its face (HeatFluxWall). The explicit step is
stable for dt <= 0.125 h^2 / alpha_max, alpha = k / (rho c) (the viscous limit of Morris et al. 1997,
eq. 9, for the diffusion equation), which the term gives the time-step controller.
"""
from __future__ import annotations

import math

import torch

from ..bodies import ROLES, Relation
from ..fields import Field, register
from ..operators import PairCache, PairRate, sum_to_i
from ..state import State
from .base import RateTerm, SetTerm

# every body that conducts: any role, as long as its material gives a conductivity
CONDUCTING = Relation(dest=ROLES, src=ROLES, material="conductivity")

register(Field("T", "scalar", "K", "temperature"))
register(Field("dT", "scalar", "K/s", "temperature_rate", role="rate", of="T",
               integrated_by=("fluid", "wall", "moving_wall", "solid")))
register(Field("conductivity", "scalar", "W/(m K)", "conductivity", role="static"))
register(Field("heat_capacity", "scalar", "J/K", "heat_capacity", role="static"))
register(Field("wall_distance", "scalar", "m", "wall_distance", role="static"))

CFL_CONDUCTION = 0.125
# the particles of a body that holds T fixed at the "temperature" it prescribes (Body.boundary) and the
# conducting bodies it bounds (wall i <- body j); the same for a body that prescribes a "heat_flux"
ISOTHERMAL = Relation(dest=ROLES, src=ROLES, material="conductivity", dest_holds="T", dest_boundary="temperature")
HEAT_FLUX = Relation(dest=ROLES, src=ROLES, material="conductivity", dest_holds="T", dest_boundary="heat_flux")


def _shepard(state: State, pc: PairCache):
    """T~_i = sum_j T_j W_ij / sum_j W_ij over a one-sided relation's sources, and the weight sum."""
    w, t_j = pc["W"], pc.gather("T")[1]
    seen, weight = sum_to_i(state.n, pc.pairs, torch.stack([w * t_j, w], dim=-1)).unbind(-1)
    return seen / weight.clamp_min(torch.finfo(w.dtype).tiny), weight > 0


class IsothermalWall(SetTerm):
    """The temperature an isothermal body (one that holds T fixed at the temperature T_w it prescribes)
    shows the conduction term: T_i = 2 T_w - T~_i, T~_i = sum_j T_j W_ij / sum_j W_ij over the
    conducting bodies it bounds, the antisymmetric mirror that puts T = T_w on the boundary between
    them (the temperature form of Adami, Hu & Adams 2012, JCP 231, eqs. 22-23, for the no-slip
    velocity; Cleary & Monaghan 1999 build their isothermal boundaries from the same idea). A particle
    without such neighbours shows T_w. With a constant T = T_w on the wall particles instead, the
    boundary sits about half a spacing inside the wall: on the heat_square scene that is 4.1 % of the
    temperature difference at L/dx = 40, against 0.97 % with the mirror."""

    name = "isothermal_wall"
    relation = ISOTHERMAL
    reads = ("T",)
    writes = ("T",)

    def __call__(self, state: State, pc: PairCache):
        t_w = state.boundary("temperature")
        seen, has = _shepard(state, pc)
        ghost = torch.where(has, 2.0 * t_w - seen, t_w)
        return {"T": torch.where(state.destinations(self.relation), ghost, state["T"])}


class HeatFluxWall(SetTerm):
    """A wall that puts the heat flux q (W/m^2, the "heat_flux" it prescribes, positive into the body it
    bounds) through its face: its particles show the conduction term T_i = T~_i + 2 d_i q / k_i, the
    mirror of a profile of gradient -q/k at the face (d_i: the particle's depth behind the face, the
    scene's wall_distance; k_i: the wall material's conductivity, which should be the bounded body's).
    The Neumann counterpart of IsothermalWall. Measured on heated_slab (L/dx = 100): the heat the slab
    gains is 0.998-1.000 q t and its face temperature within 1.5 % of the rise. Continuing the linear
    profile from the Shepard centroid instead (T~ + (q/k) sum_j W (x_j - x_i) . n / sum_j W) gives the
    slab only 0.97 q t."""

    name = "heat_flux_wall"
    relation = HEAT_FLUX
    reads = ("T", "wall_distance", "conductivity")
    writes = ("T",)

    def __call__(self, state: State, pc: PairCache):
        seen, has = _shepard(state, pc)
        ghost = seen + 2.0 * state["wall_distance"] * state.boundary("heat_flux") / state["conductivity"]
        return {"T": torch.where(state.destinations(self.relation) & has, ghost, state["T"])}


class HeatConduction(RateTerm):
    name = "heat_conduction"
    relation = CONDUCTING
    reads = ("T", "conductivity", "heat_capacity", "rho", "m")
    writes = ("dT",)

    def __init__(self, h: float):
        self.h = h
        self._alpha_max: float | None = None

    def __call__(self, state: State, pc: PairCache):
        (k_i, k_j), (t_i, t_j) = pc.gather("conductivity"), pc.gather("T")
        (rho_i, rho_j), (m_i, m_j) = pc.gather("rho"), pc.gather("m")
        c_i, c_j = pc.gather("heat_capacity")
        k_ij = 4.0 * k_i * k_j / (k_i + k_j)  # both positive: the relation holds conducting bodies only
        # the heat flow from j to i (W); r_ij . grad_i W_ij / (|r|^2 + eta^2) = F |r|^2 / (|r|^2 + eta^2)
        q = (m_i / rho_i) * (m_j / rho_j) * k_ij * (t_i - t_j) * pc["F"] * pc.pairs.r.square() / pc["r2eta"]
        return {"dT": PairRate(q / c_i, -q / c_j)}

    def time_step_limit(self, state: State) -> dict[str, float]:
        """The explicit diffusion limit 0.125 h^2 / alpha_max; the materials are constant, so it is
        computed once (one host sync) and kept."""
        if self._alpha_max is None:
            k = state["conductivity"]
            alpha = torch.where(k > 0, k * state["m"] / (state["rho"] * state["heat_capacity"]), 0.0)
            self._alpha_max = float(alpha.max()) if alpha.numel() else 0.0
        dt = CFL_CONDUCTION * self.h ** 2 / self._alpha_max if self._alpha_max > 0 else math.inf
        return {"conduction": dt}

