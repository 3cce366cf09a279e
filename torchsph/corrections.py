"""Corrected SPH operators: Shepard / CSPM, kernel-gradient correction, FPM, DFPM, second-order FPM.

Every operator is built once per pair list from (volume, pairs) and then applied to any number of
fields. It keeps, per particle i, the coefficients (a_i, b_i, c_i, L_i) of a corrected kernel

    value_i    = f_i + sum_j V_j (f_j - f_i) (a_i W_ij + b_i . grad_i W_ij)
    gradient_i =       sum_j V_j (f_j - f_i) (c_i W_ij + L_i grad_i W_ij)  =: sum_j V_j (f_j - f_i) gradW~_ij

so a term can use the corrected kernel gradient pair by pair (`pair_gradW`) as well as whole
gradients. The sums are moments scattered over the half pair list (one pass, both ends, no loop).
Per-particle matrices are dimensionless: offsets are measured in h and kernel gradients times h,
so a regular lattice gives matrices close to the identity and one threshold fits every h.

Names (`OPERATORS`), from the simplest:
    sph   plain difference gradient (operators.gradient_difference), no matrix: zero extra cost
    cspm  Shepard value, gradient divided by the diagonal of the moment matrix (Chen et al. 1999)
    kgc   gradient L_i sum_j V_j (f_j - f_i) grad W_ij, L_i the full inverse moment (Bonet & Lok 1999);
          value is the plain kernel sum
    dfpm  Shepard value and the kgc gradient: FPM with its off-diagonal blocks dropped (Zhang & Liu)
    fpm   the coupled (d+1) x (d+1) system of FPM (Liu, Xie & Liu 2005)
    fpm2  second order: value, gradient and Hessian (Laplacian) from the kernel-weighted
          least-squares Taylor system, sizes 3 / 6 / 10 in 1-D / 2-D / 3-D

Ill-conditioning: each particle's matrix is tested (1-norm reciprocal condition number of the
scaled matrix, and at least d neighbours inside the support); a particle that fails falls back
to the next simpler operator, fpm2 -> fpm -> kgc (= dfpm) -> cspm -> sph. `level` gives the
operator each particle used (`LEVELS`), `n_fallback` how many particles used a simpler one than
asked, as a tensor (no host sync). Unselected branches are computed with safe denominators, so
singular neighbourhoods (none, one or collinear neighbours) give finite values and gradients.

The operators take either the solver's `PairCache` (kernel values shared with the terms) or a
plain `Pairs` with its kernel and h:

    op = make_operator("kgc", m / rho, cache)              # once per step and correction
    grad_p = op.gradient(p)                                # (N, d); a vector field gives (N, k, d)
    g_i, g_j = op.pair_gradW()                             # corrected grad_i W_ij and grad_j W_ji
    grad = gradient("fpm", f, volume, pairs, kernel, h)    # one-shot dispatcher
"""
from __future__ import annotations

from typing import NamedTuple

import torch
from torch import Tensor

from .kernels import Kernel
from .neighbours import Pairs
from .operators import (
    PairCache,
    gradient_difference,
    interpolate,
    scatter,
    small_adjugate,
)

OPERATORS = ("sph", "cspm", "kgc", "dfpm", "fpm", "fpm2")
# level of each operator in the fallback chain; kgc and dfpm share one gradient (the d x d system)
LEVELS = {"sph": 0, "cspm": 1, "kgc": 2, "dfpm": 2, "fpm": 3, "fpm2": 4}


# the per-particle coefficients of each operator (see CorrectedOperator), carried as declared fields
# correction_<name> from the set term that builds the operator (terms.GradientCorrection) to the terms
# that use it; fpm2 also keeps the first-order FPM it falls back to
COEFFICIENTS = {"cspm": ("a", "L"), "kgc": ("L",), "dfpm": ("a", "L"), "fpm": ("a", "b", "c", "L"),
                "fpm2": ("a", "b", "c", "L", "C")}


