"""The stress cases, each defined once: ``CASES[name](long) -> stress.Setup`` (the
two-fluid ones in stress_bubbles.py).

``long=False`` is the short version (tests/test_stress.py, seconds); ``long=True`` the
one ``taichi-mps stress --long`` runs (minutes). Numerics are the project's defaults
unless a case says otherwise (then its name says so: ``_mixed``, ``_no_surface``);
``numerics`` (``taichi-mps stress --set``) override both, in every case alike. The
two-fluid cases use the model where it currently works (nu_l = 1e-4 m^2/s, sigma = 0.01
N/m, R >= 12 l0), so they can be rerun unchanged when the model changes.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

import taichi_mps as mps

from .numerics import Numerics
from .particles import Kind
from .probes import interpolate
from .stress import Criterion, Setup
from .stress_bubbles import TWO_FLUID_CASES

G = 9.81
WATER = dict(density=1000.0, kinematic_viscosity=1.0e-6)


def _scene_sim(scene_file: str, **settings):
    from .validation import _simulation

    return _simulation(scene_file, settings)[1]


def _fluid_mass(sim) -> float:
    n = sim.particles.count[None]
    kind = sim.particles.kind.to_numpy()[:n]
    rho = sim.particles.density.to_numpy()[:n]
    return float(rho[kind == Kind.FLUID].sum() * sim.spacing**sim.dim)


def _tank(width, height, fill_height, spacing):
    water = mps.Fluid("water", **WATER)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank((0.0, 0.0), (width, height))
    scene.block(water, (0.0, 0.0), (width, fill_height))
    scene.gravity = (0.0, -G)
    return scene


def _peaks(t, values, separation: float, count: int) -> list:
    """Indices of the ``count`` highest values at least ``separation`` apart in t."""
    chosen = []
    for k in np.argsort(values)[::-1]:
        if all(abs(t[k] - t[j]) >= separation for j in chosen):
            chosen.append(int(k))
        if len(chosen) == count:
            break
    return chosen


# -- dam break: impact on the far wall and overturning -------------------------------------
def dam_break(long: bool, **numerics) -> Setup:
    """Koshizuka & Oka's column (a = 0.146 m) hits the far wall, runs up it and
    overturns. Impact pressure: probe on the far wall's inner face at y = 0.2 a."""
    a = 0.146
    resolution, until = (25, 2.0) if long else (10, 0.6)
    sim = _scene_sim("dam_break.py", resolution=resolution, **numerics)
    probe = np.array([[4 * a, 0.2 * a]])
    scale = 1000.0 * G * 2 * a   # the column's hydrostatic floor pressure

    def sampler(sim, state, record):
        p = interpolate(state, probe, sim.lattice.re_n, "pressure")[0]
        record.extra.setdefault("probe_pressure", []).append(0.0 if math.isnan(p) else float(p))
        record.extra.setdefault("probe_t", []).append(sim.time)
        fluid = state["kind"] == Kind.FLUID
        x = state["position"][fluid]
        near_wall = x[:, 0] > 3 * a
        record.extra.setdefault("runup", []).append(float(x[near_wall, 1].max()) if near_wall.any() else 0.0)
        if not record.frames and sim.time >= 0.55:   # a frame of the jet overturning at the wall
            record.frames.append(state)

    def judge(sim, record):
        p = np.array(record.extra["probe_pressure"])
        t = np.array(record.extra["probe_t"])
        peaks = _peaks(t, p, separation=0.05, count=3)
        listed = ", ".join(f"{p[k]:.0f} Pa at {t[k]:.3f} s" for k in peaks)
        return [
            Criterion("impact_peak", float(p[peaks[0]] / scale), 0.5, at_least=True,
                      note=f"peaks {listed}; / rho g 2a = {scale:.0f} Pa"),
            Criterion("runup", max(record.extra["runup"]) / a, 1.0, at_least=True,
                      note="highest fluid within a of the far wall, / a"),
        ]

    return Setup(sim, sim.steps_until(until), sample_every=1, sampler=sampler, judge=judge,
                 energy_floor=_fluid_mass(sim) * G * sim.spacing,
                 notes=f"a/l0 = {resolution}, to t = {until} s")


