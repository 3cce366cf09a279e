"""Named fluid scenes: a hydrostatic tank and the dam break, in 2-D and 3-D from the same code.

The last axis is vertical and gravity points along -e_d. Initial densities are hydrostatic
(the inverse Tait law of rho0 g (H - z)), and every particle has volume dx^d.
"""
from __future__ import annotations

import math
from functools import partial

import torch

from ..eos import Tait
from ..bodies import WALL, Body, assemble
from ..hooks import SurgeFront
from ..materials import Fluid
from .base import FREE_SURFACE, Scene
from .geometry import lattice, tank_walls, wall_normals


def _hydrostatic_density(z, depth: float, rho0: float, c0: float, g: float):
    """rho(z) with p = rho0 g (depth - z) under the Tait law (review eq. 14 inverted)."""
    return Tait(rho0, c0).density(rho0 * g * (depth - z).clamp_min(0.0))


def _fluid_in_tank(name, dim, dx, fluid_size, tank_size, depth, rho0, c0, g, wall_layers, t_end,
                   scales, dtype, device, open_top: bool = True, probes=None, hooks=()) -> Scene:
    if dx <= 0:
        raise ValueError(f"scene {name}: particle spacing dx must be positive, got {dx}")
    fluid = lattice([0.0] * dim, fluid_size, dx, dtype, device)
    walls = tank_walls(tank_size, dx, wall_layers, open_top=open_top, dtype=dtype, device=device)
    x, body, bodies = assemble([(fluid, Body("fluid", "fluid", Fluid(rho0, c0=c0))), (walls, WALL)])
    is_fluid = body == 0
    rho = torch.where(is_fluid, _hydrostatic_density(x[:, -1], depth, rho0, c0, g),
                      torch.full_like(x[:, 0], rho0))
    pad = (wall_layers + 1) * dx
    gravity = [0.0] * (dim - 1) + [-g]
    normal = wall_normals(x, [0.0] * dim, tank_size)  # zero for the fluid, inside the box
    return Scene(
        name=name, dx=dx,
        fields={"x": x, "v": torch.zeros_like(x), "rho": rho, "m": rho * dx ** dim, "wall_normal": normal},
        body=body, bodies=bodies,
        box_lo=[-pad] * dim, box_hi=[s + pad for s in tank_size], periodic=[False] * dim,
        effects=("gravity", "splash_tension_release"),  # a free surface throws splashes
        physics={"g": gravity},
        scales=scales, t_end=t_end, probes=probes or {}, unsuited=FREE_SURFACE, hooks=hooks,
    )


def hydrostatic_tank(dx: float = 0.05, depth: float = 1.0, width: float = 1.0, dim: int = 2,
                     rho0: float = 1000.0, g: float = 9.81, c0: float | None = None,
                     wall_layers: int = 3, t_end: float | None = None, dtype=torch.float64, device=None) -> Scene:
    """Water of depth H at rest in a closed-bottom tank of width `width` (and depth `width` in 3-D);
    the tank is 1.2 H high. Reference pressure rho0 g H, speed sqrt(g H)."""
    c0 = c0 or 10.0 * math.sqrt(g * depth)
    lateral = [width] * (dim - 1)
    t_ref = math.sqrt(depth / g)
    return _fluid_in_tank(
        "hydrostatic_tank", dim, dx, lateral + [depth], lateral + [1.2 * depth], depth, rho0, c0, g,
        wall_layers, t_end if t_end is not None else 10.0 * t_ref,
        {"L": depth, "U": math.sqrt(g * depth), "T": t_ref, "P": rho0 * g * depth}, dtype, device,
        probes={"bottom": [0.5 * w for w in lateral] + [0.0], "mid_depth": [0.5 * w for w in lateral] + [0.5 * depth]})


def dam_break(dim: int, dx: float, column: float = 1.0, rho0: float = 1000.0, g: float = 9.81,
              c0: float | None = None, wall_layers: int = 3, t_end: float | None = None,
              dtype=torch.float64, device=None) -> Scene:
    """Martin & Moyce (1952) / Koshizuka & Oka (1996): a water column of width L and height 2L against
    the left wall of a tank 4L long and 3L high (and L wide in 3-D, the column spanning the width).
    The tank is closed: the jet running up the far wall after the impact passes 3L (measured: 3.1 L
    at T = 4.2, 10 m/s), so an open tank would spill it. Time scale sqrt(L / (2 g)), so that
    T = t sqrt(2 g / L) as in Martin & Moyce."""
    L = column
    height = 2.0 * L
    c0 = c0 or 10.0 * math.sqrt(g * height)
    span = [L] * (dim - 2)  # the extruded width in 3-D
    t_ref = math.sqrt(L / (2.0 * g))
    return _fluid_in_tank(
        f"dam_break_{dim}d", dim, dx, [L] + span + [height], [4.0 * L] + span + [3.0 * L], height,
        rho0, c0, g, wall_layers, t_end if t_end is not None else 6.0 * t_ref,
        {"L": L, "U": math.sqrt(2.0 * g * L), "T": t_ref, "P": rho0 * g * height}, dtype, device,
        open_top=False, probes={"far_wall": [4.0 * L] + [0.5 * s for s in span] + [0.2 * L]}, hooks=(SurgeFront,))


