"""Observers of a run: stats.csv, per-frame PNG + .npz snapshots, the video.

They read the state between steps and never change it. Every file is written as soon
as its data exists (stats rows are flushed at each frame), so a run that stops on an
error keeps what it had written, plus ``failure.txt`` and a snapshot of the last good
state.
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from .particles import Kind

STATS_COLUMNS = [
    "t", "step", "dt", "kinetic_energy", "max_speed", "courant", "ppe_iterations",
    "ppe_residual", "fluid_particles", "particles", "wall_seconds",
]
COLOR_QUANTITIES = ("speed", "pressure", "kind")


def save_snapshot(path: Path, state: dict) -> None:
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in state.items()})


def frame_values(state: dict, quantity: str) -> np.ndarray:
    if quantity == "speed":
        return np.linalg.norm(state["velocity"], axis=1)
    if quantity == "pressure":
        return state["pressure"]
    if quantity == "kind":
        return state["fluid"].astype(float)
    raise ValueError(f"color must be one of {COLOR_QUANTITIES}, got {quantity!r}")


class FrameWriter:
    """frame_00000.png + snapshot_00000.npz per output time, and video.mp4 (or .gif)."""

    def __init__(self, sim, out: Path, color: str = "speed", video: bool = True, fps: int = 25,
                 color_range=None):
        from .render import Renderer, VideoWriter

        frame_values({"velocity": np.zeros((1, 2)), "pressure": np.zeros(1),
                      "fluid": np.zeros(1)}, color)  # validate before any file is made
        self.sim, self.out, self.color, self.index = sim, out, color, 0
        lo, hi = sim.bounds
        vmin, vmax = color_range if color_range is not None else (None, None)
        self.renderer = Renderer(lo[:2], hi[:2], quantity=color, title=out.name,
                                 vmin=vmin, vmax=vmax)
        self.video = VideoWriter(out / "video.mp4", fps=fps) if video else None

    def write(self, state: dict | None = None) -> None:
        from .render import save_png

        state = state if state is not None else self.sim.state()
        shown = np.where(state["kind"] == Kind.MIRROR, Kind.INACTIVE, state["kind"])
        image = self.renderer.render(
            state["position"], frame_values(state, self.color), shown,
            time=state["time"], spacing=self.sim.spacing,
        )
        save_png(self.out / f"frame_{self.index:05d}.png", image)
        save_snapshot(self.out / f"snapshot_{self.index:05d}.npz", state)
        if self.video is not None:
            self.video.append(image)
        self.index += 1

    def close(self) -> None:
        if self.video is not None:
            self.video.close()


def run(sim, until: float, every: float | None = None, out=None, color: str = "speed",
        video: bool = True, progress: bool = False, fps: int = 25, color_range=None) -> dict:
    """Advance ``sim`` to t = ``until``; with ``out``, write the observers' files there.
    Returns a summary (steps, wall seconds, frames, last step's numbers)."""
    if not (isinstance(until, (int, float)) and math.isfinite(until) and until > sim.time):
        raise ValueError(f"until must be a time > the current t = {sim.time} s, got {until!r}")
    if every is not None and not (every > 0):
        raise ValueError(f"every must be > 0 s, got {every!r}")
    frames = stats = bar = None
    total = sim.steps_until(until)
    wall0 = time.perf_counter()
    try:
        if out is not None:
            out = Path(out)
            out.mkdir(parents=True, exist_ok=True)
            stats_file = open(out / "stats.csv", "w", newline="")
            stats = csv.DictWriter(stats_file, fieldnames=STATS_COLUMNS)
            stats.writeheader()
            if every is not None:
                frames = FrameWriter(sim, out, color=color, video=video, fps=fps,
                                     color_range=color_range)
                frames.write()
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=total, unit="step", dynamic_ncols=True, mininterval=0.5)
        next_frame = sim.time + (every or math.inf)
        for _ in range(total):
            last = sim.step()
            if stats is not None:
                stats.writerow({**last, "wall_seconds": round(time.perf_counter() - wall0, 4)})
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(f"t={sim.time:.4f}s C={last['courant']:.2f}", refresh=False)
            if frames is not None and sim.time >= next_frame - 1e-9 * every:
                frames.write()
                stats_file.flush()
                next_frame += every
    except Exception as error:
        if out is not None and getattr(error, "last_good", None) is not None:
            save_snapshot(out / "failure_last_good.npz", error.last_good)
            save_snapshot(out / "failure_state.npz", sim.state())
            (out / "failure.txt").write_text(f"{error}\n")
        raise
    finally:
        if bar is not None:
            bar.close()
        if frames is not None:
            frames.close()
        if stats is not None:
            stats_file.close()
    wall = time.perf_counter() - wall0
    fluid = sim.state()["kind"] == Kind.FLUID
    return {
        "steps": total, "wall_seconds": wall, "frames": frames.index if frames else 0,
        "out": str(out) if out is not None else None,
        "video": str(frames.video.path) if frames and frames.video else None,
        "fluid_particles": int(fluid.sum()), "last": sim.last,
    }
