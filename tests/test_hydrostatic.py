"""Hydrostatic column: the PPE must produce rho g (H - y), and the water must stay still.

Coarse (l0 = 0.02 m, H = 0.3 m) so it runs in CI. The long-window target (time-mean
probe pressure within 3% over t = 0.3-1 s, and max |u| < 0.05 sqrt(gH)) is recorded as a
strict xfail: the standard and mixed source terms both let a row-alternating (odd-even)
mode grow from the free surface and the floor, and the resulting spurious currents
(~0.12 sqrt(gH)) spoil it. The corrective matrix on the pressure gradient
(gradient_correction) halves them and meets the pressure target (1.9%), but its largest
speed is still 0.064 sqrt(gH): with it the currents scale as ~0.25 sqrt(g l0), so the
target needs about 25 rows, and this column has 15. See BENCHMARKS.md for the measured
numbers.
"""

import pytest

from taichi_mps import validation


@pytest.mark.parametrize("source_term, corrected",
                         [("standard", False), ("mixed", False), ("mixed", True)])
def test_pressure_profile_after_initial_transient(source_term, corrected, tmp_path):
    r = validation.hydrostatic(spacing=0.02, height=0.3, width=0.2, until=0.15, settle=0.05,
                               samples=20, out=tmp_path, source_term=source_term, dt=5e-4,
                               gradient_correction=corrected)
    assert r["l2_error"] < 0.03, r
    assert r["max_speed_over_sqrt_gH"] < 0.05, r
    assert (tmp_path / "hydrostatic_l0_0.02.png").stat().st_size > 0


@pytest.mark.parametrize("corrected", [
    pytest.param(False, marks=pytest.mark.xfail(
        strict=True, reason="spurious currents with the plain gradient: max |u| 0.075 sqrt(gH) "
                            "over t = 0.3-1 s (0.12 with collisions at 0.5 l0; BENCHMARKS.md)")),
    True])
def test_pressure_profile_long_window(corrected):
    """l0 = 2 cm (15 rows): with the corrected gradient max |u| is 0.043 sqrt(gH), L2 2.3%
    (0.064 sqrt(gH) with collisions at 0.5 l0, which failed; BENCHMARKS.md, "One
    distance for both")."""
    r = validation.hydrostatic(spacing=0.02, height=0.3, width=0.2, until=1.0, settle=0.3,
                               samples=40, source_term="mixed", dt=5e-4,
                               gradient_correction=corrected)
    assert r["l2_error"] < 0.03 and r["max_speed_over_sqrt_gH"] < 0.05, r


@pytest.mark.slow
def test_corrected_column_stays_still_over_the_long_window_at_5_mm():
    """At l0 = 5 mm (60 rows) the corrected gradient meets the long-window target over
    t = 0.5-1 s (the plain one: 6.5% and 0.17 sqrt(gH) there, BENCHMARKS.md)."""
    r = validation.hydrostatic(spacing=0.005, height=0.3, width=0.2, until=1.0, settle=0.5,
                               samples=50, source_term="mixed", dt=5e-4, gradient_correction=True)
    assert r["l2_error"] < 0.03 and r["max_speed_over_sqrt_gH"] < 0.05, r
