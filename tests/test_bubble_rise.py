"""A rising bubble: coarse rises, the measures the validation reads off a bubble (its
Voronoi volume, pieces, aspect ratio, circularity, the column's flux) and the
bubble_rise and Hysing validations' outputs. Scenes from test_two_phase.py."""

import math

import numpy as np
import pytest
from test_two_phase import L0, bubble_scene

import taichi_mps as mps
from taichi_mps import correlations
from taichi_mps import validation_bubbles as vb
from taichi_mps.particles import Kind


def test_coarse_bubble_rises_in_one_piece():
    """A buoyant bubble (R = 15 l0, d = 3 mm, Eo = 0.6) over 0.008 s: it rises, stays one
    piece, and keeps its volume within 2%. Eq. (3), as the paper (Eq. (4) blows up here
    within 70 steps)."""
    sim = mps.Simulation(bubble_scene(gravity=9.81), dt=1e-5, source_term="mixed")
    s0 = sim.state()
    gas0 = (s0["kind"] == Kind.FLUID) & (s0["fluid"] == 1)
    y0 = s0["position"][gas0, 1].mean()
    v0 = vb.gas_volume(s0, L0)
    sim.advance(800)
    s = sim.state()
    gas = (s["kind"] == Kind.FLUID) & (s["fluid"] == 1)
    assert s["position"][gas, 1].mean() - y0 > 0.5 * L0
    assert vb.gas_pieces(s, L0) == 1
    assert abs(vb.gas_volume(s, L0) / v0 - 1.0) < 0.02
    assert sim.last["max_speed"] < 0.2


@pytest.mark.slow
def test_the_scenes_ellipsoidal_bubble_keeps_its_gas_within_five_percent():
    """scenes/bubble_rise.py at the CI scale (l0 = 4e-4 m, dt = 1e-4 s) over the 0.04 s in
    which the gas grew most: with collisions at 0.9 l0 its Voronoi volume stays within
    the issue's 5% (+1.8% by 0.04 s and +3.0% to 0.1 s with the gas's source read by the
    bell and the scene's shifting; +4.3% to 0.1 s with re/r - 1; +11.8% with 0.5 l0,
    whose pairs the number density read as crowding; BENCHMARKS.md, "The collision
    distance", "The gas's source read with a bell", "Shifting in the two-fluid scenes")."""
    r = vb.bubble_rise(case="ellipsoidal", spacing=4e-4, dt=1e-4, until=0.04, frames=False)
    assert r["stopped_by"] == "time"
    assert r["volume_max"] < 1.05 and r["volume_min"] > 0.95, r


def test_bubble_volume_leaves_out_shed_particles():
    """A 3x3 block of gas in liquid, and one shed gas particle in a cavity (its four
    nearest liquid neighbours gone): the Voronoi cells give the block 9 l0^2, the
    cavity's particle the diamond |x| + |y| < l0 (2 l0^2), and the bubble leaves it out."""
    l0 = 1e-3
    sites = np.array([(i, j) for i in range(-8, 9) for j in range(-8, 9)], dtype=float)
    block = (np.abs(sites[:, 0] + 3) <= 1) & (np.abs(sites[:, 1]) <= 1)
    shed = (sites[:, 0] == 4) & (sites[:, 1] == 0)
    cavity = np.abs(sites - (4, 0)).sum(axis=1) == 1
    sites = sites[~cavity]
    gas = (block | shed)[~cavity]
    state = {"position": sites * l0, "kind": np.full(len(sites), Kind.FLUID),
             "fluid": gas.astype(int)}
    assert vb.gas_volume(state, l0) == pytest.approx(11 * l0**2)
    assert vb.gas_volumes(state, l0) == pytest.approx((11 * l0**2, 9 * l0**2, 1))


