"""Pair sums by scatter-add and the usual SPH operator forms.

Pairs are a half list (i < j), so each pair quantity is computed once and scattered to both
ends: `scatter(n, pairs, to_i, to_j)` is the discrete sum over neighbours of the review's
eqs. (2)-(3), f_i = sum_j f_ij, done with sparse products on CPU and `index_add` elsewhere (no
Python loop over pairs).

`PairCache` evaluates pair quantities (W, dW/dr, grad W, gathered fields ...) on first request and
shares them between the terms of a step, so a quantity no term asks for is never computed.
"""
from __future__ import annotations

import math

import warnings
from typing import Callable, NamedTuple

import torch
from torch import Tensor

from .kernels import Kernel
from .neighbours import Pairs
from .state import State


def scatter(n: int, pairs: Pairs, to_i: Tensor, to_j: Tensor) -> Tensor:
    """out[i] += to_i and out[j] += to_j for every pair; shapes (P, ...) -> (n, ...).

    With `pairs.reducers` (sparse (n, P) matrices of ones, see `pair_sum_matrices`) the sums are two
    sparse-dense products: deterministic, and on CPU several times faster than index_add."""
    if pairs.reducers is not None:
        flat_i, flat_j = to_i.reshape(to_i.shape[0], -1), to_j.reshape(to_j.shape[0], -1)
        return _sparse_sums(pairs.reducers, flat_i, flat_j).reshape((n,) + to_i.shape[1:])
    out = torch.zeros((n,) + to_i.shape[1:], dtype=to_i.dtype, device=to_i.device)
    return out.index_add(0, pairs.i, to_i).index_add(0, pairs.j, to_j)


@torch._dynamo.disable  # sparse products run eagerly between the fused parts of a compiled step
def _sparse_sums(reducers, flat_i: Tensor, flat_j: Tensor) -> Tensor:
    return reducers[0] @ flat_i + reducers[1] @ flat_j


def pair_sum_matrices(i: Tensor, j: Tensor, n: int, dtype) -> tuple[Tensor, Tensor]:
    """Sparse CSR matrices A_i, A_j (n, P) of ones with A_i[i_p, p] = 1 and A_j[j_p, p] = 1, so that
    sum over pairs to their i ends is A_i @ values. Built once per neighbour-list build."""
    def csr(rows: Tensor) -> Tensor:
        order = torch.argsort(rows, stable=True)
        crow = torch.zeros(n + 1, dtype=torch.long, device=rows.device)
        crow[1:] = torch.cumsum(torch.bincount(rows, minlength=n), 0)
        ones = torch.ones(rows.numel(), dtype=dtype, device=rows.device)
        with warnings.catch_warnings():  # "sparse CSR support is in beta": products with dense are stable
            warnings.simplefilter("ignore", UserWarning)
            return torch.sparse_csr_tensor(crow, order, ones, (n, rows.numel()), check_invariants=False)
    return csr(i), csr(j)


class PairRate(NamedTuple):
    """A rate given per pair: what i receives and what j receives. The step sums the pair rates of
    all its terms and scatters once per rate, instead of once per term."""

    to_i: Tensor
    to_j: Tensor


def select_relation(table: Tensor, dest: Tensor | None, body: Tensor, i: Tensor, j: Tensor):
    """The pairs (i, j) of the list that a relation holds: positions in the list, and for a one-sided
    relation (`dest`: (B,) bool of its destination bodies, None for a two-sided one) whether the pair
    must be flipped so that i is the destination end (for PairCache.subset)."""
    b_i, b_j = body[i], body[j]
    index = torch.nonzero(table[b_i, b_j]).squeeze(-1)
    flip = None if dest is None else ~dest[b_i[index]]
    return index, flip


def sum_to_i(n: int, pairs: Pairs, to_i: Tensor) -> Tensor:
    """out[i] += to_i: the one-sided pair sum of a relation whose receivers are all at i."""
    out = torch.zeros((n,) + to_i.shape[1:], dtype=to_i.dtype, device=to_i.device)
    return out.index_add(0, pairs.i, to_i)


