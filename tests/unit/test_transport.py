"""The transport-velocity formulation (Adami, Hu & Adams 2013): background-pressure transport,
artificial stress, summation density, and the leapfrog that carries them."""
import torch

from torchsph.operators import scatter
from torchsph.scenes import make_scene
from torchsph.solver import Solver

DX = 0.05


def at_rest(jitter=0.0, seed=0):
    torch.manual_seed(seed)
    scene = make_scene("taylor_green", dx=DX, jitter=jitter)
    scene.fields["v"] = torch.zeros_like(scene.fields["v"])
    return Solver(scene, scheme="transport_velocity", dtype=torch.float64, physics={"nu": 0.0})


def number_density_spread(solver):
    state = solver.state
    pairs = solver.neighbours.pairs(state["x"])
    w = solver.kernel.w(pairs.r, solver.h)
    n = scatter(state.n, pairs, w, w) + solver.kernel.w(torch.zeros((), dtype=w.dtype), solver.h)
    return float(n.std() / n.mean())


def test_the_step_holds_the_transport_terms_and_no_continuity():
    names = [t.name for t in at_rest().terms]
    assert names[0] == "summation_density" and "continuity" not in names
    assert {"transport_velocity", "artificial_stress"} <= set(names)


def test_a_lattice_has_the_reference_density_and_feels_no_transport():
    solver = at_rest()
    st = solver.state
    torch.testing.assert_close(st["rho"], st["m"] / DX ** 2, rtol=1e-12, atol=0)
    scale = 5.0 * solver.physics.fluid.rho0 * solver.physics.fluid.c0 ** 2 / (solver.physics.fluid.rho0 * DX)  # p_b / (rho dx)
    assert st["dv_bg"].abs().max() < 1e-12 * scale


def test_a_displaced_particle_is_pushed_back_and_momentum_is_kept():
    scene = make_scene("taylor_green", dx=DX)
    scene.fields["v"] = torch.zeros_like(scene.fields["v"])
    k = 210
    shift = torch.tensor([0.2 * DX, -0.1 * DX], dtype=torch.float64)
    scene.fields["x"][k] += shift
    st = Solver(scene, scheme="transport_velocity", dtype=torch.float64, physics={"nu": 0.0}).state
    a = st["dv_bg"]
    assert float(a[k] @ shift) < -0.9 * float(a[k].norm() * shift.norm())  # back towards its site
    total = (st["m"].unsqueeze(-1) * a).sum(0)
    assert total.abs().max() < 1e-10 * a[k].norm() * st["m"][k]


def test_artificial_stress_vanishes_without_transport_and_conserves_momentum():
    solver = Solver(make_scene("taylor_green", dx=DX, jitter=0.1), scheme="transport_velocity",
                    dtype=torch.float64)
    term = next(t for t in solver.terms if t.name == "artificial_stress")
    from torchsph.operators import PairCache
    st = solver.state
    pc = PairCache(solver.neighbours.pairs(st["x"]), st, solver.kernel, solver.h)
    rate = term(st, pc)["dv"]  # at the start v_transport = v: no stress
    assert rate.to_i.abs().max() == 0 and rate.to_j.abs().max() == 0
    moved = st.replace(fields={"v_transport": st["v"] + 0.01 * st["dv_bg"]})
    rate = term(moved, PairCache(pc.pairs, moved, solver.kernel, solver.h))["dv"]
    dv = scatter(st.n, pc.pairs, rate.to_i, rate.to_j)
    assert dv.abs().max() > 0
    assert (st["m"].unsqueeze(-1) * dv).sum(0).abs().max() < 1e-12 * (st["m"].unsqueeze(-1) * dv).abs().sum()


def test_transport_makes_a_disordered_set_uniform():
    """A lattice jittered by 20 % of the spacing at rest: the transport velocity evens out the particle
    number density (what removes clumps and voids in a flow); the velocities it leaves stay small."""
    solver = at_rest(jitter=0.2)
    before = number_density_spread(solver)
    solver.run(0.2)
    after = number_density_spread(solver)
    assert after < 0.5 * before, (before, after)
    assert solver.state["v"].norm(dim=-1).max() < 0.05 * solver.physics.fluid.c0


