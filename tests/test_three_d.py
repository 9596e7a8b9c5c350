"""The kernels are written against dim: a small 3D column runs and feels gravity, its
frames show it from the side, and a resting spherical bubble holds its Laplace jump
2 sigma / R."""

import imageio.v2
import numpy as np
import pytest

import taichi_mps as mps
from taichi_mps import validation_bubbles as vb
from taichi_mps.operators import lattice_number_density
from taichi_mps.output import frame_view


def column(l0=0.02):
    scene = mps.Scene(dim=3, spacing=l0)
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6)
    scene.tank(lo=(0, 0, 0), hi=(0.12, 0.12, 0.16))
    scene.block(water, lo=(0, 0, 0), hi=(0.12, 0.12, 0.08))
    scene.gravity = (0.0, 0.0, -9.81)
    return mps.Simulation(scene, dt=1e-3)


def test_three_dimensional_column_runs():
    l0 = 0.02
    sim = column(l0)
    assert sim.lattice.n0 == lattice_number_density(3, 2.1)
    for _ in range(20):
        last = sim.step()
    state = sim.state()
    fluid = state["kind"] == mps.Kind.FLUID
    assert fluid.sum() == 6 * 6 * 4
    assert np.all(np.isfinite(state["pressure"]))
    bottom = fluid & (state["position"][:, 2] < 0.02)
    # The bottom layer carries the column: about rho g H (H = 0.08 m), well above zero.
    assert 0.3 * 1000 * 9.81 * 0.08 < state["pressure"][bottom].mean() < 2.0 * 1000 * 9.81 * 0.08
    assert last["max_speed"] < 0.1


def test_a_frame_is_a_side_view_of_the_middle_section(tmp_path):
    """Up is against gravity; the depth axis is cut at its middle (a projection along
    z, the former view, showed the column from above: the whole tank full)."""
    assert frame_view((0.0, 0.0, -9.81), (0, 0, 0), (1, 2, 3), 0.1) == ([0, 2], (1, 1.0, 0.1))
    assert frame_view((0.0, -9.81, 0.0), (0, 0, 0), (1, 2, 3), 0.1) == ([0, 1], (2, 1.5, 0.1))
    assert frame_view((0.0, 0.0, 0.0), (0, 0, 0), (1, 2, 3), 0.1)[0] == [0, 2]
    sim = column()
    sim.run(until=1e-3, every=1e-3, out=tmp_path, video=False, vtu=False, progress=False)
    image = imageio.v2.imread(tmp_path / "frame_00001.png")[..., :3].astype(int)
    plot = image[:, : 3 * image.shape[1] // 4]   # left of the colour bar
    # fluid: the colour map's pixels (walls, dummies, text and background are grey)
    rows, cols = np.nonzero(plot.max(axis=2) - plot.min(axis=2) > 30)
    height, width = np.ptp(rows) + 1, np.ptp(cols) + 1
    # the water is 0.12 m wide and 0.08 m high (from above: 0.12 by 0.12)
    assert 0.6 < height / width < 0.75, (height, width)


@pytest.mark.slow
def test_laplace_jump_of_a_resting_sphere():
    """Delta p = 2 sigma / R within 5% at R = 6 l0 (+3.8% here, over 100 steps, as over
    200; over 400 steps with 4 wall layers +3.8% at R = 6 l0 and +1.6% at 8 l0,
    BENCHMARKS.md): the curvature is the sum of both principal curvatures (with one, the
    jump would be half). The fastest particle stays below 2% of sigma / mu (0.20% here)."""
    r = vb.laplace(cells=6, steps=100, dim=3, wall_layers=1)
    assert abs(r["error"]) < 0.05, r
    assert r["max_speed_over_capillary"] < 0.02, r
