"""How steady a rising bubble is and how fast the liquid flows over its nose, against
what the steady potential-flow theories (taichi_mps/correlations.py) assume
(BENCHMARKS.md "2D references for the shapes").

Reads the snapshots a ``taichi-mps validate bubble_rise`` run wrote (FOLDER/CASE/
snapshot_*.npz, one every 5 ms) and prints, for each: the bubble's rise velocity U (its
gas's mean vertical velocity), its aspect ratio E, the half-width a of the ellipse of
its area and E, and the liquid's strain rate over its nose, du_x/dx relative to the
bubble, fitted to the liquid particles within 2.5 l0 above the outline's top and a / 3
of its axis, against potential flow's U (1 + E) / a on an elliptic cylinder.

    python benchmarks/bubble_nose_flow.py FOLDER/ellipsoidal [--spacing 2.5e-4] [--every 2]
"""

import argparse
from pathlib import Path

import numpy as np

from taichi_mps import validation_bubbles as vb
from taichi_mps.particles import Kind


def nose_flow(state: dict, spacing: float) -> dict:
    is_gas, main = vb.largest_piece(state, spacing)
    gas = np.flatnonzero(is_gas)[main]
    bubble_velocity = state["velocity"][gas].mean(axis=0)
    aspect = vb.aspect_ratio(state, spacing)
    outline = vb.bubble_outline(state, spacing)
    d = 2.0 * np.sqrt(vb.enclosed_area(outline) / np.pi)
    a = d / (2.0 * np.sqrt(aspect))
    top = outline[np.argmax(outline[:, 1])]
    liquid = (state["kind"] == Kind.FLUID) & (state["fluid"] == 0)
    x, u = state["position"][liquid], state["velocity"][liquid] - bubble_velocity
    above = ((np.abs(x[:, 0] - top[0]) < a / 3) & (x[:, 1] > top[1])
             & (x[:, 1] < top[1] + 2.5 * spacing))
    strain = np.polyfit(x[above, 0] - top[0], u[above, 0], 1)[0]
    rise = float(bubble_velocity[1])
    return {"t": float(state["time"]), "U": rise, "E": aspect, "a": a, "strain": strain,
            "potential": rise * (1.0 + aspect) / a, "particles": int(above.sum())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--spacing", type=float, default=2.5e-4)
    parser.add_argument("--every", type=int, default=2, help="every Nth snapshot")
    args = parser.parse_args()
    print("| t [s] | U [m/s] | E | a [mm] | du_x/dx over the nose [1/s] | potential flow "
          "U (1 + E) / a | ratio |")
    print("|---|---|---|---|---|---|---|")
    for path in sorted(args.folder.glob("snapshot_*.npz"))[args.every::args.every]:
        r = nose_flow(dict(np.load(path)), args.spacing)
        print(f"| {r['t']:.3f} | {r['U']:.4f} | {r['E']:.3f} | {r['a'] * 1e3:.2f} | "
              f"{r['strain']:.1f} | {r['potential']:.1f} | {r['strain'] / r['potential']:.2f} |")


if __name__ == "__main__":
    main()
