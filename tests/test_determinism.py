"""Every neighbour sum is a per-particle gather in list order and every reduction runs in
a serialized loop, so two runs of the same scene agree bitwise, even on 2 threads."""

import numpy as np

from taichi_mps.cli import load_scene_module, make_simulation
from taichi_mps.validation import SCENES


def test_two_runs_are_bitwise_identical():
    module = load_scene_module(SCENES / "dam_break.py")
    states = []
    for _ in range(2):
        sim = make_simulation(module, ["resolution=8"])
        sim.advance(150)
        states.append(sim.state())
    for key in ("position", "velocity", "pressure"):
        assert np.array_equal(states[0][key], states[1][key]), key
    assert np.abs(states[0]["velocity"]).max() > 0.1   # the column has started to collapse