# -- hydrostatic tank, thousands of steps -----------------------------------------------------
def hydrostatic(long: bool, **numerics) -> Setup:
    """The still column of scenes/hydrostatic.py. Spurious kinetic energy: bounded by
    the KE of the whole column moving at 0.05 sqrt(g H) (the still-water threshold of
    tests/test_hydrostatic.py), and its linear trend over the second half reported."""
    height, spacing, steps = (0.3, 0.01, 10000) if long else (0.3, 0.02, 2000)
    sim = _scene_sim("hydrostatic.py", spacing=spacing, height=height, **numerics)
    mass = _fluid_mass(sim)
    still = 0.5 * mass * 0.05**2 * G * height

    def sampler(sim, state, record):
        fluid = state["kind"] == Kind.FLUID
        record.extra.setdefault("centre_of_mass_y", []).append(float(state["position"][fluid, 1].mean()))

    def judge(sim, record):
        t = np.array([s["t"] for s in record.samples])
        ke = np.array([s["kinetic_energy"] for s in record.samples])
        half = t >= 0.5 * t[-1]
        slope = np.polyfit(t[half], ke[half], 1)[0] if half.sum() > 2 else math.nan
        growth = slope * (t[half][-1] - t[half][0]) / max(ke[half].mean(), 1e-300)
        com = np.array(record.extra["centre_of_mass_y"])
        return [
            Criterion("ke_trend_second_half", float(growth), 0.5,
                      note="fitted KE change over the second half / its mean KE"),
            Criterion("com_drift", float(np.abs(com - com[0]).max() / sim.spacing), 0.5,
                      note="centre-of-mass height change / l0"),
        ]

    return Setup(sim, steps, sample_every=20, ke_limit=still, sampler=sampler, judge=judge,
                 notes=f"l0 = {spacing} m, dt = {sim.dt:g} s")


def hydrostatic_plain(long: bool, **numerics) -> Setup:
    """The still column with the plain pressure gradient (the scene's runs with the
    corrective matrix)."""
    return hydrostatic(long, **{"gradient_correction": False, **numerics})


# -- the pipe at higher Reynolds number ---------------------------------------------------------
def pipe_high_re(long: bool, **numerics) -> Setup:
    """scenes/poiseuille.py at 4x the paper's pressure gradient: u_max = 1 m/s, Re = u_max h
    / nu = 20 (the paper's: 5). From rest the flow accelerates monotonically to the steady
    profile, so KE <= KE_steady = rho L h u_max^2 (4/15), here with 10% room: the MPS
    steady state itself holds 1.06 KE_steady (u on the axis +1%, a few more particles;
    the u_axis bound of 5% allows 10% in KE)."""
    gradient, height, nu, rho = 2000.0, 0.2, 1.0e-2, 1000.0   # Pa/m
    length, until = (2.0, 3.0) if long else (0.6, 0.15)
    sim = _scene_sim("poiseuille.py", length=length, inlet_pressure=gradient * length, **numerics)
    u_max = gradient * height**2 / (8 * rho * nu)
    ke_steady = rho * length * height * u_max**2 * 4.0 / 15.0

    def judge(sim, record):
        state = record.last_state
        fluid = state["kind"] == Kind.FLUID
        x = state["position"][fluid]
        axis = np.abs(x[:, 1] - 0.5 * height) < sim.spacing
        u_axis = float(state["velocity"][fluid][axis, 0].mean())
        return [Criterion("u_axis_over_u_max", u_axis / u_max, 1.05,
                          note=f"u_max = {u_max:.3g} m/s, Re = {u_max * height / nu:.0f}")]

    return Setup(sim, sim.steps_until(until), sample_every=50, open_axes=(0,),
                 ke_limit=1.1 * ke_steady, judge=judge, notes=f"L = {length} m, Re = 20, to t = {until} s")


# -- time steps at and beyond the stability limits --------------------------------------------
def _courant_dam(fraction: float, long: bool, **numerics):
    """The dam break with dt = fraction x the Courant limit x l0 / u_ref (u_ref = 2
    sqrt(2 g a))."""
    courant = fraction * Numerics().replace(**numerics).courant_limit
    return _scene_sim("dam_break.py", resolution=20 if long else 10, courant=courant, **numerics)


def dt_near_courant(long: bool, **numerics) -> Setup:
    """dt at 0.6 of the Courant limit against the Ritter speed bound: the run's own
    Courant number peaks at impact, at 0.26-0.30 (measured), under the 0.4 limit."""
    sim = _courant_dam(0.6, long, **numerics)
    until = 1.0 if long else 0.4

    def judge(sim, record):
        c = max(s["courant"] for s in record.steps)
        return [Criterion("max_courant", c, sim.numerics.courant_limit,
                          note=f"dt = {sim.dt:.3g} s")]

    return Setup(sim, sim.steps_until(until), energy_floor=_fluid_mass(sim) * G * sim.spacing,
                 judge=judge, notes="dt = 0.24 l0 / u_ref")


