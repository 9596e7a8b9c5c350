"""Dam break (a = 0.146 m, column a x 2a, tank 4a): stable through the wall impact,
the surge front bounded by the ideal (Ritter) front and the measured one, and converging
with resolution."""

import numpy as np
import pytest

from taichi_mps import validation


@pytest.fixture(scope="module")
def fronts():
    return {r: validation.dam_break_front(r, until=1.0, samples=60) for r in (8, 12)}


def test_runs_stable_through_the_impact_to_one_second(fronts):
    for r in fronts.values():
        assert r["t"][-1] == pytest.approx(1.0, abs=r["dt"])
        assert np.all(np.isfinite(r["Z"]))
        assert r["Z"].max() <= 4.0 + 0.5 / r["resolution"] + 1e-9   # never through the far wall


def test_front_slower_than_the_ideal_dam_break(fronts):
    # Ritter's inviscid shallow-water front moves at 2 sqrt(g 2a): Z <= 1 + 2 T.
    for r in fronts.values():
        slack = 1.0 / r["resolution"]   # one particle spacing
        assert np.all(r["Z"] <= 1.0 + 2.0 * r["T"] + slack)


def test_front_reaches_the_far_wall_and_converges(fronts):
    coarse, fine = fronts[8], fronts[12]
    for r in (coarse, fine):
        assert r["Z"][-1] > 3.9
    T = np.linspace(0.3, 2.5, 12)
    dz = np.abs(np.interp(T, coarse["T"], coarse["Z"]) - np.interp(T, fine["T"], fine["Z"]))
    assert dz.max() < 0.15, dz


def test_front_never_trails_the_measured_one(fronts):
    """Koshizuka & Oka's measured front (validation.MEASURED_FRONT) had a gate to lift and
    a floor's friction; the simulated column starts free, so its front may lead but not
    trail it by more than the reading's grain, one spacing."""
    for r in fronts.values():
        m = validation.front_against_measured(r)
        assert len(m["T"]) == len(validation.MEASURED_FRONT)
        assert m["dZ"].min() > -1.0 / r["resolution"], m["dZ"]
