"""Adami et al. (2012) wall model: extrapolated wall pressure and ghost velocity."""
import pytest
import torch

from torchsph.kernels import get_kernel
from torchsph.neighbours import Box, find_pairs
from torchsph.bodies import FLUID_RELATION, WALL, Body
from torchsph.materials import Fluid
from torchsph.operators import PairCache
from torchsph.eos import Tait
from torchsph.scenes import make_scene
from torchsph.state import Kind, State
from torchsph.terms import WallGhostVelocity, WallPressure
from torchsph.terms.walls import WALL_FROM_FLUID

G, RHO0 = 9.81, 1000.0


def _tank_state(dx=0.05, depth=1.0):
    scene = make_scene("hydrostatic_tank", dx=dx, depth=depth)
    x = scene.fields["x"]
    z = x[:, -1]
    p = RHO0 * G * (depth - z)  # exact hydrostatic field, continued into the wall
    fields = dict(scene.fields, p=torch.where(scene.kind == Kind.FLUID, p, torch.zeros_like(p)))
    state = State(fields, scene.kind, body=scene.body, bodies=scene.bodies)
    kern = get_kernel("wendland", 2)
    h = 1.5 * dx
    box = Box.from_bounds(scene.box_lo, scene.box_hi, dtype=x.dtype)
    pairs = find_pairs(x, kern.support(h), box, links=(scene.body, FLUID_RELATION.links(scene.bodies)))
    return state, PairCache(pairs, state, kern, h), p, scene


def test_wall_pressure_extrapolates_hydrostatics_into_the_floor():
    state, cache, p_exact, scene = _tank_state()
    out = WallPressure(Tait(RHO0, 31.3), [0.0, -G])(state, cache.of(WALL_FROM_FLUID))
    x = state["x"]
    # floor particles under the middle of the tank, away from the corners, that see fluid
    floor = (scene.kind == Kind.WALL) & (x[:, 1] < 0) & (x[:, 0] > 0.2) & (x[:, 0] < 0.8) & (x[:, 1] > -0.1)
    err = (out["p"][floor] - p_exact[floor]).abs().max() / (RHO0 * G)
    assert err < 0.01  # within 1 cm of water column of the exact value
    # the wall density is the inverse equation of state of the wall pressure
    torch.testing.assert_close(out["rho"][floor], Tait(RHO0, 31.3).density(out["p"][floor]))


def test_wall_moving_with_gravity_sees_no_hydrostatic_term():
    state, cache, _, scene = _tank_state()
    free_fall = WallPressure(Tait(RHO0, 31.3), [0.0, -G], wall_acceleration=[0.0, -G])(state, cache.of(WALL_FROM_FLUID))
    floor = (scene.kind == Kind.WALL) & (state["x"][:, 1] < 0) & (state["x"][:, 1] > -0.1) \
        & (state["x"][:, 0] > 0.2) & (state["x"][:, 0] < 0.8)
    # (g - a_w) = 0: the wall pressure is the kernel average of the fluid pressure, below the exact one
    assert (free_fall["p"][floor] < RHO0 * G * (1.0 - state["x"][floor, 1])).all()
    assert (free_fall["p"][floor] > 0).all()


def test_ghost_velocity_mirrors_the_fluid_for_no_slip():
    state, cache, _, scene = _tank_state()
    v = torch.zeros_like(state["x"])
    v[scene.kind == Kind.FLUID, 0] = 1.0  # uniform shear-free slip velocity along the floor
    state = state.replace(fields={"v": v})
    cache.refresh(state, ["v"])
    out = WallGhostVelocity()(state, cache.of(WALL_FROM_FLUID))["v_ghost"]
    seen = (scene.kind == Kind.WALL) & (state["x"][:, 1] < 0) & (state["x"][:, 1] > -0.1) \
        & (state["x"][:, 0] > 0.2) & (state["x"][:, 0] < 0.8)
    # v_ghost = 2 v_w - v~ = -1 for a fixed wall under fluid moving at +1
    torch.testing.assert_close(out[seen, 0], torch.full_like(out[seen, 0], -1.0))
    assert (out[scene.kind == Kind.FLUID] == v[scene.kind == Kind.FLUID]).all()


@pytest.mark.parametrize("name, dx", [("hydrostatic_tank", 0.1), ("dam_break_2d", 0.2), ("dam_break_3d", 0.25),
                                      ("dam_break_wall_pressure", 0.2), ("jet_impact", 0.02),
                                      ("poiseuille", 1e-4), ("couette", 1e-4), ("lid_driven_cavity", 0.1),
                                      ("sod_shock_tube", 0.05)])
