"""A relaxed (glass-like) particle set for a periodic box: a lattice jittered at random and let settle
at rest under the transport velocity (Adami, Hu & Adams 2013), with its background pressure
p_b = rho0 c0^2 and a damping that takes the settling motion out. A flow started on it has no
lattice symmetry to break (see torchsph.terms.transport for why a lattice start bursts)."""
from __future__ import annotations

import math
from typing import Sequence

import torch

from ..bodies import Body
from ..materials import Fluid
from .base import Scene
from .geometry import lattice


def relaxed_lattice(lo: Sequence[float], hi: Sequence[float], dx: float, seed: int = 0, jitter: float = 0.25,
                    settle: float = 125.0, kernel: str = "wendland", dtype=torch.float64, device=None) -> torch.Tensor:
    """Positions (N, d) of `lattice(lo, hi, dx)`, each moved by a uniform random offset of up to
    jitter * dx per axis (from a torch.Generator seeded with `seed`: the global RNG is left alone, and
    the same seed gives the same set on any device), then relaxed in the box [lo, hi], periodic on
    every axis, by the scheme ``transport_velocity`` at rest: unit density and sound speed, uniform
    masses dx^d, background pressure rho0 c0^2, viscosity nu = c0 dx / 8, for `settle` acoustic times
    dx / c0, all the while with the velocities damped at the constant rate omega = 2 pi / (settle dx / c0)
    (a factor e^{-2 pi} over the settling; damped here, step by step, not by Solver.run's settling
    damping). The defaults are those of 0.5 L/U at c0 = 10 U and L/dx = 25: 2-4 s on one core there,
    8 s at L/dx = 50. The relaxation does not keep the jitter: it settles most of the way back towards
    a lattice (at L/dx = 20 the median offset from the sites is 0.07 dx, the number density even to
    0.12 %), but without its symmetry."""
    if dx <= 0:
        raise ValueError(f"relaxed_lattice: particle spacing dx must be positive, got {dx}")
    from ..solver import Solver  # here: the solver imports the scenes package

    x = lattice(lo, hi, dx, dtype=torch.float64)
    gen = torch.Generator().manual_seed(int(seed))
    lo_t, size = torch.tensor(lo, dtype=torch.float64), torch.tensor(hi, dtype=torch.float64) - torch.tensor(lo, dtype=torch.float64)
    x = lo_t + (x - lo_t + jitter * dx * (2.0 * torch.rand(x.shape, generator=gen, dtype=torch.float64) - 1.0)) % size
    x = x.to(dtype=dtype, device=device)
    n, dim = x.shape
    rest = Scene(
        name="relax", dx=dx,
        fields={"x": x, "v": torch.zeros_like(x), "rho": torch.ones_like(x[:, 0]),
                "m": torch.full_like(x[:, 0], dx ** dim)},
        body=torch.zeros(x.shape[0], dtype=torch.long, device=x.device),
        bodies=(Body("fluid", "fluid", Fluid(1.0, c0=1.0, nu=dx / 8.0)),),
        box_lo=list(lo), box_hi=list(hi), periodic=[True] * dim, effects=("viscosity",),
        physics={"g": [0.0] * dim, "transport_pressure": 1.0},
        scales={"L": 1.0, "U": 0.1}, t_end=settle * dx)
    solver = Solver(rest, scheme="transport_velocity", kernel=kernel, dtype=dtype, device=x.device)
    t_settle = settle * dx  # c0 = 1
    omega = 2.0 * math.pi / t_settle
    while solver.state.time < t_settle * (1.0 - 1e-12):  # step by step, damped here at a constant rate
        state = solver.run(t_settle, max_steps=solver.state.step + 1)
        solver.state = state.replace(fields={"v": state["v"] * math.exp(-omega * state.dt)})
    return solver.state["x"].clone()