def coefficient_fields(name: str) -> tuple[str, ...]:
    """The fields that carry operator `name`'s coefficients (none for plain sph)."""
    return tuple(f"correction_{k}" for k in COEFFICIENTS.get(name, ()))


def from_fields(name: str, state, cache: PairCache) -> CorrectedOperator:
    """Operator `name` again from the coefficient fields and `operator_level` that its set term wrote into
    `state`, on `cache`'s pairs with V = m / rho: the same gradients as the operator that was built."""
    volume, level = state["m"] / state["rho"], state["operator_level"]
    c = {k: state[f] for k, f in zip(COEFFICIENTS[name], coefficient_fields(name))}
    if name == "fpm2":  # the first-order fallback's own level is not used by its gradients
        first = CorrectedOperator("fpm", volume, cache, level.clamp_max(LEVELS["fpm"]), c["a"], c["b"], c["c"], c["L"])
        return SecondOrderFPM(volume, cache, first, c["C"], level)
    return CorrectedOperator(name, volume, cache, level, c.get("a"), c.get("b"), c.get("c"), c.get("L"))


class Corrected(NamedTuple):
    """What an operator gives for one field: value (N, ...) and gradient (N, ..., d); the
    second-order operator adds the Laplacian (N, ...) and Hessian (N, ..., d, d)."""

    value: Tensor
    gradient: Tensor
    laplacian: Tensor | None = None
    hessian: Tensor | None = None


def as_cache(pairs: Pairs | PairCache, kernel: Kernel | None = None, h=None) -> PairCache:
    """The solver's PairCache as it is, or a cache over plain Pairs (kernel and h required)."""
    if isinstance(pairs, PairCache):
        return pairs
    if kernel is None or h is None:
        raise ValueError("plain Pairs need the kernel and h (or pass the solver's PairCache)")
    return PairCache(pairs, None, kernel, h)


def make_operator(name: str, volume: Tensor | None, pairs: Pairs | PairCache, kernel: Kernel | None = None,
                  h=None, rcond_min: float = 1e-2, rcond_min_second: float = 1e-4,
                  min_neighbours: int | None = None) -> CorrectedOperator:
    """Build the corrected operator `name` (one of OPERATORS) on these pairs.

    volume: V_j (N,), or None for m / rho from the cache's state.
    rcond_min: smallest accepted reciprocal condition number (1-norm) of the first-order matrices
    K and FPM's, offsets in units of h (Wendland, h = 1.3 dx: 0.85-1 on a full lattice, 0.04-0.5 at
    free faces and corners, below 1e-15 for no, one or collinear neighbours); for cspm, the
    smallest diagonal entry of K over the largest.
    rcond_min_second: the same for fpm2's Jacobi-scaled least-squares matrix (0.04-0.25 on a full
    lattice, 1e-4-1e-2 at free faces and corners: a quadratic fit from one side is less stable).
    min_neighbours: fewest neighbours inside the support for a corrected level (default d; fpm2
    needs at least its number of unknowns minus one).
    """
    if name not in LEVELS:
        raise ValueError(f"unknown corrected operator {name!r}; allowed names: {', '.join(OPERATORS)}")
    cache = as_cache(pairs, kernel, h)
    if volume is None:
        if cache.state is None:
            raise ValueError("volume=None takes m / rho from the PairCache's state; plain Pairs need volumes")
        volume = cache.state["m"] / cache.state["rho"]
    if name == "sph":
        return CorrectedOperator(name, volume, cache)
    if name == "fpm2":
        return SecondOrderFPM.build(volume, cache, rcond_min, rcond_min_second, min_neighbours)
    return _first_order(name, volume, cache, rcond_min, min_neighbours)


def gradient(name: str, f: Tensor | str, volume: Tensor | None, pairs: Pairs | PairCache,
             kernel: Kernel | None = None, h=None, **options) -> Tensor:
    """<grad f>_i with the operator `name`: (N,) -> (N, d), (N, k) -> (N, k, d) with [a, b] = d f_a / d x_b.
    `f` may name a field of the cache's state (its pair differences are then shared via the cache).
    Options go to `make_operator`; build the operator once to reuse it for several fields."""
    return make_operator(name, volume, pairs, kernel, h, **options).gradient(f)