def test_every_scene_with_walls_gives_its_wall_particles_unit_normals_into_the_fluid(name, dx):
    """The one-sided Riemann wall poses its problem along these normals (terms.riemann.RiemannWall)."""
    scene = make_scene(name, dx=dx)
    normal, x = scene.fields["wall_normal"], scene.fields["x"]
    wall, fluid = scene.kind == Kind.WALL, scene.kind == Kind.FLUID
    assert torch.equal(normal[fluid], torch.zeros_like(normal[fluid]))
    torch.testing.assert_close(normal[wall].norm(dim=-1), torch.ones(int(wall.sum()), dtype=normal.dtype))
    # from each wall particle, its normal points towards the nearest fluid particle
    nearest = x[fluid][torch.cdist(x[wall], x[fluid]).argmin(dim=1)]
    assert ((normal[wall] * (nearest - x[wall])).sum(-1) > 0).all()


def _splash_under_a_roof(release: bool, rho_splash: float = 700.0):
    """One fluid particle alone in a closed box (no gravity), 2.5 dx under the roof's face (out of the
    walls' reach) and flying up at 2 m/s, its density rho_splash (700: in tension, as a splash torn off
    the bulk keeps it); returns the solver."""
    from torchsph.scenes.base import Scene
    from torchsph.scenes.geometry import tank_walls, wall_normals
    from torchsph.solver import Solver
    dx, size = 0.05, [0.5, 0.5]
    walls = tank_walls(size, dx, 3, open_top=False, dtype=torch.float64)
    x = torch.cat([torch.tensor([[0.2625, size[1] - 2.5 * dx]], dtype=torch.float64), walls])
    body = torch.tensor([0] + [1] * len(walls))
    rho = torch.full((len(x),), RHO0, dtype=torch.float64)
    rho[0] = rho_splash
    v = torch.zeros_like(x)
    v[0, 1] = 2.0
    scene = Scene(name="splash", dx=dx, body=body, bodies=(Body("fluid", "fluid", Fluid(RHO0, c0=20.0)), WALL),
                  fields={"x": x, "v": v, "rho": rho, "m": torch.full_like(rho, RHO0 * dx ** 2),
                          "wall_normal": wall_normals(x, [0.0, 0.0], size)},
                  box_lo=[-0.2, -0.2], box_hi=[0.7, 0.7], periodic=[False, False],
                  effects=("splash_tension_release",) if release else (),
                  physics={"g": [0.0, 0.0]}, scales={"L": 0.5})
    return Solver(scene, scheme="wcsph", dtype=torch.float64)


@pytest.mark.parametrize("release", [False, True])
def test_a_splash_in_tension_is_not_pulled_into_the_roof(release):
    """Without the release the roof extrapolates the splash's tension (p_w ~ p_i < 0) and pulls it in:
    it crosses the face (y > 0.5) within 0.1 s. With it the density has relaxed to rho0 (within a few
    h / c0) before the particle reaches the roof, which pushes it back before the face."""
    solver = _splash_under_a_roof(release)
    top = []
    solver.run(0.1, progress=lambda s: top.append(float(s["x"][0, 1])))
    if release:
        assert max(top) < 0.5, max(top)
        assert solver.state["v"][0, 1] < 0.0  # turned back by the roof
    else:
        assert max(top) > 0.5, max(top)


def test_the_release_leaves_compressed_splashes_and_the_bulk_alone():
    from torchsph.terms import SplashTensionRelease
    state, cache, _, scene = _tank_state()
    fluid = scene.kind == Kind.FLUID
    rho = torch.where(fluid, torch.full_like(state["rho"], 900.0), state["rho"])  # the bulk in tension
    state = state.replace(fields={"rho": rho})
    term = SplashTensionRelease(RHO0, 31.3, 1.5 * 0.05, 3 * 0.05)
    assert torch.equal(term(state, cache)["drho"], torch.zeros_like(rho))  # every fluid particle has neighbours
    solver = _splash_under_a_roof(True, rho_splash=1100.0)  # a compressed splash keeps its density
    assert float(solver.state["drho"][0]) == 0.0
    solver = _splash_under_a_roof(True, rho_splash=900.0)  # out of the walls' reach: the release alone
    torch.testing.assert_close(solver.state["drho"][0], torch.tensor(100.0 * 20.0 / (1.5 * 0.05), dtype=torch.float64))
