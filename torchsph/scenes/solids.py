"""Elastic solid scenes (updated-Lagrangian SPH, terms.solids); they run with scheme=solid."""
from __future__ import annotations

import math
from functools import partial
from pathlib import Path

import torch

from ..analytic import cantilever_deflection, cantilever_mode, plate_period
from ..bodies import FORMULATIONS, Body, assemble
from ..hooks import Hook
from ..materials import ElasticPlasticSolid, ElasticSolid, named, names
from ..schemes import SCHEMES
from ..state import State
from .base import Scene
from .geometry import lattice

# the effects of the fluid schemes, which a scene of solids only refuses (its numerics are scheme=solid's)
FLUIDS_ONLY = {e: "the scene is a solid; its numerical effects come with scheme=solid (or solid_plain, without "
               "the artificial stress)" for name, effects in SCHEMES.items() if not name.startswith("solid")
               for e in effects}


def _check_formulation(scene: str, formulation: str) -> None:
    if formulation not in FORMULATIONS:
        raise ValueError(f"scene {scene}: formulation must be one of {', '.join(FORMULATIONS)} (updated- or "
                         f"total-Lagrangian SPH), got {formulation!r}")


def _clamped_plate(scene: str, dx, length, thickness, rho0, youngs_modulus, poisson_ratio, clamp_layers, formulation,
                   dtype, device):
    """(x, body, bodies, material) of a plate (plane strain) from x = 0 to `length`, `thickness` thick, and
    its clamp: `clamp_layers` columns at x < 0 that hold v = 0 and are bonded to the plate as one piece."""
    if dx <= 0:
        raise ValueError(f"scene {scene}: particle spacing dx must be positive, got {dx}")
    if thickness < 2 * dx:
        raise ValueError(f"scene {scene}: the plate is {thickness:g} m thick, less than two particles "
                         f"of dx = {dx:g} m; choose dx <= {thickness / 2:g}")
    _check_formulation(scene, formulation)
    material = ElasticSolid(rho0, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio, name="plate")
    plate = Body("plate", "solid", material, moves=True, formulation=formulation)
    clamp = Body("clamp", "solid", material, fixed=("v",), moves=False, formulation=formulation, bonds=("plate",))
    half = 0.5 * thickness
    x, body, bodies = assemble([(lattice([0.0, -half], [length, half], dx, dtype, device), plate),
                                (lattice([-clamp_layers * dx, -half], [0.0, half], dx, dtype, device), clamp)])
    return x, body, bodies, material


class TipDeflection(Hook):
    """The tip's deflection every step (the particle nearest the free end's mid-line), written at the
    end as tip.csv and drawn as tip.png beside the thin-plate period; `period()` measures the period
    from its zero crossings."""

    def __init__(self, scene: Scene):
        x = scene.fields["x"]
        plate = scene.body == scene.bodies.index(next(b for b in scene.bodies if b.name == "plate"))
        far = torch.where(plate, x[:, 0], -math.inf)
        tip = torch.where(far >= far.max() - 1e-9 * scene.dx, -(x[:, 1]).abs(), -math.inf)
        self.index = int(tip.argmax())
        self.y0 = float(x[self.index, 1])
        self.theory = scene.scales["T"]
        self.times: list[float] = [0.0]
        self._deflections: list[torch.Tensor] = [torch.zeros((), dtype=torch.float64)]

    def on_step(self, state: State, dt: float) -> State:
        self.times.append(state.time)  # tensors kept as they are: no device sync per step
        self._deflections.append(state["x"][self.index, 1].detach() - self.y0)
        return state

    @property
    def deflections(self) -> list[float]:
        return torch.stack([d.to("cpu", torch.float64) for d in self._deflections]).tolist()

    def period(self) -> float:
        return oscillation_period(self.times, self.deflections)

    def summary(self) -> dict:
        period = None if math.isnan(self.period()) else self.period()  # None before the tip's first crossing
        return {"tip_period_s": period, "theory_period_s": self.theory,
                "period_over_theory": None if period is None else period / self.theory}

    def finish(self, out_dir: Path, plots: bool) -> None:
        import numpy as np

        np.savetxt(out_dir / "tip.csv", np.column_stack([self.times, self.deflections]), delimiter=",",
                   header="time_s,tip_deflection_m", comments="")
        if plots and len(self.times) > 1:
            from .. import plots as plotting
            plotting.tip_png(self.times, self.deflections, self.period(), self.theory, out_dir / "tip.png")


