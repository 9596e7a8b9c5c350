"""Body force g (the g term of Eq. (1))."""

import taichi as ti

from ..runtime import REAL


@ti.data_oriented
class Gravity:
    name = "gravity"

    def __init__(self, g):
        self.g = ti.Vector([float(c) for c in g], dt=REAL)

    @staticmethod
    def wanted(scene) -> bool:
        return bool(any(c != 0.0 for c in scene.gravity))

    @ti.func
    def acceleration(self, i):
        return self.g
