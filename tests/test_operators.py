"""MPS operators: lattice constants, and the Laplacian / gradient models through the
real kernels on an ideal lattice, where they are exact for quadratic / linear fields."""

import numpy as np
import pytest

import taichi_mps as mps
from taichi_mps import operators
from taichi_mps.particles import Kind

L0 = 0.01
NU = 1.0e-3          # viscous limit 0.2 l0^2 / nu = 0.02 s
DT = 1.0e-3
RHO = 1000.0

# re: (n0 2D, lambda 2D, n0 3D, lambda 3D), lambda in units of l0^2
TABLE = {
    2.1: (6.5397, 1.3884, 14.419, 1.7017),
    3.1: (18.976, 2.4485, 54.321, 3.2434),
    4.0: (35.609, 3.7071, 123.99, 5.2120),
}


@pytest.mark.parametrize("re", sorted(TABLE))
def test_lattice_constants_table(re):
    n2, l2, n3, l3 = TABLE[re]
    assert operators.lattice_number_density(2, re) == pytest.approx(n2, rel=1e-4)
    assert operators.lattice_lambda(2, re) == pytest.approx(l2, rel=1e-4)
    assert operators.lattice_number_density(3, re) == pytest.approx(n3, rel=1e-4)
    assert operators.lattice_lambda(3, re) == pytest.approx(l3, rel=1e-4)
    # lambda is an area: it scales with l0^2, n0 does not depend on l0
    assert operators.lattice_lambda(2, re, spacing=L0) == pytest.approx(l2 * L0**2, rel=1e-4)


def test_lattice_constants_reach_the_simulation_numerics():
    from taichi_mps.numerics import LatticeConstants, Numerics

    lat = LatticeConstants.of(2, L0, Numerics(re_gradient=2.1, re_laplacian=4.0))
    assert lat.n0 == pytest.approx(TABLE[2.1][0], rel=1e-4)
    assert lat.n0_grad == pytest.approx(TABLE[2.1][0], rel=1e-4)
    assert lat.n0_lap == pytest.approx(TABLE[4.0][0], rel=1e-4)
    assert lat.lam == pytest.approx(TABLE[4.0][1] * L0**2, rel=1e-4)
    assert lat.re_lap == pytest.approx(4.0 * L0)


def make_sim(gradient, corrected=False):
    """A 14 x 14 viscous block filling the lower-left of a tank, no gravity."""
    fluid = mps.Fluid("syrup", density=RHO, kinematic_viscosity=NU)
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.2, 0.2))
    scene.block(fluid, (0.0, 0.0), (0.14, 0.14))
    sim = mps.Simulation(scene, dt=DT, gradient=gradient, gradient_correction=corrected,
                         collision_distance=0.0)
    sim.initial = sim.state()
    return sim


@pytest.fixture(scope="module")
def sims():
    cache = {}

    def get(gradient, corrected=False):
        if (gradient, corrected) not in cache:
            cache[gradient, corrected] = make_sim(gradient, corrected)
        return cache[gradient, corrected]

    return get


def interior(sim, radius):
    """Fluid particles whose whole neighbourhood within ``radius`` is fluid and a full
    lattice (no free surface, no wall inside it)."""
    pos, kind = sim.initial["position"], sim.initial["kind"]
    fluid = kind == Kind.FLUID
    offsets = operators.lattice_offsets(2, radius / L0) * L0
    fluid_sites = {tuple(np.rint(p / L0 - 0.5).astype(int)) for p in pos[fluid]}
    keep = np.zeros(len(pos), bool)
    for i in np.nonzero(fluid)[0]:
        keep[i] = all(
            tuple(np.rint((pos[i] + o) / L0 - 0.5).astype(int)) in fluid_sites for o in offsets
        )
    return keep


def reset(sim, velocity=None, pressure=None):
    p = sim.particles
    n = p.capacity
    p.position.from_numpy(sim.initial["position"])
    p.velocity.from_numpy(np.zeros((n, 2)) if velocity is None else velocity)
    p.pressure.from_numpy(np.zeros(n) if pressure is None else pressure)
    sim.neighbors.build()


