"""How a two-fluid stress case's gas disorders, and how the weights read it (BENCHMARKS.md,
"Where the stress bubbles' gas grows"): at the given steps of the case's long run, the
gas's Voronoi cells and MPS number density n / n0 (re_number_density, walls counted),
each over the whole gas, its interior (no liquid within re) and the rest, and its mean
nearest-neighbour distance. At the last step, the interior's n / n0 read by other
weights too (each against its own lattice value), beside the reading of a weight that
followed the cells (1 / mean cell - 1).

    python benchmarks/gas_arrangement.py [--case bubbles_merging] [--steps 200 400 1000 3000]
        [--set gas_source_weight=mps ...]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bubble_pressure_level import WEIGHTS  # noqa: E402

from taichi_mps.cli import _value  # noqa: E402
from taichi_mps.operators import lattice_offsets  # noqa: E402
from taichi_mps.particles import Kind  # noqa: E402
from taichi_mps.stress_bubbles import TWO_FLUID_CASES  # noqa: E402
from taichi_mps.validation_bubbles import cell_volumes, gas_state  # noqa: E402

MORE_WEIGHTS = {   # bell-shaped, q = r / re
    "(1 - q)^2": lambda q, re: (1.0 - q) ** 2,
    "Wendland C2, (1 - q)^4 (1 + 4q)": lambda q, re: (1.0 - q) ** 4 * (1.0 + 4.0 * q),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=sorted(TWO_FLUID_CASES), default="bubbles_merging")
    ap.add_argument("--steps", type=int, nargs="+", default=[200, 400, 1000, 3000])
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="numerics for the case, e.g. gas_source_weight=mps")
    args = ap.parse_args(argv)
    numerics = {k: _value(v) for k, _, v in (item.partition("=") for item in args.set)}
    sim = TWO_FLUID_CASES[args.case](True, **numerics).sim
    l0, re = sim.spacing, sim.lattice.re_n
    lattice_r = np.linalg.norm(lattice_offsets(sim.dim, re / l0), axis=1)   # in l0

    def arrangement():
        s = sim.state()
        x = s["position"]
        gas = np.flatnonzero(gas_state(s)[0])
        liquid = np.flatnonzero((s["kind"] == Kind.FLUID) & (s["fluid"] != 1))
        counted = x[s["kind"] != Kind.INACTIVE]
        distance = cKDTree(counted).query(x[gas], k=64, distance_upper_bound=re)[0][:, 1:]
        interior = cKDTree(x[liquid]).query(x[gas])[0] > re
        cells = cell_volumes(x, gas, l0) / l0 ** sim.dim
        nearest = cKDTree(x[gas]).query(x[gas], k=2)[0][:, 1] / l0
        return distance / l0, interior, cells, nearest

    def n_over_n0(distance, w):
        q = np.where(np.isfinite(distance), distance * l0 / re, 1.0)
        re_l0 = re / l0   # the weights take re in spacings
        return (np.where(np.isfinite(distance), w(q, re_l0), 0.0).sum(axis=1)
                / w(lattice_r / re_l0, re_l0).sum())

    mps_weight = WEIGHTS["re/r - 1 (MPS)"]
    print(f"{args.case}: l0 = {l0:g} m, re = {re / l0:g} l0")
    print("| step | cells - 1 | n/n0 - 1 | interior: cells - 1; n/n0 - 1 | rest: cells - 1; n/n0 - 1 "
          "| nearest [l0] (min) |")
    print("|---|---|---|---|---|---|")
    for target in sorted(args.steps):
        while sim.step_count < target:
            sim.step()
        distance, interior, cells, nearest = arrangement()
        n = n_over_n0(distance, mps_weight)
        print(f"| {target} | {cells.mean() - 1:+.4f} | {n.mean() - 1:+.4f} | "
              f"{cells[interior].mean() - 1:+.4f}; {n[interior].mean() - 1:+.4f} | "
              f"{cells[~interior].mean() - 1:+.4f}; {n[~interior].mean() - 1:+.4f} | "
              f"{nearest.mean():.3f} ({nearest.min():.3f}) |", flush=True)
    print(f"\nThe interior at step {sim.step_count} ({interior.sum()} particles, cells "
          f"{cells[interior].mean() - 1:+.4f}; a weight that followed them: "
          f"{1 / cells[interior].mean() - 1:+.4f}):")
    for name, w in {**WEIGHTS, **MORE_WEIGHTS}.items():
        print(f"  {name}: n / n0 - 1 = {n_over_n0(distance[interior], w).mean() - 1:+.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
