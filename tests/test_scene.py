"""Scene / Fluid / Numerics / Simulation input validation, and the lattice geometry.

Every bad input must raise ``ValueError`` whose message names the offending parameter,
and a bad Simulation must fail before any Taichi field or kernel is made.
"""

import math
import warnings

import numpy as np
import pytest

import taichi_mps as mps
import taichi_mps.simulation as simulation_module
from taichi_mps import geometry
from taichi_mps.numerics import Numerics, check_time_step
from taichi_mps.particles import Kind

L0 = 0.01
WATER = mps.Fluid("water", density=1000.0, kinematic_viscosity=1.0e-6)


def small_scene(fluid=WATER, gravity=(0.0, -9.81)):
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.1, 0.1))
    scene.block(fluid, (0.0, 0.0), (0.05, 0.05))
    scene.gravity = gravity
    return scene


@pytest.fixture
def no_kernels(monkeypatch):
    """Fail the test if the Simulation gets as far as allocating particle fields or
    initialising Taichi: validation must come first."""

    def forbidden(*args, **kwargs):
        raise AssertionError("Simulation allocated Taichi fields before validating its input")

    monkeypatch.setattr(simulation_module, "ParticleSet", forbidden)
    monkeypatch.setattr(simulation_module.runtime, "init", forbidden)


# -- Fluid ----------------------------------------------------------------------------------
@pytest.mark.parametrize("density", [0.0, -1.0, math.nan])
def test_fluid_density_must_be_positive(density):
    with pytest.raises(ValueError, match="density"):
        mps.Fluid("oil", density=density)


@pytest.mark.parametrize("nu", [-1e-6, math.nan])
def test_fluid_viscosity_must_be_non_negative(nu):
    with pytest.raises(ValueError, match="kinematic_viscosity"):
        mps.Fluid("oil", density=900.0, kinematic_viscosity=nu)


def test_fluid_valid_values_accepted():
    oil = mps.Fluid("oil", density=900.0, kinematic_viscosity=0.0)
    assert oil.dynamic_viscosity == 0.0
    assert mps.Fluid("honey", 1400.0, 1e-3).dynamic_viscosity == pytest.approx(1.4)


# -- Scene ----------------------------------------------------------------------------------
@pytest.mark.parametrize("spacing", [0.0, -0.01, math.nan, math.inf])
def test_scene_spacing_must_be_positive(spacing):
    with pytest.raises(ValueError, match="spacing"):
        mps.Scene(dim=2, spacing=spacing)


@pytest.mark.parametrize("dim", [0, 1, 4])
def test_scene_dim_must_be_2_or_3(dim):
    with pytest.raises(ValueError, match="dim"):
        mps.Scene(dim=dim, spacing=L0)


@pytest.mark.parametrize(
    "lo, hi",
    [
        ((-0.02, 0.0), (0.05, 0.05)),   # left of the tank
        ((0.0, 0.0), (0.05, 0.13)),     # above the tank
        ((0.05, 0.0), (0.03, 0.05)),    # hi < lo
    ],
)
def test_block_outside_tank(lo, hi):
    scene = mps.Scene(dim=2, spacing=L0).tank((0.0, 0.0), (0.1, 0.1))
    with pytest.raises(ValueError, match="block.*inside the tank"):
        scene.block(WATER, lo, hi)
    assert scene.blocks == []


def test_overlapping_blocks():
    scene = mps.Scene(dim=2, spacing=L0).tank((0.0, 0.0), (0.1, 0.1))
    scene.block(WATER, (0.0, 0.0), (0.05, 0.05))
    with pytest.raises(ValueError, match="overlaps"):
        scene.block(WATER, (0.04, 0.04), (0.08, 0.08))
    # touching faces is not an overlap
    scene.block(WATER, (0.05, 0.0), (0.08, 0.05))
    assert len(scene.blocks) == 2


def test_block_with_no_particle():
    scene = mps.Scene(dim=2, spacing=L0).tank((0.0, 0.0), (0.1, 0.1))
    # thinner than a spacing and between two site centres (0.015 and 0.025)
    with pytest.raises(ValueError, match="no particle"):
        scene.block(WATER, (0.016, 0.0), (0.024, 0.05))


def test_block_before_tank():
    with pytest.raises(ValueError, match="tank"):
        mps.Scene(dim=2, spacing=L0).block(WATER, (0.0, 0.0), (0.05, 0.05))


def test_block_needs_a_fluid():
    scene = mps.Scene(dim=2, spacing=L0).tank((0.0, 0.0), (0.1, 0.1))
    with pytest.raises(ValueError, match="fluid"):
        scene.block("water", (0.0, 0.0), (0.05, 0.05))