def test_viscosity_is_exact_for_a_quadratic(sims):
    sim = sims("min")
    assert [e.name for e in sim.explicit.effects] == ["viscosity"]
    pos, kind = sim.initial["position"], sim.initial["kind"]
    x, y = pos[:, 0], pos[:, 1]
    fluid = kind == Kind.FLUID
    u = np.zeros_like(pos)
    u[fluid, 0] = x[fluid] ** 2 + y[fluid] ** 2                            # lap = 4
    u[fluid, 1] = 0.5 * x[fluid] ** 2 - 2.0 * y[fluid] ** 2 + 3 * x[fluid] * y[fluid] + y[fluid]
    lap = np.array([4.0, 1.0 - 4.0])                                        # lap = -3
    reset(sim, velocity=u)
    sim.explicit.run(DT)
    u_star = sim.explicit.velocity_star.to_numpy()
    inner = interior(sim, sim.lattice.re_lap)
    assert inner.sum() >= 16
    accel = (u_star[inner] - u[inner]) / DT
    assert np.allclose(accel, NU * lap, rtol=1e-6, atol=0)
    # the explicit stage applied it: u <- u*, r <- r + dt u*
    got = sim.particles.velocity.to_numpy()
    assert np.array_equal(got[fluid], u_star[fluid])
    assert np.allclose(sim.particles.position.to_numpy()[fluid],
                       pos[fluid] + DT * u_star[fluid], rtol=0, atol=1e-15)
    # walls do not move and keep u = 0
    assert np.array_equal(got[~fluid], u[~fluid])
    # near the walls (u = 0 there) the Laplacian sees the jump: the check above is
    # restricted for a reason
    edge = fluid & ~inner
    assert not np.allclose((u_star[edge] - u[edge]) / DT, NU * lap, rtol=1e-3)


@pytest.mark.parametrize("gradient", ["min", "difference"])
def test_pressure_gradient_is_exact_for_a_linear_field(sims, gradient):
    sim = sims(gradient)
    assert sim.numerics.gradient == gradient
    pos = sim.initial["position"]
    a, b, c = 1.2e3, -2.5e3, 3.0e2
    p = a * pos[:, 0] + b * pos[:, 1] + c
    reset(sim, pressure=p)
    sim.gradient.correct(DT)
    correction = sim.gradient.correction.to_numpy()
    inner = interior(sim, sim.lattice.re_grad)
    assert inner.sum() >= 50
    want = -DT / RHO * np.array([a, b])
    assert np.allclose(correction[inner], want, rtol=1e-9, atol=0)
    # the correction is applied to the velocity and the position
    fluid = sim.initial["kind"] == Kind.FLUID
    assert np.allclose(sim.particles.velocity.to_numpy()[fluid], correction[fluid],
                       rtol=0, atol=1e-18)
    assert np.allclose(sim.particles.position.to_numpy()[fluid],
                       pos[fluid] + DT * correction[fluid], rtol=0, atol=1e-15)


def test_corrected_gradient_is_exact_for_a_linear_field_off_the_lattice(sims):
    """The corrective matrix makes the p_j - p_i part exact for a linear field on a
    disordered arrangement and next to the walls and the free surface, where the plain
    sum, normalised by the lattice's n0, is not; where the matrix is near singular (det
    below a quarter of the lattice's: a particle sticking out of the free face) the
    plain sum is kept."""
    from scipy.spatial import cKDTree

    plain, corrected = sims("difference"), sims("difference", corrected=True)
    pos, kind = plain.initial["position"].copy(), plain.initial["kind"]
    fluid = kind == Kind.FLUID
    rng = np.random.default_rng(7)
    pos[fluid] += rng.uniform(-0.2, 0.2, (fluid.sum(), 2)) * L0
    a, b = 1.2e3, -2.5e3
    want = -DT / RHO * np.array([a, b])
    got = {}
    for sim in (plain, corrected):
        sim.particles.position.from_numpy(pos)
        sim.particles.velocity.from_numpy(np.zeros_like(pos))
        sim.particles.pressure.from_numpy(a * pos[:, 0] + b * pos[:, 1] + 300.0)
        sim.neighbors.build()
        sim.gradient.correct(DT)
        got[sim] = sim.gradient.correction.to_numpy()
    # det M_i / det M of the lattice, M_i = sum_j w e e^T over the pressure carriers
    re = corrected.lattice.re_grad
    carriers = np.flatnonzero(kind != Kind.DUMMY)
    tree = cKDTree(pos[carriers])
    ratio = np.zeros(len(pos))
    for i in np.flatnonzero(fluid):
        m = np.zeros((2, 2))
        for j in carriers[tree.query_ball_point(pos[i], re)]:
            r = np.linalg.norm(pos[j] - pos[i])
            if 0 < r < re:
                e = (pos[j] - pos[i]) / r
                m += (re / r - 1.0) * np.outer(e, e)
        ratio[i] = np.linalg.det(m) / (corrected.lattice.n0_grad / 2) ** 2
    well = fluid & (ratio > 0.3)
    poor = fluid & (ratio < 0.2)
    assert well.sum() > 0.9 * fluid.sum() and poor.sum() >= 1

    def error(sim, which):
        return np.abs(got[sim][which] - want).max() / np.abs(want).max()

    assert error(corrected, well) < 1e-9
    assert error(plain, well) > 0.05   # the walls' dummies, the free faces, the disorder
    assert np.allclose(got[corrected][poor], got[plain][poor], rtol=1e-12, atol=0)