def oscillation_period(times, values) -> float:
    """The period of an oscillation that starts at 0 at t = times[0]: its zero crossings (linearly
    interpolated) fall at T/2, T, 3T/2, ..., so T = 2 t_k / k at the last, k-th crossing; nan before the
    first crossing."""
    t = torch.as_tensor(times, dtype=torch.float64)
    y = torch.as_tensor(values, dtype=torch.float64)
    if t.numel() < 3:
        return math.nan
    a, b = y[1:-1], y[2:]
    k = torch.nonzero((a * b < 0) | ((b == 0) & (a != 0))).flatten() + 1
    if k.numel() == 0:
        return math.nan
    last = k[-1]
    at = t[last] + (t[last + 1] - t[last]) * y[last] / (y[last] - y[last + 1])
    return float(2.0 * (at - t[0]) / k.numel())


def oscillating_plate(dx: float = 0.002, length: float = 0.2, thickness: float = 0.02, rho0: float = 1000.0,
                      youngs_modulus: float = 2.0e6, poisson_ratio: float = 0.3975, tip_speed: float = 0.001,
                      clamp_layers: int = 4, periods: float = 2.25, t_end: float | None = None,
                      formulation: str = "ul", dtype=torch.float64, device=None) -> Scene:
    """A plate (2-D, plane strain) of `length` L and `thickness` H clamped at x = 0 and set vibrating in
    its first bending mode (Gray, Monaghan & Swift 2001, section 4.2): v_y = V_f c0 F(x) / F(L) with F the
    cantilever's first mode (kL = 1.875, analytic.cantilever_mode), V_f = tip_speed and c0 = sqrt(K /
    rho0). The default V_f = 0.001 keeps the plate where thin-plate theory holds (tip amplitude 1.2 % of L,
    largest strain 0.2 %); at V_f = 0.01 (11 % of L, 2 % strain) the plate in tension
    goes unstable without the artificial stress (scheme=solid), which itself softens it (README, Validation).
    The clamp is `clamp_layers` columns of the plate at x < 0 that hold their velocity at zero
    (bodies.Body.fixed) while they take part in the stress. Thin-plate theory gives the period
    T = 2 pi / omega, omega^2 = E H^2 k^4 / (12 rho0 (1 - nu^2)) (analytic.plate_period; 0.254 s for the
    defaults); by default the run lasts `periods` of it. The tip's deflection is written as tip.csv.
    formulation: "ul" (updated-Lagrangian, terms.solids) or "tl" (total-Lagrangian, terms.total_lagrangian)
    for the plate and its clamp."""
    x, body, bodies, material = _clamped_plate("oscillating_plate", dx, length, thickness, rho0, youngs_modulus,
                                               poisson_ratio, clamp_layers, formulation, dtype, device)
    v = torch.zeros_like(x)
    shape = cantilever_mode(x[:, 0].clamp_min(0.0), length) / cantilever_mode(torch.tensor(length, dtype=dtype), length)
    v[:, 1] = torch.where(body == 0, tip_speed * material.c0 * shape, 0.0)
    n = x.shape[0]
    rho = torch.full((n,), rho0, dtype=dtype, device=x.device)
    period = plate_period(length, thickness, rho0, youngs_modulus, poisson_ratio)
    reach = length + 2 * clamp_layers * dx
    return Scene(
        name="oscillating_plate", dx=dx,
        fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2},
        body=body, bodies=bodies, box_lo=[-reach, -reach], box_hi=[reach, reach], periodic=[False, False],
        effects=("solid_mechanics",), physics={"g": [0.0, 0.0]},
        scales={"L": length, "T": period, "U": tip_speed * material.c0},
        t_end=t_end if t_end is not None else periods * period,
        unsuited=FLUIDS_ONLY, hooks=(TipDeflection,), snapshot=("p", ("solid",)),
    )


