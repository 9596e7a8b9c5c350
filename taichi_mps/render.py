"""Offscreen particle rendering: frames as numpy images, PNG and MP4/GIF output.

The rasteriser is a Taichi kernel on ``ti.types.ndarray`` arguments, so it runs on any
Taichi backend without a display, GGUI or Vulkan. Colour maps are small numpy tables
(matplotlib is not needed), and the annotation (colour bar, legend, time, title) is
drawn with Pillow after rasterisation. Taichi must already be initialised
(``taichi_mps.runtime.init``) before a :class:`Renderer` is built.

No ``from __future__ import annotations`` here: Taichi reads kernel annotations as objects.
"""

from pathlib import Path

import imageio.v2
import numpy as np
import taichi as ti
from PIL import Image, ImageDraw, ImageFont

from . import runtime
from .particles import Kind

FLUID, WALL, DUMMY, INACTIVE = (int(k) for k in (Kind.FLUID, Kind.WALL, Kind.DUMMY, Kind.INACTIVE))

BACKGROUND_RGB = (255, 255, 255)
TEXT_RGB = (0, 0, 0)
WALL_RGB = (64, 64, 64)
DUMMY_RGB = (176, 176, 176)
#: Fluid particles whose value is NaN (a grey between the wall and dummy greys).
NAN_RGB = (128, 128, 128)
#: Fluid colours by fluid id for ``quantity="kind"`` (tab10 without its grey).
FLUID_PALETTE = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40),
    (148, 103, 189), (140, 86, 75), (227, 119, 194), (188, 189, 34),
)  # fmt: skip

UNITS = {"speed": "m/s", "pressure": "Pa", "density": "kg/m^3"}

# Control points sampled evenly from matplotlib's maps (17 points, t = k/16); linear
# interpolation between them stays within ~5 (viridis) / ~8 (coolwarm) of 255.
_CONTROL_POINTS = {
    "viridis": "440154 48186a 472d7b 424086 3b528b 33638d 2c728e 26828e 21918c"
    " 1fa088 28ae80 3fbc73 5ec962 84d44b addc30 d8e219 fde725",
    "coolwarm": "3b4cc0 4e68d8 6282ea 779af7 8db0fe a3c2fe b9d0f9 ccd9ed dddcdc"
    " ecd3c5 f5c4ac f7b093 f4987a eb7d62 dd5f4b ca3b37 b40426",
}


def _lut(hex_points: str) -> np.ndarray:
    """256-entry uint8 table, so mapping a frame is one integer gather."""
    points = np.array([[int(h[i : i + 2], 16) for i in (0, 2, 4)] for h in hex_points.split()])
    x = np.linspace(0.0, 1.0, len(points))
    t = np.linspace(0.0, 1.0, 256)
    return np.rint(np.stack([np.interp(t, x, points[:, k]) for k in range(3)], 1)).astype(np.uint8)


CMAPS = {name: _lut(points) for name, points in _CONTROL_POINTS.items()}


def colormap(t, name: str = "viridis") -> np.ndarray:
    """RGB uint8 colours (..., 3) of ``t`` in [0, 1] (clipped); NaN maps to ``NAN_RGB``."""
    if name not in CMAPS:
        raise ValueError(f"unknown colour map {name!r}; choose one of {sorted(CMAPS)}")
    t = np.asarray(t, dtype=np.float64)
    nan = np.isnan(t)
    index = np.rint(np.clip(np.where(nan, 0.0, t), 0.0, 1.0) * 255).astype(np.intp)
    rgb = CMAPS[name][index].copy()   # a 0-d index gives a view of the table's row
    rgb[nan] = NAN_RGB
    return rgb