# ------------------------------------------------------------------------------------ helpers

def _upper(d: int) -> tuple[Tensor, Tensor]:
    """Row and column of the upper-triangle entries, in torch.triu_indices order."""
    a, b = torch.triu_indices(d, d)
    return a, b


def _symmetric(upper: Tensor, d: int) -> Tensor:
    """(N, d(d+1)/2) upper-triangle entries -> (N, d, d) symmetric matrices."""
    col = torch.zeros(d, d, dtype=torch.long)
    a, b = _upper(d)
    col[a, b] = torch.arange(a.numel())
    col[b, a] = torch.arange(a.numel())
    return upper[:, col.reshape(-1).to(upper.device)].reshape(-1, d, d)


def _norm1(m: Tensor) -> Tensor:
    """Matrix 1-norm (largest column sum of magnitudes) of a batch (N, n, n)."""
    return m.abs().sum(-2).amax(-1)


def _rcond(m: Tensor, inverse: Tensor) -> Tensor:
    """1-norm reciprocal condition number 1 / (|m|_1 |m^-1|_1) from an explicit inverse; 0 where
    either norm is zero or not finite. For masks only: no gradient."""
    with torch.no_grad():
        den = _norm1(m) * _norm1(inverse)
        ok = torch.isfinite(den) & (den > 0)
        return torch.where(ok, 1.0 / torch.where(ok, den, torch.ones_like(den)), torch.zeros_like(den))


def _safe(den: Tensor, ok: Tensor) -> Tensor:
    """den where ok, 1 elsewhere: divisions in unselected branches stay finite, gradients too."""
    return torch.where(ok, den, torch.ones_like(den))


def _self_weight(volume: Tensor, cache: PairCache) -> Tensor:
    """V_i W(0): the self term j = i of the kernel sums (its gradient and offset vanish)."""
    w = cache.kernel.w(torch.zeros((), dtype=volume.dtype, device=volume.device), cache.h)
    return volume * w


