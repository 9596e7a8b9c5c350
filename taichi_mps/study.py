"""What accuracy costs in time (issue 5): ``taichi-mps study CASE``.

Each case sweeps the numerical knobs one at a time around a baseline (not a full
factorial: how two knobs interact is not measured) and records, per setting, the case's
own error against its reference (the validation functions of validation.py and
validation_bubbles.py), the wall seconds of its steps (the first, compiling step left
out) and the PPE iterations. Output per case in ``out`` (docs/ by default):
``study_<case>.csv`` (every run), ``study_<case>.md`` (the table, the Pareto front and
the fast / balanced / accurate points taken from it) and ``study_<case>.png`` (error
against wall time, log-log, the front marked). ``taichi-mps study scaling`` measures the
cost per step and the PPE iterations against the particle count instead.

Timings come from a shared 2-core machine: compare the rows of one study run (the
baseline runs first and again last, so the two give the run's own timing noise), not
rows of different runs.

Precision is not a knob: every particle field and the PPE are f64 (runtime.REAL) by
design, because f32 stalls CG near a relative residual of 1e-5 (DESIGN.md), above the
tolerances the sweep asks for; there is no f32 switch to sweep.
"""

from __future__ import annotations

import csv
import json
import math
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .simulation import SimulationError

G = 9.81
PRECISION_NOTE = ("Precision is not swept: every particle field and the PPE are f64 by design "
                  "(runtime.REAL); f32 stalls CG near a relative residual of 1e-5 (DESIGN.md), "
                  "above most tolerances swept here, and there is no f32 switch.")
KNOB_ORDER = ("baseline", "resolution", "solver", "tolerance", "source_term", "gradient",
              "wall_layers", "time_step", "curvature_smoothing", "collision_distance", "reference")


def pareto_front(costs, errors) -> list[int]:
    """Indices of the points no other point beats in both cost and error (lower is
    better in both), sorted by cost. NaN points are never on the front."""
    costs, errors = np.asarray(costs, float), np.asarray(errors, float)
    ok = np.flatnonzero(np.isfinite(costs) & np.isfinite(errors))
    front, best = [], math.inf
    for i in sorted(ok, key=lambda i: (costs[i], errors[i])):
        if errors[i] < best:
            front.append(int(i))
            best = errors[i]
    return front


def choose_points(front: list[int], costs, errors) -> dict:
    """fast: the cheapest front point; accurate: the most accurate one; balanced: the
    front point whose error is nearest (in decades) to the geometric mean of those two."""
    if not front:
        return {}
    errors = np.asarray(errors, float)
    fast, accurate = front[0], front[-1]
    middle = 0.5 * (np.log(errors[fast]) + np.log(errors[accurate]))
    balanced = min(front, key=lambda i: (abs(np.log(errors[i]) - middle), costs[i]))
    return {"fast": fast, "balanced": balanced, "accurate": accurate}


@dataclass
class Variant:
    knob: str
    label: str
    changes: dict


@dataclass
class Case:
    """A study case: ``measure(settings)`` returns {"error": ..., metric: ..., wall_seconds,
    steps_per_s, ppe_iterations, particles}; ``knobs`` lists the variants, each a change
    of the baseline settings."""

    name: str
    error_name: str
    baseline: dict
    variants: list
    measure: object
    metrics: tuple = ()
    notes: list = field(default_factory=list)
    reference: object = None   # run once before the sweep; its result goes to measure


# -- the cases ------------------------------------------------------------------------------
def _solver_variants() -> list:
    """Jacobi (its first solve from rest needs ~6000 iterations: cap raised) and the
    direct reference; one fluid only."""
    return [Variant("solver", "jacobi", {"solver": "jacobi", "max_iterations": 100_000}),
            Variant("solver", "direct", {"solver": "direct"})]


def _tolerance_variants() -> list:
    return [Variant("tolerance", f"{t:g}", {"tolerance": t}) for t in (1e-3, 1e-6, 1e-8, 1e-10)]


