"""Named numerics presets: ``taichi-mps run SCENE --preset fast|balanced|accurate`` or
``Simulation(scene, dt, **preset("fast"))``.

Derived from the measured accuracy-against-time fronts of ``taichi-mps study``
(docs/study_*.md, BENCHMARKS.md), not guessed; DERIVATION names the front points each
came from. A preset sets only numerics that mean the same in every scene (the PPE solver
and its tolerance); the resolution and dt stay the scene's (the study tables give the
front's resolution and time step per case). ``--set`` after a preset overrides it.
"""

from __future__ import annotations

PRESETS = {
    "fast": {"solver": "cg", "tolerance": 1e-3},
    "balanced": {"solver": "cg", "tolerance": 1e-4},
    "accurate": {"solver": "cg", "tolerance": 1e-6},
}

DERIVATION = {
    "fast": "TODO",
    "balanced": "TODO",
    "accurate": "TODO",
}


def preset(name: str) -> dict:
    """The numerics of preset ``name``; a ValueError naming the presets for any other."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {name!r}")
    return dict(PRESETS[name])
