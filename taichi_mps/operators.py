"""MPS weight function and lattice constants (Koshizuka & Oka 1996).

w(r) = re/r - 1 for 0 < r < re. The operators built on it (number density, Laplacian
Eq. (1), gradient Eq. (6)) are per-pair tasks run through
:meth:`taichi_mps.neighbors.NeighborList.for_each`, the one neighbour loop. (One other
weight: Wendland's bell, which the gas's PPE source reads n with.)
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import taichi as ti


@ti.func
def weight(r, re):
    """Standard MPS kernel w(r) = re/r - 1 (0 outside re; callers pass r > 0)."""
    w = 0.0
    if r < re:
        w = re / r - 1.0
    return w


@ti.func
def wendland(r, re):
    """Wendland's C2 kernel (1 - q)^4 (1 + 4q), q = r/re (0 outside re), unnormalised: a
    bell-shaped weight, finite at r = 0, for the gas's PPE source (pressure/two_fluid.py)."""
    w = 0.0
    if r < re:
        q = r / re
        w = (1.0 - q) ** 4 * (1.0 + 4.0 * q)
    return w


def lattice_offsets(dim: int, radius: float) -> np.ndarray:
    """Offsets (in spacings) of the lattice neighbours j != i with |r_ij| < radius."""
    k = int(math.ceil(radius))
    pts = np.array(list(itertools.product(range(-k, k + 1), repeat=dim)), float)
    r = np.linalg.norm(pts, axis=1)
    return pts[(r > 0) & (r < radius)]


def lattice_number_density(dim: int, re: float) -> float:
    """n0 = sum_j w(|r_ij|) over a full lattice, re in spacings (independent of l0)."""
    r = np.linalg.norm(lattice_offsets(dim, re), axis=1)
    return float(np.sum(re / r - 1.0))


def lattice_wendland_density(dim: int, re: float) -> float:
    """The sum of the Wendland weight over a full lattice, re in spacings."""
    q = np.linalg.norm(lattice_offsets(dim, re), axis=1) / re
    return float(np.sum((1.0 - q) ** 4 * (1.0 + 4.0 * q)))


def _first_row_offsets(dim: int, re: float) -> np.ndarray:
    """The lattice neighbours of a particle in the first row of a flat surface: its own
    row and the half-space below."""
    offsets = lattice_offsets(dim, re)
    return offsets[offsets[:, -1] <= 0]


def flat_surface_density(dim: int, re: float) -> float:
    """n* of a particle in the first row of a flat surface (or interface, counting its
    own fluid), re in spacings."""
    r = np.linalg.norm(_first_row_offsets(dim, re), axis=1)
    return float(np.sum(re / r - 1.0))


def flat_surface_asymmetry(dim: int, re: float) -> float:
    """|sum_j w(r_ij) e_ij| (e_ij the unit vector to j) for a particle in the first row of
    a flat surface, re in spacings: 0 inside the lattice."""
    below = _first_row_offsets(dim, re)
    r = np.linalg.norm(below, axis=1)
    return float(np.linalg.norm(np.sum(below / r[:, None] * (re / r - 1.0)[:, None], axis=0)))


def lattice_lambda(dim: int, re: float, spacing: float = 1.0) -> float:
    """lambda = sum_j r_ij^2 w / sum_j w over a full lattice (Laplacian model)."""
    r = np.linalg.norm(lattice_offsets(dim, re), axis=1) * spacing
    w = re * spacing / r - 1.0
    return float(np.sum(r * r * w) / np.sum(w))
