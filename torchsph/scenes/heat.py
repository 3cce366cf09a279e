"""Heat conduction scenes: bodies of different materials exchanging heat (terms.conduction).

Materials are given per body (bodies.Body.material: rho0, conductivity, heat_capacity); the
particles carry the temperature T, their body's conductivity and their heat capacity rho c dx^d.
"""
from __future__ import annotations

import math
from functools import partial

import torch

from ..bodies import ROLES, Body, assemble, material_field
from ..materials import Fluid, Material, named
from .base import Scene
from .fluids import hydrostatic_tank
from .geometry import lattice, tank_walls


def _thermal_fields(x, body, bodies, dx, temperature):
    """The fields of bodies at rest: density from the material, volume dx^d, T, k and c."""
    rho = material_field(bodies, body, "rho0", x.dtype)
    return {"x": x, "v": torch.zeros_like(x), "rho": rho, "m": rho * dx ** x.shape[1], "T": temperature,
            **thermal_materials(bodies, body, dx ** x.shape[1], x.dtype)}


def thermal_materials(bodies, body, volume: float, dtype) -> dict:
    """The conduction fields of particles of `volume` from their bodies' materials: the conductivity
    k and the heat capacity rho c V (J/K)."""
    rho_c = material_field(bodies, body, "rho0", dtype) * material_field(bodies, body, "heat_capacity", dtype)
    return {"conductivity": material_field(bodies, body, "conductivity", dtype), "heat_capacity": rho_c * volume}


def effusivity(material: Material) -> float:
    """sqrt(k rho c): two semi-infinite bodies in contact meet at T_c = (e_a T_a + e_b T_b) / (e_a + e_b)."""
    return math.sqrt(material.conductivity * material.rho0 * material.heat_capacity)


def heat_slabs(dim: int = 1, dx: float = 0.001, length: float = 0.1, t_hot: float = 350.0, t_cold: float = 300.0,
               k_hot: float = 4.0, rho_c_hot: float = 1.0e6, k_cold: float = 1.0, rho_c_cold: float = 2.0e6,
               t_end: float | None = None, dtype=torch.float64, device=None) -> Scene:
    """Two solid slabs of different conductivity k and heat capacity rho c, each `length` long, at t_hot
    (x < 0) and t_cold (x > 0), brought into contact at t = 0; their outer ends are insulated. While
    both still behave as semi-infinite the contact stays at T_c = (e_h T_h + e_c T_c0) / (e_h + e_c)
    (e = sqrt(k rho c)) and each side follows an erf profile (torchsph.analytic.contact_temperature).
    In 2-D the slabs are 10 dx high and periodic along y. By default the run ends when the hot side's
    diffusion length 4 sqrt(alpha t) is half a slab (alpha = k / (rho c)). Density 1000 kg/m^3."""
    if dx <= 0:
        raise ValueError(f"scene heat_slabs: particle spacing dx must be positive, got {dx}")
    height = 10 * dx
    lo, hi = [0.0] * (dim - 1), [height] * (dim - 1)
    hot = Body("hot", "solid", Material(1000.0, k_hot, rho_c_hot / 1000.0, name="hot"))
    cold = Body("cold", "solid", Material(1000.0, k_cold, rho_c_cold / 1000.0, name="cold"))
    x, body, bodies = assemble([(lattice([-length] + lo, [0.0] + hi, dx, dtype, device), hot),
                                (lattice([0.0] + lo, [length] + hi, dx, dtype, device), cold)])
    temperature = torch.where(body == 0, t_hot, t_cold).to(dtype)
    alpha = max(k_hot / rho_c_hot, k_cold / rho_c_cold)
    return Scene(
        name="heat_slabs" if dim == 1 else f"heat_slabs_{dim}d", dx=dx,
        fields=_thermal_fields(x, body, bodies, dx, temperature), body=body, bodies=bodies,
        box_lo=[-length - dx] + lo, box_hi=[length + dx] + hi, periodic=[False] + [True] * (dim - 1),
        effects=("heat_conduction",), snapshot=("T", ROLES),
        physics={"g": [0.0] * dim},
        scales={"L": length, "T": length ** 2 / alpha, "t_hot": t_hot, "t_cold": t_cold},
        t_end=t_end if t_end is not None else (0.125 * length) ** 2 / alpha,
    )


heat_slabs_2d = partial(heat_slabs, dim=2)


def heat_square(dx: float = 0.0025, side: float = 0.1, t_initial: float = 350.0, t_wall: float = 300.0,
                conductivity: float = 1.0, rho_c: float = 1.0e6, wall_layers: int = 3,
                t_end: float | None = None, dtype=torch.float64, device=None) -> Scene:
    """A solid square of side L at t_initial inside walls held at t_wall (isothermal: the wall body holds
    T fixed) from t = 0. Its temperature follows the Fourier series of
    torchsph.analytic.square_cooling; by default the run ends at t = 0.05 L^2 / alpha, when the centre
    has fallen by about a third of the difference. Density 1000 kg/m^3."""
    if dx <= 0:
        raise ValueError(f"scene heat_square: particle spacing dx must be positive, got {dx}")
    material = Material(1000.0, conductivity, rho_c / 1000.0, name="square")
    square = Body("square", "solid", material)
    walls = Body("wall", "wall", material, fixed=("T",), boundary={"temperature": t_wall})
    x, body, bodies = assemble([(lattice([0.0, 0.0], [side, side], dx, dtype, device), square),
                                (tank_walls([side, side], dx, wall_layers, open_top=False, dtype=dtype,
                                            device=device), walls)])
    temperature = torch.where(body == 0, t_initial, t_wall).to(dtype)
    pad = (wall_layers + 1) * dx
    alpha = conductivity / rho_c
    return Scene(
        name="heat_square", dx=dx,
        fields=_thermal_fields(x, body, bodies, dx, temperature),
        body=body, bodies=bodies,
        box_lo=[-pad, -pad], box_hi=[side + pad, side + pad], periodic=[False, False],
        effects=("heat_conduction",), snapshot=("T", ROLES),
        physics={"g": [0.0, 0.0]},
        scales={"L": side, "T": side ** 2 / alpha, "t_initial": t_initial, "t_wall": t_wall},
        t_end=t_end if t_end is not None else 0.05 * side ** 2 / alpha,
    )


