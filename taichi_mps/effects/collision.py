"""Particle collision model (Koshizuka et al. 1998; the sample code of Koshizuka's
textbook, the paper's ref. (3)): a pair closer than ``collision_distance`` l0 that is
still approaching gets an inelastic impulse with restitution e along the line of
centres. It stops the unphysical interpenetration that otherwise appears at impacts
(a dam-break surge hitting a wall), before the PPE sees the pair.

Fluid pairs exchange momentum (equal mass split by density). A wall is the plane of
its first row of wall particles, fixed: a fluid particle closer to it than the
collision distance and still approaching bounces off it as off an infinite mass (its
normal velocity -> -e times itself). Why the plane and not the wall particles, as in
the textbook code: two wall particles l0 apart leave a gap through which a particle
at its centre is never closer than 0.5 l0 to either (the textbook's distance), and the
line of centres there runs along the wall, so the pair impulse has no normal part. A splash particle hitting
a dam-break tank's side at 2.6 m/s went through that gap at 0.53 l0 from both wall
particles (the stress case dt_beyond_courant_adaptive --long, BENCHMARKS.md).

Each particle gathers its own impulse from the predicted velocities u*, so the result
does not depend on the order of the pairs.

The distance is 0.9 l0 (numerics.py), for one fluid and two; the textbook's 0.5 l0 lets
through the pairs a deforming fluid forms inside itself at 0.75-0.85 l0, which the
number density reads as crowding. With 0.5 l0 the gas of a rising bubble, held at n0,
grew by 6.2-13.7% (2.7-4.6% with 0.9 l0), the two-fluid stress cases' gas by 4.9-7.6%
(2.4-3.0%), and a two-row film sliding on a floor paired up along its top row, its
energy 7.1x its floor (0.10x) (BENCHMARKS.md, "The collision distance", "One fluid at
0.9 l0?", "One distance for both").
Collisions against clustering: Kruisbrink et al. 2018 (SPH).
"""

import taichi as ti

from ..particles import Kind
from ..runtime import REAL, serial_light_loops


@ti.data_oriented
class Collision:
    name = "collision"

    def __init__(self, particles, neighbors, numerics, spacing, wall_rows):
        """``wall_rows``: (normal axis, row coordinate, inward sign) per wall face
        (geometry.wall_rows)."""
        self.p, self.nb = particles, neighbors
        self.distance = numerics.collision_distance * spacing
        self.restitution = numerics.restitution
        self.wall_rows = tuple(wall_rows)
        self.impulse = ti.Vector.field(particles.dim, REAL, particles.capacity)

    @staticmethod
    def wanted(numerics) -> bool:
        return numerics.collision_distance > 0.0

    @ti.func
    def _pair(self, i, j, rij, r, acc: ti.template()):
        if self.p.kind[j] == Kind.FLUID:
            e = rij / r
            approach = (self.p.velocity[i] - self.p.velocity[j]).dot(e)
            if approach > 0.0:
                share = self.p.density[j] / (self.p.density[i] + self.p.density[j])
                acc -= (1.0 + self.restitution) * share * approach * e

    @ti.func
    def _wall_impulse(self, i):
        du = ti.Vector.zero(REAL, self.p.dim)
        for f in ti.static(range(len(self.wall_rows))):
            a, row, inward = ti.static(self.wall_rows[f])
            height = (self.p.position[i][a] - row) * inward   # above the wall's first row
            normal_velocity = self.p.velocity[i][a] * inward
            if height < self.distance and normal_velocity < 0.0:
                du[a] -= (1.0 + self.restitution) * normal_velocity * inward
        return du

    @ti.kernel
    def apply(self, dt: REAL):
        p = self.p
        for i in range(p.count[None]):
            self.impulse[i] = ti.Vector.zero(REAL, p.dim)
            if p.kind[i] == Kind.FLUID:
                du = self._wall_impulse(i)
                self.nb.for_each(i, self.distance, self._pair, du)
                self.impulse[i] = du
        ti.loop_config(serialize=ti.static(serial_light_loops()))
        for i in range(p.count[None]):
            if p.kind[i] == Kind.FLUID:
                p.velocity[i] += self.impulse[i]
                p.position[i] += dt * self.impulse[i]
                self.nb.track_displacement(i)
