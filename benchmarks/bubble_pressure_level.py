"""How steady the liquid's pressure is beside a rising bubble (the diagnosis of the
bubble-rise breakdown, BENCHMARKS.md "rising bubbles").

Runs the sphere-cap case of scenes/bubble_rise.py (coarse by default) and, every step,
reads the pressure of the liquid particle nearest (5 mm, 2 mm), far from the bubble,
and the gas's mean pressure. Prints their mean and spread over the second half against
rho_l g (H - y), and their correlation; ``--no-bubble`` runs the same tank without the
bubble (one fluid) for comparison.

    python benchmarks/bubble_pressure_level.py [--spacing 6e-4] [--dt 1e-4] [--steps 400]
        [--gas-density 1.25] [--no-bubble] [--set key=value ...]
"""

import argparse
import sys
from pathlib import Path

import numpy as np

import taichi_mps as mps
from taichi_mps import validation_bubbles as vb
from taichi_mps.cli import _value, load_scene_module

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "bubble_rise.py"
PROBE = (0.005, 0.002)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, default=6e-4)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--gas-density", type=float, default=1.25)
    ap.add_argument("--no-bubble", action="store_true")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="numerics settings")
    args = ap.parse_args(argv)
    module = load_scene_module(SCENE)
    # the case's diameter at any gas density (it keeps Eo = 45 at rho_g = 1.25)
    scene, numerics = module.build(case="sphere-cap", spacing=args.spacing, dt=args.dt,
                                   gas_density=args.gas_density,
                                   diameter=module.bubble_diameter("sphere-cap"))
    if args.no_bubble:
        scene.bubbles.clear()
    for pair in args.set:
        key, _, text = pair.partition("=")
        numerics[key] = _value(text)
    sim = mps.Simulation(scene, dt=numerics.pop("dt"), **numerics)
    s = sim.state()
    probe = int(np.argmin(np.linalg.norm(s["position"] - PROBE, axis=1)))
    gas, _ = vb.gas_state(s)   # the gas's fluid particles, as the validation counts them
    liquid_p, gas_p = [], []
    for _ in range(args.steps):
        sim.step()
        p = sim.particles.pressure.to_numpy()[:len(gas)]
        liquid_p.append(p[probe])
        gas_p.append(p[gas].mean() if gas.any() else np.nan)
    half = args.steps // 2
    liquid_p, gas_p = np.array(liquid_p[half:]), np.array(gas_p[half:])
    rho = scene.fluids[0].density
    hydrostatic = rho * 9.81 * (module.DEPTH - s["position"][probe, 1])
    print("| probe | rho g (H - y) | mean | std | min | max |")
    print("|---|---|---|---|---|---|")
    print(f"| liquid at {PROBE} m | {hydrostatic:.1f} Pa | {liquid_p.mean():.1f} | "
          f"{liquid_p.std():.1f} | {liquid_p.min():.1f} | {liquid_p.max():.1f} |")
    if gas.any():
        print(f"| gas mean | - | {gas_p.mean():.1f} | {gas_p.std():.1f} | {gas_p.min():.1f} | "
              f"{gas_p.max():.1f} |")
        print(f"correlation liquid probe / gas level: {np.corrcoef(liquid_p, gas_p)[0, 1]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
