"""Pressure-driven plane Poiseuille flow: the paper's pipe case (Table 2, Sec. 3.2).

A channel L = 2.0 m long and h = 0.2 m high, rho = 1000 kg/m^3, nu = 1e-2 m^2/s, inlet
1000 Pa and outlet 0 Pa (gauge), starting from rest, l0 = 0.02 m, dt = 2e-4 s. Steady
solution u(y) = G/(2 mu) y (h - y) with G = dP/L: u_max = 0.25 m/s."""

import taichi_mps as mps

PARAMETERS = {"length": 2.0, "height": 0.2, "spacing": 0.02, "dt": 2.0e-4,
              "inlet_pressure": 1000.0, "outlet_pressure": 0.0, "viscosity": 1.0e-2,
              "wall_layers": 4}
RUN = {"until": 15.0, "every": 0.1, "color": "speed", "color_range": (0.0, 0.3)}


def build(length=2.0, height=0.2, spacing=0.02, dt=2.0e-4, inlet_pressure=1000.0,
          outlet_pressure=0.0, viscosity=1.0e-2, wall_layers=4):
    fluid = mps.Fluid("liquid", density=1000.0, kinematic_viscosity=viscosity)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.pipe(fluid, length=length, height=height, inlet_pressure=inlet_pressure,
               outlet_pressure=outlet_pressure, wall_layers=wall_layers)
    # Probes (probe_*.csv): the velocity profile across the channel at mid-length (x = 1 m
    # for L = 2 m; steady u(y) = G/(2 mu) y (h - y)), one point per particle row, and the
    # pressure on the axis there (steady: the mean of inlet and outlet pressures).
    rows = int(round(height / spacing))
    scene.probe_line("profile_mid", start=(length / 2, 0.5 * spacing),
                     end=(length / 2, height - 0.5 * spacing), n=rows, quantities="velocity")
    scene.probe_point("axis_mid", (length / 2, height / 2), quantities="pressure")
    # No free surface: p < 0 must not be clipped (it would distort a flow driven towards a
    # 0 Pa outlet). The divergence source: a number-density source acts through a Poisson
    # problem as long as the pipe, and the small mean density shift of the sheared
    # particle rows becomes kPa of spurious pressure (see pressure/source.py). The
    # corrected pressure gradient: on the sheared arrangement the plain sum overstates
    # the driving gradient by ~2%, and the profile came out 3.3% (L2) high with it, 1.3%
    # with the correction (BENCHMARKS.md).
    return scene, {"dt": dt, "clip_negative_pressure": False, "source_term": "divergence",
                   "free_surface": False, "gradient_correction": True}


if __name__ == "__main__":
    import sys

    from taichi_mps.cli import main

    sys.exit(main(["run", __file__, *sys.argv[1:]]))
