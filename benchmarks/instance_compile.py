"""What a new Simulation costs before it steps: Taichi compiles a data-oriented object's
kernels for that object (its fields are baked into them), so every Simulation of a
process compiles its kernels again, even of a scene built before. This is what most of
the test suite's time goes to.

    python benchmarks/instance_compile.py [--instances 3] [--steps 50] [--taichi KEY=VALUE]

Runs twice, each time in a new process: with an empty offline cache (a fresh clone, CI),
then with the cache the first process left. Each builds the coarse buoyant bubble of
tests/test_two_phase.py ``--instances`` times and prints, per instance, the build, the
first step (compilation) and ``--steps`` further steps. ``--taichi`` (repeatable) adds a
``ti.init`` setting, e.g. ``advanced_optimization=False`` or ``num_compile_threads=1``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from fresh_process import run_worker

TESTS = Path(__file__).resolve().parent.parent / "tests"


def worker(instances: int, steps: int, options: dict) -> list[dict]:
    sys.path.insert(0, str(TESTS))
    from test_two_phase import bubble_scene

    import taichi_mps as mps
    from taichi_mps import runtime

    runtime.init(arch="cpu", options=options)
    rows = []
    for k in range(instances):
        t0 = time.perf_counter()
        sim = mps.Simulation(bubble_scene(gravity=9.81), dt=1e-5, source_term="mixed")
        t1 = time.perf_counter()
        sim.advance(1)
        t2 = time.perf_counter()
        sim.advance(steps)
        t3 = time.perf_counter()
        rows.append({"instance": k, "build": t1 - t0, "first_step": t2 - t1, "steps": t3 - t2,
                     "particles": int(sim.particles.count[None])})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=3)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--taichi", action="append", default=[], metavar="KEY=VALUE",
                    help="a ti.init setting (Python literal value; repeatable)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.instances < 1 or args.steps < 1:
        ap.error("--instances and --steps must be >= 1")
    options = {}
    for item in args.taichi:
        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--taichi takes KEY=VALUE, got {item!r}")
        options[key] = ast.literal_eval(value)
    if args.worker:
        print(json.dumps(worker(args.instances, args.steps, options)))
        return 0
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, TAICHI_MPS_CACHE=cache)
        print(f"| cache | instance | build [s] | first step [s] | {args.steps} steps [s] |")
        print("|---|---|---|---|---|")
        for label in ("empty", "from the first run"):
            rows = run_worker(__file__, ["--instances", str(args.instances), "--steps",
                                         str(args.steps), *(f"--taichi={t}" for t in args.taichi)],
                              env=env)
            for r in rows:
                print(f"| {label} | {r['instance']} | {r['build']:.2f} | {r['first_step']:.2f} "
                      f"| {r['steps']:.2f} |")
    print(f"(the scene: {rows[0]['particles']} particles; ti.init settings added: "
          f"{options or 'none'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
