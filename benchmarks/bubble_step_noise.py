"""What a smaller time step changes in the rising bubble's pressure (BENCHMARKS.md, "What
grows at small steps").

Runs the ellipsoidal case of scenes/bubble_rise.py (coarse, l0 = 4e-4 m, by default at
the relaxation time of 46.7 ms at which its rise velocity held from dt = 1e-4 to 1e-5 s)
and, after every step, reads:

- the gas's mean pressure (the bubble's level), per window its spread about a cubic fit
  and its mean step-to-step change, and over the run its strongest frequency;
- the roughness of the liquid's pressure: the rms of p_i - p^_i (p^_i the smallest
  pressure i's gradient sees, pressure/gradient.py) over the liquid with gas within
  re_laplacian, and over the liquid away from the gas and the free surface;
- the rate at which those rows' number density changed over the step's explicit stage,
  (n* - n^k) / (n0 dt), both at re_number_density (n* as the PPE assembled it, n^k
  counted here at the step's start: the source of the rows at the gas reads n at
  re_interface_source, pressure/two_fluid.py), rms over the same two groups;
- the gas's rise velocity (of its centroid), and the work its level does on the liquid,
  sum L dV over the window, L and the bubble's volume V (sum l0^2 n0 / n* over the gas)
  each taken about its cubic fit: above 0 the gas spring pumps the ringing, below 0 it
  absorbs it.

``--gravity 0`` leaves the bubble at rest: the ringing the start's Laplace jump excites
then decays, and its spread per window gives the scheme's damping of the mode.

    python benchmarks/bubble_step_noise.py [--dt 1e-5] [--until 0.015] [--window 0.0025]
        [--spacing 4e-4] [--surface-tension SIGMA] [--gravity G] [--set key=value ...]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

import taichi_mps as mps
from taichi_mps.cli import _value, load_scene_module
from taichi_mps.particles import Kind

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "bubble_rise.py"
TIME = 0.0467   # s, Eq. (3)'s relaxation time of BENCHMARKS.md's step tables


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=1e-5)
    ap.add_argument("--until", type=float, default=0.015)
    ap.add_argument("--window", type=float, default=0.0025)
    ap.add_argument("--spacing", type=float, default=4e-4)
    ap.add_argument("--surface-tension", type=float, default=None, metavar="SIGMA",
                    help="the liquid's sigma [N/m] (the bubble keeps the case's diameter)")
    ap.add_argument("--gravity", type=float, default=None, metavar="G",
                    help="|g| [m/s^2] (the scene's 9.81 unless set)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help=f"numerics settings (mixed_relaxation_time is {TIME} unless set)")
    args = ap.parse_args(argv)
    module = load_scene_module(SCENE)
    diameter = module.bubble_diameter("ellipsoidal")
    if args.surface_tension is not None:
        module.CASES["ellipsoidal"] = {**module.CASES["ellipsoidal"],
                                       "surface_tension": args.surface_tension}
    scene, numerics = module.build(spacing=args.spacing, dt=args.dt, diameter=diameter)
    numerics["mixed_relaxation_time"] = TIME
    if args.gravity is not None:
        scene.gravity = (0.0, -args.gravity)
    for pair in args.set:
        key, _, text = pair.partition("=")
        numerics[key] = _value(text)
    sim = mps.Simulation(scene, **numerics)
    p, coupling = sim.particles, sim.poisson.coupling
    fluid = p.fluid.to_numpy()
    n0, dt = sim.lattice.n0, sim.dt
    rows = []   # per step: t at its start, level, roughness and rate at the gas and inner,
    #             the gas's volume and height

    def rms(values, where):
        return np.sqrt(np.mean(values[where] ** 2))

    def number_density(position, present):
        """n at re_number_density of the present particles (the scene's walls are
        particle layers: no virtual wall sites to add)."""
        index = np.flatnonzero(present)
        x = position[index]
        pairs = cKDTree(x).query_pairs(sim.lattice.re_n, output_type="ndarray")
        w = sim.lattice.re_n / np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1) - 1.0
        n = np.zeros(len(position))
        np.add.at(n, index[pairs[:, 0]], w)
        np.add.at(n, index[pairs[:, 1]], w)
        return n

    while not sim.reached(args.until):
        start = sim.time
        n = p.count[None]
        start_density = number_density(p.position.to_numpy()[:n],
                                       p.kind.to_numpy()[:n] != Kind.INACTIVE)
        sim.step()
        # what the step left: its pressure, p^ and the coupling's classification
        n = p.count[None]
        pressure = p.pressure.to_numpy()[:n]
        rough = pressure - sim.gradient.p_hat.to_numpy()[:n]
        rate = (p.number_density.to_numpy()[:n] - start_density) / (n0 * dt)
        moving = p.kind.to_numpy()[:n] == Kind.FLUID
        liquid = moving & (fluid[:n] == coupling.liquid)
        gas = moving & (coupling.phase.to_numpy()[:n] == coupling.gas)
        touches = coupling.touches_gas.to_numpy()[:n] == 1
        at_gas = liquid & touches
        inner = liquid & ~touches & (p.free_surface.to_numpy()[:n] == 0)
        volume = np.sum(n0 / p.number_density.to_numpy()[:n][gas]) * args.spacing ** 2
        height = p.position.to_numpy()[:n][gas, 1].mean()
        rows.append((start, pressure[gas].mean(), rms(rough, at_gas), rms(rough, inner),
                     rms(rate, at_gas), rms(rate, inner), volume, height))
    t, level, rough_at_gas, rough_inner, rate_at_gas, rate_inner, volume, height = \
        np.array(rows).T
    rise = np.gradient(height, t)
    sigma = module.CASES["ellipsoidal"]["surface_tension"]
    print(f"dt = {args.dt:g} s, l0 = {args.spacing:g} m, sigma = {sigma:g} N/m, {numerics}")
    print("| t [ms] | gas level [Pa] | its spread about a cubic [Pa] | mean step change [Pa] "
          "| rms p - p^, liquid at the gas [Pa] | the same, inner liquid [Pa] "
          "| rms (n* - n^k)/(n0 dt), at the gas [1/s] | the same, inner [1/s] "
          "| rise velocity [m/s] | sum L dV [uJ/m] |")
    print("|---|---|---|---|---|---|---|---|---|---|")

    def about_cubic(values, m):
        return values[m] - np.polyval(np.polyfit(t[m], values[m], 3), t[m])

    for start in np.arange(0.0, args.until - 1e-12, args.window):
        m = (t >= start) & (t < start + args.window)
        if m.sum() < 5:
            continue
        ring, breathing = about_cubic(level, m), about_cubic(volume, m)
        work = np.sum(ring[:-1] * np.diff(breathing))
        print(f"| {start * 1e3:.1f}-{(start + args.window) * 1e3:.1f} | {level[m].mean():.2f} | "
              f"{np.sqrt(np.mean(ring ** 2)):.3f} | "
              f"{np.mean(np.abs(np.diff(level[m]))):.3f} | "
              f"{rough_at_gas[m].mean():.3f} | {rough_inner[m].mean():.3f} | "
              f"{rate_at_gas[m].mean():.3g} | {rate_inner[m].mean():.3g} | "
              f"{rise[m].mean():.4f} | {work * 1e6:.3g} |")
    wobble = about_cubic(level, slice(None))
    spectrum = np.abs(np.fft.rfft(wobble * np.hanning(len(wobble))))
    frequency = np.fft.rfftfreq(len(wobble), args.dt)
    print(f"the level's strongest frequency: {frequency[1:][np.argmax(spectrum[1:])]:.0f} Hz "
          f"(resolution {frequency[1]:.0f} Hz)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
