"""A single bubble rising in stagnant liquid: the paper's two-phase case (Table 1,
Sec. 3.1, Fig. 1-2), 2D.

Domain 0.036 m x 0.048 m of liquid (a free surface on top, 6 mm of headroom: the
liquid's volume grows ~2% per 0.1 s as its lattice disorders, and with 4 spacings of
headroom it reached the lid at t ~ 0.1 s, closing the tank; BENCHMARKS.md),
gas rho_g = 1.25 kg/m^3, nu_g = 1.44e-5 m^2/s, the bubble starting at rest 10 mm above
the floor (higher for the large sphere-cap bubble). The paper does not give the bubble
diameter: each case takes the Eotvos number below, inside its region of the Grace
diagram (Clift, Grace & Weber 1978) at the case's Morton number M, and
d = sqrt(Eo sigma / (g (rho_l - rho_g))):

    case         rho_l   nu_l     sigma     M         Eo   d
    ellipsoidal  71.25   5.75e-6  10.66e-3  3.15e-9   3    6.8 mm
    sphere       71.25   1.00e-4  10.0e-3   3.49e-4   0.8  3.4 mm
    sphere-cap   101.25  3.00e-4  3.0e-3    3.02      45   11.7 mm

The paper's resolution is l0 = 2e-4 m, dt = 1e-5 s (~43 000 particles).
``gas_density`` changes the density ratio (stability cases); ``width`` and ``depth`` the
liquid's extent (the paper's 36 x 48 mm: its ellipsoidal bubble is still accelerating
when it nears the surface, so a deeper tank is how to see a terminal rise).

Eq. (3)'s density term restores n0 over a fixed time, RELAXATION_TIME, not over a fixed
number of steps. The paper's gamma = 0.003 per step is a time of 4.7 ms at its dt = 1e-5
s but 47 ms at 1e-4 s. At l0 = 4e-4 m, the coarse bubble broke up at dt = 1e-5 s with
gamma per step (199 particles shed, against 20 at 1e-4 s). With the time fixed (at 46.7 ms),
its rise velocity stayed within 2% from dt = 1e-4 to 1e-5 s (BENCHMARKS.md). The value chosen
is what gamma = 0.003 gives at dt = 4e-5 s. That dt is the one at which the README's l0 =
2.5e-4 m runs were made, so those runs stand. ``--set mixed_relaxation_time=0`` goes back
to gamma per step.

Collisions act on pairs closer than 0.9 l0, the default (why: effects/collision.py);
``--set collision_distance=0.5`` gives the textbook's 0.5 l0.

Particle shifting is on, as in scenes/hysing_bubble.py (A = 2 with Lind et al.'s
anti-pairing term, R = 0.2; effects/shifting.py). It is not the paper's. Without it the
liquid lines up into lanes with gaps between them where it flows past the bubble, and
grows as it disorders: by t = 0.1 s its top rose 1.44% of the depth at l0 = 2.5e-4 m
(0.32% shifted), and the sphere-cap bubble was a pointed, skirted cap with liquid
channels inside; under two merging bubbles (taichi_mps/stress_bubbles.py) the lanes
opened a gap and pinched two gas particles off the merged bubble's rear. Shifted, the
bubbles rise 1-23% slower (BENCHMARKS.md, "Shifting in the two-fluid scenes").
``--set shifting=0`` switches it off.

The validation (``taichi-mps validate bubble_rise``) compares each case with Tomiyama et
al.'s 3D drag, and where a 2D theory exists with it, on the run's own shape: the cap's
nose radius (Davies & Taylor's balance on a cylinder), the ellipsoidal bubble's aspect
ratio (Tomiyama et al. 2002's on an elliptic cylinder), the sphere's low-Re drag of a
round cylinder (taichi_mps/correlations.py).
"""

import math

import taichi_mps as mps

CASES = {
    "ellipsoidal": {"liquid_density": 71.25, "liquid_viscosity": 5.75e-6,
                    "surface_tension": 10.66e-3, "eotvos": 3.0},
    "sphere": {"liquid_density": 71.25, "liquid_viscosity": 1.0e-4,
               "surface_tension": 10.0e-3, "eotvos": 0.8},
    "sphere-cap": {"liquid_density": 101.25, "liquid_viscosity": 3.0e-4,
                   "surface_tension": 3.0e-3, "eotvos": 45.0},
}
GAS_DENSITY, GAS_VISCOSITY = 1.25, 1.44e-5
# s, (2 - beta) dt / gamma at dt = 4e-5 s: 18.7 ms
RELAXATION_TIME = (2.0 - mps.Numerics.mixed_beta) * 4.0e-5 / mps.Numerics.mixed_gamma
WIDTH, DEPTH = 0.036, 0.048

PARAMETERS = {"case": "ellipsoidal", "spacing": 2.0e-4, "dt": 1.0e-5,
              "gas_density": GAS_DENSITY, "diameter": None, "center_height": None,
              "wall_layers": 4, "headroom": DEPTH / 8, "width": WIDTH, "depth": DEPTH}
RUN = {"until": 0.2, "every": 0.005, "color": "kind"}


def bubble_diameter(case: str, gas_density: float = GAS_DENSITY) -> float:
    c = CASES[case]
    return math.sqrt(c["eotvos"] * c["surface_tension"]
                     / (9.81 * (c["liquid_density"] - gas_density)))


def build(case="ellipsoidal", spacing=2.0e-4, dt=1.0e-5, gas_density=GAS_DENSITY,
          diameter=None, center_height=None, wall_layers=4, headroom=DEPTH / 8, width=WIDTH,
          depth=DEPTH):
    if case not in CASES:
        raise ValueError(f"case must be one of {sorted(CASES)}, got {case!r}")
    d = diameter or bubble_diameter(case, gas_density)
    if not width >= 2.0 * d:
        raise ValueError(f"width must be at least twice the bubble's diameter ({2 * d:g} m), "
                         f"got {width!r}")
    y0 = center_height or max(0.010, 0.5 * d + 0.004)
    if not depth >= y0 + 2.0 * d:   # room to rise: the run stops d/2 below the surface
        raise ValueError(f"depth must be at least the bubble's centre height + 2 diameters "
                         f"({y0 + 2 * d:g} m), got {depth!r}")
    if not headroom >= spacing:
        raise ValueError(f"headroom must be at least one spacing ({spacing:g} m), got {headroom!r}")
    c = CASES[case]
    liquid = mps.Fluid("liquid", density=c["liquid_density"],
                       kinematic_viscosity=c["liquid_viscosity"],
                       surface_tension=c["surface_tension"])
    gas = mps.Fluid("gas", density=gas_density, kinematic_viscosity=GAS_VISCOSITY)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank(lo=(0.0, 0.0), hi=(width, depth + headroom), wall_layers=wall_layers)
    scene.block(liquid, lo=(0.0, 0.0), hi=(width, depth))
    scene.bubble(gas, center=(0.5 * width, y0), radius=0.5 * d)
    scene.gravity = (0.0, -9.81)
    return scene, {"dt": dt, "source_term": "mixed", "mixed_relaxation_time": RELAXATION_TIME,
                   **mps.TWO_FLUID_SHIFTING}


if __name__ == "__main__":
    import sys

    from taichi_mps.cli import main

    sys.exit(main(["run", __file__, *sys.argv[1:]]))
