"""Bodies and relations: the neighbour search keeps the pairs the built terms ask for and nothing else;
each term sees only its relation's pairs; heat conduction couples every conducting body."""
import pytest
import torch

from torchsph.bodies import FLUID_FLUID, FLUID_RELATION, Body, Relation, assemble, body_links
from torchsph.neighbours import find_pairs
from torchsph.scenes import make_scene
from torchsph.materials import named
from torchsph.solver import Solver
from torchsph.terms.conduction import CONDUCTING, ISOTHERMAL
from torchsph.terms.walls import WALL_FROM_FLUID


def test_two_fluids_and_a_conducting_wall_build_only_the_relations_their_terms_ask_for():
    tank = Solver(make_scene("heated_tank"), scheme="delta_sph")
    assert [b.name for b in tank.scene.bodies] == ["warm_water", "cold_water", "wall"]
    # the fluid terms (the velocity diffusion at free-slip walls: fluid-fluid only), the wall model and
    # conduction; no isothermal or heat-flux body, so no relation of theirs
    assert set(tank.relations) == {FLUID_RELATION, FLUID_FLUID, WALL_FROM_FLUID, CONDUCTING}
    assert "isothermal_wall" not in [t.name for t in tank.terms]
    assert bool(tank.links.all())  # conduction asks for wall-wall pairs too
    plain = Solver(make_scene("hydrostatic_tank"), scheme="delta_sph")
    assert set(plain.relations) == {FLUID_RELATION, FLUID_FLUID, WALL_FROM_FLUID}
    assert plain.links.tolist() == [[True, True], [True, False]]  # no wall-wall pairs searched
    # what the search keeps: exactly the pairs of the union, counted against a search without links
    x = tank.state["x"]
    every = find_pairs(x, tank.neighbours.radius + tank.neighbours.skin, tank.box)
    kept = plain.links[plain.state.body[every.i], plain.state.body[every.j]]
    assert plain.last_pair_count == int(kept.sum()) < tank.last_pair_count == every.count


def test_a_wall_that_does_not_conduct_adds_no_pairs():
    scene = make_scene("heated_tank")
    scene.bodies = scene.bodies[:2] + (Body("wall", "wall"),)  # no material: an insulating wall
    scene.fields["conductivity"] = torch.where(scene.body == 2, 0.0, scene.fields["conductivity"])
    solver = Solver(scene, scheme="delta_sph")
    assert solver.links.tolist() == [[True, True, True], [True, True, True], [True, True, False]]
    assert CONDUCTING.links(scene.bodies).tolist() == [[True, True, False], [True, True, False],
                                                       [False, False, False]]


def test_conduction_leaves_the_flow_bit_for_bit_and_keeps_the_heat():
    """The fluid terms see only their relation's pairs: with the wall-wall pairs of conduction in the
    search the flow is bit-identical to the hydrostatic tank's, and the heat sum C T is conserved."""
    heated = Solver(make_scene("heated_tank"), scheme="delta_sph")
    plain = Solver(make_scene("hydrostatic_tank"), scheme="delta_sph")
    a, b = heated.run(0.1), plain.run(0.1)
    assert a.step == b.step > 100
    for name in ("x", "v", "rho", "p"):
        assert torch.equal(a[name], b[name]), name
    e0, e1 = heated.initial_totals["thermal"], heated.totals()["thermal"]
    assert abs(float((e1 - e0) / e0)) < 1e-14
    wall = a.body == 2
    assert float(a["T"][wall].max()) > 300.0 > float(a["T"][wall].min())  # warm and cold water heat the steel


def test_relations_orient_one_sided_pairs_and_refuse_duplicate_names():
    steel = named("steel")
    fluid, wall = Body("water", "fluid", named("water")), Body("tank", "wall", steel)
    one = torch.zeros(2, 2, dtype=torch.float64)
    x, body, bodies = assemble([(one, fluid), (one + 1, wall), (one + 2, fluid)])
    assert body.tolist() == [0, 0, 1, 1, 0, 0] and bodies == (fluid, wall)
    with pytest.raises(ValueError, match="unique"):
        assemble([(one, fluid), (one, Body("water", "wall"))])
    with pytest.raises(ValueError, match="role must be one of"):
        Body("x", "liquid")
    assert WALL_FROM_FLUID.orientation(bodies).tolist() == [False, True]  # one-sided: wall i <- fluid j
    assert FLUID_RELATION.orientation(bodies) is None  # two-sided: both ends act
    assert body_links([WALL_FROM_FLUID], bodies).tolist() == [[False, True], [True, False]]
    held = Body("cold_plate", "wall", steel, fixed=("T",), boundary={"temperature": 300.0})
    assert ISOTHERMAL.ends((fluid, held, Body("steel", "solid", steel)))[0].tolist() == [False, True, False]
    # a body that holds T but prescribes no temperature is not an isothermal wall
    assert not ISOTHERMAL.ends((Body("plate", "wall", steel, fixed=("T",)),))[0].any()
    assert not Relation(dest=("solid",), src=("fluid",)).acts_on(bodies)  # not built without a solid


def test_conduction_pair_flux_conserves_heat_and_gives_the_laplacian():
    """On a lattice with T = x^2 (lap T = 2; the slabs are periodic along y) every interior particle gets
    dT = k lap T / (rho c), and sum C dT = 0 to round-off over two bodies of different conductivity."""
    scene = make_scene("heat_slabs_2d", dx=0.004)
    x = scene.fields["x"]
    scene.fields["T"] = 300.0 + 1e3 * x[:, 0] ** 2
    solver = Solver(scene, scheme="wcsph")
    dT, c = solver.state["dT"], solver.state["heat_capacity"]
    assert abs(float((c * dT).sum()) / float((c * dT).abs().sum())) < 1e-13
    support = solver.kernel.support(solver.h)
    interior = (x[:, 0] < -support) & (x[:, 0] > -0.1 + support)  # inside the hot slab (k = 4, rho c = 1e6)
    expected = 4.0 * 1e3 * 2.0 / 1.0e6
    assert torch.allclose(dT[interior], torch.full_like(dT[interior], expected), rtol=0.023)  # measured 1.5 %


def test_gradcheck_of_conduction_steps():
    """Three steps of conduction are differentiable w.r.t. the initial temperatures and a conductivity."""
    scene = make_scene("heat_slabs", dx=0.01)
    assert scene.n == 20
    dt = 2.0

    def steps(t0, k_hot):
        scene.fields["T"] = t0
        scene.fields["conductivity"] = torch.where(scene.body == 0, k_hot, scene.fields["conductivity"])
        solver = Solver(scene, scheme="wcsph")
        state = solver.state
        for _ in range(3):
            state = solver.advance(state, dt)
        return state["T"] / 300.0

    t0 = scene.fields["T"].clone().requires_grad_(True)
    k = torch.tensor(4.0, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(steps, (t0, k), eps=1e-6, atol=1e-8, rtol=1e-6, check_undefined_grad=False)


def test_a_restarted_heat_run_continues_bit_for_bit():
    scene = make_scene("heat_square", dx=0.01)
    first = Solver(scene, scheme="wcsph")
    first.run(40.0)
    saved = first.state_dict()
    end = first.run(80.0)
    again = Solver(make_scene("heat_square", dx=0.01), scheme="wcsph")
    again.load_state_dict(saved)
    resumed = again.run(80.0)
    assert resumed.step == end.step and torch.equal(resumed["T"], end["T"])
