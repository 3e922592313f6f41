"""The studio shows a glTF file's character: read on open, boxes on a toggle (View menu, B,
kept in the settings), a mesh that cannot be read a status-bar note and the boxes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import Qt

from app.render.headless import frame_label
from tests.app.conftest import make_settings
from tests.app.halves import assert_same_picture
from tests.app.studio.viewport.test_viewport import grab
from tests.engine.formats.skinned_gltf import write_skinned_gltf

pytestmark = [pytest.mark.gui, pytest.mark.gl]


def _red(pixels: np.ndarray) -> int:
    r, g, b = (pixels[..., c].astype(int) for c in range(3))
    return int(np.count_nonzero((r > 90) & (r > 2.5 * g) & (r > 2.5 * b)))


def test_a_gltf_character_is_drawn_and_boxes_are_a_toggle(make_window, tmp_path: Path, qtbot,  # type: ignore[no-untyped-def]
                                                          settings_file: Path) -> None:
    window = make_window()
    viewport = window.viewport
    assert viewport.character is None and not window.boxes_action.isEnabled()  # a demo: boxes
    assert window.open_path(write_skinned_gltf(tmp_path / "tube.glb"), wait=True)
    assert viewport.character is not None and viewport.mesh_shown()
    assert window.boxes_action.isEnabled() and not window.boxes_action.isChecked()
    assert window.statusBar().currentMessage().startswith("character: 480 triangles, 3 joints")
    viewport.playhead.set_frame(6.0)
    assert _red(grab(viewport)) > 1000
    window.boxes_action.trigger()  # View > Draw boxes
    assert not viewport.mesh_shown() and _red(grab(viewport)) == 0
    assert make_settings(settings_file).value("view/boxes") in (True, "true")
    qtbot.keyClick(viewport, Qt.Key.Key_B)  # back to the character
    assert viewport.mesh_shown() and not window.boxes_action.isChecked() and _red(grab(viewport)) > 1000
    window.boxes_action.trigger()
    # Kept in the settings: the next window draws boxes from the start.
    again = make_window(settings=make_settings(settings_file))
    assert again.boxes_action.isChecked() and not again.viewport.show_mesh
    assert again.open_path(tmp_path / "tube.glb", wait=True)
    assert again.viewport.character is not None and not again.viewport.mesh_shown()
    assert window.open_path(write_skinned_gltf(tmp_path / "other.glb"), wait=True)
    assert window.viewport.character is not None


def test_without_emphasis_the_two_characters_are_the_same_pixels(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    assert window.open_path(write_skinned_gltf(tmp_path / "tube.glb"), wait=True)
    viewport = window.viewport
    emphasis = window.document.motion.settings
    flat = window.document.motion.with_settings(emphasis.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    window.document.apply(flat, "no emphasis")
    viewport.playhead.set_frame(6.0)
    pixels = grab(viewport)
    height, width = pixels.shape[:2]
    half = width // 2
    left, right = pixels[:, :half].copy(), pixels[:, width - half:].copy()
    x, y, w, h = viewport.renderer.label_rect(width, height, frame_label(6.0))
    left[max(0, y - 2): y + h + 2, max(0, x - 2): x + w + 2] = 0
    right[max(0, y - 2): y + h + 2, max(0, x - 2): x + w + 2] = 0
    assert _red(left) > 1000
    assert_same_picture(left, right)


def test_a_mesh_that_cannot_be_read_opens_with_boxes_and_a_note(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    assert window.open_path(write_skinned_gltf(tmp_path / "tube.glb", bad_joint=True), wait=True)
    assert window.errors == [] and window.document.path == (tmp_path / "tube.glb").resolve()
    assert window.viewport.character is None and not window.boxes_action.isEnabled()
    message = window.statusBar().currentMessage()
    assert message.startswith("no character mesh drawn (boxes); the mesh cannot be read: ")
    assert "does not list" in message
    assert _red(grab(window.viewport)) == 0


def test_exports_draw_what_the_viewport_draws(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from app.studio.menus.exports import ExportActions

    window = make_window()
    assert window.open_path(write_skinned_gltf(tmp_path / "tube.glb"), wait=True)
    actions = ExportActions(window)
    assert actions.figures().character is window.viewport.character
    window.boxes_action.trigger()
    assert actions.figures().character is None