class StaticTip(Hook):
    """Dynamic relaxation to the static state under a load: every step the velocities are damped by
    exp(-c dt), c = 2 omega_1 (critical for the first bending mode, omega_1 = 2 pi / T), which leaves the
    static solution as it is; the tip's deflection (the mean of the loaded column) is recorded every step,
    written as tip.csv, and reported against Euler-Bernoulli's and Timoshenko's deflections."""

    def __init__(self, scene: Scene):
        self.loaded = torch.nonzero((scene.fields["a_ext"] != 0).any(-1)).flatten()
        self.y0 = float(scene.fields["x"][self.loaded, 1].mean())
        self.rate = 2.0 * (2.0 * math.pi / scene.scales["T"])
        self.theory, self.timoshenko = scene.scales["deflection"], scene.scales["deflection_timoshenko"]
        self.times: list[float] = [0.0]
        self._deflections: list[torch.Tensor] = [torch.zeros((), dtype=torch.float64)]

    def on_step(self, state: State, dt: float) -> State:
        self.times.append(state.time)
        self._deflections.append(state["x"][self.loaded, 1].detach().mean() - self.y0)
        return state.replace(fields={"v": state["v"] * math.exp(-self.rate * dt)})

    @property
    def deflection(self) -> float:
        return float(self._deflections[-1])

    def summary(self) -> dict:
        return {"tip_deflection_m": self.deflection, "euler_bernoulli_m": self.theory,
                "deflection_over_euler_bernoulli": self.deflection / self.theory,
                "deflection_over_timoshenko": self.deflection / self.timoshenko}

    def finish(self, out_dir: Path, plots: bool) -> None:
        import numpy as np

        values = torch.stack([d.to("cpu", torch.float64) for d in self._deflections]).numpy()
        np.savetxt(out_dir / "tip.csv", np.column_stack([self.times, values]), delimiter=",",
                   header="time_s,tip_deflection_m", comments="")


def cantilever(dx: float = 0.002, length: float = 0.2, thickness: float = 0.02, rho0: float = 1000.0,
               youngs_modulus: float = 2.0e6, poisson_ratio: float = 0.3975, load: float = 1.0,
               clamp_layers: int = 4, periods: float = 2.0, t_end: float | None = None, formulation: str = "tl",
               dtype=torch.float64, device=None) -> Scene:
    """The oscillating plate's plate (2-D, plane strain, L = 0.2 m, H = 0.02 m, clamped at x = 0 by
    `clamp_layers` columns) under a static tip load of `load` P (N per metre of depth) spread over its
    tip column (the effect external_force, a_ext = P / (n m)), relaxed to rest by critical damping of its
    first mode (StaticTip) over `periods` of it. Euler-Bernoulli gives delta = P a^3 / (3 E' I) at the
    load's position a (analytic.cantilever_deflection: 1.6 mm, 0.8 % of L, for the defaults); shear adds
    Timoshenko's 1.0 %. formulation: "tl" (total-Lagrangian, the default) or "ul"."""
    x, body, bodies, _ = _clamped_plate("cantilever", dx, length, thickness, rho0, youngs_modulus, poisson_ratio,
                                        clamp_layers, formulation, dtype, device)
    n = x.shape[0]
    rho = torch.full((n,), rho0, dtype=dtype, device=x.device)
    m = rho * dx ** 2
    tip = (body == 0) & (x[:, 0] >= x[body == 0, 0].max() - 1e-9 * dx)
    a_ext = torch.zeros_like(x)
    a_ext[:, 1] = torch.where(tip, -load / (int(tip.sum()) * m), 0.0)
    at = float(x[tip, 0].max())
    period = plate_period(length, thickness, rho0, youngs_modulus, poisson_ratio)
    deflection = -cantilever_deflection(load, at, thickness, youngs_modulus, poisson_ratio)
    reach = length + 2 * clamp_layers * dx
    return Scene(
        name="cantilever", dx=dx, fields={"x": x, "v": torch.zeros_like(x), "rho": rho, "m": m, "a_ext": a_ext},
        body=body, bodies=bodies, box_lo=[-reach, -reach], box_hi=[reach, reach], periodic=[False, False],
        effects=("solid_mechanics", "external_force"), physics={"g": [0.0, 0.0]},
        scales={"L": length, "T": period, "U": abs(deflection) / period, "deflection": deflection,
                "deflection_timoshenko": -cantilever_deflection(load, at, thickness, youngs_modulus, poisson_ratio,
                                                                shear=True)},
        t_end=t_end if t_end is not None else periods * period,
        unsuited=FLUIDS_ONLY, hooks=(StaticTip,), snapshot=("p", ("solid",)),
    )