def scatter_all(n: int, pairs: Pairs, parts: list[tuple[Tensor, Tensor]]) -> list[Tensor]:
    """Several scatters in one pass: parts of shapes (P, ...) are flattened side by side, summed
    over pairs in one `scatter`, and split back to (n, ...) each."""
    # columns per part from the shape, not from a row: a step may have no pairs at all
    sizes = [math.prod(a.shape[1:]) for a, _ in parts]
    flat_i = torch.cat([a.reshape(a.shape[0], s) for (a, _), s in zip(parts, sizes)], dim=1)
    flat_j = torch.cat([b.reshape(b.shape[0], s) for (_, b), s in zip(parts, sizes)], dim=1)
    out = scatter(n, pairs, flat_i, flat_j)
    return [chunk.reshape((n,) + a.shape[1:]) for chunk, (a, _) in zip(out.split(sizes, dim=1), parts)]


def dot(a: Tensor, b: Tensor) -> Tensor:
    """Row-wise dot product over the last (spatial) axis, (..., d) x (..., d) -> (...).
    Summed over the d components explicitly: eager reductions over a tiny last axis are slow."""
    out = a[..., 0] * b[..., 0]
    for k in range(1, a.shape[-1]):
        out = out + a[..., k] * b[..., k]
    return out


def _bcast(t: Tensor, like: Tensor) -> Tensor:
    """Append singleton dims to a per-pair scalar so it multiplies a (P, ...) tensor."""
    return t.reshape(t.shape + (1,) * (like.dim() - t.dim()))


