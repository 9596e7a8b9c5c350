"""Stage (c): pressure-gradient correction, Eq. (6)-(7).

    grad(p)_i = d/n0 sum_j (p_j - p^_i) r_ij w(r_ij) / |r_ij|^2,   re = re_gradient
    u'_i = -(dt/rho_i) grad(p)_i;   u_i <- u*_i + u'_i;   r_i <- r*_i + dt u'_i

The paper's Eq. (6) writes p_j - p_i; by default (numerics.gradient = "min") we use
p^_i = min(p_i, p_j over the neighbours) as Koshizuka & Oka do, which makes every pair
force repulsive and suppresses the tensile clustering of the p_j - p_i form
(available as gradient = "difference"). Sums run over fluid and wall particles
(dummies carry no pressure). With two fluids (pressure/two_fluid.py) they take the
weight of Eq. (8), and each pair's pressure as :meth:`PressureGradient._pressure_seen`
says (the liquid as a wall for the gas, the gas across the Laplace jump for the
liquid). A liquid particle's gas neighbour also carries the pair factor f_ij = 2 rho_l /
(rho_l + rho_g); its term is f_ij (p_j - p_i) + (p_i - p^_i): the factor weighs the
pressure difference, and the min form's repulsion p_i - p^_i, a stabiliser the PPE does
not see, is the same for every neighbour. With (p_j - p^_i) f_ij the gas side repelled
twice as hard and pushed the first liquid row off the gas: in the coarse 1000:1 rise
(l0 = 4e-4 m) that row's number density over the liquid rose by 12% in 0.03 s (0.2%
with the split) and the gas grew by 11% in 0.05 s (5.6%); in Hysing's case 1 the peak
rise velocity was 18% high at R = 10 l0 (5.3%; BENCHMARKS.md).

With two fluids a free-surface row (p = 0) keeps p_j - p_i: there the liquid below can
be at a negative pressure (no negative-pressure clip with two fluids, solvers.py), and the
min form, which keeps only repulsion, then pushed the row out of the liquid. A film 3 l0
over a resting bubble (R = 6 l0, no gravity) rose at 0.134 m/s by step 400 (0.0038
with the p = 0 rows' p_j - p_i), and the free surface of a resting bubble's liquid rose by
0.3 l0 in 600 steps (stays). The min form elsewhere is needed: with p_j - p_i everywhere
the coarse 57:1 rise stopped at t = 0.059 s (BENCHMARKS.md). One fluid keeps the min form
on every row (the clip keeps p >= 0 there, so p^_i = p_i = 0 at a p = 0 row anyway).

With ``numerics.gradient_correction`` (one fluid; off by default) the pressure-difference
part is made exact for a linear field on any arrangement by the corrective matrix
(Randles & Libersky 1996; for MPS, Khayyer & Gotoh 2011):

    grad(p)_i = M_i^-1 sum_j (p_j - p_i) w_ij r_ij / |r_ij|^2
                + d/n0 (p_i - p^_i) sum_j w_ij r_ij / |r_ij|^2,
    M_i = sum_j w_ij r_ij r_ij^T / |r_ij|^2,

the sums over the same neighbours as Eq. (6) (the virtual wall sites add to M and to the
repulsion, their pressure being p_i). On the ideal lattice M_i = (n0/d) I and this is
Eq. (6) again. Why: the plain sum, normalised by n0, is exact only where the neighbours
sit on the lattice all round; next to a free surface, a wall's dummies and in a
disordered arrangement it is not, and that error drives the spurious currents of a
still column (half of them in a closed tank, BENCHMARKS.md). With the correction the
free surface's p = 0 moves half a spacing out (pressure/poisson.py). Where det M_i is below
``well_conditioned`` of the lattice's (a filament, a splash: the inverse would amplify
the noise; in 2D at re = 3.1 l0 the first row of a flat surface has 0.39, a fluid
corner 0.14) the plain sum is kept.

The light loop that moves the particles also collects the run's health numbers, so they
cost no extra launch.
"""

