"""A term of the SPH step whose rate comes from a torch.nn.Module, through the hand-written terms' interface.

    term = LearnedTerm.replacing(solver.terms[k], PairCoefficientMLP(), h=solver.h, rho0=..., scale=nu / (rho0 h^4))
    solver.replace_term("laminar_viscosity", term)

The module sees, per pair (i, j) of the pair cache, dimensionless invariants and the difference of a
velocity field, and returns a pair vector f_ij (P, d); the term adds

    dv_i/dt = sum_j m_j scale f_ij,   dv_j/dt = -sum_i m_i scale f_ij,

the shape of Morris et al.'s laminar viscosity (JCP 136, 1997, eq. 8) and of Monaghan's artificial
viscosity, so momentum is conserved to round-off whatever the module learned. `fit_pair_term` trains
such a module on what a hand-written term returns on solver states (`record_term` collects them).
"""
from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor, nn

from torchsph.bodies import FLUID_RELATION, Relation
from torchsph.operators import PairRate, scatter
from torchsph.terms import RateTerm


def pair_inputs(pc, velocity: str, h: float, rho0: float) -> dict[str, Tensor]:
    """What a learned pair term sees: q = |r_ij| / h, r_ij / h, the velocity difference v_i - v_j and
    rho_i / rho0, rho_j / rho0, all per pair (P, ...)."""
    rho_i, rho_j = pc.gather("rho")
    return {"q": pc.pairs.r / h, "rij": pc.pairs.rij / h, "vij": pc.difference(velocity),
            "rho_i": rho_i / rho0, "rho_j": rho_j / rho0}


class PairCoefficientMLP(nn.Module):
    """f_ij = c(q, (rho_i + rho_j) / 2, rho_i rho_j) v_ij with c a small MLP: a learned radial viscosity."""

    def __init__(self, hidden: int = 32, layers: int = 2):
        super().__init__()
        mods: list[nn.Module] = []
        width = 3
        for _ in range(layers):
            mods += [nn.Linear(width, hidden), nn.SiLU()]
            width = hidden
        mods.append(nn.Linear(width, 1))
        self.net = nn.Sequential(*mods)

    def forward(self, inputs: dict[str, Tensor]) -> Tensor:
        ri, rj = inputs["rho_i"], inputs["rho_j"]
        z = torch.stack([inputs["q"], 0.5 * (ri + rj) - 1.0, ri * rj - 1.0], dim=-1)
        return self.net(z) * inputs["vij"]


class LearnedTerm(RateTerm):
    """A rate term computed by `module` (see the module docstring); reads the velocity field, rho and m.

    velocity: the field the pairs difference ("v", or "v_ghost" for no-slip walls);
    relation: the pairs it acts on (bodies.FLUID_FLUID at free-slip walls, as the viscous terms);
    h, rho0: the scales of the module's inputs; scale: the unit of its output (e.g. nu / (rho0 h^(d+2)))."""

    writes = ("dv",)

    def __init__(self, module: nn.Module, name: str = "learned_term", velocity: str = "v",
                 relation: Relation = FLUID_RELATION, h: float = 1.0, rho0: float = 1.0, scale: float = 1.0):
        self.module, self.name, self.velocity, self.relation = module, name, velocity, relation
        self.h, self.rho0, self.scale = float(h), float(rho0), float(scale)
        self.reads = (velocity, "rho", "m")

    @classmethod
    def replacing(cls, term, module: nn.Module, **scales) -> LearnedTerm:
        """A learned term that reads what `term` reads (its velocity field and wall treatment) and
        goes by its name, so Solver.replace_term(term.name, ...) and the timings keep it in place."""
        return cls(module, name=term.name, velocity=getattr(term, "velocity", "v"),
                   relation=term.relation, **scales)

    def __call__(self, state, pc):
        m_i, m_j = pc.gather("m")
        f = self.scale * self.module(pair_inputs(pc, self.velocity, self.h, self.rho0))
        return {"dv": PairRate(m_j.unsqueeze(-1) * f, -m_i.unsqueeze(-1) * f)}