class PairCache:
    """Pair quantities computed lazily from a dependency table and shared across terms.

    `cache["gradW"]` evaluates the kernel gradient on first use; `cache.gather("rho")` returns
    (rho_i, rho_j); `cache.computed` lists what was evaluated (tests assert on it).
    """

    def __init__(self, pairs: Pairs, state: State, kernel: Kernel, h: float, geometry: dict | None = None,
                 weight_field: str | None = None, index: Tensor | None = None):
        self.pairs, self.state, self.kernel, self.h = pairs, state, kernel, h
        # a pair field (shape "pair", of the source this cache's pairs come from, at positions `index`)
        # that weighs W and grad W: the intact bonds of a fracturing solid (terms.fracture), 1 or 0
        self.weight_field, self._index = weight_field, index
        # what depends on the pair geometry alone (W, grad W, `fixed` quantities): a reference pair source
        # passes the same dict every step, so it is computed once for the run
        self._geometry: dict[str, object] = {} if geometry is None else geometry
        self._values: dict[str, Tensor] = {}
        self._gathered: dict[str, tuple[Tensor, Tensor]] = {}
        self._destinations: dict = {}  # relation -> (at_i, at_j)

    relation_mask: Tensor | None = None  # (P,) 1/0 on a masked view (see `masked`); None: every pair counts

    def masked(self, mask: Tensor) -> "PairCache":
        """A view of this cache for a two-sided relation that holds part of its pairs: the same pairs and
        the same lazily computed values (shared, so nothing is evaluated twice), with `relation_mask`
        (P,) 1 on the relation's pairs and 0 elsewhere. The step zeroes the view's pair rates outside
        the relation; a term that sums pairs itself multiplies by the mask."""
        view = object.__new__(PairCache)
        view.__dict__.update(self.__dict__)
        view.relation_mask = mask
        return view

    def subset(self, index: Tensor, flip: Tensor | None = None, reducers=None,
               geometry: dict | None = None) -> "PairCache":
        """The cache of the pairs at positions `index` of this one (a relation's pairs, see
        operators.select_relation), with its own lazy values; `flip` (per selected pair) swaps the ends
        so that i is the relation's destination (r_ij then points from j to i as always)."""
        p = self.pairs
        i, j, rij = p.i[index], p.j[index], p.rij[index]
        if flip is not None:
            sign = torch.where(flip, -1.0, 1.0).to(rij.dtype).unsqueeze(-1)
            i, j, rij = torch.where(flip, j, i), torch.where(flip, i, j), sign * rij
        inner = index if self._index is None else self._index[index]
        return PairCache(Pairs(i, j, rij, p.r[index], p.n, reducers), self.state, self.kernel, self.h, geometry,
                         self.weight_field, inner if self.weight_field else None)

    def of(self, relation) -> "PairCache":
        """The cache of a relation's pairs among these (bodies.Relation), from the state's bodies; the
        solver selects the same pairs once per neighbour-list build instead."""
        bodies, device = self.state.bodies, self.pairs.i.device
        dest = relation.orientation(bodies)
        index, flip = select_relation(relation.links(bodies).to(device), None if dest is None else dest.to(device),
                                      self.state.body, self.pairs.i, self.pairs.j)
        return self.subset(index, flip)

    @property
    def weight(self) -> Tensor | None:
        """(P,) the weight field on these pairs (None: every pair counts fully)."""
        if self.weight_field is None:
            return None
        w = self.state[self.weight_field]
        return w if self._index is None else w[self._index]

    def _weighted(self, values: Tensor) -> Tensor:
        return values if self.weight_field is None else values * self.weight

    # name -> recipe; each recipe may ask the cache for what it depends on
    RECIPES: dict[str, Callable[["PairCache"], Tensor]] = {
        "W": lambda c: c._weighted(c.kernel.w(c.pairs.r, c.h)),
        "dWdr": lambda c: c._weighted(c.kernel.dw_dr(c.pairs.r, c.h)),
        # F_ij = (dW/dr) / |r_ij|, so grad_i W_ij = F_ij r_ij; pairs never have r = 0 (no self pairs)
        "F": lambda c: c["dWdr"] / c.pairs.r.clamp_min(1e-30),
        "gradW": lambda c: c["F"].unsqueeze(-1) * c.pairs.rij,
        "r2eta": lambda c: c.pairs.r.square() + 0.01 * c.h ** 2,  # |r|^2 + eta^2 (Monaghan 1992)
    }

    def __getitem__(self, name: str) -> Tensor:
        if name not in self._geometry:
            self._geometry[name] = self.RECIPES[name](self)
        return self._geometry[name]

    def fixed(self, key: str, compute: Callable[[], object]):
        """A quantity of the pair geometry alone, computed on first request by `compute()` and kept with
        the geometry: for one evaluation on the current neighbours, for the whole run on a reference pair
        source (the corrected reference gradients of total-Lagrangian solids)."""
        if key not in self._geometry:
            self._geometry[key] = compute()
        return self._geometry[key]

    def refresh(self, state: State, changed) -> None:
        """A set term replaced some fields: drop their stale gathers (and, when the weight changed, every
        value of the pair geometry: the cache of a weighted source keeps its geometry one evaluation only)."""
        self.state = state
        if self.weight_field in changed:
            self._geometry.clear()
        for name in changed:
            self._gathered.pop(name, None)
            self._values.pop(f"{name}_ij", None)
            self._values.pop(f"{name}_ij.r", None)

    def gather(self, field: str) -> tuple[Tensor, Tensor]:
        """(f_i, f_j) for a particle field, gathered once per step."""
        if field not in self._gathered:
            f = self.state[field]
            self._gathered[field] = (f[self.pairs.i], f[self.pairs.j])
        return self._gathered[field]

    def difference(self, field: str) -> Tensor:
        """f_i - f_j for a particle field (cached as "<field>_ij")."""
        key = f"{field}_ij"
        if key not in self._values:
            f_i, f_j = self.gather(field)
            self._values[key] = f_i - f_j
        return self._values[key]

    def difference_along_r(self, field: str) -> Tensor:
        """(f_i - f_j) . r_ij for a vector field (cached)."""
        key = f"{field}_ij.r"
        if key not in self._values:
            self._values[key] = dot(self.difference(field), self.pairs.rij)
        return self._values[key]

    def gather_destinations(self, relation) -> tuple[Tensor, Tensor]:
        """(at_i, at_j): whether each end of each pair is a destination of `relation` (bodies.Relation)."""
        if relation not in self._destinations:
            mask = self.state.destinations(relation)
            self._destinations[relation] = (mask[self.pairs.i], mask[self.pairs.j])
        return self._destinations[relation]

    @property
    def computed(self) -> set[str]:
        return set(self._geometry) | set(self._values) | set(self._gathered)


# ---- operator forms (Xu et al. 2023 review, section 2.1; Monaghan 2005 Rep. Prog. Phys. 68) ----
# volumes V_j = m_j / rho_j; grad W is grad_i W_ij, so grad_j W_ji = -grad_i W_ij.

