"""Stress cases: scenes chosen because they break weaker codes, run with measurable
pass criteria (``taichi-mps stress``; the short versions are ``tests/test_stress.py``).

Every case is defined once in ``stress_cases.py`` as a function ``setup(long) -> Setup``;
this module runs it step by step and measures, from what the simulation reports:

- ``completed``: the run reached its last step without a SimulationError;
- ``finite``: every kinetic energy and the final state are finite (no NaN/inf);
- ``ppe_converged``: the largest PPE residual over the tolerance (<= 1 every step);
- ``through_wall``: fluid particles whose centre passed the first wall row (the inner
  face + 0.5 l0), at the sampled steps (the simulation's own check only catches those
  past the outermost dummy row);
- ``fluid_count``: relative change of the fluid particle count (0 in a closed scene);
- ``energy_excess``: KE bounded by the potential energy released so far plus a stated
  floor, as max (KE + PE - PE0) / floor <= 1; or ``ke_bound``, KE against a stated
  fixed bound (a still tank, a pipe's steady flow);

plus each case's own numbers (impact pressure, gas volume, ...). Observers only: nothing
here changes the state of a run, except a case's own initial perturbation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .particles import Kind


@dataclass
class Criterion:
    """A measured number and its pass bound: ``value <= limit`` (or ``>=`` with
    ``at_least``)."""

    name: str
    value: float
    limit: float
    at_least: bool = False
    note: str = ""

    def __post_init__(self):
        self.value, self.limit = float(self.value), float(self.limit)   # numpy scalars: JSON

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        return self.value >= self.limit if self.at_least else self.value <= self.limit

    def bound_text(self) -> str:
        return f"{'>=' if self.at_least else '<='} {self.limit:.3g}"


@dataclass
class Setup:
    """What a case hands the runner. ``sim`` may be None when building it is the test
    (the error is then ``build_error``)."""

    sim: object
    steps: int                       # with ``until``: the fewest (steps of the cap)
    sample_every: int = 10
    until: float | None = None       # adaptive steps (adaptive_courant): run to this time
    open_axes: tuple = ()            # axes without walls (a pipe's flow direction)
    energy_floor: float | None = None  # J (per m of depth in 2D): room on top of the released PE
    ke_limit: float | None = None    # a fixed KE bound instead of the released PE
    expect_error: tuple = ()         # words the error must contain (a run beyond a limit)
    may_complete: bool = False       # with expect_error: a run that ends without an error
    #                                  is judged as any other (numerics that avoid the failure)
    build_error: Exception | None = None
    sampler: object = None           # f(sim, state, record): the case's own numbers
    judge: object = None             # f(sim, record) -> [Criterion]: the case's own criteria
    notes: str = ""


@dataclass
class Record:
    steps: list = field(default_factory=list)     # sim.last after each step
    samples: list = field(default_factory=list)   # per sampled step: dict of numbers
    extra: dict = field(default_factory=dict)     # the case's own series
    frames: list = field(default_factory=list)    # states a case keeps to be drawn
    error: str = ""
    last_state: dict | None = None


def potential_energy(state: dict, density: np.ndarray, gravity: np.ndarray, spacing: float) -> float:
    """-sum m_i g.x_i over the fluid, m_i = rho_i l0^dim (J, per metre of depth in 2D)."""
    fluid = state["kind"] == Kind.FLUID
    mass = density[fluid] * spacing ** state["position"].shape[1]
    return float(-np.sum(mass * (state["position"][fluid] @ gravity)))


def through_wall_count(state: dict, sim, open_axes=()) -> int:
    """Fluid particles whose centre lies past the first wall row of the container."""
    geometry = sim.scene.tank_geometry or sim.scene.pipe_geometry
    fluid = state["kind"] == Kind.FLUID
    x = state["position"][fluid]
    margin = 0.5 * sim.spacing
    outside = np.zeros(len(x), dtype=bool)
    for a in range(sim.dim):
        if a in open_axes:
            continue
        outside |= (x[:, a] < geometry.lo[a] - margin) | (x[:, a] > geometry.hi[a] + margin)
    return int(outside.sum())


class Runner:
    def __init__(self, setup: Setup):
        self.setup, self.sim = setup, setup.sim
        self.record = Record()
        sim = self.sim
        self.density = sim.particles.density.to_numpy()[: sim.particles.count[None]]
        self.gravity = np.asarray(sim.scene.gravity, dtype=float)

    def sample(self):
        sim, s = self.sim, self.sim.state()
        n = len(s["kind"])
        if len(self.density) != n:   # inflow particles appear: take densities afresh
            self.density = sim.particles.density.to_numpy()[:n]
        pe = potential_energy(s, self.density, self.gravity, sim.spacing)
        fluid = s["kind"] == Kind.FLUID
        row = {
            "t": sim.time, "step": sim.step_count, "potential_energy": pe,
            "kinetic_energy": float(np.sum(0.5 * self.density[fluid] * sim.spacing**sim.dim
                                           * np.sum(s["velocity"][fluid] ** 2, axis=1))),
            "through_wall": through_wall_count(s, sim, self.setup.open_axes),
            "fluid_particles": int(fluid.sum()),
        }
        self.record.samples.append(row)
        if self.setup.sampler is not None:
            self.setup.sampler(sim, s, self.record)
        self.record.last_state = s

    def run(self) -> Record:
        from .simulation import SimulationError

        setup, sim = self.setup, self.sim
        self.sample()
        k = 0
        try:
            while not sim.reached(setup.until) if setup.until else k < setup.steps:
                self.record.steps.append(dict(sim.step(setup.until)))
                k += 1
                if k % setup.sample_every == 0:
                    self.sample()
            if k % setup.sample_every != 0:
                self.sample()
        except SimulationError as e:
            self.record.error = str(e)
            good = dict(e.last_good)
            good["number_density"] = np.zeros(len(good["kind"]))
            good["time"] = e.time - sim.step_dt   # the state before the failing step
            self.record.last_state = good
        return self.record


def simulated_time(record: Record) -> float:
    """Seconds the completed steps covered (the failing step is not counted)."""
    return float(sum(s["dt"] for s in record.steps))


def standard_criteria(setup: Setup, record: Record, sim) -> list[Criterion]:
    steps, samples = record.steps, record.samples
    done = (simulated_time(record) / setup.until if setup.until
            else len(steps) / setup.steps)
    crit = [Criterion("completed", done, 1.0, at_least=True, note=record.error)]
    kinetic = [s["kinetic_energy"] for s in steps]
    state = record.last_state
    finite = all(math.isfinite(k) for k in kinetic) and bool(
        np.all(np.isfinite(state["position"])) and np.all(np.isfinite(state["velocity"])))
    crit.append(Criterion("finite", 1.0 if finite else 0.0, 1.0, at_least=True))
    residuals = [s["ppe_residual"] for s in steps] or [0.0]
    crit.append(Criterion("ppe_converged", max(residuals) / sim.numerics.tolerance, 1.0,
                          note=f"max {max(s['ppe_iterations'] for s in steps) if steps else 0} iterations"))
    crit.append(Criterion("through_wall", max(s["through_wall"] for s in samples), 0))
    n0 = samples[0]["fluid_particles"]
    counts = [s["fluid_particles"] for s in steps] or [n0]
    change = max(abs(c / n0 - 1.0) for c in counts)
    crit.append(Criterion("fluid_count", change, 0.03 if setup.open_axes else 0.0))
    crit.append(ke_criterion(setup, record))
    return crit


def ke_criterion(setup: Setup, record: Record) -> Criterion:
    """KE <= the potential energy released so far + the case's floor, i.e. the
    mechanical energy KE + PE never exceeds its start by more than the floor: the value
    is max (KE + PE - PE0) / floor. Every step's KE counts, with the PE of the next
    sample (measured at the samples only; it changes little between two of them). With
    ``ke_limit`` the value is max KE / ke_limit."""
    samples = record.samples
    pe0 = samples[0]["potential_energy"]
    kinetic = [s["kinetic_energy"] for s in record.steps]
    worst, done = -math.inf, 0   # negative: the run lost mechanical energy
    for s in samples[1:]:
        window = kinetic[done:s["step"]]
        done = s["step"]
        if not window:
            continue
        if setup.ke_limit is not None:
            worst = max(worst, max(window) / setup.ke_limit)
        else:
            worst = max(worst, (max(window) + s["potential_energy"] - pe0) / setup.energy_floor)
    worst = worst if kinetic else 0.0
    if setup.ke_limit is not None:
        return Criterion("ke_bound", worst, 1.0, note=f"max KE / {setup.ke_limit:.3g} J")
    return Criterion("energy_excess", worst, 1.0,
                     note=f"max (KE + PE - PE0) / {setup.energy_floor:.3g} J")

@dataclass
class Result:
    case: str
    long: bool
    steps: int
    simulated_time: float
    wall_seconds: float
    criteria: list
    error: str = ""
    notes: str = ""
    record: Record | None = None
    sim: object = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.criteria)

    def criterion(self, name: str) -> Criterion:
        return next(c for c in self.criteria if c.name == name)


def run_case(name: str, long: bool = False, **numerics) -> Result:
    """Run one case; ``numerics`` override the settings of the case and its scene
    (``taichi-mps stress --set``)."""
    from .stress_cases import CASES

    if name not in CASES:
        raise ValueError(f"stress case must be one of {sorted(CASES)}, got {name!r}")
    t0 = time.perf_counter()
    setup = CASES[name](long, **numerics)
    if numerics:
        setup.notes = f"{setup.notes}; --set {numerics}" if setup.notes else f"--set {numerics}"
    if setup.sim is None:   # the case is the build itself (a dt beyond an up-front limit)
        message = str(setup.build_error or "")
        named = bool(setup.build_error) and all(w in message for w in setup.expect_error)
        crit = [Criterion("stops_naming_limit", 1.0 if named else 0.0, 1.0, at_least=True,
                          note=message)]
        return Result(name, long, 0, 0.0, time.perf_counter() - t0, crit, message, setup.notes)
    judged = not setup.expect_error or setup.may_complete
    if judged and setup.ke_limit is None and not (setup.energy_floor or 0) > 0:
        raise ValueError(f"stress case {name!r} states no energy bound (ke_limit or energy_floor > 0)")
    record = Runner(setup).run()
    sim = setup.sim
    if setup.expect_error and (record.error or not setup.may_complete):
        named = bool(record.error) and all(w in record.error for w in setup.expect_error)
        crit = [Criterion("stops_naming_limit", 1.0 if named else 0.0, 1.0, at_least=True,
                          note=record.error or "no error")]
    else:
        crit = standard_criteria(setup, record, sim)
        if setup.judge is not None:
            crit += setup.judge(sim, record)
    return Result(name, long, len(record.steps), simulated_time(record), time.perf_counter() - t0, crit,
                  record.error, setup.notes, record, sim)
