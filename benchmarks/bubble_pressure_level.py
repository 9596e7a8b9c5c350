"""How steady the liquid's pressure is beside a rising bubble (the diagnosis of the
bubble-rise breakdown, BENCHMARKS.md "rising bubbles").

Runs the sphere-cap case of scenes/bubble_rise.py (coarse by default) and, every step,
reads the pressure of the liquid particle nearest (5 mm, 2 mm), far from the bubble,
the gas's mean pressure and the liquid's vertical momentum. Prints their mean and spread
over the second half against rho_l g (H - y), their correlations, and how far the
liquid's top and mean height moved; ``--no-bubble`` runs the same tank without the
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
    gas, fluid = vb.gas_state(s)   # the gas's fluid particles, as the validation counts them
    liquid = fluid & ~gas
    rho_l = sim.particles.density.to_numpy()[:len(gas)][liquid]
    liquid_p, gas_p, momentum = [], [], []
    for _ in range(args.steps):
        sim.step()
        p = sim.particles.pressure.to_numpy()[:len(gas)]
        liquid_p.append(p[probe])
        gas_p.append(p[gas].mean() if gas.any() else np.nan)
        v = sim.particles.velocity.to_numpy()[:len(gas)]
        momentum.append(np.sum(rho_l * v[liquid, 1]) * args.spacing**2)   # per unit depth
    half = args.steps // 2
    liquid_p, gas_p = np.array(liquid_p[half:]), np.array(gas_p[half:])
    force = np.gradient(np.array(momentum), sim.dt)[half:]   # d(P_liquid)/dt [N/m]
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
    print(f"d(liquid vertical momentum)/dt: std {force.std():.3g} N/m, correlation with the "
          f"probe {np.corrcoef(liquid_p, force)[0, 1]:.3f}")
    top = sim.state()["position"][liquid, 1]
    print(f"liquid: top particle {s['position'][liquid, 1].max() * 1e3:.3f} -> "
          f"{top.max() * 1e3:.3f} mm, mean height {s['position'][liquid, 1].mean() * 1e3:.3f} "
          f"-> {top.mean() * 1e3:.3f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
