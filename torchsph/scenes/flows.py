"""Named viscous flows with analytic or reference solutions: the 2-D Taylor-Green vortex in a periodic box,
plane Poiseuille and Couette start-up between no-slip walls, the lid-driven cavity."""
from __future__ import annotations

import math

import torch

from ..eos import Tait
from ..bodies import WALL, Body, assemble
from ..materials import Fluid
from .base import Scene
from .geometry import lattice, tank_walls, wall_normals
from .relax import relaxed_lattice


def taylor_green(dx: float = 0.02, re: float = 100.0, length: float = 1.0, speed: float = 1.0,
                 rho0: float = 1.0, c0: float | None = None, background_pressure: float | None = None,
                 start: str = "lattice", relax_seed: int = 0, jitter: float = 0.0, t_end: float | None = None,
                 dtype=torch.float64, device=None) -> Scene:
    """Taylor-Green vortex, periodic in [0, L]^2 (Taylor & Green 1937):

        u = -U cos(k x) sin(k y),  v = U sin(k x) cos(k y),  p = -rho0 U^2 / 4 (cos(2 k x) + cos(2 k y)),  k = 2 pi / L,

    an exact Navier-Stokes solution decaying as exp(-2 nu k^2 t) (the pressure as exp(-4 nu k^2 t); it
    balances the convective term, grad p = -rho0 (u . grad) u), so the kinetic energy decays as
    exp(-16 pi^2 nu t / L^2) with nu = U L / Re.

    start: the particle set the fields are sampled on. "lattice" (default): the square lattice of
    spacing dx. "relaxed": that lattice jittered by 25 % of dx and relaxed at rest by the transport
    velocity (scenes.relax.relaxed_lattice, seeded by `relax_seed`, independent of the global RNG;
    2-4 s at L/dx = 25, 8 s at the default L/dx = 50, on one core). The flow deforms a lattice
    affinely, and on any lattice the transport velocity's background-pressure force vanishes by
    symmetry, so the scheme ``transport_velocity`` started on the lattice cannot act until the
    stretched lattice buckles near t = 0.15 L/U (a burst of the kinetic energy); from the relaxed
    start, with Adami's p_b = rho0 c0^2 (scheme.transport_pressure), it keeps within 5 % of the
    analytic decay to t = 0.3 L/U (tests/validation/test_taylor_green.py). Either way the
    masses are rho dx^2, rho the density of the analytic pressure at each particle.
    jitter: positions then moved by a uniform random offset of up to jitter * dx per axis (torch's
    global RNG, so the run's `seed` makes it reproducible); the velocities are the analytic field at the
    moved positions. The background pressure (default 5 rho0 U^2, twenty times the pressure amplitude)
    keeps the pressure positive, against the tensile instability."""
    if dx <= 0:
        raise ValueError(f"scene taylor_green: particle spacing dx must be positive, got {dx}")
    c0 = c0 or 10.0 * speed
    nu = speed * length / re
    k = 2.0 * math.pi / length
    if start == "lattice":
        x = lattice([0.0, 0.0], [length, length], dx, dtype, device)
    elif start == "relaxed":
        x = relaxed_lattice([0.0, 0.0], [length, length], dx, seed=relax_seed, dtype=dtype, device=device)
    else:
        raise ValueError(f"scene taylor_green: start={start!r}; allowed: lattice, relaxed")
    if jitter:
        x = (x + jitter * dx * (2.0 * torch.rand(x.shape, dtype=dtype, device=device) - 1.0)) % length
    cx, sx = torch.cos(k * x[:, 0]), torch.sin(k * x[:, 0])
    cy, sy = torch.cos(k * x[:, 1]), torch.sin(k * x[:, 1])
    v = speed * torch.stack([-cx * sy, sx * cy], dim=-1)
    p = -0.25 * rho0 * speed ** 2 * (torch.cos(2 * k * x[:, 0]) + torch.cos(2 * k * x[:, 1]))
    rho = Tait(rho0, c0).density(p)
    background = 5.0 * rho0 * speed ** 2 if background_pressure is None else background_pressure
    t_ref = length / speed
    return Scene(
        name="taylor_green", dx=dx,
        fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2},
        body=torch.zeros(x.shape[0], dtype=torch.long, device=x.device),
        bodies=(Body("fluid", "fluid", Fluid(rho0, c0=c0, nu=nu, background_pressure=background)),),
        box_lo=[0.0, 0.0], box_hi=[length, length], periodic=[True, True],
        effects=("viscosity",),
        physics={"g": [0.0, 0.0]},
        scales={"L": length, "U": speed, "T": t_ref, "P": rho0 * speed ** 2,
                "decay_rate": 16.0 * math.pi ** 2 * nu / length ** 2},
        t_end=t_end if t_end is not None else 2.0 * t_ref,
    )