class CorrectedOperator:
    """A corrected operator on one pair list, applied to any number of fields.

    Attributes: name; level (N,) long, the LEVELS value each particle used; n_fallback, 0-d long
    tensor, particles at a lower level than asked. Coefficients per particle (see module doc):
    a (N,) and b (N, d) of the value, c (N, d) and L (N, d, d) of the gradient; None means 0 (for
    b, c), the identity (for L), or for a the plain kernel sum as value. The plain `sph` operator
    has all of them None: it is operators.gradient_difference / interpolate, nothing is built.
    """

    def __init__(self, name: str, volume: Tensor, cache: PairCache, level: Tensor | None = None,
                 a: Tensor | None = None, b: Tensor | None = None, c: Tensor | None = None,
                 L: Tensor | None = None):
        self.name, self.volume, self.cache = name, volume, cache
        self.a, self.b, self.c, self.L = a, b, c, L
        self._level = level

    @property
    def level(self) -> Tensor:
        if self._level is None:
            self._level = torch.full((self.volume.shape[0],), LEVELS[self.name], dtype=torch.long,
                                     device=self.volume.device)
        return self._level

    @property
    def n_fallback(self) -> Tensor:
        return (self.level < LEVELS[self.name]).sum()

    # ---- field differences and their moments ----
    def _delta(self, f: Tensor | str) -> tuple[Tensor, Tensor]:
        """(f, f_j - f_i per pair); a field name takes its difference from the cache."""
        if isinstance(f, str):
            if self.cache.state is None:
                raise ValueError(f"field name {f!r} needs the solver's PairCache (plain Pairs have no state)")
            return self.cache.state[f], -self.cache.difference(f)
        p = self.cache.pairs
        return f, f[p.j] - f[p.i]

    def _moments(self, df: Tensor, with_w: bool) -> tuple[Tensor | None, Tensor]:
        """rw = sum_j V_j (f_j - f_i) W_ij (N, k) and rg = sum_j V_j (f_j - f_i) grad_i W_ij (N, k, d)."""
        p, vol, g = self.cache.pairs, self.volume, self.cache["gradW"]
        df = df.reshape(df.shape[0], -1)
        vj, vi = vol[p.j][:, None, None], vol[p.i][:, None, None]
        term = df.unsqueeze(-1) * g.unsqueeze(1)  # (P, k, d); j sees (f_i - f_j) grad_j W_ji: the same
        if not with_w:
            return None, scatter(p.n, p, vj * term, vi * term)
        w = (df * self.cache["W"].unsqueeze(-1)).unsqueeze(-1)  # (P, k, 1); j sees (f_i - f_j) W
        out = scatter(p.n, p, vj * torch.cat([w, term], -1), vi * torch.cat([-w, term], -1))
        return out[..., 0], out[..., 1:]

    # ---- results ----
    def __call__(self, f: Tensor | str) -> Corrected:
        """Value and gradient of one field, in one pass over the pairs."""
        if self.a is None:  # value is the plain kernel sum
            return Corrected(self.value(f), self.gradient(f))
        f, df = self._delta(f)
        rw, rg = self._moments(df, with_w=True)
        return Corrected(self._value(f, rw, rg), self._gradient(f, rw, rg))

    def value(self, f: Tensor | str) -> Tensor:
        """Corrected function value <f>_i, shape of f (sph and kgc: the plain kernel sum, review eq. 2)."""
        if self.a is None:
            return interpolate(self.cache.state[f] if isinstance(f, str) else f, self.volume, self.cache)
        f, df = self._delta(f)
        rw, rg = self._moments(df, with_w=True)
        return self._value(f, rw, rg)

    def gradient(self, f: Tensor | str) -> Tensor:
        """Corrected gradient: (N,) -> (N, d), (N, k) -> (N, k, d) with [a, b] = d f_a / d x_b."""
        if self.L is None and self.c is None and not isinstance(f, str):
            return gradient_difference(f, self.volume, self.cache)  # plain sph: nothing else built
        f, df = self._delta(f)
        rw, rg = self._moments(df, with_w=self.c is not None)
        return self._gradient(f, rw, rg)

    def _value(self, f: Tensor, rw: Tensor, rg: Tensor) -> Tensor:
        out = self.a.unsqueeze(-1) * rw
        if self.b is not None:
            out = out + (rg * self.b.unsqueeze(1)).sum(-1)
        return f + out.reshape(f.shape)

    def _gradient(self, f: Tensor, rw: Tensor | None, rg: Tensor) -> Tensor:
        out = rg if self.L is None else rg @ self.L.transpose(-1, -2)  # rows (N, k, d) times L^T
        if self.c is not None:
            out = out + rw.unsqueeze(-1) * self.c.unsqueeze(1)
        return out.reshape(f.shape + (out.shape[-1],))

    def coefficients(self) -> dict[str, Tensor]:
        """The coefficient fields of this operator (coefficient_fields), for from_fields to rebuild it."""
        own = self.first if isinstance(self, SecondOrderFPM) else self
        values = {k: getattr(own, k) for k in ("a", "b", "c", "L")} | {"C": getattr(self, "C", None)}
        return {f: values[k] for k, f in zip(COEFFICIENTS[self.name], coefficient_fields(self.name))}

    def pair_gradW(self) -> tuple[Tensor, Tensor]:
        """Corrected kernel gradients per pair (P, d): g_i = gradW~ of pair (i, j) seen from i,
        g_j = gradW~ of (j, i) seen from j (plain sph: grad_i W_ij and -grad_i W_ij). The corrected
        gradient of f is sum_j V_j (f_j - f_i) g, scattered to i with g_i and to j with g_j."""
        p, g = self.cache.pairs, self.cache["gradW"]
        if self.L is None:
            g_i, g_j = g, -g
        else:
            g_i = (self.L[p.i] @ g.unsqueeze(-1)).squeeze(-1)
            g_j = -(self.L[p.j] @ g.unsqueeze(-1)).squeeze(-1)
        if self.c is not None:
            w = self.cache["W"].unsqueeze(-1)
            g_i, g_j = g_i + self.c[p.i] * w, g_j + self.c[p.j] * w
        return g_i, g_j

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, n={self.volume.shape[0]})"


