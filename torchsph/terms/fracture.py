"""Fracture of total-Lagrangian solids: bonds between reference neighbours that break, and contact across
the crack they leave.

A total-Lagrangian body interacts only with its reference neighbours (terms.total_lagrangian), so a crack
is the set of its broken bonds: a bond is a pair of the reference pair source, and the per-pair field
"bond" (1 intact, 0 broken) weighs the kernel W and grad W of that source (operators.PairCache's weight).
Every term of the body then sees only intact bonds: the corrected reference gradient L0 is recomputed on
them, the deformation gradient, the Piola force, the hourglass control and the viscosity act across
intact bonds only, and a broken bond carries nothing (Rabczuk & Belytschko 2004's cracking particles in
bond form; the pseudo-springs of Chakraborty & Shaw 2013, Int. J. Impact Eng. 58, 84-95, and Islam & Peng
2019, Int. J. Mech. Sci. 157, 498-511, of which the bond is the on/off spring).

A bond breaks, for good, when its stretch (|x_ij| - |X_ij|) / |X_ij| exceeds the critical stretch of its
materials (materials.ElasticSolid.critical_stretch; the criterion of bond-based peridynamics, Silling &
Askari 2005, Comput. Struct. 83, 1526-1535), or when the Johnson-Cook damage D of either end reaches 1 (a
yielding body with damage constants, terms.plasticity; Islam & Peng 2019). A particle left with fewer than d + 1 intact bonds no longer has a
deformation gradient and is let go: its remaining bonds break, and it flies as a fragment that meets the
body through crack contact. Bonds whose reference segment crosses a pre-crack of the scene (Scene.cracks)
start broken: the visibility criterion of Belytschko, Krongauz, Organ, Fleming & Krysl 1996 (CMAME 139,
3-47: a crack is opaque to the interaction between the particles on either side).
"""
from __future__ import annotations

import torch
from torch import Tensor

from ..fields import Field, register
from ..operators import PairCache, PairRate, dot, scatter
from ..state import State
from .base import SetTerm
from .contact import PenaltyContact
from .total_lagrangian import TL_RELATION

register(Field("bond", "pair", "1", "bond_intact", saved=False))


def crosses(a: Tensor, b: Tensor, c: Tensor, d: Tensor) -> Tensor:
    """(...,) bool: whether segment a-b crosses segment c-d properly (2-D points (..., 2)): each segment's
    ends lie strictly on both sides of the other's line (touching or collinear is not crossing)."""
    def side(o, p, q):  # z of (p - o) x (q - o)
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])
    return (side(c, d, a) * side(c, d, b) < 0) & (side(a, b, c) * side(a, b, d) < 0)


def _bonded(r: Tensor, support: float) -> Tensor:
    """(P,) bool: the reference pairs that are bonds, those inside the support by more than round-off (a
    pair at the support's edge has W = 0: whether the search kept it must not decide a particle's bonds)."""
    return r < (1.0 - 1e-6) * support


def initial_bonds(x0: Tensor, i: Tensor, j: Tensor, support: float, cracks) -> Tensor:
    """(P,) the bonds of the reference pairs (i, j) at the start: 1, and 0 for a pair whose segment X_i-X_j
    crosses one of the pre-cracks `cracks` (2-D segments ((x0, y0), (x1, y1)); Belytschko et al. 1996's
    visibility criterion) and for a pair at the edge of the support (_bonded)."""
    bond = _bonded((x0[i] - x0[j]).norm(dim=-1), support).to(x0.dtype)
    if not len(cracks):
        return bond
    if x0.shape[1] != 2:
        raise ValueError(f"pre-cracks (Scene.cracks) are 2-D segments; this scene is {x0.shape[1]}-D")
    for start, end in cracks:
        a, b = (torch.tensor(pt, dtype=x0.dtype, device=x0.device).expand(i.shape[0], 2) for pt in (start, end))
        bond = torch.where(crosses(x0[i], x0[j], a, b), 0.0, bond)
    return bond


