"""Single-layer wall model (the paper's Sec. 2.4, after Shibata et al.): one layer of wall
particles instead of 2 wall + 2 dummy layers.

The wall particles of the layers that are left out sit on the known wall lattice, so
they are kept as *virtual sites*, never stored: for a particle near a wall face, the
sites of layers 2..4 behind that face within the radius asked for are generated on the
fly (:meth:`VirtualWall.for_each`) and added to each operator the way the 4-layer wall
would have contributed them:

- number density: w(r) of every virtual site (the wall weight Z of Harada et al. /
  Mitsume et al., evaluated exactly on the lattice instead of tabulated);
- pressure: a virtual site carries p_i (zero normal gradient), so its Laplacian term in
  the PPE row of i vanishes, and in the (minimum-pressure) gradient it repels i with
  p_i - p^_i, the background push the missing wall layers gave. The wall-normal support
  of the fluid comes, as in the 4-layer wall, from the PPE source at the single layer.
  (A Neumann extension p_v = p_i + rho g.(x_v - x_i) was tried: with the source term
  already answering the fluid's approach to the wall it counts the support twice, 2x the
  hydrostatic pressure on the first step.)
- viscosity: the layer-2 sites carry the ghost velocity -u_i (the antisymmetric
  extension of the fluid velocity across the wall, as the layer-1 ghost velocities of
  effects/viscosity.py do), deeper sites u = 0, as the dummy layers of the 4-layer wall.

Faces are axis-aligned (tank faces; the two walls of a pipe). The tangential ranges of
the faces partition the virtual sites, so a tank's corner sites are counted once.
"""

import math

import taichi as ti

from ..geometry import FULL_DEPTH, wall_rows
from ..runtime import REAL


@ti.data_oriented
class VirtualWall:
    name = "single_layer_wall"

    def __init__(self, dim, spacing, container, is_pipe, extension, max_radius):
        self.dim, self.l0 = dim, spacing
        self.reach = max_radius
        self.window = int(math.ceil(max_radius / spacing)) + 1
        lo, counts = container.lo, container.counts
        self.lo = [float(v) for v in lo]
        # Per face: normal axis, layer-1 row coordinate, inward sign, tangential site ranges.
        self.faces = []
        for a, row, inward in wall_rows(container, spacing):
            ranges = []
            for b in range(dim):
                if b == a:
                    continue
                if is_pipe:
                    ranges.append((-extension, int(counts[b]) + extension))
                elif b < a:
                    ranges.append((-1, int(counts[b]) + 1))
                else:
                    ranges.append((-FULL_DEPTH, int(counts[b]) + FULL_DEPTH))
            self.faces.append((a, row, inward, ranges))

    @staticmethod
    def wanted(scene) -> bool:
        container = scene.tank_geometry or scene.pipe_geometry
        return container is not None and container.wall_layers == 1

    @ti.func
    def for_each(self, i, xi, radius, task: ti.template(), acc: ti.template()):
        """Call ``task(i, x_v, r_iv, r, layer, acc)`` for every virtual wall site x_v
        within ``radius`` of xi (r_iv = x_v - xi; layer 2, 3 or 4 of the full wall)."""
        for f in ti.static(range(len(self.faces))):
            a = ti.static(self.faces[f][0])
            row = ti.static(self.faces[f][1])
            inward = ti.static(self.faces[f][2])
            ranges = ti.static(self.faces[f][3])
            h = (xi[a] - row) * inward              # height above the layer-1 row
            if h > -0.5 * self.l0 and h + self.l0 < radius:
                tangential = ti.static([b for b in range(self.dim) if b != a])
                for k in range(1, FULL_DEPTH):
                    for off in ti.grouped(ti.ndrange(*([(-self.window, self.window + 1)] * (self.dim - 1)))):
                        xv = ti.Vector.zero(REAL, self.dim)
                        xv[a] = row - inward * k * self.l0
                        inside = True
                        for t in ti.static(range(self.dim - 1)):
                            b = ti.static(tangential[t])
                            base = ti.cast(ti.floor((xi[b] - self.lo[b]) / self.l0), ti.i32)
                            m = base + off[t]
                            if m < ti.static(ranges[t][0]) or m >= ti.static(ranges[t][1]):
                                inside = False
                            xv[b] = self.lo[b] + (m + 0.5) * self.l0
                        if inside:
                            riv = xv - xi
                            r = riv.norm()
                            if r > 0.0 and r < radius:
                                task(i, xv, riv, r, k + 1, acc)
