"""The curvature the surface-tension model applies at a bubble's nose, against the
ellipse of the bubble's area and aspect ratio E (BENCHMARKS.md, "The ellipsoidal
bubble's nose as the model feels it").

The liquid's PPE sees each gas particle at p_gas - J, J = sigma kappa~ (the jump,
effects/surface_tension.py). Over the liquid band particles above the bubble's centre
and within a/4 of its axis (a the ellipse's half-width) the mean J / sigma is compared
with the ellipse's mean curvature at the same abscissae, a b / (a^2 - x^2 (1 - E^2))^1.5.

    python benchmarks/nose_curvature.py lattice [--spacing 4e-4] [--aspects 1 0.8 0.6 0.5]
    python benchmarks/nose_curvature.py rise [--spacing 4e-4 --dt 1e-4] [--times 0.04 ... 0.1]

``lattice``: a resting lattice ellipse of the ellipsoidal case's area (d = 6.8 mm), no
gravity, at 9 placements on the lattice (centre shifted by 0, 1/3, 2/3 l0 each way): the
estimator's bias and scatter. ``rise``: the paper's ellipsoidal case (scenes/bubble_rise.py),
the same ratio at each time, beside its gas's rise velocity over the 2D ellipse theory.
"""

import argparse
import math
from pathlib import Path

import numpy as np

import taichi_mps as mps
from taichi_mps import correlations
from taichi_mps import validation_bubbles as vb
from taichi_mps.cli import load_scene_module
from taichi_mps.particles import Kind

LIQUID = {"density": 71.25, "kinematic_viscosity": 5.75e-6, "surface_tension": 10.66e-3}
DIAMETER = 6.8e-3   # scenes/bubble_rise.py's ellipsoidal case


def nose_ratio(state, jump, x_top, y_centre, a, aspect, sigma):
    """Mean J / sigma over the liquid band within a/4 of the axis, above the centre, over
    the ellipse's mean curvature there."""
    x = state["position"][:, 0] - x_top
    band = ((state["kind"] == Kind.FLUID) & (state["fluid"] == 0) & (jump[: len(x)] != 0)
            & (state["position"][:, 1] > y_centre) & (np.abs(x) < a / 4))
    b = aspect * a
    ellipse = a * b / (a * a - x[band] ** 2 * (1.0 - aspect**2)) ** 1.5
    return float(jump[: len(x)][band].mean() / sigma / ellipse.mean())


def lattice(spacing, aspects):
    liquid = mps.Fluid("liquid", **LIQUID)
    gas = mps.Fluid("gas", density=1.25, kinematic_viscosity=1.44e-5)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank(lo=(0.0, 0.0), hi=(0.036, 0.036))
    scene.block(liquid, lo=(0.0, 0.0), hi=(0.036, 0.036))
    scene.bubble(gas, center=(0.018, 0.018), radius=0.002)   # reshaped below
    scene.gravity = (0.0, 0.0)
    sim = mps.Simulation(scene, dt=1e-7)
    start = sim.state()
    fluid, n = start["kind"] == Kind.FLUID, len(start["kind"])
    position, velocity = sim.particles.position.to_numpy(), sim.particles.velocity.to_numpy()
    print("| E | J / sigma over the ellipse's, mean +- std over 9 placements | range |")
    print("|---|---|---|")
    for aspect in aspects:
        a = DIAMETER / (2.0 * math.sqrt(aspect))
        ratios = []
        for ox in (0.0, 1 / 3, 2 / 3):
            for oy in (0.0, 1 / 3, 2 / 3):
                centre = np.array([0.018 + ox * spacing, 0.018 + oy * spacing])
                sim.particles.position.from_numpy(position)
                sim.particles.velocity.from_numpy(velocity)
                sim.neighbors.invalidate()
                x = start["position"] - centre
                inside = fluid & ((x[:, 0] / a) ** 2 + (x[:, 1] / (aspect * a)) ** 2 < 1.0)
                f = sim.particles.fluid.to_numpy()
                f[:n][fluid] = 0
                f[:n][inside] = 1
                sim.particles.fluid.from_numpy(f)
                sim.step()   # the gas's phase is set in this step's solve ...
                sim.step()   # ... and the jump from it at this one's start
                ratios.append(nose_ratio(sim.state(), sim.poisson.coupling.jump.to_numpy(),
                                         centre[0], centre[1], a, aspect, LIQUID["surface_tension"]))
        print(f"| {aspect:.2f} | {np.mean(ratios):.3f} +- {np.std(ratios):.3f} | "
              f"{min(ratios):.2f}-{max(ratios):.2f} |")


def rise(spacing, dt, times):
    module = load_scene_module(Path(__file__).parents[1] / "scenes" / "bubble_rise.py")
    scene, numerics = module.build(case="ellipsoidal", spacing=spacing, dt=dt)
    sim = mps.Simulation(scene, **numerics)
    rho_l, rho_g = (f.density for f in scene.fluids)
    sigma = max(f.surface_tension for f in scene.fluids)
    print("| t [s] | U [m/s] | E | J / sigma at the nose over the ellipse's | U / 2D ellipse theory |")
    print("|---|---|---|---|---|")
    for t in times:
        while sim.time < t - 1e-12:
            sim.step()
        state = sim.state()
        is_gas, main = vb.largest_piece(state, spacing)
        gas = np.flatnonzero(is_gas)[main]
        aspect = vb.aspect_ratio(state, spacing)
        outline = vb.bubble_outline(state, spacing)
        d = 2.0 * math.sqrt(vb.enclosed_area(outline) / math.pi)
        a = d / (2.0 * math.sqrt(aspect))
        top = outline[np.argmax(outline[:, 1])]
        ratio = nose_ratio(state, sim.poisson.coupling.jump.to_numpy(), top[0],
                           state["position"][gas, 1].mean(), a, aspect, sigma)
        u = state["velocity"][gas, 1].mean()
        theory = correlations.ellipse_2d_velocity(d, min(aspect, 1.0), rho_l, rho_g, sigma)
        print(f"| {t:.3f} | {u:.4f} | {aspect:.3f} | {ratio:.3f} | {u / theory:.3f} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", choices=("lattice", "rise"))
    parser.add_argument("--spacing", type=float, default=4e-4)
    parser.add_argument("--dt", type=float, default=1e-4, help="rise: the time step")
    parser.add_argument("--aspects", nargs="+", type=float, default=(1.0, 0.8, 0.6, 0.5))
    parser.add_argument("--times", nargs="+", type=float,
                        default=(0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1))
    args = parser.parse_args()
    if args.mode == "lattice":
        lattice(args.spacing, args.aspects)
    else:
        rise(args.spacing, args.dt, args.times)


if __name__ == "__main__":
    main()