def _first_order(name: str, volume: Tensor, cache: PairCache, rcond_min: float,
                 min_neighbours: int | None) -> CorrectedOperator:
    """cspm, kgc, dfpm and fpm: one scatter of the moments they need, then per-particle algebra."""
    p, n, d = cache.pairs, volume.shape[0], cache.pairs.rij.shape[-1]
    h, rij, F = cache.h, cache.pairs.rij, cache["F"]
    dt, dev = volume.dtype, volume.device
    full = name != "cspm"  # cspm needs the diagonal of K only
    a_idx, b_idx = _upper(d) if full else (torch.arange(d), torch.arange(d))
    diag_cols = (a_idx == b_idx).nonzero().squeeze(-1).to(dev)
    a_idx, b_idx = a_idx.to(dev), b_idx.to(dev)
    # K_i = sum_j V_j grad_i W_ij (x) (x_j - x_i) = sum_j -F_ij r_ij (x) r_ij V_j: the same from both
    # ends, and symmetric for radial kernels (grad_i W_ij = F_ij r_ij)
    even = [-F.unsqueeze(-1) * rij[:, a_idx] * rij[:, b_idx]]
    odd = []
    if name != "kgc":  # Shepard denominator sum_j V_j W_ij
        even.append(cache["W"].unsqueeze(-1))
    if name == "fpm":  # sum_j V_j W_ij (x_j - x_i) / h and h sum_j V_j grad_i W_ij, as seen from i
        odd = [-cache["W"].unsqueeze(-1) * rij / h, h * F.unsqueeze(-1) * rij]
    q_even = torch.cat(even, -1)
    q_odd = torch.cat(odd, -1) if odd else q_even[:, :0]
    vj, vi = volume[p.j].unsqueeze(-1), volume[p.i].unsqueeze(-1)
    inside = (F != 0).to(dt).unsqueeze(-1)  # neighbours inside the support
    sums = scatter(n, p, torch.cat([inside, vj * q_even, vj * q_odd], -1),
                   torch.cat([inside, vi * q_even, -vi * q_odd], -1))  # j sees the odd moments reversed
    nk = a_idx.numel()
    count, k_cols, rest = sums[:, 0], sums[:, 1:1 + nk], sums[:, 1 + nk:]
    enough = count >= (d if min_neighbours is None else min_neighbours)
    eye = torch.eye(d, dtype=dt, device=dev).expand(n, d, d)
    # Shepard value f_i = sum_j f_j W_ij V_j / sum_j W_ij V_j, j = i included (Chen, Beraun & Carney
    # 1999; review eq. 9): the self term keeps the denominator positive
    a00 = rest[:, 0] + _self_weight(volume, cache) if name != "kgc" else None
    shepard = 1.0 / a00 if a00 is not None else None

    # cspm gradient: grad_a f_i = sum_j V_j (f_j - f_i) d_a W_ij / K_aa, the diagonal normalisation
    # of Chen, Beraun & Carney 1999 (review eq. 9, off-diagonal moments neglected)
    diag = k_cols[:, diag_cols]
    big = diag.amax(-1)
    with torch.no_grad():
        ok_cspm = enough & (big > 0) & (diag.amin(-1) >= rcond_min * big)
    L = torch.where(ok_cspm[:, None, None], torch.diag_embed(1.0 / _safe(diag, ok_cspm.unsqueeze(-1))), eye)
    level = ok_cspm.long()
    if not full:
        return CorrectedOperator(name, volume, cache, level, a=shepard, L=L)

    # kgc: grad~W_ij = L_i grad_i W_ij, L_i = K_i^-1 (Bonet & Lok 1999; as Randles & Libersky 1996,
    # review eq. 15); dfpm is FPM with its off-diagonal blocks dropped: Shepard value and this
    # gradient (Zhang & Liu; review sec. 2.1.3)
    K = _symmetric(k_cols, d)
    adj, det = small_adjugate(K)
    with torch.no_grad():
        ok_det = det.abs() > 0
        ok_kgc = enough & ok_det & (_rcond(K, adj / _safe(det, ok_det)[:, None, None]) >= rcond_min)
    k_inv = adj / _safe(det, ok_kgc)[:, None, None]
    L = torch.where(ok_kgc[:, None, None], k_inv, L)
    level = torch.where(ok_kgc, 2, level)
    if name != "fpm":
        return CorrectedOperator(name, volume, cache, level, a=shepard, L=L)

    # fpm: [[A00, u^T], [v, K]] [f~_i - f_i, h grad f_i] = [sum_j V_j (f_j - f_i) W_ij,
    # h sum_j V_j (f_j - f_i) grad_i W_ij] (Liu, Xie & Liu 2005; review eqs. 10-12, here in difference
    # form; the self term j = i adds V_i W_ii to A00), inverted by blocks with K's adjugate
    # (Schur complement s = A00 - u^T K^-1 v)
    u, v = rest[:, 1:1 + d], rest[:, 1 + d:]
    kv = (k_inv @ v.unsqueeze(-1)).squeeze(-1)  # K^-1 v
    uk = (u.unsqueeze(-2) @ k_inv).squeeze(-2)  # u^T K^-1
    s = a00 - (u * kv).sum(-1)
    with torch.no_grad():
        ok_s = ok_kgc & (s.abs() > 0)
    s_inv = 1.0 / _safe(s, ok_s)
    c00, c0, cg = s_inv, -uk * s_inv[:, None], -kv * s_inv[:, None]
    cgg = k_inv + kv.unsqueeze(-1) * uk.unsqueeze(-2) * s_inv[:, None, None]
    A = torch.cat([torch.cat([a00[:, None], u], -1).unsqueeze(1), torch.cat([v.unsqueeze(-1), K], -1)], 1)
    C = torch.cat([torch.cat([c00[:, None], c0], -1).unsqueeze(1), torch.cat([cg.unsqueeze(-1), cgg], -1)], 1)
    with torch.no_grad():
        ok_fpm = ok_s & (_rcond(A, C) >= rcond_min)
    level = torch.where(ok_fpm, 3, level)
    # unscaled: the value row weighs h grad W moments (b = h C_0.), the gradient rows are per h
    a = torch.where(ok_fpm, c00, shepard)
    b = torch.where(ok_fpm[:, None], h * c0, torch.zeros_like(c0))
    c = torch.where(ok_fpm[:, None], cg / h, torch.zeros_like(cg))
    L = torch.where(ok_fpm[:, None, None], cgg, L)
    return CorrectedOperator(name, volume, cache, level, a=a, b=b, c=c, L=L)


