"""Accuracy against time (``taichi-mps study``): the Pareto front, the reference direct
solve, a tiny sweep end to end, the cost fit, and the presets of ``taichi-mps run``."""

import csv
from pathlib import Path

import numpy as np
import pytest

from taichi_mps import cli, presets, study
from taichi_mps.scaling import fit_power_law
from taichi_mps.validation import SCENES, _simulation

ROOT = Path(__file__).resolve().parents[1]


def test_pareto_front_keeps_the_points_nothing_beats():
    costs = [1.0, 2.0, 3.0, 2.5, 4.0, np.nan, 0.5]
    errors = [0.5, 0.2, 0.1, 0.3, 0.1, 0.01, np.nan]
    front = study.pareto_front(costs, errors)
    assert front == [0, 1, 2]   # 3 is beaten by 1, 4 ties 2 on error at more cost, NaNs never
    picks = study.choose_points(front, costs, errors)
    assert picks["fast"] == 0 and picks["accurate"] == 2
    assert picks["balanced"] == 1   # 0.2 is nearest to sqrt(0.5 x 0.1) = 0.22
    assert study.pareto_front([], []) == []


def test_direct_solve_agrees_with_cg():
    states = {}
    for solver, tol in (("cg", 1e-12), ("direct", 1e-4)):
        _, sim = _simulation("dam_break.py", {"resolution": 8, "solver": solver, "tolerance": tol})
        sim.advance(15)
        assert sim.last["ppe_residual"] < 1e-11
        states[solver] = sim.state()
    p_cg, p_direct = states["cg"]["pressure"], states["direct"]["pressure"]
    assert np.abs(p_cg - p_direct).max() < 1e-8 * np.abs(p_cg).max()
    assert np.abs(states["cg"]["position"] - states["direct"]["position"]).max() < 1e-12


def test_tiny_study_writes_csv_table_and_plot(tmp_path):
    case = study.CASES["hydrostatic"]()
    case.baseline = {"spacing": 0.05, "until": 0.03, "settle": 0.02, "samples": 4, "dt": 5e-4}
    case.variants = [study.Variant("tolerance", "1e-3", {"tolerance": 1e-3})]
    result = study.run_study(case, out=tmp_path, command="test")
    rows = list(csv.DictReader(open(result["paths"]["csv"])))
    assert [r["setting"] for r in rows] == ["baseline", "1e-3", "baseline (repeat)"]
    assert all(r["status"] == "ok" and float(r["error"]) > 0 for r in rows)
    assert rows[0]["error"] == rows[2]["error"]   # the repeat differs in its timing only
    table = result["paths"]["md"].read_text()
    assert "| baseline | baseline |" in table and "f64" in table and "not a full factorial" in table
    assert result["paths"]["png"].stat().st_size > 0
    assert result["picks"]["fast"] in result["front"]
    result["paths"]["png"].unlink()
    assert study.replot(case, tmp_path).stat().st_size > 0   # from the CSV, no runs
    with pytest.raises(ValueError, match="replot needs"):
        study.replot(case, tmp_path / "empty")


def test_study_rejects_an_unknown_knob():
    with pytest.raises(ValueError, match="knobs for hydrostatic must be among"):
        study.select_variants(study.CASES["hydrostatic"](), ["precision"])


def test_power_law_fit():
    n = np.array([500.0, 2000.0, 8000.0])
    b, a = fit_power_law(n, 3.0 * n**1.5)
    assert b == pytest.approx(1.5) and a == pytest.approx(3.0)


def test_preset_sets_numerics_and_scene_and_set_overrides_it():
    module = cli.load_scene_module(SCENES / "dam_break.py")
    fast = presets.preset("fast", "dam_break")
    assert fast["resolution"] == presets.SCENE_PRESETS["dam_break"]["fast"]["resolution"]
    sim = cli.make_simulation(module, cli.preset_settings("fast", "scenes/dam_break.py"))
    assert sim.numerics.tolerance == fast["tolerance"] and sim.numerics.solver == fast["solver"]
    assert sim.spacing == pytest.approx(0.146 / fast["resolution"])
    sim = cli.make_simulation(module, cli.preset_settings("accurate", "scenes/dam_break.py")
                              + ["resolution=6", "tolerance=1e-5"])
    assert sim.numerics.tolerance == 1e-5 and sim.spacing == pytest.approx(0.146 / 6)
    assert presets.preset("balanced", "bubble_rise") == presets.PRESETS["balanced"]
    assert set(presets.PRESETS) == {"fast", "balanced", "accurate"}
    assert all(presets.DERIVATION[name] for name in presets.PRESETS)


def test_balanced_dam_break_runs_the_whole_scene():
    """The study's window ends at t = 0.25 s; the scene runs to 1 s, where a fixed dt at
    the Courant limit of the Ritter speed stopped (t = 0.264 s: the surge outruns it).
    The preset's adaptive steps hold the Courant number instead."""
    module = cli.load_scene_module(SCENES / "dam_break.py")
    sim = cli.make_simulation(module, cli.preset_settings("balanced", "scenes/dam_break.py"))
    fixed_steps = sim.steps_until(module.RUN["until"])
    summary = sim.run(until=module.RUN["until"])
    assert sim.time == pytest.approx(module.RUN["until"], abs=1e-12)
    assert summary["steps"] > fixed_steps and sim.last["courant"] < sim.numerics.courant_limit


def test_bad_preset_names_the_allowed_ones(monkeypatch, capsys):
    with pytest.raises(ValueError, match=r"preset must be one of \['accurate', 'balanced', 'fast'\]"):
        presets.preset("turbo")
    monkeypatch.chdir(ROOT)
    assert cli.main(["run", "scenes/dam_break.py", "--preset", "turbo", "--no-progress"]) == 2
    assert "preset must be one of ['accurate', 'balanced', 'fast'], got 'turbo'" in capsys.readouterr().err


def test_a_run_that_fails_is_listed_and_the_others_kept():
    """A setting a case cannot take (here a spacing the tank is not a whole number of) is a
    row with its error, not the end of the study and of the runs before it."""
    def measure(settings, reference=None):
        if settings["spacing"] > 1.0:
            raise ValueError("spacing must divide the tank")
        return {"error": 0.1, "wall_seconds": 1.0, "steps_per_s": 1.0, "ppe_iterations": 1,
                "particles": 1}

    case = study.Case("toy", "error", {"spacing": 0.5}, [], measure)
    bad = study._run_one(case, study.Variant("resolution", "too coarse", {"spacing": 2.0}), None)
    assert bad["status"].startswith("failed: ValueError") and np.isnan(bad["error"])
    good = study._run_one(case, study.Variant("baseline", "baseline", {}), None)
    assert good["status"] == "ok" and good["error"] == 0.1


def test_a_bubble_run_that_stops_early_is_a_stopped_row(monkeypatch):
    """bubble_rise keeps a run that hit a limit and says so; the study lists it as stopped
    (an earlier version raised a malformed SimulationError there)."""
    from taichi_mps import validation_bubbles

    def stopped(**settings):
        return {"stopped_by": "error: step 242: Courant number 65.1", "wall_seconds": 1.0,
                "steps_per_s": 240.0, "ppe_iterations": 50.0, "particles": 8352}

    monkeypatch.setattr(validation_bubbles, "bubble_rise", stopped)
    case = study.CASES["bubble_rise"]()
    row = study._run_one(case, case.variants[0], {"terminal_velocity": 0.17})
    assert row["status"] == "stopped: error: step 242: Courant number 65.1"
    assert np.isnan(row["error"]) and row["wall_seconds"] == 1.0