@ti.kernel
def _rasterise(
    pos: ti.types.ndarray(dtype=ti.f64, ndim=2),
    kinds: ti.types.ndarray(dtype=ti.i8, ndim=1),
    rgb: ti.types.ndarray(dtype=ti.u8, ndim=2),
    x0: ti.f64,
    y0: ti.f64,
    scale: ti.f64,
    radius: ti.f64,
    plot_width: ti.i32,
    key: ti.types.ndarray(dtype=ti.i32, ndim=2),
    image: ti.types.ndarray(dtype=ti.u8, ndim=3),
    serial: ti.template(),
):
    """Draw discs into ``image`` in two passes (one launch).

    Pass 1 stamps every covered pixel with the largest ``layer * n + p``, so fluid
    (layer 2) wins over walls (1) over dummies (0), and within a layer the higher index
    wins: the picture is the same on every run and backend. ``serial`` runs this pass
    on one thread with plain compares; on the 2-core CPU that is ~4x faster than
    parallel atomics, which the GPU gets instead. Pass 2 (parallel) writes the winner's
    colour or the background and resets ``key`` to -1 for the next frame, which saves
    a separate clearing launch.
    """
    n = pos.shape[0]
    height = key.shape[0]
    ti.loop_config(serialize=serial)
    for p in range(n):
        k = kinds[p]
        cx = x0 + pos[p, 0] * scale
        cy = y0 - pos[p, 1] * scale  # image rows grow downwards, world y upwards
        # The comparisons also reject NaN positions.
        visible = (
            k != INACTIVE
            and cx >= -radius
            and cx <= plot_width + radius
            and cy >= -radius
            and cy <= height + radius
        )
        if visible:
            layer = 0
            if k == FLUID:
                layer = 2
            elif k == WALL:
                layer = 1
            stamp = layer * n + p
            c_lo = ti.max(ti.i32(ti.floor(cx - radius)), 0)
            c_hi = ti.min(ti.i32(ti.ceil(cx + radius)), plot_width - 1)
            r_lo = ti.max(ti.i32(ti.floor(cy - radius)), 0)
            r_hi = ti.min(ti.i32(ti.ceil(cy + radius)), height - 1)
            for r in range(r_lo, r_hi + 1):
                for c in range(c_lo, c_hi + 1):
                    dx = c + 0.5 - cx
                    dy = r + 0.5 - cy
                    if dx * dx + dy * dy <= radius * radius:
                        if ti.static(serial):
                            if stamp > key[r, c]:
                                key[r, c] = stamp
                        else:
                            ti.atomic_max(key[r, c], stamp)
    for r, c in ti.ndrange(height, key.shape[1]):
        stamp = key[r, c]
        key[r, c] = -1
        if stamp >= 0:
            p = stamp % n
            for ch in ti.static(range(3)):
                image[r, c, ch] = rgb[p, ch]
        else:
            for ch in ti.static(range(3)):
                image[r, c, ch] = ti.u8(BACKGROUND_RGB[ch])


def _load_font(size: int) -> ImageFont.ImageFont:
    """Pillow's built-in font at ``size`` px (Pillow >= 10.1), else its fixed bitmap font."""
    try:
        return ImageFont.load_default(size=size)
    except TypeError:
        return ImageFont.load_default()


def _even(n: float) -> int:
    """Nearest even integer >= 2: H.264 (yuv420p) needs even frame sizes."""
    return max(2, 2 * int(round(n / 2.0)))


