"""Cell grid + Verlet list against a brute-force (k-d tree) neighbour search."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import taichi_mps as mps
from taichi_mps.particles import Kind

L0 = 0.01
DT = 2e-3


@pytest.fixture(scope="module")
def sim():
    """A block hanging in mid-air in a 0.2 m x 0.2 m tank, under gravity (it falls)."""
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1.0e-6)
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.2, 0.2))
    scene.block(water, (0.04, 0.06), (0.14, 0.14))
    scene.gravity = (0.0, -9.81)
    s = mps.Simulation(scene, dt=DT)
    s.initial = s.state()
    return s


def reset(sim, position):
    p = sim.particles
    p.position.from_numpy(np.asarray(position, dtype=np.float64))
    p.velocity.from_numpy(np.zeros((p.capacity, p.dim)))
    p.pressure.from_numpy(np.zeros(p.capacity))
    sim.neighbors.build()
    sim.neighbors.max_displacement[None] = 0.0


def brute_pairs(pos, kind, radius):
    """(i, j): i fluid or wall, j any active particle, 0 < |x_j - x_i| < radius."""
    tree = cKDTree(pos)
    raw = tree.query_pairs(radius * (1 + 1e-9), output_type="ndarray")
    ij = np.concatenate([raw, raw[:, ::-1]])
    d = np.linalg.norm(pos[ij[:, 1]] - pos[ij[:, 0]], axis=1)
    ij = ij[(d > 0) & (d < radius)]
    ok = np.isin(kind[ij[:, 0]], [Kind.FLUID, Kind.WALL]) & (kind[ij[:, 1]] != Kind.INACTIVE)
    return {(int(i), int(j)) for i, j in ij[ok]}


def radii(sim):
    num = sim.numerics
    return {"laplacian": num.re_laplacian * L0, "number_density": num.re_number_density * L0}


def current(sim):
    return sim.particles.position.to_numpy(), sim.particles.kind.to_numpy()


def perturbed(sim, amplitude, seed):
    pos, kind = sim.initial["position"].copy(), sim.initial["kind"]
    fluid = kind == Kind.FLUID
    rng = np.random.default_rng(seed)
    pos[fluid] += rng.uniform(-amplitude, amplitude, (fluid.sum(), 2)) * L0
    return pos


def test_build_matches_brute_force(sim):
    reset(sim, perturbed(sim, 0.3, seed=1))
    pos, kind = current(sim)
    for name, radius in radii(sim).items():
        got, want = sim.neighbors.pairs(radius), brute_pairs(pos, kind, radius)
        assert got == want, (name, len(got - want), len(want - got))
        kinds = {(kind[i], kind[j]) for i, j in want}
        # the comparison covers fluid-fluid, fluid-wall, wall-wall and wall-dummy pairs
        assert {(Kind.FLUID, Kind.FLUID), (Kind.WALL, Kind.WALL),
                (Kind.WALL, Kind.DUMMY)} <= kinds, name
        assert not any(kind[i] == Kind.DUMMY for i, _ in want)


def brute_number_density(pos, kind, re):
    tree = cKDTree(pos)
    n = np.zeros(len(pos))
    for i, j in tree.query_pairs(re * (1 + 1e-9), output_type="ndarray"):
        r = np.linalg.norm(pos[j] - pos[i])
        if 0 < r < re:
            n[i] += re / r - 1.0
            n[j] += re / r - 1.0
    return n


def test_small_moves_keep_the_list_exact(sim):
    """Moves of less than skin/2 after a build: the stored list, re-measured with the
    current positions, still finds every pair; so do the kernels (for_each)."""
    start = perturbed(sim, 0.3, seed=2)
    reset(sim, start)
    builds = sim.neighbors.builds
    kind = sim.initial["kind"]
    fluid = kind == Kind.FLUID
    rng = np.random.default_rng(3)
    angle = rng.uniform(0, 2 * np.pi, fluid.sum())
    length = rng.uniform(0.0, 0.49 * sim.numerics.neighbor_skin, fluid.sum()) * L0
    moved = start.copy()
    moved[fluid] += length[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    sim.particles.position.from_numpy(moved)

    for name, radius in radii(sim).items():
        want = brute_pairs(moved, kind, radius)
        assert want != brute_pairs(start, kind, radius), "the move should change the pairs"
        assert sim.neighbors.pairs(radius) == want, name
    assert sim.neighbors.builds == builds

    # a real kernel: the number density n* of the PPE assembly goes through for_each
    sim.poisson.assemble(sim.dt)
    assert sim.neighbors.builds == builds
    n = sim.particles.number_density.to_numpy()
    re = sim.lattice.re_n
    want = brute_number_density(moved, kind, re)
    rows = np.isin(kind, [Kind.FLUID, Kind.WALL])
    assert np.allclose(n[rows], want[rows], rtol=1e-12, atol=0)


def test_update_rebuilds_past_half_skin(sim):
    """update() reads the displacement the moving kernels record: a rebuild past
    skin/2, none below it."""
    reset(sim, sim.initial["position"])
    nb = sim.neighbors
    builds = nb.builds
    nb.max_displacement[None] = 0.49 * nb.skin
    nb.update()
    assert nb.builds == builds
    nb.max_displacement[None] = 0.51 * nb.skin
    nb.update()
    assert nb.builds == builds + 1
    assert nb.max_displacement[None] == 0.0


def test_steps_track_displacement_and_rebuild(sim):
    """A falling block: after every step the list matches a brute-force search, the
    kernels that move particles record their displacement since the last build, and
    the list gets rebuilt as the block falls."""
    reset(sim, sim.initial["position"])
    nb = sim.neighbors
    kind = sim.initial["kind"]
    fluid = kind == Kind.FLUID
    builds0 = nb.builds
    for step in range(20):
        sim.step()
        pos = sim.particles.position.to_numpy()
        reference = nb.reference.to_numpy()
        displacement = np.linalg.norm(pos[fluid] - reference[fluid], axis=1).max()
        assert nb.max_displacement[None] >= displacement * (1 - 1e-12)
        assert displacement < nb.skin  # the list is still exact
        radius = radii(sim)["laplacian"] if step % 2 else radii(sim)["number_density"]
        assert nb.pairs(radius) == brute_pairs(pos, kind, radius), f"step {step}"
    fall = sim.initial["position"][fluid, 1] - pos[fluid, 1]
    assert fall.min() > 1.5 * nb.skin  # the block fell several skin/2 ...
    assert nb.builds - builds0 >= 3    # ... and the list was rebuilt on the way