#: the corrective matrix on the pressure gradient, with its free surface; one fluid only
CORRECTED_GRADIENT = Variant("gradient", "corrected", {"gradient_correction": True})
PLAIN_GRADIENT = Variant("gradient", "plain", {"gradient_correction": False})
#: collisions at 0.5 l0, the default until the twenty-seventh session (effects/collision.py)
CLOSER_COLLISIONS = Variant("collision_distance", "0.5 l0", {"collision_distance": 0.5})


def _two_fluid_variants(limit: float) -> list:
    """The knobs the two two-fluid cases share: Eq. (4), the single-layer wall and dt at
    0.9 and 0.25 of the case's limit."""
    return [Variant("source_term", "standard", {"source_term": "standard"}),
            Variant("wall_layers", "1 layer", {"wall_layers": 1}),
            *(Variant("time_step", f"dt = {f:g} x limit", {"dt": f * limit}) for f in (0.9, 0.25))]


def _hydrostatic_case() -> Case:
    from . import validation

    height, spacing = 0.3, 0.01
    limit = 0.4 * spacing / math.sqrt(2 * G * height)   # courant_limit at the free-fall speed

    def measure(settings, reference=None):
        r = validation.hydrostatic(height=height, **settings)
        return {"error": r["l2_error"], "oscillation": r["oscillation"],
                "max_speed": r["max_speed"], **_cost(r)}

    base = {"spacing": spacing, "until": 0.6, "settle": 0.3, "samples": 30, "dt": 5e-4}
    variants = [
        *(Variant("resolution", f"l0 = {s:.3g} m", {"spacing": s}) for s in (0.02, 0.2 / 30, 0.005)),
        *_solver_variants(),
        *_tolerance_variants(),
        Variant("source_term", "standard", {"source_term": "standard"}),
        PLAIN_GRADIENT,
        Variant("wall_layers", "1 layer", {"wall_layers": 1}),
        *(Variant("time_step", f"dt = {f:g} x limit", {"dt": f * limit}) for f in (1.0, 0.6, 0.15)),
        CLOSER_COLLISIONS,
    ]
    return Case(
        "hydrostatic", "L2 error of the time-mean probe pressure vs rho g (H - y)", base, variants,
        measure, metrics=("oscillation", "max_speed"),
        notes=[f"Water column H = {height} m, tank 0.2 m wide, mixed source and the corrected "
               "pressure gradient (the scene's; 'gradient plain' is the row without it), "
               f"run to t = {base['until']} s, numbers over t = {base['settle']}-{base['until']} s "
               f"({base['samples']} samples; the validation runs 0.5-1 s, shortened here). "
               "oscillation: std in time of the lowest probe / rho g H.",
               "The scheme's spurious particle noise moves this error (BENCHMARKS.md, "
               "Hydrostatic column): with the plain gradient any change that perturbs the "
               "noise, even a tighter tolerance, moved it by a few points; with the corrected "
               "one by a fraction of a point, so the front still ranks noise as well as accuracy.",
               f"Time-step limit: courant_limit 0.4 at the free-fall speed sqrt(2 g H) at "
               f"l0 = {spacing} m: {limit:.3g} s; the baseline dt = 5e-4 s is "
               f"{5e-4 / limit:.2f} of it. The resolution runs keep dt = 5e-4 s.",
               "Jacobi runs with max_iterations 100000: from rest its first solve needs ~6000 "
               "iterations, more than the default cap of 3000."])