def interpolate(f: Tensor, volume: Tensor, cache: PairCache, with_self: bool = True) -> Tensor:
    """<f>_i = sum_j V_j f_j W_ij (review eq. 2), including the self term W(0) when asked."""
    p, w = cache.pairs, cache["W"]
    fi, fj = f[p.i], f[p.j]
    out = scatter(f.shape[0], p, _bcast(volume[p.j] * w, fj) * fj, _bcast(volume[p.i] * w, fi) * fi)
    if with_self:
        w0 = cache.kernel.w(torch.zeros((), dtype=w.dtype, device=w.device), cache.h)
        out = out + _bcast(volume * w0, f) * f
    return out


def _times_grad(df: Tensor, g: Tensor) -> Tensor:
    """df (P,) or (P, k) times grad W (P, d) -> (P, d) or (P, k, d)."""
    return df.unsqueeze(-1) * (g if df.dim() == 1 else g.unsqueeze(1))


def gradient_difference(f: Tensor, volume: Tensor, cache: PairCache) -> Tensor:
    """<grad f>_i = sum_j V_j (f_j - f_i) grad_i W_ij: exact for constants (review eq. 3, difference form).

    f (N,) gives (N, d); f (N, k) gives the Jacobian (N, k, d) with [a, b] = d f_a / d x_b.
    """
    p = cache.pairs
    term = _times_grad(f[p.j] - f[p.i], cache["gradW"])
    # the j side sees (f_i - f_j) grad_j W_ji = (f_j - f_i) grad_i W_ij: same sign, its own volume
    return scatter(f.shape[0], p, _bcast(volume[p.j], term) * term, _bcast(volume[p.i], term) * term)


def gradient_symmetric(f: Tensor, rho: Tensor, mass: Tensor, cache: PairCache) -> Tensor:
    """<grad f>_i = rho_i sum_j m_j (f_i/rho_i^2 + f_j/rho_j^2) grad_i W_ij: the momentum-conserving form."""
    p, g = cache.pairs, cache["gradW"]
    s = (f[p.i] / rho[p.i] ** 2 + f[p.j] / rho[p.j] ** 2).unsqueeze(-1) * g
    return rho.unsqueeze(-1) * scatter(f.shape[0], p, mass[p.j].unsqueeze(-1) * s, -mass[p.i].unsqueeze(-1) * s)


def divergence_difference(u: Tensor, volume: Tensor, cache: PairCache) -> Tensor:
    """<div u>_i = sum_j V_j (u_j - u_i) . grad_i W_ij."""
    p = cache.pairs
    s = dot(u[p.j] - u[p.i], cache["gradW"])
    return scatter(u.shape[0], p, volume[p.j] * s, volume[p.i] * s)


def laplacian_morris(f: Tensor, volume: Tensor, cache: PairCache) -> Tensor:
    """<lap f>_i = 2 sum_j V_j (f_i - f_j) r_ij . grad_i W_ij / (|r_ij|^2 + eta^2) (Morris, Fox & Zhu 1997, eq. 10)."""
    p = cache.pairs
    s = 2.0 * cache["F"] * p.r.square() / cache["r2eta"]  # r_ij . grad_i W_ij = F_ij |r_ij|^2
    df = f[p.i] - f[p.j]
    term = _bcast(s, df) * df
    return scatter(f.shape[0], p, _bcast(volume[p.j], term) * term, -_bcast(volume[p.i], term) * term)


def small_adjugate(m: Tensor) -> tuple[Tensor, Tensor]:
    """Adjugate and determinant of a batch of 1x1, 2x2 or 3x3 matrices (..., d, d), so that
    inv(m) = adj / det: far cheaper than batched LAPACK for tiny systems, and differentiable.
    Callers divide by a determinant they have made safe, so singular systems give no NaN gradients."""
    d = m.shape[-1]
    if d == 1:
        return torch.ones_like(m), m[..., 0, 0]
    if d == 2:
        a, b, c, e = m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1]
        adj = torch.stack([torch.stack([e, -b], -1), torch.stack([-c, a], -1)], -2)
        return adj, a * e - b * c
    adj = torch.stack([torch.cross(m[..., 1, :], m[..., 2, :], dim=-1),
                       torch.cross(m[..., 2, :], m[..., 0, :], dim=-1),
                       torch.cross(m[..., 0, :], m[..., 1, :], dim=-1)], -1)
    return adj, (m[..., 0, :] * adj[..., :, 0]).sum(-1)