import taichi as ti

from ..operators import weight
from ..particles import Kind, carries_pressure
from ..runtime import REAL, serial_light_loops


@ti.data_oriented
class PressureGradient:
    name = "pressure_gradient"
    well_conditioned = 0.25   # det M_i / det M of the lattice below which the plain sum is used

    def __init__(self, particles, neighbors, lattice, numerics, bounds, walls=None,
                 coupling=None):
        self.p, self.nb = particles, neighbors
        self.walls, self.has_walls = walls, walls is not None
        self.coupling, self.two_fluid = coupling, coupling is not None
        self.re = lattice.re_grad
        self.coefficient = particles.dim / lattice.n0_grad
        self.use_min = numerics.gradient == "min"
        self.corrected = numerics.gradient_correction
        self.correction = ti.Vector.field(particles.dim, REAL, particles.capacity)
        self.p_hat = ti.field(REAL, particles.capacity)
        self.lo = ti.Vector([float(v) for v in bounds[0]], dt=REAL)
        self.hi = ti.Vector([float(v) for v in bounds[1]], dt=REAL)
        # [max speed, kinetic energy, non-finite particles, escaped particles, fluid count]
        self.health = ti.field(REAL, 5)


    @ti.func
    def _weight(self, i, r):
        w = 0.0
        if ti.static(self.two_fluid):
            w = self.coupling.gradient_weight(r, self.coupling.exponent(i))
        else:
            w = weight(r, self.re)
        return w

    @ti.func
    def _pressure_seen(self, i, j):
        """(p_j as i sees it, the pair's factor). With two fluids: a liquid particle sees
        the gas across the Laplace jump, with the density-weighted factor; a gas particle
        sees a liquid neighbour, a wall or the gas of another piece as a wall site that
        carries p_i (zero normal gradient, as in the gas's PPE: the paper's "for the gas,
        the liquid is treated as the walls are")."""
        pj, factor = self.p.pressure[j], 1.0
        if ti.static(self.two_fluid):
            if self.coupling.wall_site(i, j):
                pj = self.p.pressure[i]
            else:
                factor = self.coupling.pair_factor(i, j)
                pj = self.coupling.seen_pressure(i, j, pj)
        return pj, factor

    @ti.func
    def _min_pair(self, i, j, rij, r, acc: ti.template()):
        if carries_pressure(self.p.kind[j]):
            pj, _ = self._pressure_seen(i, j)
            acc = ti.min(acc, pj)

    @ti.func
    def _gradient_pair(self, i, j, rij, r, acc: ti.template()):
        if carries_pressure(self.p.kind[j]):
            pj, factor = self._pressure_seen(i, j)
            difference = pj - self.p_hat[i]
            if ti.static(self.two_fluid):
                # the pair's factor weighs p_j - p_i; the repulsion p_i - p^_i is the
                # same for every neighbour (why: the module's docstring)
                pi = self.p.pressure[i]
                difference = factor * (pj - pi) + (pi - self.p_hat[i])
            acc += difference * self._weight(i, r) / (r * r) * rij

    @ti.func
    def _corrected_terms(self, acc: ti.template(), difference, rij, w_r2):
        # acc = [sum (p_j - p_i) w r / r^2 (dim), sum w r / r^2 (dim), M (dim x dim)]
        d = ti.static(self.p.dim)
        for a in ti.static(range(d)):
            acc[a] += difference * w_r2 * rij[a]
            acc[d + a] += w_r2 * rij[a]
            for b in ti.static(range(d)):
                acc[2 * d + a * d + b] += w_r2 * rij[a] * rij[b]

    @ti.func
    def _corrected_pair(self, i, j, rij, r, acc: ti.template()):
        if carries_pressure(self.p.kind[j]):
            self._corrected_terms(acc, self.p.pressure[j] - self.p.pressure[i], rij,
                                  self._weight(i, r) / (r * r))

    @ti.func
    def _corrected_virtual(self, i, xv, riv, r, layer, acc: ti.template()):
        self._corrected_terms(acc, 0.0, riv, self._weight(i, r) / (r * r))   # p_v = p_i

    @ti.func
    def _corrected_gradient(self, i):
        """grad(p)_i with the corrective matrix on the difference part (module docstring)."""
        d = ti.static(self.p.dim)
        acc = ti.Vector.zero(REAL, d * (d + 2))
        self.nb.for_each(i, self.re, self._corrected_pair, acc)
        if ti.static(self.has_walls):
            self.walls.for_each(i, self.p.position[i], self.re, self._corrected_virtual, acc)
        difference = ti.Vector([acc[a] for a in ti.static(range(d))])
        repulsion = ti.Vector([acc[d + a] for a in ti.static(range(d))])
        m = ti.Matrix([[acc[2 * d + a * d + b] for b in ti.static(range(d))]
                       for a in ti.static(range(d))])
        grad = self.coefficient * difference
        if m.determinant() > self.well_conditioned * self.coefficient ** (-d):
            grad = m.inverse() @ difference
        return grad + self.coefficient * (self.p.pressure[i] - self.p_hat[i]) * repulsion

    @ti.func
    def _virtual_gradient(self, i, xv, riv, r, layer, acc: ti.template()):
        # A virtual wall site carries p_i (effects/walls.py): with p^_i it repels i.
        acc += (self.p.pressure[i] - self.p_hat[i]) * self._weight(i, r) / (r * r) * riv

    @ti.kernel
    def correct(self, dt: REAL):
        p = self.p
        for i in range(p.count[None]):
            if p.kind[i] == Kind.FLUID:
                p_hat = p.pressure[i]
                if ti.static(self.use_min):
                    # two fluids: a p = 0 row keeps p_j - p_i (module docstring)
                    if ti.static(not self.two_fluid) or p.free_surface[i] != 1:
                        self.nb.for_each(i, self.re, self._min_pair, p_hat)
                self.p_hat[i] = p_hat
                coefficient, rho = self.coefficient, p.density[i]
                if ti.static(self.two_fluid):
                    coefficient = p.dim / self.coupling.gradient_normaliser(self.coupling.exponent(i))
                    rho = self.coupling.phase_density(i)
                if ti.static(self.corrected):
                    self.correction[i] = -dt / rho * self._corrected_gradient(i)
                else:
                    grad = ti.Vector.zero(REAL, p.dim)
                    self.nb.for_each(i, self.re, self._gradient_pair, grad)
                    if ti.static(self.has_walls):
                        self.walls.for_each(i, p.position[i], self.re, self._virtual_gradient, grad)
                    self.correction[i] = -dt / rho * coefficient * grad
        for k in ti.static(range(5)):
            self.health[k] = 0.0
        ti.loop_config(serialize=ti.static(serial_light_loops()))
        for i in range(p.count[None]):
            if p.kind[i] == Kind.FLUID:
                v = p.velocity[i] + self.correction[i]
                p.velocity[i] = v
                p.position[i] += dt * self.correction[i]
                self.nb.track_displacement(i)
                speed2 = v.norm_sqr()
                ti.atomic_max(self.health[0], ti.sqrt(speed2))
                ti.atomic_add(self.health[1], 0.5 * p.density[i] * speed2)
                ti.atomic_add(self.health[4], 1.0)
                if not (speed2 == speed2 and speed2 < 1e300):
                    ti.atomic_add(self.health[2], 1.0)
                outside = False
                for a in ti.static(range(p.dim)):
                    if p.position[i][a] < self.lo[a] or p.position[i][a] > self.hi[a]:
                        outside = True
                if outside:
                    ti.atomic_add(self.health[3], 1.0)
