"""The pressure Poisson equation, assembled as a sparse system A p = b.

With the MPS Laplacian lap(p)_i = c sum_j (p_j - p_i) w_ij, c = 2d/(lambda n0_lap),
the PPE  -(1/rho_i) lap(p)_i + kappa (p_i - p_i^k) / dt^2 = S_i  (kappa: compressibility,
acting on the change of pressure over the step, so a steady pressure field, such as the
1000 Pa of a pipe, is not pulled towards 0; it also keeps A definite when no free surface
anchors the pressure) becomes, per row i (fluid or wall, not free surface),

    (sum_j w_ij + k_i) p_i - sum_j w_ij p_j = rho_i S_i / c + k_i p_i^k,
    k_i = rho_i kappa / (c dt^2),

summed over fluid and wall neighbours within re_laplacian (dummies carry no
pressure). Free-surface particles are Dirichlet rows with the imposed pressure (0);
their columns move to the right-hand side, so A stays symmetric positive definite and
CG applies.

A free-surface particle has n*_i < beta n0 (Koshizuka & Oka). With surface_asymmetry > 0
(0.5; off by default) it must also pass an arrangement test, after the idea of Khayyer,
Gotoh & Shao (2009) that an inner particle's neighbours are nearly symmetric: it lacks
at least what a particle of a flat surface's first row lacks (n*_i <= n*_flat: a
droplet, a filament), or its neighbours are one-sided, |sum_j w_ij e_ij| >=
surface_asymmetry x the same sum for the flat surface's first row (e_ij the unit vector
to j, re_n, walls and dummies counted as in n*; both flat-surface values are lattice
sums, operators.py). With n* alone, inner particles of a still column with a few
percent too little n* but nearly symmetric neighbours (|sum w e| <= 0.1 of a flat
surface's) became p = 0 rows (1892 such rows over 2000 steps of the hydrostatic scene,
up to 8 at once; 40 with the test), and in a tank filled to the lid such a row near
the lid set off a pressure jump of 2.5 -> 175 kPa in one step. It is not the default:
those p = 0 rows also relieve a start with overlapping particles, and without them the
Eq. (4) source kicked 94 pairs 0.5 l0 apart to 14.9 m/s in the first step (7.6 with n*
alone; BENCHMARKS.md).

With ``numerics.gradient_correction`` (pressure/gradient.py) the free surface is placed
half a spacing beyond a free-surface particle, where its slab of fluid ends, instead of
at its centre. Its row becomes the Laplace equation with one more neighbour, a ghost at
p = 0 a distance l0/2 along the outward normal (-s_i/|s_i|, s_i = sum_j w_ij r_ij over
the row's neighbours):

    (sum_j w_ij + |s_i| / (l0/2)) p_i - sum_j w_ij p_j = 0,

which for a linear pressure gives p_i = l0/2 |grad p| along the normal (rho g l0/2 under
a flat surface at rest). The row keeps A symmetric and strictly diagonally dominant. Why:
the corrected gradient is exact, so with p = 0 at the centre the still column's
pressure fell by rho g l0/2 (7.1% L2 error at l0 = 0.02 m); the plain sum's error at
the surface had happened to make up for it. A free-surface particle with s_i = 0 (no
neighbour), and a wall particle flagged free surface, keep p = 0.

Wall particles with no fluid (or mirror) neighbour are left out of the system
(EXCLUDED). The rows are stored once per step (column index and w_ij) so each solver
iteration is a plain sparse product.

With two fluids (pressure/two_fluid.py) every row is assembled once and solved in two
passes, gas then liquid, each with its own unknowns.

A closed scene full of fluid has no Dirichlet row: the PPE fixes the pressure only up to
a constant, and the compressibility term alone let it drift (6.4e7 Pa after 0.5 s in a
full 0.2 m tank of water, against rho g H = 2 kPa). There the solved pressure is shifted
so that its minimum over the fluid is 0 (the gauge of a free surface at the top);
gradients, and so the motion, do not depend on it.
"""

