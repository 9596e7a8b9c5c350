"""Surface tension (effects/surface_tension.py) with two fluids: the curvature of a
lattice circle, the Laplace jump sigma / R of resting bubbles, and resting bubbles that
stay at rest. Scenes from test_two_phase.py."""

import warnings

import numpy as np
import pytest
from test_two_phase import GAS, L0, LIQUID, bubble_scene

import taichi_mps as mps
from taichi_mps import validation_bubbles as vb
from taichi_mps.particles import Kind


def test_curvature_of_a_lattice_circle():
    """The band curvature (before smoothing) of a bubble of R = 15 l0, weighted by
    |grad c|, is 1/R within 10%."""
    sim = mps.Simulation(bubble_scene(), dt=1e-5, collision_distance=0.0)
    sim.step()
    st = next(e for e in sim.explicit.effects if e.name == "surface_tension")
    n = sim.particles.count[None]
    g = st.gradient_norm.to_numpy()[:n]
    kappa = st.curvature.to_numpy()[:n]
    band = g > 0
    assert band.sum() > 100
    mean = np.sum(kappa[band] * g[band]) / np.sum(g[band])
    assert mean * 1.5e-3 == pytest.approx(1.0, abs=0.10)
    # The jump the liquid sees: sigma times the smoothed curvature, whose lattice noise
    # (+-24% per particle before smoothing) is down to +-1.4% with the 8 default passes
    jump = sim.poisson.coupling.jump.to_numpy()[:n]
    liquid_band = jump != 0.0
    assert liquid_band.sum() > 100
    smoothed = st.smoothed_curvature.to_numpy()[:n][liquid_band]
    assert np.all(smoothed * 0.01 == pytest.approx(jump[liquid_band]))
    ratio = jump[liquid_band] / (0.01 / 1.5e-3)
    assert abs(ratio.mean() - 1.0) < 0.02 and ratio.std() < 0.02


def test_a_curvature_with_no_tangential_neighbours_stays_out_of_the_jump():
    """The paper's ellipsoidal case at R = 6 l0 (l0 = 0.036 / 63 m, dt = 1.5e-4 s): by
    step 290 a line of gas particles lay on the bubble's axis, one of them with every
    band neighbour along its normal. Its curvature came out as 9.5e8 1/m (1/R = 293),
    the smoothing spread it over the liquid above as a jump of up to 4.6e5 Pa, and step
    292 threw the liquid out at 138 m/s. Such a particle has no curvature of its own now
    (effects/surface_tension.py). With the collision distance of that run, 0.5 l0, and
    without the scene's shifting, as that run: at the default 0.9 l0 the gas does not
    line up so within the 300 steps."""
    from taichi_mps.validation import _simulation

    with warnings.catch_warnings():   # the tank's height is snapped to whole spacings
        warnings.simplefilter("ignore", UserWarning)
        _, sim = _simulation("bubble_rise.py", {"spacing": 0.036 / 63, "dt": 1.5e-4,
                                                "collision_distance": 0.5, "shifting": 0.0})
    st = next(e for e in sim.explicit.effects if e.name == "surface_tension")
    undefined = 0
    for _ in range(300):
        sim.step()
        n = sim.particles.count[None]
        band = st.gradient_norm.to_numpy()[:n] > 0.0
        undefined += int(np.sum(band & (st.smoothing_weight.to_numpy()[:n] == 0.0)))
    assert undefined > 0                   # the case still has such particles ...
    assert sim.last["max_speed"] < 1.0     # ... and runs on (the bubble rises at ~0.2 m/s)


def test_laplace_jump_at_two_resolutions():
    """Delta p = sigma / R within 5% with R = 12 and 20 l0 (over 200 steps: +1.6% and
    +0.09%; over 1000: +1.5% and -0.24%, BENCHMARKS.md); the spurious velocity stays
    below 1% of sigma / mu, and without gravity the liquid holds its free surface's p = 0
    (within 1% of the jump: -0.29% and -0.03% over 200 steps)."""
    for cells in (12, 20):
        r = vb.laplace(cells=cells, steps=200)
        assert abs(r["error"]) < 0.05, r
        assert r["max_speed_over_capillary"] < 0.01, r
        assert abs(r["liquid_level"]) < 0.01 * r["expected"], r


