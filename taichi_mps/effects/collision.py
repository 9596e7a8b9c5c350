"""Particle collision model (Koshizuka et al. 1998; the sample code of Koshizuka's
textbook, the paper's ref. (3)): a pair closer than ``collision_distance`` l0 that is
still approaching gets an inelastic impulse with restitution e along the line of
centres. It stops the unphysical interpenetration that otherwise appears at impacts
(a dam-break surge hitting a wall), before the PPE sees the pair.

Fluid pairs exchange momentum (equal mass split by density); walls are fixed, so a
fluid particle bounces off a wall particle as off an infinite mass. Each particle
gathers its own impulse from the predicted velocities u*, so the result does not
depend on the order of the pairs.
"""

import taichi as ti

from ..particles import Kind
from ..runtime import REAL, serial_light_loops


@ti.data_oriented
class Collision:
    name = "collision"

    def __init__(self, particles, neighbors, numerics, spacing):
        self.p, self.nb = particles, neighbors
        self.distance = numerics.collision_distance * spacing
        self.restitution = numerics.restitution
        self.impulse = ti.Vector.field(particles.dim, REAL, particles.capacity)

    @staticmethod
    def wanted(numerics) -> bool:
        return numerics.collision_distance > 0.0

    @ti.func
    def _pair(self, i, j, rij, r, acc: ti.template()):
        kind_j = self.p.kind[j]
        if kind_j == Kind.FLUID or kind_j == Kind.WALL or kind_j == Kind.DUMMY:
            e = rij / r
            approach = (self.p.velocity[i] - self.p.velocity[j]).dot(e)
            if approach > 0.0:
                share = 1.0  # fixed wall: the fluid particle takes the whole impulse
                if kind_j == Kind.FLUID:
                    share = self.p.density[j] / (self.p.density[i] + self.p.density[j])
                acc -= (1.0 + self.restitution) * share * approach * e

    @ti.kernel
    def apply(self, dt: REAL):
        p = self.p
        for i in range(p.count[None]):
            self.impulse[i] = ti.Vector.zero(REAL, p.dim)
            if p.kind[i] == Kind.FLUID:
                du = ti.Vector.zero(REAL, p.dim)
                self.nb.for_each(i, self.distance, self._pair, du)
                self.impulse[i] = du
        ti.loop_config(serialize=ti.static(serial_light_loops()))
        for i in range(p.count[None]):
            if p.kind[i] == Kind.FLUID:
                p.velocity[i] += self.impulse[i]
                p.position[i] += dt * self.impulse[i]
                self.nb.track_displacement(i)
