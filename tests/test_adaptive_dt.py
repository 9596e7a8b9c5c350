"""Courant-based adaptive time stepping (numerics.adaptive_courant): each step's dt puts
the fastest particle at the target Courant number, capped by the scene's dt."""

import csv

import numpy as np
import pytest
from test_safety import DT as CAP  # the scene's dt: here the adaptive steps' cap
from test_safety import dam  # a small water column collapsing under gravity

import taichi_mps as mps


@pytest.mark.parametrize("settings, match", [
    ({"adaptive_courant": 0.4}, "adaptive_courant must be below courant_limit = 0.4"),
    ({"adaptive_courant": -0.1}, r"adaptive_courant must be a number in \[0.0, 1.0\]"),
])
def test_bad_adaptive_settings_name_the_parameter(settings, match):
    with pytest.raises(ValueError, match=match):
        dam(**settings)


@pytest.mark.parametrize("source_term", ["standard", "mixed"])
def test_adaptive_steps_hold_their_courant_number_and_end_on_time(source_term, tmp_path):
    sim = dam(adaptive_courant=0.1, source_term=source_term)
    summary = sim.run(until=0.3, every=0.1, out=tmp_path, video=False)
    assert sim.time == pytest.approx(0.3, abs=1e-12)
    assert summary["frames"] == 4                     # t = 0, 0.1, 0.2, 0.3 s, on time
    times = [float(np.load(p)["time"]) for p in sorted(tmp_path.glob("snapshot_*.npz"))]
    assert times == pytest.approx([0.0, 0.1, 0.2, 0.3], abs=1e-12)
    with open(tmp_path / "stats.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == summary["steps"] == sim.step_count
    dt = np.array([float(r["dt"]) for r in rows])
    courant = np.array([float(r["courant"]) for r in rows])
    assert dt.max() <= CAP and dt[0] == CAP            # at rest: the cap
    assert dt[:-1].min() < 0.5 * CAP                   # the collapse: smaller steps
    # each dt is set from the speed the step starts at, so the step's own speed (after
    # gravity and the pressure) may exceed the target a little, not by half
    assert courant.max() < 1.5 * 0.1, courant.max()
    # in the fast phase the steps do sit at the target
    fast = dt[:-1] < CAP
    assert np.median(courant[:-1][fast]) == pytest.approx(0.1, rel=0.1)


def test_without_it_every_step_is_the_scenes():
    sim = dam()
    for _ in range(5):
        sim.step()
    assert sim.last["dt"] == CAP and sim.time == pytest.approx(5 * CAP)


def test_an_adaptive_run_resumes_bitwise_identical(tmp_path):
    """The step after a resume is set from the restored speeds, as it would have been."""
    whole = dam(adaptive_courant=0.1)
    whole.run(until=0.15, every=0.05, out=tmp_path / "whole", video=False)
    dam(adaptive_courant=0.1).run(until=0.1, every=0.05, out=tmp_path / "parts", video=False)
    resumed = dam(adaptive_courant=0.1)
    resumed.run(until=0.15, every=0.05, out=tmp_path / "parts", video=False, resume=True)
    with open(tmp_path / "parts" / "stats.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    first_resumed = next(r for r in rows if float(r["t"]) > 0.1 + 1e-12)
    assert float(first_resumed["dt"]) < 0.5 * CAP   # resumed in the collapse, at adaptive steps
    assert resumed.step_count == whole.step_count and resumed.time == whole.time
    a, b = whole.state(), resumed.state()
    for key in ("position", "velocity", "pressure"):
        assert np.array_equal(a[key], b[key]), key


def test_a_step_that_breaks_the_limit_is_taken_again_with_a_smaller_dt():
    """A target 3% under the limit: within a step the collapse's speeds grow past the
    limit now and then (13 times in 656 steps, measured); such a step is redone from its
    start with the dt its own speeds call for, so the run never stops."""
    sim = dam(adaptive_courant=0.058, courant_limit=0.06)
    while sim.time < 0.3 - 1e-12:
        last = sim.step(0.3)
        assert last["courant"] <= 0.06
    assert sim.steps_retaken > 0
    explicit = next(name for name in sim.kernels if name.startswith("explicit"))
    assert sim.kernels[explicit] == sim.step_count + sim.steps_retaken
    with pytest.raises(mps.SimulationError, match="Courant number"):
        fixed = dam(courant_limit=0.06)             # without it the same limit stops the run
        while fixed.time < 0.3 - 1e-12:
            fixed.step()
