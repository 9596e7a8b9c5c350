"""Where the rising bubble's gas grows: its volume change split over the stages of the
step (BENCHMARKS.md, "Where the gas grows: the step's stages").

Runs the ellipsoidal case of scenes/bubble_rise.py (coarse: l0 = 4e-4 m, dt = 1e-4 s,
at the relaxation time of 46.7 ms of BENCHMARKS.md's step tables unless set) and, every
``--every`` steps, measures the gas's volume before and after each stage that moves
particles: the advection r* = r^k + dt u* (the explicit stage, which carries the step's
whole motion at u^k plus the explicit forces' share), the collisions, the pressure
correction and the shift. Each stage's change is split into the part of the gas's
motion (the liquid held at its place) and of the liquid's (the gas held), and summed
over the run (times ``--every``, an estimate of every step's sum). Two measures:

- the Voronoi cells of the gas among all particles (``validation_bubbles.cell_volumes``,
  what the validations report), in units of the initial gas volume;
- the mean number density of the gas, n / n0 at re_number_density, what the PPE holds
  (its change read as a volume change would have the opposite sign).

A stage that moves the gas's cells but not its n changes a volume the PPE cannot see.
Each row also gives the gas's mean nearest-neighbour distance (1 l0 on the starting
lattice): the weight re/r - 1 reads a disordered arrangement, pairs nearer than l0, as
denser than a lattice of the same volume.

``--stress CASE`` runs a two-fluid stress case's long version instead (its own spacing,
time step and numerics, ``--set`` numerics over them; taichi_mps/stress_bubbles.py).

    python benchmarks/gas_volume_budget.py [--spacing 4e-4] [--dt 1e-4] [--until 0.1]
        [--every 5] [--report 0.01] [--set key=value ...]
    python benchmarks/gas_volume_budget.py --stress bubbles_merging --until 0.03 --report 0.002
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from taichi_mps.cli import load_scene_module, make_simulation, parse_settings
from taichi_mps.particles import Kind
from taichi_mps.stress_bubbles import TWO_FLUID_CASES
from taichi_mps.validation_bubbles import cell_volumes, gas_state

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "bubble_rise.py"
TIME = 0.0467   # s, Eq. (3)'s relaxation time of BENCHMARKS.md's step tables


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, default=4e-4)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--until", type=float, default=0.1)
    ap.add_argument("--every", type=int, default=5, help="measure every this many steps")
    ap.add_argument("--report", type=float, default=0.01, help="a table row per this [s]")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help=f"scene or numerics settings (mixed_relaxation_time is {TIME} "
                         "unless set)")
    ap.add_argument("--stress", choices=sorted(TWO_FLUID_CASES),
                    help="a two-fluid stress case (long) instead of the rising bubble")
    args = ap.parse_args(argv)
    if args.stress:
        settings = args.set
        numerics = parse_settings(settings, {})[1]
        if "dt" in numerics:
            ap.error("--stress: each stress case sets its own dt")
        sim = TWO_FLUID_CASES[args.stress](True, **numerics).sim
    else:
        settings = ["case='ellipsoidal'", f"spacing={args.spacing!r}", f"dt={args.dt!r}",
                    f"mixed_relaxation_time={TIME!r}", *args.set]
        sim = make_simulation(load_scene_module(SCENE), settings)
    l0, n0, re = sim.spacing, sim.lattice.n0, sim.lattice.re_n
    state = sim.state()
    gas = np.flatnonzero(gas_state(state)[0])
    counted = np.flatnonzero(state["kind"] != Kind.INACTIVE)   # walls and dummies count in n
    moving = np.flatnonzero(state["kind"] == Kind.FLUID)
    liquid = np.setdiff1d(moving, gas)
    volume0 = cell_volumes(state["position"], gas, l0).sum()

    def measures(position):
        """(gas cells / initial gas volume, mean n / n0 over the gas)."""
        x = position[counted]
        distance, _ = cKDTree(x).query(position[gas], k=64, distance_upper_bound=re)
        distance = distance[:, 1:]    # not itself
        w = np.where(np.isfinite(distance), re / np.maximum(distance, 1e-30) - 1.0, 0.0)
        return cell_volumes(position, gas, l0).sum() / volume0, w.sum(axis=1).mean() / n0

    stages = {sim.explicit.name: "advection", sim.gradient.name: "pressure correction"}
    if sim.collision is not None:
        stages[sim.collision.name] = "collision"
    if sim.shifting is not None:
        stages[sim.shifting.name] = "shift"
    budget = {}   # stage -> [cells: total, gas's motion, liquid's; n: the same]
    before = {"position": None, "measures": None}   # the arrangement a stage starts from
    launch = sim._launch

    def measured_launch(name, function, *a):
        result = launch(name, function, *a)
        stage = stages.get(name)
        if stage is not None and before["position"] is not None:
            start, end = before["position"], sim.state()["position"]
            gas_moved, liquid_moved = start.copy(), start.copy()
            gas_moved[gas], liquid_moved[liquid] = end[gas], end[liquid]
            m0, m1 = before["measures"], np.array(measures(end))
            parts = [m1 - m0, np.array(measures(gas_moved)) - m0,
                     np.array(measures(liquid_moved)) - m0]
            row = budget.setdefault(stage, np.zeros(6))
            row += args.every * np.array([p[k] for k in (0, 1) for p in parts])
            before["position"], before["measures"] = end, m1
        return result

    sim._launch = measured_launch
    names = ["advection", "collision", "pressure correction", "shift"]
    print(f"l0 = {l0:g} m, dt = {sim.dt:g} s, {len(gas)} gas particles; settings {settings}")
    header = ("| t [s] | cells - 1 | n/n0 - 1 | nearest [l0] | " +
              " | ".join(f"{s}: total (gas's motion, liquid's)" for s in names) + " |")
    tables = {0: [header], 1: [header]}
    next_report = args.report
    while not sim.reached(args.until):
        before["position"] = None
        if sim.step_count % args.every == 0:
            before["position"] = sim.state()["position"]
            before["measures"] = np.array(measures(before["position"]))
        sim.step()
        if sim.time >= next_report - 1e-12 or sim.reached(args.until):
            next_report += args.report
            position = sim.state()["position"]
            cells, density = measures(position)
            nearest = cKDTree(position[gas]).query(position[gas], k=2)[0][:, 1].mean() / l0
            for k in (0, 1):
                parts = [budget.get(s, np.zeros(6))[3 * k:3 * k + 3] for s in names]
                tables[k].append(f"| {sim.time:.3f} | {cells - 1:+.4f} | {density - 1:+.4f} | "
                                 f"{nearest:.3f} | " +
                                 " | ".join(f"{p[0]:+.4f} ({p[1]:+.4f}, {p[2]:+.4f})"
                                            for p in parts) + " |")
            print(tables[0][-1], flush=True)
    for k, what in ((0, "the gas's cells, in units of its initial volume"),
                    (1, "the gas's mean n / n0")):
        print(f"\nChanges of {what}, summed over the run's stages (x every = {args.every}):")
        print(tables[k][0])
        print("|" + "---|" * (4 + len(names)))
        print("\n".join(tables[k][1:]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