def _dam_break_case() -> Case:
    from . import validation

    until, finest = 0.25, 60

    def front(settings):
        r = validation.dam_break_front(until=until, samples=50, **settings)
        return r

    def reference():
        return front({"resolution": finest})

    def measure(settings, reference=None):
        r = front(settings)
        z_ref = np.interp(r["T"], reference["T"], reference["Z"])
        dz = np.abs(r["Z"] - z_ref)
        return {"error": float(np.sqrt(np.nanmean(dz**2))), "max_dZ": float(np.nanmax(dz)),
                "Z_end": float(r["Z"][-1]), **_cost(r)}

    base = {"resolution": 20}
    variants = [
        *(Variant("resolution", f"a/l0 = {n}", {"resolution": n}) for n in (10, 15, 30, 40)),
        *_solver_variants(),
        *_tolerance_variants(),
        Variant("source_term", "mixed", {"source_term": "mixed"}),
        CORRECTED_GRADIENT,
        Variant("wall_layers", "1 layer", {"wall_layers": 1}),
        *(Variant("time_step", f"dt = {c / 0.4:g} x limit", {"courant": c}) for c in (0.4, 0.1)),
        *(Variant("time_step", f"adaptive, Courant {c:g}", {"courant": 0.4, "adaptive_courant": c})
          for c in (0.2, 0.3)),
        CLOSER_COLLISIONS,
    ]
    return Case(
        "dam_break", f"rms |Z - Z_ref| over T = 0-{until * math.sqrt(2 * G / 0.146):.2f} "
                     f"(units of a) vs the project's own a/l0 = {finest} run",
        base, variants, measure, metrics=("max_dZ", "Z_end"), reference=reference,
        notes=[f"Dam break a = 0.146 m, surge front Z = x/a to t = {until} s (T = "
               f"{until * math.sqrt(2 * G / 0.146):.2f}, before the far wall at T ~ 3), 50 samples.",
               f"Reference: the project's own finest run, a/l0 = {finest} with the baseline "
               "numerics: the measured front (validation.MEASURED_FRONT, 9 points, from a "
               "column released by a gate the runs do not model; every run leads it) would "
               "rank the knobs by that lead. Its own resolution error is not "
               "known, so the errors of the finer runs are understated; the front is read to "
               "a spacing, so errors below ~l0/a = 0.05 at a/l0 = 20 are at the reading's grain.",
               "Time step: the scene sets dt from a Courant number at the Ritter front speed "
               "2 sqrt(2 g a); the limit is the run's courant_limit 0.4 there (the baseline "
               "0.2 is 0.5 of it). The resolution runs keep Courant 0.2.",
               "Jacobi runs with max_iterations 100000 (the default cap 3000 is too few)."])


def _poiseuille_case() -> Case:
    from . import validation

    spacing, nu = 0.02, 1e-2
    limit = 0.2 * spacing**2 / nu   # viscous_limit 0.2 l0^2 / nu
    pipe = {"length": 0.6, "inlet_pressure": 300.0}   # the paper's pressure gradient, 0.6 m

    def measure(settings, reference=None):
        r = validation.poiseuille_startup(window=(0.9, 1.0), **pipe, **settings)
        return {"error": r["l2_error"], "near_wall_error": r["near_wall_error"],
                "max_error": r["max_error"], **_cost(r)}

    base = {"spacing": spacing, "dt": 2e-4}
    variants = [
        *(Variant("resolution", f"l0 = {s:.4g} m", {"spacing": s}) for s in (0.04, 0.2 / 15, 0.01)),
        *_solver_variants(),
        *_tolerance_variants(),
        Variant("source_term", "mixed", {"source_term": "mixed"}),
        Variant("source_term", "standard", {"source_term": "standard"}),
        PLAIN_GRADIENT,
        Variant("wall_layers", "1 layer", {"wall_layers": 1}),
        *(Variant("time_step", f"dt = {f:g} x limit", {"dt": f * limit}) for f in (0.25, 0.1, 0.01)),
        CLOSER_COLLISIONS,
    ]
    return Case(
        "poiseuille", "L2 error of the start-up profile vs the series solution (units of u_max)",
        base, variants, measure, metrics=("near_wall_error", "max_error"),
        notes=["A shortened pipe case: L = 0.6 m (inlet 300 Pa: the paper's pressure gradient, "
               "u_max = 0.25 m/s), h = 0.2 m, nu = 1e-2 m^2/s, from rest, the divergence source and "
               "the corrected pressure gradient (the scene's; 'gradient plain' is the row without "
               "it); the profile at mid-length "
               "every 5 steps of t = 0.9-1.0 s against the start-up series solution at each "
               "sample's time (the full 15 s case takes ~8 min a run). near_wall_error: the "
               "largest error of the two rows beside each wall.",
               f"Time-step limit: the viscous limit 0.2 l0^2 / nu = {limit:.3g} s at l0 = {spacing} m "
               f"(the Courant limit is 4x larger); the baseline dt = 2e-4 s is "
               f"{2e-4 / limit:.3g} of it. The resolution runs keep dt = 2e-4 s.",
               "Jacobi runs with max_iterations 100000."])