class InterfaceStress(Hook):
    """The normal stress sigma_xx = -p + S_xx at the impact face every step (the mean over the particles
    beside x = 0), written at the end as contact.csv; `pulse()` gives the plateau and the pulse's length.
    Total-Lagrangian bars meet through the penalty contact, and the particles at a loaded surface see half
    a kernel (their stress is 16 % low at the face, exact 7 dx in): there the face stress is the contact
    force per area, the rate of the bar's momentum over its cross-section, d(sum m v_x)/dt / A."""

    def __init__(self, scene: Scene):
        self.index = torch.nonzero(scene.fields["x"][:, 0].abs() < scene.dx).flatten()  # the columns beside x = 0
        self.by_contact = scene.bodies[0].formulation == "tl"
        self.bar = scene.body == 0
        m = scene.fields["m"][self.bar]
        self.area = float(m.sum()) / (scene.bodies[0].material.rho0 * scene.scales["L"])  # the bar's cross-section
        self._momentum = (m * scene.fields["v"][self.bar, 0]).sum()
        self.times: list[float] = [0.0]
        self._stresses: list[torch.Tensor] = [torch.zeros((), dtype=torch.float64)]

    def on_step(self, state: State, dt: float) -> State:
        if self.by_contact:  # total-Lagrangian: the contact force per area
            momentum = (state["m"][self.bar] * state["v"][self.bar, 0]).sum().detach()
            sigma = (momentum - self._momentum.to(momentum)) / (dt * self.area)
            self._momentum = momentum
        else:
            sigma = state["S"][self.index, 0, 0] - state["p"][self.index]
        self.times.append(state.time)  # tensors kept as they are: no device sync per step
        self._stresses.append(sigma.mean().detach())
        return state

    @property
    def stresses(self) -> list[float]:
        return torch.stack([s.to("cpu", torch.float64) for s in self._stresses]).tolist()

    def pulse(self, window: tuple[float, float]) -> tuple[float, float]:
        """(the mean stress over the time window, the pulse's length between the half-plateau crossings)."""
        t = torch.as_tensor(self.times, dtype=torch.float64)
        s = torch.as_tensor(self.stresses, dtype=torch.float64)
        inside = (t >= window[0]) & (t <= window[1])
        plateau = float(s[inside].mean())
        half = s < 0.5 * plateau if plateau < 0 else s > 0.5 * plateau
        k = torch.nonzero(half).flatten()
        if k.numel() == 0:
            return plateau, math.nan
        first, last = int(k[0]), int(k[-1])
        # linear interpolation of the half-plateau crossings at both ends
        def at(i, j):
            return float(t[i] + (t[j] - t[i]) * (0.5 * plateau - s[i]) / (s[j] - s[i]))
        end = at(last, last + 1) if last + 1 < t.numel() else math.nan
        return plateau, end - at(first - 1, first)

    def finish(self, out_dir: Path, plots: bool) -> None:
        import numpy as np

        np.savetxt(out_dir / "contact.csv", np.column_stack([self.times, self.stresses]), delimiter=",",
                   header="time_s,contact_stress_Pa", comments="")


