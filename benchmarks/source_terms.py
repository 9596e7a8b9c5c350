"""The PPE source terms on the thin film of the stress cases (stress_cases.thin_film:
two rows of water on a floor, every particle at the free surface), at three time steps
to the same time: Eq. (4)'s density term corrects a fraction of the density error each
step, so the velocity it leaves, ~ relaxation x (n* - n0)/n0 x l0 / dt, grows as dt
shrinks; Eq. (3)'s and the divergence form's do not. Prints the stress criterion
energy_excess (max (KE + PE - PE0) over the floor 1% M g l0; <= 1 passes) and the
kinetic energy at the end, in the same units (BENCHMARKS.md "The PPE source term on
the awkward starts").

    python benchmarks/source_terms.py [--until 1.0]
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from taichi_mps import stress  # noqa: E402
from taichi_mps.stress_cases import thin_film  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--until", type=float, default=1.0)
    args = ap.parse_args()
    print("| source term | dt [s] | steps | energy_excess | KE at the end / floor |")
    print("|---|---|---|---|---|")
    for source in ("standard", "mixed", "divergence"):
        for dt in (5e-4, 2.5e-4, 1.25e-4):
            setup = thin_film(False, dt=dt, source_term=source)
            setup.steps = round(args.until / dt)
            record = stress.Runner(setup).run()
            excess = stress.ke_criterion(setup, record).value
            ke = record.samples[-1]["kinetic_energy"] / setup.energy_floor
            print(f"| {source} | {dt:g} | {setup.steps} | {excess:.3g} | {ke:.3g} |", flush=True)


if __name__ == "__main__":
    main()