def dt_beyond_courant(long: bool, **numerics) -> Setup:
    """dt at 1.5x the Courant limit against the Ritter speed: the run must stop with a
    SimulationError naming the Courant limit (before any NaN or escape)."""
    sim = _courant_dam(1.5, long, **numerics)
    return Setup(sim, sim.steps_until(1.0), expect_error=("Courant", "exceeds the limit"),
                 notes="dt = 0.6 l0 / u_ref")


def dt_beyond_courant_adaptive(long: bool, **numerics) -> Setup:
    """dt_beyond_courant's dt (1.5x the Courant limit against the Ritter speed, which
    stops a fixed-step run) as the cap of adaptive steps (adaptive_courant 0.3): the run
    must adapt instead of stopping, its Courant number under the limit throughout (a step
    whose speeds jump past it within the step is taken again: Simulation._retry_dt)."""
    sim = _courant_dam(1.5, long, **{"adaptive_courant": 0.3, **numerics})
    until = 1.0 if long else 0.4

    def judge(sim, record):
        c = max(s["courant"] for s in record.steps)
        return [Criterion("max_courant", c, sim.numerics.courant_limit,
                          note=f"{len(record.steps)} steps, {sim.steps_retaken} taken again; "
                               f"the cap dt = {sim.dt:.3g} s")]

    return Setup(sim, sim.steps_until(until), until=until,
                 energy_floor=_fluid_mass(sim) * G * sim.spacing, judge=judge,
                 notes="cap dt = 0.6 l0 / u_ref, adaptive_courant = 0.3")


def _viscous_pipe(fraction: float, **numerics):
    """The paper's pipe (nu = 1e-2 m^2/s, Courant ~ 0.01) with dt a fraction of the
    viscous limit 0.2 l0^2 / nu = 8e-3 s: viscosity sets the step here."""
    spacing, nu = 0.02, 1.0e-2
    dt = fraction * Numerics().replace(**numerics).viscous_limit * spacing**2 / nu
    return _scene_sim("poiseuille.py", length=0.6, inlet_pressure=300.0, dt=dt, **numerics)


def dt_near_viscous(long: bool, **numerics) -> Setup:
    """The pipe at 0.95x the viscous limit must run within its steady-flow KE bound."""
    sim = _viscous_pipe(0.95, **numerics)
    until = 4.0 if long else 0.5
    ke_steady = 1000.0 * 0.6 * 0.2 * 0.25**2 * 4.0 / 15.0   # u_max = 0.25 m/s, as pipe_high_re
    return Setup(sim, sim.steps_until(until), sample_every=5, open_axes=(0,),
                 ke_limit=1.1 * ke_steady, notes=f"dt = 0.95 x viscous limit = {sim.dt:.3g} s")


def dt_beyond_viscous(long: bool, **numerics) -> Setup:
    """At 1.05x the viscous limit the Simulation must refuse to build, naming the limit."""
    try:
        _viscous_pipe(1.05, **numerics)
    except ValueError as e:
        return Setup(None, 0, expect_error=("viscous limit",), build_error=e,
                     notes="dt = 1.05 x viscous limit")
    return Setup(None, 0, expect_error=("viscous limit",), notes="built without an error")


# -- awkward starts ------------------------------------------------------------------------------
def _overlapping_block(distance: float, **numerics):
    """A resting block whose every third particle is moved towards its right neighbour,
    leaving the pair ``distance`` l0 apart."""
    spacing = 0.01
    sim = mps.Simulation(_tank(0.3, 0.2, 0.1, spacing), dt=5e-4, **numerics)
    n = sim.particles.count[None]
    x = sim.particles.position.to_numpy()
    kind = sim.particles.kind.to_numpy()[:n]
    fluid = np.nonzero(kind == Kind.FLUID)[0]
    moved = fluid[::3]
    moved = moved[x[moved, 0] < 0.3 - 1.5 * spacing]   # those with a right neighbour
    x[moved, 0] += (1.0 - distance) * spacing
    sim.particles.position.from_numpy(x)
    sim.neighbors.invalidate()
    return sim, len(moved)


