"""File > Export's options dialog: the current view's values as defaults, the same options as
``emphasis render`` (the dialog's options and the command line it shows round-trip), and a
capture's filmstrip that follows the root, the figure never against a panel's edge."""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from app.cli.main import build_parser
from app.render.camera import Camera
from app.render.options import RenderOptions, options_from_args, render_args
from app.render.trails import TrailSettings
from app.studio.menus import exports
from tests.app.render.test_options import figure_box

pytestmark = [pytest.mark.gui, pytest.mark.gl]


@pytest.fixture
def studio(make_window):  # type: ignore[no-untyped-def]
    return make_window("punch", install_plugins=True)


def test_the_video_dialog_offers_the_current_view(studio, monkeypatch: pytest.MonkeyPatch,  # type: ignore[no-untyped-def]
                                                  tmp_path: Path) -> None:
    seen: list[exports.RenderOptionsDialog] = []

    def ask(dialog: exports.RenderOptionsDialog) -> bool:
        seen.append(dialog)
        return False

    monkeypatch.setattr(exports, "ask_render_options", ask)
    actions = studio.export_actions
    assert not actions.run_video()
    options = seen[0].options()
    viewport = studio.viewport
    assert options.size == (viewport.width() // 2 * 2, viewport.height() // 2 * 2)
    assert options.fps is None and seen[0].fps_box.value() == studio.document.motion.fps
    assert options.frame_range is None
    assert (seen[0].first_box.value(), seen[0].last_box.value()) == (0.0, 24.0)
    assert options.camera == "motion"  # a keyframed demo, camera not moved: the whole motion
    assert options.trails == viewport.trails and options.overlay is False
    # The view moved: a fixed camera, that view; overlay and trails as the viewport has them.
    viewport.set_camera(Camera(yaw=75.0, pitch=20.0, distance=5.5, target=(0.2, 1.1, -0.3)))
    viewport.set_overlay(True)
    viewport.set_trails(TrailSettings(True))
    assert not actions.run_video()
    options = seen[1].options()
    assert (options.camera, options.distance, options.target) == ("fixed", 5.5, (0.2, 1.1, -0.3))
    assert (options.yaw, options.pitch, options.overlay, options.trails.enabled) == (75.0, 20.0, True, True)
    # Following the root.
    viewport.set_follow_root(True)
    assert not actions.run_video()
    assert seen[2].options().camera == "follow"


@pytest.mark.parametrize("options", [
    RenderOptions(size=(640, 360), fps=12.0, frame_range=(4.0, 20.0), camera="follow", yaw=10.0, pitch=30.0,
                  trails=TrailSettings(True, ("forearm_l",), 12.0), labels=False),
    RenderOptions(size=(320, 240), camera="fixed", yaw=75.0, pitch=20.0, distance=5.5,
                  target=(0.2, 1.1, -0.3), overlay=True),
    RenderOptions(camera="motion"),
])
def test_the_dialog_and_the_command_line_round_trip(studio, options: RenderOptions) -> None:  # type: ignore[no-untyped-def]
    dialog = exports.RenderOptionsDialog(studio, "video", options, (0.0, 24.0), 24.0, source="punch.json")
    assert dialog.options() == options
    # A video has no rows field (a filmstrip no range and rate): hidden, not drawn over the form.
    assert not dialog.rows_edit.isVisibleTo(dialog) and dialog.fps_box.isVisibleTo(dialog)
    strip = exports.RenderOptionsDialog(studio, "filmstrip", options, (0.0, 24.0), 24.0)
    assert strip.rows_edit.isVisibleTo(strip) and not strip.fps_box.isVisibleTo(strip)
    words = shlex.split(dialog.command_line())
    assert words[:5] == ["emphasis", "render", "punch.json", "-o", "OUT.mp4"]
    assert words[5:] == render_args(options)
    args = build_parser("render").parse_args(words[1:])
    assert options_from_args(args) == options
    # And back into the dialog.
    again = exports.RenderOptionsDialog(studio, "video", options_from_args(args), (0.0, 24.0), 24.0)
    assert again.options() == options


def test_a_video_export_uses_the_dialog_s_range_and_rate(studio, monkeypatch: pytest.MonkeyPatch,  # type: ignore[no-untyped-def]
                                                         tmp_path: Path) -> None:
    import imageio.v2 as imageio

    def ask(dialog: exports.RenderOptionsDialog) -> bool:
        dialog.width_box.setValue(160)
        dialog.height_box.setValue(80)
        dialog.first_box.setValue(6.0)
        dialog.last_box.setValue(18.0)
        dialog.fps_box.setValue(12.0)
        return True

    monkeypatch.setattr(exports, "ask_render_options", ask)
    monkeypatch.setattr(exports, "ask_save_path", lambda *a: tmp_path / "part.mp4")
    assert studio.export_actions.run_video()
    assert studio.errors == []
    reader = imageio.get_reader(tmp_path / "part.mp4")
    assert reader.count_frames() == 7  # 6, 8, ..., 18: half the motion's 24 fps
    assert reader.get_data(0).shape[:2] == (80, 160)


def test_a_capture_filmstrip_follows_the_root_and_keeps_the_figure_off_the_edges(  # type: ignore[no-untyped-def]
        studio, cmu_bvh: Path, tmp_path: Path) -> None:
    """The studio's filmstrip used the viewport's camera at the playhead for every row: the
    figure stood against the right edge of each panel. Following the root, it is in the middle."""
    assert studio.open_path(cmu_bvh, wait=True)
    actions = studio.export_actions
    assert actions.view_options().camera == "follow"
    actions.size = (320, 160)
    rows = [0.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0]
    assert actions.export_filmstrip_to(tmp_path / "walk.png", rows)
    assert studio.errors == []
    with Image.open(tmp_path / "walk.png") as image:
        strip = np.asarray(image.convert("RGB"))
    for i in range(len(rows)):
        for panel in (strip[i * 160:(i + 1) * 160, :160], strip[i * 160:(i + 1) * 160, 160:]):
            top, bottom, left, right = figure_box(panel)
            assert min(left, 159 - right, top, 159 - bottom) >= 2, (rows[i], top, bottom, left, right)
            middle = (left + right) / 2
            assert 40 < middle < 120, (rows[i], middle)
            assert bottom - top + 1 >= 0.45 * 160
