"""A scene compiled into Taichi fields and a pipeline of the effects it calls for.

``Simulation.step`` runs the paper's algorithm (Sec. 2.1; ``Simulation._algorithm``) once
per step, with the step's dt (fixed, or adaptive: ``numerics.adaptive_courant``):

    (a) explicit terms and prediction, Eq. (1)-(2)      explicit.ExplicitStage
        collisions of too-close pairs                   effects.collision
    (b) number density, source term and PPE, Eq. (3)-(5) pressure.poisson
    (c) pressure gradient and correction, Eq. (6)-(7)   pressure.gradient
        particle shifting (off by default)              effects.shifting
    boundary upkeep: inflow, outflow, mirrors          effects.inflow_outflow

Only the effects a scene needs are constructed (``sim.effects``); ``sim.kernels``
counts every kernel launch by name, so a test can show that an absent effect is never
compiled or launched.
"""

from __future__ import annotations

import math
import time
import warnings
from collections import Counter

import numpy as np

from . import runtime
from .effects.collision import Collision
from .effects.gravity import Gravity
from .effects.inflow_outflow import InflowOutflow
from .effects.shifting import Shifting
from .effects.surface_tension import SurfaceTension
from .effects.viscosity import Viscosity
from .effects.walls import VirtualWall
from .explicit import ExplicitStage
from .geometry import wall_rows
from .neighbors import NeighborList, NeighborOverflow
from .numerics import (
    LatticeConstants,
    Numerics,
    check_capillary_time_step,
    check_time_step,
)
from .particles import Kind, ParticleSet
from .pressure.gradient import PressureGradient
from .pressure.poisson import PressurePoisson
from .pressure.two_fluid import TwoFluidCoupling, resting_pressure
from .scene import PIPE_EXTENSION, Scene

#: how often an adaptive step that broke the Courant limit is taken again (Simulation._retry_dt)
RETRIES = 3


class SimulationError(RuntimeError):
    """A run stopped: ``step``, ``time`` and ``cause`` say where and why; ``last_good``
    holds the state before the failing step (numpy arrays)."""

    def __init__(self, step: int, time: float, cause: str, last_good: dict | None = None):
        super().__init__(f"step {step}, t = {time:.6g} s: {cause}")
        self.step, self.time, self.cause, self.last_good = step, time, cause, last_good