def test_gas_volume_does_not_read_disorder_as_compression():
    """The same gas disc, on the lattice and with its sites jittered by 0.1 l0 inside a
    fixed liquid lattice: the Voronoi volume stays within 0.5%, where the MPS estimate
    sum n0 / n_i reads the jittered sites as compressed (n 3.3% high on a lattice jittered
    by 0.1 l0: benchmarks/bubble_pressure_level.py --jitter)."""
    l0 = 1e-3
    sites = np.array([(i, j) for i in range(-15, 16) for j in range(-15, 16)], dtype=float) * l0
    gas = np.linalg.norm(sites, axis=1) < 8 * l0
    state = {"position": sites, "kind": np.full(len(sites), Kind.FLUID), "fluid": gas.astype(int)}
    v0 = vb.gas_volume(state, l0)
    assert v0 == pytest.approx(gas.sum() * l0**2)
    inner = gas & (np.linalg.norm(sites, axis=1) < 6 * l0)
    jittered = sites.copy()
    jittered[inner] += np.random.default_rng(1).normal(0.0, 0.1 * l0, (inner.sum(), 2))
    assert vb.gas_volume({**state, "position": jittered}, l0) == pytest.approx(v0, rel=5e-3)


def test_gas_volume_of_a_lattice_sphere_is_its_sites():
    """3D: a ball of gas sites in a cube of liquid sites, l0^3 per gas particle."""
    l0 = 1e-3
    sites = np.stack(np.meshgrid(*[np.arange(-6, 7)] * 3), axis=-1).reshape(-1, 3) * l0
    gas = np.linalg.norm(sites, axis=1) < 3.5 * l0
    state = {"position": sites, "kind": np.full(len(sites), Kind.FLUID), "fluid": gas.astype(int)}
    assert vb.gas_volumes(state, l0) == pytest.approx((gas.sum() * l0**3, gas.sum() * l0**3, 0))


def test_aspect_ratio_is_the_bubbles_not_its_trails():
    """A lattice disc of gas (R = 10 l0) and a trail of 20 shed particles below it: E is
    the disc's (1 within 2%), where the whole gas's second moments read 1.9."""
    l0 = 1e-3
    grid = np.array([(i, j) for i in range(-10, 11) for j in range(-10, 11) if i * i + j * j <= 100])
    trail = np.array([(0, -13 - 2 * k) for k in range(20)])
    position = l0 * np.vstack([grid, trail]).astype(float)
    state = {"position": position, "kind": np.zeros(len(position), dtype=int),
             "fluid": np.ones(len(position), dtype=int)}
    assert vb.aspect_ratio(state, l0) == pytest.approx(1.0, abs=0.02)
    cov = np.cov((position - position.mean(axis=0)).T)
    assert np.sqrt(cov[1, 1] / cov[0, 0]) > 1.8   # what the whole gas reads


def test_a_rise_shorter_than_two_samples_is_refused_before_it_runs():
    with pytest.raises(ValueError, match=r"until must be >= 2 x every = 0.002 s"):
        vb.bubble_rise(until=0.001, every=0.001)


@pytest.mark.parametrize("setting, message", [
    ({"width": 0.01}, r"width must be at least twice the bubble's diameter \(0.0136"),
    ({"depth": 0.02}, r"depth must be at least the bubble's centre height \+ 2 diameters \(0.0236"),
])
def test_a_tank_too_small_for_its_bubble_is_refused_before_it_runs(setting, message):
    """The scene's width and depth (scenes/bubble_rise.py) name their bound: the 6.8 mm
    ellipsoidal bubble needs 2 d across and its 10 mm start + 2 d of depth."""
    with pytest.raises(ValueError, match=message):
        vb.bubble_rise(until=0.002, **setting)


def test_bubble_rise_without_frames_still_writes_its_numbers(tmp_path):
    """frames=False into a folder not yet made: the plot, the numbers and the final state
    are written all the same (before, the final state's save failed: no folder)."""
    out = tmp_path / "new"
    r = vb.bubble_rise(case="sphere-cap", spacing=6e-4, dt=2e-5, until=0.002, out=out,
                       frames=False)
    assert r["stopped_by"] == "time" and len(r["velocity"]) == 2
    assert sorted(p.name for p in out.iterdir()) == [
        "sphere-cap_final.npz", "sphere-cap_velocity.json", "sphere-cap_velocity.png"]


