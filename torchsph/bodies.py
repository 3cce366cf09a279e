"""Bodies and relations: what each particle belongs to, and which pairs of bodies a term couples.

A scene declares its bodies (a name, a role and a material, torchsph.materials); every particle carries
the index of its body. The role decides what the step does with a body (a fluid drifts and integrates its density, a
wall is fixed, a solid carries its own fields); the LagrangeBench `particle_type` code is what a role
maps to for export (`Body.kind`), not what the physics branches on.

A term declares the relation it acts on, like SPHinXsys's inner and contact relations or PySPH's
`dest` / `sources`: the roles (or body names) it computes for and those it takes neighbours from,
and optionally a material constant both bodies must have (heat conduction couples only bodies with a
conductivity). The neighbour search builds the union of the pairs of the built terms' relations and
nothing else; each term sees only the pairs of its own relation.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import torch
from torch import Tensor

from .materials import Material
from .state import Kind

# role -> the particle_type code it exports as (LagrangeBench's codes 0-3; a solid is beyond them)
ROLE_KINDS = {"fluid": Kind.FLUID, "wall": Kind.WALL, "moving_wall": Kind.MOVING_WALL, "rigid": Kind.RIGID,
              "solid": Kind.SOLID, "stress_point": Kind.STRESS_POINT}
ROLES = tuple(ROLE_KINDS)
FORMULATIONS = ("ul", "tl")  # a solid's updated- or total-Lagrangian SPH


@dataclass(frozen=True)
class Body:
    """One body of a scene.

    role:     fluid, wall, moving_wall, rigid, solid or stress_point (ROLES; a solid's stress points,
              terms.stress_points).
    material: what it is made of (materials.Material; a fluid's is a materials.Fluid); None for a
              wall that only bounds a fluid (the wall model gives its particles the fluid's density).
    fixed:    fields this body does not integrate although its role would: it holds them at their
              initial values (a wall at a fixed temperature holds "T") or a set term gives them (the
              velocity points' density, from their stress points).
    boundary: the values a boundary body prescribes by name (an isothermal wall's "temperature", a
              heater's "heat_flux"), which its boundary terms read.
    moves:    whether the integrator drifts its particles with their velocity (default: a fluid moves;
              walls, including those that carry a velocity, and static solids keep their places).
    formulation: a solid's "ul" (updated-Lagrangian: neighbours and gradients in the current
              configuration, terms.solids) or "tl" (total-Lagrangian: in the reference configuration,
              terms.total_lagrangian); every other role is "ul".
    bonds:    the bodies this one is joined to as one piece (a clamp to its plate): a total-Lagrangian
              body takes its reference neighbours in itself and in these, and contact leaves them out.
    """

    name: str
    role: str
    material: Material | None = field(default=None, hash=False, compare=False)
    fixed: tuple[str, ...] = ()
    moves: bool | None = None
    boundary: dict = field(default_factory=dict, hash=False, compare=False)
    formulation: str = "ul"
    bonds: tuple[str, ...] = ()

    def __post_init__(self):
        if self.role not in ROLE_KINDS:
            raise ValueError(f"body {self.name!r}: role must be one of {ROLES}, got {self.role!r}")
        if self.formulation not in FORMULATIONS:
            raise ValueError(f"body {self.name!r}: formulation must be one of {FORMULATIONS}, got {self.formulation!r}")
        if self.formulation == "tl" and self.role != "solid":
            raise ValueError(f"body {self.name!r}: the total-Lagrangian formulation is a solid's; a {self.role} "
                             f"body is updated-Lagrangian (formulation='ul')")
        if self.moves is None:
            object.__setattr__(self, "moves", self.role == "fluid")

    @property
    def kind(self) -> Kind:
        return ROLE_KINDS[self.role]


WALL = Body("wall", "wall")  # a wall that only bounds a fluid (no material of its own)


@dataclass(frozen=True)
class Relation:
    """The pairs a term acts on: a pair (a, b) belongs to it when one end's body is in `dest` and the
    other's in `src` (terms on the half pair list act on both ends). `dest` and `src` name roles or
    body names; `material` names a constant both bodies' materials must give (nonzero); `dest_holds`
    a field the destinations hold fixed and the sources do not (an isothermal wall and what it bounds);
    `dest_boundary` a boundary value the destinations must prescribe (Body.boundary: its temperature);
    `formulation` the Body.formulation both ends must have (None: any); `reference` that its pairs are
    those of the reference configuration, found once from the initial positions and never rebuilt
    (total-Lagrangian solids), not those of the current neighbour search; `pieces`: "within" holds the
    pairs inside one piece only (a body and the bodies it bonds with, Body.bonds), "between" those of
    two different pieces only (contact), None both."""

    dest: tuple[str, ...]
    src: tuple[str, ...]
    material: str | None = None
    dest_holds: str | None = None  # destinations hold this field fixed (Body.fixed), sources do not
    dest_boundary: str | None = None  # a value of Body.boundary the destinations must give
    formulation: str | None = None
    reference: bool = False
    pieces: str | None = None

    def _matches(self, body: Body, names: Sequence[str], dest: bool) -> bool:
        held = self.dest_holds is None or (self.dest_holds in body.fixed) == dest
        conducts = self.material is None or bool(getattr(body.material, self.material, None))
        bounds = not dest or self.dest_boundary is None or body.boundary.get(self.dest_boundary) is not None
        formulated = self.formulation is None or body.formulation == self.formulation
        return (body.role in names or body.name in names) and held and conducts and bounds and formulated

    def ends(self, bodies: Sequence[Body]) -> tuple[Tensor, Tensor]:
        """(B,) bool each: the bodies that are destinations, and those that are sources."""
        return (torch.tensor([self._matches(b, self.dest, True) for b in bodies], dtype=torch.bool),
                torch.tensor([self._matches(b, self.src, False) for b in bodies], dtype=torch.bool))

    def links(self, bodies: Sequence[Body]) -> Tensor:
        """(B, B) bool: links[a, b] when a pair of a particle of body a and one of body b belongs here."""
        dest, src = self.ends(bodies)
        one_way = dest.unsqueeze(1) & src.unsqueeze(0)
        table = one_way | one_way.T
        if self.pieces is not None:
            joined = one_piece(bodies)
            table = table & (joined if self.pieces == "within" else ~joined)
        return table

    def orientation(self, bodies: Sequence[Body]) -> Tensor | None:
        """For a one-sided relation (no body both destination and source) the destination mask (B,),
        by which its pairs are oriented destination (i) <- source (j); None for a two-sided one."""
        dest, src = self.ends(bodies)
        return None if bool((dest & src).any()) else dest

    def acts_on(self, bodies: Sequence[Body]) -> bool:
        """Whether the scene has a destination body of this relation and, when it names sources, a source
        body too (else the term is not built: a wall term in a scene without fluid)."""
        dest, src = self.ends(bodies)
        return bool(dest.any()) and (not self.src or bool(src.any())) and (self.pieces is None or bool(self.links(bodies).any()))

    def __str__(self) -> str:
        return f"{'/'.join(self.dest)} <- {'/'.join(self.src)}" + (
            f" with {self.material}" if self.material else "") + (
            f", holding {self.dest_holds}" if self.dest_holds else "") + (
            f", {self.formulation}" if self.formulation else "") + (" (reference pairs)" if self.reference else "") + (
            f", {self.pieces} pieces" if self.pieces else "")


# the relation of the fluid terms: fluid particles with their fluid and wall neighbours
FLUID_RELATION = Relation(dest=("fluid",), src=("fluid", "wall", "moving_wall"))
# fluid particles with their fluid neighbours only (free-slip viscous stresses, the Riemann flux)
FLUID_FLUID = Relation(dest=("fluid",), src=("fluid",))


def one_piece(bodies: Sequence[Body]) -> Tensor:
    """(B, B) bool: the bodies that are one piece, each with itself and with those it bonds (Body.bonds)."""
    names = [b.name for b in bodies]
    unknown = sorted({n for b in bodies for n in b.bonds} - set(names))
    if unknown:
        raise ValueError(f"a body bonds with {unknown[0]!r}, which the scene does not have (bodies: {', '.join(names)})")
    table = torch.eye(len(bodies), dtype=torch.bool)
    for a, body in enumerate(bodies):
        for name in body.bonds:
            table[a, names.index(name)] = table[names.index(name), a] = True
    return table


def body_links(relations: Sequence[Relation], bodies: Sequence[Body]) -> Tensor:
    """The union of the relations' body links (B, B): the pairs the neighbour search keeps."""
    out = torch.zeros(len(bodies), len(bodies), dtype=torch.bool)
    for relation in relations:
        out |= relation.links(bodies)
    return out


def assemble(parts: Sequence[tuple[Tensor, Body]]) -> tuple[Tensor, Tensor, tuple[Body, ...]]:
    """Concatenate position blocks with their bodies -> (x (N, d), body index (N,), bodies). Blocks of
    one body (the same Body) share its index."""
    bodies: list[Body] = []
    for _, body in parts:
        if body not in bodies:
            names = [b.name for b in bodies]
            if body.name in names:
                raise ValueError(f"two different bodies are named {body.name!r}; body names must be unique")
            bodies.append(body)
    x = torch.cat([p for p, _ in parts])
    index = torch.cat([torch.full((p.shape[0],), bodies.index(b), dtype=torch.long, device=p.device)
                       for p, b in parts])
    return x, index, tuple(bodies)


def material_field(bodies: Sequence[Body], body: Tensor, name: str, dtype=torch.float64) -> Tensor:
    """(N,) the material constant `name` of each particle's body (0 where a body has none)."""
    values = torch.tensor([float(getattr(b.material, name, None) or 0.0) for b in bodies], dtype=dtype,
                          device=body.device)
    return values[body]
