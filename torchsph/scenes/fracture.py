"""Fracture scenes: total-Lagrangian solids whose bonds break (terms.fracture)."""
from __future__ import annotations

import math
from pathlib import Path

import torch

from ..bodies import Body, assemble
from ..hooks import Hook
from ..materials import ElasticSolid
from ..state import State
from .base import Scene
from .geometry import lattice
from .solids import FLUIDS_ONLY

# the angle Kalthoff & Winkler measured between the notch and the crack that grows from its tip under
# a mode-II impact (Kalthoff 2000, Int. J. Fract. 101, 1-31, at impact speeds below the shear-band regime)
MEASURED_CRACK_ANGLE_DEG = 70.0
HOURGLASS_ALPHA = 3.0  # this scene's hourglass control (schemes.Physics.hourglass_alpha; 10 elsewhere)


def critical_stretch_2d(fracture_energy: float, youngs_modulus: float, horizon: float) -> float:
    """s0 = sqrt(4 pi G0 / (9 E delta)): the bond stretch at which a 2-D peridynamic body of horizon delta
    releases the fracture energy G0 per unit crack area (Ha & Bobaru 2010, Int. J. Fract. 162, 229-244)."""
    return math.sqrt(4.0 * math.pi * fracture_energy / (9.0 * youngs_modulus * horizon))


def kalthoff_winkler(dx: float = 0.002, width: float = 0.1, height: float = 0.2, notch_length: float = 0.05,
                     notch_spacing: float = 0.05, rho0: float = 8000.0, youngs_modulus: float = 190.0e9,
                     poisson_ratio: float = 0.3, fracture_energy: float = 2.213e4, critical_stretch: float | None = None,
                     speed: float = 16.5, t_end: float = 8.0e-5, dtype=torch.float64, device=None) -> Scene:
    """Kalthoff & Winkler's edge-impacted plate (Kalthoff 2000): a maraging steel plate (18Ni1900: E = 190
    GPa, nu = 0.3, rho = 8000 kg/m^3, G0 = 22.13 kJ/m^2) `width` (x, the impact direction) by `height`
    (y), with two edge notches `notch_length` long at y = +-notch_spacing/2 (on the boundary between the two
    rows of particles nearest to it), is hit on the edge between
    them. The impactor is the velocity it gives that edge, v0 = `speed` in x on the first two columns
    between the notches for the whole run (the projectile's 33 m/s, halved by the equal impedances; as in
    Song, Areias & Belytschko 2006, IJNME 67, 868-893). The load at each notch tip is mode II, and the
    crack grows at about 70 degrees from the notch (MEASURED_CRACK_ANGLE_DEG), away from the impacted
    strip. Plane strain, total-Lagrangian (terms.total_lagrangian) with fracture (terms.fracture): the
    notches are pre-cracks (Scene.cracks, 0.3 mm wide in the experiment: thinner than dx), and a bond
    breaks at the critical stretch of the fracture energy for a horizon of the Wendland support at h = 1.5
    dx (critical_stretch_2d; or `critical_stretch`). The CrackPath hook reports each crack's angle and
    length at the end. By default the run lasts 80 us (the cracks run about 60 mm)."""
    if dx <= 0:
        raise ValueError(f"scene kalthoff_winkler: particle spacing dx must be positive, got {dx}")
    if not 0 < notch_length < width or not 0 < notch_spacing < height:
        raise ValueError(f"scene kalthoff_winkler: the notches ({notch_length} m long, {notch_spacing} m apart) "
                         f"must fit the {width} x {height} m plate")
    if critical_stretch is None:
        critical_stretch = critical_stretch_2d(fracture_energy, youngs_modulus, 3.0 * dx)
    material = ElasticSolid(rho0, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio,
                            critical_stretch=critical_stretch, name="maraging_steel")
    x = lattice([0.0, -0.5 * height], [width, 0.5 * height], dx, dtype, device)
    struck = (x[:, 0] < 2.0 * dx) & (x[:, 1].abs() < 0.5 * notch_spacing)
    plate = Body("plate", "solid", material, moves=True, formulation="tl")
    impactor = Body("impactor", "solid", material, fixed=("v",), moves=True, formulation="tl", bonds=("plate",))
    x, body, bodies = assemble([(x[~struck], plate), (x[struck], impactor)])
    v = torch.zeros_like(x)
    v[:, 0] = torch.where(body == 1, speed, 0.0)
    rho = torch.full((x.shape[0],), rho0, dtype=dtype, device=x.device)
    # each notch between the two rows of particles nearest to it (the lattice is symmetric about y = 0)
    y = -0.5 * height + dx * math.floor((0.5 * (notch_spacing + height)) / dx + 0.5)
    # the tip a tenth of dx past the notch's length: no bond then passes exactly through it (where round-off
    # would decide whether the bond is cut)
    cracks = tuple(((-dx, s * y), (notch_length + 0.1 * dx, s * y)) for s in (1.0, -1.0))
    reach = 0.5 * height
    return Scene(
        name="kalthoff_winkler", dx=dx, fields={"x": x, "v": v, "rho": rho, "m": rho * dx ** 2},
        body=body, bodies=bodies, box_lo=[-reach, -1.5 * reach], box_hi=[width + reach, 1.5 * reach],
        periodic=[False, False], effects=("solid_mechanics", "fracture"),
        # the hourglass control's springs hold a crack tip shut: at the default alpha = 10 the cracks stall
        # (19 mm long at 80 us with dx = 2 mm, 8 mm with dx = 1 mm); at 3 they run to the plate's edge
        physics={"g": [0.0, 0.0], "hourglass_alpha": HOURGLASS_ALPHA},
        scales={"L": width, "T": width / material.c0, "U": speed}, t_end=t_end, unsuited=FLUIDS_ONLY,
        hooks=(CrackPath,), snapshot=("damage", ("solid",)), cracks=cracks,
    )


