"""Particle shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499; the
velocity-scaled coefficient of Skillen, Lind, Stansby & Rogers 2013, Comput. Methods
Appl. Mech. Eng. 265:163):

    dr_i = -A |u_i| dt g_i,
    g_i = (d l0 / n0) sum_j f_ij (r_j - r_i) w(r_ij) / |r_ij|^2,
    f_ij = 1 + R (w(r_ij) / w(l0))^4   (the liquid away from the free surface; else 1),
    R = ``numerics.shifting_pairing`` (0 by default: f = 1),

re = re_number_density, j over every particle (both fluids, walls, dummies, mirrors and
the virtual wall sites), A = ``numerics.shifting``. g_i is a dimensionless concentration
gradient: zero on the lattice, pointing to where the neighbours crowd. Why: the number
density weighs close pairs heavily (w = re/r - 1 is convex), so a disordered
arrangement reaches n0 with fewer particles per area than the lattice, and a flowing
liquid held at n = n0 grows (~2% of the depth per 0.1 s in the paper's bubble case,
5.8% by t = 1.5 in Hysing's case 1, BENCHMARKS.md); the particles also line up into
lanes with gaps between them in a wake. Moving each particle a little down g restores
an even arrangement; the shift scales with the particle's own displacement |u| dt, so
still liquid is left alone.

The factor is Lind et al.'s anti-pairing term (after Monaghan 2000; R = 0.2 theirs): a
close neighbour repels more than its share of the gradient, so pairs and lanes, which the
plain gradient barely sees, are pushed apart. Without it the wake of Hysing's bubble
paired up and lined up at n = n0 (nearest neighbour 0.89 l0, 4th 1.22 l0) on 2.9% more
area, and the column round the bubble rose with it, carrying the bubble (BENCHMARKS.md,
"the column breathes"); with R = 0.2 the bubble's peak rise velocity came within 0.4%
of the benchmark's (+12% without). It acts on the liquid (the densest fluid) away from
the free surface: on the gas too, Hysing's run (R = 20 l0) stopped at t = 0.813 s on
the Courant limit (6.42 m/s), its fastest particles at t = 0.8 gas in the bubble's
lower half (0.47 m/s, twice the bubble's rise); next to free-surface particles too, the
paper's coarse 57:1 case (l0 = 4e-4 m) threw particles out of the tank at t = 0.0825
s. It is off by default: it has been measured on the two-fluid cases and the dam break
only (BENCHMARKS.md). The two-fluid scenes (scenes/bubble_rise.py, hysing_bubble.py) and
stress cases turn it on with R = 0.2: without it the liquid under two merging bubbles
lined up into lanes with a gap that cut gas off the merged bubble's rear.

*The limit.* A shift moves a particle at most a quarter of the distance to its nearest
neighbour, so two particles shifted towards each other can at most halve their gap. Why:
g grows as 1/r^3 for a close pair (w / r^2) and the factor as 1/r^4 more, so the
explicit shift has no bound of its own, and where |u| dt is a good part of l0 it
overshoots: the dam break (A = 2, R = 0.2, |u| dt up to 0.3 l0 in the run-up jet)
shifted a particle 0.85 l0 in one step at 0.42 l0 from its neighbour, closed a pair to
0.19 l0 and ran away at t = 0.30 s (40.8 m/s); with the limit it runs to t = 1 s. A
pair 0.3 l0 apart at |u| dt = 0.5 l0 would be shifted 1089 l0 (tests/test_effects.py).
It left Hysing's case 1 at R = 10 l0, a slow flow, as it was (the same peak, 0.28539
m/s).

Free-surface particles (p = 0 rows) are not shifted: their neighbourhood is cut by the
surface, and g would carry them out of the liquid. Nor are particles with the other
fluid within re: shifted across the interface, gas and liquid mixed, and the coarse 57:1
bubble (l0 = 4e-4 m) broke up at t = 0.048 s (at 0.134 s unshifted); with the interface
left alone it runs its whole 0.2 s. The velocity is not interpolated to the shifted
position (a shift is a small fraction of |u| dt). Off by default (A = 0: no kernel); A =
2 is Skillen et al.'s value.
"""

