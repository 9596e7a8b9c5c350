"""Still water column of height H in a tank: the pressure should be rho g (H - y) and
the water should stay still.

It runs with the corrective matrix on the pressure gradient (gradient_correction; its
free surface half a spacing above the top row): with the plain gradient the column's
spurious currents reach 0.14-0.17 sqrt(gH) and do not fall with resolution, with it
0.048 and 0.033 sqrt(gH) at l0 = 0.01 and 0.005 m (BENCHMARKS.md). ``--set
gradient_correction=False`` runs the plain one."""

import taichi_mps as mps

PARAMETERS = {"width": 0.2, "height": 0.3, "spacing": 0.01, "dt": 5e-4, "source_term": "mixed",
              "wall_layers": 4}
RUN = {"until": 1.0, "every": 0.05, "color": "pressure"}


def build(width=0.2, height=0.3, spacing=0.01, dt=5e-4, source_term="mixed", wall_layers=4):
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1.0e-6)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank(lo=(0.0, 0.0), hi=(width, height + 4 * spacing), wall_layers=wall_layers)
    scene.block(water, lo=(0.0, 0.0), hi=(width, height))
    scene.gravity = (0.0, -9.81)
    # Probes (probe_*.csv): the pressure down the centre line, one point per particle row,
    # and its time series near the floor; the reference is rho g (H - y).
    rows = int(round(height / spacing))
    scene.probe_line("centre_line", start=(width / 2, 0.5 * spacing),
                     end=(width / 2, height - 0.5 * spacing), n=rows, quantities="pressure")
    scene.probe_point("near_floor", (width / 2, 1.5 * spacing), quantities="pressure")
    return scene, {"dt": dt, "source_term": source_term, "gradient_correction": True}


if __name__ == "__main__":
    import sys

    from taichi_mps.cli import main

    sys.exit(main(["run", __file__, *sys.argv[1:]]))
