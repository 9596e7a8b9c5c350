"""Named presets: ``taichi-mps run SCENE --preset fast|balanced|accurate`` or
``Simulation(scene, dt, **preset("fast"))``.

Derived from the measured accuracy-against-time fronts of ``taichi-mps study``
(docs/study_*.md, BENCHMARKS.md "Accuracy against time"), not guessed; DERIVATION names
the measurements each came from. Two parts:

- PRESETS, for every scene: the PPE solver and tolerance. The fronts are made of
  resolution and time-step rows (tolerance 1e-3 is on the noise-dominated hydrostatic
  one only), but the tolerance rows show what it buys: from 1e-3 to 1e-10 the dam-break,
  pipe and bubble errors moved by less than their resolution errors, from 1e-6 on not
  at all, while the PPE iterations grow 2-20x.
- SCENE_PRESETS, for the scenes a study covers: the front's fast / balanced / accurate
  point, each one knob off the scene's baseline (the study varies one knob at a time,
  so a preset never combines two of them). Scenes without an entry (the hydrostatic
  column, whose error statistic is noise-dominated, and the bubble scenes) get the
  common part only.

``--set`` after a preset overrides it.
"""

from __future__ import annotations

PRESETS = {
    "fast": {"solver": "cg", "tolerance": 1e-3},
    "balanced": {"solver": "cg", "tolerance": 1e-4},
    "accurate": {"solver": "cg", "tolerance": 1e-6},
}

SCENE_PRESETS = {
    "dam_break": {"fast": {"resolution": 10},
                  "balanced": {"courant": 0.4, "adaptive_courant": 0.3},
                  "accurate": {"resolution": 40}},
    "poiseuille": {"fast": {"dt": 2e-3}, "balanced": {"spacing": 0.2 / 15},
                   "accurate": {"spacing": 0.01}},
}

DERIVATION = {
    "fast": "tolerance 1e-3: rows 'tolerance 0.001' of docs/study_*.md: the error within 0.0036 a "
            "(dam break), 0.06 points (hydrostatic) and 0.0001 points (Laplace) of the converged "
            "solve, the pipe's the same to three digits, 20-60% fewer PPE iterations than 1e-4 "
            "(the 2026-12-24 runs; 0.0003 a and 0.02 points, 22-58%, in the earlier ones); "
            "dam_break a/l0 = 10 and poiseuille dt = 2e-3 s (0.25 x the "
            "viscous limit): the cheapest front points, on the fronts of all three study runs and of "
            "the 2026-12-24 one (collisions at 0.9 l0)",
    "balanced": "tolerance 1e-4 (the default); dam_break: adaptive steps at Courant 0.3 under "
                "the cap of Courant 0.4 at the Ritter speed (the row 'adaptive, Courant 0.3', on "
                "the front with the fixed dt = 1 x limit, 0.0305 a against 0.0304 a, 1.04 s "
                "against 1.02 s, in the 2026-12-18 run). The fixed dt, the pick of runs 1-4, "
                "stops on the Courant limit at t = 0.264 s of the scene's 1 s run (the surge "
                "outruns the Ritter speed; the study's window ends at 0.25 s); the adaptive one "
                "runs it in 1269 steps against the scene's 2319. poiseuille l0 = 0.2/15 m: so in "
                "runs 2 and 3 (in run 1 the row took 29.5 s instead of 11-13 s, timing noise, "
                "and fell off the front); in the 2026-12-24 run (0.9 l0) the adaptive row equals the "
                "fixed dt at the limit to three digits (0.0207 a, 2.02 against 1.92 s) and "
                "the pipe's l0 = 0.2/15 m is the pick again",
    "accurate": "tolerance 1e-6: the loosest at which every case's error equals the direct "
                "solve's (or 1e-10's) to three digits; poiseuille l0 = 0.01 m: the most accurate "
                "front point of all three runs and of the 2026-12-24 one at 0.9 l0 collisions; "
                "dam_break a/l0 = 40: the most accurate in the 2026-12-24 run (0.0119 a against "
                "0.0136 at a/l0 = 30; with the earlier 0.5 l0 collisions a/l0 = 30 was, in all "
                "three runs)",
}


def preset(name: str, scene: str | None = None) -> dict:
    """The settings of preset ``name`` (numerics, and for a studied ``scene``, named by its
    script's stem, its scene parameters or dt); a ValueError naming the presets otherwise."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {name!r}")
    return {**PRESETS[name], **SCENE_PRESETS.get(scene, {}).get(name, {})}
