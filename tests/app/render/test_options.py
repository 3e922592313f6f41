"""The render options ``emphasis render`` and the studio's export share: the frame range of a
video, the cameras (the figure of a capture large and in the middle), the round trip to flags."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import numpy.typing as npt
import pytest

from app.cli.trail_flags import add_trail_flags
from app.render.camera import Camera
from app.render.export import ExportError, render_filmstrip
from app.render.methods import Figures
from app.render.options import (
    RenderOptions,
    add_render_flags,
    camera_mode,
    export_camera,
    export_with_options,
    options_from_args,
    parse_frames_or_range,
    render_args,
)
from app.render.trails import TrailSettings
from engine.method.emphasis import EmphasisResult, emphasize

ImageArray = npt.NDArray[np.uint8]


@pytest.fixture(scope="module")
def cmu(request: pytest.FixtureRequest) -> EmphasisResult:
    from engine.formats.io import load_motion
    from tests.conftest import CMU_BVH

    if not CMU_BVH.is_file():
        pytest.skip(f"motion capture not found at {CMU_BVH} (see ../shared/data/README.md)")
    return emphasize(load_motion(CMU_BVH))


def figure_rows(panel: ImageArray) -> tuple[int, int] | None:
    """First and last row of ``panel`` holding the figure: its boxes are the only saturated
    colours (the background, floor grid and shadows are greys)."""
    rgb = panel.astype(np.int16)
    coloured = (rgb.max(axis=2) - rgb.min(axis=2)) > 45
    coloured[: panel.shape[0] // 8, : panel.shape[1] // 4] = False  # the label's corner
    rows = np.flatnonzero(coloured.any(axis=1))
    return None if rows.size == 0 else (int(rows[0]), int(rows[-1]))


def figure_box(panel: ImageArray) -> tuple[int, int, int, int]:
    """``(top, bottom, left, right)`` of the figure's saturated pixels in ``panel``."""
    rgb = panel.astype(np.int16)
    coloured = (rgb.max(axis=2) - rgb.min(axis=2)) > 45
    coloured[: panel.shape[0] // 8, : panel.shape[1] // 4] = False
    rows, cols = np.flatnonzero(coloured.any(axis=1)), np.flatnonzero(coloured.any(axis=0))
    return int(rows[0]), int(rows[-1]), int(cols[0]), int(cols[-1])


def test_a_capture_follows_the_root_by_default_and_a_demo_frames_the_motion(arch: EmphasisResult,
                                                                            cmu: EmphasisResult) -> None:
    assert camera_mode(RenderOptions(), cmu.motion) == "follow"
    assert camera_mode(RenderOptions(), arch.motion) == "motion"
    assert camera_mode(RenderOptions(camera="motion"), cmu.motion) == "motion"
    # A demo with the default view keeps the renderer's own framing: the paper's figures stay.
    assert export_camera(arch, RenderOptions(), Figures(), [0.0, 4.0]) is None


@pytest.mark.gl
def test_the_cmu_figure_fills_half_the_frame_height_and_stays_in_the_middle(gl_context: object,
                                                                          cmu: EmphasisResult,
                                                                          tmp_path: Path) -> None:
    """``emphasis render cmu-01_01.bvh -o x.mp4`` framed the whole walk: the figure was ~60 px of
    400 and drifted. Following the root, it is at least half the height in every frame, and never
    against a panel's edge."""
    size = (320, 160)
    out = export_with_options(cmu, tmp_path / "walk.mp4", RenderOptions(size=size, fps=10.0,
                                                                        frame_range=(0.0, 2700.0)),
                              samples=0)
    heights, edges = [], []
    for image in imageio.get_reader(out):
        for panel in (image[:, : size[0] // 2], image[:, size[0] // 2:]):
            top, bottom, left, right = figure_box(panel)
            heights.append(bottom - top + 1)
            edges.append(min(top, left, panel.shape[1] - 1 - right, panel.shape[0] - 1 - bottom))
    assert len(heights) == 2 * 226  # frames 0..2700 at 10 of the capture's 120 fps: every 12th
    # Standing, at least half the height; crouched before a jump (frame ~1524) a little less.
    assert np.percentile(heights, 10) >= size[1] / 2, sorted(heights)[:50]
    assert min(heights) >= 0.45 * size[1]
    assert min(edges) >= 2, min(edges)
    # The whole-motion camera (what "render" did before) shows a small figure.
    whole = render_filmstrip(cmu, [1200.0], size, export_camera(
        cmu, RenderOptions(size=size, camera="motion", yaw=41.0), Figures(), [0.0, 2751.0]), samples=0)
    rows = figure_rows(whole[:, : size[0] // 2])
    assert rows is not None and rows[1] - rows[0] + 1 < 0.45 * size[1]


@pytest.mark.gl
def test_a_video_plays_its_frame_range(gl_context: object, punch: EmphasisResult, tmp_path: Path) -> None:
    part = RenderOptions(size=(128, 64), frame_range=(4, 15))
    out = export_with_options(punch, tmp_path / "part.mp4", part, samples=0)
    assert imageio.get_reader(out).count_frames() == 12  # frames 4, 5, ..., 15
    gif = export_with_options(punch, tmp_path / "part.gif", RenderOptions(size=(128, 64), frame_range=(4, 15),
                                                                          fps=12.0), samples=0)
    assert len(imageio.mimread(gif)) == 6  # half the motion's 24 fps: every other frame


def test_frames_outside_the_motion_or_a_list_for_a_video_are_refused(punch: EmphasisResult,
                                                                    tmp_path: Path) -> None:
    with pytest.raises(ExportError, match="reach outside the motion"):
        export_with_options(punch, tmp_path / "x.mp4", RenderOptions(frame_range=(0, 999)))
    with pytest.raises(ExportError, match="a video plays a range"):
        export_with_options(punch, tmp_path / "x.mp4", RenderOptions(frames=(0.0, 4.0)))
    with pytest.raises(ExportError, match="a frame rate applies to a video"):
        export_with_options(punch, tmp_path / "x.png", RenderOptions(fps=10.0))
    assert not list(tmp_path.iterdir())


def test_a_fixed_camera_is_the_one_given_or_framed_on_the_first_frame(punch: EmphasisResult) -> None:
    given = RenderOptions(camera="fixed", yaw=10.0, pitch=5.0, distance=3.0, target=(0.1, 0.9, 0.0))
    assert export_camera(punch, given, Figures(), [0.0, 8.0]) == Camera(10.0, 5.0, 3.0, (0.1, 0.9, 0.0))
    framed = export_camera(punch, RenderOptions(camera="fixed"), Figures(), [8.0, 12.0])
    assert isinstance(framed, Camera)
    with pytest.raises(ExportError, match="both its distance and its target"):
        RenderOptions(camera="fixed", distance=3.0)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    add_render_flags(p)
    add_trail_flags(p)
    return p


@pytest.mark.parametrize("options", [
    RenderOptions(),
    RenderOptions(size=(1280, 720), fps=30.0, frame_range=(120.0, 480.5), camera="follow", yaw=-12.5,
                  pitch=20.0, trails=TrailSettings(True, ("LeftHand", "RightFoot"), 30.0), labels=False),
    RenderOptions(frames=(0.0, 4.0, 8.5), camera="motion", overlay=True),
    RenderOptions(camera="fixed", yaw=123.456789, pitch=-7.25, distance=3.14159265358979,
                  target=(0.1, 1.0 / 3.0, -2.0)),
])
def test_options_round_trip_through_the_command_line_flags(options: RenderOptions) -> None:
    args = render_args(options)
    assert options_from_args(parser().parse_args(args)) == options
    assert render_args(options_from_args(parser().parse_args(args))) == args


def test_frames_are_a_list_or_a_range() -> None:
    assert parse_frames_or_range("0, 4,8") == ((0.0, 4.0, 8.0), None)
    assert parse_frames_or_range("100..400") == (None, (100.0, 400.0))
    assert parse_frames_or_range("100:400") == (None, (100.0, 400.0))
    with pytest.raises(ExportError, match="first at most the last"):
        parse_frames_or_range("9..3")
