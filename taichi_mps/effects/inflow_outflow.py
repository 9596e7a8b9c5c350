"""Pressure-fixed inflow and outflow planes (the paper's Sec. 2.3, after Shibata et al.).

Each plane has a position along x, an inward normal and an imposed gauge pressure.
Every step, after the correction, one serialized kernel keeps the boundary:

1. Mirror particles. Every fluid particle within l0 of a plane gets images at 1, 2, ...
   K l0 beyond it (kind MIRROR; K = ceil(re_max / l0), 4 for re = 3.1 l0), carrying the
   particle's velocity and the pressure continued linearly through the plane, p_plane +
   g (depth < 0), g the slope of the line through p_plane fitted to the fluid of its row
   within K l0 of the plane (the last solve's pressure). They complete the
   neighbourhoods of the particles at the plane (all operators, up to the largest
   radius: with only two layers the pressure gradient there is one-sided and pushes the
   particles out) and enter the PPE and the pressure gradient as Dirichlet neighbours
   (the approach of the open PolyMPS code, whose mirrors carry p_plane itself). They are
   rebuilt every step, and in between they move with their particle's velocity in the
   prediction, as the fluid does (explicit.py). Left in place, each lay u dt farther
   from its particle than l0 in the PPE: in the coarse pipe at the viscous step the
   inlet's fluid read n* = 0.983 n0 (the outlet's 1.05), the steepest descent (4.)
   placed new particles 0.019 l0 nearer their parents to make up for it, and the pipe,
   whose divergence source does not see a density error, filled with fluid 1.3% denser
   within 4 s (BENCHMARKS.md, "The mirrors in the prediction"). When two particles of
   a row are inside the band, the first image of the deeper one would land on the
   other: such a particle gets no images (the other's cover the spot).

   Why the continuation: mirrors all at p_plane are a Dirichlet zone K l0 deep, and the
   fluid's pressure met p_plane about 1.3 l0 beyond the plane, not at it: in the 0.6 m
   test pipe (l0 = 0.02 m, 300 Pa) the interior gradient was 476-480 Pa/m against 500,
   and the flow lagged the series solution by 1.4% (plain gradient, which overstates a
   gradient by ~1.7% on the sheared arrangement and so hid most of it) to 2.9% (the
   corrected gradient) of u_max. With the continuation the gradient is 496-497 Pa/m
   (BENCHMARKS.md). The slope lags the solve by one step.
2. Outflow. A fluid particle that has crossed a plane (d < 0) is removed; its slot is
   reused.
3. Inflow, where space opens up. The channel's lattice rows are followed at the inlet:
   when the most upstream particle of a row is l0 or more inside the pipe, a new
   particle is created l0 behind it (it inherits its velocity and pressure), unless that
   spot is within ``MIN_GAP`` of another particle (then it waits for the next step).
4. Steepest descent. The new particle is then moved down the gradient of
   J = sum_k (n_k - n0)^2 over itself and its neighbours (dn_k/dx_new = w'(r) e_r;
   Gauss-Newton steps of at most 0.2 l0, kept inside the inlet band, its row and the
   channel; a step must lower J), so it is neither too close to nor too far from its
   neighbours; a step that would bring it within ``MIN_GAP`` of a neighbour is refused.

Particle slots come from ParticleSet.allocate; running out of capacity is counted in
ParticleSet.overflow and stops the run with a clear error.
"""

import math

import taichi as ti

from ..particles import Kind
from ..runtime import REAL

DESCENT_STEPS = 6
MIN_GAP = 0.5  # l0: a new particle never comes closer than this to another


