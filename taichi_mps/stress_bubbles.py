"""Two-fluid stress cases, in one place so that they can be rerun unchanged when the
two-fluid model or its surface tension changes:

    taichi-mps stress bubble_ratio_1000 bubble_near_wall bubbles_merging [--long]

They use the model where it currently works (README "Two fluids"): nu_l = 1e-4 m^2/s,
sigma = 0.01 N/m, R >= 12 l0, l0 = 1e-4 m, dt = 1e-5 s, the Eq. (3) source, and the
particle shifting of the two-fluid scenes (A = 2, R = 0.2: scenes/bubble_rise.py says why).
"""

from __future__ import annotations

import math

import numpy as np

import taichi_mps as mps

from . import validation_bubbles as vb
from .stress import Criterion, Setup

G = 9.81
LIQUID = dict(density=71.25, kinematic_viscosity=1.0e-4, surface_tension=0.01)
GAS_VISCOSITY = 1.44e-5
BUBBLE_SPACING = 1.0e-4
BUBBLE_DT = 1.0e-5
SCENE_NUMERICS = {"source_term": "mixed", **mps.TWO_FLUID_SHIFTING}


def _bubbles(centres, radius, width, gas_density=1.25, height=None, **numerics):
    """Bubbles of ``radius`` in a liquid column ``width`` wide, free surface on top."""
    l0 = BUBBLE_SPACING
    height = height or width
    liquid = mps.Fluid("liquid", **LIQUID)
    gas = mps.Fluid("gas", density=gas_density, kinematic_viscosity=GAS_VISCOSITY)
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (width, height + 4 * l0))
    scene.block(liquid, (0.0, 0.0), (width, height))
    for c in centres:
        scene.bubble(gas, center=c, radius=radius)
    scene.gravity = (0.0, -G)
    sim = mps.Simulation(scene, dt=BUBBLE_DT, **{**SCENE_NUMERICS, **numerics})
    return sim, liquid


def _bubble_setup(sim, radius, count, steps, notes, pieces_end=None) -> Setup:
    """Energy floor: the surface energy of the initial interfaces (sigma 2 pi R each)."""
    v0 = vb.gas_volume(sim.state(), sim.spacing)

    def sampler(sim, state, record):
        if sim.step_count == 0:
            return
        record.extra.setdefault("gas_volume", []).append(vb.gas_volume(state, sim.spacing))
        record.extra.setdefault("pieces", []).append(vb.gas_pieces(state, sim.spacing))

    def judge(sim, record):
        volume = np.array(record.extra.get("gas_volume", [v0]))
        pieces = record.extra.get("pieces", [count])
        crit = [Criterion("gas_volume", float(np.abs(volume / v0 - 1.0).max()), 0.03,
                          note="max |V/V0 - 1| (V: the gas's Voronoi cells)")]
        if pieces_end is not None:
            crit.append(Criterion("pieces_end", float(pieces[-1]), float(pieces_end),
                                  note=f"gas pieces at the end (start {count})"))
        else:
            crit.append(Criterion("pieces_max", float(max(pieces)), float(count),
                                  note="gas pieces, max over the run"))
        return crit

    floor = count * LIQUID["surface_tension"] * 2 * math.pi * radius
    return Setup(sim, steps, sample_every=20, energy_floor=floor, sampler=sampler, judge=judge,
                 notes=notes)


def bubble_ratio_1000(long: bool, **numerics) -> Setup:
    """A rising bubble (R = 15 l0) with gas 1000x lighter than the liquid."""
    radius, width = 15 * BUBBLE_SPACING, 0.006
    sim, liquid = _bubbles([(0.5 * width, 0.0025)], radius, width,
                           gas_density=LIQUID["density"] / 1000.0, **numerics)
    return _bubble_setup(sim, radius, 1, 3000 if long else 100, "rho_l / rho_g = 1000, R = 15 l0")


def bubble_near_wall(long: bool, **numerics) -> Setup:
    """A rising bubble (R = 15 l0) two spacings from the left wall. The short version
    runs 800 steps: when a wall entered the gas's PPE at the liquid's pressure level, the
    first gas particle left through the film at step 650 (pressure/two_fluid.py)."""
    radius, width = 15 * BUBBLE_SPACING, 0.006
    sim, _ = _bubbles([(radius + 2 * BUBBLE_SPACING, 0.0025)], radius, width, **numerics)
    return _bubble_setup(sim, radius, 1, 3000 if long else 800, "gap 2 l0 to the wall, R = 15 l0")


def bubbles_merging(long: bool, **numerics) -> Setup:
    """Two bubbles (R = 12 l0) side by side, one liquid row between them: the film must
    drain and the bubbles merge into one, keeping their volume."""
    radius, width = 12 * BUBBLE_SPACING, 0.007
    gap = 2 * BUBBLE_SPACING   # centre distance 2R + gap: one liquid site between
    x0 = 0.5 * width - radius - 0.5 * gap
    sim, _ = _bubbles([(x0, 0.0025), (width - x0, 0.0025)], radius, width, **numerics)
    return _bubble_setup(sim, radius, 2, 3000 if long else 150, "R = 12 l0, one row apart",
                         pieces_end=1)


TWO_FLUID_CASES = {
    "bubble_ratio_1000": bubble_ratio_1000,
    "bubble_near_wall": bubble_near_wall,
    "bubbles_merging": bubbles_merging,
}
