"""A learned term in place of the laminar viscosity: trained on solver data, the Poiseuille start-up stays
within 5 % of the series solution (Morris et al. 1997, eq. 21)."""
import pytest
import torch
from helpers import row_profile

from surrogates import LearnedTerm
from surrogates.learned_term import PairCoefficientMLP, fit_pair_term, rate_error, record_term
from torchsph.analytic import poiseuille_startup
from torchsph.scenes import make_scene
from torchsph.solver import Solver

pytestmark = pytest.mark.slow  # fits a learned viscosity and runs the start-up

L, F, NU = 1e-3, 2e-4, 1e-6
TIMES = (0.0225, 0.1125, 0.225, 0.5)


def _solver():
    return Solver(make_scene("poiseuille", dx=L / 10, dtype=torch.float64), scheme="wcsph", dtype=torch.float64)


def _profile_error(solver, t):
    """max over rows of |<v_x>_row - series| / v_max."""
    ym, vm = row_profile(solver.state, solver.scene.dx)
    return float((vm - poiseuille_startup(ym, t, F, NU, L)).abs().max() / solver.scene.scales["U"])


def test_a_learned_viscosity_reproduces_the_poiseuille_start_up():
    teacher = _solver()
    samples = record_term(teacher, "laminar_viscosity", 0.3, every=20)
    assert len(samples) >= 5
    h, rho0 = teacher.h, teacher.physics.fluid.rho0
    scale = NU / (rho0 * h ** 4)
    torch.manual_seed(0)
    net = PairCoefficientMLP(hidden=32, layers=2).double()
    history = fit_pair_term(net, samples, scale, iterations=600, lr=1e-2)
    assert history[-1] < 1e-3 * history[0]
    assert rate_error(net, samples, scale) < 0.01  # per-particle viscous rates within 1 %
    net.requires_grad_(False)

    plain, learned = _solver(), _solver()
    index = [t.name for t in learned.terms].index("laminar_viscosity")
    old = learned.replace_term("laminar_viscosity", LearnedTerm.replacing(learned.terms[index], net, h=h, rho0=rho0,
                                                                          scale=scale))
    assert type(old).__name__ == "LaminarViscosity" and isinstance(learned.terms[index], LearnedTerm)
    assert learned.terms[index].velocity == "v_ghost"  # no-slip walls, as the hand-written term
    for t in TIMES:
        plain.run(t)
        learned.run(t)
        err_learned, err_plain = _profile_error(learned, t), _profile_error(plain, t)
        print(f"t = {t}: learned {100 * err_learned:.2f} %, hand-written {100 * err_plain:.2f} % of v_max")
        assert err_learned < 0.05
        assert abs(err_learned - err_plain) < 0.005
    assert learned.term_report()["laminar_viscosity"]["calls"] > 0