class _Recorder(RateTerm):
    """Runs a term unchanged and keeps, every `every` calls, its pair inputs and the pair vector it
    applies, f_ij = (what i receives) / m_j."""

    def __init__(self, term, every: int, h: float, rho0: float):
        self.term, self.every, self.h, self.rho0 = term, every, h, rho0
        self.name, self.reads, self.writes = term.name, term.reads, term.writes
        self.effect, self.relation = term.effect, term.relation
        self.velocity = getattr(term, "velocity", "v")
        self.samples: list[dict] = []
        self.calls = 0

    def __call__(self, state, pc):
        out = self.term(state, pc)
        if self.calls % self.every == 0:
            rate = out["dv"]
            if not isinstance(rate, PairRate):
                raise TypeError(f"term {self.name!r} returns a per-particle rate; a learned pair term needs pair rates")
            m_i, m_j = pc.gather("m")
            self.samples.append({"inputs": {k: v.detach().clone() for k, v in
                                            pair_inputs(pc, self.velocity, self.h, self.rho0).items()},
                                 "f": (_in_relation(pc, rate.to_i) / m_j.unsqueeze(-1)).detach().clone(),
                                 "i": pc.pairs.i.clone(), "j": pc.pairs.j.clone(), "n": state.n,
                                 "m_i": m_i.detach().clone(), "m_j": m_j.detach().clone(),
                                 "fluid": (state.kind == 0).clone()})
        self.calls += 1
        return out


def _in_relation(pc, values):
    """Pair values with those outside the term's relation zeroed, as the step applies them."""
    if pc.relation_mask is None:
        return values
    return torch.where(pc.relation_mask.bool().unsqueeze(-1), values, torch.zeros_like(values))


def record_term(solver, name: str, t_end: float, every: int = 10) -> list[dict]:
    """Run `solver` to t_end with its term `name` recorded every `every` steps (the term is put back
    afterwards); returns the samples: pair inputs, the term's pair vectors f_ij, pair indices, masses."""
    term = next((t for t in solver.terms if t.name == name), None)
    if term is None:
        raise ValueError(f"no term {name!r} in this step; its terms: {', '.join(t.name for t in solver.terms)}")
    recorder = _Recorder(term, every, solver.h, solver.physics.fluid.rho0)
    solver.replace_term(name, recorder)
    try:
        solver.run(t_end)
    finally:
        solver.replace_term(name, term)
    return recorder.samples


def _stack(samples: Sequence[dict]) -> tuple[dict[str, Tensor], Tensor]:
    inputs = {k: torch.cat([s["inputs"][k] for s in samples]) for k in samples[0]["inputs"]}
    return inputs, torch.cat([s["f"] for s in samples])


def fit_pair_term(module: nn.Module, samples: Sequence[dict], scale: float, iterations: int = 1500,
                  lr: float = 1e-2, log_every: int = 0) -> list[float]:
    """Train `module` so that scale * module(inputs) matches the recorded pair vectors f_ij of all samples
    (full batch): Adam with a cosine schedule on the relative squared error sum |f_pred - f|^2 / sum |f|^2.
    Returns the loss history."""
    inputs, target = _stack(samples)
    norm = target.square().sum()
    opt = torch.optim.Adam(module.parameters(), lr=lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, iterations)
    history = []
    for it in range(iterations):
        opt.zero_grad()
        loss = (scale * module(inputs) - target).square().sum() / norm
        loss.backward()
        opt.step()
        sched.step()
        history.append(float(loss.detach()))
        if log_every and it % log_every == 0:
            print(f"  fit {it}: relative squared error {history[-1]:.3e}")
    return history


def rate_error(module: nn.Module, samples: Sequence[dict], scale: float) -> float:
    """Relative L2 error of the per-particle rates (fluid particles) that the module gives on the samples."""
    from torchsph.neighbours import Pairs

    num = den = 0.0
    with torch.no_grad():
        for s in samples:
            pairs = Pairs(s["i"], s["j"], s["inputs"]["rij"], s["inputs"]["q"], s["n"])
            parts = []
            for f in (scale * module(s["inputs"]), s["f"]):
                parts.append(scatter(s["n"], pairs, s["m_j"].unsqueeze(-1) * f, -s["m_i"].unsqueeze(-1) * f))
            num += float((parts[0] - parts[1])[s["fluid"]].square().sum())
            den += float(parts[1][s["fluid"]].square().sum())
    return (num / max(den, 1e-300)) ** 0.5
