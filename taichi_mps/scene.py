"""Scene builder: geometry, fluids and body force, in plain Python.

A scene is only a description; :class:`taichi_mps.Simulation` compiles it into Taichi
fields and kernels. Every call checks its input and raises ``ValueError`` naming the
parameter and the allowed range, so a bad scene fails before any kernel runs.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import geometry
from .materials import Fluid
from .particles import Kind
from .probes import line_probe, point_probe

#: Names of a tank's faces: axis and side ("x-" is the face at lo along x).
FACES = ("x-", "x+", "y-", "y+", "z-", "z+")


@dataclass
class Tank:
    lo: np.ndarray
    hi: np.ndarray           # snapped to a whole number of spacings
    counts: np.ndarray       # interior lattice sites per axis
    wall_layers: int = 4
    slip: tuple = ()         # free-slip faces (FACES names); the others are no-slip
    open_axes: ClassVar[tuple] = ()   # walls on every face


@dataclass
class Pipe:
    """A straight channel along x between two walls, open at both ends, where the
    inlet (x = lo) and the outlet (x = hi) hold fixed gauge pressures."""

    lo: np.ndarray
    hi: np.ndarray
    counts: np.ndarray
    inlet_pressure: float
    outlet_pressure: float
    wall_layers: int = 4
    open_axes: ClassVar[tuple] = (0,)   # no walls across the flow: the inlet and outlet


#: Wall sites past each open end of a pipe (covers the mirror particles and re_max).
PIPE_EXTENSION = 6


@dataclass
class Block:
    fluid: Fluid
    lo: np.ndarray
    hi: np.ndarray


@dataclass
class Bubble:
    fluid: Fluid
    center: np.ndarray
    radius: float


@dataclass
class ParticleLayout:
    """Initial particles of a scene, as numpy arrays (see particles.Kind)."""

    position: np.ndarray     # (N, dim)
    kind: np.ndarray         # (N,) int8
    fluid: np.ndarray        # (N,) int8, index into Scene.fluids (-1 for walls)


class Scene:
    """A 2D (or 3D) MPS scene on a lattice of spacing ``spacing`` (l0, metres)."""

    def __init__(self, dim: int = 2, spacing: float = 0.01):
        if isinstance(dim, bool) or not isinstance(dim, numbers.Integral) or dim not in (2, 3):
            raise ValueError(f"Scene dim must be the integer 2 or 3, got {dim!r}")
        if isinstance(spacing, bool) or not (
            isinstance(spacing, numbers.Real) and math.isfinite(spacing) and spacing > 0
        ):
            raise ValueError(f"Scene spacing (l0) must be a finite number > 0 m, got {spacing}")
        self.dim = int(dim)
        self.spacing = float(spacing)
        self.tank_geometry: Tank | None = None
        self.pipe_geometry: Pipe | None = None
        self.blocks: list[Block] = []
        self.bubbles: list[Bubble] = []
        self.probes: list = []          # probes.Probe, sampled during a run (probes.py)
        self._gravity = np.zeros(dim)

    # -- geometry ---------------------------------------------------------------------
    def _point(self, name: str, value) -> np.ndarray:
        v = np.asarray(value, dtype=float)
        if v.shape != (self.dim,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be {self.dim} finite numbers, got {value!r}")
        return v

    @staticmethod
    def _wall_layers(value) -> int:
        if value not in geometry.WALL_MODELS or isinstance(value, bool):
            raise ValueError(
                f"wall_layers must be one of {geometry.WALL_MODELS} (1: single layer, "
                f"4: 2 wall + 2 dummy layers), got {value!r}"
            )
        return int(value)

    def tank(self, lo, hi, wall_layers: int = 4, slip=()) -> Scene:
        """A closed box whose inner faces are ``lo`` and ``hi``; wall particles lie
        outside it (``wall_layers``: 4 = 2 wall + 2 dummy layers, 1 = single layer). The
        box is snapped to a whole number of spacings from ``lo``. ``slip``: the faces
        that are free-slip (e.g. ``("x-", "x+")``, the side walls; effects/viscosity.py),
        the others no-slip."""
        wall_layers = self._wall_layers(wall_layers)
        lo, hi = self._point("tank lo", lo), self._point("tank hi", hi)
        faces = FACES[:2 * self.dim]
        if isinstance(slip, str) or not all(f in faces for f in slip):
            raise ValueError(f"tank slip must be a collection of faces from {faces}, got {slip!r}")
        if slip and wall_layers != 4:
            raise ValueError("free-slip tank faces need wall_layers=4 (the single-layer wall "
                             f"model has no-slip faces only), got wall_layers={wall_layers}")
        if self.tank_geometry is not None or self.pipe_geometry is not None:
            raise ValueError("the scene already has a tank or a pipe")
        if np.any(hi - lo < 2 * self.spacing):
            raise ValueError(
                f"tank hi - lo must be at least 2 spacings ({2 * self.spacing} m) on every axis,"
                f" got {tuple(hi - lo)}"
            )
        counts, snapped = geometry.lattice_counts(lo, hi, self.spacing)
        if np.any(np.abs(snapped - hi) > 1e-9 * max(1.0, float(np.abs(hi).max()))):
            warnings.warn(
                f"tank hi {tuple(hi)} is not a whole number of spacings from lo; "
                f"using {tuple(np.round(snapped, 12))}",
                stacklevel=2,
            )
        self.tank_geometry = Tank(lo, snapped, counts, wall_layers, tuple(sorted(set(slip))))
        return self

    def pipe(self, fluid: Fluid, length: float, height: float, inlet_pressure: float,
             outlet_pressure: float, lo=None, ambient_pressure: float = 101325.0,
             wall_layers: int = 4) -> Scene:
        """A straight 2D channel [lo, lo + (length, height)] full of ``fluid`` at rest,
        walls below and above, a pressure-fixed inlet at its left end and outlet at its
        right end (gauge pressures, Pa; ``ambient_pressure`` is the absolute pressure
        they are measured from, and inlet/outlet must not be below absolute zero)."""
        if self.dim != 2:
            raise ValueError(f"pipe needs a 2D scene, got dim = {self.dim}")
        wall_layers = self._wall_layers(wall_layers)
        if not isinstance(fluid, Fluid):
            raise ValueError(f"pipe fluid must be a taichi_mps.Fluid, got {type(fluid).__name__}")
        if self.tank_geometry is not None or self.pipe_geometry is not None:
            raise ValueError("the scene already has a tank or a pipe")
        l0 = self.spacing
        for name, v in (("length", length), ("height", height), ("inlet_pressure", inlet_pressure),
                        ("outlet_pressure", outlet_pressure), ("ambient_pressure", ambient_pressure)):
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ValueError(f"pipe {name} must be a finite number, got {v!r}")
        if length < 10 * l0:
            raise ValueError(f"pipe length must be at least 10 spacings ({10 * l0:g} m), got {length}")
        rows = height / l0
        if height < 4 * l0 or abs(rows - round(rows)) > 1e-6:
            raise ValueError(
                f"pipe height must be a whole number >= 4 of spacings (l0 = {l0:g} m), got "
                f"{height} m = {rows:.4g} l0"
            )
        for name, v in (("inlet_pressure", inlet_pressure), ("outlet_pressure", outlet_pressure)):
            if v + ambient_pressure < 0:
                raise ValueError(
                    f"pipe {name} = {v} Pa (gauge) is below absolute zero: it must be >= "
                    f"-ambient_pressure = {-ambient_pressure} Pa"
                )
        lo = np.zeros(2) if lo is None else self._point("pipe lo", lo)
        counts, hi = geometry.lattice_counts(lo, lo + np.array([length, height]), l0)
        self.pipe_geometry = Pipe(lo, hi, counts, float(inlet_pressure), float(outlet_pressure),
                                  wall_layers)
        self.blocks.append(Block(fluid, lo, hi))
        return self

    def block(self, fluid: Fluid, lo, hi) -> Scene:
        """Fill the box [lo, hi] inside the tank with ``fluid`` (sites whose centres lie
        strictly inside it)."""
        if not isinstance(fluid, Fluid):
            raise ValueError(f"block fluid must be a taichi_mps.Fluid, got {type(fluid).__name__}")
        lo, hi = self._point("block lo", lo), self._point("block hi", hi)
        if self.pipe_geometry is not None:
            raise ValueError("a pipe is filled with its fluid already; blocks go into tanks")
        if self.tank_geometry is None:
            raise ValueError("add a tank before adding fluid blocks (scene.tank(lo, hi))")
        t = self.tank_geometry
        tol = 1e-9 * self.spacing
        if np.any(lo < t.lo - tol) or np.any(hi > t.hi + tol) or np.any(hi <= lo):
            raise ValueError(
                f"block [{tuple(lo)}, {tuple(hi)}] must lie inside the tank "
                f"[{tuple(t.lo)}, {tuple(t.hi)}] with lo < hi"
            )
        new = Block(fluid, lo, hi)
        if len(geometry.box_sites(t.counts, t.lo, self.spacing, lo, hi)) == 0:
            raise ValueError(
                f"block [{tuple(lo)}, {tuple(hi)}] holds no particle at spacing {self.spacing} m"
            )
        for other in self.blocks:
            if np.all(np.minimum(hi, other.hi) - np.maximum(lo, other.lo) > tol):
                raise ValueError(
                    f"block [{tuple(lo)}, {tuple(hi)}] overlaps the block "
                    f"[{tuple(other.lo)}, {tuple(other.hi)}] of fluid {other.fluid.name!r}"
                )
        self.blocks.append(new)
        return self

    def bubble(self, fluid: Fluid, center, radius: float) -> Scene:
        """Replace the fluid of the blocks inside the circle (sphere in 3D) of ``radius``
        around ``center`` with ``fluid``: a gas bubble in a liquid, or a droplet."""
        if not isinstance(fluid, Fluid):
            raise ValueError(f"bubble fluid must be a taichi_mps.Fluid, got {type(fluid).__name__}")
        center = self._point("bubble center", center)
        if isinstance(radius, bool) or not (isinstance(radius, numbers.Real)
                                            and math.isfinite(radius) and radius > 0):
            raise ValueError(f"bubble radius must be a finite number > 0 m, got {radius!r}")
        if self.tank_geometry is None:
            raise ValueError("add a tank and its liquid before a bubble (scene.tank, scene.block)")
        if radius < 1.5 * self.spacing:
            raise ValueError(f"bubble radius must be >= 1.5 l0 = {1.5 * self.spacing:g} m "
                             f"to hold particles, got {radius:g} m")
        t = self.tank_geometry
        if np.any(center - radius < t.lo - 1e-9 * self.spacing) or \
                np.any(center + radius > t.hi + 1e-9 * self.spacing):
            raise ValueError(f"bubble (center {tuple(center)}, radius {radius:g} m) must lie "
                             f"inside the tank [{tuple(t.lo)}, {tuple(t.hi)}]")
        if fluid not in self.fluids and len(self.fluids) >= 2:
            raise ValueError("a scene holds at most two fluids (the two-fluid model), got "
                             f"{[f.name for f in self.fluids + [fluid]]}")
        self.bubbles.append(Bubble(fluid, center, float(radius)))
        return self

    # -- probes -----------------------------------------------------------------------
    def probe_point(self, name: str, position, quantities=("pressure", "velocity")) -> Scene:
        """Sample ``quantities`` at ``position`` during a run, to ``probe_<name>.csv``
        (see taichi_mps/probes.py for the interpolation and the sampling times)."""
        self.probes.append(point_probe(self, name, position, quantities))
        return self

    def probe_line(self, name: str, start, end, n: int, quantities=("pressure", "velocity")) -> Scene:
        """Sample ``quantities`` at ``n`` equally spaced points from ``start`` to ``end``."""
        self.probes.append(line_probe(self, name, start, end, n, quantities))
        return self

    # -- body force ---------------------------------------------------------------------
    @property
    def gravity(self) -> np.ndarray:
        return self._gravity

    @gravity.setter
    def gravity(self, value):
        self._gravity = self._point("gravity", value)

    # -- derived --------------------------------------------------------------------------
    @property
    def fluids(self) -> list[Fluid]:
        """Distinct fluids in order of first use; a particle's fluid id indexes this list."""
        seen: list[Fluid] = []
        for b in [*self.blocks, *self.bubbles]:
            if b.fluid not in seen:
                seen.append(b.fluid)
        return seen

    def layout(self) -> ParticleLayout:
        """The initial particles: fluid blocks, then the wall and dummy layers."""
        if self.tank_geometry is None and self.pipe_geometry is None:
            raise ValueError("the scene has no tank (scene.tank(lo, hi)) or pipe (scene.pipe(...))")
        if not self.blocks:
            raise ValueError("the scene has no fluid (scene.block(fluid, lo, hi))")
        t, l0 = self.tank_geometry or self.pipe_geometry, self.spacing
        fluids = self.fluids
        pos, kind, fid = [], [], []
        for b in self.blocks:
            sites = geometry.box_sites(t.counts, t.lo, l0, b.lo, b.hi)
            pos.append(t.lo + (sites + 0.5) * l0)
            kind.append(np.full(len(sites), Kind.FLUID, np.int8))
            fid.append(np.full(len(sites), fluids.index(b.fluid), np.int8))
        for bubble in self.bubbles:
            inside = [np.linalg.norm(x - bubble.center, axis=1) < bubble.radius for x in pos]
            if not any(m.any() for m in inside):
                raise ValueError(f"bubble at {tuple(bubble.center)} covers no fluid particle")
            for f, m in zip(fid, inside, strict=True):
                f[m] = fluids.index(bubble.fluid)
        walls, dummies = geometry.layer_kinds(t.wall_layers)
        if self.pipe_geometry is not None:
            wall_pos, layer = geometry.channel_walls(t.counts, t.lo, l0, PIPE_EXTENSION,
                                                     walls, dummies)
        else:
            wall_pos, layer = geometry.tank_walls(t.counts, t.lo, l0, walls, dummies)
        pos.append(wall_pos)
        kind.append(np.where(layer <= walls, Kind.WALL, Kind.DUMMY).astype(np.int8))
        fid.append(np.full(len(wall_pos), -1, np.int8))
        return ParticleLayout(np.concatenate(pos), np.concatenate(kind), np.concatenate(fid))
