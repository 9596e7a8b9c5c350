"""Eq. (3)'s density term: a share per step (mixed_gamma) or a rate in time
(mixed_relaxation_time), through the source's own Taichi function."""

from types import SimpleNamespace

import pytest
import taichi as ti

import taichi_mps as mps
from taichi_mps.numerics import Numerics
from taichi_mps.pressure.source import MixedSource

N0 = 6.5397   # 2D lattice, re = 2.1 l0


@ti.kernel
def _resting_source(source: ti.template(), n: ti.f64, dt: ti.f64) -> ti.f64:
    # a particle at rest at density n: n* = n^k = n^{k-1}, only the density term is left
    return source.value(0, n, n, 0.0, dt, 0)   # the reading at re_number_density


def _source(**numerics):
    return MixedSource(SimpleNamespace(capacity=1), SimpleNamespace(n0=N0),
                       Numerics().replace(source_term="mixed", **numerics))


def test_relaxation_time_makes_the_density_term_a_rate():
    n, dt = 1.02 * N0, 1e-4
    per_step = _source()
    # a share per step: S dt^2 is the same at every dt, so the rate S dt doubles as dt halves
    assert _resting_source(per_step, n, dt) * dt**2 == pytest.approx(
        _resting_source(_source(), n, dt / 2) * (dt / 2) ** 2, rel=1e-12)
    # a rate: S dt = (n - n0) / (n0 tau) at every dt
    tau = 0.05
    for step in (dt, dt / 2, dt / 10):
        s = _resting_source(_source(mixed_relaxation_time=tau), n, step)
        assert s * step == pytest.approx((n - N0) / (N0 * tau), rel=1e-12)
    # the same tau as the default's gamma at dt: the same source there
    beta, gamma = Numerics.mixed_beta, Numerics.mixed_gamma
    same = _source(mixed_relaxation_time=(2 - beta) * dt / gamma)
    assert _resting_source(same, n, dt) == pytest.approx(_resting_source(per_step, n, dt), rel=1e-12)


def test_a_relaxation_time_too_short_for_the_step_is_refused():
    scene = mps.Scene(dim=2, spacing=0.01)
    scene.tank(lo=(0.0, 0.0), hi=(0.1, 0.1))
    scene.block(mps.Fluid("water", density=1000.0, kinematic_viscosity=1e-6),
                lo=(0.0, 0.0), hi=(0.1, 0.05))
    with pytest.raises(ValueError, match="mixed_relaxation_time must be at least"):
        mps.Simulation(scene, dt=1e-3, source_term="mixed", mixed_relaxation_time=1e-3)


def test_the_bubble_rise_scene_keeps_its_l0_2_5e_4_runs_and_fixes_the_time():
    """scenes/bubble_rise.py sets the time the paper's gamma gives at dt = 4e-5 s, the
    step of the README's l0 = 2.5e-4 m runs: the same source there, the same rate at the
    paper's dt = 1e-5 s."""
    from pathlib import Path

    from taichi_mps.cli import load_scene_module

    module = load_scene_module(Path(__file__).parents[1] / "scenes" / "bubble_rise.py")
    _, numerics = module.build(spacing=1e-3, dt=1e-5)
    source = _source(mixed_relaxation_time=numerics["mixed_relaxation_time"])
    n = 1.02 * N0
    assert _resting_source(source, n, 4e-5) == pytest.approx(
        _resting_source(_source(), n, 4e-5), rel=1e-12)
    assert _resting_source(source, n, 1e-5) * 1e-5 == pytest.approx(
        _resting_source(source, n, 4e-5) * 4e-5, rel=1e-12)
