"""Viscous term nu lap(u) of Eq. (1) with the MPS Laplacian (Koshizuka & Oka 1996):

    lap(u)_i = 2d / (lambda n0) sum_j (u_j - u_i) w(r_ij),   re = re_laplacian.

Wall and dummy particles carry u = 0, which makes the walls no-slip.
"""

import taichi as ti

from ..operators import weight
from ..particles import Kind


@ti.data_oriented
class Viscosity:
    name = "viscosity"

    def __init__(self, particles, neighbors, lattice):
        self.p, self.nb = particles, neighbors
        self.re = lattice.re_lap
        self.coefficient = 2.0 * particles.dim / (lattice.lam * lattice.n0_lap)

    @staticmethod
    def wanted(scene) -> bool:
        return any(f.kinematic_viscosity > 0.0 for f in scene.fluids)

    @ti.func
    def _pair(self, i, j, rij, r, acc: ti.template()):
        if self.p.kind[j] != Kind.INACTIVE:
            acc += (self.p.velocity[j] - self.p.velocity[i]) * weight(r, self.re)

    @ti.func
    def acceleration(self, i):
        acc = ti.Vector.zero(self.p.position.dtype, self.p.dim)
        self.nb.for_each(i, self.re, self._pair, acc)
        return self.p.viscosity[i] * self.coefficient * acc
