"""Two-phase validation cases: the Laplace jump of a resting bubble, the bubble rise of
the paper (Sec. 3.1) and the 2D rising-bubble benchmark of Hysing et al. (2009), with
their numbers, plots and frames.

``taichi-mps validate laplace|bubble_rise|hysing`` runs them; the tests run coarse
versions.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import correlations
from .particles import Kind
from .validation import StepCost, _plt, _save, _simulation


def gas_state(state: dict, gas: int = 1):
    fluid = state["kind"] == Kind.FLUID
    is_gas = fluid & (state["fluid"] == gas)
    return is_gas, fluid


def gas_volume(state: dict, spacing: float, gas: int = 1) -> float:
    """Volume of the gas: the sum of its particles' Voronoi cells (cell_volumes)."""
    is_gas, _ = gas_state(state, gas)
    return float(cell_volumes(state["position"], np.flatnonzero(is_gas), spacing).sum())


def cell_volumes(points: np.ndarray, which: np.ndarray, spacing: float) -> np.ndarray:
    """Volumes of the Voronoi cells of points[which] among all the points (walls
    included), each at most 4 l0^d: a larger cell borders empty space (a shed particle
    at the free surface), not its fluid.

    Why Voronoi cells and not the MPS estimate l0^d n0 / n_i: a disordered arrangement
    reads a higher n at the same volume (a square lattice jittered by 0.1 l0 reads 3.3%
    more with re = 2.1 l0, ``python benchmarks/bubble_pressure_level.py --jitter``), so
    sum n0 / n_i read the paper's 57:1 bubble (l0 = 2.5e-4 m) at +1.3% when its cells
    had grown 8.9% (BENCHMARKS.md). On a lattice the two agree: l0^d per particle."""
    from scipy.spatial import ConvexHull, Voronoi, cKDTree

    cap = 4.0 * spacing ** points.shape[1]
    if len(which) == 0:
        return np.zeros(0)
    # the cells of points[which] depend only on points near them
    near = cKDTree(points[which]).query(points, distance_upper_bound=4.0 * spacing)[0]
    local = np.flatnonzero(np.isfinite(near))
    position_in_local = np.searchsorted(local, which)
    vor = Voronoi(points[local])
    volumes = np.empty(len(which))
    for k, i in enumerate(position_in_local):
        region = vor.regions[vor.point_region[i]]
        if not region or -1 in region:
            volumes[k] = cap
            continue
        corners = vor.vertices[region]
        volumes[k] = min(ConvexHull(corners).volume, cap) if len(corners) > points.shape[1] \
            else cap
    return volumes


def gas_piece_labels(state: dict, spacing: float, gas: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(gas mask, piece label of each gas particle): connected pieces of gas, particles
    closer than 1.5 l0 connected."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    is_gas, _ = gas_state(state, gas)
    x = state["position"][is_gas]
    if len(x) == 0:
        return is_gas, np.zeros(0, dtype=int)
    pairs = cKDTree(x).query_pairs(1.5 * spacing, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(x), len(x)))
    return is_gas, connected_components(graph, directed=False)[1]


def gas_pieces(state: dict, spacing: float, gas: int = 1) -> int:
    """Connected pieces of gas (particles closer than 1.5 l0 are connected)."""
    _, labels = gas_piece_labels(state, spacing, gas)
    return int(labels.max(initial=-1) + 1)