def _laplace_case() -> Case:
    from . import validation_bubbles

    cells, radius, window = 15, 1.5e-3, 0.006
    spacing = radius / cells
    limit = 0.2 * spacing**2 / 1e-4   # viscous limit of the liquid (tighter than the capillary)

    def measure(settings, reference=None):
        settings = dict(settings)
        dt = settings.pop("dt")
        steps = int(round(window / dt))
        r = validation_bubbles.laplace(radius=radius, dt=dt, steps=steps, **settings)
        return {"error": abs(r["error"]), "signed_error": r["error"], "jump_std": r["jump_std"],
                "max_speed": r["max_speed"], **_cost(r)}

    base = {"cells": cells, "dt": 1e-5}
    variants = [
        *(Variant("resolution", f"R = {n} l0", {"cells": n}) for n in (12, 20)),
        *_tolerance_variants(),
        *_two_fluid_variants(limit),
        CLOSER_COLLISIONS,
    ]
    return Case(
        "laplace", "|jump / (sigma/R) - 1| of the resting bubble", base, variants, measure,
        metrics=("signed_error", "jump_std", "max_speed"),
        notes=[f"Resting 2D bubble R = {radius * 1e3} mm, sigma = 0.01 N/m, rho 71.25 / 1.25, no "
               f"gravity, mixed source; t = 0-{window} s, the jump averaged over its second half "
               "(the validation runs 0.01 s, shortened here), at the centre of a square of "
               "liquid R from every side. The rise velocity: `taichi-mps study bubble_rise`.",
               "Solver: two fluids need CG (the gas's pressure level is an extra CG unknown), so "
               "Jacobi and the direct solve are not swept here. R = 10 l0, the coarsest "
               "validated (BENCHMARKS.md), is not swept.",
               f"Time-step limit: the liquid's viscous limit 0.2 l0^2 / nu = {limit:.3g} s at "
               f"R = {cells} l0 (the capillary limit is 2.4e-5 s); baseline dt = 1e-5 s is "
               f"{1e-5 / limit:.2f} of it; the window is kept, so a smaller dt takes more steps. "
               "The resolution runs keep dt = 1e-5 s."])