@pytest.mark.parametrize("cells", [10, 20])
@pytest.mark.parametrize("a, b", [(0.25, 0.25), (0.3, 0.2), (0.35, 0.15)])
def test_circularity_of_lattice_ellipses(a, b, cells):
    """Hysing et al.'s circularity, pi d_a / P, of a lattice ellipse against the exact
    value (Ramanujan's perimeter): within 1.5% at R = 10 and 20 l0."""
    l0 = 0.25 / cells
    x = np.stack(np.meshgrid(*[np.arange(0.0, 1.0, l0) + 0.5 * l0] * 2), axis=-1).reshape(-1, 2)
    gas = ((x[:, 0] - 0.5) / a) ** 2 + ((x[:, 1] - 0.5) / b) ** 2 < 1.0
    state = {"position": x, "kind": np.full(len(x), Kind.FLUID), "fluid": gas.astype(int)}
    h = ((a - b) / (a + b)) ** 2
    perimeter = math.pi * (a + b) * (1.0 + 3.0 * h / (10.0 + math.sqrt(4.0 - 3.0 * h)))
    exact = 2.0 * math.pi * math.sqrt(a * b) / perimeter
    assert vb.circularity(state, l0) == pytest.approx(exact, rel=0.015)


@pytest.mark.parametrize("cells", [20, 40])
def test_nose_circle_of_a_lattice_cap(cells):
    """A lattice cap, the disc of R = cells l0 above a chord 0.3 R below its centre: the
    nose circle is the disc's within 3% (its centre within 0.1 R), where the whole
    outline's width reads 2 x 0.95 R and its height 1.3 R."""
    l0 = 1.0 / cells
    x = np.stack(np.meshgrid(*[np.arange(-2.0, 2.0, l0) + 0.5 * l0] * 2), axis=-1).reshape(-1, 2)
    gas = (np.hypot(x[:, 0], x[:, 1]) < 1.0) & (x[:, 1] > -0.3)
    state = {"position": x, "kind": np.full(len(x), Kind.FLUID), "fluid": gas.astype(int)}
    centre, radius = vb.nose_circle(vb.bubble_outline(state, l0))
    assert radius == pytest.approx(1.0, rel=0.03)
    assert np.hypot(*centre) < 0.1


def test_shape_theories_follow_their_premises():
    """The paper's ellipsoidal liquid (M = 3e-9) gets the inviscid ellipsoidal theories on
    each sample's E (none where E >= 1), no cap theory without nose radii; its sphere
    liquid (M = 3e-4) gets none of them."""
    gas = mps.Fluid("gas", density=1.25, kinematic_viscosity=1.44e-5)
    thin = mps.Fluid("liquid", density=71.25, kinematic_viscosity=5.75e-6, surface_tension=10.66e-3)
    got = vb._shape_theories(6.8e-3, thin, gas, [], [0.62, 1.02])
    assert sorted(got) == ["ellipse_2d", "tomiyama_2002"]
    assert 0.0 < got["ellipse_2d"][0] < got["tomiyama_2002"][0] and math.isnan(got["ellipse_2d"][1])
    thick = mps.Fluid("liquid", density=71.25, kinematic_viscosity=1e-4, surface_tension=10e-3)
    assert vb._shape_theories(3.4e-3, thick, gas, [], [0.9]) == {}


