"""Command line: ``taichi-mps run SCENE`` end to end, and its handling of bad settings."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from taichi_mps import cli
from taichi_mps.numerics import Numerics
from taichi_mps.output import STATS_COLUMNS
from taichi_mps.particles import Kind

ROOT = Path(__file__).resolve().parents[1]
SCENE = "scenes/dam_break.py"
UNTIL, EVERY, RESOLUTION = 0.01, 0.005, 8


@pytest.fixture
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def run(out, *settings):
    args = ["run", SCENE, "--until", str(UNTIL), "--every", str(EVERY), "--out", str(out),
            "--no-progress"]
    for s in settings:
        args += ["--set", s]
    return cli.main(args)


def test_run_dam_break(at_root, tmp_path, capsys):
    assert run(tmp_path, f"resolution={RESOLUTION}") == 0
    module = cli.load_scene_module(ROOT / SCENE)
    _, numerics = module.build(**{**module.PARAMETERS, "resolution": RESOLUTION})
    dt = numerics["dt"]
    steps = math.ceil(UNTIL / dt - 1e-9)
    frames = 1 + int(steps * dt / EVERY + 1e-9)

    with open(tmp_path / "stats.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    assert reader.fieldnames == STATS_COLUMNS
    assert len(rows) == steps
    assert float(rows[0]["dt"]) == pytest.approx(dt)
    assert sorted(p.name for p in tmp_path.glob("frame_*.png")) == [
        f"frame_{k:05d}.png" for k in range(frames)
    ]
    assert len(list(tmp_path.glob("snapshot_*.npz"))) == frames
    videos = [p for p in (tmp_path / "video.mp4", tmp_path / "video.gif") if p.exists()]
    assert len(videos) == 1 and videos[0].stat().st_size > 0
    assert not (tmp_path / "failure.txt").exists()

    # --set resolution took effect: the column is RESOLUTION x 2 RESOLUTION particles
    snap = np.load(tmp_path / "snapshot_00000.npz")
    assert np.sum(snap["kind"] == Kind.FLUID) == 2 * RESOLUTION**2
    assert int(rows[0]["fluid_particles"]) == 2 * RESOLUTION**2
    printed = capsys.readouterr().out
    assert "done:" in printed and f"{steps} steps" in printed


def test_unknown_setting_lists_the_known_ones(at_root, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as info:
        run(out, "nonsense=1")
    message = str(info.value.code)
    assert "nonsense" in message
    module = cli.load_scene_module(ROOT / SCENE)
    for known in [*module.PARAMETERS, "dt", *Numerics.names()]:
        assert known in message, known
    assert not out.exists()


def test_set_without_equals_sign(at_root, tmp_path):
    with pytest.raises(SystemExit, match="key=value"):
        run(tmp_path / "out", "resolution")


@pytest.mark.parametrize("setting, named", [("tolerance=0", "tolerance"),
                                            ("resolution=3", "resolution")])
def test_invalid_setting_fails_before_any_step(at_root, tmp_path, capsys, setting, named):
    out = tmp_path / "out"
    assert run(out, setting) == 2
    assert named in capsys.readouterr().err
    assert not out.exists()  # nothing ran, nothing written


@pytest.mark.parametrize("option, value", [("--until", "-1"), ("--every", "0")])
def test_a_bad_time_fails_before_the_scene_is_built(at_root, tmp_path, capsys, option, value):
    out = tmp_path / "out"
    code = cli.main(["run", SCENE, option, value, "--out", str(out), "--no-progress"])
    assert code == 2
    err = capsys.readouterr()
    assert f"{option[2:]} must be a time > 0 s" in err.err and "particles" not in err.out
    assert not out.exists()


def test_a_scene_script_needs_only_build(tmp_path, capsys):
    script = tmp_path / "still_water.py"
    script.write_text(
        "import taichi_mps as mps\n\n\n"
        "def build():\n"
        "    scene = mps.Scene(dim=2, spacing=0.02)\n"
        "    water = mps.Fluid('water', density=1000.0, kinematic_viscosity=1e-6)\n"
        "    scene.tank(lo=(0, 0), hi=(0.2, 0.2))\n"
        "    scene.block(water, lo=(0, 0), hi=(0.2, 0.1))\n"
        "    scene.gravity = (0.0, -9.81)\n"
        "    return scene, {'dt': 1e-3}\n")
    out = tmp_path / "out"
    assert cli.main(["run", str(script), "--until", "0.005", "--out", str(out), "--no-progress",
                     "--no-video", "--no-vtu"]) == 0
    assert (out / "frame_00001.png").is_file()
    script.write_text(script.read_text().replace("return scene, {'dt': 1e-3}", "return scene"))
    assert cli.main(["run", str(script), "--out", str(out)]) == 2
    assert "must return (scene, numerics)" in capsys.readouterr().err


@pytest.mark.parametrize("args, named", [(["laplace", "--resolutions", "0"], "cells (R / l0)"),
                                         (["laplace", "--set", "dim=4"], "dim"),
                                         (["hysing", "--set", "case=7"], "case")])
def test_validate_with_a_bad_setting_names_it(tmp_path, capsys, args, named):
    out = tmp_path / "out"
    assert cli.main(["validate", *args, "--out", str(out)]) == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_missing_scene_script(tmp_path):
    with pytest.raises(SystemExit, match="not found"):
        cli.main(["run", str(tmp_path / "no_such_scene.py"), "--out", str(tmp_path)])