@pytest.mark.parametrize("g", [(0.0,), (0.0, -9.81, 0.0), (0.0, math.nan)])
def test_gravity_wrong_length(g):
    scene = mps.Scene(dim=2, spacing=L0)
    with pytest.raises(ValueError, match="gravity"):
        scene.gravity = g
    assert np.array_equal(scene.gravity, [0.0, 0.0])


def test_layout_needs_tank_and_fluid():
    with pytest.raises(ValueError, match="tank"):
        mps.Scene(dim=2, spacing=L0).layout()
    with pytest.raises(ValueError, match="fluid"):
        mps.Scene(dim=2, spacing=L0).tank((0.0, 0.0), (0.1, 0.1)).layout()


# -- Simulation -----------------------------------------------------------------------------
@pytest.mark.parametrize("dt", [0.0, -1e-3, math.nan, math.inf])
def test_simulation_dt_must_be_positive(no_kernels, dt):
    with pytest.raises(ValueError, match="dt"):
        mps.Simulation(small_scene(), dt=dt)


def test_simulation_dt_viscous_limit(no_kernels):
    nu = 1e-3
    honey = mps.Fluid("honey", density=1400.0, kinematic_viscosity=nu)
    limit = Numerics().viscous_limit * L0**2 / nu  # 0.2 l0^2 / nu by default
    with pytest.raises(ValueError, match="viscous limit"):
        mps.Simulation(small_scene(honey), dt=1.01 * limit)
    # the check itself: just below passes, just above raises
    check_time_step(0.99 * limit, L0, nu, Numerics())
    with pytest.raises(ValueError, match="viscous limit"):
        check_time_step(1.01 * limit, L0, nu, Numerics())
    # an inviscid fluid has no viscous limit
    check_time_step(1.0, L0, 0.0, Numerics())


def test_simulation_unknown_numerics(no_kernels):
    with pytest.raises(ValueError, match="unknown numerics.*toleranse") as info:
        mps.Simulation(small_scene(), dt=1e-3, toleranse=1e-6)
    assert "tolerance" in str(info.value)  # the known names are listed


@pytest.mark.parametrize(
    "name, value",
    [
        ("tolerance", 0),
        ("surface_beta", 2),
        ("solver", "foo"),
        ("source_term", "bar"),
        ("gradient", "max"),
        ("re_laplacian", 10.0),
        ("max_iterations", 0),
        ("courant_limit", math.nan),
        ("relaxation", "0.2"),
        ("clip_negative_pressure", 1),
        ("gradient_correction", "yes"),
        ("free_surface", "auto"),
        ("collision_distance", 1.0),
        ("restitution", -0.1),
    ],
)
def test_simulation_numerics_out_of_range(no_kernels, name, value):
    with pytest.raises(ValueError, match=f"numerics {name}"):
        mps.Simulation(small_scene(), dt=1e-3, **{name: value})


def test_simulation_needs_scene(no_kernels):
    with pytest.raises(ValueError, match="Scene"):
        mps.Simulation("scene", dt=1e-3)


def test_numerics_defaults_are_valid():
    num = Numerics().check()
    default = num.tolerance
    assert num.replace(tolerance=default / 10).tolerance == default / 10
    assert num.tolerance == default  # replace returns a copy
    assert num.re_max == max(num.re_number_density, num.re_gradient, num.re_laplacian)


