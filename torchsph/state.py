"""The particle state: a small set of named tensors plus a kind per particle.

Shapes: positions and vectors (N, d), scalars (N,), tensors (N, d, d). Which fields exist is
decided by the step (the union of what its terms read and write), never by the state itself.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

from torch import Tensor


class Kind(IntEnum):
    """Particle kinds, numbered as LagrangeBench's particle_type codes."""

    FLUID = 0
    WALL = 1  # fixed wall
    MOVING_WALL = 2
    RIGID = 3


@dataclass
class State:
    """Particle fields (name -> tensor), the kind of each particle, time and step count.

    Fields are replaced, not modified in place, so a step stays differentiable.
    """

    fields: dict[str, Tensor]
    kind: Tensor  # (N,) int64, values of Kind
    time: float = 0.0
    step: int = 0
    dt: float = 0.0  # last time step taken (the adaptive controller's memory)
    _masks: dict[int, Tensor] = field(default_factory=dict, repr=False, compare=False)

    def __getitem__(self, name: str) -> Tensor:
        return self.fields[name]

    def __contains__(self, name: str) -> bool:
        return name in self.fields

    @property
    def n(self) -> int:
        return self.kind.shape[0]

    @property
    def dim(self) -> int:
        return self.fields["x"].shape[1]

    def is_kind(self, kind: Kind) -> Tensor:
        """Boolean mask (N,) of particles of one kind, cached for this kind tensor (replace() with a new
        `kind` starts a new cache)."""
        if kind not in self._masks:
            self._masks[kind] = self.kind == kind
        return self._masks[kind]

    def replace(self, **updates) -> "State":
        """A new State sharing unchanged tensors; `fields=` entries merge into the field dict."""
        new_fields = dict(self.fields)
        new_fields.update(updates.pop("fields", {}))
        kind = updates.pop("kind", self.kind)
        out = State(fields=new_fields, kind=kind, time=self.time, step=self.step, dt=self.dt,
                    _masks=self._masks if kind is self.kind else {})
        for key, value in updates.items():
            setattr(out, key, value)
        return out