def test_bubble_rise_validation_writes_its_outputs(tmp_path):
    """The rise case end to end on a very coarse lattice (the sphere-cap bubble, d = 11.7 mm
    = 20 l0), 0.006 s: a velocity plot, the final state, frames and honest flags."""
    r = vb.bubble_rise(case="sphere-cap", spacing=6e-4, dt=2e-5, until=0.006, out=tmp_path)
    assert r["stopped_by"] == "time" and r["pieces"] == 1
    assert r["eotvos"] == pytest.approx(45.0) and r["morton"] == pytest.approx(3.02, rel=1e-2)
    assert not r["terminal"]                     # still accelerating
    assert 0.99 < r["volume_min"] <= r["volume_max"] < 1.01
    assert r["bubble_volume_min"] == r["volume_min"] and r["shed_max"] == 0   # one piece
    assert r["surface_lost_at"] is None and abs(r["surface_rise"]) < 2e-3   # the top is free
    # a cap: the round 2D bubble's theory would have mu U / sigma = 1.7 (it would deform)
    assert r["round_2d_oseen_velocity"] is None and r["round_2d_walls_velocity"] is None
    # the cap theory instead, on its nose, which flattens as the bubble starts: at 6 ms
    # 1.08 x the starting circle's d / 2 (that circle's lattice reads 1.02)
    assert 0.97 < r["final_nose_radius"] / (0.5 * r["diameter"]) < 1.25
    assert len(r["nose"]) == len(r["t"]) and r["nose_radius"] > 0.0
    # a viscous liquid (M = 3): not the inviscid ellipsoidal theories
    assert r["ellipse_2d_velocity"] is None and r["tomiyama_2002_velocity"] is None
    assert r["cap_2d_viscous_velocity"] < r["cap_2d_inviscid_velocity"]
    for name in ("sphere-cap_velocity.png", "sphere-cap_velocity.json", "sphere-cap_final.npz",
                 "sphere-cap/frame_00000.png", "sphere-cap/video.mp4"):
        assert (tmp_path / name).stat().st_size > 0
    assert vb.shapes_figure([r], tmp_path).stat().st_size > 0
    assert vb.velocity_figure([r], tmp_path).stat().st_size > 0


def test_column_flux_is_the_mean_vertical_velocity_across_the_line():
    """The net flux through y = h: the fluid within one spacing of the line, walls left
    out; zero where the fluid there rests, whatever moves elsewhere."""
    l0 = 0.1
    x = np.stack(np.meshgrid(*[np.arange(0.0, 1.0, l0) + 0.5 * l0] * 2), axis=-1).reshape(-1, 2)
    kind = np.where(x[:, 0] < l0, Kind.WALL, Kind.FLUID)
    velocity = np.zeros_like(x)
    velocity[:, 1] = np.where(x[:, 1] > 0.5, 0.3, 0.0)   # the upper half rises
    velocity[kind == Kind.WALL, 1] = 5.0                  # walls never count
    state = {"position": x, "velocity": velocity, "kind": kind}
    assert vb.column_flux(state, 0.8, l0) == pytest.approx(0.3)
    assert vb.column_flux(state, 0.2, l0) == 0.0
    # at y = 0.5 the band holds the rows at 0.45 (resting) and 0.55 (rising)
    assert vb.column_flux(state, 0.5, l0) == pytest.approx(0.15)


@pytest.fixture(scope="module")
def hysing_coarse(tmp_path_factory):
    """Hysing et al.'s test case 1 on a coarse lattice (R = 10 l0, dt = 2e-3), to t = 1.2:
    past the benchmark's velocity peak (t = 0.92)."""
    out = tmp_path_factory.mktemp("hysing")
    return vb.hysing(case=1, spacing=0.025, dt=2e-3, until=1.2, out=out), out


def test_hysing_case_2_is_a_cap_with_its_nose_measured(tmp_path):
    """Case 2 (Eo = 125) gets the 2D cap theory on its nose at each sample (case 1, Eo =
    10, does not: below), plotted; at t = 0.1 the nose is still the starting circle's
    (R = 0.25; the R = 20 l0 run read 0.254)."""
    r = vb.hysing(case=2, spacing=0.025, dt=1e-3, until=0.1, every=0.05, out=tmp_path,
                  frames=False)
    assert (tmp_path / "case2.png").stat().st_size > 0
    assert len(r["nose"]) == len(r["t"]) == 2
    assert r["nose"][-1] == pytest.approx(0.25, rel=0.05)
    assert 0.0 < r["cap_2d_viscous_at_max_relative"] < r["cap_2d_inviscid_at_max_relative"]


