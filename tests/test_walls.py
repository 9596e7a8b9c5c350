"""Walls: the single-layer wall model (issue 3: the virtual sites stand in for wall
layers 2-4) and free-slip tank faces."""

import numpy as np
import pytest

import taichi_mps as mps
from taichi_mps.particles import Kind


def tank_sim(wall_layers, gravity=(0.0, 0.0)):
    scene = mps.Scene(dim=2, spacing=0.01)
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6)
    scene.tank((0.0, 0.0), (0.2, 0.2), wall_layers=wall_layers)
    scene.block(water, (0.0, 0.0), (0.2, 0.1))
    scene.gravity = gravity
    return mps.Simulation(scene, dt=5e-4)


def number_density(sim):
    sim.neighbors.build()
    sim.poisson.assemble(sim.dt)
    s = sim.state()
    return s, s["number_density"] / sim.lattice.n0


def test_single_layer_gives_the_full_number_density_at_rest():
    s1, n1 = number_density(tank_sim(1))
    s4, n4 = number_density(tank_sim(4))
    assert np.sum(s1["kind"] == Kind.DUMMY) == 0
    assert np.sum(s1["kind"] == Kind.WALL) < np.sum(s4["kind"] == Kind.WALL)
    fluid1, fluid4 = s1["kind"] == Kind.FLUID, s4["kind"] == Kind.FLUID
    # Same fluid lattice in both: the number densities agree particle by particle.
    assert np.allclose(s1["position"][fluid1], s4["position"][fluid4])
    assert np.allclose(n1[fluid1], n4[fluid4], rtol=1e-12)
    below_surface = fluid1 & (s1["position"][:, 1] < 0.1 - 2.5 * 0.01)
    assert np.allclose(n1[below_surface], 1.0, atol=1e-9)   # full lattice, walls included
    walls1 = s1["kind"] == Kind.WALL
    wet = walls1 & (s1["position"][:, 1] < 0.05) & (s1["position"][:, 1] > 0.0)
    assert np.allclose(n1[wet], 1.0, atol=1e-9)              # side walls beside the water


@pytest.mark.parametrize("wall_layers", [1, 4])
def test_both_wall_models_hold_a_resting_column(wall_layers):
    sim = tank_sim(wall_layers, gravity=(0.0, -9.81))
    for _ in range(200):
        last = sim.step()
    s = sim.state()
    fluid = s["kind"] == Kind.FLUID
    bottom = fluid & (s["position"][:, 1] < 0.01)
    rho_g_h = 1000.0 * 9.81 * 0.1
    assert abs(s["pressure"][bottom].mean() / rho_g_h - 1.0) < 0.1
    assert last["max_speed"] < 0.05 * np.sqrt(9.81 * 0.1)


@pytest.mark.parametrize("wall_layers", [1, 4])
def test_a_particle_aimed_between_two_wall_particles_bounces(wall_layers):
    """The collision model's wall is the plane of the first wall row: a particle at the
    centre of the gap between two wall particles is never within 0.5 l0 of either, and
    with the textbook's wall-particle pairs the 4-layer wall let it through (its lowest
    centre 0.98 l0 below the inner face, past the first row at 0.5 l0), and the 1-layer
    wall let it come to 0.26 l0 of the row."""
    spacing = 0.01
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank((0.0, 0.0), (0.1, 0.1), wall_layers=wall_layers)
    scene.block(mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6),
                (0.04, 0.02), (0.05, 0.03))          # one site, (0.045, 0.025)
    sim = mps.Simulation(scene, dt=1e-3)
    s = sim.particles.to_numpy()
    i = int(np.flatnonzero(s["kind"] == Kind.FLUID)[0])
    s["position"][i] = (0.05, 0.025)   # over the gap between the floor's x = 0.045 and 0.055
    s["velocity"][i] = (0.0, -3.0)     # Courant 0.3
    sim.particles.position.from_numpy(s["position"])
    sim.particles.velocity.from_numpy(s["velocity"])
    sim.neighbors.invalidate()
    lowest = np.inf
    for _ in range(30):
        sim.step()
        lowest = min(lowest, float(sim.particles.position.to_numpy()[i, 1]))
    assert lowest > 0.0    # within the inner face: the collision distance (0.9 l0) off the row
    assert sim.particles.velocity.to_numpy()[i, 1] > 0.0   # bounced


def test_wall_layers_must_be_one_or_four():
    scene = mps.Scene(dim=2, spacing=0.01)
    with pytest.raises(ValueError, match="wall_layers"):
        scene.tank((0.0, 0.0), (0.2, 0.2), wall_layers=2)


@pytest.mark.parametrize("slip", [(), ("x-",)])
def test_a_free_slip_face_takes_no_shear(slip):
    """A block sliding up along the x- face at U, no gravity: one step later the column
    against the face still moves at U next to a free-slip face (its ghosts carry the
    mirrored velocity: no shear), and has lost a share of it next to a no-slip one."""
    l0, speed = 0.01, 0.1
    fluid = mps.Fluid("oil", density=1000.0, kinematic_viscosity=1e-2)
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (0.2, 0.3), slip=slip)
    scene.block(fluid, (0.0, 0.1), (0.1, 0.2))
    sim = mps.Simulation(scene, dt=1e-3, collision_distance=0.0)
    s = sim.state()
    moving = s["kind"] == Kind.FLUID
    v = sim.particles.velocity.to_numpy()
    v[: len(moving)][moving] = (0.0, speed)
    sim.particles.velocity.from_numpy(v)
    sim.step()
    s = sim.state()
    x = s["position"]
    column = moving & (x[:, 0] < l0) & (x[:, 1] > 0.13) & (x[:, 1] < 0.17)
    ratio = s["velocity"][column, 1] / speed
    if slip:
        assert np.allclose(ratio, 1.0, atol=1e-6)
    else:
        assert np.all(ratio < 0.9)


@pytest.mark.parametrize("kwargs, message", [
    ({"slip": ("left",)}, "tank slip must be a collection of faces from"),
    ({"slip": "x-"}, "tank slip must be a collection of faces from"),
    ({"slip": ("x-",), "wall_layers": 1}, "free-slip tank faces need wall_layers=4"),
])
def test_slip_faces_input_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        mps.Scene(dim=2, spacing=0.01).tank((0.0, 0.0), (0.2, 0.2), **kwargs)
