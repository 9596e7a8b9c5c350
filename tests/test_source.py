"""Eq. (3)'s density term: a share per step (mixed_gamma) or a rate in time
(mixed_relaxation_time); its second difference at steps of changing length; through the
source's own Taichi function."""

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


@ti.kernel
def _moving_source(source: ti.template(), n_star: ti.f64, n_start: ti.f64, dt: ti.f64) -> ti.f64:
    return source.value(0, n_star, n_start, 0.0, dt, 0)


def test_steps_of_changing_length_see_a_steady_rate_as_steady():
    """Eq. (3)'s first term is the change of the density's rate over the step: zero for a
    density changing at a steady rate, whatever the steps, and in a step taken again
    (at another dt) as in the first try."""
    beta, gamma = Numerics.mixed_beta, Numerics.mixed_gamma
    rate, n1, dt1 = -0.5 * N0, 1.02 * N0, 1e-4   # dn/dt [1/s]; n^{k-1}; dt_{k-1}
    n2 = n1 + rate * dt1                         # n^k
    source = _source()
    source.begin_step(0, dt1, dt1)
    _moving_source(source, n2, n1, dt1)          # step k-1 keeps its n^k = n1
    for dt in (0.5 * dt1, 0.3 * dt1, 2.0 * dt1):  # step k, then taken again twice
        source.begin_step(1, dt, dt1)
        n_star = n2 + rate * dt
        without_first_term = ((beta - gamma) * (n_star - n2) + gamma * (n_star - N0)) / (
            (2 - beta) * N0 * dt**2)
        assert _moving_source(source, n_star, n2, dt) == pytest.approx(without_first_term, rel=1e-12)
    # at a fixed step it is Eq. (3)'s second difference n* - 2 n^k + n^{k-1}
    source.begin_step(2, dt1, dt1)
    n3, n_star = n2 + 0.001 * N0, n2 + 0.003 * N0
    expected = ((1 - beta) * (n_star - 2 * n3 + n2) + (beta - gamma) * (n_star - n3)
                + gamma * (n_star - N0)) / ((2 - beta) * N0 * dt1**2)
    assert _moving_source(source, n_star, n3, dt1) == pytest.approx(expected, rel=1e-12)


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
