"""Computation time of the 4-layer and the single-layer wall on the paper's pipe case
(its Fig. 4), measured in one run: each model is built, warmed up, then the two are timed
in alternation (A B A B) so that machine noise hits both alike.

    python benchmarks/wall_models.py [--steps 2000] [--rounds 2]
"""

import argparse
import time

import numpy as np

from taichi_mps.cli import load_scene_module, make_simulation
from taichi_mps.particles import Kind
from taichi_mps.validation import SCENES


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    module = load_scene_module(SCENES / "poiseuille.py")
    sims = {w: make_simulation(module, [f"wall_layers={w}"]) for w in (4, 1)}
    wall = {w: 0.0 for w in sims}
    for sim in sims.values():
        sim.advance(50)   # compile and warm up
    for _ in range(args.rounds):
        for w, sim in sims.items():
            t0 = time.perf_counter()
            sim.advance(args.steps)
            wall[w] += time.perf_counter() - t0
    steps = args.steps * args.rounds
    print("| wall model | particles | steps/s | ms/step | time vs 4 layers |")
    print("|---|---|---|---|---|")
    for w, sim in sims.items():
        kinds = sim.state()["kind"]
        n = int(np.isin(kinds, (Kind.FLUID, Kind.WALL, Kind.DUMMY)).sum())
        print(f"| {w} layer{'s' if w > 1 else ''} | {n} | {steps / wall[w]:.1f} | "
              f"{1e3 * wall[w] / steps:.2f} | {wall[w] / wall[4]:.3f} |")


if __name__ == "__main__":
    main()
