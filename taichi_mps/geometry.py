"""Lattice filling of shapes and the wall/dummy layers around a tank (pure numpy).

Every particle sits on one square/cubic lattice anchored at the tank's inner corner:
site index i (per axis) has its centre at ``lo + (i + 0.5) * l0``. The tank's inner
faces therefore lie half a spacing outside the outermost fluid sites, the usual MPS
convention, and wall particles occupy the sites with i < 0 or i >= N.
"""

from __future__ import annotations

import itertools

import numpy as np

#: Conventional MPS wall: 2 layers that take part in the PPE + 2 dummy layers that only
#: complete the number density of the wall layers (the paper's 4-layer baseline).
WALL_LAYERS = 2
DUMMY_LAYERS = 2
#: Lattice depth of the conventional wall; the single-layer model (effects/walls.py)
#: replaces layers 2..FULL_DEPTH by virtual sites.
FULL_DEPTH = WALL_LAYERS + DUMMY_LAYERS
WALL_MODELS = (1, 4)   # wall_layers: 1 (single layer + virtual sites) or 4 (2 + 2 dummy)


def layer_kinds(wall_layers: int) -> tuple[int, int]:
    """(pressure layers, dummy layers) of a wall model."""
    return (1, 0) if wall_layers == 1 else (WALL_LAYERS, DUMMY_LAYERS)


def lattice_counts(lo, hi, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Whole number of spacings across the tank per axis, and the snapped upper corner."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    counts = np.rint((hi - lo) / spacing).astype(np.int64)
    return counts, lo + counts * spacing


def tank_walls(counts: np.ndarray, lo: np.ndarray, spacing: float,
               wall_layers: int = WALL_LAYERS, dummy_layers: int = DUMMY_LAYERS):
    """Positions and layer index (1 = touching the fluid) of the wall ring around a box
    of ``counts`` interior sites. The layer of a site is its Chebyshev distance (in
    sites) from the interior, so corners are filled like the faces."""
    total = wall_layers + dummy_layers
    axes = [np.arange(-total, int(n) + total) for n in counts]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(counts))
    below = np.clip(-grid, 0, None)
    above = np.clip(grid - (counts - 1), 0, None)
    layer = np.maximum(below, above).max(axis=1)
    keep = layer > 0
    sites, layer = grid[keep], layer[keep]
    return lo + (sites + 0.5) * spacing, layer


def channel_walls(counts: np.ndarray, lo: np.ndarray, spacing: float, extension: int,
                  wall_layers: int = WALL_LAYERS, dummy_layers: int = DUMMY_LAYERS):
    """Walls below and above a channel of ``counts`` interior sites along axis 0 (the
    flow direction), open at both ends and extended ``extension`` sites past them so
    the particles at the inlet and outlet see a full wall. Layer 1 touches the fluid."""
    total = wall_layers + dummy_layers
    axes = [np.arange(-extension, int(counts[0]) + extension)]
    axes += [np.arange(-total, int(n) + total) for n in counts[1:]]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(counts))
    across = grid[:, 1:]
    below = np.clip(-across, 0, None)
    above = np.clip(across - (counts[1:] - 1), 0, None)
    layer = np.maximum(below, above).max(axis=1)
    keep = layer > 0
    return lo + (grid[keep] + 0.5) * spacing, layer[keep]


def wall_rows(container, spacing: float) -> list[tuple[int, float, float]]:
    """The first wall rows of a tank or pipe (layer 1, half a spacing outside its inner
    faces), one per walled face: (normal axis, the row's coordinate on it, the inward
    sign). A pipe's flow axis (its ``open_axes``) has none."""
    lo, counts = container.lo, container.counts
    rows = []
    for a in range(len(counts)):
        if a in container.open_axes:
            continue
        rows.append((a, float(lo[a]) - 0.5 * spacing, 1.0))
        rows.append((a, float(lo[a]) + (int(counts[a]) + 0.5) * spacing, -1.0))
    return rows


def box_sites(counts: np.ndarray, lo: np.ndarray, spacing: float, box_lo, box_hi):
    """Interior lattice sites (indices) whose centres lie strictly inside [box_lo, box_hi]."""
    box_lo, box_hi = np.asarray(box_lo, float), np.asarray(box_hi, float)
    ranges = []
    for a, n in enumerate(counts):
        c = lo[a] + (np.arange(int(n)) + 0.5) * spacing
        ranges.append(np.nonzero((c > box_lo[a]) & (c < box_hi[a]))[0])
    if any(len(r) == 0 for r in ranges):
        return np.zeros((0, len(counts)), dtype=np.int64)
    return np.array(list(itertools.product(*ranges)), dtype=np.int64)
