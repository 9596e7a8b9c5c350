"""Where the still column's probe pressure sits against rho g (H - y) (BENCHMARKS.md,
"One distance for both"): the column of ``taichi-mps validate hydrostatic`` (the scene's
corrected gradient), its time-mean probe pressure over t = 0.5-1 s, row by row from the
floor up, in units of rho g H, and at t = 1 s the mean height of the particles within
1.5 l0 of the block's top H (they start at H - 0.5 l0) and of the whole column.

    python benchmarks/hydrostatic_offset.py [--spacing 0.01] [--set key=value ...]
"""

import argparse
import sys

import numpy as np

from taichi_mps.cli import _value
from taichi_mps.particles import Kind
from taichi_mps.validation import G, _simulation, interpolate

HEIGHT, WIDTH, RHO = 0.3, 0.2, 1000.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, default=0.01)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args(argv)
    l0 = args.spacing
    settings = {"spacing": l0, "height": HEIGHT, "width": WIDTH}
    for item in args.set:
        key, _, text = item.partition("=")
        settings[key] = _value(text)
    _, sim = _simulation("hydrostatic.py", settings)
    ys = np.arange(1.5 * l0, HEIGHT - 2.0 * l0, l0)     # the validation's probes
    probes = np.stack([np.full_like(ys, WIDTH / 2), ys], axis=1)
    while sim.time < 0.5 - 1e-12:
        sim.step()
    profiles = []
    while sim.time < 1.0 - 1e-12:
        for _ in range(20):
            sim.step()
        profiles.append(interpolate(sim.state(), probes, sim.lattice.re_n, "pressure"))
    mean = np.nanmean(profiles, axis=0)
    reference = RHO * G * (HEIGHT - ys)
    offset = (mean - reference) / (RHO * G * HEIGHT)
    print(f"l0 = {l0:g} m, {args.set}: L2 "
          f"{np.sqrt(np.nanmean((mean - reference) ** 2) / np.mean(reference ** 2)):.4f}")
    print("(p - rho g (H - y)) / rho g H, floor to top:", " ".join(f"{e:+.4f}" for e in offset))
    s = sim.state()
    y = s["position"][s["kind"] == Kind.FLUID, 1]
    top = y > HEIGHT - 1.5 * l0
    print(f"within 1.5 l0 of H: {top.sum()} particles at H - {(HEIGHT - y[top].mean()) / l0:.3f} l0; "
          f"the column's mean height {y.mean():.5f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
