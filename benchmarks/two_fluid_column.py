"""Diagnostics of the liquid column round a rising bubble (BENCHMARKS.md, "the column
breathes"), on Hysing et al.'s case 1:

    python benchmarks/two_fluid_column.py ringing [--spacing 0.025 --dt 2e-3] [--set k=v]
        the floor's pressure (mean over the liquid below y = 0.1): its step-to-step
        standard deviation over t = 0-0.1, 0.1-0.2, 0.2-0.3, against rho g H
    python benchmarks/two_fluid_column.py start [--spacing 0.025 --dt 2e-3]
        the same column with air's bulk modulus for the gas: the floor's pressure at
        t = 0.02 and 0.1 and the liquid's mean velocity at t = 0.1
    python benchmarks/two_fluid_column.py arrangement [--spacing 0.0125 --dt 1e-3]
        the liquid below y = 0.3 at t = 0.2, 0.5, 0.7, 0.9: its particle count against
        the start, n / n0 - 1, and the mean distance to the 1st and 4th neighbours
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import taichi_mps as mps  # noqa: E402
from taichi_mps.particles import Kind  # noqa: E402
from taichi_mps.validation import _simulation  # noqa: E402

RHO_G_H = 1000.0 * 0.98 * 1.95   # at the lowest row's centre, y ~ 0.05


def _floor_pressure(s):
    liquid = (s["kind"] == Kind.FLUID) & (s["fluid"] == 0)
    return float(s["pressure"][liquid & (s["position"][:, 1] < 0.1)].mean())


def ringing(spacing, dt, settings):
    _, sim = _simulation("hysing_bubble.py", {"case": 1, "spacing": spacing, "dt": dt,
                                              **settings})
    t, p = [], []
    while sim.time < 0.3 - 1e-12:
        sim.step()
        t.append(sim.time)
        p.append(_floor_pressure(sim.state()))
    t, p = np.array(t), np.array(p)
    print(f"rho g H = {RHO_G_H:.0f} Pa; floor pressure, mean and step-to-step std:")
    for a in (0.0, 0.1, 0.2):
        window = (t > a) & (t <= a + 0.1)
        print(f"  t = {a:.1f}-{a + 0.1:.1f}: mean {p[window].mean():7.0f} Pa, "
              f"std {p[window].std():7.0f} Pa")


def start(spacing, dt, settings):
    liquid = mps.Fluid("liquid", density=1000.0, kinematic_viscosity=0.01, surface_tension=24.5)
    gas = mps.Fluid("gas", density=100.0, kinematic_viscosity=0.01)   # air's bulk modulus
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank(lo=(0.0, 0.0), hi=(1.0, 2.25), slip=("x-", "x+"))
    scene.block(liquid, lo=(0.0, 0.0), hi=(1.0, 2.0))
    scene.bubble(gas, center=(0.5, 0.5), radius=0.25)
    scene.gravity = (0.0, -0.98)
    sim = mps.Simulation(scene, dt=dt, source_term="mixed", **settings)
    print(f"rho g H = {RHO_G_H:.0f} Pa")
    for until in (0.02, 0.1):
        while sim.time < until - 1e-12:
            sim.step()
        s = sim.state()
        liquid = (s["kind"] == Kind.FLUID) & (s["fluid"] == 0)
        print(f"  t = {sim.time:.2f}: floor {_floor_pressure(s):6.0f} Pa, liquid's mean "
              f"velocity {s['velocity'][liquid, 1].mean():+.4f} m/s")


def arrangement(spacing, dt, settings):
    _, sim = _simulation("hysing_bubble.py", {"case": 1, "spacing": spacing, "dt": dt,
                                              **settings})

    def below(s):
        return (s["kind"] == Kind.FLUID) & (s["position"][:, 1] < 0.3)

    count0 = int(below(sim.state()).sum())
    for until in (0.2, 0.5, 0.7, 0.9):
        while sim.time < until - 1e-12:
            sim.step()
        s = sim.state()
        fluid = s["kind"] == Kind.FLUID
        inner = below(s) & (s["position"][:, 1] > 2 * spacing)
        d, _ = cKDTree(s["position"][fluid]).query(s["position"][inner], k=5)
        print(f"  t = {sim.time:.2f}: count {100 * (below(s).sum() / count0 - 1):+.2f}%, "
              f"n/n0 - 1 {s['number_density'][inner].mean() / sim.lattice.n0 - 1:+.2e}, "
              f"neighbours at {d[:, 1].mean() / spacing:.3f} (1st) and "
              f"{d[:, 4].mean() / spacing:.3f} (4th) l0")


if __name__ == "__main__":
    cases = {"ringing": (ringing, 0.025, 2e-3), "start": (start, 0.025, 2e-3),
             "arrangement": (arrangement, 0.0125, 1e-3)}
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", choices=sorted(cases))
    parser.add_argument("--spacing", type=float)
    parser.add_argument("--dt", type=float)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="numerics (e.g. shifting_pairing=0)")
    args = parser.parse_args()
    run, spacing, dt = cases[args.case]
    settings = {k: float(v) for k, v in (kv.split("=", 1) for kv in args.set)}
    run(args.spacing or spacing, args.dt or dt, settings)