def poiseuille(dx: float = 5e-5, width: float = 1e-3, length: float | None = None, force: float = 2e-4,
               nu: float = 1e-6, rho0: float = 1000.0, c0: float | None = None, wall_layers: int = 3,
               t_end: float | None = None, dtype=torch.float64, device=None) -> Scene:
    """Start-up of plane Poiseuille flow (Morris, Fox & Zhu 1997, JCP 136, section 4): fluid at rest
    between no-slip walls at y = 0 and y = L (`width`), periodic along x over `length` (null: 10 dx),
    driven from t = 0 by a body force F along x. The velocity tends to F / (2 nu) y (L - y), peak
    v_max = F L^2 / (8 nu); the start-up profile is the series of torchsph.analytic.poiseuille_startup.
    Defaults are Morris et al.'s: L = 1 mm, nu = 1e-6 m^2/s, F = 2e-4 m/s^2, rho0 = 1000 kg/m^3
    (v_max = 2.5e-5 m/s, Re = v_max L / nu = 0.025); c0 (null: 10 v_max) keeps density changes ~1 %."""
    if dx <= 0:
        raise ValueError(f"scene poiseuille: particle spacing dx must be positive, got {dx}")
    length = 10 * dx if length is None else length
    v_max = force * width ** 2 / (8.0 * nu)
    c0 = c0 or 10.0 * v_max
    pad = wall_layers * dx
    fluid = lattice([0.0, 0.0], [length, width], dx, dtype, device)
    walls = torch.cat([lattice([0.0, -pad], [length, 0.0], dx, dtype, device),
                       lattice([0.0, width], [length, width + pad], dx, dtype, device)])
    x, body, bodies = assemble([(fluid, Body("fluid", "fluid", Fluid(rho0, c0=c0, nu=nu))), (walls, WALL)])
    rho = torch.full_like(x[:, 0], rho0)
    t_ref = width ** 2 / nu
    return Scene(
        name="poiseuille", dx=dx,
        fields={"x": x, "v": torch.zeros_like(x), "rho": rho, "m": rho * dx ** 2,
                "wall_normal": wall_normals(x, [-math.inf, 0.0], [math.inf, width])},
        body=body, bodies=bodies,
        box_lo=[0.0, -pad - dx], box_hi=[length, width + pad + dx], periodic=[True, False],
        effects=("gravity", "viscosity"),
        physics={"g": [force, 0.0], "slip": "no_slip"},
        scales={"L": width, "U": v_max, "T": t_ref, "P": rho0 * v_max ** 2, "force": force, "nu": nu},
        t_end=t_end if t_end is not None else 0.5 * t_ref,
    )