def _overlapping_setup(distance: float, long: bool, **numerics) -> Setup:
    sim, pairs = _overlapping_block(distance, **numerics)

    def judge(sim, record):
        from scipy.spatial import cKDTree

        state = record.last_state
        x = state["position"][state["kind"] == Kind.FLUID]
        d, _ = cKDTree(x).query(x, k=2)
        return [Criterion("min_distance_end", float(d[:, 1].min() / sim.spacing), 0.5,
                          at_least=True, note="closest fluid pair at the end / l0")]

    return Setup(sim, 4000 if long else 400, energy_floor=_fluid_mass(sim) * G * sim.spacing,
                 judge=judge, notes=f"{pairs} pairs at {distance} l0")


def overlapping_start(long: bool, **numerics) -> Setup:
    """Pairs 0.5 l0 apart (the collision distance) at the start: the collision model and
    the PPE must separate them without an explosion. Energy floor: the block lifted by
    one spacing (M g l0)."""
    return _overlapping_setup(0.5, long, **numerics)


def overlapping_start_standard(long: bool, **numerics) -> Setup:
    """The same start with the Eq. (4) source (the dam break's), which restores a share
    of the density error each step: the first PPE kicks the pairs apart at ~7 m/s."""
    return overlapping_start(long, **{"source_term": "standard", **numerics})


def overlapping_closer(long: bool, **numerics) -> Setup:
    """Pairs 0.2 l0 apart. With the Eq. (4) source the first PPE throws particles out at
    tens of m/s (measured): the run must then stop at that step with an error that names
    the Courant limit. Numerics that separate the pairs without stopping (Eq. (3), the
    default, at up to 7.5 m/s and a Courant number of 0.38; the divergence source;
    BENCHMARKS.md) are judged as overlapping_start."""
    setup = _overlapping_setup(0.2, long, **numerics)
    setup.expect_error, setup.may_complete = ("Courant", "exceeds the limit"), True
    return setup


def thin_film(long: bool, dt: float = 5e-4, **numerics) -> Setup:
    """A film two particles thick on the floor of a wide tank: every particle is at the
    free surface. It must stay on the floor: not sink into the wall, not fly off. (``dt``:
    for benchmarks/source_terms.py, which runs it at smaller steps to the same times.)"""
    spacing = 0.005
    scene = _tank(0.4, 0.05, 2 * spacing, spacing)
    sim = mps.Simulation(scene, dt=dt, **numerics)
    steps = round((5.0 if long else 0.3) / dt)

    def judge(sim, record):
        state = record.last_state
        fluid = state["kind"] == Kind.FLUID
        top = float(state["position"][fluid, 1].max())
        return [Criterion("film_top", top / spacing, 3.0, note="highest particle at the end / l0 "
                          "(starts at 1.5)")]

    return Setup(sim, steps, sample_every=round(0.01 / dt),
                 energy_floor=0.01 * _fluid_mass(sim) * G * spacing, judge=judge,
                 notes=f"2 rows, l0 = 5 mm, dt = {dt:g} s")


def single_particle(long: bool, **numerics) -> Setup:
    """One fluid particle in an empty tank falls 7 l0 onto the floor. Free fall until
    it is within re of the floor, then the wall must stop it."""
    spacing = 0.01
    water = mps.Fluid("water", **WATER)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank((0.0, 0.0), (0.1, 0.1))
    scene.block(water, (0.04, 0.07), (0.05, 0.08))   # one site: (0.045, 0.075)
    scene.gravity = (0.0, -G)
    sim = mps.Simulation(scene, dt=1e-3, **numerics)
    y0 = 0.075
    steps = 3000 if long else 500

    def sampler(sim, state, record):
        fluid = state["kind"] == Kind.FLUID
        record.extra.setdefault("y", []).append(float(state["position"][fluid, 1][0]))

    def judge(sim, record):
        t = np.array([s["t"] for s in record.samples])
        y = np.array(record.extra["y"])
        free = y0 - 0.5 * G * t**2 > 2.1 * spacing + 0.5 * spacing   # not yet near the floor
        error = np.abs(y[free] - (y0 - 0.5 * G * t[free] ** 2)).max() / spacing
        return [Criterion("free_fall_error", float(error), 0.1,
                          note="|y - (y0 - g t^2/2)| / l0 before the floor"),
                Criterion("end_height", float(y[-1] / spacing), 0.0, at_least=True,
                          note="final y / l0 (the floor's inner face is 0)")]

    floor = 0.01 * _fluid_mass(sim) * G * spacing   # 1% of m g l0: round-off room
    return Setup(sim, steps, sample_every=5, energy_floor=floor, sampler=sampler, judge=judge,
                 notes="1 fluid particle, dt = 1e-3 s")