def _bubble_rise_case() -> Case:
    from . import validation_bubbles
    from .cli import load_scene_module
    from .validation import SCENES

    case, until = "ellipsoidal", 0.1
    finest = {"spacing": 2.5e-4, "dt": 5e-5}
    spacing = 4e-4
    scene = load_scene_module(SCENES / "bubble_rise.py")
    rho_l, sigma = scene.CASES[case]["liquid_density"], scene.CASES[case]["surface_tension"]
    limit = math.sqrt((rho_l + scene.GAS_DENSITY) * spacing**3 / (4 * math.pi * sigma))

    def rise(settings):
        return validation_bubbles.bubble_rise(case=case, until=until, **settings)

    def reference():
        return rise(finest)

    def measure(settings, reference=None):
        r = rise(settings)
        if r["stopped_by"] != "time":   # bubble_rise keeps a run that stopped: no error then
            return {"status": f"stopped: {r['stopped_by']}", "error": math.nan, **_cost(r)}
        v_ref = reference["terminal_velocity"]
        return {"error": abs(r["terminal_velocity"] / v_ref - 1.0),
                "terminal_velocity": r["terminal_velocity"], "window_drift": r["window_drift"],
                "vs_tomiyama": r["error"], "aspect_ratio": r["aspect_ratio"],
                "volume_change": max(abs(r["volume_min"] - 1.0), abs(r["volume_max"] - 1.0)),
                "pieces": r["pieces"], **_cost(r)}

    base = {"spacing": spacing, "dt": 1e-4}
    variants = [
        *(Variant("resolution", f"l0 = {s:.3g} m", {"spacing": s}) for s in (5e-4, 3e-4)),
        *(Variant("tolerance", f"{t:g}", {"tolerance": t}) for t in (1e-3, 1e-6)),
        *_two_fluid_variants(limit),
        *(Variant("curvature_smoothing", f"{n} passes", {"curvature_smoothing": n}) for n in (4, 16)),
        CLOSER_COLLISIONS,
    ]
    return Case(
        "bubble_rise", f"|V / V_ref - 1|, V the terminal rise velocity (mean over the last third "
                       f"of t = 0-{until} s) against the project's own finest run",
        base, variants, measure, reference=reference,
        metrics=("terminal_velocity", "window_drift", "vs_tomiyama", "aspect_ratio",
                 "volume_change", "pieces"),
        notes=[f"The paper's ellipsoidal case (scenes/bubble_rise.py: d = 6.8 mm, Eo = 3, "
               f"M = 3.1e-9, rho 71.25 / 1.25, nu_l = 5.75e-6), 2D, from rest to t = {until} s; "
               "the terminal velocity is the mean over the last third, window_drift the change "
               "between its halves (terminal when < 3%).",
               f"Reference: the project's own finest affordable run, l0 = {finest['spacing']} m, "
               f"dt = {finest['dt']} s (the paper's l0 = 2e-4 m costs ~40 min per 0.1 s here); its "
               "own resolution error is not known. vs_tomiyama: the signed error against "
               "Tomiyama et al.'s (1998) 3D correlation, 0.277 m/s; most of it is 2D against 3D "
               "(BENCHMARKS.md), not numerics, so it is a column, not the error.",
               f"Time-step limit: the capillary limit sqrt((rho_l + rho_g) l0^3 / (4 pi sigma)) = "
               f"{limit:.3g} s at l0 = {spacing} m; the baseline dt = 1e-4 s is {1e-4 / limit:.2f} "
               "of it. The resolution runs keep dt = 1e-4 s; at the reference's l0 = 2.5e-4 m it is "
               "over the capillary limit (9.2e-5 s), hence dt = 5e-5 s there.",
               "Solver: two fluids need CG, so Jacobi and the direct solve are not swept. A run "
               "that stops before t_end (Courant limit, a blow-up) has no error and is listed."])


CASES = {"hydrostatic": _hydrostatic_case, "poiseuille": _poiseuille_case,
         "dam_break": _dam_break_case, "laplace": _laplace_case, "bubble_rise": _bubble_rise_case}


def _cost(r: dict) -> dict:
    return {k: r[k] for k in ("wall_seconds", "steps_per_s", "ppe_iterations", "particles")}


# -- running a study ------------------------------------------------------------------------
def _machine() -> str:
    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}")


def _run_one(case: Case, variant: Variant, reference) -> dict:
    settings = {**case.baseline, **variant.changes}
    t0 = time.perf_counter()
    row = {"knob": variant.knob, "setting": variant.label, "settings": json.dumps(variant.changes),
           "status": "ok"}
    try:
        row.update(case.measure(settings, reference))
    except SimulationError as e:
        row.update({"status": f"stopped: {e}", "error": math.nan, "wall_seconds": math.nan})
    except Exception as e:   # a setting the case cannot take: listed, the other runs kept
        row.update({"status": f"failed: {type(e).__name__}: {e}", "error": math.nan,
                    "wall_seconds": math.nan})
    row["total_seconds"] = time.perf_counter() - t0
    print(f"  {variant.knob:12s} {variant.label:24s} error {row['error']:.4g}  "
          f"wall {row['wall_seconds']:.2f} s  {row['status'][:90]}", flush=True)
    return row