def bar_impact(dim: int = 1, dx: float = 0.001, length: float = 0.1, width: float = 0.01, rho0: float = 7850.0, youngs_modulus: float = 200.0e9,
               poisson_ratio: float = 0.0, yield_stress: float | None = None, hardening_modulus: float = 0.0,
               hugoniot_slope: float = 0.0, gruneisen: float = 0.0, speed: float = 10.0, material: str | None = None,
               t_end: float | None = None, formulation: str = "ul", dtype=torch.float64, device=None) -> Scene:
    """A bar of `length` L hitting a rigid frictionless wall at `speed` v: 1-D (uniaxial strain) or 2-D
    (plane strain, `width` across, free sides; with poisson_ratio 0 its wave is the 1-D one). The wall is
    the bar's mirror image: a second bar moving at -v from x = 0, so that the face x = 0 is a plane of
    symmetry (exact while they touch). Elastic (yield_stress None): the face carries sigma = -rho0 c v
    for the contact time 2 L / c, c = sqrt((K + 4 G / 3) / rho0) (= sqrt(E / rho0) with poisson_ratio 0, the
    default). With a yield stress (materials.ElasticPlasticSolid, effect plasticity) the wave splits into
    an elastic precursor of the Hugoniot elastic limit sigma_HEL = sigma_y (1 - nu) / (1 - 2 nu) and a
    slower plastic wave (analytic.bar_impact_stress). A Hugoniot slope s (and Grueneisen gamma0) makes the
    pressure Mie-Grueneisen's (review eqs. 34-36), with the solid's energy equation: a strong shock then
    loads the face to the Hugoniot pressure rho0 (c0 + s v) v. `material` names a solid of conf/material (steel,
    copper, aluminium, rubber) in place of the constants. The face's stress is written as contact.csv. By
    default the run ends at 2.5 L / c. formulation="tl" makes both bars total-Lagrangian (a yielding one
    hypoelastic-plastic in the reference frame, terms.total_lagrangian); they then meet through the
    penalty contact (effect contact) instead of the stress across the face."""
    if dx <= 0:
        raise ValueError(f"scene bar_impact: particle spacing dx must be positive, got {dx}")
    _check_formulation("bar_impact", formulation)
    if material is not None:
        material = named(material)
        if not isinstance(material, ElasticSolid):
            solids = [n for n in names() if isinstance(named(n), ElasticSolid)]
            raise ValueError(f"scene bar_impact: material={material.name!r} is not a solid; the named solids are "
                             f"{', '.join(solids)}")
        yield_stress = getattr(material, "yield_stress", None)
    else:
        shock = {"hugoniot_slope": hugoniot_slope, "gruneisen": gruneisen}
        if yield_stress is None:
            material = ElasticSolid(rho0, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio, name="bar", **shock)
        else:
            material = ElasticPlasticSolid(rho0, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio,
                                           yield_stress=yield_stress, hardening_modulus=hardening_modulus, name="bar",
                                           **shock)
    bar = Body("bar", "solid", material, moves=True, formulation=formulation)
    mirror = Body("mirror", "solid", material, moves=True, formulation=formulation)
    across = [[], []] if dim == 1 else [[-0.5 * width], [0.5 * width]]
    x, body, bodies = assemble([(lattice([-length] + across[0], [0.0] + across[1], dx, dtype, device), bar),
                                (lattice([0.0] + across[0], [length] + across[1], dx, dtype, device), mirror)])
    v = torch.zeros_like(x)
    v[:, 0] = torch.where(body == 0, speed, -speed)
    rho = torch.full((x.shape[0],), material.rho0, dtype=dtype, device=x.device)
    c = material.wave_speed
    return Scene(
        name="bar_impact" if dim == 1 else f"bar_impact_{dim}d", dx=dx,
        fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** dim,
                "T": torch.full_like(rho, getattr(material, "room_temperature", 298.0)), "e": torch.zeros_like(rho)},
        body=body, bodies=bodies, box_lo=[-2 * length] * dim, box_hi=[2 * length] * dim, periodic=[False] * dim,
        effects=("solid_mechanics",) + (("plasticity",) if yield_stress is not None else ())
        + (("contact",) if formulation == "tl" else ()),
        physics={"g": [0.0] * dim}, scales={"L": length, "T": length / c, "U": speed},
        t_end=t_end if t_end is not None else 2.5 * length / c,
        unsuited=FLUIDS_ONLY, hooks=(InterfaceStress,), snapshot=("p", ("solid",)),
    )