def full_tank(long: bool, **numerics) -> Setup:
    """Water filling its tank to the lid: fluid touches the wall on every side, so the
    PPE has no free-surface row (the default free_surface=None turns the detection off
    here; the pressure is gauged to min 0). Pressure at the floor must stay rho g H, the
    water still (KE under that of the whole box at 0.05 sqrt(g H))."""
    spacing, size = 0.01, 0.2
    scene = _tank(size, size, size, spacing)
    with warnings.catch_warnings():   # forced on (full_tank_surface_on) it warns: that is the case
        warnings.simplefilter("ignore")
        sim = mps.Simulation(scene, dt=1e-3, **numerics)
    steps = 5000 if long else 300
    still = 0.5 * _fluid_mass(sim) * 0.05**2 * G * size

    def sampler(sim, state, record):
        if sim.step_count > 0:
            p = state["pressure"][state["kind"] == Kind.FLUID]
            record.extra.setdefault("p_max", []).append(float(p.max()))

    def judge(sim, record):
        p_max = np.array(record.extra["p_max"])
        return [Criterion("p_max_error", abs(p_max[-1] / (1000.0 * G * size) - 1.0), 0.1,
                          note="max pressure vs rho g H at the end"),
                Criterion("zero_pressure_samples", int(np.sum(p_max == 0.0)), 0,
                          note=f"sampled steps with p = 0 everywhere, of {len(p_max)}")]

    return Setup(sim, steps, sample_every=5, ke_limit=still, sampler=sampler, judge=judge,
                 notes=f"0.2 m box full, dt = 1e-3 s {numerics or ''}")


def full_tank_surface_on(long: bool, **numerics) -> Setup:
    """The full tank with free-surface detection forced on (free_surface=True), by the
    number density alone: a particle near the lid that dips below surface_beta n0 becomes
    a p = 0 row (the Simulation warns)."""
    return full_tank(long, **{"free_surface": True, **numerics})


def full_tank_arrangement(long: bool, **numerics) -> Setup:
    """The full tank with free-surface detection forced on and the arrangement test
    (pressure/poisson.py), which finds no surface row in it."""
    return full_tank(long, **{"free_surface": True, "surface_asymmetry": 0.5, **numerics})


#: (case, criterion): why it fails today (the README's "Known weak spots", numbers in
#: BENCHMARKS.md, "Stress cases"); `taichi-mps stress` marks them, and
#: tests/test_stress.py checks that their short versions still fail.
KNOWN_FAILURES = {
    ("overlapping_start_standard", "energy_excess"):
        "the Eq. (4) source turns a 0.5 l0 pair into a kick of ~7 m/s (Eq. (3) does not)",
    ("overlapping_closer", "energy_excess"):
        "Eq. (3) separates 0.2 l0 pairs at up to 7.5 m/s, under the Courant limit, and runs "
        "on with ~67 M g l0 (Eq. (4) kicks harder and stops at step 1)",
    ("full_tank_surface_on", "p_max_error"):
        "free-surface detection forced on in a full tank: rows dipping below beta n0 at the "
        "lid become p = 0 rows and the largest pressure swings, 0.4-1.2 rho g H over the short "
        "run, 0.35-3.0 over the long one (the Simulation warns)",
    ("bubbles_merging", "pieces_end"):
        "the one-row film between the bubbles does not drain within 150 steps (the long run "
        "merges them by step 200 into one bubble)",
}

CASES = {
    "dam_break": dam_break,
    "hydrostatic": hydrostatic,
    "hydrostatic_plain": hydrostatic_plain,
    "pipe_high_re": pipe_high_re,
    "dt_near_courant": dt_near_courant,
    "dt_beyond_courant": dt_beyond_courant,
    "dt_beyond_courant_adaptive": dt_beyond_courant_adaptive,
    "dt_near_viscous": dt_near_viscous,
    "dt_beyond_viscous": dt_beyond_viscous,
    "overlapping_start": overlapping_start,
    "overlapping_start_standard": overlapping_start_standard,
    "overlapping_closer": overlapping_closer,
    "thin_film": thin_film,
    "single_particle": single_particle,
    "full_tank": full_tank,
    "full_tank_surface_on": full_tank_surface_on,
    "full_tank_arrangement": full_tank_arrangement,
    **TWO_FLUID_CASES,
}
