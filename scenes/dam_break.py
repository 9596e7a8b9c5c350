"""Dam break (Koshizuka & Oka 1996; Martin & Moyce 1952): a water column a wide and 2a
high collapses in a tank 4a wide. ``resolution`` is the column width in particles."""

import taichi_mps as mps

PARAMETERS = {"a": 0.146, "resolution": 20, "courant": 0.2, "source_term": "standard",
              "wall_layers": 4}
RUN = {"until": 1.0, "every": 0.02, "color": "speed", "color_range": (0.0, 3.0)}


def build(a=0.146, resolution=20, courant=0.2, source_term="standard", wall_layers=4):
    if not (isinstance(resolution, int) and resolution >= 4):
        raise ValueError(f"resolution must be an integer >= 4 particles, got {resolution!r}")
    l0 = a / resolution
    water = mps.Fluid("water", density=1000.0, kinematic_viscosity=1.0e-6)
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank(lo=(0.0, 0.0), hi=(4 * a, 3 * a), wall_layers=wall_layers)
    scene.block(water, lo=(0.0, 0.0), hi=(a, 2 * a))
    scene.gravity = (0.0, -9.81)
    # dt from the Courant number at the Ritter front speed 2 sqrt(g 2a), a bound on the
    # surge speed of an ideal dam break.
    u_ref = 2.0 * (9.81 * 2 * a) ** 0.5
    return scene, {"dt": courant * l0 / u_ref, "source_term": source_term}


if __name__ == "__main__":
    import sys

    from taichi_mps.cli import main

    sys.exit(main(["run", __file__, *sys.argv[1:]]))
