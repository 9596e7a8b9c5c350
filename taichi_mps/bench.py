"""Throughput benchmark: the dam break at three resolutions (``taichi-mps bench``).

Each size is built, warmed up (kernel compilation and the first steps are excluded),
then timed over a fixed number of steps from rest. Prints particles, steps/s,
particle-steps/s, wall seconds per simulated second, PPE iterations per step and the
share of each stage, including rendering one frame.
"""

from __future__ import annotations

import csv
import platform
import time
from pathlib import Path

import numpy as np

SCENE = Path(__file__).resolve().parent.parent / "scenes" / "dam_break.py"
DEFAULT_SIZES = (17, 37, 77)   # column widths: ~1.6k, ~4.9k, ~16k particles with walls
WARMUP = 20


def measure(resolution: int, steps: int, arch: str = "cpu") -> dict:
    from .cli import load_scene_module, make_simulation
    from .output import frame_values
    from .render import Renderer

    module = load_scene_module(SCENE)
    sim = make_simulation(module, [f"resolution={resolution}"], arch=arch)
    sim.advance(WARMUP)
    sim.stage_seconds.clear()
    iterations = []
    t0 = time.perf_counter()
    for _ in range(steps):
        iterations.append(sim.step()["ppe_iterations"])
    wall = time.perf_counter() - t0
    renderer = Renderer(sim.bounds[0][:2], sim.bounds[1][:2])
    state = sim.state()
    renderer.render(state["position"], frame_values(state, "speed"), state["kind"])  # compile
    r0 = time.perf_counter()
    renderer.render(state["position"], frame_values(state, "speed"), state["kind"], time=sim.time)
    render_s = time.perf_counter() - r0
    n = int(sim.particles.count[None])
    stages = {k: v / wall for k, v in sim.stage_seconds.items()}
    return {
        "resolution": resolution, "particles": n, "fluid": sim.fluid_count, "dt": sim.dt,
        "steps_per_s": steps / wall, "particle_steps_per_s": n * steps / wall,
        "wall_s_per_sim_s": wall / (steps * sim.dt), "ppe_iterations": float(np.mean(iterations)),
        "render_ms": 1e3 * render_s, "stages": stages,
    }


def main(sizes=None, steps: int = 300, arch: str = "cpu", out=None) -> int:
    sizes = sizes or DEFAULT_SIZES
    print(f"taichi-mps bench: dam break, {steps} timed steps after {WARMUP} warm-up, "
          f"arch={arch}, {platform.processor() or platform.machine()}")
    rows = [measure(r, steps, arch) for r in sizes]
    head = ("particles", "fluid", "dt [s]", "steps/s", "particle-steps/s", "wall s / sim s",
            "PPE it/step", "frame [ms]")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        print(f"| {r['particles']} | {r['fluid']} | {r['dt']:.3g} | {r['steps_per_s']:.1f} | "
              f"{r['particle_steps_per_s']:.3g} | {r['wall_s_per_sim_s']:.1f} | "
              f"{r['ppe_iterations']:.1f} | {r['render_ms']:.1f} |")
    names = sorted({k for r in rows for k in r["stages"]})
    print("\nshare of step wall time per stage:")
    print("| particles | " + " | ".join(names) + " |")
    print("|" + "---|" * (len(names) + 1))
    for r in rows:
        shares = " | ".join(f"{100 * r['stages'].get(k, 0):.0f}%" for k in names)
        print(f"| {r['particles']} | {shares} |")
    if out:
        with open(out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=[k for k in rows[0] if k != "stages"] + names)
            w.writeheader()
            for r in rows:
                w.writerow({**{k: v for k, v in r.items() if k != "stages"}, **r["stages"]})
    return 0