import taichi as ti

from ..operators import weight, wendland
from ..particles import EXCLUDED, Kind
from ..runtime import REAL
from .solvers import SOLVERS
from .source import SOURCES

FILM_ASYMMETRY = 0.5   # the arrangement test's one-sidedness (surface_asymmetry's 0.5)


@ti.data_oriented
class PressurePoisson:
    def __init__(self, particles, neighbors, lattice, numerics, walls=None, coupling=None,
                 open_ends=False):
        self.p, self.nb, self.lat, self.num = particles, neighbors, lattice, numerics
        self.walls = walls                     # effects.walls.VirtualWall or None
        self.has_walls = walls is not None
        self.coupling = coupling               # pressure.two_fluid.TwoFluidCoupling or None
        self.two_fluid = coupling is not None
        self.open_ends = open_ends             # inlet/outlet mirrors impose pressures
        self.arrangement = numerics.free_surface and numerics.surface_asymmetry > 0.0
        self.surface_offset = numerics.free_surface and numerics.gradient_correction
        # a film over the gas: the arrangement sum and the gas's side (_film_surface)
        self.film = numerics.free_surface and self.two_fluid
        self.sided = self.arrangement or self.film
        self.pair_sums = 9 + (particles.dim if self.sided else 0)   # see _pair
        self.gas_slot = self.pair_sums
        self.pair_sums += particles.dim if self.film else 0
        self.normal_slot = self.pair_sums
        self.pair_sums += particles.dim if self.surface_offset else 0
        # two fluids: the liquid rows at the gas read their source's n at re_iface
        # (two_fluid.py, "The liquid's source at the gas"): n* and n^k in two slots
        self.interface_reading = self.two_fluid and \
            numerics.re_interface_source != numerics.re_number_density
        self.iface_slot = self.pair_sums
        self.pair_sums += 2 if self.interface_reading else 0
        self.iface_scale = lattice.n0 / lattice.n0_iface
        # two fluids: the gas rows read n* and n^k with the Wendland weight (two_fluid.py,
        # "The gas's source"), in two slots
        self.gas_wendland = self.two_fluid and numerics.gas_source_weight == "wendland"
        self.wendland_slot = self.pair_sums
        self.pair_sums += 2 if self.gas_wendland else 0
        self.wendland_scale = lattice.n0 / lattice.n0_wendland
        self.dirichlet_rows = ti.field(ti.i32, ())
        # free-surface rows of the last solve: p = 0 there, or half a spacing out with the
        # surface offset; either anchors the pressure level (no gauge, negative p clipped)
        self.surface_rows = 0
        cap, width = particles.capacity, neighbors.max_neighbors
        self.source = SOURCES[numerics.source_term](
            particles, lattice, numerics, readings=self.interface_reading or self.gas_wendland)
        self.col = ti.field(ti.i32, (cap, width))
        self.w = ti.field(REAL, (cap, width))
        self.row_length = ti.field(ti.i32, cap)
        self.diag = ti.field(REAL, cap)
        self.rhs = ti.field(REAL, cap)
        self.unknown = ti.field(ti.i8, cap)      # 1: pressure solved; 0: imposed or none
        self.scale = 1.0 / (2.0 * particles.dim / (lattice.lam * lattice.n0_lap))
        self.solver = SOLVERS[numerics.solver](self, numerics)
        self.dt = ti.field(REAL, ())  # read by the pair task, which takes no extra arguments
        self._last_dt = None
        self.name = f"ppe.assemble({self.source.name})"

    @ti.func
    def _pair(self, i, j, rij, r, acc: ti.template()):
        # acc = [n*, n^k, diag, row length, sum_j (u_j - u_i).r_ij w / r^2,
        #        fluid or mirror neighbours within re_lap, n~ (own fluid and walls),
        #        gas neighbours within re_lap, sum w over the gas fluid's particles (re_n),
        #        sum w e_ij (re_n; dim components, only with the free surface's arrangement
        #        test or two fluids), sum w e_ij over the gas (re_lap; dim components, only
        #        with two fluids), sum w r_ij (re_lap, the row's neighbours; dim components,
        #        only with the surface offset), n* and n^k at re_iface (only with two
        #        fluids), n* and n^k with the Wendland weight (two fluids)]
        kind_j = self.p.kind[j]
        if kind_j != Kind.INACTIVE:
            acc[0] += weight(r, self.lat.re_n)
            if ti.static(self.interface_reading):
                acc[self.iface_slot] += weight(r, self.lat.re_iface)
            if ti.static(self.gas_wendland):
                acc[self.wendland_slot] += wendland(r, self.lat.re_n)
            if ti.static(self.sided):
                for a in ti.static(range(self.p.dim)):
                    acc[9 + a] += weight(r, self.lat.re_n) * rij[a] / r
            if ti.static(self.two_fluid):
                if not self.coupling.is_foreign(i, j):
                    acc[6] += weight(r, self.lat.re_n)
                if self.coupling.is_gas_particle(j):
                    acc[8] += weight(r, self.lat.re_n)
            if ti.static(self.source.needs_start_density):
                r_start = (rij - self.dt[None] * (self.p.velocity[j] - self.p.velocity[i])).norm()
                if r_start > 0.0:
                    acc[1] += weight(r_start, self.lat.re_n)
                    if ti.static(self.interface_reading):
                        acc[self.iface_slot + 1] += weight(r_start, self.lat.re_iface)
                    if ti.static(self.gas_wendland):
                        acc[self.wendland_slot + 1] += wendland(r_start, self.lat.re_n)
            if ti.static(self.source.needs_divergence):
                if kind_j != Kind.DUMMY and r < self.lat.re_grad:
                    du = self.p.velocity[j] - self.p.velocity[i]
                    acc[4] += du.dot(rij) * weight(r, self.lat.re_grad) / (r * r)
            if kind_j != Kind.DUMMY and r < self.lat.re_lap:
                w = weight(r, self.lat.re_lap)
                if ti.static(self.two_fluid):
                    if self.coupling.is_gas(j):
                        acc[7] += 1.0
                        if ti.static(self.film):
                            for a in ti.static(range(self.p.dim)):
                                acc[self.gas_slot + a] += w * rij[a] / r
                    w *= self.coupling.pair_factor(i, j)
                if ti.static(self.surface_offset):
                    for a in ti.static(range(self.p.dim)):
                        acc[self.normal_slot + a] += w * rij[a]
                k = ti.cast(acc[3], ti.i32)
                self.col[i, k] = j
                self.w[i, k] = w
                acc[2] += w
                acc[3] += 1.0
                if kind_j == Kind.FLUID or kind_j == Kind.MIRROR:
                    acc[5] += 1.0

    @ti.func
    def _one_sided(self, n_star, acc: ti.template()):
        """The arrangement test of a low-n* row (see the module docstring): surface if it
        lacks at least what a flat surface's first row lacks, or if its neighbours are
        one-sided."""
        asymmetry = 0.0
        for a in ti.static(range(self.p.dim)):
            asymmetry += acc[9 + a] ** 2
        return n_star <= self.lat.n0_flat or \
            ti.sqrt(asymmetry) >= self.num.surface_asymmetry * self.lat.asymmetry_flat

    @ti.func
    def _film_surface(self, acc: ti.template()):
        """A low-n* liquid row with gas within re_lap (two_fluid.py: such rows are no free
        surface, their deficit a gap in the gas) is one all the same where its neighbours
        are one-sided, |s| >= FILM_ASYMMETRY x a flat surface's (s = sum_j w_ij e_ij), and
        the side it lacks, -s, faces away from the gas (s . sum_gas w e_ij > 0): the top
        of a liquid film over a bubble. Why: a film 3 l0 thick over a resting bubble
        (R = 6 l0) had no p = 0 row; its top row (n* = 0.68 n0) sank to -67 Pa against
        the gas's -1 Pa, and the gas pushed the film up at 0.3 m/s within 100 steps."""
        sided, towards_gas = 0.0, 0.0
        for a in ti.static(range(self.p.dim)):
            sided += acc[9 + a] ** 2
            towards_gas += acc[9 + a] * acc[self.gas_slot + a]
        return towards_gas > 0.0 and ti.sqrt(sided) >= FILM_ASYMMETRY * self.lat.asymmetry_flat

    @ti.func
    def _offset_surface_row(self, i, acc: ti.template()):
        """Free-surface row i with p = 0 half a spacing out (module docstring)."""
        s = ti.Vector([acc[self.normal_slot + a] for a in ti.static(range(self.p.dim))])
        if s.norm() > 0.0:
            self.diag[i] = acc[2] + s.norm() / (0.5 * self.lat.spacing)
            self.rhs[i] = 0.0
            self.unknown[i] = 1

    @ti.func
    def _virtual_pair(self, i, xv, riv, r, layer, acc: ti.template()):
        # A virtual wall site adds to the number density only: its pressure follows p_i
        # (zero normal gradient), so its Laplacian term vanishes.
        acc[0] += weight(r, self.lat.re_n)
        acc[6] += weight(r, self.lat.re_n)
        if ti.static(self.interface_reading):
            acc[self.iface_slot] += weight(r, self.lat.re_iface)
        if ti.static(self.gas_wendland):
            acc[self.wendland_slot] += wendland(r, self.lat.re_n)
        if ti.static(self.sided):
            for a in ti.static(range(self.p.dim)):
                acc[9 + a] += weight(r, self.lat.re_n) * riv[a] / r
        if ti.static(self.source.needs_start_density):
            acc[1] += weight(r, self.lat.re_n)
            if ti.static(self.interface_reading):
                acc[self.iface_slot + 1] += weight(r, self.lat.re_iface)
            if ti.static(self.gas_wendland):
                acc[self.wendland_slot + 1] += wendland(r, self.lat.re_n)

    @ti.kernel
    def _assemble(self):
        p = self.p
        dt = self.dt[None]
        radius = ti.max(self.lat.re_n, self.lat.re_lap, self.lat.re_grad)
        if ti.static(self.interface_reading):
            radius = ti.max(radius, self.lat.re_iface)
        if ti.static(self.source.needs_start_density):
            radius = self.nb.list_radius
        self.dirichlet_rows[None] = 0
        if ti.static(self.two_fluid):
            self.coupling.update_phase()
        for i in range(p.count[None]):
            kind = p.kind[i]
            self.unknown[i] = 0
            if ti.static(self.two_fluid):
                self.coupling.candidate[i] = 0
            if kind == Kind.FLUID or kind == Kind.WALL:
                acc = ti.Vector.zero(REAL, self.pair_sums)
                self.nb.for_each(i, radius, self._pair, acc)
                if ti.static(self.has_walls):
                    wall_radius = self.lat.re_n
                    if ti.static(self.interface_reading):
                        if acc[7] > 0.0:   # a row at the gas (the only one that reads re_iface)
                            wall_radius = ti.max(wall_radius, self.lat.re_iface)
                    self.walls.for_each(i, p.position[i], wall_radius, self._virtual_pair, acc)
                n_star = acc[0]
                p.number_density[i] = n_star
                self.row_length[i] = ti.cast(acc[3], ti.i32)
                surface = False
                if ti.static(self.num.free_surface):
                    surface = n_star < self.num.surface_beta * self.lat.n0
                    if ti.static(self.arrangement):
                        surface = surface and self._one_sided(n_star, acc)
                    if ti.static(self.two_fluid):
                        surface = surface and not self.coupling.is_gas(i) and \
                            (acc[7] == 0.0 or self._film_surface(acc))
                p.free_surface[i] = ti.cast(surface, ti.i8)
                rho, kappa = p.density[i], self.num.compressibility
                if ti.static(self.two_fluid):
                    rho, kappa = self.coupling.classify(i, acc[6], acc[7] > 0.0, acc[8])
                # kappa (p^{k+1} - p^k) / dt^2: compressibility acts on the change of p
                compress = rho * kappa * self.scale / (dt * dt)
                self.diag[i] = acc[2] + compress
                n_source, n_source_start, reading = n_star, acc[1], 0
                if ti.static(self.interface_reading):
                    if kind == Kind.FLUID and acc[7] > 0.0 and not self.coupling.is_gas(i):
                        n_source = acc[self.iface_slot] * self.iface_scale
                        n_source_start = acc[self.iface_slot + 1] * self.iface_scale
                        reading = 1
                if ti.static(self.gas_wendland):
                    if self.coupling.is_gas(i):
                        n_source = acc[self.wendland_slot] * self.wendland_scale
                        n_source_start = acc[self.wendland_slot + 1] * self.wendland_scale
                        reading = 2
                s = self.source.value(i, n_source, n_source_start, acc[4], dt, reading)
                self.rhs[i] = rho * s * self.scale + compress * p.pressure[i]
                if ti.static(self.two_fluid):
                    self.coupling.remember(i, compress, self.rhs[i])
                if kind == Kind.WALL and acc[5] == 0.0:
                    p.free_surface[i] = EXCLUDED
                    p.pressure[i] = 0.0
                elif surface:
                    p.pressure[i] = 0.0
                    ti.atomic_add(self.dirichlet_rows[None], 1)
                    if ti.static(self.surface_offset):
                        if kind == Kind.FLUID:
                            self._offset_surface_row(i, acc)
                elif acc[2] > 0.0:
                    if ti.static(self.two_fluid):
                        self.coupling.candidate[i] = 1
                    else:
                        self.unknown[i] = 1

    @ti.func
    def dropped(self, j):
        """Column j takes no part in the current solve (neither unknown nor imposed)."""
        return self.p.free_surface[j] == EXCLUDED

    def assemble(self, dt: float, step: int = 0, dt_previous: float | None = None):
        """Step ``step``'s matrix and source at its dt (``dt_previous``: the last step's)."""
        if dt != self._last_dt:
            self.dt[None] = self._last_dt = dt
        self.source.begin_step(step, dt, dt_previous or dt)
        self._assemble()

    def solve(self):
        """Solve in place (warm start from the last pressure); returns (iterations,
        relative residual); with two fluids the sum of both solves' iterations and the
        larger residual."""
        if not self.two_fluid:
            result = self.solver.solve()
        else:
            from .two_fluid import GAS_SOLVE, LIQUID_SOLVE

            total, worst = 0, 0.0
            for which in (GAS_SOLVE, LIQUID_SOLVE):
                self.coupling.select(which, self.unknown)
                iterations, residual = self.solver.solve()
                total, worst = total + iterations, max(worst, residual)
            result = (total, worst)
        self.surface_rows = int(self.dirichlet_rows[None])
        if not self.open_ends and self.surface_rows == 0:
            self._gauge()
        return result

    @ti.kernel
    def _gauge(self):
        """Shift the pressure so that its minimum over the fluid is 0 (closed scenes)."""
        p = self.p
        ti.loop_config(serialize=True)
        for _ in range(1):
            lowest = 1e300
            for i in range(p.count[None]):
                if p.kind[i] == Kind.FLUID:
                    lowest = ti.min(lowest, p.pressure[i])
            if lowest < 1e300:
                for i in range(p.count[None]):
                    if p.kind[i] == Kind.FLUID or p.kind[i] == Kind.WALL:
                        p.pressure[i] -= lowest
