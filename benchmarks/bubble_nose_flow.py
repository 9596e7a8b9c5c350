"""How steady a rising bubble is and how fast the liquid flows over its nose, against
what the steady potential-flow theories (taichi_mps/correlations.py) assume
(BENCHMARKS.md "2D references for the shapes").

Reads the snapshots a ``taichi-mps validate bubble_rise`` run wrote (FOLDER/CASE/
snapshot_*.npz, one every 5 ms) and prints, for each: the bubble's rise velocity U (its
gas's mean vertical velocity), its aspect ratio E, the half-width a of the ellipse of
its area and E, and the liquid's strain rate over its nose, du_x/dx relative to the
bubble, fitted to the liquid particles within 2.5 l0 above the outline's top and a / 3
of its axis. Potential flow past that ellipse (its top on the outline's), evaluated at
the same particles and fitted the same way, is the strain the theory assumes there (on
the surface itself it is U (1 + E) / a). Then: the nose's velocity (the outline's top)
over the centroid's, both differenced between snapshots; the liquid's lab-frame velocity
ahead of the bubble (above the ellipse's centre, within 2 a of it) fitted by least
squares as that potential flow of a rise velocity U_f, with the fit's residual (rms
misfit / rms velocity); the column's net flux at the centroid's height
(``validation_bubbles.column_flux``: the liquid's volume growth below the bubble, which
carries it); and the 2D ellipse theory on E.

    python benchmarks/bubble_nose_flow.py FOLDER/ellipsoidal [--spacing 2.5e-4] [--every 2]
"""

import argparse
from pathlib import Path

import numpy as np

from taichi_mps import correlations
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
    across = x[above, 0] - top[0]
    rise = float(bubble_velocity[1])
    centroid = float(state["position"][gas, 1].mean())
    centre = top - np.array([0.0, aspect * a])
    potential = correlations.ellipse_potential_flow(x[above] - centre, a, aspect * a, rise)
    # the liquid ahead of the bubble, within 2 a of its centre: the lab-frame potential
    # flow of the ellipse is U_front times its shape at U = 1, fitted by least squares
    ahead = (x[:, 1] > centre[1]) & (np.hypot(*(x - centre).T) < 2.0 * a)
    shape = correlations.ellipse_potential_flow(x[ahead] - centre, a, aspect * a, 1.0) + [0, 1]
    lab = state["velocity"][liquid][ahead]
    front = float((lab * shape).sum() / (shape * shape).sum())
    speed = np.linalg.norm(lab)   # 0 in the starting snapshot
    residual = float(np.linalg.norm(lab - front * shape) / speed) if speed > 0 else np.nan
    return {"t": float(state["time"]), "U": rise, "E": aspect, "a": a, "d": d,
            "front": front, "residual": residual, "top": float(top[1]),
            "centroid": centroid, "flux": vb.column_flux(state, centroid, spacing),
            "strain": np.polyfit(across, u[above, 0], 1)[0],
            "potential": np.polyfit(across, potential[:, 0], 1)[0],
            "surface": rise * (1.0 + aspect) / a}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--spacing", type=float, default=2.5e-4)
    parser.add_argument("--every", type=int, default=2, help="every Nth snapshot")
    parser.add_argument("--liquid", nargs=3, type=float, default=(71.25, 1.25, 10.66e-3),
                        metavar=("RHO_L", "RHO_G", "SIGMA"), help="the ellipsoidal case's")
    args = parser.parse_args()
    rows = [nose_flow(dict(np.load(path)), args.spacing)
            for path in sorted(args.folder.glob("snapshot_*.npz"))]
    t = np.array([r["t"] for r in rows])
    nose_speed = np.gradient([r["top"] for r in rows], t)   # the outline's top, and
    centroid_speed = np.gradient([r["centroid"] for r in rows], t)   # the gas's centroid
    print("| t [s] | U [m/s] | E | a [mm] | du_x/dx over the nose [1/s] | potential flow at "
          "those particles | at the surface, U (1 + E) / a | measured / potential | nose's "
          "velocity / centroid's | flow ahead: U_f / U | its residual | column flux [m/s] | "
          "2D ellipse theory on E |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for k in range(args.every, len(rows), args.every):
        r = rows[k]
        theory = correlations.ellipse_2d_velocity(r["d"], min(r["E"], 1.0), *args.liquid)
        print(f"| {r['t']:.3f} | {r['U']:.4f} | {r['E']:.3f} | {r['a'] * 1e3:.2f} | "
              f"{r['strain']:.1f} | {r['potential']:.1f} | {r['surface']:.1f} | "
              f"{r['strain'] / r['potential']:.2f} | {nose_speed[k] / centroid_speed[k]:.2f} | "
              f"{r['front'] / r['U']:.2f} | {r['residual']:.2f} | {r['flux']:+.4f} | {theory:.4f} |")


if __name__ == "__main__":
    main()