class Renderer:
    """Rasterises particle frames of the world box ``lo``..``hi`` (metres) to RGB images.

    The image is ``width`` x ``height`` pixels including a right-hand margin that holds
    the colour bar (or, for ``quantity="kind"``, a fluid/wall/dummy legend), so
    particles are never covered by it. Given one of width/height the other follows the
    box's aspect ratio; given neither, ``width = max_width``. Both are rounded to even.

    ``vmin``/``vmax`` left as None are fixed from the fluid values of the first frame
    whose finite values are not all equal (a fluid at rest has speed 0 everywhere), and
    kept for every later frame so that a video does not flicker.
    """

    def __init__(
        self,
        lo,
        hi,
        width: int | None = None,
        height: int | None = None,
        max_width: int = 960,
        quantity: str = "speed",
        vmin: float | None = None,
        vmax: float | None = None,
        cmap: str = "viridis",
        particle_radius_px: float | None = None,
        title: str | None = None,
    ):
        self.lo = np.asarray(lo, dtype=np.float64).reshape(2)
        self.hi = np.asarray(hi, dtype=np.float64).reshape(2)
        extent = self.hi - self.lo
        if not np.all(extent > 0):
            raise ValueError(f"view box needs hi > lo on both axes, got lo={lo}, hi={hi}")
        if cmap not in CMAPS:
            raise ValueError(f"unknown colour map {cmap!r}; choose one of {sorted(CMAPS)}")
        self.quantity, self.cmap, self.title = quantity, cmap, title
        self.vmin = None if vmin is None else float(vmin)
        self.vmax = None if vmax is None else float(vmax)
        self.particle_radius_px = particle_radius_px
        self._shown_range = (np.nan, np.nan)  # colour range of the last frame, for labels

        # Text scales with the image: about 1/64 of its width, at least 10 px.
        if width is not None:
            reference = width
        elif height is not None:
            reference = height * extent[0] / extent[1]
        else:
            reference = max_width
        self.font = _load_font(max(10, int(round(reference / 64))))
        probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
        self._line_h = probe.textbbox((0, 0), "Ag0", font=self.font)[3]
        self._pad = max(4, self._line_h // 3)
        self._swatch = max(8, self._line_h)
        margin = self._margin_width(probe)

        if width is None and height is None:
            width = max_width
        if width is not None:
            if height is None:
                height = (width - margin) * extent[1] / extent[0]
        else:
            width = height * extent[0] / extent[1] + margin
        self.width, self.height = _even(width), _even(height)
        self.plot_width = self.width - margin
        if self.plot_width < 2:
            raise ValueError(
                f"width {self.width} px leaves no room for particles beside the "
                f"{margin} px colour bar margin"
            )
        # Uniform scale, box centred in the plot area (letterboxed if both sizes given).
        self.scale = min(self.plot_width / extent[0], self.height / extent[1])
        offset_x = 0.5 * (self.plot_width - self.scale * extent[0])
        offset_y = 0.5 * (self.height - self.scale * extent[1])
        self._x0 = offset_x - self.lo[0] * self.scale
        self._y0 = self.height - offset_y + self.lo[1] * self.scale
        self._key = ti.ndarray(dtype=ti.i32, shape=(self.height, self.width))
        self._key.fill(-1)

    def _margin_width(self, probe: ImageDraw.ImageDraw) -> int:
        """Pixels reserved on the right, sized for the widest text the margin holds."""

        def text_w(s: str) -> int:
            return probe.textbbox((0, 0), s, font=self.font)[2]

        if self.quantity == "kind":
            widest = max(text_w("fluid 00"), text_w("dummy"))
            return 3 * self._pad + self._swatch + widest
        widest_header = max(text_w(line) for line in self._bar_header())
        bar = 3 * self._pad + self._swatch + text_w(self._format(-8.888e88))
        return max(bar, 2 * self._pad + widest_header)

    def _bar_header(self) -> list[str]:
        unit = UNITS.get(self.quantity)
        return [self.quantity] + ([f"[{unit}]"] if unit else [])

    @staticmethod
    def _format(v: float) -> str:
        return f"{v:.4g}"

    def render(
        self, positions, values, kinds, time: float | None = None, spacing: float | None = None
    ) -> np.ndarray:
        """One frame as an (H, W, 3) uint8 array.

        positions: (N, 2) or (N, 3) metres (3-D is projected onto x-y); values: (N,) the
        quantity to colour fluid by (fluid id for ``quantity="kind"``), NaN drawn grey;
        kinds: (N,) 0 fluid, 1 wall, 2 dummy, 3 inactive (skipped); time: seconds, shown
        top-left; spacing: particle spacing in metres, sets the default disc radius.
        """
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        values = np.asarray(values, dtype=np.float64)
        kinds = np.ascontiguousarray(kinds, dtype=np.int8)
        n = len(positions)
        if positions.ndim != 2 or positions.shape[1] not in (2, 3):
            raise ValueError(f"positions must be (N, 2) or (N, 3), got {positions.shape}")
        if values.shape != (n,) or kinds.shape != (n,):
            raise ValueError(
                f"values {values.shape} and kinds {kinds.shape} must be ({n},) like positions"
            )

        rgb = np.zeros((n, 3), dtype=np.uint8)
        rgb[kinds == WALL] = WALL_RGB
        rgb[kinds == DUMMY] = DUMMY_RGB
        fluid = kinds == FLUID
        rgb[fluid] = self._fluid_colours(values[fluid])

        if self.particle_radius_px is not None:
            radius = self.particle_radius_px
        elif spacing is not None:
            radius = 0.5 * spacing * self.scale
        else:
            radius = 2.0
        image = np.empty((self.height, self.width, 3), dtype=np.uint8)
        # ``image`` is a numpy array bound to an ndarray argument: zero-copy on the CPU
        # backend (no extra to_numpy launch), copied to and from the device on CUDA.
        _rasterise(
            positions, kinds, rgb, self._x0, self._y0, self.scale, max(1.0, float(radius)),
            self.plot_width, self._key, image, runtime.serial_light_loops(),
        )  # fmt: skip
        return self._annotate(image, values[fluid], time)

    def _fluid_colours(self, v: np.ndarray) -> np.ndarray:
        if self.quantity == "kind":
            palette = np.array(FLUID_PALETTE + (NAN_RGB,), dtype=np.uint8)
            ids = np.where(np.isfinite(v), v, -1).astype(np.int64)
            return palette[np.where(ids >= 0, ids % len(FLUID_PALETTE), len(FLUID_PALETTE))]
        lo, hi = self._range(v)
        t = (v - lo) / (hi - lo) if hi > lo else np.where(np.isnan(v), np.nan, 0.0)
        return colormap(t, self.cmap)

    def _range(self, v: np.ndarray) -> tuple[float, float]:
        """Colour range for this frame; fixes vmin/vmax the first time it is not degenerate."""
        finite = v[np.isfinite(v)]
        frame_lo, frame_hi = (finite.min(), finite.max()) if finite.size else (np.nan, np.nan)
        lo = self.vmin if self.vmin is not None else float(frame_lo)
        hi = self.vmax if self.vmax is not None else float(frame_hi)
        if hi > lo:
            self.vmin, self.vmax = lo, hi
        self._shown_range = (lo, hi)
        return lo, hi

    def _annotate(self, image: np.ndarray, fluid_values: np.ndarray, time) -> np.ndarray:
        """Colour bar or legend in the margin; time and title over the plot area."""
        pad, line_h, x_bar = self._pad, self._line_h, self.plot_width + self._pad
        if self.quantity != "kind":
            top = 2 * pad + len(self._bar_header()) * line_h + line_h // 2
            bottom = self.height - pad - line_h // 2
            if bottom > top:
                ramp = CMAPS[self.cmap][np.linspace(255, 0, bottom - top).astype(np.intp)]
                image[top:bottom, x_bar : x_bar + self._swatch] = ramp[:, None, :]
        pil = Image.fromarray(image)
        draw = ImageDraw.Draw(pil)
        x_text = x_bar + self._swatch + pad

        if self.quantity == "kind":
            ids = np.unique(fluid_values[np.isfinite(fluid_values)]).astype(np.int64)
            entries = [(FLUID_PALETTE[i % len(FLUID_PALETTE)], f"fluid {i}") for i in ids]
            entries += [(WALL_RGB, "wall"), (DUMMY_RGB, "dummy")]
            for row, (colour, label) in enumerate(entries):
                y = pad + row * (line_h + pad)
                draw.rectangle(
                    [x_bar, y, x_bar + self._swatch - 1, y + line_h - 1],
                    fill=colour, outline=TEXT_RGB,
                )  # fmt: skip
                draw.text((x_text, y), label, fill=TEXT_RGB, font=self.font)
        else:
            for row, line in enumerate(self._bar_header()):
                draw.text((x_bar, pad + row * line_h), line, fill=TEXT_RGB, font=self.font)
            if bottom > top:
                # Frame drawn around the ramp, so its end colours stay visible.
                draw.rectangle([x_bar - 1, top - 1, x_bar + self._swatch, bottom], outline=TEXT_RGB)
                lo, hi = self._shown_range
                for y, v in ((top, hi), (bottom, lo)):
                    draw.text(
                        (x_text, y - line_h // 2), self._format(v), fill=TEXT_RGB, font=self.font
                    )

        right = pad
        if time is not None:
            right = self._boxed_text(draw, (pad, pad), f"t = {time:.4f} s")
        if self.title:
            width = draw.textbbox((0, 0), self.title, font=self.font)[2]
            x = max(right + 2 * pad, (self.plot_width - width) // 2)
            self._boxed_text(draw, (x, pad), self.title)
        return np.array(pil)

    def _boxed_text(self, draw: ImageDraw.ImageDraw, xy, text: str) -> int:
        """Text on a background box, readable over particles; returns its right edge."""
        box = draw.textbbox(xy, text, font=self.font)
        draw.rectangle([box[0] - 2, box[1] - 2, box[2] + 2, box[3] + 2], fill=BACKGROUND_RGB)
        draw.text(xy, text, fill=TEXT_RGB, font=self.font)
        return box[2]


def save_png(path, image: np.ndarray) -> Path:
    """Write ``image`` to ``path`` as PNG, creating parent folders."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.v2.imwrite(path, image, format="png")
    return path


class VideoWriter:
    """Streams frames to an H.264 MP4 via imageio-ffmpeg; falls back to a GIF.

    ffmpeg only starts on the first frame, so the fallback is decided there: if the MP4
    writer cannot be opened or fed (no ffmpeg, no libx264), frames go to a GIF with the
    same stem instead, and :attr:`path` names the file actually written. The GIF frames
    are kept in memory (palettised, 1 byte per pixel) until :meth:`close`.
    """

    def __init__(self, path, fps: float = 30):
        self.path = Path(path)
        self.fps = fps
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._mp4 = None
        self._gif_frames: list[Image.Image] | None = None

    def __enter__(self) -> "VideoWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def append(self, image: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 frame; all frames must have the same size."""
        if self._mp4 is None and self._gif_frames is None:
            try:
                self._mp4 = imageio.v2.get_writer(
                    self.path, fps=self.fps, codec="libx264", quality=7, macro_block_size=1
                )
                self._mp4.append_data(image)
                return
            except (ImportError, OSError, RuntimeError, ValueError):
                self._abandon_mp4()
                self.path = self.path.with_suffix(".gif")
                self._gif_frames = []
        if self._gif_frames is not None:
            self._gif_frames.append(Image.fromarray(np.asarray(image)).quantize(256))
        else:
            self._mp4.append_data(image)

    def _abandon_mp4(self) -> None:
        if self._mp4 is not None:
            try:
                self._mp4.close()
            except (OSError, RuntimeError, ValueError):
                pass  # the writer already failed; its error was the one that mattered
            self._mp4 = None
        self.path.unlink(missing_ok=True)

    def close(self) -> None:
        """Finish the file (nothing is written if no frame was appended)."""
        if self._mp4 is not None:
            self._mp4.close()
            self._mp4 = None
        if self._gif_frames:
            first, *rest = self._gif_frames
            first.save(
                self.path,
                save_all=True,
                append_images=rest,
                duration=max(10, int(round(1000 / self.fps))),  # ms per frame
                loop=0,
            )
        self._gif_frames = None


def frames_to_video(frame_paths, path, fps: float = 30) -> Path:
    """Build a video from PNG files (in the given order); returns the path written."""
    frame_paths = list(frame_paths)
    if not frame_paths:
        raise ValueError("frames_to_video needs at least one frame")
    with VideoWriter(path, fps=fps) as writer:
        for frame in frame_paths:
            writer.append(np.asarray(imageio.v2.imread(frame))[..., :3])
    return writer.path
