"""Observers of a run: stats.csv, per-frame PNG + .npz snapshot + VTU (ParaView), probes,
the video, and a checkpoint at every frame.

They read the state between steps and never change it. Every file is written as soon
as its data exists (stats and probe rows are flushed at each frame), so a run that stops
keeps what it had written:

- on an error (SimulationError): ``failure.txt`` and snapshots of the last good and the
  failing state are added; ``checkpoint.npz`` stays at the last frame (a good state);
- on Ctrl-C: the run stops at the end of the step under way (a second Ctrl-C stops at
  once) and ``checkpoint.npz`` is written for that consistent state.

``resume=True`` continues a run in ``out`` from its checkpoint (checkpoint.py): the
checkpoint's identity must match, frame numbering continues, stats.csv and the probe
CSVs are continued after the checkpoint's step, and the video is re-encoded from the
frames on disk plus the new ones.
"""

from __future__ import annotations

import math
import signal
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from . import checkpoint, runtime
from .particles import Kind
from .probes import ProbeRecorder
from .timeseries import CsvSeries

STATS_COLUMNS = [
    "t", "step", "dt", "kinetic_energy", "max_speed", "courant", "ppe_iterations",
    "ppe_residual", "fluid_particles", "particles", "surface_rows", "wall_seconds",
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


def frame_view(gravity, lo, hi, spacing: float):
    """What a frame shows: (the image's horizontal and vertical axes, the 3D section).

    2D: the plane, x across and y up. 3D: a side view, up against gravity (the last axis
    without gravity), across the first other axis, of the section through the middle of
    the remaining (depth) axis: the particles within one spacing of it (on the lattice,
    the two layers beside it; a projection would show the front wall and hide the fluid
    behind it). The section is (depth axis, its coordinate, half-thickness), None in 2D.
    """
    dim = len(lo)
    if dim == 2:
        return [0, 1], None
    g = np.abs(np.asarray(gravity, dtype=float))
    up = int(np.argmax(g)) if g.max() > 0.0 else dim - 1
    across, depth = (a for a in range(dim) if a != up)
    return [across, up], (depth, 0.5 * (lo[depth] + hi[depth]), spacing)


class FrameWriter:
    """Per output time: frame_XXXXX.png, snapshot_XXXXX.npz and (``vtu``) frame_XXXXX.vtu,
    listed in frames.pvd; and video.mp4 (or .gif) of the PNGs. ``start``: the number of
    frames already on disk (a resumed run); the video is re-fed with their PNGs."""

    def __init__(self, sim, out: Path, color: str = "speed", video: bool = True, fps: int = 25,
                 color_range=None, vtu: bool = True, start: int = 0):
        import imageio

        from .render import Renderer, VideoWriter
        from .vtk_output import PvdSeries

        frame_values({"velocity": np.zeros((1, 2)), "pressure": np.zeros(1),
                      "fluid": np.zeros(1)}, color)  # validate before any file is made
        self.sim, self.out, self.color, self.index = sim, out, color, start
        lo, hi = sim.bounds
        self.axes, self.section = frame_view(sim.scene.gravity, lo, hi, sim.spacing)
        title = out.name
        if self.section is not None:
            depth, at, _ = self.section
            title += f", section {'xyz'[depth]} = {at:.4g} m"
        vmin, vmax = color_range if color_range is not None else (None, None)
        self.renderer = Renderer(np.asarray(lo)[self.axes], np.asarray(hi)[self.axes],
                                 quantity=color, title=title, vmin=vmin, vmax=vmax)
        self.pvd = PvdSeries(out, keep=start) if vtu else None
        self.video = VideoWriter(out / "video.mp4", fps=fps) if video else None
        if self.video is not None:
            for k in range(start):
                png = out / f"frame_{k:05d}.png"
                if png.is_file():
                    self.video.append(imageio.v2.imread(png)[..., :3])

    def write(self, state: dict | None = None) -> None:
        from .render import save_png
        from .vtk_output import write_vtu

        state = state if state is not None else self.sim.state()
        position = state["position"]
        hidden = state["kind"] == Kind.MIRROR
        if self.section is not None:
            depth, at, half = self.section
            hidden |= np.abs(position[:, depth] - at) > half
        shown = np.where(hidden, Kind.INACTIVE, state["kind"])
        image = self.renderer.render(
            position[:, self.axes], frame_values(state, self.color), shown,
            time=state["time"], spacing=self.sim.spacing,
        )
        save_png(self.out / f"frame_{self.index:05d}.png", image)
        save_snapshot(self.out / f"snapshot_{self.index:05d}.npz", state)
        if self.pvd is not None:
            self.pvd.add(state["time"], write_vtu(self.out / f"frame_{self.index:05d}.vtu", state))
        if self.video is not None:
            self.video.append(image)
        self.index += 1

    def close(self) -> None:
        if self.video is not None:
            self.video.close()


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, taken at the end of a step: the state is consistent (and checkpointed)."""


class _DeferredInterrupt:
    """While active (main thread only), a first Ctrl-C only sets ``requested``; the run
    loop stops after the step under way. A second one interrupts at once."""

    def __init__(self, enabled: bool):
        self.enabled = enabled and threading.current_thread() is threading.main_thread()
        self.requested = False
        self._previous = None

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self):
        if self.enabled:
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc):
        if self.enabled:
            signal.signal(signal.SIGINT, self._previous if self._previous is not None
                          else signal.default_int_handler)


class Recorder:
    """Every file of a run in ``out``: stats.csv (each step), frames and probes (each
    output time, see FrameWriter and probes.py), checkpoint.npz (every
    ``checkpoint_every`` frames, the end of the run, a Ctrl-C). ``resumed``: the
    bookkeeping of the checkpoint a run continues."""

    def __init__(self, sim, out: Path, every, frame_options: dict, probe_steps, identity: dict,
                 resumed: dict | None = None, checkpoint_every: int = 1):
        self.sim, self.out, self.every, self.probe_steps = sim, out, every, probe_steps
        self.checkpoint_every = checkpoint_every
        self.identity = identity
        out.mkdir(parents=True, exist_ok=True)
        step0 = resumed["step"] if resumed else None
        self.wall_before = resumed["wall_seconds"] if resumed else 0.0
        self.wall0 = time.perf_counter()
        self.stats = CsvSeries(out / "stats.csv", STATS_COLUMNS, step0)
        self.probes = None
        if sim.scene.probes:
            self.probes = ProbeRecorder(sim.scene.probes, out, sim.spacing, sim.dim, step0)
        self.frames = None
        if every is not None:
            self.frames = FrameWriter(sim, out, start=resumed["frames"] if resumed else 0,
                                      **frame_options)
        self.next_frame = resumed["next_frame"] if resumed else sim.time + (every or math.inf)
        if resumed is None:   # the initial state
            state = sim.state()
            if self.frames is not None:
                self.frames.write(state)
            if self.probes is not None:
                self.probes.sample(state, sim.step_count)
            self.flush()

    def wall_seconds(self) -> float:
        return self.wall_before + time.perf_counter() - self.wall0

    def after_step(self, last: dict) -> None:
        sim = self.sim
        self.stats.write({**last, "wall_seconds": round(self.wall_seconds(), 4)})
        frame_due = self.frames is not None and sim.time >= self.next_frame - 1e-9 * self.every
        probe_due = self.probes is not None and (
            sim.step_count % self.probe_steps == 0 if self.probe_steps else frame_due)
        if frame_due or probe_due:
            state = sim.state()
            if probe_due:
                self.probes.sample(state, sim.step_count)
            if frame_due:
                self.frames.write(state)
                self.next_frame += self.every
                self.flush()
                if self.frames.index % self.checkpoint_every == 0:
                    self.save_checkpoint()

    def flush(self) -> None:
        self.stats.flush()
        if self.probes is not None:
            self.probes.flush()

    def save_checkpoint(self) -> Path:
        self.flush()
        return checkpoint.save(self.out / checkpoint.FILENAME, self.sim, self.identity, {
            "step": self.sim.step_count, "time": self.sim.time,
            "frames": self.frames.index if self.frames is not None else 0,
            "next_frame": self.next_frame, "every": self.every, "probe_steps": self.probe_steps,
            "wall_seconds": self.wall_seconds(), "runtime": runtime.settings(),
        })

    def close(self) -> None:
        for part in (self.frames, self.probes, self.stats):
            if part is not None:
                part.close()


def _continue(sim, out: Path, identity: dict, every, probe_steps) -> dict:
    """Load out/checkpoint.npz into ``sim`` after checking that it comes from the same
    run (identity, and ``every`` / ``probe_steps`` where given); returns its bookkeeping."""
    path = out / checkpoint.FILENAME
    meta, fields, arrays, plain = checkpoint.load(path)
    checkpoint.check_identity(meta["identity"], identity, path)
    resumed = meta["run"]
    for name, given in (("every", every), ("probe_steps", probe_steps)):
        if given is not None and given != resumed[name]:
            raise checkpoint.CheckpointMismatch(
                f"{name} = {given!r} differs from the interrupted run's {resumed[name]!r}; "
                f"leave it out to continue with {resumed[name]!r}"
            )
    if resumed["runtime"] != runtime.settings():
        warnings.warn(
            f"the checkpoint was written with {resumed['runtime']}, this run uses "
            f"{runtime.settings()}: bitwise identity with an uninterrupted run is only "
            "promised for the same settings (see --deterministic)", stacklevel=3,
        )
    checkpoint.restore(sim, fields, arrays, plain)
    return resumed


def _done(sim, until: float, last_step: int) -> bool:
    """A fixed dt runs its steps_until count; an adaptive one runs until t = until (its
    steps are cut to end there and on the frames' times)."""
    return sim.reached(until) if sim.adaptive else sim.step_count >= last_step


def run(sim, until: float, every: float | None = None, out=None, color: str = "speed",
        video: bool = True, progress: bool = False, fps: int = 25, color_range=None,
        vtu: bool = True, probe_steps: int | None = None, checkpoint_every: int = 1,
        resume: bool = False, identity: dict | None = None) -> dict:
    """Advance ``sim`` to t = ``until``; with ``out``, write the observers' files there
    (see the module docstring). ``probe_steps``: sample the scene's probes every so
    many steps instead of at every frame. ``checkpoint_every``: checkpoint every so many
    frames (it costs about twice a VTU frame; BENCHMARKS.md). ``resume``: continue the
    run in ``out`` from its checkpoint. ``identity``: extra entries a checkpoint must match (the command
    line adds the scene script and its parameters).
    Returns a summary (steps, wall seconds, frames, last step's numbers)."""
    if not (isinstance(until, (int, float)) and math.isfinite(until)):
        raise ValueError(f"until must be a finite time in s, got {until!r}")
    if every is not None and not (isinstance(every, (int, float)) and every > 0):
        raise ValueError(f"every must be > 0 s, got {every!r}")
    for name, value in (("probe_steps", probe_steps), ("checkpoint_every", checkpoint_every)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    if resume and out is None:
        raise ValueError("resume needs out = the folder of the run to continue")
    recorder = resumed = bar = None
    if out is not None:
        out = Path(out)
        identity = checkpoint.identity(sim, identity)
        if resume:
            resumed = _continue(sim, out, identity, every, probe_steps)
            every, probe_steps = resumed["every"], resumed["probe_steps"]
    if not until > sim.time:
        raise ValueError(f"until must be a time > the current t = {sim.time} s, got {until!r}")
    total = sim.steps_until(until)   # with adaptive_courant: the fewest
    step0 = sim.step_count
    wall0 = time.perf_counter()
    interrupt = _DeferredInterrupt(enabled=out is not None)
    try:
        if out is not None:
            recorder = Recorder(sim, out, every, dict(color=color, video=video, fps=fps,
                                                      color_range=color_range, vtu=vtu),
                                probe_steps, identity, resumed, checkpoint_every)
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=None if sim.adaptive else total, unit="step", dynamic_ncols=True,
                       mininterval=0.5)
        with interrupt:
            while not _done(sim, until, step0 + total):
                # an adaptive step also ends on the next frame's time
                last = sim.step(min(until, recorder.next_frame) if recorder is not None else until)
                if recorder is not None:
                    recorder.after_step(last)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix_str(f"t={sim.time:.4f}s C={last['courant']:.2f}", refresh=False)
                if interrupt.requested:
                    raise Interrupted(f"interrupted at step {sim.step_count}, t = {sim.time:.6g} s")
        if recorder is not None:
            recorder.save_checkpoint()
    except Interrupted:
        recorder.save_checkpoint()
        raise
    except Exception as error:
        if out is not None and getattr(error, "last_good", None) is not None:
            save_snapshot(out / "failure_last_good.npz", error.last_good)
            save_snapshot(out / "failure_state.npz", sim.state())
            (out / "failure.txt").write_text(f"{error}\n")
        raise
    finally:
        if bar is not None:
            bar.close()
        if recorder is not None:
            recorder.close()
    wall = time.perf_counter() - wall0
    frames = recorder.frames if recorder is not None else None
    fluid = sim.state()["kind"] == Kind.FLUID
    return {
        "steps": sim.step_count - step0, "wall_seconds": wall, "frames": frames.index if frames else 0,
        "out": str(out) if out is not None else None,
        "video": str(frames.video.path) if frames and frames.video else None,
        "pvd": str(frames.pvd.path) if frames and frames.pvd else None,
        "checkpoint": str(out / checkpoint.FILENAME) if out is not None else None,
        "fluid_particles": int(fluid.sum()), "last": sim.last,
    }