class SecondOrderFPM(CorrectedOperator):
    """Second-order FPM: basis phi = [1, dx, dx_a dx_b / (1 + [a == b])] (unique a <= b, dx = x_j - x_i),
    test functions W_ij phi_a, so A_i = sum_j V_j W_ij phi phi^T (+ V_i W_ii e_0 e_0^T) is the normal
    matrix of the kernel-weighted least-squares Taylor fit (review eq. 10 carried to second order).
    Exact for quadratic fields wherever A_i is well conditioned; elsewhere the first-order FPM
    (and its own fallbacks) gives value and gradient, Morris' Laplacian the Laplacian, and the
    Hessian is zero (see `level`). Uses W only: no second kernel derivative is needed.
    """

    def __init__(self, volume: Tensor, cache: PairCache, first: CorrectedOperator, C: Tensor, level: Tensor):
        """From its coefficients: the first-order FPM it falls back to, the inverse normal matrices C
        (N, nb, nb) and the level of each particle (`build` computes them)."""
        super().__init__("fpm2", volume, cache, level)
        d = cache.pairs.rij.shape[-1]
        dt, dev = volume.dtype, volume.device
        self.first, self.C, self.ok = first, C, level == LEVELS["fpm2"]
        self.d, self.nq = d, d * (d + 1) // 2
        qa, qb = _upper(d)
        self._qa, self._qb = qa.to(dev), qb.to(dev)
        # parity of each basis function: phi(-xi) = parity * phi(xi)
        self._parity = torch.cat([torch.ones(1), -torch.ones(d), torch.ones(self.nq)]).to(dtype=dt, device=dev)
        # scaled unknowns [f~ - f, h grad f, h^2 H_ab]: divide by these
        powers = torch.cat([torch.zeros(1), torch.ones(d), torch.full((self.nq,), 2.0)]).to(dtype=dt, device=dev)
        self._unscale = cache.h ** powers

    @classmethod
    def build(cls, volume: Tensor, cache: PairCache, rcond_min: float = 1e-2, rcond_min_second: float = 1e-4,
              min_neighbours: int | None = None) -> SecondOrderFPM:
        p, n, d = cache.pairs, volume.shape[0], cache.pairs.rij.shape[-1]
        first = _first_order("fpm", volume, cache, rcond_min, min_neighbours)
        self = cls(volume, cache, first, None, first.level)  # the basis, before C is known
        nb = 1 + d + self.nq
        dt, dev = volume.dtype, volume.device
        phi = self._basis(p.rij / cache.h)  # phi at x_i - x_j, as seen from j; i sees parity * phi
        w = cache["W"]
        ea, eb = _upper(nb)
        ea, eb = ea.to(dev), eb.to(dev)
        entries = w.unsqueeze(-1) * phi[:, ea] * phi[:, eb]
        sign = self._parity[ea] * self._parity[eb]
        inside = (cache["F"] != 0).to(dt).unsqueeze(-1)
        vj, vi = volume[p.j].unsqueeze(-1), volume[p.i].unsqueeze(-1)
        sums = scatter(n, p, torch.cat([inside, vj * sign * entries], -1), torch.cat([inside, vi * entries], -1))
        count = sums[:, 0]
        e0 = torch.zeros(ea.numel(), dtype=dt, device=dev)
        e0[0] = 1.0  # entry (0, 0) comes first in triu order
        A = _symmetric(sums[:, 1:] + _self_weight(volume, cache).unsqueeze(-1) * e0, nb)
        # Jacobi scaling D^-1/2 A D^-1/2 (near-optimal for a symmetric positive matrix, van der Sluis
        # 1969): the quadratic moments are far smaller than the others
        diag = torch.diagonal(A, dim1=-2, dim2=-1)
        with torch.no_grad():
            root = diag.clamp_min(torch.finfo(dt).tiny).sqrt()
            trial, info = torch.linalg.inv_ex(A / (root[:, :, None] * root[:, None, :]))
            needed = nb - 1 if min_neighbours is None else max(min_neighbours, nb - 1)
            rcond = _rcond(A / (root[:, :, None] * root[:, None, :]), trial)
            ok = (info == 0) & (count >= needed) & (diag.amin(-1) > 0) & (rcond >= rcond_min_second)
        root = _safe(diag, ok.unsqueeze(-1)).sqrt()
        scale = root[:, :, None] * root[:, None, :]
        eye = torch.eye(nb, dtype=dt, device=dev).expand(n, nb, nb)
        # (N, nb, nb) inverse for the scaled unknowns; identity where the particle falls back
        C = torch.linalg.inv(torch.where(ok[:, None, None], A / scale, eye)) / scale
        return cls(volume, cache, first, C, torch.where(ok, LEVELS["fpm2"], first.level))

    def _basis(self, xi: Tensor) -> Tensor:
        """[1, xi_a, xi_a xi_b / (1 + [a == b])] (P, nb) for scaled offsets xi (P, d)."""
        quad = xi[:, self._qa] * xi[:, self._qb]
        quad = torch.where(self._qa == self._qb, 0.5 * quad, quad)
        return torch.cat([torch.ones_like(xi[:, :1]), xi, quad], -1)

    def __call__(self, f: Tensor | str) -> Corrected:
        """Value, gradient, Laplacian and Hessian of one field, in one pass over the pairs."""
        f, df = self._delta(f)
        p, cache, d, nb = self.cache.pairs, self.cache, self.d, self._parity.numel()
        df = df.reshape(df.shape[0], -1)
        # per pair, as seen from j: W phi(x_i - x_j), grad_j W_ji and Morris' weight (for the
        # fallbacks); i sees them times their parity, with the other volume and (f_j - f_i)
        morris = -2.0 * cache["F"] * p.r.square() / cache["r2eta"]
        cols = torch.cat([cache["W"].unsqueeze(-1) * self._basis(p.rij / cache.h), -cache["gradW"],
                          morris.unsqueeze(-1)], -1)
        parity = torch.cat([self._parity, -torch.ones_like(self._parity[:d]), self._parity[:1]])
        term = df.unsqueeze(-1) * cols.unsqueeze(1)  # (P, k, nb + d + 1)
        vj, vi = self.volume[p.j][:, None, None], self.volume[p.i][:, None, None]
        out = scatter(p.n, p, vj * parity * term, -vi * term)
        rhs, rg, lap_low = out[..., :nb], out[..., nb:nb + d], out[..., -1].reshape(f.shape)
        y = (rhs @ self.C.transpose(-1, -2)) / self._unscale  # (N, k, nb): [f~ - f, grad f, H_ab]
        ok = self.ok.reshape((-1,) + (1,) * (f.dim() - 1))
        value = torch.where(ok, f + y[..., 0].reshape(f.shape), self.first._value(f, rhs[..., 0], rg))
        grad = torch.where(ok.unsqueeze(-1), y[..., 1:1 + d].reshape(f.shape + (d,)),
                           self.first._gradient(f, rhs[..., 0], rg))
        hess = _symmetric(y[..., 1 + d:].reshape(-1, self.nq), d).reshape(f.shape + (d, d))
        hess = torch.where(ok[..., None, None], hess, torch.zeros_like(hess))
        # fallback Laplacian: Morris, Fox & Zhu 1997 eq. 10 (operators.laplacian_morris)
        lap = torch.where(ok, torch.diagonal(hess, dim1=-2, dim2=-1).sum(-1), lap_low)
        return Corrected(value, grad, lap, hess)

    def value(self, f: Tensor | str) -> Tensor:
        return self(f).value

    def gradient(self, f: Tensor | str) -> Tensor:
        return self(f).gradient

    def laplacian(self, f: Tensor | str) -> Tensor:
        """Corrected Laplacian (N, ...): trace of the least-squares Hessian; Morris' form where it fell back."""
        return self(f).laplacian

    def hessian(self, f: Tensor | str) -> Tensor:
        return self(f).hessian

    def pair_gradW(self) -> tuple[Tensor, Tensor]:
        """Corrected kernel gradients per pair, as CorrectedOperator.pair_gradW: the gradient rows of
        C_i applied to W_ij phi, unscaled; first-order FPM's where a particle fell back."""
        p, cache, d = self.cache.pairs, self.cache, self.d
        phi = cache["W"].unsqueeze(-1) * self._basis(p.rij / cache.h)
        rows = self.C[:, 1:1 + d, :] / cache.h  # (N, d, nb)
        g_i = (rows[p.i] @ (self._parity * phi).unsqueeze(-1)).squeeze(-1)
        g_j = (rows[p.j] @ phi.unsqueeze(-1)).squeeze(-1)
        low_i, low_j = self.first.pair_gradW()
        return (torch.where(self.ok[p.i].unsqueeze(-1), g_i, low_i), torch.where(self.ok[p.j].unsqueeze(-1), g_j, low_j))
