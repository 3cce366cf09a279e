"""Compressible gas scenes: the Sod (1978) shock tube."""
from __future__ import annotations

import math

import torch

from .. import riemann
from ..eos import IdealGas
from ..bodies import WALL, Body, assemble
from ..materials import Fluid
from .base import Scene
from .geometry import lattice, wall_normals


def sod_shock_tube(dx: float = 1.0 / 800, length: float = 1.0, diaphragm: float = 0.5,
                   rho_left: float = 1.0, p_left: float = 1.0, rho_right: float = 0.125, p_right: float = 0.1,
                   gamma: float = 1.4, wall_layers: int = 8, t_end: float | None = None,
                   dtype=torch.float64, device=None) -> Scene:
    """Sod's shock tube (Sod 1978, J. Comput. Phys. 27): an ideal gas (gamma = 1.4) at rest in
    [0, length], (rho, p) = (1, 1) left of the diaphragm at x = 0.5 and (0.125, 0.1) right of it;
    to t = 0.2 a rarefaction runs left and a contact and a shock right (star state p* = 0.30313,
    u* = 0.92745). Dimensionless units.

    Particles lie on one lattice of spacing dx (dx is also the spacing on the left) and carry the
    mass m = rho dx of their side: equal spacing with a mass jump at the diaphragm, so the one
    constant smoothing length of the solver resolves both sides alike (equal masses would put 8
    times fewer particles on the right). Between the rarefaction and the contact the spacing grows
    to 2.35 dx, so the kernel must reach well beyond 3 dx: the quintic spline with h = 2.5 dx
    (support 7.5 dx) is what the validation uses (the Wendland kernel at 1.5 dx leaves wiggles in
    the rarefaction). The Riemann flux takes its pair volumes from the number density
    (`riemann_volume: number`, terms.riemann.NumberVolume), which follows the particle spacing
    through the shock. `wall_layers` layers of fixed wall particles close each end (they must cover
    the kernel support); the waves do not reach them before t = 0.2. Walls need the one-sided
    Riemann wall, so the scene runs with scheme riemann or riemann_first_order.
    """
    if dx <= 0:
        raise ValueError(f"scene sod_shock_tube: particle spacing dx must be positive, got {dx}")
    if not 0.0 < diaphragm < length:
        raise ValueError(f"scene sod_shock_tube: the diaphragm x = {diaphragm} must lie inside (0, {length})")
    gas = lattice([0.0], [length], dx, dtype, device)
    pad = wall_layers * dx
    left_wall = lattice([-pad], [0.0], dx, dtype, device)
    right_wall = lattice([length], [length + pad], dx, dtype, device)
    # the time step's sound speed c0: the largest sound speed of the exact solution (here the
    # shocked gas, c = 1.26), sampled over x/t in [-5, 5], wider than every wave of the problem
    rho_x, _, p_x = riemann.sample(torch.linspace(-5.0, 5.0, 4001, dtype=torch.float64),
                                   rho_left, 0.0, p_left, rho_right, 0.0, p_right, gamma)
    c0 = float(torch.sqrt(gamma * p_x / rho_x).max())
    air = Body("gas", "fluid", Fluid(rho_left, c0=c0, eos="ideal_gas", gamma=gamma, name="ideal_gas"))
    x, body, bodies = assemble([(gas, air), (left_wall, WALL), (right_wall, WALL)])
    left = x[:, 0] < diaphragm
    ones = torch.ones_like(x[:, 0])
    rho = torch.where(left, rho_left * ones, rho_right * ones)
    p = torch.where(left, p_left * ones, p_right * ones)
    eos = IdealGas(gamma)
    c_left = math.sqrt(gamma * p_left / rho_left)
    return Scene(
        name="sod_shock_tube", dx=dx,
        fields={"x": x, "v": torch.zeros_like(x), "rho": rho, "m": rho * dx, "e": eos.energy(rho, p),
                "wall_normal": wall_normals(x, [0.0], [length])},
        body=body, bodies=bodies,
        box_lo=[-pad - dx], box_hi=[length + pad + dx], periodic=[False],
        effects=("energy",),
        # pair volumes from the number density: they follow the particle spacing through the shock
        physics={"g": [0.0], "riemann_volume": "number"},
        scales={"L": length, "U": c_left, "T": length / c_left, "P": p_left},
        t_end=t_end if t_end is not None else 0.2,
    )