def heated_slab(dx: float = 0.001, length: float = 0.1, t_initial: float = 300.0, heat_flux: float = 1000.0,
                conductivity: float = 1.0, rho_c: float = 1.0e6, wall_layers: int = 3, t_end: float | None = None,
                dtype=torch.float64, device=None) -> Scene:
    """A solid slab [0, L] at t_initial heated through its face x = 0 by a constant heat flux q (W/m^2)
    from a heater wall (`wall_layers` layers behind the face, terms.conduction.HeatFluxWall); the far
    end is insulated. While the slab behaves as semi-infinite its temperature follows
    torchsph.analytic.flux_heating, and the heat it holds grows by q t per unit face area. By default the
    run ends when 4 sqrt(alpha t) is half the slab. Density 1000 kg/m^3 (1-D)."""
    if dx <= 0:
        raise ValueError(f"scene heated_slab: particle spacing dx must be positive, got {dx}")
    material = Material(1000.0, conductivity, rho_c / 1000.0, name="slab")
    slab = Body("slab", "solid", material)
    heater = Body("heater", "wall", material, fixed=("T",), boundary={"heat_flux": heat_flux})
    pad = wall_layers * dx
    x, body, bodies = assemble([(lattice([0.0], [length], dx, dtype, device), slab),
                                (lattice([-pad], [0.0], dx, dtype, device), heater)])
    fields = _thermal_fields(x, body, bodies, dx, torch.full_like(x[:, 0], t_initial))
    fields["wall_distance"] = (-x[:, 0]).clamp_min(0.0)  # the heater's depth behind the face
    alpha = conductivity / rho_c
    return Scene(
        name="heated_slab", dx=dx, fields=fields, body=body, bodies=bodies,
        box_lo=[-pad - dx], box_hi=[length + dx], periodic=[False],
        effects=("heat_conduction",), snapshot=("T", ROLES),
        physics={"g": [0.0]},
        scales={"L": length, "T": length ** 2 / alpha, "t_initial": t_initial, "heat_flux": heat_flux},
        t_end=t_end if t_end is not None else (0.125 * length) ** 2 / alpha,
    )


def heated_tank(dx: float = 0.05, depth: float = 1.0, width: float = 1.0, t_warm: float = 320.0,
                t_cold: float = 290.0, t_wall: float = 300.0, c0: float | None = None, wall_layers: int = 3,
                fluid_material: str = "water", wall_material: str = "steel", t_end: float | None = None,
                dtype=torch.float64, device=None) -> Scene:
    """The hydrostatic tank (fluids.hydrostatic_tank: a liquid of depth H at rest under gravity, open
    at the top) holding two bodies of it, the upper half warm and the lower half cold, in walls that
    conduct and start at t_wall. Conduction does not move the liquid (no buoyancy): the flow is the
    hydrostatic tank's, while heat flows between the layers and into the walls. The materials are
    named ones (conf/material): the liquid `fluid_material` (a fluid; water), the walls
    `wall_material` (steel, copper, aluminium, ...)."""
    liquid, solid = named(fluid_material), named(wall_material)
    if not isinstance(liquid, Fluid):
        raise ValueError(f"scene heated_tank: fluid_material={fluid_material!r} is not a fluid; choose a "
                         f"material of kind fluid (water)")
    if liquid.conductivity is None or solid.conductivity is None:
        raise ValueError(f"scene heated_tank: its materials must conduct heat; "
                         f"{(liquid if liquid.conductivity is None else solid).name} has no conductivity")
    tank = hydrostatic_tank(dx=dx, depth=depth, width=width, rho0=liquid.rho0, c0=c0,
                            wall_layers=wall_layers, t_end=t_end, dtype=dtype, device=device)
    tank.name = "heated_tank"
    # the same particles, the liquid split into two bodies of one material and the walls given theirs
    x = tank.fields["x"]
    fluid = tank.body == 0
    liquid = liquid.replace(c0=tank.bodies[0].material.c0)  # the tank's sound speed
    warm, cold = Body("warm_water", "fluid", liquid), Body("cold_water", "fluid", liquid)
    wall = Body("wall", "wall", solid)
    body = torch.where(fluid, torch.where(x[:, 1] >= 0.5 * depth, 0, 1), 2)
    bodies = (warm, cold, wall)
    tank.body, tank.bodies = body, bodies
    tank.fields["T"] = torch.stack([torch.tensor(t, dtype=x.dtype) for t in (t_warm, t_cold, t_wall)]).to(
        x.device)[body]
    tank.fields.update(thermal_materials(bodies, body, dx ** 2, x.dtype))
    tank.effects, tank.snapshot = tank.effects + ("heat_conduction",), ("T", ROLES)
    return tank


__all__ = ["heat_slabs", "heat_slabs_2d", "heat_square", "heated_slab", "heated_tank", "effusivity"]