bar_impact_2d = partial(bar_impact, dim=2)


class TensionWave(Hook):
    """The periodic bar under tension (scene bar_tension), every step: the standing wave's amplitude A(t)
    (the velocity points' velocity projected on sin(k x0), k = 2 pi / L, x0 their initial places), the
    rest of the velocity (rms of v - A sin(k x0): what the tensile instability grows), and the closest
    and farthest neighbours' spacing over dx. Written as tension.csv and drawn as tension.png; `period()`
    measures the wave's period from the crossings of A, `summary()` gives it beside L / c."""

    def __init__(self, scene: Scene):
        bar = scene.body == scene.bodies.index(next(b for b in scene.bodies if b.name == "bar"))
        self.index = torch.nonzero(bar).flatten()
        x0 = scene.fields["x"][self.index, 0]
        self.order = torch.argsort(x0)  # neighbours along the bar, as they start
        self.mode = torch.sin(2.0 * math.pi * x0 / scene.scales["L"])
        self.dx, self.length, self.theory = scene.dx, scene.scales["L"], scene.scales["T"]
        self.times: list[float] = []
        self._rows: list[torch.Tensor] = []
        self._record(scene.fields["x"], scene.fields["v"], 0.0)

    def _record(self, x, v, time):
        vx, xs = v[self.index, 0], x[self.index, 0][self.order]
        amplitude = (vx * self.mode).sum() / self.mode.square().sum()
        rest = (vx - amplitude * self.mode).square().mean().sqrt()
        gaps = torch.remainder(torch.diff(xs, append=xs[:1] + self.length), self.length) / self.dx
        self.times.append(time)  # tensors kept as they are: no device sync per step
        self._rows.append(torch.stack([amplitude, rest, gaps.min(), gaps.max()]).detach())

    def on_step(self, state: State, dt: float) -> State:
        self._record(state["x"], state["v"], state.time)
        return state

    @property
    def rows(self) -> list[list[float]]:
        return torch.stack([r.to("cpu", torch.float64) for r in self._rows]).tolist()

    def period(self) -> float:
        """From the crossings of A(t) = A0 cos(2 pi t / T): T = 2 (t_last - t_first) / (crossings - 1); nan
        before two crossings."""
        a = torch.tensor([r[0] for r in self.rows], dtype=torch.float64)
        t = torch.tensor(self.times, dtype=torch.float64)
        k = torch.nonzero(a[:-1] * a[1:] < 0).flatten()
        if k.numel() < 2:
            return math.nan
        at = t[k] + (t[k + 1] - t[k]) * a[k] / (a[k] - a[k + 1])
        return float(2.0 * (at[-1] - at[0]) / (k.numel() - 1))

    def summary(self) -> dict:
        rows = self.rows
        return {"wave_period_s": self.period(), "theory_period_s": self.theory,
                "rest_growth": max(r[1] for r in rows) / max(rows[0][1], 1e-300),
                "closest_spacing_dx": min(r[2] for r in rows), "farthest_spacing_dx": max(r[3] for r in rows)}

    def finish(self, out_dir: Path, plots: bool) -> None:
        import numpy as np

        np.savetxt(out_dir / "tension.csv", np.column_stack([self.times, np.asarray(self.rows)]), delimiter=",",
                   header="time_s,wave_amplitude_m_s,rest_rms_m_s,closest_spacing_dx,farthest_spacing_dx",
                   comments="")
        if plots and len(self.times) > 1:
            from .. import plots as plotting
            plotting.tension_png(self.times, self.rows, self.theory, out_dir / "tension.png")


