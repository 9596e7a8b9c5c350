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
    MIRROR = 4    # image of a fluid particle beyond an inlet/outlet plane: imposed pressure,
    #               the fluid particle's velocity; rebuilt every step


#: ParticleSet.free_surface value of a wall particle with no fluid within re_laplacian:
#: it takes no part in the PPE at all (neither unknown nor Dirichlet), so the far ends
#: of a pipe's walls or a tank's lid cannot pull the pressure near the fluid to 0.
EXCLUDED = 2


@ti.func
def carries_pressure(kind):
    """Particles whose pressure enters the pressure gradient (dummies carry none)."""
    return kind == Kind.FLUID or kind == Kind.WALL or kind == Kind.MIRROR


@ti.data_oriented
class ParticleSet:
    """SoA fields for ``capacity`` particles in ``dim`` dimensions. Slots past the
    initial count are INACTIVE headroom; :meth:`allocate` and :meth:`release` (called
    from serialized kernels) hand them out and take them back, reusing freed slots."""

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
        self.free_surface = ti.field(ti.i8, capacity)    # 1: Dirichlet p = 0; EXCLUDED: not in the PPE
        self.count = ti.field(ti.i32, ())                # slots in use: [0, count)
        self.free_slots = ti.field(ti.i32, capacity)     # stack of released slots below count
        self.free_top = ti.field(ti.i32, ())
        self.overflow = ti.field(ti.i32, ())             # allocations refused (capacity full)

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
        self.free_top[None] = 0
        self.overflow[None] = 0

    @ti.func
    def allocate(self):
        """A free slot (a released one first), or -1 when the capacity is used up."""
        slot = -1
        if self.free_top[None] > 0:
            self.free_top[None] -= 1
            slot = self.free_slots[self.free_top[None]]
        elif self.count[None] < self.capacity:
            slot = self.count[None]
            self.count[None] += 1
        else:
            self.overflow[None] += 1
        return slot

    @ti.func
    def release(self, i):
        self.kind[i] = ti.cast(Kind.INACTIVE, ti.i8)
        self.velocity[i] = ti.Vector.zero(REAL, self.dim)
        self.pressure[i] = 0.0
        self.free_slots[self.free_top[None]] = i
        self.free_top[None] += 1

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