import taichi as ti

from ..operators import weight
from ..particles import Kind
from ..runtime import REAL, serial_light_loops


@ti.data_oriented
class Shifting:
    name = "shifting"
    nearest_fraction = 0.25   # a shift moves a particle at most this part of its nearest gap

    def __init__(self, particles, neighbors, lattice, numerics, walls=None, liquid=0):
        self.p, self.nb = particles, neighbors
        self.walls, self.has_walls = walls, walls is not None
        self.liquid = liquid                    # the fluid the anti-pairing term acts on
        self.re = lattice.re_n
        self.w_l0 = numerics.re_number_density - 1.0   # w(l0)
        self.pairing = float(numerics.shifting_pairing)   # R of the anti-pairing factor
        # g's components (twice with the factor: without and with it)
        self.sums = particles.dim * (2 if self.pairing > 0.0 else 1)
        self.coefficient = numerics.shifting * particles.dim * lattice.spacing / lattice.n0
        self.shift = ti.Vector.field(particles.dim, REAL, particles.capacity)

    @staticmethod
    def wanted(numerics) -> bool:
        return numerics.shifting > 0.0

    @ti.func
    def _add(self, rij, r, acc: ti.template()):
        # acc: g without, then (only with the anti-pairing factor) with it, dim each;
        # then the counts of the other fluid's neighbours and of free-surface neighbours,
        # and the distance to the nearest neighbour
        acc[self.sums + 2] = ti.min(acc[self.sums + 2], r)
        w = weight(r, self.re)
        for a in ti.static(range(self.p.dim)):
            acc[a] += rij[a] * w / (r * r)
        if ti.static(self.pairing > 0.0):
            f = 1.0 + self.pairing * (w / self.w_l0) ** 4
            for a in ti.static(range(self.p.dim)):
                acc[self.p.dim + a] += rij[a] * w * f / (r * r)

    @ti.func
    def _pair(self, i, j, rij, r, acc: ti.template()):
        kind = self.p.kind[j]
        if kind != Kind.INACTIVE:
            self._add(rij, r, acc)
            if kind == Kind.FLUID and self.p.fluid[j] != self.p.fluid[i]:
                acc[self.sums] += 1.0
            if ti.static(self.pairing > 0.0):
                if kind == Kind.FLUID and self.p.free_surface[j] == 1:
                    acc[self.sums + 1] += 1.0

    @ti.func
    def _virtual_pair(self, i, xv, riv, r, layer, acc: ti.template()):
        self._add(riv, r, acc)

    @ti.kernel
    def apply(self, dt: REAL):
        p = self.p
        d = ti.static(p.dim)
        for i in range(p.count[None]):
            self.shift[i] = ti.Vector.zero(REAL, p.dim)
            if p.kind[i] == Kind.FLUID and p.free_surface[i] == 0:
                acc = ti.Vector.zero(REAL, self.sums + 3)
                acc[self.sums + 2] = self.re
                self.nb.for_each(i, self.re, self._pair, acc)
                if ti.static(self.has_walls):
                    self.walls.for_each(i, p.position[i], self.re, self._virtual_pair, acc)
                if acc[self.sums] == 0.0:
                    g = ti.Vector([acc[a] for a in ti.static(range(d))])
                    if ti.static(self.pairing > 0.0):
                        if p.fluid[i] == self.liquid and acc[self.sums + 1] == 0.0:
                            g = ti.Vector([acc[d + a] for a in ti.static(range(d))])
                    shift = -self.coefficient * p.velocity[i].norm() * dt * g
                    # at most a quarter of the gap to the nearest neighbour (why: docstring)
                    limit = self.nearest_fraction * acc[self.sums + 2]
                    if shift.norm() > limit:
                        shift *= limit / shift.norm()
                    self.shift[i] = shift
        ti.loop_config(serialize=ti.static(serial_light_loops()))
        for i in range(p.count[None]):
            if p.kind[i] == Kind.FLUID:
                p.position[i] += self.shift[i]
                self.nb.track_displacement(i)
