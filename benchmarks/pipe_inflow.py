"""Where a pipe's fluid gains or loses density: the stress case dt_near_viscous (the 0.6 m
test pipe, l0 = 0.02 m, at 0.95x the viscous step) run to --until, with

- the mean and largest fluid particle count over each --window seconds and the mean
  n / n0 of the fluid more than 4 l0 inside both planes,
- from t = --settle on, the mean spacing of neighbours along each particle row and the
  mean n / n0, per l0-wide cell along the pipe (the inlet's cell first),
- the new particles' distance behind their parents along x, and how far the steepest
  descent moved them (x, |y|).

    python benchmarks/pipe_inflow.py [--until 16] [--set KEY=VALUE ...]

BENCHMARKS.md, "The mirrors in the prediction", quotes it.
"""

import argparse
import sys

import numpy as np

from taichi_mps.cli import parse_settings
from taichi_mps.runtime import init


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--until", type=float, default=16.0)
    ap.add_argument("--window", type=float, default=2.0)
    ap.add_argument("--settle", type=float, default=2.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args(argv)
    init()
    from taichi_mps import stress_cases
    from taichi_mps.particles import Kind

    _, numerics = parse_settings(args.set, {})
    if "dt" in numerics:
        raise SystemExit("pipe_inflow: the case sets its own dt (0.95x the viscous limit)")
    sim = stress_cases.dt_near_viscous(True, **numerics).sim
    l0, n0, b = sim.spacing, sim.lattice.n0, sim.boundaries
    rows, cells = int(b.rows), int(round((b.outlet_x - b.inlet_x) / l0))
    gap_sum, gap_count = np.zeros(cells), np.zeros(cells)
    n_sum, n_count = np.zeros(cells), np.zeros(cells)
    behind, moved, counts, inner = [], [], [], []
    print(f"dt = {sim.dt:g} s, {rows} rows, {cells} cells of l0 = {l0} m")
    next_report = args.window
    while sim.time < args.until - 1e-9:
        sim.advance(1)
        created = int(b.counts[0])
        state = sim.state()
        fluid = state["kind"] == Kind.FLUID
        x = state["position"][fluid]
        n = state["number_density"][fluid] / n0
        counts.append(int(fluid.sum()))
        inside = (x[:, 0] > b.inlet_x + 4 * l0) & (x[:, 0] < b.outlet_x - 4 * l0)
        inner.append(n[inside].mean())
        if created and sim.time >= args.settle:
            pos = state["position"]
            for q in range(created):
                i, parent = int(b.created[q]), int(b.parent[q])
                behind.append((pos[parent][0] - pos[i][0]) / l0)
                moved.append((pos[i] - b.spawn[q].to_numpy()) / l0)
        if sim.time >= args.settle:
            cell = np.clip(((x[:, 0] - b.inlet_x) / l0).astype(int), 0, cells - 1)
            n_sum += np.bincount(cell, n, cells)
            n_count += np.bincount(cell, minlength=cells)
            row = np.clip(((x[:, 1] - b.y0) / l0).astype(int), 0, rows - 1)
            for r in range(rows):
                along = np.sort(x[row == r, 0])
                mid = np.clip(((0.5 * (along[1:] + along[:-1]) - b.inlet_x) / l0).astype(int), 0, cells - 1)
                gap_sum += np.bincount(mid, np.diff(along) / l0, cells)
                gap_count += np.bincount(mid, minlength=cells)
        if sim.time >= next_report - 1e-9:
            k = int(round(args.window / sim.dt))
            print(f"t = {sim.time:6.2f} s: count mean {np.mean(counts[-k:]):.1f}, max {max(counts[-k:])}"
                  f" (start 300); n / n0 inside {np.mean(inner[-k:]):.4f}")
            next_report += args.window
    np.set_printoptions(precision=3, linewidth=110)
    print(f"from t = {args.settle} s, per cell from the inlet:")
    print("  spacing along the rows / l0:", gap_sum / np.maximum(gap_count, 1))
    print("  n / n0:", n_sum / np.maximum(n_count, 1))
    behind, moved = np.array(behind), np.array(moved)
    if len(behind):
        print(f"{len(behind)} new particles: {behind.mean():.4f} l0 behind their parents"
              f" (std {behind.std():.4f}); the descent moved them {moved[:, 0].mean():+.4f} l0"
              f" along x, {np.abs(moved[:, 1]).mean():.4f} l0 across (mean |dy|)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