@ti.data_oriented
class InflowOutflow:
    name = "inflow_outflow"

    def __init__(self, particles, neighbors, lattice, pipe):
        self.p, self.nb, self.lat = particles, neighbors, lattice
        self.l0 = lattice.spacing
        self.layers = int(math.ceil(max(lattice.re_n, lattice.re_grad, lattice.re_lap) / self.l0 - 1e-9))
        self.inlet_x, self.outlet_x = float(pipe.lo[0]), float(pipe.hi[0])
        self.inlet_pressure, self.outlet_pressure = pipe.inlet_pressure, pipe.outlet_pressure
        self.y0 = float(pipe.lo[1])
        self.y_lo = float(pipe.lo[1]) + 0.25 * self.l0
        self.y_hi = float(pipe.hi[1]) - 0.25 * self.l0
        cap = particles.capacity
        self.rows = int(pipe.counts[1])
        self.row_first = ti.field(ti.i32, self.rows)    # most upstream particle of each row
        self.parent = ti.field(ti.i32, cap)        # new particle k -> its parent's index
        self.created = ti.field(ti.i32, cap)       # indices of this step's new particles
        self.spawn = ti.Vector.field(2, REAL, cap)  # where each new particle started
        self.counts = ti.field(ti.i32, 3)          # this step: [created, removed, mirrors]
        # per plane and row: [sum (p - p_plane) d, sum d^2] over the fluid within K l0
        self.slope_sums = ti.Vector.field(2, REAL, (2, self.rows))
        self.totals = [0, 0]                       # created, removed over the run

    @staticmethod
    def wanted(scene) -> bool:
        return scene.pipe_geometry is not None

    # -- helpers --------------------------------------------------------------------------
    @ti.func
    def depth(self, x, plane: ti.template()):
        """Distance inside the pipe from the plane (0: inlet, 1: outlet); < 0 outside."""
        d = 0.0
        if ti.static(plane == 0):
            d = x[0] - self.inlet_x
        else:
            d = self.outlet_x - x[0]
        return d

    @ti.func
    def row(self, x):
        """The channel's lattice row that x is in."""
        r = ti.cast(ti.floor((x[1] - self.y0) / self.l0), ti.i32)
        return ti.min(ti.max(r, 0), self.rows - 1)

    @ti.func
    def plane_pressure(self, plane: ti.template()):
        value = self.inlet_pressure
        if ti.static(plane == 1):
            value = self.outlet_pressure
        return value

    @ti.func
    def inward(self, plane: ti.template()):
        n = ti.Vector([1.0, 0.0], dt=REAL)
        if ti.static(plane == 1):
            n = ti.Vector([-1.0, 0.0], dt=REAL)
        return n

    @ti.func
    def copy_particle(self, src, dst, position, kind):
        p = self.p
        p.position[dst] = position
        p.velocity[dst] = p.velocity[src]
        p.pressure[dst] = p.pressure[src]
        p.number_density[dst] = p.number_density[src]
        p.fluid[dst] = p.fluid[src]
        p.density[dst] = p.density[src]
        p.viscosity[dst] = p.viscosity[src]
        p.free_surface[dst] = 0
        p.kind[dst] = ti.cast(kind, ti.i8)

    @ti.func
    def _pair(self, x, xj, e_j, acc: ti.template()):
        """One neighbour at xj of the new particle at x. e_j >= -1e29: xj is a fluid or
        wall particle whose own density error, with the new particle at x, is e_j plus
        w(|x - xj|); it adds its residual to J. acc = [n_new, dn/dx, dn/dy,
        J_neighbours, (J^T r)_x, (J^T r)_y, H_xx, H_xy, H_yy, min distance]."""
        rij = x - xj
        r = rij.norm()
        if r > 0.0:
            acc[9] = ti.min(acc[9], r)
            if r < self.lat.re_n:
                w = self.lat.re_n / r - 1.0
                g = -self.lat.re_n / (r * r * r) * rij      # grad_x of w(|x - x_j|)
                acc[0] += w
                acc[1] += g[0]
                acc[2] += g[1]
                if e_j > -1e29:
                    res = e_j + w
                    acc[3] += res * res
                    acc[4] += res * g[0]
                    acc[5] += res * g[1]
                    acc[6] += g[0] * g[0]
                    acc[7] += g[0] * g[1]
                    acc[8] += g[1] * g[1]

    @ti.func
    def _objective(self, x, q, acc: ti.template()):
        """J = (n_new - n0)^2 + sum_k (n_k - n0)^2 and its Gauss-Newton pieces at x. The
        neighbours are the parent's (and their would-be inlet mirrors), the parent, the
        other new particles and the new particle's own mirrors (fixed distances). A
        neighbour's n_k is its number density from this step's PPE, which counted the
        parent's first mirror, at the spot where the new particle started, instead."""
        a = self.parent[q]
        x0 = self.spawn[q]
        for k in range(self.nb.neighbor_count[a] + 1):
            j = a
            if k < self.nb.neighbor_count[a]:
                j = self.nb.neighbor[a, k]
            kind = self.p.kind[j]
            if kind == Kind.FLUID or kind == Kind.WALL or kind == Kind.DUMMY:
                xj = self.p.position[j]
                e_j = -1e30
                if kind != Kind.DUMMY:
                    r0 = (xj - x0).norm()
                    w0 = 0.0
                    if r0 > 0.0 and r0 < self.lat.re_n:
                        w0 = self.lat.re_n / r0 - 1.0
                    e_j = self.p.number_density[j] - w0 - self.lat.n0
                self._pair(x, xj, e_j, acc)
                d = self.depth(xj, 0)
                if kind == Kind.FLUID and d >= 0.0 and d < self.l0:
                    for m in range(1, self.layers + 1):
                        self._pair(x, xj - m * self.l0 * self.inward(0), -1e30, acc)
        for other in range(self.counts[0]):
            if other != q:
                self._pair(x, self.p.position[self.created[other]], -1e30, acc)
        for m in range(1, self.layers + 1):
            if m * self.l0 < self.lat.re_n:
                acc[0] += self.lat.re_n / (m * self.l0) - 1.0

    @ti.func
    def _cost(self, acc):
        return (acc[0] - self.lat.n0) ** 2 + acc[3]

    @ti.func
    def _descend(self, q):
        i = self.created[q]
        for _ in range(DESCENT_STEPS):
            x = self.p.position[i]
            acc = ti.Vector.zero(REAL, 10)
            acc[9] = 1e30
            self._objective(x, q, acc)
            e = acc[0] - self.lat.n0
            # Gauss-Newton: H dx = -J^T r with H = sum g g^T over all residuals.
            bx = e * acc[1] + acc[4]
            by = e * acc[2] + acc[5]
            hxx = acc[1] * acc[1] + acc[6]
            hxy = acc[1] * acc[2] + acc[7]
            hyy = acc[2] * acc[2] + acc[8]
            det = hxx * hyy - hxy * hxy
            if det > 0.0:
                step = ti.Vector([-(hyy * bx - hxy * by) / det, -(hxx * by - hxy * bx) / det])
                length = step.norm()
                if length > 0.2 * self.l0:
                    step *= 0.2 * self.l0 / length
                trial = x + step
                trial[0] = ti.min(ti.max(trial[0], self.inlet_x), self.inlet_x + 0.999 * self.l0)
                # Stay in the parent's row: a particle that slid into the next row would
                # leave its own row looking empty, and a second one would be created.
                y_row = self.p.position[self.parent[q]][1]
                trial[1] = ti.min(ti.max(trial[1], y_row - 0.3 * self.l0), y_row + 0.3 * self.l0)
                trial[1] = ti.min(ti.max(trial[1], self.y_lo), self.y_hi)
                check = ti.Vector.zero(REAL, 10)
                check[9] = 1e30
                self._objective(trial, q, check)
                if check[9] >= MIN_GAP * self.l0 and self._cost(check) < self._cost(acc):
                    self.p.position[i] = trial

    @ti.func
    def _occupied(self, i, plane: ti.template()):
        """True when a fluid particle already sits where i's first image would go (two
        particles of one row inside the band): that particle's images cover the spot."""
        spot = self.p.position[i] - self.l0 * self.inward(plane)
        taken = False
        for k in range(self.nb.neighbor_count[i]):
            j = self.nb.neighbor[i, k]
            if self.p.kind[j] == Kind.FLUID and (self.p.position[j] - spot).norm() < MIN_GAP * self.l0:
                taken = True
        return taken

    # -- the kernels --------------------------------------------------------------------------
    @ti.kernel
    def initial_pressure(self):
        """The pressure of the fluid at rest the instant the ends are opened: linear from
        inlet to outlet (a consistent start and a warm start for the first solve)."""
        length = self.outlet_x - self.inlet_x
        for i in range(self.p.count[None]):
            kind = self.p.kind[i]
            if kind == Kind.FLUID or kind == Kind.WALL:
                t = ti.min(ti.max((self.p.position[i][0] - self.inlet_x) / length, 0.0), 1.0)
                self.p.pressure[i] = (1.0 - t) * self.inlet_pressure + t * self.outlet_pressure

    @ti.kernel
    def upkeep(self):
        ti.loop_config(serialize=True)
        for _ in range(1):
            p = self.p
            for k in ti.static(range(3)):
                self.counts[k] = 0
            n = p.count[None]
            # Old mirrors and particles that left through a plane go.
            for i in range(n):
                if p.kind[i] == Kind.MIRROR:
                    p.release(i)
                elif p.kind[i] == Kind.FLUID:
                    if self.depth(p.position[i], 0) < 0.0 or self.depth(p.position[i], 1) < 0.0:
                        p.release(i)
                        self.counts[1] += 1
            # Inflow: find each row's most upstream particle near the inlet ...
            for r in range(self.rows):
                self.row_first[r] = -1
            for i in range(n):
                if p.kind[i] == Kind.FLUID and self.depth(p.position[i], 0) < 3.0 * self.l0:
                    r = self.row(p.position[i])
                    first = self.row_first[r]
                    if first < 0 or p.position[i][0] < p.position[first][0]:
                        self.row_first[r] = i
            # ... and put a new particle l0 behind it once it is l0 inside.
            for r in range(self.rows):
                first = self.row_first[r]
                if first >= 0 and self.depth(p.position[first], 0) >= self.l0:
                    slot = p.allocate()
                    if slot >= 0:
                        self.copy_particle(first, slot,
                                           p.position[first] - self.l0 * self.inward(0), Kind.FLUID)
                        q = self.counts[0]
                        self.created[q] = slot
                        self.parent[q] = first
                        self.spawn[q] = p.position[slot]
                        room = ti.Vector.zero(REAL, 10)
                        room[9] = 1e30
                        self._objective(p.position[slot], q, room)
                        if room[9] >= MIN_GAP * self.l0:
                            self.counts[0] += 1
                        else:  # no room yet: try again next step
                            p.release(slot)
            for q in range(self.counts[0]):
                self._descend(q)
            # Each row's pressure slope at each plane, for the mirrors' pressure.
            for plane, r in ti.ndrange(2, self.rows):
                self.slope_sums[plane, r] = ti.Vector.zero(REAL, 2)
            m = p.count[None]
            for i in range(m):
                if p.kind[i] == Kind.FLUID:
                    for plane in ti.static(range(2)):
                        d = self.depth(p.position[i], plane)
                        if d >= 0.0 and d < self.layers * self.l0:
                            excess = p.pressure[i] - self.plane_pressure(plane)
                            self.slope_sums[plane, self.row(p.position[i])] += ti.Vector([excess * d, d * d])
            # Mirrors of the fluid within l0 of each plane.
            for i in range(m):
                if p.kind[i] == Kind.FLUID:
                    for plane in ti.static(range(2)):
                        d = self.depth(p.position[i], plane)
                        if d >= 0.0 and d < self.l0 and not self._occupied(i, plane):
                            for k in range(1, self.layers + 1):
                                slot = p.allocate()
                                if slot >= 0:
                                    self.copy_particle(
                                        i, slot, p.position[i] - k * self.l0 * self.inward(plane),
                                        Kind.MIRROR,
                                    )
                                    sums = self.slope_sums[plane, self.row(p.position[i])]
                                    slope = 0.0
                                    if sums[1] > 0.0:
                                        slope = sums[0] / sums[1]
                                    p.pressure[slot] = self.plane_pressure(plane) + slope * (d - k * self.l0)
                                    self.counts[2] += 1

    def run(self):
        self.upkeep()
        created, removed, _ = (int(v) for v in self.counts.to_numpy())
        self.totals[0] += created
        self.totals[1] += removed
