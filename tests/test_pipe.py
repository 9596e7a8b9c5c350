"""Pipe flow with pressure-fixed inlet and outlet (issue 3), on a short coarse channel:
L = 0.6 m, h = 0.2 m, l0 = 0.02 m, nu = 1e-2 m^2/s, G = 500 Pa/m as in the paper's case, with
the numerics of scenes/poiseuille.py."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import taichi_mps as mps
from taichi_mps.particles import Kind
from taichi_mps.validation import poiseuille_series

L, H, L0, NU, RHO, G = 0.6, 0.2, 0.02, 1e-2, 1000.0, 500.0


def pipe_sim(inlet=G * L, outlet=0.0, wall_layers=4, **numerics):
    fluid = mps.Fluid("liquid", density=RHO, kinematic_viscosity=NU)
    scene = mps.Scene(dim=2, spacing=L0)
    scene.pipe(fluid, length=L, height=H, inlet_pressure=inlet, outlet_pressure=outlet,
               wall_layers=wall_layers)
    settings = {"clip_negative_pressure": False, "source_term": "divergence",
                "free_surface": False, "gradient_correction": True, **numerics}
    return mps.Simulation(scene, dt=2e-4, **settings)


@pytest.fixture(scope="module")
def run_to_one_second():
    sim = pipe_sim()
    fluid0 = int(np.sum(sim.state()["kind"] == Kind.FLUID))
    closest = np.inf
    while sim.time < 1.0 - 1e-9:
        sim.step()
        created = int(sim.boundaries.counts[0])
        if created:
            s = sim.state()
            active = (s["kind"] != Kind.INACTIVE) & (s["kind"] != Kind.MIRROR)
            tree = cKDTree(s["position"][active])
            ids = sim.boundaries.created.to_numpy()[:created]
            d, _ = tree.query(s["position"][ids], k=2)
            closest = min(closest, d[:, 1].min())
    return sim, fluid0, closest


def test_inflow_and_outflow_keep_the_particle_count(run_to_one_second):
    sim, fluid0, _ = run_to_one_second
    created, removed = sim.boundaries.totals
    assert removed > 0 and created > 0
    fluid = int(np.sum(sim.state()["kind"] == Kind.FLUID))
    assert abs(fluid - fluid0) <= 0.03 * fluid0, (fluid, fluid0, created, removed)


def test_new_particles_keep_their_distance(run_to_one_second):
    _, _, closest = run_to_one_second
    assert closest >= 0.5 * L0


def start_up_error(sim):
    s = sim.state()
    fluid = s["kind"] == Kind.FLUID
    mid = fluid & (np.abs(s["position"][:, 0] - L / 2) < 2 * L0)
    rows = np.clip(np.floor(s["position"][mid, 1] / L0).astype(int), 0, 9)
    u = np.bincount(rows, weights=s["velocity"][mid, 0], minlength=10) / np.bincount(rows, minlength=10)
    y = (np.arange(10) + 0.5) * L0
    exact = poiseuille_series(y, sim.time, G, H, RHO * NU, RHO)
    u_max = G * H**2 / (8 * RHO * NU)
    return np.sqrt(np.mean((u - exact) ** 2)) / u_max, u, exact


def test_start_up_follows_the_series_solution(run_to_one_second):
    error, u, exact = start_up_error(run_to_one_second[0])
    assert error < 0.05, (u, exact)


def test_the_planes_hold_their_pressures(run_to_one_second):
    """The pressure of the inner fluid, a line in x, meets the imposed pressures at the
    planes themselves (with mirrors all at the plane's pressure it met them ~1.3 l0
    beyond: 289 Pa at the inlet, 4.1 Pa at the outlet)."""
    s = run_to_one_second[0].state()
    x, p = s["position"], s["pressure"]
    inner = ((s["kind"] == Kind.FLUID) & (np.abs(x[:, 0] - L / 2) < L / 4)
             & (x[:, 1] > 2 * L0) & (x[:, 1] < H - 2 * L0))
    slope, at_inlet = np.polyfit(x[inner, 0], p[inner], 1)
    at_outlet = at_inlet + slope * L
    assert abs(at_inlet - G * L) < 0.02 * G * L and abs(at_outlet) < 0.02 * G * L, (at_inlet, at_outlet)


def test_single_layer_wall_pipe_follows_the_series_solution():
    sim = pipe_sim(wall_layers=1)
    assert "single_layer_wall" in sim.effects
    while sim.time < 1.0 - 1e-9:
        sim.step()
    error, u, exact = start_up_error(sim)
    assert error < 0.05, (u, exact)


def test_equal_pressures_leave_the_fluid_at_rest():
    sim = pipe_sim(inlet=200.0, outlet=200.0)
    for _ in range(200):
        last = sim.step()
    assert last["max_speed"] < 1e-6
    assert sim.boundaries.totals == [0, 0]


@pytest.mark.parametrize("kwargs, match", [
    ({"length": 0.1}, "length"),
    ({"height": 0.19}, "height"),
    ({"height": 0.205}, "height"),
    ({"inlet_pressure": -2e5}, "inlet_pressure"),
    ({"outlet_pressure": float("nan")}, "outlet_pressure"),
])
def test_bad_pipe_input_names_the_parameter(kwargs, match):
    scene = mps.Scene(dim=2, spacing=L0)
    args = {"length": L, "height": H, "inlet_pressure": 300.0, "outlet_pressure": 0.0, **kwargs}
    with pytest.raises(ValueError, match=match):
        scene.pipe(mps.Fluid("liquid", density=RHO, kinematic_viscosity=NU), **args)


def test_profile_plot_holds_both_wall_models(tmp_path):
    from taichi_mps.validation import poiseuille_profiles

    y = (np.arange(10) + 0.5) * L0
    runs = [{"wall_layers": w, "y": y.tolist(), "u": (G / (2 * RHO * NU) * y * (H - y)).tolist(),
             "l2_error": 0.01 * w, "height": H, "G": G, "mu": RHO * NU} for w in (4, 1)]
    path = poiseuille_profiles(runs, tmp_path)
    assert path.stat().st_size > 0