def test_restart_continues_bit_for_bit():
    def solver():
        torch.manual_seed(1)
        return Solver(make_scene("taylor_green", dx=DX, jitter=0.1), scheme="transport_velocity", dtype=torch.float64)
    straight = solver()
    straight.run(1.0, max_steps=20)
    first = solver()
    first.run(1.0, max_steps=10)
    saved = first.state_dict()
    second = solver()
    second.load_state_dict(saved)
    second.run(1.0, max_steps=20)
    for name in ("x", "v", "rho", "dv_bg", "v_transport"):
        assert torch.equal(straight.state[name], second.state[name]), name


def test_an_affinely_deformed_lattice_feels_no_transport_but_has_the_wrong_density():
    """Why a vortex started on a lattice bursts (tests/validation/test_taylor_green.py): a flow deforms a
    lattice affinely, and on any lattice sum_j (V_i^2 + V_j^2) grad W_ij = 0 by point symmetry, so the
    background pressure cannot act on it, however anisotropic it is; yet the summation density of the
    stretched lattice is off (+0.37 % at aspect 25:16, a pressure error of 1.5 rho0 U^2 at c0 = 10 U;
    +6.3 % at 4:1), and grows until the lattice buckles."""
    for (nx, ny), excess in (((25, 16), 3e-3), ((40, 10), 5e-2)):
        scene = make_scene("taylor_green", dx=DX)  # 20 x 20 particles: same area per particle
        gx = (torch.arange(nx, dtype=torch.float64) + 0.5) / nx
        gy = (torch.arange(ny, dtype=torch.float64) + 0.5) / ny
        scene.fields["x"] = torch.cartesian_prod(gx, gy)
        scene.fields["v"] = torch.zeros_like(scene.fields["x"])
        scene.fields["m"] = torch.full_like(scene.fields["m"], DX ** 2)
        solver = Solver(scene, scheme="transport_velocity", dtype=torch.float64, physics={"nu": 0.0})
        st = solver.state
        scale = 5.0 * solver.physics.fluid.rho0 * solver.physics.fluid.c0 ** 2 / (solver.physics.fluid.rho0 * DX)  # p_b / (rho dx)
        assert st["dv_bg"].abs().max() < 1e-12 * scale
        assert float(st["rho"].mean()) / solver.physics.fluid.rho0 - 1.0 > excess


def test_the_relaxed_start_is_uniform_and_not_a_lattice():
    """scenes.relax.relaxed_lattice (the Taylor-Green scene's start="relaxed"), L/dx = 20: the lattice
    jittered by 25 % of dx and relaxed at rest has a number density even to 0.12 % (5.3 % before the
    relaxation), no pair closer than 0.93 dx, and it is not the lattice again (median offset from the
    lattice sites 0.07 dx), so the flow started on it has no lattice symmetry to break (all measured)."""
    from torchsph.scenes.geometry import lattice
    from torchsph.scenes.relax import relaxed_lattice
    relaxed = Solver(make_scene("taylor_green", dx=DX, start="relaxed"), scheme="transport_velocity",
                     dtype=torch.float64, physics={"nu": 0.0})
    x = relaxed.state["x"]
    assert torch.equal(x, relaxed_lattice([0.0, 0.0], [1.0, 1.0], DX))
    spread = number_density_spread(relaxed)
    assert spread < 0.005, spread
    assert float(relaxed.neighbours.pairs(x).r.min()) > 0.8 * DX
    offset = (x / DX - 0.5) - torch.round(x / DX - 0.5)
    assert float(offset.norm(dim=-1).median()) > 0.03
    gen = torch.Generator().manual_seed(0)  # the same jitter, not relaxed
    scene = make_scene("taylor_green", dx=DX)
    scene.fields["x"] = (lattice([0.0, 0.0], [1.0, 1.0], DX)
                         + 0.25 * DX * (2.0 * torch.rand((400, 2), generator=gen, dtype=torch.float64) - 1.0)) % 1.0
    assert number_density_spread(Solver(scene, scheme="transport_velocity", dtype=torch.float64)) > 10 * spread
