"""Validation cases: run a scene, compare with its reference, write a plot and numbers.

``taichi-mps validate hydrostatic|dam_break`` runs them; the tests run coarse versions
and check the numbers. Observers only: everything here reads ``sim.state()``.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np

from .particles import Kind
from .probes import interpolate

SCENES = Path(__file__).resolve().parent.parent / "scenes"
G = 9.81


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, out: Path, stem: str, result: dict | None = None) -> None:
    """Write a validation figure (and its numbers) as out/stem.png (+ out/stem.json)."""
    fig.tight_layout()
    fig.savefig(out / f"{stem}.png", dpi=90)
    _plt().close(fig)
    if result is not None:
        (out / f"{stem}.json").write_text(json.dumps(result, indent=1))


class StepCost:
    """Wall seconds and PPE iterations of the steps a validation case runs, the observers'
    sampling left out. The first step is not timed: it compiles (or loads from the
    offline cache) every kernel of a new simulation, ~1-2 s here, as much as a thousand
    steps of a small case."""

    def __init__(self, sim):
        self.sim, self.seconds, self.steps, self.iterations = sim, 0.0, 0, 0

    def step(self) -> dict:
        t0 = time.perf_counter()
        last = self.sim.step()
        if self.sim.step_count > 1:
            self.seconds += time.perf_counter() - t0
            self.steps += 1
        self.iterations += last["ppe_iterations"]
        return last

    def advance(self, steps: int) -> None:
        for _ in range(steps):
            self.step()

    def result(self) -> dict:
        return {"wall_seconds": self.seconds, "timed_steps": self.steps,
                "steps_per_s": self.steps / max(self.seconds, 1e-12),
                "ppe_iterations": self.iterations / max(self.sim.step_count, 1),
                "particles": int(self.sim.particles.count[None])}


def _simulation(scene_file: str, settings: dict):
    from .cli import load_scene_module, make_simulation

    module = load_scene_module(SCENES / scene_file)
    return module, make_simulation(module, [f"{k}={v!r}" for k, v in settings.items()])


def hydrostatic(spacing=0.01, height=0.3, width=0.2, until=1.0, settle=0.5, samples=50,
                out=None, **numerics) -> dict:
    """Still water column: time-mean probe pressure along the centre line against
    rho g (H - y) over t in [settle, until]; the free surface is taken at the block top H,
    half a spacing above the top particle row (where the scene's corrected gradient puts
    its p = 0; the plain one imposes p = 0 on the top row itself)."""
    module, sim = _simulation("hydrostatic.py", {"spacing": spacing, "height": height,
                                                "width": width, **numerics})
    rho = sim.scene.fluids[0].density
    ys = np.arange(1.5 * spacing, height - 2.0 * spacing, spacing)   # below the surface rows
    points = np.stack([np.full_like(ys, width / 2), ys], axis=1)
    cost = StepCost(sim)
    cost.advance(sim.steps_until(settle))
    times, profiles, speeds, rms = [], [], [], []
    step_every = max(1, sim.steps_until(until) // samples)
    while sim.time < until - 1e-12:
        cost.advance(min(step_every, sim.steps_until(until)))
        state = sim.state()
        fluid = state["kind"] == Kind.FLUID
        times.append(sim.time)
        profiles.append(interpolate(state, points, sim.lattice.re_n, "pressure"))
        speed = np.linalg.norm(state["velocity"][fluid], axis=1)
        speeds.append(float(speed.max()))
        rms.append(float(np.sqrt(np.mean(speed**2))))
    profiles = np.array(profiles)
    reference = rho * G * (height - ys)
    mean = np.nanmean(profiles, axis=0)
    result = {
        "spacing": spacing, "dt": sim.dt, "source_term": sim.numerics.source_term,
        "l2_error": float(np.sqrt(np.nanmean((mean - reference) ** 2) / np.mean(reference**2))),
        "oscillation": float(np.nanstd(profiles[:, 0]) / (rho * G * height)),
        "max_speed": float(max(speeds)),
        "max_speed_over_sqrt_gH": float(max(speeds) / np.sqrt(G * height)),
        "rms_speed": float(np.mean(rms)),
        "window": [settle, until], **cost.result(),
    }
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        plt = _plt()
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        ax[0].plot(reference, ys, "k-", label=r"$\rho g (H - y)$")
        ax[0].plot(mean, ys, "o", ms=3, label=f"MPS, mean over t = {settle}-{until} s")
        ax[0].set(xlabel="pressure [Pa]", ylabel="y [m]", title=f"L2 error {result['l2_error']:.2%}")
        ax[0].legend()
        ax[1].plot(times, profiles[:, 0] / (rho * G * height), label=f"probe y = {ys[0]:.3f} m")
        ax[1].set(xlabel="t [s]", ylabel=r"$p / \rho g H$",
                  title=f"std {result['oscillation']:.3f}, max |u| {result['max_speed']:.3f} m/s")
        ax[1].legend()
        _save(fig, out, f"hydrostatic_l0_{spacing:g}", result)
    return result


def dam_break_front(resolution=20, until=1.0, samples=100, a=0.146, **numerics) -> dict:
    """Surge front x_front(t) (the largest x of the fluid on the tank floor, within 2 l0
    of it) in the units of Martin & Moyce: Z = x/a against T = t sqrt(2 g / a)."""
    module, sim = _simulation("dam_break.py", {"resolution": resolution, "a": a, **numerics})
    times, fronts = [0.0], [a]
    step_every = max(1, sim.steps_until(until) // samples)
    floor = 2 * sim.spacing
    cost = StepCost(sim)
    while sim.time < until - 1e-12:
        cost.advance(min(step_every, sim.steps_until(until)))
        s = sim.state()
        low = (s["kind"] == Kind.FLUID) & (s["position"][:, 1] < floor)
        times.append(sim.time)
        fronts.append(float(s["position"][low, 0].max() + 0.5 * sim.spacing) if low.any() else np.nan)
    t, x = np.array(times), np.array(fronts)
    return {"resolution": resolution, "spacing": sim.spacing, "dt": sim.dt,
            **cost.result(), "T": t * np.sqrt(2 * G / a), "Z": x / a, "t": t, "x": x}


#: The measured surge front of Koshizuka & Oka (1996, Nucl. Sci. Eng. 123:421; a = 0.146 m,
#: the column a x 2a, as scenes/dam_break.py): (T, Z), the digitized points of PySPH's
#: examples/db_exp_data.py. The experiment's gate is not modelled (the run starts from a
#: column at rest with the gate gone), so a simulated front is expected to lead it.
MEASURED_FRONT = np.array([[0.0, 1.000], [0.381, 1.111], [0.769, 1.252], [1.153, 1.505],
                           [1.537, 1.892], [1.935, 2.241], [2.323, 2.615], [2.719, 3.003],
                           [3.096, 3.624]])


def front_against_measured(run) -> dict:
    """The run's front at the measured points' T (those it reached): Z - Z_measured."""
    T, Z = MEASURED_FRONT[MEASURED_FRONT[:, 0] <= run["T"][-1]].T
    dz = np.interp(T, run["T"], run["Z"]) - Z
    return {"T": T, "dZ": dz, "rms": float(np.sqrt(np.mean(dz**2))), "mean": float(dz.mean())}


def dam_break(resolutions=(20, 40), until=1.0, out="renders/dam_break_front", **numerics) -> list:
    """Front position at several resolutions: CSV + plot, with the measured front of
    Koshizuka & Oka (MEASURED_FRONT; each run's difference from it as ``measured``); the
    differences between the runs are the resolution error."""
    runs = [dam_break_front(r, until=until, **numerics) for r in resolutions]
    for r in runs:
        r["measured"] = front_against_measured(r)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "front.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["resolution", "t", "x_front", "T", "Z"])
        for r in runs:
            for row in zip(r["t"], r["x"], r["T"], r["Z"], strict=True):
                w.writerow([r["resolution"], *(f"{v:.6g}" for v in row)])
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in runs:
        ax.plot(r["T"], r["Z"], label=f"a/l0 = {r['resolution']} ({r['particles']} particles)")
    ax.plot(*MEASURED_FRONT.T, "ko", mfc="none", label="measured (Koshizuka & Oka 1996)")
    ax.set(xlabel=r"$T = t \sqrt{2g/a}$", ylabel="Z = front / a", title="Dam break surge front")
    ax.legend()
    _save(fig, out, "front")
    return runs


def poiseuille_series(y, t, G, h, mu, rho, terms=200):
    """Start-up of plane Poiseuille flow from rest (REFERENCES.md):
    u = u_s(y) - sum_{n odd} 4 G h^2 / (mu pi^3 n^3) sin(n pi y / h) exp(-n^2 pi^2 nu t / h^2)."""
    nu = mu / rho
    u = G / (2 * mu) * y * (h - y)
    for n in range(1, 2 * terms, 2):
        u -= (4 * G * h**2 / (mu * np.pi**3 * n**3) * np.sin(n * np.pi * y / h)
              * np.exp(-(n**2) * np.pi**2 * nu * t / h**2))
    return u


class _RowProfile:
    """Streamwise velocity of the fluid particles within 2 l0 of x = x_probe, binned into
    the pipe's particle rows and summed over samples. The error of a row is the mean of
    u_i - u_ref(y_i) over its particles, each compared at its own height: comparing the
    row mean with u_ref at the row centre adds the particles' offset from the centre times
    the shear rate (beside a wall 0.1 l0 is 2% of u_max), a sampling error, not a flow one."""

    def __init__(self, x_probe, spacing, rows, y0, reference):
        self.x_probe, self.l0, self.rows, self.y0 = x_probe, spacing, rows, y0
        self.reference = reference
        self.sums = np.zeros((4, rows))   # u, u - u_ref(y), y, count
        self.samples = 0

    def add(self, state):
        fluid = state["kind"] == Kind.FLUID
        x, u = state["position"][fluid], state["velocity"][fluid, 0]
        near = np.abs(x[:, 0] - self.x_probe) < 2 * self.l0
        y, u = x[near, 1] - self.y0, u[near]
        r = np.clip(np.floor(y / self.l0).astype(int), 0, self.rows - 1)
        for k, values in enumerate((u, u - self.reference(y), y, np.ones_like(y))):
            self.sums[k] += np.bincount(r, weights=values, minlength=self.rows)
        self.samples += 1
        return self

    def _mean(self, k):
        return self.sums[k] / np.maximum(self.sums[3], 1)

    def velocity(self):
        return self._mean(0)

    def errors(self):
        return self._mean(1)

    def heights(self):
        return self._mean(2)


def poiseuille(until=15.0, window=(14.8, 15.0), x_probe=1.0, snapshots=(0.2, 0.5, 1.0, 2.0),
               out=None, **settings) -> dict:
    """The paper's pipe case: profile u(y) at x_probe averaged over the window against the
    analytic steady profile, the start-up transient against the series solution, the
    particle-count drift and the wall time."""
    import time as _time

    module, sim = _simulation("poiseuille.py", settings)
    pipe = sim.scene.pipe_geometry
    fluid = sim.scene.fluids[0]
    l0, h = sim.spacing, float(pipe.hi[1] - pipe.lo[1])
    length = float(pipe.hi[0] - pipe.lo[0])
    mu, rho = fluid.dynamic_viscosity, fluid.density
    G = (pipe.inlet_pressure - pipe.outlet_pressure) / length
    rows = int(pipe.counts[1])
    y = (np.arange(rows) + 0.5) * l0
    u_max = G * h**2 / (8 * mu)
    count0 = int(np.sum(sim.state()["kind"] == Kind.FLUID))

    def profile(reference):
        return _RowProfile(x_probe, l0, rows, pipe.lo[1], reference)

    wall0 = _time.perf_counter()
    cost = StepCost(sim)
    startup = {}
    pending = sorted(t for t in snapshots if t < window[0])
    # Every step of the window (1000 at the paper's dt): with 21 samples the near-wall rows
    # still changed by ~1% of u_max from run to run.
    steady = profile(lambda yy: G / (2 * mu) * yy * (h - yy))
    while sim.time < until - 1e-9:
        cost.step()
        if pending and sim.time >= pending[0] - 1e-9:
            t = pending.pop(0)
            startup[t] = profile(lambda yy, t=t: poiseuille_series(yy, t, G, h, mu, rho))
            startup[t].add(sim.state())
        if sim.time >= window[0] - 1e-9:
            steady.add(sim.state())
    wall = _time.perf_counter() - wall0
    u, err = steady.velocity(), steady.errors() / u_max
    exact = G / (2 * mu) * y * (h - y)
    centre_err = (u - exact) / u_max   # the row mean against u_exact at the row centre
    rows_at_walls = [0, 1, -2, -1]
    count1 = int(np.sum(sim.state()["kind"] == Kind.FLUID))
    result = {
        "spacing": l0, "dt": sim.dt, "source_term": sim.numerics.source_term,
        "u_max_exact": u_max, "u_center": float(u[rows // 2 - 1: rows // 2 + 1].mean()),
        "l2_error": float(np.sqrt(np.mean(err**2))),
        "max_error": float(np.abs(err).max()), "max_error_at_y": float(y[np.argmax(np.abs(err))]),
        "near_wall_errors": [float(e) for e in err[rows_at_walls]],
        "flow_rate_error": float(np.sum(u) / np.sum(exact) - 1.0),
        "row_centre_l2_error": float(np.sqrt(np.mean(centre_err**2))),
        "row_centre_near_wall_errors": [float(e) for e in centre_err[rows_at_walls]],
        "near_wall_row_offsets_l0": [float(d) for d in (steady.heights() - y)[rows_at_walls] / l0],
        "particle_drift": (count1 - count0) / count0,
        "wall_seconds": wall, "samples": steady.samples,
        "startup_errors": {str(t): float(np.sqrt(np.mean((p.errors() / u_max) ** 2)))
                           for t, p in startup.items()},
        "wall_layers": pipe.wall_layers, "steps_per_s": cost.result()["steps_per_s"],
        "y": y.tolist(), "u": u.tolist(),
        "height": h, "G": G, "mu": mu,
    }
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        plt = _plt()
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        yy = np.linspace(0, h, 100)
        ax[0].plot(G / (2 * mu) * yy * (h - yy), yy, "k-", label="analytic")
        ax[0].plot(u, y, "o", label=f"MPS, t = {window[0]}-{window[1]} s")
        ax[0].set(xlabel="u [m/s]", ylabel="y [m]",
                  title=f"x = {x_probe} m: L2 {result['l2_error']:.2%} of u_max")
        ax[0].legend()
        for t, p in startup.items():
            line, = ax[1].plot(poiseuille_series(yy, t, G, h, mu, rho), yy, "-")
            ax[1].plot(p.velocity(), y, "o", color=line.get_color(), label=f"t = {t} s")
        ax[1].set(xlabel="u [m/s]", ylabel="y [m]", title="start-up: series (lines), MPS (dots)")
        ax[1].legend()
        _save(fig, out, f"poiseuille_{pipe.wall_layers}layer", result)
    return result


def poiseuille_startup(window=(0.4, 0.5), x_probe=None, sample_every=5, **settings) -> dict:
    """A short version of the pipe case: the start-up profile at x_probe (mid-length by
    default) against the series solution at each sample's own time, averaged over the
    window (every ``sample_every`` steps), in units of the steady u_max: the L2 error
    over the rows and the error of the two rows beside each wall."""
    module, sim = _simulation("poiseuille.py", settings)
    pipe = sim.scene.pipe_geometry
    fluid = sim.scene.fluids[0]
    h, length = float(pipe.hi[1] - pipe.lo[1]), float(pipe.hi[0] - pipe.lo[0])
    mu, rho = fluid.dynamic_viscosity, fluid.density
    G = (pipe.inlet_pressure - pipe.outlet_pressure) / length
    u_max = G * h**2 / (8 * mu)
    x_probe = 0.5 * length if x_probe is None else x_probe
    profile = _RowProfile(x_probe, sim.spacing, int(pipe.counts[1]), pipe.lo[1],
                          lambda yy: poiseuille_series(yy, sim.time, G, h, mu, rho))
    cost = StepCost(sim)
    cost.advance(sim.steps_until(window[0]))
    while sim.time < window[1] - 1e-9:
        cost.advance(min(sample_every, sim.steps_until(window[1])))
        profile.add(sim.state())
    err = profile.errors() / u_max
    return {"spacing": sim.spacing, "dt": sim.dt, "source_term": sim.numerics.source_term,
            "wall_layers": pipe.wall_layers, "window": list(window), "samples": profile.samples,
            "l2_error": float(np.sqrt(np.mean(err**2))),
            "near_wall_error": float(np.abs(err[[0, 1, -2, -1]]).max()),
            "max_error": float(np.abs(err).max()), **cost.result()}


def poiseuille_profiles(results, out) -> Path:
    """One plot of the steady profiles of several runs (e.g. both wall models) against the
    analytic profile: ``out/profile.png``."""
    plt = _plt()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    first = results[0]
    h, G, mu = first["height"], first["G"], first["mu"]
    yy = np.linspace(0, h, 100)
    ax.plot(G / (2 * mu) * yy * (h - yy), yy, "k-", label="analytic")
    for r, marker in zip(results, "os^", strict=False):
        layers = r["wall_layers"]
        ax.plot(r["u"], r["y"], marker, mfc="none",
                label=f"MPS, {layers} wall layer{'s' if layers > 1 else ''}: L2 {r['l2_error']:.1%}")
    ax.set(xlabel="u [m/s]", ylabel="y [m]", title="Plane Poiseuille flow at x = 1 m, t = 14.8-15 s")
    ax.legend(fontsize=8)
    _save(fig, out, "profile")
    return out / "profile.png"
