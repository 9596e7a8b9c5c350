"""Offscreen renderer: geometry, colours, fixed colour range, PNG and video output."""

import imageio.v2
import numpy as np
import pytest
from PIL import Image

from taichi_mps import render, runtime
from taichi_mps.render import (
    BACKGROUND_RGB,
    DUMMY_RGB,
    FLUID_PALETTE,
    NAN_RGB,
    WALL_RGB,
    Renderer,
    VideoWriter,
    colormap,
    frames_to_video,
    save_png,
)

FLUID, WALL, DUMMY, INACTIVE = 0, 1, 2, 3


@pytest.fixture(scope="module", autouse=True)
def taichi_cpu():
    runtime.init(arch="cpu")


def box_renderer(**kwargs):
    """2 m x 1 m box at 100 px/m: world (x, y) lands near pixel (row 100 - 100 y, col 100 x)."""
    kwargs.setdefault("particle_radius_px", 3)
    return Renderer((0.0, 0.0), (2.0, 1.0), height=100, **kwargs)


def pixel(image, x, y):
    return tuple(int(c) for c in image[int(100 - 100 * y), int(100 * x)])


def frame(renderer, points, values, kinds, **kwargs):
    return renderer.render(
        np.array(points, dtype=float), np.array(values, dtype=float),
        np.array(kinds, dtype=np.int8), **kwargs,
    )  # fmt: skip


def test_frame_shape_dtype_and_even_sizes():
    for r in (
        Renderer((0, 0), (1, 0.5), width=201),
        Renderer((0, 0), (1, 0.37), height=101),
        Renderer((0, 0), (1, 0.5)),
    ):
        image = frame(r, [[0.5, 0.25], [0.1, 0.1]], [0.0, 1.0], [FLUID, WALL])
        assert image.shape == (r.height, r.width, 3)
        assert image.dtype == np.uint8
        assert r.width % 2 == 0 and r.height % 2 == 0
        assert r.plot_width < r.width  # a margin is reserved for the colour bar
    assert Renderer((0, 0), (1, 0.5)).width == 960


def test_colormap_tables():
    assert tuple(colormap(0.0)) == (68, 1, 84)  # viridis ends
    assert tuple(colormap(1.0)) == (253, 231, 37)
    assert tuple(colormap(2.0)) == (253, 231, 37)  # clipped
    assert np.abs(colormap(0.5, "coolwarm").astype(int) - (221, 220, 220)).max() <= 2
    assert tuple(colormap(np.nan)) == NAN_RGB
    # a scalar NaN wrote NAN_RGB into the table's first row (a 0-d index is a view)
    assert tuple(colormap(0.0)) == (68, 1, 84)
    with pytest.raises(ValueError):
        colormap(0.5, "jet")


def test_fluid_particle_lands_flipped_with_its_colour():
    r = box_renderer(vmin=0.0, vmax=1.0)
    image = frame(r, [[0.5, 0.2]], [0.25], [FLUID])
    assert pixel(image, 0.5, 0.2) == tuple(colormap(0.25))
    assert pixel(image, 0.5, 0.8) == BACKGROUND_RGB  # where it would be without the flip
    assert pixel(image, 1.5, 0.2) == BACKGROUND_RGB


def test_walls_dummies_grey_fluid_on_top_inactive_skipped():
    r = box_renderer(vmin=0.0, vmax=1.0)
    points = [[0.3, 0.5], [0.3, 0.5], [1.0, 0.5], [1.5, 0.5], [0.6, 0.3]]
    # The fluid particle is listed before the wall it overlaps and must still be on top.
    image = frame(r, points, [1.0, 0.0, 0.0, 0.0, 0.0], [FLUID, WALL, WALL, DUMMY, INACTIVE])
    assert pixel(image, 0.3, 0.5) == tuple(colormap(1.0))
    assert pixel(image, 1.0, 0.5) == WALL_RGB
    assert pixel(image, 1.5, 0.5) == DUMMY_RGB
    assert pixel(image, 0.6, 0.3) == BACKGROUND_RGB
    for grey in (WALL_RGB, DUMMY_RGB):
        assert len(set(grey)) == 1
    assert WALL_RGB < DUMMY_RGB  # walls darker than dummies


def test_nan_values_render_grey():
    r = box_renderer()
    image = frame(r, [[0.5, 0.5], [1.0, 0.5], [1.5, 0.5]], [np.nan, 0.3, 0.7], [FLUID] * 3)
    assert pixel(image, 0.5, 0.5) == NAN_RGB
    assert len(set(NAN_RGB)) == 1
    assert (r.vmin, r.vmax) == (0.3, 0.7)  # the range ignores NaN
    # A frame of NaN only (or no particles at all) still renders.
    assert frame(box_renderer(), [[0.5, 0.5]], [np.nan], [FLUID]).shape[2] == 3
    assert frame(box_renderer(), np.zeros((0, 2)), [], []).shape[2] == 3


def test_colour_range_fixed_after_first_frame():
    r = box_renderer()
    assert (r.vmin, r.vmax) == (None, None)
    frame(r, [[0.5, 0.5], [1.0, 0.5], [1.5, 0.5]], [0.0, 1.0, 2.0], [FLUID] * 3)
    assert (r.vmin, r.vmax) == (0.0, 2.0)
    image = frame(r, [[0.5, 0.5], [1.5, 0.5]], [1.0, 10.0], [FLUID] * 2)
    assert (r.vmin, r.vmax) == (0.0, 2.0)
    assert pixel(image, 0.5, 0.5) == tuple(colormap(0.5))
    assert pixel(image, 1.5, 0.5) == tuple(colormap(1.0))

    # A fluid at rest (all speeds equal) does not fix a zero-width range.
    r = box_renderer()
    frame(r, [[0.5, 0.5], [1.0, 0.5]], [0.0, 0.0], [FLUID] * 2)
    assert (r.vmin, r.vmax) == (None, None)
    frame(r, [[0.5, 0.5], [1.0, 0.5]], [0.0, 3.0], [FLUID] * 2)
    assert (r.vmin, r.vmax) == (0.0, 3.0)

    # Given limits are kept; walls do not take part in the range.
    r = box_renderer(vmin=-1.0)
    frame(r, [[0.5, 0.5], [1.0, 0.5]], [1.0, 50.0], [FLUID, WALL])
    assert (r.vmin, r.vmax) == (-1.0, 1.0)