def bar_tension(dx: float = 0.001, length: float = 0.1, rho0: float = 7850.0, youngs_modulus: float = 200.0e9,
                poisson_ratio: float = 0.0, strain: float = 1.0e-3, amplitude: float = 1.0, noise: float = 1.0e-3,
                stress_points: bool = False, periods: float = 10.0, seed: int = 0, t_end: float | None = None,
                dtype=torch.float64, device=None) -> Scene:
    """A 1-D bar under tension, periodic over its `length` L (an infinite bar, the setting of Swegle, Hicks &
    Attaway 1995's analysis): stretched by `strain` eps (rho = rho0 / (1 + eps), p and S of uniaxial strain,
    sigma = (K + 4 G / 3) eps / (1 + eps), 200 MPa for the defaults), with a standing wave v = `amplitude`
    sin(2 pi x / L) and, on every particle, a random velocity of `noise` times the amplitude. The wave is
    elastic and keeps its shape with period T = L / c, c = sqrt((K rho / rho0 + 4 G / 3) / rho) (the
    bar's own wave speed under its prestrain). Collocated SPH is unstable in tension where the kernel's
    second derivative is positive at the neighbours (the tensile instability): the noise grows and the
    particles clump. `stress_points`: the stress is carried by points midway between the particles
    (terms.stress_points, Dyka & Ingel 1995), which holds the noise down (at dx = 1 mm to what the bar
    shows in compression; tests/validation/test_bar_tension.py has the figures). The wave, the rest of the velocity and the
    spacing are written as tension.csv (scenes.solids.TensionWave); by default the run lasts `periods` T,
    without artificial viscosity (scheme.solid_alpha=null takes the scene's 0)."""
    if dx <= 0 or length < 4 * dx:
        raise ValueError(f"scene bar_tension: dx = {dx:g} m must be positive and fit at least 4 particles in the "
                         f"length {length:g} m")
    if abs(length / dx - round(length / dx)) > 1e-6:
        raise ValueError(f"scene bar_tension: the periodic bar needs a whole number of particles, but length / dx "
                         f"= {length / dx:.6g}; choose dx = length / {max(4, round(length / dx))}")
    if not -0.1 < strain < 0.1:
        raise ValueError(f"scene bar_tension: strain = {strain:g} is not small (|strain| < 0.1): the stress is "
                         f"linear elastic")
    material = ElasticSolid(rho0, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio, name="bar")
    # with stress points the particles' density comes from them (terms.stress_points.VelocityPointDensity)
    bar = Body("bar", "solid", material, moves=True, fixed=("rho",) if stress_points else ())
    parts = [(lattice([0.0], [length], dx, dtype, device), bar)]
    if stress_points:
        parts.append((lattice([0.0], [length], dx, dtype, device) - 0.5 * dx, Body("bar_stress", "stress_point",
                                                                                  material, moves=True)))
    x, body, bodies = assemble(parts)
    x = torch.remainder(x, length)
    rho = torch.full((x.shape[0],), rho0 / (1.0 + strain), dtype=dtype, device=x.device)
    K, G = material.bulk_modulus, material.shear_modulus
    S = torch.full((x.shape[0], 1, 1), 4.0 * G / 3.0 * strain / (1.0 + strain), dtype=dtype, device=x.device)
    if stress_points:  # the stress is the stress points' alone
        S = torch.where((body == 1)[:, None, None], S, 0.0)
    generator = torch.Generator().manual_seed(seed)
    jitter = (2.0 * torch.rand(x.shape[0], generator=generator, dtype=dtype) - 1.0).to(x.device)
    v = (amplitude * (torch.sin(2.0 * math.pi * x[:, 0] / length) + noise * jitter)).unsqueeze(-1)
    density = rho0 / (1.0 + strain)
    c = math.sqrt((K * density / rho0 + 4.0 * G / 3.0) / density)
    return Scene(
        name="bar_tension", dx=dx,
        fields={"x": x, "v": v, "rho": rho, "m": rho * dx, "S": S},
        body=body, bodies=bodies, box_lo=[0.0], box_hi=[length], periodic=[True],
        effects=("solid_mechanics",) + (("stress_points",) if stress_points else ()),
        # no artificial viscosity by default: the wave is elastic and nothing damps what grows from the noise
        physics={"g": [0.0], "solid_alpha": 0.0}, scales={"L": length, "T": length / c, "U": amplitude},
        t_end=t_end if t_end is not None else periods * length / c,
        unsuited=FLUIDS_ONLY, hooks=(TensionWave,), snapshot=("p", ("solid",)),
    )