def _pair_critical_stretch(state: State, pc: PairCache) -> Tensor:
    """(P,) the critical stretch of each bond: the smaller of its ends' where both have one, the one end's
    where only one has (0 in a material: it does not break), and infinity where neither has."""
    s = state.constant("critical_stretch")
    s_i, s_j = s[pc.pairs.i], s[pc.pairs.j]
    inf = torch.full_like(s_i, float("inf"))
    s_i, s_j = torch.where(s_i > 0, s_i, inf), torch.where(s_j > 0, s_j, inf)
    return torch.minimum(s_i, s_j)


class BondFailure(SetTerm):
    """Breaks the bonds stretched beyond their critical stretch and those of a particle whose Johnson-Cook
    damage reached 1, lets go of the particles left with fewer than d + 1 intact bonds, and writes each
    particle's damage 1 - (intact bonds) / (its reference pairs inside the support): 0 intact, 1 a free
    fragment (a body with Johnson-Cook damage keeps its D), for the trajectory and ParaView. Broken bonds
    stay broken: the step carries the bond field from one evaluation to the next."""

    name = "bond_failure"
    reads = ("x", "bond", "damage")
    writes = ("bond", "damage")
    constants = ("critical_stretch", "damages")
    relation = TL_RELATION

    def __call__(self, state: State, pc: PairCache):
        if pc.pairs.count != state["bond"].shape[0]:
            raise ValueError("bond_failure acts on the whole reference pair source; a fracturing body must be "
                             "the only kind of total-Lagrangian relation in the scene")
        p = pc.pairs
        bond = state["bond"]
        x = pc.difference("x")
        stretch = torch.sqrt(dot(x, x)) / p.r - 1.0
        bond = torch.where(stretch > _pair_critical_stretch(state, pc), 0.0, bond)
        # a body with Johnson-Cook damage (terms.plasticity): a bond breaks when either end has failed, D >= 1
        # (Islam & Peng 2019's pseudo-springs); its damage field stays Johnson-Cook's D
        cumulative = state.constant("damages") > 0
        failed = cumulative & (state["damage"] >= 1.0)
        bond = torch.where(failed[p.i] | failed[p.j], 0.0, bond)
        intact = scatter(state.n, p, bond, bond)
        tl = state.destinations(self.relation)
        free = tl & (intact < state.dim + 1)
        bond = torch.where(free[p.i] | free[p.j], 0.0, bond)
        intact = scatter(state.n, p, bond, bond)
        genuine = _bonded(p.r, pc.kernel.support(pc.h)).to(bond.dtype)
        initial = scatter(state.n, p, genuine, genuine)
        damage = 1.0 - intact / initial.clamp_min(1.0)
        return {"bond": bond.detach(), "damage": torch.where(tl & ~cumulative, damage.detach(), state["damage"])}

    def diagnostics(self, state: State) -> dict[str, float]:
        """The reference pairs without a bond (a column of diagnostics.csv): those broken, those a pre-crack
        cut and those at the support's edge (its growth is what broke)."""
        return {"broken_bonds": float((state["bond"] == 0).sum())}


class CrackContact(PenaltyContact):
    """The penalty contact of terms.contact between the two ends of a broken bond that come closer than
    dx: the faces of a crack that closes again, and a fragment against the body it left, push apart
    instead of passing through each other (pairs that were never reference neighbours of one piece do not
    meet; contact between pieces is terms.contact's)."""

    name = "crack_contact"
    reads = ("m", "bond")
    relation = TL_RELATION

    def _separation(self, pc: PairCache) -> tuple[Tensor, Tensor]:
        x = pc.difference("x")  # the reference source's r_ij is the reference one: take the current one
        return x, torch.sqrt(dot(x, x))

    def __call__(self, state: State, pc: PairCache):
        rate = super().__call__(state, pc)["dv"]
        broken = (1.0 - state["bond"]).unsqueeze(-1)
        return {"dv": PairRate(rate.to_i * broken, rate.to_j * broken)}