def select_variants(case: Case, knobs=None) -> list:
    known = sorted({v.knob for v in case.variants})
    if knobs:
        unknown = sorted(set(knobs) - set(known))
        if unknown:
            raise ValueError(f"knobs for {case.name} must be among {known}, got {unknown}")
    return [v for v in case.variants if not knobs or v.knob in knobs]


def run_study(case: Case, out="docs", knobs=None, command: str = "") -> dict:
    """Run the baseline, each variant and the baseline again; write the CSV, table and plot."""
    variants = select_variants(case, knobs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started, load0 = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), os.getloadavg()[0]
    t0 = time.perf_counter()
    rows, reference = [], None
    print(f"taichi-mps study {case.name}: {len(variants) + 2} runs, {_machine()}", flush=True)
    if case.reference is not None:
        r0 = time.perf_counter()
        reference = case.reference()
        rows.append({"knob": "reference", "setting": "finest run", "settings": "{}",
                     "status": "reference", "error": math.nan, **_cost(reference),
                     **{k: reference[k] for k in case.metrics if k in reference},
                     "total_seconds": time.perf_counter() - r0})
    runs = [Variant("baseline", "baseline", {}), *variants, Variant("baseline", "baseline (repeat)", {})]
    rows += [_run_one(case, v, reference) for v in runs]
    minutes = (time.perf_counter() - t0) / 60
    errors = [r["error"] if r["status"] == "ok" else math.nan for r in rows]
    costs = [r["wall_seconds"] for r in rows]
    front = pareto_front(costs, errors)
    picks = choose_points(front, costs, errors)
    for k, r in enumerate(rows):
        r["front"] = k in front
        r["pick"] = ",".join(name for name, i in picks.items() if i == k)
    meta = {"case": case.name, "command": command or f"taichi-mps study {case.name}",
            "machine": _machine(), "started": started, "minutes": minutes,
            "load": (load0, os.getloadavg()[0])}
    paths = {"csv": out / f"study_{case.name}.csv", "md": out / f"study_{case.name}.md",
             "png": out / f"study_{case.name}.png"}
    _write_csv(paths["csv"], case, rows)
    _write_table(paths["md"], case, rows, picks, meta)
    _plot(paths["png"], case, rows, front, picks)
    print(f"wrote {', '.join(str(p) for p in paths.values())} ({minutes:.1f} min)")
    return {"rows": rows, "front": front, "picks": picks, "paths": paths, **meta}


def replot(case: Case, out="docs") -> Path:
    """Redraw ``study_<case>.png`` from the CSV of an earlier run, without running it again."""
    path = Path(out) / f"study_{case.name}.csv"
    if not path.is_file():
        raise ValueError(f"replot needs {path} from an earlier `taichi-mps study {case.name}`")
    rows = list(csv.DictReader(open(path, newline="")))
    for r in rows:
        for key in ("error", "wall_seconds"):
            r[key] = float(r[key]) if r[key] else math.nan
    front = sorted((k for k, r in enumerate(rows) if r["front"] == "True"),
                   key=lambda k: rows[k]["wall_seconds"])
    picks = {name: k for k, r in enumerate(rows) for name in r["pick"].split(",") if name}
    png = Path(out) / f"study_{case.name}.png"
    _plot(png, case, rows, front, picks)
    return png


def _columns(case: Case) -> list:
    return ["knob", "setting", "error", *case.metrics, "wall_seconds", "steps_per_s",
            "ppe_iterations", "particles", "front", "pick", "status", "total_seconds", "settings"]


def _write_csv(path: Path, case: Case, rows: list) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=_columns(case), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "**front**" if v else ""
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else f"{v:.3g}"
    return str(v) if v is not None else "-"


