"""What a scene is: initial particles, the box, the effects it needs and its reference scales."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import torch
from torch import Tensor

from ..bodies import Body


@dataclass
class Scene:
    """A named initial condition.

    fields: initial particle fields, at least x (N, d), v (N, d), rho (N,), m (N,).
    body:   (N,) the index of each particle's body in `bodies`.
    bodies: the scene's bodies (bodies.Body: name, role, material); the particle kinds (`kind`, the
            LagrangeBench codes) follow from their roles.
    box_lo, box_hi, periodic: the domain; particles leaving it on a non-periodic axis are an error.
    effects: physical effects the scene needs (the scheme adds numerical ones).
    physics: g, slip, sigma ... passed to schemes.Physics (h is set by the solver); the fluid's rho0, c0,
             nu are its body's material (materials.Fluid).
    scales:  reference scales for non-dimensional output (length L, velocity U, time T, pressure P).
    probes:  named points (like an experiment's sensors) where a run records fields every frame.
    unsuited: effects the scene refuses, each with the reason (the solver stops with it).
    hooks:   what the scene adds to a run's loop: factories scene -> hooks.Hook (the dam break's surge front).
    snapshot: the field the end-of-run snapshot.png colours, and the roles of the bodies it colours
             (the others are drawn grey).
    cracks:  pre-cracks of a fracturing solid (effect fracture): 2-D segments ((x0, y0), (x1, y1)) in the
             reference configuration that no bond crosses (terms.fracture).
    """

    name: str
    dx: float
    fields: dict[str, Tensor]
    body: Tensor
    bodies: tuple[Body, ...]
    box_lo: Sequence[float]
    box_hi: Sequence[float]
    periodic: Sequence[bool]
    effects: tuple[str, ...]
    physics: dict
    scales: dict[str, float] = field(default_factory=dict)
    t_end: float = 1.0
    probes: dict[str, list[float]] = field(default_factory=dict)
    unsuited: dict[str, str] = field(default_factory=dict)
    hooks: tuple = ()
    snapshot: tuple[str, tuple[str, ...]] = ("p", ("fluid",))
    cracks: tuple = ()

    @property
    def dim(self) -> int:
        return self.fields["x"].shape[1]

    @property
    def n(self) -> int:
        return self.body.shape[0]

    @property
    def kind(self) -> Tensor:
        """(N,) the particle_type code of each particle's body (state.Kind)."""
        codes = torch.tensor([int(b.kind) for b in self.bodies], dtype=torch.long, device=self.body.device)
        return codes[self.body]

    @property
    def fluid(self):
        """The material of its fluid bodies (materials.Fluid; the solver refuses fluid bodies of different
        materials), or None in a scene without fluid."""
        return next((b.material for b in self.bodies if b.role == "fluid"), None)

    @property
    def has_walls(self) -> bool:
        return any(b.role == "wall" for b in self.bodies)


# what a free surface refuses: nothing outside it balances the background pressure of the transport step
FREE_SURFACE = {"transport_velocity": "the transport-velocity formulation is for confined flows (periodic boxes, "
                "walls); at a free surface nothing balances its background pressure p_b and the surface "
                "particles are pushed out; use scheme=delta_sph or delta_plus_sph"}