def crack_angle(x0: torch.Tensor, damage: torch.Tensor, tip: tuple[float, float], side: float, dx: float,
                threshold: float = 0.3) -> tuple[float, float]:
    """(angle in degrees from the notch's direction +x, length in m) of the crack grown from the notch tip
    `tip`, on the side `side` (+1: y above the tip, -1: below): the particles ahead of the tip (reference
    positions x0) with damage of at least `threshold`, more than 2 dx from the tip, and the line through
    the tip that fits them best (the principal direction of their offsets from it). (nan, 0) without
    a crack."""
    offset = x0.double() - torch.tensor(tip, dtype=torch.float64, device=x0.device)
    offset[:, 1] *= side
    distance = offset.norm(dim=-1)
    chosen = (damage.double() >= threshold) & (offset[:, 0] > 0) & (offset[:, 1] > 0) & (distance > 2.0 * dx)
    if int(chosen.sum()) < 2:
        return math.nan, 0.0
    d = offset[chosen]
    _, vectors = torch.linalg.eigh(d.T @ d)
    direction = vectors[:, -1] * torch.sign(vectors[:, -1].sum())
    return math.degrees(math.atan2(float(direction[1]), float(direction[0]))), float(distance[chosen].max())


class CrackPath(Hook):
    """Each crack's angle from its notch and its length (crack_angle) at the last frame, in the summary
    beside the measured 70 degrees; crack.png draws the damage on the reference configuration."""

    def __init__(self, scene: Scene):
        self.x0, self.dx = scene.fields["x"].detach(), scene.dx
        self.tips = [(float(end[0]), float(end[1])) for _, end in scene.cracks]
        self.damage = None

    def on_frame(self, state: State) -> None:
        self.damage = state["damage"].detach()

    def paths(self) -> list[tuple[float, float]]:
        if self.damage is None:
            return []
        return [crack_angle(self.x0, self.damage.to(self.x0.device), tip, math.copysign(1.0, tip[1]), self.dx)
                for tip in self.tips]

    def summary(self) -> dict:
        paths = self.paths()
        angles = [a for a, _ in paths if not math.isnan(a)]
        out = {f"crack_{k}_angle_deg": None if math.isnan(a) else a for k, (a, _) in enumerate(paths)}
        out.update({f"crack_{k}_length_m": length for k, (_, length) in enumerate(paths)})
        out["mean_crack_angle_deg"] = sum(angles) / len(angles) if angles else None
        out["measured_crack_angle_deg"] = MEASURED_CRACK_ANGLE_DEG
        return out

    def finish(self, out_dir: Path, plots: bool) -> None:
        if plots and self.damage is not None:
            from .. import plots as plotting
            plotting.damage_png(self.x0, self.damage, self.paths(), self.tips, out_dir / "crack.png")
