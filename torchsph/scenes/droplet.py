"""A square drop relaxing to a circle under surface tension (the square-drop test of PySPH's
square_droplet example, after Morris 2000 and Adami, Hu & Adams 2010): Laplace's law
p_in - p_out = sigma / R in 2-D."""
from __future__ import annotations

import math

import torch

from ..bodies import Body
from ..materials import Fluid
from .base import Scene
from .geometry import lattice


def droplet(dx: float = 0.025, length: float = 1.0, radius: float = 0.25, sigma: float = 1.0,
            rho0: float = 1.0, nu: float = 0.1, c0: float | None = None,
            background_pressure: float | None = None, t_end: float | None = None,
            dtype=torch.float64, device=None) -> Scene:
    """Two fluids of equal density rho0 and viscosity nu at rest on a lattice filling the periodic box
    [0, L]^2 (`length`); the particles inside a centred square carry colour 1, the others colour 0. The
    square holds k x k particles with k = round(sqrt(pi) R / dx), so its area is that of a circle of
    radius R (`radius`) up to one lattice row; scales["R"] is the radius of the circle with exactly
    the drop's area, k dx / sqrt(pi), which the Laplace jump uses.

    Surface tension sigma (N/m, the CSF model of terms.surface_tension) rounds the drop: the square's
    corners are mostly its n = 4 mode, which in the inviscid limit oscillates at
    omega^2 = n (n^2 - 1) sigma / ((rho_in + rho_out) R^3) (capillary modes of a 2-D column) and which
    the viscosity damps at a rate of order n^2 nu / R^2 (the default nu = 0.1 m^2/s, Ohnesorge number
    nu sqrt(rho0 / (sigma R)) = 0.2, damps it within a period). At rest the pressure inside exceeds
    the outside by sigma / R.

    The run starts at uniform density, so the compression that builds the jump launches sound waves
    across the periodic box (period L / c0) that the viscosity damps in about L^2 / (2 pi^2 nu)
    (amplitude rate nu k^2 / 2, k = 2 pi / L): average the pressure over a few periods to read the
    jump. c0 (null: 10 U, U = sqrt(sigma / (rho0 R)) the capillary speed) keeps the density jump
    ~1 %; the background pressure (null: 5 sigma / R) keeps the pressure positive outside the drop
    (the total mass is fixed, so the outside pressure falls as the inside one rises), against the
    tensile instability. Reference time: the capillary time T = sqrt(rho0 R^3 / sigma); t_end
    (null) is 8 T.
    """
    if dx <= 0:
        raise ValueError(f"scene droplet: particle spacing dx must be positive, got {dx}")
    if not 0 < radius < 0.5 * length:
        raise ValueError(f"scene droplet: radius must be in (0, length / 2) = (0, {0.5 * length}), got {radius}")
    if sigma <= 0:
        raise ValueError(f"scene droplet: surface tension sigma must be positive (N/m), got {sigma}")
    x = lattice([0.0, 0.0], [length, length], dx, dtype, device)
    k = max(1, round(math.sqrt(math.pi) * radius / dx))
    # the k lattice columns nearest the centre: |x - L/2| < k dx / 2 (half a spacing off the points)
    inside = ((x - 0.5 * length).abs() < 0.5 * k * dx + 1e-9 * dx).all(dim=-1)
    colour = inside.to(dtype)
    r_eff = k * dx / math.sqrt(math.pi)
    speed = math.sqrt(sigma / (rho0 * r_eff))  # capillary speed
    c0 = c0 or 10.0 * speed
    background = 5.0 * sigma / r_eff if background_pressure is None else background_pressure
    t_ref = math.sqrt(rho0 * r_eff ** 3 / sigma)
    rho = torch.full_like(x[:, 0], rho0)
    scales = {"L": length, "R": r_eff, "U": speed, "T": t_ref, "P": sigma / r_eff, "laplace_jump": sigma / r_eff,
              "sigma": sigma, "centre": 0.5 * length}
    if nu > 0:
        scales["T_viscous"] = r_eff ** 2 / nu
    return Scene(
        name="droplet", dx=dx,
        fields={"x": x, "v": torch.zeros_like(x), "rho": rho, "m": rho * dx ** 2, "colour": colour},
        body=torch.zeros(x.shape[0], dtype=torch.long, device=x.device),
        bodies=(Body("fluid", "fluid", Fluid(rho0, c0=c0, nu=nu, background_pressure=background)),),
        box_lo=[0.0, 0.0], box_hi=[length, length], periodic=[True, True],
        effects=("viscosity", "surface_tension"),
        physics={"g": [0.0, 0.0], "sigma": sigma},
        scales=scales,
        t_end=t_end if t_end is not None else 8.0 * t_ref,
        # measured: delta-SPH's density diffusion acts across the colour interface and lets the drop's
        # pressure creep about 5 % high by t = 0.5 s (tests/validation/test_surface_tension.py)
        unsuited={"delta_density_diffusion": "delta-SPH's density diffusion acts across the colour interface "
                  "and drifts the drop's pressure off Laplace's law; run the droplet with scheme=wcsph"},
    )