class Simulation:
    def __init__(self, scene: Scene, dt: float, arch: str = "cpu", threads: int | None = None,
                 deterministic: bool = False, **numerics):
        if not isinstance(scene, Scene):
            raise ValueError(f"Simulation needs a taichi_mps.Scene, got {type(scene).__name__}")
        fluids = scene.fluids
        self.numerics = Numerics().replace(**numerics)
        layout = scene.layout()  # validates the scene
        check_time_step(dt, scene.spacing, max(f.kinematic_viscosity for f in fluids), self.numerics)
        if SurfaceTension.wanted(scene):
            check_capillary_time_step(dt, scene.spacing, fluids)
        if len(fluids) == 2 and self.numerics.solver != "cg":
            raise ValueError(f"solver must be 'cg' in a two-fluid scene (the gas's pressure "
                             f"level is an extra unknown of the CG solve), got {self.numerics.solver!r}")
        if len(fluids) == 2 and self.numerics.gradient_correction:
            raise ValueError("gradient_correction must be False in a two-fluid scene (the "
                             "corrective matrix is built for one fluid's pressure gradient)")
        self.arch = runtime.init(arch, threads=threads, deterministic=deterministic)

        # dt: the scene's step, and with adaptive_courant the largest a step may take;
        # step_dt: the last step's own
        self.scene, self.dim, self.dt = scene, scene.dim, float(dt)
        self.step_dt = self.dt
        self.steps_retaken = 0                 # adaptive steps taken again (_retry_dt)
        self.spacing = scene.spacing
        self.lattice = LatticeConstants.of(self.dim, self.spacing, self.numerics)
        self.time, self.step_count = 0.0, 0
        # when a fluid that began with a free surface lost its last one (_watch_surface)
        self.surface_lost_at: float | None = None
        self._began_with_surface: bool | None = None
        self.kernels: Counter = Counter()        # launches per kernel name
        self.stage_seconds: Counter = Counter()  # wall seconds per stage (CPU: synchronous)

        # Particles. Walls take the density of the densest fluid (the liquid).
        fid = layout.fluid.astype(int)
        densest = int(np.argmax([f.density for f in fluids]))
        rho = np.array([f.density for f in fluids])[np.where(fid < 0, densest, fid)]
        nu = np.array([f.kinematic_viscosity for f in fluids])[np.maximum(fid, 0)]
        nu[fid < 0] = 0.0
        n = len(layout.position)
        open_ends = InflowOutflow.wanted(scene)
        # Headroom for inflow and mirror particles; closed scenes need none.
        capacity = n + max(256, n // 4) if open_ends else n
        self.particles = ParticleSet(self.dim, capacity)
        self.particles.load(layout.position, layout.kind, layout.fluid, rho, nu)
        self.fluid_count = int(np.sum(layout.kind == Kind.FLUID))
        tank = scene.tank_geometry
        fills_tank = (tank is not None and len(fluids) == 1
                      and self.fluid_count == int(np.prod(tank.counts)))
        if self.numerics.free_surface is None:   # automatic: none where none can form
            self.numerics = self.numerics.replace(free_surface=not fills_tank)
        elif fills_tank and self.numerics.free_surface and self.numerics.surface_asymmetry == 0.0:
            warnings.warn(
                "the fluid fills its tank, so it has no free surface, yet free_surface=True "
                "with surface_asymmetry=0: a particle near the lid that dips below "
                "surface_beta n0 becomes a p = 0 row (a full 0.2 m tank blew up that way at "
                "t = 3.1 s, its pressure 2.5 kPa -> 175 kPa in one step; BENCHMARKS.md); leave "
                "free_surface at None (automatic: off here), or set surface_asymmetry=0.5 (the "
                "arrangement test)",
                stacklevel=2)

        # Particles beyond these bounds have left the domain through a wall.
        self.bounds = (layout.position.min(axis=0) - 0.5 * self.spacing,
                       layout.position.max(axis=0) + 0.5 * self.spacing)
        # the farthest any sum reaches (the liquid's source at the gas: two fluids only)
        cutoff = self.numerics.re_max * self.spacing
        if len(fluids) == 2:
            cutoff = max(cutoff, self.numerics.re_interface_source * self.spacing)
        skin = self.numerics.neighbor_skin * self.spacing
        self.neighbors = NeighborList(
            self.particles, cutoff, skin,
            self.bounds[0] - self.spacing, self.bounds[1] + self.spacing, self.spacing,
        )

        # The pipeline: only what the scene calls for.
        container = scene.tank_geometry or scene.pipe_geometry   # it holds every wall
        walls = None
        if VirtualWall.wanted(scene):
            walls = VirtualWall(self.dim, self.spacing, container, scene.pipe_geometry is not None,
                                PIPE_EXTENSION, cutoff)
        coupling = None
        if len(fluids) == 2:
            coupling = TwoFluidCoupling(self.particles, self.neighbors, self.lattice, self.numerics,
                                        fluids)
            # the gas starts at the pressure of its surroundings (two_fluid.py, "The start")
            start = np.zeros(capacity)
            start[:n] = resting_pressure(layout.position, layout.kind, fid, coupling.gas,
                                         [f.density for f in fluids], scene.gravity,
                                         self.spacing)
            self.particles.pressure.from_numpy(start)
        explicit_effects = []
        if Gravity.wanted(scene):
            explicit_effects.append(Gravity(scene.gravity))
        if Viscosity.wanted(scene):
            explicit_effects.append(Viscosity(self.particles, self.neighbors, self.lattice, walls,
                                              two_fluid=coupling is not None,
                                              tank=scene.tank_geometry))
        if SurfaceTension.wanted(scene):
            explicit_effects.append(SurfaceTension(self.particles, self.neighbors, self.lattice,
                                                   fluids, coupling,
                                                   self.numerics.curvature_smoothing))
        self.explicit = ExplicitStage(self.particles, self.neighbors, explicit_effects)
        self.collision = None
        if Collision.wanted(self.numerics):
            self.collision = Collision(self.particles, self.neighbors, self.numerics,
                                       self.spacing, wall_rows(container, self.spacing))
        self.poisson = PressurePoisson(self.particles, self.neighbors, self.lattice, self.numerics,
                                       walls, coupling, open_ends=open_ends)
        self.gradient = PressureGradient(
            self.particles, self.neighbors, self.lattice, self.numerics, self.bounds, walls, coupling
        )
        self.shifting = None
        if Shifting.wanted(self.numerics):
            self.shifting = Shifting(self.particles, self.neighbors, self.lattice, self.numerics,
                                     walls, liquid=densest)
        self.boundaries = None
        if open_ends:
            self.boundaries = InflowOutflow(
                self.particles, self.neighbors, self.lattice, scene.pipe_geometry
            )
            self.boundaries.initial_pressure()
            self._launch(self.boundaries.name, self.boundaries.run)  # the first mirrors
            self.neighbors.invalidate()
        self.effects = [e.name for e in explicit_effects] + ["pressure"]
        if coupling is not None:
            self.effects.append(coupling.name)
        if walls is not None:
            self.effects.append(walls.name)
        for stage in (self.collision, self.shifting, self.boundaries):
            if stage is not None:
                self.effects.append(stage.name)
        self.last: dict = {}

    # -- the algorithm -------------------------------------------------------------------
    def step(self, until: float | None = None) -> dict:
        """Advance one time step (with adaptive_courant, one that ends at ``until`` at
        the latest); returns this step's numbers (see ``last``)."""
        dt = self._next_dt(until)
        iterations, residual = self._algorithm(dt)
        for _ in range(RETRIES):
            smaller = self._retry_dt(dt)
            if smaller is None:
                break
            self.explicit.restore()
            self.neighbors.invalidate()
            self.steps_retaken += 1
            dt = smaller
            iterations, residual = self._algorithm(dt)
        self.time += dt
        self.step_count += 1
        self.step_dt = dt
        self._check(iterations, residual)
        return self.last

    def _algorithm(self, dt: float) -> tuple[int, float]:
        """The paper's step from r^k, u^k to r^k+1, u^k+1; returns the PPE's (iterations,
        relative residual)."""
        try:
            if self.explicit.effects:
                self._update_neighbors()                      # at r^k (viscosity needs it)
            self._launch(self.explicit.name, self.explicit.run, dt)   # (a) u*, r*
            self._update_neighbors()                          # at r*
            if self.collision is not None:
                self._launch(self.collision.name, self.collision.apply, dt)
                self._update_neighbors()
            self._launch(self.poisson.name, self.poisson.assemble, dt,  # (b) n*, S, A
                         self.step_count, self.step_dt)
            iterations, residual = self._launch(self.poisson.solver.name, self.poisson.solve)
            self._launch(self.gradient.name, self.gradient.correct, dt)  # (c) u', r
            if self.shifting is not None:                     # even out the arrangement
                self._launch(self.shifting.name, self.shifting.apply, dt)
            if self.boundaries is not None:                   # inflow, outflow, mirrors
                self._launch(self.boundaries.name, self.boundaries.run)
                self.neighbors.invalidate()
        except NeighborOverflow as e:
            self._fail(str(e))
        return iterations, residual

    def _retry_dt(self, dt: float) -> float | None:
        """With adaptive_courant, a step whose own speeds broke the Courant limit (an
        impact can multiply them within one step) is taken again from its start with
        the dt that puts them at the target; None: keep the step. Not with an inflow
        (its particles are made and removed in the step) or two fluids (their solve
        keeps state of its own)."""
        if not self.adaptive or self.boundaries is not None or self.poisson.two_fluid:
            return None
        speed = float(self.gradient.health.to_numpy()[0])
        if not (math.isfinite(speed) and speed * dt / self.spacing > self.numerics.courant_limit):
            return None
        return self.numerics.adaptive_courant * self.spacing / speed

    def _next_dt(self, until: float | None) -> float:
        """The scene's dt, or with adaptive_courant the step that puts the fastest
        particle at that Courant number, capped by the scene's dt (which the viscous and
        capillary limits were checked on) and by ``until``."""
        target = self.numerics.adaptive_courant
        if not target > 0.0:
            return self.dt
        speed = self.last.get("max_speed")   # the last step's max|u|
        if speed is None:                     # the first step
            s = self.particles.to_numpy()
            fluid = s["kind"] == Kind.FLUID
            speed = float(np.linalg.norm(s["velocity"][fluid], axis=1).max(initial=0.0))
        dt = min(self.dt, target * self.spacing / max(speed, 1e-300))
        if until is not None and until - self.time < dt:
            dt = max(until - self.time, 1e-12 * self.dt)
        return dt

    def _update_neighbors(self):
        t0 = time.perf_counter()
        before = self.neighbors.builds
        self.neighbors.update()
        if self.neighbors.builds != before:
            self.kernels["neighbors.sort"] += 1
            self.kernels["neighbors.collect"] += 1
        self.stage_seconds["neighbors"] += time.perf_counter() - t0

    def _launch(self, name, fn, *args):
        t0 = time.perf_counter()
        self.kernels[name] += 1
        result = fn(*args)
        self.stage_seconds[name] += time.perf_counter() - t0
        return result

    def _check(self, iterations: int, residual: float):
        max_speed, kinetic, bad, escaped, fluid = self.gradient.health.to_numpy()
        courant = max_speed * self.step_dt / self.spacing
        self.last = {
            "t": self.time, "step": self.step_count, "dt": self.step_dt,
            "kinetic_energy": kinetic * self.spacing**self.dim, "max_speed": max_speed,
            "courant": courant, "ppe_iterations": iterations, "ppe_residual": residual,
            "fluid_particles": int(fluid), "particles": int(self.particles.count[None]),
            "surface_rows": self.poisson.surface_rows,
        }
        self._watch_surface()
        if self.particles.overflow[None] > 0:
            self._fail(
                f"particle capacity {self.particles.capacity} exhausted "
                f"({self.particles.overflow[None]} particles could not be created)"
            )
        # A step too large for the speeds it produced also throws particles through walls
        # or stalls the PPE: name the Courant limit in those messages too.
        too_fast = ""
        if courant > self.numerics.courant_limit:
            shown = next(f"{courant:.{d}g}" for d in (3, 4, 5, 6, 17)   # never "0.4 exceeds 0.4"
                         if float(f"{courant:.{d}g}") > self.numerics.courant_limit)
            too_fast = (
                f"Courant number {shown} = max|u| dt / l0 (max|u| = {max_speed:.3g} m/s) "
                f"exceeds the limit {self.numerics.courant_limit}: reduce dt below "
                f"{self.numerics.courant_limit * self.spacing / max(max_speed, 1e-300):.3g} s"
            )
        if bad > 0:
            self._fail(f"{int(bad)} particle(s) have a non-finite velocity (NaN/inf)")
        if escaped > 0:
            self._fail(f"{int(escaped)} fluid particle(s) left the domain through the walls"
                       + (f"; {too_fast}" if too_fast else ""))
        if iterations >= self.numerics.max_iterations and residual > self.numerics.tolerance:
            self._fail(
                f"the PPE did not converge: residual {residual:.3g} > tolerance "
                f"{self.numerics.tolerance:g} after {iterations} iterations "
                "(raise max_iterations, or the flow is blowing up)"
                + (f"; {too_fast}" if too_fast else "")
            )
        if too_fast:
            self._fail(too_fast)

    def _watch_surface(self):
        """Warn once when a fluid that began (this run's first step) with a free surface
        has none left: it has risen to the lid (the bubble-rise column's liquid grew 2% in
        0.1 s at n* = n0 as its lattice disordered, and filled its 4-spacing headroom;
        BENCHMARKS.md). From then on the tank is closed and full, its pressure fixed only
        up to a constant. (A tank full from the start is warned about at construction.)"""
        rows = self.poisson.surface_rows
        if self._began_with_surface is None:
            self._began_with_surface = rows > 0
        elif self._began_with_surface and rows == 0 and self.surface_lost_at is None:
            self.surface_lost_at = self.time
            warnings.warn(
                f"t = {self.time:.6g} s (step {self.step_count}): no free-surface row is left: "
                "the fluid has risen to the lid of its tank, which from now on is closed and "
                "full (its pressure fixed only up to a constant); give the tank more headroom "
                "above the fluid", stacklevel=4)

    def _fail(self, cause: str):
        raise SimulationError(self.step_count, self.time, cause, self.explicit.last_good_state())

    # -- observers -----------------------------------------------------------------------
    def state(self) -> dict:
        """Numpy copy of the particles: position, velocity, pressure, number_density,
        kind, fluid, and the time."""
        s = self.particles.to_numpy()
        s["time"] = self.time
        return s

    def run(self, until: float, every: float | None = None, out=None, **options):
        """Advance to t = ``until``. With ``out``: a frame (PNG, .npz snapshot, VTU) and a
        checkpoint every ``every`` seconds, ``stats.csv`` per step, the scene's probes and
        a video; ``resume=True`` continues the run in ``out``. See output.run."""
        from .output import run

        return run(self, until=until, every=every, out=out, **options)

    def steps_until(self, until: float) -> int:
        """Steps of the scene's dt to t = until (with adaptive_courant: the fewest)."""
        return max(0, int(math.ceil((until - self.time) / self.dt - 1e-9)))

    @property
    def adaptive(self) -> bool:
        return self.numerics.adaptive_courant > 0.0

    def reached(self, until: float) -> bool:
        """t = until, to the rounding of a sum of steps (where an adaptive run ends)."""
        return self.time >= until - 1e-9 * self.dt

    def advance(self, steps: int) -> float:
        """Run ``steps`` steps without observers; returns wall seconds."""
        t0 = time.perf_counter()
        for _ in range(steps):
            self.step()
        return time.perf_counter() - t0