def _write_table(path: Path, case: Case, rows: list, picks: dict, meta: dict) -> None:
    head = ["knob", "setting", "error", *case.metrics, "wall s", "steps/s", "PPE it/step",
            "particles", "Pareto", "status"]
    keys = ["knob", "setting", "error", *case.metrics, "wall_seconds", "steps_per_s",
            "ppe_iterations", "particles", "front", "status"]
    lines = [f"# Accuracy against time: {case.name}", "",
             f"Command: `{meta['command']}` ({meta['started']}, {meta['minutes']:.1f} min, "
             f"{meta['machine']}, load average {meta['load'][0]:.1f} at the start, "
             f"{meta['load'][1]:.1f} at the end).", "",
             f"Error: {case.error_name}. Wall s: the steps' wall seconds, the first (compiling) "
             "step left out. One knob at a time around the baseline, not a full factorial. "
             "Timings are from a shared machine: compare rows of this table only; the two "
             "baseline rows show its timing noise.", "",
             f"Baseline: `{json.dumps(case.baseline)}`.", "",
             *(f"- {n}" for n in case.notes), f"- {PRECISION_NOTE}", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        status = r["status"] if r["status"] in ("ok", "reference") else r["status"][:120]
        lines.append("| " + " | ".join(_fmt(r.get(k)) if k != "status" else status
                                       for k in keys) + " |")
    lines += ["", "Points taken from the front (fast: the cheapest; accurate: the most accurate; "
              "balanced: the one whose error is nearest, in decades, to the geometric mean of "
              "those two):", "",
              "| pick | knob | setting | error | wall s |", "|---|---|---|---|---|"]
    for name, i in picks.items():
        r = rows[i]
        lines.append(f"| {name} | {r['knob']} | {r['setting']} | {_fmt(r['error'])} | "
                     f"{_fmt(r['wall_seconds'])} |")
    path.write_text("\n".join(lines) + "\n")


def _plot(path: Path, case: Case, rows: list, front: list, picks: dict) -> None:
    from .validation import _plt

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    knobs = [k for k in KNOB_ORDER if any(r["knob"] == k for r in rows)]
    markers = dict(zip(KNOB_ORDER, "o^sDv<P*hpX", strict=True))   # the same in every case
    for knob in knobs:
        pts = [r for r in rows if r["knob"] == knob and r["status"] == "ok"
               and r["error"] > 0 and math.isfinite(r["error"])]
        if pts:
            ax.plot([r["wall_seconds"] for r in pts], [r["error"] for r in pts], markers[knob],
                    ls="none", mfc="none", ms=7, label=knob)
            for r in pts:
                if knob != "baseline":
                    ax.annotate(r["setting"].replace(" x limit", ""), (r["wall_seconds"], r["error"]),
                                fontsize=6, xytext=(3, 2), textcoords="offset points")
    fr = [rows[i] for i in front if rows[i]["error"] > 0]
    ax.plot([r["wall_seconds"] for r in fr], [r["error"] for r in fr], "k-", lw=1, label="Pareto front")
    for i in sorted(set(picks.values())):
        if rows[i]["error"] > 0:
            name = " / ".join(n for n, k in picks.items() if k == i)
            ax.annotate(name, (rows[i]["wall_seconds"], rows[i]["error"]), fontsize=8, color="C3",
                        xytext=(-10, -12), textcoords="offset points")
    ax.set(xscale="log", yscale="log", xlabel="wall time of the run's steps [s]", ylabel="error",
           title=f"{case.name}: error vs wall time (one knob at a time)")
    from matplotlib.ticker import NullFormatter

    for axis, lo, hi in ((ax.xaxis, *ax.get_xlim()), (ax.yaxis, *ax.get_ylim())):
        if hi / lo >= 10:   # over a decade or more the minor-tick labels overlap
            axis.set_minor_formatter(NullFormatter())
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
