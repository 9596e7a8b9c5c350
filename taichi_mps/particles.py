"""Particle storage: structure-of-arrays Taichi fields, sized once."""

from __future__ import annotations

from enum import IntEnum

import numpy as np
import taichi as ti

from .runtime import REAL


class Kind(IntEnum):
    """What a particle is. Stored as int8 in ``ParticleSet.kind``."""

    FLUID = 0     # moves; pressure solved (or imposed at the free surface)
    WALL = 1      # fixed; takes part in the PPE and the pressure gradient
    DUMMY = 2     # fixed; only completes the number density of the wall layers
    INACTIVE = 3  # a free slot (headroom for inflow)


@ti.data_oriented
class ParticleSet:
    """SoA fields for ``capacity`` particles in ``dim`` dimensions. Slots past the
    initial count are INACTIVE headroom."""

    def __init__(self, dim: int, capacity: int):
        self.dim, self.capacity = dim, capacity
        self.position = ti.Vector.field(dim, REAL, capacity)
        self.velocity = ti.Vector.field(dim, REAL, capacity)
        self.pressure = ti.field(REAL, capacity)
        self.number_density = ti.field(REAL, capacity)   # n* at the predicted positions
        self.kind = ti.field(ti.i8, capacity)
        self.fluid = ti.field(ti.i8, capacity)
        self.density = ti.field(REAL, capacity)          # rho of the particle's fluid
        self.viscosity = ti.field(REAL, capacity)        # nu of the particle's fluid
        self.free_surface = ti.field(ti.i8, capacity)    # 1: Dirichlet p = 0 in the PPE
        self.count = ti.field(ti.i32, ())                # slots in use: [0, count)

    def load(self, position, kind, fluid, density, viscosity):
        n = len(position)
        if n > self.capacity:
            raise ValueError(f"{n} particles exceed the capacity {self.capacity}")
        pad = self.capacity - n

        def padded(a, fill, dtype):
            a = np.asarray(a, dtype=dtype)
            return np.concatenate([a, np.full((pad,) + a.shape[1:], fill, dtype)])

        self.position.from_numpy(padded(position, 0.0, np.float64))
        self.velocity.from_numpy(np.zeros((self.capacity, self.dim)))
        self.pressure.from_numpy(np.zeros(self.capacity))
        self.number_density.from_numpy(np.zeros(self.capacity))
        self.kind.from_numpy(padded(kind, Kind.INACTIVE, np.int8))
        self.fluid.from_numpy(padded(fluid, -1, np.int8))
        self.density.from_numpy(padded(density, 0.0, np.float64))
        self.viscosity.from_numpy(padded(viscosity, 0.0, np.float64))
        self.free_surface.from_numpy(np.zeros(self.capacity, np.int8))
        self.count[None] = n

    def to_numpy(self) -> dict:
        n = self.count[None]
        return {
            "position": self.position.to_numpy()[:n],
            "velocity": self.velocity.to_numpy()[:n],
            "pressure": self.pressure.to_numpy()[:n],
            "number_density": self.number_density.to_numpy()[:n],
            "kind": self.kind.to_numpy()[:n],
            "fluid": self.fluid.to_numpy()[:n],
        }