def rubber_rings(dx: float = 0.001, inner_radius: float = 0.03, outer_radius: float = 0.04, gap: float = 0.002,
                 rho0: float = 1000.0, youngs_modulus: float = 1.0e7, poisson_ratio: float = 0.3975,
                 speed: float = 0.059, t_end: float | None = None, formulation: str = "ul", dtype=torch.float64,
                 device=None) -> Scene:
    """Two elastic rings (2-D, plane strain) driven into each other (Gray, Monaghan & Swift 2001, section
    4.3; Swegle et al. 1995): inner radius 0.03 m, outer 0.04 m, E = 1e7 Pa, nu = 0.3975, each moving at
    `speed` c0 (c0 = sqrt(K / rho0)) toward the other from `gap` apart. With the artificial stress
    (scheme=solid) they collide, rebound and stay whole; without it (scheme=solid_plain) and with a light
    viscosity (scheme.solid_alpha=0.1) the tensile instability lets them interpenetrate and tear
    (tests/stability/test_solid_rings.py). The rings are cut from a lattice (r_i <= r < r_o); the density
    is 1000 kg/m^3 (Gray et al. use 1: the motion is the same in units of the sound speed). By default the
    run lasts 9 ms, through the collision and the rebound. formulation="tl" makes both rings
    total-Lagrangian (terms.total_lagrangian): each ring then holds together by its reference neighbours,
    and the effect `contact` (terms.contact) keeps the two apart."""
    if dx <= 0:
        raise ValueError(f"scene rubber_rings: particle spacing dx must be positive, got {dx}")
    if not 0 < inner_radius < outer_radius:
        raise ValueError(f"scene rubber_rings: need 0 < inner_radius < outer_radius, got {inner_radius}, {outer_radius}")
    _check_formulation("rubber_rings", formulation)
    material = ElasticSolid(rho0, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio, name="rubber")
    square = lattice([-outer_radius, -outer_radius], [outer_radius, outer_radius], dx, dtype, device)
    r2 = square.square().sum(-1)
    ring = square[(r2 >= inner_radius ** 2) & (r2 < outer_radius ** 2)]
    shift = torch.tensor([outer_radius + 0.5 * gap, 0.0], dtype=dtype, device=ring.device)
    left = Body("left", "solid", material, moves=True, formulation=formulation)
    right = Body("right", "solid", material, moves=True, formulation=formulation)
    x, body, bodies = assemble([(ring - shift, left), (ring + shift, right)])
    v = torch.zeros_like(x)
    v[:, 0] = torch.where(body == 0, speed * material.c0, -speed * material.c0)
    rho = torch.full((x.shape[0],), rho0, dtype=dtype, device=x.device)
    reach = 4 * outer_radius
    return Scene(
        name="rubber_rings", dx=dx, fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2},
        body=body, bodies=bodies, box_lo=[-reach, -reach], box_hi=[reach, reach], periodic=[False, False],
        effects=("solid_mechanics", "contact"), physics={"g": [0.0, 0.0]},
        scales={"L": outer_radius, "T": outer_radius / material.c0, "U": speed * material.c0},
        t_end=t_end if t_end is not None else 9.0e-3, unsuited=FLUIDS_ONLY, snapshot=("p", ("solid",)),
    )