def dam_break_wall_pressure(dx: float = 0.02, height: float = 1.0, rho0: float = 1000.0, g: float = 9.81,
                            c0: float | None = None, wall_layers: int = 3, t_end: float | None = None,
                            dtype=torch.float64, device=None) -> Scene:
    """Buchner (2002) / Marrone et al. (2011, CMAME 200, sec. 5.1): a column H high and 2H wide in a
    tank 5.366 H long (and 3 H high, closed), with a pressure probe on the far wall at 0.2 H. Time
    scale sqrt(H / g) and pressure scale rho0 g H, so probes.png shows p / (rho g H) against
    t sqrt(g / H); the first impact is at about t sqrt(g/H) = 2.4 and the plunging jet falls back
    at about 6, which the default t_end (8) includes."""
    H = height
    c0 = c0 or 10.0 * math.sqrt(2.0 * g * H)
    t_ref = math.sqrt(H / g)
    length = 5.366 * H
    return _fluid_in_tank(
        "dam_break_wall_pressure", 2, dx, [2.0 * H, H], [length, 3.0 * H], H, rho0, c0, g, wall_layers,
        t_end if t_end is not None else 8.0 * t_ref,
        {"L": H, "U": math.sqrt(2.0 * g * H), "T": t_ref, "P": rho0 * g * H}, dtype, device,
        open_top=False, probes={"P1": [length, 0.2 * H]})


dam_break_2d = partial(dam_break, dim=2, dx=0.04)  # L/25: about a minute on two cores
dam_break_3d = partial(dam_break, dim=3, dx=0.05)


def jet_impact(dx: float = 0.01, speed: float = 20.0, width: float = 0.1, length: float = 0.4, gap: float = 0.05,
               rho0: float = 1000.0, c0: float | None = None, wall_layers: int = 3, t_end: float | None = None,
               dtype=torch.float64, device=None) -> Scene:
    """A water jet (a slug `length` long and `width` wide) moving at `speed` onto a vertical wall a `gap`
    ahead of it, without gravity: the stiff case of the stability suite (20 m/s is ten times the
    dam break's speeds). The wall is `wall_layers` layers thick and 80 jet widths tall, so the sheet
    that spreads along it stays on it until t_end (the slug's transit time plus a quarter)."""
    if dx <= 0:
        raise ValueError(f"scene jet_impact: particle spacing dx must be positive, got {dx}")
    c0 = c0 or 10.0 * speed
    half_height = 40.0 * width  # the splash sheet runs along the wall at up to twice the jet speed
    jet = lattice([-length, -0.5 * width], [0.0, 0.5 * width], dx, dtype, device)
    face = gap
    wall = lattice([face, -half_height], [face + wall_layers * dx, half_height], dx, dtype, device)
    x, body, bodies = assemble([(jet, Body("fluid", "fluid", Fluid(rho0, c0=c0))), (wall, WALL)])
    fluid = (body == 0).unsqueeze(-1)
    v = torch.where(fluid, torch.tensor([speed, 0.0], dtype=dtype, device=x.device), torch.zeros_like(x))
    rho = torch.full_like(x[:, 0], rho0)
    normal = wall_normals(x, [-math.inf, -math.inf], [face, math.inf])
    t_ref = length / speed
    return Scene(
        name="jet_impact", dx=dx, fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2, "wall_normal": normal},
        body=body, bodies=bodies,
        box_lo=[-length - 0.5, -half_height - 0.5], box_hi=[face + wall_layers * dx, half_height + 0.5],
        periodic=[False, False], effects=("splash_tension_release",),
        physics={"g": [0.0, 0.0]},
        scales={"L": width, "U": speed, "T": t_ref, "P": rho0 * speed ** 2},
        t_end=t_end if t_end is not None else 1.25 * (length + gap) / speed,
        probes={"stagnation": [face, 0.0]}, unsuited=FREE_SURFACE,
    )
