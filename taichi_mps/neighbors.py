"""Neighbour search: a cell grid (counting sort + prefix sum) feeding a Verlet list.

The grid bins particles into cells of size ``cutoff + skin``; the list keeps, for every
fluid and wall particle, the particles within that distance. Every operator runs over
the list through :meth:`NeighborList.for_each`, which re-measures each pair with the
current positions and keeps those within the radius asked for, so the list stays
exact as long as no particle has moved more than ``skin / 2`` since it was built
(:meth:`NeighborList.update` checks that and rebuilds).

The counting sort runs serialized: it is cheap (O(N + cells)), keeps the neighbour
order, and hence every sum, deterministic.
"""


import numpy as np
import taichi as ti

from . import operators
from .particles import Kind
from .runtime import REAL


class NeighborOverflow(RuntimeError):
    pass


@ti.data_oriented
class NeighborList:
    def __init__(self, particles, cutoff: float, skin: float, lo, hi, spacing: float):
        dim = particles.dim
        self.p = particles
        self.dim = dim
        self.list_radius = cutoff + skin
        self.skin = skin
        self.cell_size = self.list_radius
        self.lo = np.asarray(lo, float)
        self.cells = np.maximum(
            np.ceil((np.asarray(hi, float) - self.lo) / self.cell_size).astype(int), 1
        )
        ncell = int(np.prod(self.cells))
        # Room for the neighbours of a lattice site at 2x compression, plus margin.
        lattice = len(operators.lattice_offsets(dim, self.list_radius / spacing))
        self.max_neighbors = int(2 * lattice + 16)

        cap = particles.capacity
        self.cell_count = ti.field(ti.i32, ncell)
        self.cell_start = ti.field(ti.i32, ncell + 1)
        self.sorted_id = ti.field(ti.i32, cap)
        self.neighbor = ti.field(ti.i32, (cap, self.max_neighbors))
        self.neighbor_count = ti.field(ti.i32, cap)
        self.reference = ti.Vector.field(dim, REAL, cap)   # positions at the last build
        self.overflow = ti.field(ti.i32, ())                # largest count that did not fit
        self.max_displacement = ti.field(REAL, ())
        self.builds = 0
        self.stale = False
        self._lo = ti.Vector(list(self.lo), dt=REAL)
        self._cells = ti.Vector(list(self.cells), dt=ti.i32)

    # -- cell indexing ------------------------------------------------------------------
    @ti.func
    def cell_of(self, x):
        c = ti.cast(ti.floor((x - self._lo) / self.cell_size), ti.i32)
        return ti.max(0, ti.min(c, self._cells - 1))

    @ti.func
    def flat(self, c):
        f = 0
        for a in ti.static(range(self.dim)):
            f = f * self._cells[a] + c[a]
        return f

    # -- build ----------------------------------------------------------------------------
    @ti.kernel
    def _sort(self):
        ti.loop_config(serialize=True)
        for _ in range(1):
            for c in range(self.cell_count.shape[0]):
                self.cell_count[c] = 0
            n = self.p.count[None]
            for i in range(n):
                if self.p.kind[i] != Kind.INACTIVE:
                    self.cell_count[self.flat(self.cell_of(self.p.position[i]))] += 1
            self.cell_start[0] = 0
            for c in range(self.cell_count.shape[0]):
                self.cell_start[c + 1] = self.cell_start[c] + self.cell_count[c]
                self.cell_count[c] = 0
            for i in range(n):
                if self.p.kind[i] != Kind.INACTIVE:
                    c = self.flat(self.cell_of(self.p.position[i]))
                    self.sorted_id[self.cell_start[c] + self.cell_count[c]] = i
                    self.cell_count[c] += 1

    @ti.kernel
    def _collect(self):
        r2max = self.list_radius**2
        for i in range(self.p.count[None]):
            k = 0
            kind = self.p.kind[i]
            xi = self.p.position[i]
            self.reference[i] = xi
            if kind == Kind.FLUID or kind == Kind.WALL:
                ci = self.cell_of(xi)
                for off in ti.static(ti.grouped(ti.ndrange(*([(-1, 2)] * self.dim)))):
                    c = ci + off
                    inside = True
                    for a in ti.static(range(self.dim)):
                        if c[a] < 0 or c[a] >= self._cells[a]:
                            inside = False
                    if inside:
                        f = self.flat(c)
                        for s in range(self.cell_start[f], self.cell_start[f + 1]):
                            j = self.sorted_id[s]
                            if j != i and (self.p.position[j] - xi).norm_sqr() < r2max:
                                if k < self.max_neighbors:
                                    self.neighbor[i, k] = j
                                k += 1
            if k > self.max_neighbors:
                ti.atomic_max(self.overflow[None], k)
            self.neighbor_count[i] = ti.min(k, self.max_neighbors)

    def build(self):
        self.overflow[None] = 0
        self._sort()
        self._collect()
        self.builds += 1
        if self.overflow[None] > 0:
            raise NeighborOverflow(
                f"a particle has {self.overflow[None]} neighbours within "
                f"{self.list_radius:.3g} m, more than the list holds ({self.max_neighbors}): "
                "particles are clustering (the flow is blowing up)"
            )

    def update(self):
        """Rebuild when some particle has moved more than skin/2 since the last build
        (``max_displacement`` is kept by the kernels that move particles), or when
        particles were added or removed (:meth:`invalidate`)."""
        if self.builds == 0 or self.stale or self.max_displacement[None] > 0.5 * self.skin:
            self.build()
            self.max_displacement[None] = 0.0
            self.stale = False

    def invalidate(self):
        self.stale = True

    @ti.func
    def track_displacement(self, i):
        """Called by kernels right after they move particle i."""
        ti.atomic_max(self.max_displacement[None], (self.p.position[i] - self.reference[i]).norm())

    # -- the one neighbour loop ------------------------------------------------------------
    @ti.func
    def for_each(self, i, radius, task: ti.template(), acc: ti.template()):
        """Call ``task(i, j, r_ij, r, acc)`` for every j != i with 0 < |r_ij| < radius,
        r_ij = x_j - x_i. ``acc`` is the caller's accumulator, passed by reference."""
        xi = self.p.position[i]
        for k in range(self.neighbor_count[i]):
            j = self.neighbor[i, k]
            rij = self.p.position[j] - xi
            r = rij.norm()
            if r > 0.0 and r < radius:
                task(i, j, rij, r, acc)

    def pairs(self, radius: float) -> set[tuple[int, int]]:
        """All pairs (i, j) within ``radius`` as the list sees them (for tests)."""
        pos = self.p.position.to_numpy()
        cnt = self.neighbor_count.to_numpy()
        nb = self.neighbor.to_numpy()
        out = set()
        for i in range(self.p.count[None]):
            for j in nb[i, : cnt[i]]:
                if 0 < np.linalg.norm(pos[j] - pos[i]) < radius:
                    out.add((i, int(j)))
        return out


