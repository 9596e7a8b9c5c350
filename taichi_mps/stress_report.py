"""``taichi-mps stress``: run stress cases, print a table, write results and frames.

Under ``out`` (default renders/stress/): ``results.csv`` (a row per case and criterion),
``results.json`` and ``results.md`` (a Markdown table), all rewritten after every case
so that a case that fails or is interrupted never loses the ones before it;
``<case>_steps.csv`` (per-step numbers), ``<case>_series.csv`` (the case's own samples,
e.g. the dam break's wall probe) and ``<case>.png`` (the last state, or the last good
one of a failed run; a case may keep more, e.g. ``dam_break_t0.550.png``).
"""

from __future__ import annotations

import csv
import json
import platform
import time
from pathlib import Path

import numpy as np

from .particles import Kind

CSV_COLUMNS = ["case", "version", "steps", "simulated_time", "wall_seconds", "criterion",
               "value", "bound", "passed", "note"]
STEP_COLUMNS = ["t", "step", "kinetic_energy", "max_speed", "courant", "ppe_iterations",
                "ppe_residual", "fluid_particles"]


def _verdict(case: str, c) -> str:
    """pass, FAIL, or FAIL (known): a failure stress_cases.KNOWN_FAILURES explains."""
    from .stress_cases import KNOWN_FAILURES

    return "pass" if c.passed else "FAIL (known)" if (case, c.name) in KNOWN_FAILURES else "FAIL"


def table(results) -> str:
    lines = [f"{'case':24s} {'ver':5s} {'steps':>6s} {'t [s]':>8s} {'wall [s]':>8s}  "
             f"{'criterion':22s} {'value':>10s} {'bound':>9s}  result"]
    for r in results:
        head = (f"{r.case:24s} {'long' if r.long else 'short':5s} {r.steps:6d} "
                f"{r.simulated_time:8.4g} {r.wall_seconds:8.1f}")
        for k, c in enumerate(r.criteria):
            prefix = head if k == 0 else " " * len(head)
            note = c.note if len(c.note) <= 70 else c.note[:67] + "..."
            if r.error and c.note == r.error:
                note = ""   # the error gets its own line below
            lines.append(f"{prefix}  {c.name:22s} {c.value:10.4g} {c.bound_text():>9s}  "
                         f"{_verdict(r.case, c)}  {note}")
        if r.error:
            lines.append(" " * len(head) + f"  stopped: {r.error}")
    return "\n".join(lines)


def _rows(results):
    for r in results:
        for c in r.criteria:
            yield {"case": r.case, "version": "long" if r.long else "short", "steps": r.steps,
                   "simulated_time": f"{r.simulated_time:.6g}",
                   "wall_seconds": f"{r.wall_seconds:.2f}", "criterion": c.name,
                   "value": f"{c.value:.6g}", "bound": c.bound_text(), "passed": c.passed,
                   "note": c.note}


def write_results(results, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / "results.csv.tmp"
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        writer.writerows(_rows(results))
    tmp.replace(out / "results.csv")
    doc = {"machine": f"{platform.node()} {platform.machine()} {platform.processor()}".strip(),
           "written": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "cases": [{"case": r.case, "version": "long" if r.long else "short",
                      "steps": r.steps, "simulated_time": r.simulated_time,
                      "wall_seconds": r.wall_seconds, "passed": r.passed, "error": r.error,
                      "notes": r.notes,
                      "criteria": [{"name": c.name, "value": c.value, "bound": c.bound_text(),
                                    "passed": c.passed, "note": c.note} for c in r.criteria]}
                     for r in results]}
    tmp = out / "results.json.tmp"
    tmp.write_text(json.dumps(doc, indent=1))
    tmp.replace(out / "results.json")
    (out / "results.md").write_text(markdown(results))


def markdown(results) -> str:
    """One row per case: steps, simulated and wall time, every criterion as value (bound)."""
    lines = ["| case | steps | t [s] | wall [s] | criteria: value (bound), FAIL marked |",
             "|---|---|---|---|---|"]
    for r in results:
        crit = "; ".join(f"{'' if c.passed else '**' + _verdict(r.case, c) + '** '}{c.name} "
                         f"{c.value:.3g} ({c.bound_text()})" for c in r.criteria)
        lines.append(f"| {r.case} | {r.steps} | {r.simulated_time:.4g} | {r.wall_seconds:.1f} "
                     f"| {crit} |")
    return "\n".join(lines) + "\n"


def write_case_files(result, out: Path) -> None:
    """Per-step numbers and a frame of the last (good) state."""
    record, sim = result.record, result.sim
    if record is None or sim is None:
        return
    with open(out / f"{result.case}_steps.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=STEP_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(record.steps)
    lengths = {len(v) for v in record.extra.values()}
    if len(lengths) == 1:   # the case's own series, one row per sample (the probe, ...)
        with open(out / f"{result.case}_series.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(list(record.extra))
            writer.writerows(zip(*record.extra.values(), strict=True))
    from .output import frame_values
    from .render import Renderer, save_png

    quantity = "kind" if len(sim.scene.fluids) == 2 else "speed"
    lo, hi = sim.bounds
    renderer = Renderer(lo[:2], hi[:2], quantity=quantity,
                        title=f"{result.case} ({'long' if result.long else 'short'})")
    named = [(f"{result.case}_t{s['time']:.3f}.png", s) for s in record.frames]
    for name, state in named + [(f"{result.case}.png", record.last_state)]:
        shown = np.where(state["kind"] == Kind.MIRROR, Kind.INACTIVE, state["kind"])
        image = renderer.render(state["position"], frame_values(state, quantity), shown,
                                time=state["time"], spacing=sim.spacing)
        save_png(out / name, image)


def main(cases=None, long: bool = False, out="renders/stress", numerics=None) -> int:
    from .stress import Criterion, Result, run_case
    from .stress_cases import CASES, KNOWN_FAILURES

    names = list(cases or CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        raise ValueError(f"stress case(s) {unknown} unknown; known: {sorted(CASES)}")
    out = Path(out)
    results = []
    for name in names:
        print(f"-- {name} ({'long' if long else 'short'}) ...", flush=True)
        t0 = time.perf_counter()
        try:
            result = run_case(name, long, **(numerics or {}))
        except KeyboardInterrupt:
            print("interrupted; results so far are in", out)
            break
        except Exception as e:   # a case that crashes is a result too, not the end of the table
            result = Result(name, long, 0, 0.0, time.perf_counter() - t0,
                            [Criterion("completed", 0.0, 1.0, at_least=True, note=repr(e))],
                            error=repr(e))
        results.append(result)
        write_results(results, out)
        write_case_files(result, out)
        print(table([result]), flush=True)
    print("\n" + table(results))
    known = [f"{r.case}: {c.name}: {KNOWN_FAILURES[r.case, c.name]}" for r in results
             for c in r.criteria if not c.passed and (r.case, c.name) in KNOWN_FAILURES]
    if known:
        print("\nknown failures (README, \"Known weak spots\"):\n  " + "\n  ".join(known))
    print(f"\nwrote {out / 'results.csv'}, results.json, results.md, <case>.png, <case>_steps.csv")
    return 0 if results and all(r.passed for r in results) else 1