def test_hysing_bubble_rises_in_one_piece_and_writes_its_outputs(hysing_coarse):
    r, out = hysing_coarse
    assert r["nose"] == [] and not any(k.endswith("_at_max_relative") for k in r)
    assert r["stopped_by"] == "time" and r["pieces_max"] == 1
    assert r["final_centroid"] - 0.5 > 0.15          # risen by more than 0.6 R
    assert 0.9 < r["volume_min"] <= r["volume_max"] < 1.1   # the gas within 10%
    assert 0.85 < r["min_circularity"] < 0.99        # it deforms, mildly, as the benchmark's
    # the liquid grows by < 1.25% of its depth (1.5% before shifting's anti-pairing term)
    assert abs(r["surface_rise"]) < 0.0125
    for name in ("case1.png", "case1.json", "case1/frame_00000.png", "case1/video.mp4"):
        assert (out / name).stat().st_size > 0


def test_hysing_peak_rise_velocity_within_5_percent(hysing_coarse):
    """The peak of the rise velocity's moving mean over 0.1 (HYSING_SMOOTHING): +0.6% to
    +3.2% at R = 10 l0 with dt or l0 changed by 1e-4 of themselves, where the raw
    samples' peak moved from +1.2% to +6.0% (and read -1.2% on an earlier machine): a jump
    between two samples sets it (BENCHMARKS.md, "The coarse Hysing peak is round-off's")."""
    r, _ = hysing_coarse
    assert abs(r["errors"]["smoothed_max_velocity"]) < 0.05
    assert r["max_velocity"] >= r["smoothed_max_velocity"]   # a mean is no higher than its peak


@pytest.mark.xfail(strict=True, reason="issue 4: the MPS liquid gains volume as its "
                   "arrangement disorders, and the column round the bubble rises with it: "
                   "18% of the bubble's peak rise velocity at R = 10 l0 (2026-12-25; BENCHMARKS.md)")
def test_hysing_column_has_no_net_flux_at_the_bubble(hysing_coarse):
    """Over its closed floor an incompressible column has no net flux at any height:
    at the bubble's centroid, what there is stays below 5% of the peak rise velocity."""
    r, _ = hysing_coarse
    assert r["max_column_flux"] < 0.05 * r["max_velocity"]


def test_liquid_dissipation_is_exact_for_shear_and_lambs_for_a_circle():
    """2 mu e:e summed over the particles: mu gamma^2 per unit volume in a simple shear,
    and 8 pi mu U^2 (Lamb) for potential flow past a circle, the liquid's share within
    3 l0 of the gas less than half of it."""
    l0, mu = 1e-4, 1e-3
    sites = np.array([(i, j) for i in range(-150, 151) for j in range(-150, 151)], float) * l0
    kind = np.full(len(sites), Kind.FLUID)
    shear = {"position": sites, "kind": kind, "fluid": np.zeros(len(sites), int),
             "velocity": np.stack([50.0 * sites[:, 1], 0.0 * sites[:, 1]], axis=1)}
    assert vb.liquid_dissipation(shear, l0, mu)[0] == pytest.approx(mu * 50.0**2 * len(sites) * l0**2)
    gas = np.hypot(*sites.T) < 15 * l0
    u = np.zeros_like(sites)
    u[~gas] = correlations.ellipse_potential_flow(sites[~gas], 15 * l0, 15 * l0, 0.1) + [0.0, 0.1]
    circle = {**shear, "fluid": gas.astype(int), "velocity": u}
    total, near = vb.liquid_dissipation(circle, l0, mu)
    assert total == pytest.approx(8 * math.pi * mu * 0.1**2, rel=0.01)
    assert 0.3 * total < near < 0.5 * total
