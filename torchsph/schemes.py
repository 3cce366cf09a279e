"""Schemes and effects: which terms a step holds, built from a list of effect names.

A scene names the physical effects it needs (``gravity``, ``viscosity``); a scheme adds the
numerical ones (``artificial_viscosity`` for plain WCSPH, ``delta_density_diffusion`` and
``delta_velocity_diffusion`` for delta-SPH). Each effect maps to its terms; nothing else is built,
so an effect that is off costs nothing and allocates nothing.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from . import eos as eos_module
from .terms import (ArtificialViscosity, Continuity, DensityDiffusion, EquationOfState, Gravity,
                    LaminarViscosity, PressureForce, RenormalisedDensityGradient, SetTerm, Term,
                    WallGhostVelocity, WallPressure)

SLIP = ("free_slip", "no_slip")


@dataclass
class Physics:
    """The numbers the fluid terms need (SI units)."""

    rho0: float
    c0: float
    h: float
    g: Sequence[float]
    nu: float = 0.0  # kinematic viscosity (m^2/s); may be a tensor for gradients
    gamma: float = 7.0
    eos: str = "tait"
    background_pressure: float = 0.0
    alpha: float = 0.1  # Monaghan artificial viscosity
    delta: float = 0.1  # delta-SPH density diffusion (Antuono et al. 2010 recommend 0.1)
    alpha_delta: float = 0.02  # delta-SPH velocity diffusion
    slip: str = "free_slip"
    wall_acceleration: Sequence[float] | None = None

    def equation_of_state(self):
        cls = eos_module.EQUATIONS_OF_STATE[self.eos]
        if cls is eos_module.Tait:
            return cls(self.rho0, self.c0, self.gamma, self.background_pressure)
        return cls(self.rho0, self.c0, self.background_pressure)


# scheme name -> the numerical effects it adds to the scene's physical ones
SCHEMES: dict[str, tuple[str, ...]] = {
    "wcsph": ("artificial_viscosity",),
    "delta_sph": ("delta_density_diffusion", "delta_velocity_diffusion"),
}


@dataclass
class _Walls:
    present: bool
    slip: str

    @property
    def viscous_velocity(self) -> str:  # what walls show viscous terms
        return "v_ghost" if self.present and self.slip == "no_slip" else "v"

    @property
    def fluid_only(self) -> bool:  # free-slip: viscous terms skip fluid-wall pairs
        return self.present and self.slip == "free_slip"


def _viscous(make: Callable[[Physics, _Walls], Term]):
    return lambda ph, walls: [make(ph, walls)]


EFFECTS: dict[str, Callable[[Physics, _Walls], list[Term]]] = {
    "gravity": lambda ph, walls: [Gravity(ph.g)],
    "viscosity": _viscous(lambda ph, w: LaminarViscosity(ph.nu, w.viscous_velocity, w.fluid_only)),
    "artificial_viscosity": _viscous(lambda ph, w: ArtificialViscosity(
        ph.alpha, ph.c0, ph.h, True, w.viscous_velocity, w.fluid_only)),
    "delta_velocity_diffusion": _viscous(lambda ph, w: ArtificialViscosity(
        ph.alpha_delta, ph.c0, ph.h, False, w.viscous_velocity, w.fluid_only)),
    "delta_density_diffusion": lambda ph, walls: [
        RenormalisedDensityGradient(), DensityDiffusion(ph.delta, ph.c0, ph.h)],
}


def effects_of(scene_effects: Sequence[str], scheme: str) -> tuple[str, ...]:
    if scheme not in SCHEMES:
        raise ValueError(f"unknown scheme {scheme!r}; choose one of {sorted(SCHEMES)}")
    out = tuple(dict.fromkeys(tuple(scene_effects) + SCHEMES[scheme]))
    unknown = [e for e in out if e not in EFFECTS]
    if unknown:
        raise ValueError(f"unknown effect(s) {unknown}; known effects: {sorted(EFFECTS)}")
    return out


def build_terms(effects: Sequence[str], physics: Physics, has_walls: bool) -> list[Term]:
    """The ordered term list: set terms (EOS, wall model, effect set terms), then rate terms."""
    if physics.slip not in SLIP:
        raise ValueError(f"slip must be one of {SLIP}, got {physics.slip!r}")
    walls = _Walls(has_walls, physics.slip)
    eos = physics.equation_of_state()
    from_effects: list[Term] = []
    for name in effects:
        for term in EFFECTS[name](physics, walls):
            term.effect = name
            from_effects.append(term)
    wall_terms: list[Term] = []
    if has_walls:
        wall_terms.append(WallPressure(eos, physics.g, physics.wall_acceleration))
        if any(t.reads and "v_ghost" in t.reads for t in from_effects):
            wall_terms.append(WallGhostVelocity())
    for t in wall_terms:
        t.effect = "walls"
    core_sets, core_rates = [EquationOfState(eos)], [Continuity(), PressureForce()]
    for t in core_sets + core_rates:
        t.effect = "core"
    sets = [t for t in from_effects if isinstance(t, SetTerm)]
    rates = [t for t in from_effects if not isinstance(t, SetTerm)]
    return core_sets + wall_terms + sets + core_rates + rates


def check_inputs(terms: Sequence[Term], provided: set[str]) -> None:
    """Refuse a step whose terms read a field that neither the scene nor an earlier term provides."""
    available = set(provided)
    for term in terms:
        for name in term.reads:
            if name not in available:
                raise ValueError(
                    f"field {name!r} is read by term {term.name!r} (effect {term.effect!r}) but the scene "
                    f"does not provide it and no earlier term writes it; add {name!r} to the scene's fields "
                    f"or enable the effect that produces it")
        if isinstance(term, SetTerm):
            available.update(term.writes)
