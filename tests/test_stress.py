"""Short versions of the stress cases (taichi_mps/stress_cases.py): every criterion must
pass, except the known failures (stress_cases.KNOWN_FAILURES), which must still fail
(strict: a fix shows up here and the entry is then removed). Long versions:
``taichi-mps stress --long``."""

import functools
import json

import pytest

from taichi_mps import stress, stress_report
from taichi_mps.stress_cases import CASES, KNOWN_FAILURES


@functools.lru_cache(maxsize=None)
def short(name):
    return stress.run_case(name, long=False)


@pytest.mark.parametrize("case", list(CASES))
def test_short_case_meets_its_criteria(case):
    result = short(case)
    assert result.criteria, case
    failed = [f"{c.name} = {c.value:.4g} (bound {c.bound_text()}) {c.note}"
              for c in result.criteria if not c.passed and (case, c.name) not in KNOWN_FAILURES]
    assert not failed, failed


@pytest.mark.parametrize("case, criterion", list(KNOWN_FAILURES))
def test_known_failure_still_fails(case, criterion):
    c = short(case).criterion(criterion)
    assert not c.passed, f"{case}: {criterion} now passes ({c.value:.4g}); remove it from KNOWN_FAILURES"


def test_the_table_marks_a_known_failure_as_known():
    known = stress.Criterion("energy_excess", 66.9, 1.0)
    other = stress.Criterion("through_wall", 1.0, 0.0)
    rows = stress_report.table([stress.Result("overlapping_closer", False, 400, 0.2, 1.0,
                                              [known, other])]).splitlines()
    assert "FAIL (known)" in rows[1] and "energy_excess" in rows[1]
    assert rows[2].split()[-1] == "FAIL" and "through_wall" in rows[2]
    assert "**FAIL (known)** energy_excess" in stress_report.markdown(
        [stress.Result("overlapping_closer", False, 400, 0.2, 1.0, [known])])


def test_runs_beyond_a_limit_stop_naming_it():
    viscous = short("dt_beyond_viscous")
    assert "viscous limit" in viscous.error and viscous.steps == 0
    courant = short("dt_beyond_courant")
    assert "Courant number" in courant.error and "exceeds the limit 0.4" in courant.error
    assert courant.steps > 0   # it ran until the speed made the step too large
    shown = float(courant.error.split("Courant number ")[1].split(" ")[0])
    assert shown > 0.4, courant.error   # printed with the digits that show it is over
    # an explosion at the first step (Eq. (4)'s, of 0.2 l0 pairs) names the Courant
    # number too, not only the escape
    closer = stress.run_case("overlapping_closer", source_term="standard")
    assert closer.steps == 0 and "Courant number" in closer.error


def test_dam_break_records_the_impact():
    result = short("dam_break")
    peak = result.criterion("impact_peak")
    assert 1.0 < peak.value < 20.0, peak   # rho g 2a units: an impact, not a blow-up
    assert result.criterion("through_wall").value == 0


def test_stress_command_writes_table_results_and_frames(tmp_path, capsys):
    code = stress_report.main(["dt_beyond_viscous", "single_particle"], out=tmp_path)
    assert code == 0
    printed = capsys.readouterr().out
    assert "single_particle" in printed and "free_fall_error" in printed
    doc = json.loads((tmp_path / "results.json").read_text())
    assert [c["case"] for c in doc["cases"]] == ["dt_beyond_viscous", "single_particle"]
    rows = (tmp_path / "results.csv").read_text().splitlines()
    assert rows[0].startswith("case,version,steps") and len(rows) > 5
    assert "| single_particle | 500 |" in (tmp_path / "results.md").read_text()
    assert (tmp_path / "single_particle.png").stat().st_size > 0
    assert (tmp_path / "single_particle_series.csv").read_text().startswith("y\n")
    assert (tmp_path / "single_particle_steps.csv").read_text().count("\n") == 501


def test_a_full_tank_has_no_free_surface_unless_asked_and_then_warns():
    """free_surface=None (the default) turns the detection off in a tank the fluid fills,
    with no warning, and leaves it on where there is headroom; forced on by the number
    density alone in the full tank, it warns."""
    import warnings

    import taichi_mps as mps
    from taichi_mps.stress_cases import _tank

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert mps.Simulation(_tank(0.1, 0.1, 0.1, 0.01), dt=1e-3).numerics.free_surface is False
        assert mps.Simulation(_tank(0.1, 0.1, 0.08, 0.01), dt=1e-3).numerics.free_surface is True
        # the arrangement test keeps a full tank free of surface rows: no warning either
        mps.Simulation(_tank(0.1, 0.1, 0.1, 0.01), dt=1e-3, free_surface=True,
                       surface_asymmetry=0.5)
    with pytest.warns(UserWarning, match="leave free_surface at None"):
        mps.Simulation(_tank(0.1, 0.1, 0.1, 0.01), dt=1e-3, free_surface=True)


def test_unknown_case_is_rejected():
    with pytest.raises(ValueError, match="stress case"):
        stress.run_case("no_such_case")


@pytest.mark.parametrize("case", ["thin_film", "overlapping_start_standard", "dt_near_courant",
                                  "bubble_near_wall"])
def test_numerics_set_for_the_run_reach_every_kind_of_case(case):
    """``taichi-mps stress --set``: a numerics setting overrides the case's own (the
    ``_standard`` case's source) and its scene's (the dam break's), in built and scene cases
    and the two-fluid ones alike."""
    setup = CASES[case](False, source_term="divergence", tolerance=3e-5)
    assert (setup.sim.numerics.source_term, setup.sim.numerics.tolerance) == ("divergence", 3e-5)


def test_stress_command_rejects_a_bad_setting_before_running(capsys):
    from taichi_mps.cli import main

    assert main(["stress", "thin_film", "--set", "relaxation=5"]) == 2
    assert "relaxation must be a number in [0.01, 1.0]" in capsys.readouterr().err
    assert main(["stress", "thin_film", "--set", "dt=1e-3"]) == 2


def test_a_start_that_does_not_explode_is_judged_as_any_run():
    """overlapping_closer expects the Eq. (4) explosion to stop naming the Courant limit;
    a source that separates the pairs without one gets the usual criteria instead."""
    result = stress.run_case("overlapping_closer", source_term="divergence")
    assert not result.error and result.steps == 400
    names = [c.name for c in result.criteria]
    assert "stops_naming_limit" not in names
    assert {"energy_excess", "min_distance_end", "through_wall"} <= set(names)
