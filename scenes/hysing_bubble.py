"""The 2D rising-bubble benchmark of Hysing et al. (2009), test cases 1 and 2: a 2D
reference for the two-fluid model, since the paper's bubble cases are compared with 3D
correlations (Tomiyama) that a 2D (cylindrical) bubble does not obey.

Hysing, Turek, Kuzmin, Parolini, Burman, Ganesan & Tobiska, "Quantitative benchmark
computations of two-dimensional bubble dynamics", Int. J. Numer. Meth. Fluids 60 (2009)
1259-1288. A bubble of radius 0.25 centred at (0.5, 0.5) in a 1 x 2 column of liquid,
g = 0.98, tracked for 3 time units:

    case  rho_1  rho_2  mu_1  mu_2  sigma  Re  Eo
    1     1000   100    10    1     24.5   35  10
    2     1000   1      10    0.1   1.96   35  125

Both fluids of the benchmark are incompressible, so the gas takes water's bulk modulus
(2.2 GPa; a two-phase scene's gas is air, 1.4 x 101325 Pa, by default). With air's,
even started at its resting pressure, the bubble breathes with the column: at R = 20 l0
its peak rose to 0.3320 (t = 0.46), the column's flux there to 0.0825 (before shifting's
anti-pairing term; BENCHMARKS.md).

Particle shifting is on (A = 2, with Lind et al.'s anti-pairing term, R = 0.2;
effects/shifting.py). At R = 20 l0, with A = 2 alone the peak rise velocity was 12%
high, the column round the bubble rising as its wake paired up; without shifting it
overshot by 41% and the bubble then nearly stopped (BENCHMARKS.md). ``--set
shifting_pairing=0`` drops the term, ``--set shifting=0`` all shifting.

The side walls are free-slip and the floor no-slip, as in the benchmark. Its top is a
no-slip lid; here it is a free surface at y = 2 under a lid ``headroom`` higher (a
closed tank of MPS liquid floats its pressure level, BENCHMARKS.md "The lid"), which
matters little for a bubble that stays below y = 1.4.
"""

import taichi_mps as mps

CASES = {
    1: {"liquid_density": 1000.0, "liquid_viscosity": 10.0, "gas_density": 100.0,
        "gas_viscosity": 1.0, "surface_tension": 24.5},
    2: {"liquid_density": 1000.0, "liquid_viscosity": 10.0, "gas_density": 1.0,
        "gas_viscosity": 0.1, "surface_tension": 1.96},
}
INCOMPRESSIBLE = 2.2e9   # Pa: water's bulk modulus, for the gas too
WIDTH, DEPTH, RADIUS, CENTER, GRAVITY = 1.0, 2.0, 0.25, (0.5, 0.5), 0.98

PARAMETERS = {"case": 1, "spacing": 1.0 / 80, "dt": 1.0e-3, "headroom": 0.25}
RUN = {"until": 3.0, "every": 0.05, "color": "kind"}


def build(case=1, spacing=1.0 / 80, dt=1.0e-3, headroom=0.25):
    if case not in CASES:
        raise ValueError(f"case must be one of {sorted(CASES)}, got {case!r}")
    if not headroom >= spacing:
        raise ValueError(f"headroom must be at least one spacing ({spacing:g}), got {headroom!r}")
    c = CASES[case]
    # mu given: the scene API takes nu = mu / rho
    liquid = mps.Fluid("liquid", density=c["liquid_density"],
                       kinematic_viscosity=c["liquid_viscosity"] / c["liquid_density"],
                       surface_tension=c["surface_tension"])
    gas = mps.Fluid("gas", density=c["gas_density"],
                    kinematic_viscosity=c["gas_viscosity"] / c["gas_density"],
                    bulk_modulus=INCOMPRESSIBLE)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank(lo=(0.0, 0.0), hi=(WIDTH, DEPTH + headroom), slip=("x-", "x+"))
    scene.block(liquid, lo=(0.0, 0.0), hi=(WIDTH, DEPTH))
    scene.bubble(gas, center=CENTER, radius=RADIUS)
    scene.gravity = (0.0, -GRAVITY)
    return scene, {"dt": dt, "source_term": "mixed", **mps.TWO_FLUID_SHIFTING}


if __name__ == "__main__":
    import sys

    from taichi_mps.cli import main

    sys.exit(main(["run", __file__, *sys.argv[1:]]))