def largest_piece(state: dict, spacing: float, gas: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(gas mask, mask over the gas particles of the largest piece: the bubble; empty
    without gas)."""
    is_gas, labels = gas_piece_labels(state, spacing, gas)
    if len(labels) == 0:
        return is_gas, np.zeros(0, dtype=bool)
    return is_gas, labels == np.argmax(np.bincount(labels))


def gas_volumes(state: dict, spacing: float, gas: int = 1) -> tuple[float, float, int]:
    """(volume of all the gas, of its largest piece (the bubble), gas particles outside
    it), from the Voronoi cells (cell_volumes)."""
    is_gas, main = largest_piece(state, spacing, gas)
    if len(main) == 0:
        return 0.0, 0.0, 0
    cells = cell_volumes(state["position"], np.flatnonzero(is_gas), spacing)
    return float(cells.sum()), float(cells[main].sum()), int((~main).sum())


def aspect_ratio(state: dict, spacing: float, gas: int = 1) -> float:
    """Height (along the last axis, gravity's) over width (the first axis) of the bubble,
    the largest piece of gas, from its second moments (E = 1 for a circle; < 1 for a
    bubble flattened along the rise). Over all the gas, a
    trail of shed particles read as height: E = 1.21 for the 57:1 bubble at 0.19 s, 0.53
    for its largest piece (BENCHMARKS.md)."""
    is_gas, main = largest_piece(state, spacing, gas)
    x = state["position"][is_gas][main]
    cov = np.cov((x - x.mean(axis=0)).T)
    return float(math.sqrt(cov[-1, -1] / cov[0, 0]))


# -- Laplace jump -------------------------------------------------------------------------
def laplace(radius=1.5e-3, cells=15, steps=1000, dt=1.0e-5, sigma=0.01, source_term="mixed",
            gas_density=1.25, wall_layers=4, dim=2, out=None, **numerics) -> dict:
    """A resting bubble of radius R without gravity, a circle (dim 2) or a sphere (dim 3):
    the pressure jump between the gas and the liquid against (dim - 1) sigma / R, and the
    spurious velocity it leaves. ``numerics``: further Simulation settings (solver
    tolerance ...)."""
    import taichi_mps as mps

    if not cells >= 1.5:   # the fewest the scene's bubble() allows
        raise ValueError(f"cells (R / l0) must be >= 1.5, got {cells!r}")
    if not (isinstance(steps, int) and steps >= 2):
        raise ValueError(f"steps must be an integer >= 2 (the jump is averaged over "
                         f"the second half), got {steps!r}")
    l0 = radius / cells
    width = 4.0 * radius
    liquid = mps.Fluid("liquid", density=71.25, kinematic_viscosity=1.0e-4, surface_tension=sigma)
    gas = mps.Fluid("gas", density=gas_density, kinematic_viscosity=1.44e-5)
    scene = mps.Scene(dim=dim, spacing=l0)
    across = (width,) * (dim - 1)
    scene.tank(lo=(0.0,) * dim, hi=across + (width + 4 * l0,), wall_layers=wall_layers)
    # R of liquid on every side, so that no free surface lies within re of the interface:
    # with 3 l0 of liquid over a bubble of R = 6 l0 the jump measured the film as well
    # (it rose at 0.3-0.4 m/s before the film's top row became a free surface,
    # pressure/poisson.py, and a p = 0 row took p_j - p_i, pressure/gradient.py)
    scene.block(liquid, lo=(0.0,) * dim, hi=(width,) * dim)
    center = np.full(dim, 0.5 * width)
    scene.bubble(gas, center=center, radius=radius)
    sim = mps.Simulation(scene, dt=dt, source_term=source_term, **numerics)
    cost = StepCost(sim)
    jumps, speeds, liquid_levels = [], [], []

    def gas_and_liquid_levels(s):
        """The mean pressure of the gas within R - 3 l0 and of the liquid in the ring
        R + 4 l0 < r < R + 8 l0."""
        is_gas, fluid = gas_state(s)
        r = np.linalg.norm(s["position"] - center, axis=1)
        ring = fluid & ~is_gas & (r > radius + 4 * l0) & (r < radius + 8 * l0)
        return s["pressure"][is_gas & (r < radius - 3 * l0)].mean(), s["pressure"][ring].mean()

    for k in range(steps):
        cost.step()
        if k >= steps // 2:   # the second half: the jump has settled (t >> R / c)
            gas_level, liquid_level = gas_and_liquid_levels(sim.state())
            jumps.append(gas_level - liquid_level)
            liquid_levels.append(liquid_level)
            speeds.append(sim.last["max_speed"])
    expected = (dim - 1) * sigma / radius   # the sum of the two principal curvatures in 3D
    mu = liquid.dynamic_viscosity
    result = {
        "dim": dim, "radius": radius, "spacing": l0, "cells": cells, "steps": steps, "dt": dt,
        "density_ratio": liquid.density / gas_density,
        "jump": float(np.mean(jumps)), "jump_std": float(np.std(jumps)), "expected": expected,
        "error": float(np.mean(jumps) / expected - 1.0),
        "max_speed": float(np.max(speeds)), "capillary_velocity": sigma / mu,
        "max_speed_over_capillary": float(np.max(speeds) / (sigma / mu)),
        # the free surface's p = 0 should hold in the whole liquid without gravity
        "liquid_level": float(np.mean(liquid_levels)), **cost.result(),
    }
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        plt = _plt()
        s = sim.state()
        fig, ax = plt.subplots(figsize=(5, 4))
        fluid = s["kind"] == Kind.FLUID
        r = np.linalg.norm(s["position"][fluid] - center, axis=1)
        ax.plot(r / radius, s["pressure"][fluid], ".", ms=2)
        liquid_level = gas_and_liquid_levels(s)[1]
        ax.axhline(liquid_level, color="k", lw=0.8, ls="--", label="the liquid's ring")
        ax.axhline(liquid_level + expected, color="k", lw=0.8,
                   label=("2 " if dim == 3 else "") + "sigma / R above it")
        ax.set(xlabel="r / R", ylabel="p [Pa]",
               title=f"Laplace jump, {dim}D, R = {cells} l0: {result['jump']:.3f} Pa "
                     f"({result['error']:+.1%})")
        ax.legend()
        _save(fig, out, f"laplace_R{cells}l0" + ("_3d" if dim == 3 else ""), result)
    return result


# -- bubble rise -----------------------------------------------------------------------
def surface_height(state: dict, spacing: float, liquid: int = 0) -> float:
    """Mean height of the liquid's top: its highest particle in each column of width 4
    l0, averaged over the columns."""
    x = state["position"][(state["kind"] == Kind.FLUID) & (state["fluid"] == liquid)]
    column = np.floor((x[:, 0] - x[:, 0].min()) / (4 * spacing)).astype(int)
    tops = np.full(column.max() + 1, -np.inf)
    np.maximum.at(tops, column, x[:, 1])
    return float(tops[np.isfinite(tops)].mean())


def terminal_window(t: np.ndarray) -> np.ndarray:
    """Terminal: the mean rise velocity over the last third of the run (this mask); it is
    called terminal when the means of the two halves of that window differ by < 3%."""
    return t >= t[0] + 2.0 / 3.0 * (t[-1] - t[0])


def terminal_rise(t: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """(mean rise velocity over the terminal window, the relative difference of its two
    halves' means: the drift, terminal when < 3%)."""
    window = v[terminal_window(t)]
    half = len(window) // 2
    mean = float(window.mean())
    if half == 0:   # one sample in the window: no halves to compare
        return mean, float("nan")
    return mean, float(abs(window[half:].mean() - window[:half].mean()) / abs(mean))


def _frame_writer(sim, out, name: str, frames: bool):
    """(out as a Path, created; or None) and the run's frame writer into out/name, its
    first frame written (None without out or frames)."""
    if out is None:
        return None, None
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if not frames:
        return out, None
    from .output import FrameWriter

    writer = FrameWriter(sim, out / name, color="kind", video=True)
    writer.write()
    return out, writer


def _run_sampled(sim, until: float, every: float, sample, writer=None,
                 frame_every: float = 0.005) -> tuple[str, StepCost]:
    """Step ``sim`` to ``until``, calling ``sample(state)`` every ``every`` s (a true return
    ends the run, as its reason) and writing a frame every ``frame_every`` s. A
    SimulationError ends the run too, as its reason: what was measured and written so
    far is kept. Returns (why the run ended, its StepCost); the writer is closed."""
    from .simulation import SimulationError

    every_steps = max(1, int(round(every / sim.dt)))
    frame_steps = max(1, int(round(frame_every / sim.dt)))
    stopped, cost = "time", StepCost(sim)
    while sim.time < until - 1e-12:
        try:
            cost.step()
        except SimulationError as error:
            stopped = f"error: {error}"
            break
        if sim.step_count % every_steps == 0:
            reason = sample(sim.state())
            if reason:
                stopped = reason
                break
        if writer is not None and sim.step_count % frame_steps == 0:
            writer.write()
    if writer is not None:
        writer.close()
    return stopped, cost


#: Grace's spherical-cap region starts near this Eotvos number (REFERENCES.md)
CAP_EOTVOS = 40.0
#: the inviscid ellipsoidal theories (Tomiyama et al. 2002 and its 2D counterpart) are
#: taken where the liquid's Morton number is below this (the paper's ellipsoidal case:
#: 3e-9; its sphere and cap, viscous: 3e-4 and 3)
INVISCID_MORTON = 1e-6
#: the references that take the simulated shape, each a velocity per sample
#: (correlations.py), and their plot labels
SHAPE_THEORIES = {
    "cap_2d_inviscid": "2D cap on its nose's radius then, inviscid",
    "cap_2d_viscous": "2D cap on its nose's radius then, viscous potential flow",
    "ellipse_2d": "2D ellipse on its aspect ratio then (Tomiyama 2002's argument)",
    "tomiyama_2002": "Tomiyama et al. 2002 (3D) on its aspect ratio then",
}


def _shape_theories(d, liquid, gas, nose: list, aspect: list, g=correlations.G) -> dict:
    """{name in SHAPE_THEORIES: [velocity per sample]} for the theories whose premises the
    case meets: a cap's on its nose radii (nose, sampled only for caps); at low Morton
    number the ellipsoidal ones on its aspect ratios (nan where E >= 1)."""
    theory = {}
    for r in nose:
        u = correlations.cap_2d_bubble_velocity(r, liquid.density, gas.density,
                                                liquid.dynamic_viscosity, g)
        theory.setdefault("cap_2d_inviscid", []).append(u["inviscid"])
        theory.setdefault("cap_2d_viscous", []).append(u["viscous"])
    if correlations.morton(liquid.density, gas.density, liquid.dynamic_viscosity,
                           liquid.surface_tension, g) < INVISCID_MORTON:
        for name, f in (("ellipse_2d", correlations.ellipse_2d_velocity),
                        ("tomiyama_2002", correlations.tomiyama_2002_velocity)):
            theory[name] = [f(d, e, liquid.density, gas.density, liquid.surface_tension, g)
                            if e < 1.0 else math.nan for e in aspect]
    return theory


def is_cap(d, liquid, gas, g=correlations.G) -> bool:
    """In Grace's spherical-cap region by its Eotvos number (> CAP_EOTVOS)."""
    return correlations.eotvos(d, liquid.density, gas.density, liquid.surface_tension,
                               g) > CAP_EOTVOS


SERIES = ("t", "velocity", "volume", "bubble_volume", "shed", "aspect", "nose")   # bubble_rise's


def bubble_rise(case="ellipsoidal", spacing=2.0e-4, dt=1.0e-5, until=0.2, every=0.001,
                out=None, frames=True, **settings) -> dict:
    """Run scenes/bubble_rise.py: rise velocity of the gas centroid against time, the
    terminal velocity, the final shape and the Tomiyama et al. (1998) prediction."""
    if not until >= 2 * every:
        raise ValueError(f"until must be >= 2 x every = {2 * every:g} s (the rise velocity "
                         f"is the slope between samples), got {until!r}")
    module, sim = _simulation("bubble_rise.py", {"case": case, "spacing": spacing, "dt": dt,
                                                 **settings})
    d = 2.0 * sim.scene.bubbles[0].radius
    liquid, gas = sim.scene.fluids
    tank = {**module.PARAMETERS, **settings}   # the liquid's width and depth
    out, writer = _frame_writer(sim, out, case, frames)
    volume0 = gas_volume(sim.state(), sim.spacing)
    surface0 = surface_height(sim.state(), sim.spacing)
    t, y, volume, main_volume, shed, aspect, nose = [], [], [], [], [], [], []
    mu_l = liquid.dynamic_viscosity
    cap = is_cap(d, liquid, gas)   # then the 2D cap theory on its nose at each sample

    def sample(s):
        is_gas, _ = gas_state(s)
        t.append(sim.time)
        y.append(float(s["position"][is_gas, 1].mean()))
        v_all, v_main, outside = gas_volumes(s, sim.spacing)
        volume.append(v_all / volume0)
        main_volume.append(v_main / volume0)
        shed.append(outside)
        aspect.append(aspect_ratio(s, sim.spacing))
        if cap:
            nose.append(nose_circle(bubble_outline(s, sim.spacing))[1])
        # near the free surface: no longer rising freely
        return "surface" if s["position"][is_gas, 1].max() > tank["depth"] - 0.5 * d else ""

    stopped, cost = _run_sampled(sim, until, every, sample, writer)
    if not t:
        raise RuntimeError(f"the {case} rise stopped before its first sample ({stopped})")
    t, y = np.array(t), np.array(y)
    # a run stopped before its second sample has no slope
    v = np.gradient(y, t) if len(t) >= 2 else np.full(len(t), np.nan)
    v_terminal, drift = terminal_rise(t, v)
    state = sim.state()
    predicted = correlations.terminal_velocity(d, liquid.density, gas.density, mu_l,
                                               liquid.surface_tension)
    # the 2D theory of a round bubble at low Re, the bubble on the axis (None: its
    # premises fail)
    round_2d = correlations.round_2d_bubble_reference(
        d, liquid.density, gas.density, mu_l, liquid.surface_tension, 0.5 * tank["width"])
    shape_theory = _shape_theories(d, liquid, gas, nose, aspect)
    window = terminal_window(t)

    def over_window(series):   # the series' mean over the terminal window (None: no series)
        return float(np.nanmean(np.array(series)[window])) if series else None
    result = {
        "case": case, "spacing": spacing, "dt": dt, "diameter": d,
        "eotvos": correlations.eotvos(d, liquid.density, gas.density, liquid.surface_tension),
        "morton": correlations.morton(liquid.density, gas.density, mu_l, liquid.surface_tension),
        "density_ratio": liquid.density / gas.density,
        "terminal_velocity": v_terminal, "terminal": drift < 0.03, "window_drift": drift,
        "tomiyama_velocity": predicted, "error": v_terminal / predicted - 1.0,
        "round_2d_oseen_velocity": round_2d["oseen"] if round_2d else None,
        "round_2d_walls_velocity": round_2d["walls"] if round_2d else None,
        "nose_radius": over_window(nose), "final_nose_radius": nose[-1] if nose else None,
        **{f"{name}_velocity": over_window(shape_theory.get(name)) for name in SHAPE_THEORIES},
        "reynolds": liquid.density * v_terminal * d / mu_l,
        "aspect_ratio": aspect_ratio(state, sim.spacing), "pieces": gas_pieces(state, sim.spacing),
        "volume_min": float(np.min(volume)), "volume_max": float(np.max(volume)),
        "bubble_volume_min": float(np.min(main_volume)),
        "bubble_volume_max": float(np.max(main_volume)), "shed_max": int(np.max(shed)),
        "time": float(t[-1]), "stopped_by": stopped, "steps": sim.step_count,
        # the liquid's top rises as its volume grows (and once it reaches the lid, the
        # tank is closed: surface_lost_at)
        "surface_rise": (surface_height(state, sim.spacing) - surface0) / tank["depth"],
        "surface_lost_at": sim.surface_lost_at,
        **cost.result(),
        "t": t.tolist(), "velocity": v.tolist(), "volume": volume,
        "bubble_volume": main_volume, "shed": shed, "aspect": aspect, "nose": nose,
    }
    if out is not None:
        np.savez_compressed(out / f"{case}_final.npz", **state)
        plt = _plt()
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(t, v, label="MPS (2D)")
        ax.axhline(predicted, color="k", ls="--", label="Tomiyama et al. 1998 (3D)")
        if round_2d:
            ax.axhline(round_2d["oseen"], color="C2", ls=":",
                       label="round 2D bubble, Oseen drag (unbounded)")
            ax.axhline(round_2d["walls"], color="C3", ls=":",
                       label="round 2D bubble, Stokes drag between the walls")
        for k, (name, series) in enumerate(shape_theory.items()):
            ax.plot(t, series, color=f"C{k + 4}", ls=":", label=SHAPE_THEORIES[name])
        ax.set(xlabel="t [s]", ylabel="rise velocity [m/s]",
               title=f"{case}: d = {d * 1e3:.1f} mm, Eo = {result['eotvos']:.2g}, "
                     f"M = {result['morton']:.2g}")
        ax.legend()
        _save(fig, out, f"{case}_velocity", result)
    return result


def velocity_figure(results: list, out) -> Path:
    """The rise velocities of all cases against time, over Tomiyama's (3D) terminal
    velocity, the window the terminal velocity is taken over marked: out/velocity.png."""
    out = Path(out)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in results:
        t, v = np.array(r["t"]), np.array(r["velocity"]) / r["tomiyama_velocity"]
        line, = ax.plot(t, v, label=f"{r['case']} ({r['terminal_velocity']:.3f} m/s"
                                    f"{'' if r['terminal'] else ', not terminal'})")
        last = terminal_window(t)
        ax.plot(t[last], np.full(last.sum(), r["error"] + 1.0), color=line.get_color(), lw=3,
                alpha=0.5)
    ax.axhline(1.0, color="k", ls="--", lw=0.8, label="Tomiyama et al. 1998 (3D)")
    ax.set(xlabel="t [s]", ylabel="rise velocity / Tomiyama's terminal velocity",
           title="MPS (2D) bubble rise; thick: the terminal-velocity window")
    ax.legend(fontsize=8)
    _save(fig, out, "velocity")
    return out / "velocity.png"


def shapes_figure(results: list, out, at: dict | None = None) -> Path:
    """The shapes side by side, like the paper's Fig. 2: out/shapes.png. Each case's
    final state, or, for a case named in ``at`` ({case: t}), the frame snapshot nearest
    t (a run that broke down: its shape before it did)."""
    out = Path(out)
    plt = _plt()
    fig, axes = plt.subplots(1, len(results), figsize=(4 * len(results), 4))
    for ax, r in zip(np.atleast_1d(axes), results, strict=True):
        s = np.load(out / f"{r['case']}_final.npz")
        if at and r["case"] in at:
            snapshots = [np.load(f) for f in sorted((out / r["case"]).glob("snapshot_*.npz"))]
            s = min(snapshots, key=lambda q: abs(float(q["time"]) - at[r["case"]]))
        is_gas, main = largest_piece(s, r["spacing"])
        x = s["position"][is_gas]
        c = x[main].mean(axis=0)   # centred on the bubble; shed gas drawn too, lighter
        ax.plot((x[main, 0] - c[0]) * 1e3, (x[main, 1] - c[1]) * 1e3, ".", ms=3)
        ax.plot((x[~main, 0] - c[0]) * 1e3, (x[~main, 1] - c[1]) * 1e3, ".", ms=3, alpha=0.3)
        title = (f"{r['case']}, t = {float(s['time']):.3f} s: E = {aspect_ratio(s, r['spacing']):.2f}\n"
                 f"V = {r['terminal_velocity']:.3f} m/s ({r['error']:+.0%} vs Tomiyama)")
        if r.get("nose_radius"):   # a cap: its nose circle, dashed
            centre, radius = nose_circle(bubble_outline(s, r["spacing"]))
            arc = np.linspace(-0.5, 0.5, 50) * np.pi
            ax.plot((centre[0] - c[0] + radius * np.sin(arc)) * 1e3,
                    (centre[1] - c[1] + radius * np.cos(arc)) * 1e3, "k--", lw=0.8)
            title += f"\nnose R = {radius * 1e3:.1f} mm (dashed)"
        ax.set_aspect("equal")
        ax.set(title=title, xlabel="x [mm]", ylabel="y [mm]")
    _save(fig, out, "shapes")
    return out / "shapes.png"


# -- Hysing et al. (2009) -----------------------------------------------------------------
#: Benchmark values of Hysing et al. (2009), Int. J. Numer. Meth. Fluids 60:1259, for the
#: finest grid of its TP2D code, quoted from the paper's table (the stored text showed
#: its abstract, not the table): its three codes "agree very well" on test case 1, and on
#: test case 2 up to the break-up of the bubble.
HYSING_REFERENCE = {
    1: {"max_velocity": 0.2417, "max_velocity_time": 0.9213, "final_centroid": 1.0813,
        "min_circularity": 0.9013, "min_circularity_time": 1.9041},
    2: {"max_velocity": 0.2502, "max_velocity_time": 0.7317, "final_centroid": 1.1380},
}
HYSING_SERIES = ("t", "velocity", "centroid", "circularity", "column_flux", "nose")
# The span (in the benchmark's time) of the centred moving mean of the rise velocity
# whose peak is compared with the benchmark's, beside the raw peak: at R = 10 l0 the gas's
# mean velocity jumps by up to 11% between samples 0.04 apart, and the raw peak moved
# from +1.2% to +6.0% with dt or l0 changed by 1e-4 of themselves (BENCHMARKS.md); the
# benchmark's own curve is smooth and broad at its peak.
HYSING_SMOOTHING = 0.1


def column_flux(state: dict, height: float, spacing: float) -> float:
    """Net volume flux per unit width up through the line y = height, both fluids: the
    mean vertical velocity of the fluid particles within one spacing of it. Over a closed
    floor an incompressible column has none at any height; here it is the rate at which
    the fluid below the line gains volume (MPS's particle volume is not conserved: as the
    arrangement disorders at n = n0, it spreads, BENCHMARKS.md), and everything above
    the line, the bubble at its centroid included, moves up with it."""
    fluid = state["kind"] == Kind.FLUID
    band = fluid & (np.abs(state["position"][:, 1] - height) < spacing)
    return float(state["velocity"][band, 1].mean()) if band.any() else 0.0


def liquid_dissipation(state: dict, spacing: float, mu_liquid: float) -> tuple[float, float]:
    """The viscous dissipation of the liquid's velocity field, 2 mu sum e:e V (V =
    l0^dim), and the part of it within 3 l0 of the gas: the strain rate e fitted by least
    squares (weights re / r - 1) over each liquid particle's liquid and wall neighbours
    within re = 2.1 l0, walls at rest (no slip), the gas left out (the interface is nearly
    free of shear). Exact for a linear field; 8 pi mu U^2 for potential flow past a
    circle (tests/test_bubble_rise.py)."""
    from scipy.spatial import cKDTree

    kind, fluid, x, u = state["kind"], state["fluid"], state["position"], state["velocity"]
    liquid = (kind == Kind.FLUID) & (fluid == 0)
    wall = kind == Kind.WALL
    gas = (kind == Kind.FLUID) & (fluid == 1)
    support = liquid | wall
    xs, us = x[support], np.where(wall[support, None], 0.0, u[support])
    xl, ul = x[liquid], u[liquid]
    re, dim = 2.1 * spacing, x.shape[1]
    pairs = cKDTree(xl).sparse_distance_matrix(cKDTree(xs), re, output_type="ndarray")
    pairs = pairs[pairs["v"] > 1e-12 * spacing]            # not the particle itself
    i, j = pairs["i"], pairs["j"]
    r, du = xs[j] - xl[i], us[j] - ul[i]
    w = re / pairs["v"] - 1.0
    g = np.zeros((len(xl), dim, dim))
    b = np.zeros((len(xl), dim, dim))
    np.add.at(g, i, w[:, None, None] * r[:, :, None] * r[:, None, :])
    np.add.at(b, i, w[:, None, None] * r[:, :, None] * du[:, None, :])
    ok = np.linalg.det(g) > 1e-6 * spacing ** (2 * dim)
    grad = np.zeros_like(b)
    grad[ok] = np.linalg.solve(g[ok], b[ok])              # grad[a, b] = d u_b / d x_a
    e = 0.5 * (grad + grad.transpose(0, 2, 1))
    rate = (e * e).sum(axis=(1, 2))
    per_particle = 2.0 * mu_liquid * rate * spacing**dim
    by_gas = np.zeros(len(rate), dtype=bool)
    if gas.any():
        by_gas = cKDTree(x[gas]).query(x[liquid])[0] < 3.0 * spacing
    return float(per_particle.sum()), float(per_particle[by_gas].sum())


def bubble_outline(state: dict, spacing: float, gas: int = 1) -> np.ndarray:
    """The bubble's outline, a closed polyline (n, 2): the 0.5 contour of the gas
    fraction, the particles' fluid smoothed over 3 l0 (weights (1 - r / 3 l0)^2) on a grid
    of l0 / 4; of its contour lines, the one that encloses the most area."""
    from contourpy import contour_generator
    from scipy.spatial import cKDTree

    fluid = state["kind"] == Kind.FLUID
    x = state["position"][fluid]
    is_gas = state["fluid"][fluid] == gas
    radius, h = 3.0 * spacing, 0.25 * spacing
    lo, hi = x[is_gas].min(axis=0) - 2 * radius, x[is_gas].max(axis=0) + 2 * radius
    gx, gy = np.arange(lo[0], hi[0], h), np.arange(lo[1], hi[1], h)
    grid = np.stack(np.meshgrid(gx, gy), axis=-1).reshape(-1, 2)
    pairs = cKDTree(grid).sparse_distance_matrix(cKDTree(x), radius, output_type="coo_matrix")
    w = (1.0 - pairs.data / radius) ** 2
    total = np.bincount(pairs.row, w, minlength=len(grid))
    of_gas = np.bincount(pairs.row, w * is_gas[pairs.col], minlength=len(grid))
    fraction = np.divide(of_gas, total, out=np.zeros_like(total), where=total > 0)
    lines = contour_generator(x=gx, y=gy, z=fraction.reshape(len(gy), len(gx))).lines(0.5)
    return max(lines, key=enclosed_area)


def enclosed_area(line: np.ndarray) -> float:
    """Area a closed polyline encloses (the shoelace formula)."""
    return 0.5 * abs(np.dot(line[:-1, 0], line[1:, 1]) - np.dot(line[1:, 0], line[:-1, 1]))


def circularity(state: dict, spacing: float, gas: int = 1) -> float:
    """Hysing et al.'s degree of circularity, pi d_a / P_b: the perimeter of the circle of
    the bubble's area over the bubble's perimeter (1 for a circle), on bubble_outline.
    The lattice's steps still lengthen the outline: a lattice disc of R = 10 or 20 l0
    reads 0.99 (tests/test_bubble_rise.py); with 1.5 l0, 0.95."""
    return outline_circularity(bubble_outline(state, spacing, gas))


def outline_circularity(outline: np.ndarray) -> float:
    perimeter = float(np.sum(np.linalg.norm(np.diff(outline, axis=0), axis=1)))
    return 2.0 * math.sqrt(math.pi * enclosed_area(outline)) / perimeter


def _fit_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle through points (Kasa's algebraic fit): (centre, radius)."""
    a = np.c_[2.0 * points, np.ones(len(points))]
    c = np.linalg.lstsq(a, (points ** 2).sum(axis=1), rcond=None)[0]
    return c[:2], float(math.sqrt(c[2] + c[0] ** 2 + c[1] ** 2))


def nose_circle(outline: np.ndarray, half_angle: float = 45.0) -> tuple[np.ndarray, float]:
    """(centre, radius) of a bubble's nose: the circle fitted to the outline's points
    within ``half_angle`` degrees of the top as seen from the circle's centre (refitted
    from a fit to the outline's upper half). A cap's front is near a circle over about
    +-50 degrees (Davies & Taylor 1950); the cap theory holds at the nose. Below ~35
    degrees the outline's ripples of about l0 steer the fit (BENCHMARKS.md)."""
    centre, radius = _fit_circle(outline[outline[:, 1] >= outline[:, 1].mean()])
    for _ in range(10):
        d = outline - centre
        near_top = np.abs(np.degrees(np.arctan2(d[:, 0], d[:, 1]))) <= half_angle
        centre, radius = _fit_circle(outline[near_top])
    return centre, radius


def hysing(case=1, spacing=1.0 / 80, dt=1.0e-3, until=3.0, every=0.02, out=None, frames=True,
           **settings) -> dict:
    """Run scenes/hysing_bubble.py: the bubble's rise velocity (its particles' mean
    vertical velocity), centroid and circularity against time, against the benchmark's
    values (HYSING_REFERENCE; the final centroid is compared when the run reaches t = 3).
    Case 2 (Eo = 125) is a cap: the 2D cap theory on its nose at each sample too."""
    module, sim = _simulation("hysing_bubble.py", {"case": case, "spacing": spacing, "dt": dt,
                                                   **settings})
    liquid, gas = sim.scene.fluids
    g, d = -float(sim.scene.gravity[-1]), 2.0 * sim.scene.bubbles[0].radius
    cap, nose = is_cap(d, liquid, gas, g), []
    out, writer = _frame_writer(sim, out, f"case{case}", frames)
    volume0 = gas_volume(sim.state(), sim.spacing)
    surface0 = surface_height(sim.state(), sim.spacing)
    t, velocity, centroid, circle, volume, pieces, flux = [], [], [], [], [], [], []

    def sample(s):
        is_gas, _ = gas_state(s)
        t.append(sim.time)
        velocity.append(float(s["velocity"][is_gas, 1].mean()))
        centroid.append(float(s["position"][is_gas, 1].mean()))
        flux.append(column_flux(s, centroid[-1], sim.spacing))
        outline = bubble_outline(s, sim.spacing)
        circle.append(outline_circularity(outline))
        if cap:
            nose.append(nose_circle(outline)[1])
        volume.append(gas_volume(s, sim.spacing) / volume0)
        pieces.append(gas_pieces(s, sim.spacing))

    stopped, cost = _run_sampled(sim, until, every, sample, writer, frame_every=0.05)
    fastest, roundest = int(np.argmax(velocity)), int(np.argmin(circle))
    # the rise relative to the column round the bubble: the benchmark's incompressible
    # column has no net flux, so there the two are one
    relative = np.array(velocity) - np.array(flux)
    fastest_relative = int(np.argmax(relative))
    shape_theory = _shape_theories(d, liquid, gas, nose, [], g)
    width = int(round(HYSING_SMOOTHING / every)) // 2 * 2 + 1   # samples, odd: centred
    smooth = (np.convolve(velocity, np.ones(width) / width, "valid") if len(velocity) >= width
              else np.array([]))   # (np.convolve would swap its arguments)
    peak = int(np.argmax(smooth)) if smooth.size else None
    smooth_max, smooth_max_time = ((None, None) if peak is None
                                   else (float(smooth[peak]), t[peak + width // 2]))
    result = {
        "case": case, "spacing": spacing, "dt": dt, "settings": settings,
        "max_velocity": velocity[fastest], "max_velocity_time": t[fastest],
        "smoothed_max_velocity": smooth_max, "smoothed_max_velocity_time": smooth_max_time,
        "column_flux_at_max": flux[fastest],
        "max_relative_velocity": float(relative[fastest_relative]),
        "max_relative_velocity_time": t[fastest_relative],
        # the cap theory on the nose then, against max_relative_velocity
        **{f"{name}_at_max_relative": series[fastest_relative]
           for name, series in shape_theory.items()},
        "max_column_flux": float(np.max(np.abs(flux))),
        "final_centroid": centroid[-1], "min_circularity": circle[roundest],
        "min_circularity_time": t[roundest], "volume_min": float(np.min(volume)),
        "volume_max": float(np.max(volume)), "pieces_max": int(np.max(pieces)),
        # the liquid's growth as its arrangement disorders (effects/shifting.py)
        "surface_rise": (surface_height(sim.state(), sim.spacing) - surface0) / module.DEPTH,
        "time": t[-1], "stopped_by": stopped, "steps": sim.step_count, **cost.result(),
    }
    reference = HYSING_REFERENCE[case]
    result["reference"] = reference
    result["errors"] = {k: result[k] / v - 1.0 for k, v in reference.items()
                        if k != "final_centroid" or abs(t[-1] - 3.0) < 0.5 * every}
    if smooth_max is not None:
        result["errors"]["smoothed_max_velocity"] = smooth_max / reference["max_velocity"] - 1.0
    result.update(t=t, velocity=velocity, centroid=centroid, circularity=circle,
                  column_flux=flux, nose=nose)
    if out is not None:
        plt = _plt()
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
        for ax, key, label in zip(axes, ("velocity", "centroid", "circularity"),
                                  ("rise velocity", "centroid y", "circularity"), strict=True):
            ax.plot(t, result[key], label=f"MPS, l0 = R / {0.25 / spacing:.0f}")
            ax.set(xlabel="t", ylabel=label)
        if smooth.size:
            axes[0].plot(t[width // 2: len(t) - width // 2], smooth, lw=1,
                         label=f"MPS, its moving mean over {HYSING_SMOOTHING:g}")
        axes[0].plot(t, relative, "--", lw=1, label="MPS, relative to the column (v - flux)")
        axes[0].plot(t, flux, ":", lw=1, label="column's net flux at the centroid")
        for k, (name, series) in enumerate(shape_theory.items()):
            axes[0].plot(t, series, color=f"C{k + 4}", ls=":", label=SHAPE_THEORIES[name])
        axes[0].plot(reference["max_velocity_time"], reference["max_velocity"], "k*", ms=10,
                     label="Hysing et al. 2009: maximum")
        axes[1].plot(3.0, reference["final_centroid"], "k*", ms=10, label="Hysing et al.: t = 3")
        if "min_circularity" in reference:
            axes[2].plot(reference["min_circularity_time"], reference["min_circularity"], "k*",
                         ms=10, label="Hysing et al.: minimum")
        for ax in axes:
            ax.legend(fontsize=8)
        fig.suptitle(f"Hysing et al. (2009) test case {case}, 2D rising bubble")
        _save(fig, out, f"case{case}", result)
    return result
