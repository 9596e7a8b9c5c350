"""Spurious currents in still water (issue 5; BENCHMARKS.md "Hydrostatic column"): the
rms speed of the water of a 0.2 m x 0.3 m column, l0 = 0.02 m (the long-window xfail's
column), every 0.25 s to t = 2 s, with a free surface (4 spacings of headroom) or filled
to the lid (``--closed``: no free surface, free_surface=False). With them the particles'
pressure against a straight line fitted over the height: its slope over rho g, the
scatter about it (std and largest) and the largest pressure less rho g H (what the
full-tank stress case bounds), all over rho g H.

    python benchmarks/hydrostatic_currents.py [--closed] [--dt 5e-4] [--spacing 0.02]
        [--height 0.3] [--until 2] [--set key=value ...]
"""

import argparse
import ast
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import taichi_mps as mps  # noqa: E402
from taichi_mps.particles import Kind  # noqa: E402

WIDTH, RHO, G = 0.2, 1000.0, 9.81


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--closed", action="store_true")
    ap.add_argument("--dt", type=float, default=5e-4)
    ap.add_argument("--spacing", type=float, default=0.02)
    ap.add_argument("--height", type=float, default=0.3, help="water depth [m]")
    ap.add_argument("--until", type=float, default=2.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    l0, height = args.spacing, args.height
    water = mps.Fluid("water", density=RHO, kinematic_viscosity=1.0e-6)
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank(lo=(0.0, 0.0), hi=(WIDTH, height if args.closed else height + 4 * l0))
    scene.block(water, lo=(0.0, 0.0), hi=(WIDTH, height))
    scene.gravity = (0.0, -G)
    numerics = {"source_term": "mixed", **({"free_surface": False} if args.closed else {})}
    for item in args.set:
        key, value = item.split("=", 1)
        try:
            numerics[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            numerics[key] = value   # a name: gradient=difference
    sim = mps.Simulation(scene, dt=args.dt, **numerics)
    print(f"{'closed' if args.closed else 'open'} tank, l0 = {l0:g} m, depth {height:g} m, "
          f"dt = {args.dt:g} s, {args.set}")
    print("t [s]  rms speed [m/s]  max speed [m/s]  slope / (rho g)  scatter: std, max  "
          "p_max / (rho g H) - 1")
    rho_g_h = RHO * G * height
    for t in np.arange(0.25, args.until + 1e-9, 0.25):
        while sim.time < t - 1e-12:
            sim.step()
        s = sim.state()
        fluid = s["kind"] == Kind.FLUID
        speed = np.linalg.norm(s["velocity"][fluid], axis=1)
        z, p = s["position"][fluid, 1], s["pressure"][fluid]
        slope, offset = np.polyfit(z, p, 1)
        scatter = (p - slope * z - offset) / rho_g_h
        print(f"{t:5.2f}  {np.sqrt(np.mean(speed ** 2)):15.4f}  {speed.max():15.4f}  "
              f"{-slope / (RHO * G):15.4f}  {scatter.std():8.4f} {np.abs(scatter).max():6.4f}  "
              f"{p.max() / rho_g_h - 1:+.4f}", flush=True)


if __name__ == "__main__":
    main()