# -- geometry --------------------------------------------------------------------------------
@pytest.mark.parametrize("lo, n, m", [((0.0, 0.0), 20, 13), ((-0.05, 0.1), 7, 11)])
def test_tank_wall_and_dummy_counts_2d(lo, n, m):
    lo = np.array(lo)
    scene = mps.Scene(dim=2, spacing=L0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a whole number of spacings: no snapping warning
        scene.tank(lo, lo + L0 * np.array([n, m]))
    assert list(scene.tank_geometry.counts) == [n, m]
    scene.block(WATER, lo, lo + L0 * np.array([n, m]))  # fill the whole tank
    layout = scene.layout()
    kind = layout.kind
    total = (n + 8) * (m + 8) - n * m
    walls = (n + 4) * (m + 4) - n * m
    assert np.sum(kind == Kind.FLUID) == n * m
    assert np.sum(kind == Kind.WALL) == walls
    assert np.sum(kind == Kind.DUMMY) == total - walls
    assert len(kind) == n * m + total
    assert np.all(layout.fluid[kind != Kind.FLUID] == -1)
    assert np.all(layout.fluid[kind == Kind.FLUID] == 0)

    # every particle on the lattice lo + (i + 0.5) l0, no two on the same site
    idx = (layout.position - lo) / L0 - 0.5
    sites = np.rint(idx).astype(int)
    assert np.allclose(idx, sites, atol=1e-9)
    assert len({tuple(s) for s in sites}) == len(sites)
    # fluid inside [0, N) x [0, M); walls in layers 1-2 outside it, dummies in layers 3-4
    below = np.clip(-sites, 0, None)
    above = np.clip(sites - (np.array([n, m]) - 1), 0, None)
    layer = np.maximum(below, above).max(axis=1)
    assert np.all(layer[kind == Kind.FLUID] == 0)
    assert set(layer[kind == Kind.WALL]) == {1, 2}
    assert set(layer[kind == Kind.DUMMY]) == {3, 4}
    for k in (1, 2, 3, 4):  # each ring is complete, corners included
        ring = (n + 2 * k) * (m + 2 * k) - (n + 2 * k - 2) * (m + 2 * k - 2)
        assert np.sum(layer == k) == ring


def test_tank_walls_3d_count():
    counts = np.array([3, 4, 5])
    pos, layer = geometry.tank_walls(counts, np.zeros(3), L0)
    assert len(pos) == np.prod(counts + 8) - np.prod(counts)
    assert np.sum(layer <= geometry.WALL_LAYERS) == np.prod(counts + 4) - np.prod(counts)
    assert set(np.unique(layer)) == {1, 2, 3, 4}


def test_fluid_positions_on_lattice():
    lo = np.array([-0.03, 0.02])
    scene = mps.Scene(dim=2, spacing=L0).tank(lo, lo + [0.2, 0.1])
    scene.block(WATER, lo + [0.02, 0.0], lo + [0.07, 0.04])
    oil = mps.Fluid("oil", density=900.0)
    scene.block(oil, lo + [0.1, 0.05], lo + [0.13, 0.1])
    layout = scene.layout()
    fluid = layout.kind == Kind.FLUID
    pos = layout.position[fluid]
    assert fluid.sum() == 5 * 4 + 3 * 5
    i = np.rint((pos - lo) / L0 - 0.5)
    assert np.allclose(pos, lo + (i + 0.5) * L0, rtol=0, atol=1e-12)
    water = layout.fluid[fluid] == 0
    assert water.sum() == 20 and scene.fluids == [WATER, oil]
    assert np.all(i[water].min(axis=0) == [2, 0]) and np.all(i[water].max(axis=0) == [6, 3])
    assert np.all(i[~water].min(axis=0) == [10, 5]) and np.all(i[~water].max(axis=0) == [12, 9])


@pytest.mark.parametrize("width", [0.2034, 0.1968])
def test_non_integer_tank_warns_and_snaps(width):
    scene = mps.Scene(dim=2, spacing=L0)
    with pytest.warns(UserWarning, match="whole number of spacings"):
        scene.tank((0.0, 0.0), (width, 0.1))
    t = scene.tank_geometry
    assert list(t.counts) == [20, 10]
    assert np.allclose(t.hi, [0.2, 0.1], rtol=0, atol=1e-12)
    scene.block(WATER, (0.0, 0.0), (0.2, 0.1))
    layout = scene.layout()
    assert np.sum(layout.kind == Kind.FLUID) == 200
    x = layout.position[:, 0]
    assert x.max() == pytest.approx(0.2 + 3.5 * L0, abs=1e-12)
    assert x[layout.kind == Kind.FLUID].max() == pytest.approx(0.2 - 0.5 * L0, abs=1e-12)


def test_no_kernels_guard_fires_on_valid_input(no_kernels):
    """The guard used above is live: a valid Simulation reaches field allocation."""
    with pytest.raises(AssertionError, match="before validating"):
        mps.Simulation(small_scene(), dt=1e-3)


# -- bugs found by these tests, now fixed ----------------------------------------------------
def test_float_max_iterations_rejected_or_honoured():
    try:
        sim = mps.Simulation(small_scene(), dt=1e-3, max_iterations=1000.0)
    except ValueError as error:  # fixed by rejecting it
        assert "max_iterations" in str(error)
        return
    sim.step()  # fixed by accepting it
    assert 0 < sim.last["ppe_iterations"] <= 1000


def test_numpy_float32_spacing_and_dt_accepted():
    scene = mps.Scene(dim=2, spacing=np.float32(0.01))
    assert scene.spacing == pytest.approx(0.01)
    check_time_step(np.float32(1e-3), L0, 1e-6, Numerics())


def test_fluid_non_numeric_density_is_a_value_error():
    with pytest.raises(ValueError, match="density"):
        mps.Fluid("oil", density="900")