def test_parallel_and_serial_rasterisers_agree(monkeypatch):
    """The GPU path (parallel atomics) draws the same picture as the CPU's serial one."""
    rng = np.random.default_rng(0)
    points = rng.uniform((0, 0), (2, 1), size=(400, 2))
    values, kinds = rng.uniform(size=400), rng.integers(0, 4, size=400)
    serial = frame(box_renderer(vmin=0, vmax=1), points, values, kinds)
    monkeypatch.setattr(render.runtime, "serial_light_loops", lambda: False)
    parallel = frame(box_renderer(vmin=0, vmax=1), points, values, kinds)
    np.testing.assert_array_equal(serial, parallel)


def test_3d_positions_are_projected_onto_xy():
    r = box_renderer(vmin=0.0, vmax=1.0)
    image = frame(r, [[0.5, 0.2, 0.7]], [1.0], [FLUID])
    assert pixel(image, 0.5, 0.2) == tuple(colormap(1.0))


def test_default_radius_is_half_the_spacing():
    r = Renderer((0.0, 0.0), (2.0, 1.0), height=100)
    image = frame(r, [[1.0, 0.5]], [0.0], [WALL], spacing=0.1)  # 10 px apart -> radius 5 px
    covered = np.all(image[:, : r.plot_width] == WALL_RGB, axis=2).sum()
    assert 60 < covered < 100  # pi * 5^2 = 78.5


def test_kind_quantity_colours_fluid_by_id():
    r = box_renderer(quantity="kind")
    image = frame(r, [[0.5, 0.5], [1.0, 0.5], [1.5, 0.5]], [0, 1, 0], [FLUID, FLUID, WALL])
    assert pixel(image, 0.5, 0.5) == FLUID_PALETTE[0]
    assert pixel(image, 1.0, 0.5) == FLUID_PALETTE[1]
    assert pixel(image, 1.5, 0.5) == WALL_RGB


def test_annotation_stays_out_of_the_plot_and_shows_time():
    r = box_renderer(vmin=0.0, vmax=1.0)
    args = ([[1.0, 0.5]], [0.5], [FLUID])
    plain, timed = frame(r, *args), frame(r, *args, time=0.1234)
    margin = plain[:, r.plot_width :]
    assert (margin == colormap(1.0)).all(axis=2).any()  # the colour bar's top
    assert (margin == colormap(0.0)).all(axis=2).any()  # and bottom
    assert (margin.sum(axis=2) < 100).any()  # dark label text
    corner = (slice(0, 20), slice(0, 60))
    assert (plain[corner] == BACKGROUND_RGB).all()
    assert (timed[corner].sum(axis=2) < 300).any()  # "t = 0.1234 s"


def test_save_png_round_trip(tmp_path):
    image = frame(box_renderer(), [[1.0, 0.5]], [0.5], [FLUID], time=0.5)
    path = save_png(tmp_path / "a" / "b" / "frame.png", image)
    np.testing.assert_array_equal(imageio.v2.imread(path), image)


def gradient_frames(n=5, height=48, width=64):
    ramp = np.linspace(0, 255, width, dtype=np.uint8)
    return [np.stack([np.tile(ramp, (height, 1))] * 3, axis=2) // (k + 1) for k in range(n)]


def test_video_writer_mp4(tmp_path):
    with VideoWriter(tmp_path / "out" / "movie.mp4", fps=10) as video:
        for image in gradient_frames():
            video.append(image)
    assert video.path == tmp_path / "out" / "movie.mp4"
    assert video.path.stat().st_size > 0
    with imageio.v2.get_reader(video.path) as reader:
        assert reader.count_frames() == 5


class BrokenPipeWriter:
    """An MP4 writer whose ffmpeg dies on the first frame (e.g. no libx264)."""

    def append_data(self, image):
        raise OSError("[Errno 32] Broken pipe")

    def close(self):
        pass


@pytest.mark.parametrize("failure", ["no ffmpeg", "no libx264"])
def test_video_writer_falls_back_to_gif(tmp_path, monkeypatch, failure):
    def get_writer(*args, **kwargs):
        if failure == "no ffmpeg":
            raise RuntimeError("No ffmpeg exe could be found")
        return BrokenPipeWriter()

    monkeypatch.setattr(render.imageio.v2, "get_writer", get_writer)
    with VideoWriter(tmp_path / "movie.mp4", fps=10) as video:
        for image in gradient_frames():
            video.append(image)
    assert video.path == tmp_path / "movie.gif"
    assert not (tmp_path / "movie.mp4").exists()
    with Image.open(video.path) as gif:
        assert gif.n_frames == 5
        assert gif.info["duration"] == 100


def test_frames_to_video(tmp_path):
    paths = [save_png(tmp_path / f"f{k:03d}.png", im) for k, im in enumerate(gradient_frames(3))]
    out = frames_to_video(paths, tmp_path / "clip.mp4", fps=5)
    assert out.exists() and out.stat().st_size > 0
    with pytest.raises(ValueError):
        frames_to_video([], tmp_path / "empty.mp4", fps=5)
