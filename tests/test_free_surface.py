"""Free-surface detection: n* < beta n0, with the arrangement test (pressure/poisson.py)."""

import warnings

import numpy as np
import pytest

import taichi_mps as mps
from taichi_mps.operators import flat_surface_asymmetry, flat_surface_density, lattice_offsets
from taichi_mps.particles import Kind

L0 = 0.01


def test_flat_surface_constants_are_the_half_lattice():
    offsets = lattice_offsets(2, 2.1)
    r = np.linalg.norm(offsets, axis=1)
    w = 2.1 / r - 1.0
    above = offsets[:, 1] > 0
    assert flat_surface_density(2, 2.1) == pytest.approx(w[~above].sum(), rel=1e-12)
    # the full lattice sums to 0, so the first row's sum is minus the missing half's
    missing = (w[above, None] * offsets[above] / r[above, None]).sum(axis=0)
    assert flat_surface_asymmetry(2, 2.1) == pytest.approx(np.linalg.norm(missing), rel=1e-12)


def _stretched_tank(**numerics):
    """A resting block whose fluid is stretched by 2% about its centre (n* = 0.94 n0
    inside, below beta n0 = 0.97, but evenly arranged), and a one-particle row above it."""
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6)
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.3, 0.3))
    scene.block(water, (0.05, 0.05), (0.25, 0.15))
    scene.block(water, (0.05, 0.25), (0.25, 0.26))
    sim = mps.Simulation(scene, dt=1e-4, **numerics)
    n = sim.particles.count[None]
    x = sim.particles.position.to_numpy()
    block = (sim.particles.kind.to_numpy()[:n] == Kind.FLUID) & (x[:n, 1] < 0.2)
    centre = x[:n][block].mean(axis=0)
    x[np.flatnonzero(block)] = centre + 1.02 * (x[np.flatnonzero(block)] - centre)
    sim.particles.position.from_numpy(x)
    sim.neighbors.invalidate()
    sim.step()   # from rest: the particles move ~g dt^2 = 1e-7 m
    s = sim.state()
    surface = sim.particles.free_surface.to_numpy()[:n] == 1
    y = s["position"][:, 1]
    top = y[block].max()
    inside = block & (y < top - 1.5 * L0) & (np.abs(s["position"][:, 0] - centre[0]) < 0.07) \
        & (y > 0.06)
    row = (s["kind"] == Kind.FLUID) & (y > 0.2)
    return s, surface, block, inside, row, top, sim.lattice.n0


def test_an_evenly_stretched_interior_is_not_a_free_surface():
    s, surface, block, inside, row, top, n0 = _stretched_tank(surface_asymmetry=0.5)
    assert inside.sum() > 50
    assert np.all(s["number_density"][inside] < 0.97 * n0)   # number density alone: surface
    assert not surface[inside].any()
    first_row = block & (s["position"][:, 1] > top - 0.5 * L0)
    assert surface[first_row].all()
    assert surface[row].all()   # evenly arranged too, but lacks more than a flat surface
    # with the arrangement test off (the default), the number density alone flags the
    # whole interior
    _, surface_off, _, inside_off, _, _, _ = _stretched_tank()
    assert surface_off[inside_off].all()


def test_losing_the_last_free_surface_row_warns_once():
    """A fluid that rises to the lid (the bubble column's did, BENCHMARKS.md) leaves a
    closed, full tank: the run warns once and keeps the time; one that began without a
    free surface does not (a full tank is warned about when it is built)."""
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6)
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.1, 0.1))
    scene.block(water, (0.0, 0.0), (0.1, 0.05))
    scene.gravity = (0.0, -9.81)
    sim = mps.Simulation(scene, dt=1e-4)
    sim.step()
    assert sim.last["surface_rows"] >= 10   # the top row
    assert sim.surface_lost_at is None
    sim.poisson.surface_rows = 0            # what the PPE counts once the lid is reached
    with pytest.warns(UserWarning, match="no free-surface row is left.*headroom"):
        sim._watch_surface()
    assert sim.surface_lost_at == pytest.approx(sim.time)
    full = mps.Simulation(scene, dt=1e-4)   # began without one (a full tank): never
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim._watch_surface()                # once only
        for rows in (0, 12, 0):
            full.poisson.surface_rows = rows
            full._watch_surface()
    assert full.surface_lost_at is None


def test_corrected_gradient_puts_the_surface_half_a_spacing_out():
    """With gradient_correction the first row's PPE row is the Laplace equation with a
    p = 0 ghost half a spacing above it: the hydrostatic pressure rho g (H - y), H half a
    spacing above the first row, satisfies it exactly (p = rho g l0 / 2 there, not 0)."""
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6)
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.3, 0.2))
    scene.block(water, (0.0, 0.0), (0.3, 0.1))
    scene.gravity = (0.0, -9.81)
    sim = mps.Simulation(scene, dt=1e-4, gradient_correction=True)
    sim.neighbors.build()
    sim.poisson.assemble(sim.dt)
    n = sim.particles.count[None]
    s = sim.state()
    x, y, kind = s["position"][:, 0], s["position"][:, 1], s["kind"]
    first_row = (kind == Kind.FLUID) & (y > 0.1 - L0) & (np.abs(x - 0.15) < 0.15 - 4 * L0)
    surface = sim.particles.free_surface.to_numpy()[:n] == 1
    assert first_row.sum() >= 20 and surface[first_row].all()
    assert np.all(sim.poisson.unknown.to_numpy()[:n][first_row] == 1)   # not p = 0 rows
    p = 1000.0 * 9.81 * (0.1 - y)
    col, w = sim.poisson.col.to_numpy(), sim.poisson.w.to_numpy()
    length, diag = sim.poisson.row_length.to_numpy(), sim.poisson.diag.to_numpy()
    for i in np.flatnonzero(first_row):
        j = col[i, :length[i]]
        residual = diag[i] * p[i] - (w[i, :length[i]] * p[j]).sum()
        assert abs(residual) < 1e-9 * diag[i] * p[i], (i, residual)