def couette(dx: float = 5e-5, width: float = 1e-3, length: float | None = None, speed: float = 1.25e-5,
            nu: float = 1e-6, rho0: float = 1000.0, c0: float | None = None, wall_layers: int = 3,
            t_end: float | None = None, dtype=torch.float64, device=None) -> Scene:
    """Start-up of plane Couette flow (Morris, Fox & Zhu 1997, JCP 136, section 4): fluid at rest
    between no-slip walls at y = 0 and y = L (`width`), periodic along x over `length` (null: 10 dx);
    from t = 0 the upper plate slides along x at v0 (`speed`), the lower one stays at rest. The wall
    particles keep fixed positions; those of the upper plate carry v = (v0, 0), which the Adami no-slip
    ghost velocity 2 v_w - v~_w turns into a moving wall. The velocity tends to v0 y / L; the start-up
    profile is the series of torchsph.analytic.couette_startup. Defaults are Morris et al.'s: L = 1 mm,
    nu = 1e-6 m^2/s, v0 = 1.25e-5 m/s, rho0 = 1000 kg/m^3 (Re = v0 L / nu = 0.0125); c0 (null: 10 v0)."""
    if dx <= 0:
        raise ValueError(f"scene couette: particle spacing dx must be positive, got {dx}")
    length = 10 * dx if length is None else length
    c0 = c0 or 10.0 * speed
    pad = wall_layers * dx
    fluid = lattice([0.0, 0.0], [length, width], dx, dtype, device)
    lower = lattice([0.0, -pad], [length, 0.0], dx, dtype, device)
    upper = lattice([0.0, width], [length, width + pad], dx, dtype, device)
    water = Body("fluid", "fluid", Fluid(rho0, c0=c0, nu=nu))
    x, body, bodies = assemble([(fluid, water), (lower, WALL), (upper, Body("plate", "wall"))])
    v = torch.zeros_like(x)
    v[body == 2, 0] = speed  # the upper plate
    rho = torch.full_like(x[:, 0], rho0)
    t_ref = width ** 2 / nu
    return Scene(
        name="couette", dx=dx,
        fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2, "wall_normal": wall_normals(x, [-math.inf, 0.0], [math.inf, width])},
        body=body, bodies=bodies,
        box_lo=[0.0, -pad - dx], box_hi=[length, width + pad + dx], periodic=[True, False],
        effects=("viscosity",),
        physics={"g": [0.0, 0.0], "slip": "no_slip"},
        scales={"L": width, "U": speed, "T": t_ref, "P": rho0 * speed ** 2, "nu": nu},
        t_end=t_end if t_end is not None else 0.5 * t_ref,
    )


def lid_driven_cavity(dx: float = 0.02, length: float = 1.0, speed: float = 1.0, re: float = 100.0,
                      rho0: float = 1.0, c0: float | None = None, background_pressure: float | None = None,
                      wall_layers: int = 3, t_end: float | None = None, dtype=torch.float64,
                      device=None) -> Scene:
    """Lid-driven square cavity (Ghia, Ghia & Shin 1982, JCP 48): fluid at rest in [0, L]^2 inside
    no-slip walls, no gravity; from t = 0 the lid (the wall particles above y = L, the corners included,
    as in PySPH's cavity example) carries v = (U, 0) while the side and bottom walls stay at rest. The
    wall particles keep fixed positions; the Adami no-slip ghost velocity 2 v_w - v~_w makes the lid
    slide. nu = U L / Re; c0 (null: 10 U). The kinetic energy levels off after about 8 L / U; compare the
    centreline profiles with Ghia et al.'s (torchsph.reference.ghia_1982_re100, Re = 100). The background
    pressure (Pa; null: rho0 U^2, 1 % of rho0 c0^2) keeps the pressure positive in the low-pressure
    corner under the lid's upstream end, against the tensile instability."""
    if dx <= 0:
        raise ValueError(f"scene lid_driven_cavity: particle spacing dx must be positive, got {dx}")
    c0 = c0 or 10.0 * speed
    nu = speed * length / re
    fluid = lattice([0.0, 0.0], [length, length], dx, dtype, device)
    walls = tank_walls([length, length], dx, wall_layers, open_top=False, dtype=dtype, device=device)
    background = rho0 * speed ** 2 if background_pressure is None else background_pressure
    water = Body("fluid", "fluid", Fluid(rho0, c0=c0, nu=nu, background_pressure=background))
    x, body, bodies = assemble([(fluid, water), (walls, WALL)])
    lid = (body == 1) & (x[:, 1] > length)
    body, bodies = torch.where(lid, 2, body), bodies + (Body("lid", "wall"),)
    v = torch.zeros_like(x)
    v[:, 0] = torch.where(lid, speed, 0.0)
    rho = torch.full_like(x[:, 0], rho0)
    pad = wall_layers * dx
    t_ref = length / speed
    return Scene(
        name="lid_driven_cavity", dx=dx,
        fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2,
                "wall_normal": wall_normals(x, [0.0, 0.0], [length, length])},
        body=body, bodies=bodies,
        box_lo=[-pad - dx, -pad - dx], box_hi=[length + pad + dx, length + pad + dx], periodic=[False, False],
        effects=("viscosity",),
        physics={"g": [0.0, 0.0], "slip": "no_slip"},
        scales={"L": length, "U": speed, "T": t_ref, "P": rho0 * speed ** 2, "nu": nu, "re": re},
        t_end=t_end if t_end is not None else 10.0 * t_ref,
    )
