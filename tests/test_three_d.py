"""The kernels are written against dim: a small 3D column runs and feels gravity."""

import numpy as np

import taichi_mps as mps
from taichi_mps.operators import lattice_number_density


def test_three_dimensional_column_runs():
    l0 = 0.02
    scene = mps.Scene(dim=3, spacing=l0)
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6)
    scene.tank(lo=(0, 0, 0), hi=(0.12, 0.12, 0.16))
    scene.block(water, lo=(0, 0, 0), hi=(0.12, 0.12, 0.08))
    scene.gravity = (0.0, 0.0, -9.81)
    sim = mps.Simulation(scene, dt=1e-3)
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
