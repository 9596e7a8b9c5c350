"""Cost of --deterministic (one CPU thread) against Taichi's default thread count, on the
same dam break in one invocation, and whether the two give the same bits.

    python benchmarks/determinism.py [--resolution 37] [--steps 200]

Each mode runs in its own process (Taichi's thread count is fixed at ti.init), builds
the scene, takes WARMUP steps (kernel compilation), then times ``--steps`` steps. Prints
steps/s per mode, the ratio, and a hash of the final positions, velocities and pressures.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import sys
import time
from pathlib import Path

from fresh_process import run_worker

SCENE = Path(__file__).resolve().parent.parent / "scenes" / "dam_break.py"
WARMUP = 20


def worker(resolution: int, steps: int, deterministic: bool) -> dict:
    from taichi_mps.cli import load_scene_module, make_simulation

    sim = make_simulation(load_scene_module(SCENE), [f"resolution={resolution}"],
                          deterministic=deterministic)
    sim.advance(WARMUP)
    t0 = time.perf_counter()
    sim.advance(steps)
    wall = time.perf_counter() - t0
    state = sim.state()
    digest = hashlib.sha256()
    for key in ("position", "velocity", "pressure"):
        digest.update(state[key].tobytes())
    return {"particles": int(sim.particles.count[None]), "steps": steps, "wall_seconds": wall,
            "steps_per_second": steps / wall, "state_sha256": digest.hexdigest()[:16]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--resolution", type=int, default=37, help="dam-break column width in particles")
    parser.add_argument("--steps", type=int, default=200, help="timed steps per mode")
    parser.add_argument("--worker", choices=["default", "deterministic"], help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.resolution, args.steps, args.worker == "deterministic")))
        return 0
    results = {}
    for mode in ("default", "deterministic"):
        results[mode] = run_worker(__file__, [mode, "--resolution", str(args.resolution),
                                              "--steps", str(args.steps)])
    d, s = results["default"], results["deterministic"]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(f"dam break a/l0 = {args.resolution}, {d['particles']} particles, {args.steps} steps")
    print("| mode | threads | steps/s | wall [s] | final state sha256 |")
    print("|---|---|---|---|---|")
    for mode, r, threads in (("default", d, os.cpu_count()), ("--deterministic", s, 1)):
        print(f"| {mode} | {threads} | {r['steps_per_second']:.1f} | {r['wall_seconds']:.2f} "
              f"| {r['state_sha256']} |")
    print(f"deterministic / default wall time: {s['wall_seconds'] / d['wall_seconds']:.2f}x; "
          f"same bits: {d['state_sha256'] == s['state_sha256']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