def test_two_resting_bubbles_each_hold_their_laplace_jump():
    """Two bubbles of R = 1.5 and 0.75 mm (10 and 5 l0), no gravity: each holds its own
    sigma / R and its volume, since each piece of gas has its own pressure level. With
    one level for all the gas this blew up at step 159 (4.3-6.4 m/s): the small bubble's
    pressure was set by the gas's compression alone (pressure/two_fluid.py). Measured
    (means over steps 200-400): jumps +1.4% / +8.2% of sigma / R (5 l0 is the resolution
    limit of the curvature), volumes (sum n0 / n) within 0.05%, max speed 5.5 mm/s."""
    l0 = 1.5e-4
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (54 * l0, 38 * l0))
    scene.block(LIQUID, (0.0, 0.0), (54 * l0, 34 * l0))
    centres, radii = np.array([[2.2e-3, 2.5e-3], [5.8e-3, 2.5e-3]]), (1.5e-3, 0.75e-3)
    for c, r in zip(centres, radii, strict=True):
        scene.bubble(GAS, center=tuple(c), radius=r)
    sim = mps.Simulation(scene, dt=1e-5, source_term="mixed")
    s0 = sim.state()
    is_gas, fluid = vb.gas_state(s0)
    dist = [np.linalg.norm(s0["position"] - c, axis=1) for c in centres]
    bubble = [is_gas & (d < 2 * r) for d, r in zip(dist, radii, strict=True)]
    jumps, volumes = [[], []], [[], []]
    for k in range(400):
        sim.step()
        if k >= 200:
            s = sim.state()
            n = s["number_density"]
            for b, r in enumerate(radii):
                now = np.linalg.norm(s["position"] - centres[b], axis=1)
                ring = fluid & ~is_gas & (now > r + 3 * l0) & (now < r + 6 * l0)
                jumps[b].append(s["pressure"][bubble[b] & (now < r - 2 * l0)].mean()
                                - s["pressure"][ring].mean())
                volumes[b].append(np.sum(sim.lattice.n0 / n[bubble[b]]) / bubble[b].sum())
    for b, r in enumerate(radii):
        assert np.mean(jumps[b]) == pytest.approx(0.01 / r, rel=0.1), (b, np.mean(jumps[b]))
        assert np.max(np.abs(np.array(volumes[b]) - 1.0)) < 0.03, (b, volumes[b][-1])
    assert vb.gas_pieces(sim.state(), l0) == 2


def test_a_film_over_a_resting_bubble_keeps_its_free_surface():
    """A film 3 l0 thick over a resting bubble (R = 6 l0, no gravity): its top row is a
    free surface though gas lies within re_lap below it (pressure/poisson.py,
    _film_surface), and the film stays: max |u| 0.002 m/s after 100 steps, 0.0038 after
    400. Without that p = 0 row it sank to -67 Pa and the gas pushed the film up at 0.29
    m/s within 100 steps; with the row but the min form's p^ on it (pressure/gradient.py)
    the film crept up, 0.134 m/s by step 400."""
    l0 = 2.5e-4
    sim = mps.Simulation(bubble_scene(spacing=l0), dt=1e-5, source_term="mixed")
    sim.step()
    s = sim.state()
    x = s["position"]
    film_top = (s["kind"] == Kind.FLUID) & (np.abs(x[:, 0] - 0.003) < 2 * l0) & \
        (x[:, 1] > 0.006 - 7 * l0)   # the top row, 3 l0 over the bubble's top gas
    surface = sim.particles.free_surface.to_numpy()[: len(x)]
    assert film_top.sum() == 4 and np.all(surface[film_top] == 1)
    for steps in (99, 100, 100, 100):   # to steps 100, 200, 300, 400
        sim.advance(steps)
        assert sim.last["max_speed"] < 0.02, sim.step_count


def test_resting_bubble_in_a_thin_liquid_stays_at_rest():
    """The paper's thinnest liquid (nu = 5.75e-6 m^2/s, the ellipsoidal case's): a resting
    bubble of R = 15 l0 over 0.008 s keeps its jump and stays at rest within 8 l0 of its
    interface (measured: 1.3 mm/s; a surface force on u* instead of the jump reached
    0.98 m/s there and broke the bubble into 10 pieces). The fastest particles of the
    scene (2.3 cm/s) are in the free surface's top row, 22 l0 away: the single-phase
    min-form noise of issue 5."""
    thin = mps.Fluid("liquid", density=71.25, kinematic_viscosity=5.75e-6, surface_tension=0.01)
    sim = mps.Simulation(bubble_scene(liquid=thin), dt=1e-5, source_term="mixed")
    sim.advance(800)
    s = sim.state()
    is_gas, fluid = vb.gas_state(s)
    r = np.linalg.norm(s["position"] - [0.003, 0.0027], axis=1)
    near = fluid & (np.abs(r - 1.5e-3) < 8 * L0)
    assert np.linalg.norm(s["velocity"][near], axis=1).max() < 0.01
    assert vb.gas_pieces(s, L0) == 1
    jump = s["pressure"][is_gas & (r < 1.2e-3)].mean() \
        - s["pressure"][fluid & ~is_gas & (r > 1.9e-3) & (r < 2.3e-3)].mean()
    assert jump == pytest.approx(0.01 / 1.5e-3, rel=0.05)
