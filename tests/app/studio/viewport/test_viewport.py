"""The viewport draws both figures with the shared renderer; read back its framebuffer."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QImage

from app.render.headless import frame_label
from tests.app.halves import assert_same_picture
from tests.app.ui_events import mouse_move, mouse_press, mouse_release

pytestmark = [pytest.mark.gui, pytest.mark.gl]


def grab(viewport) -> np.ndarray:  # type: ignore[no-untyped-def]
    image = viewport.grabFramebuffer().convertToFormat(QImage.Format.Format_RGB888)
    w, h = image.width(), image.height()
    raw = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(h, image.bytesPerLine())
    return raw[:, : w * 3].reshape(h, w, 3).copy()


def halves(viewport, frame: float) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """Left and right panels at ``frame``, with the frame label masked out of both."""
    viewport.playhead.set_frame(frame)
    pixels = grab(viewport)
    height, width = pixels.shape[:2]
    half = width // 2
    left, right = pixels[:, :half].copy(), pixels[:, width - half:].copy()
    x, y, w, h = viewport.renderer.label_rect(width, height, frame_label(frame))
    for panel in (left, right):
        panel[max(0, y - 2): y + h + 2, max(0, x - 2): x + w + 2] = 0
    return left, right



def test_pixels_are_not_blank(viewport) -> None:  # type: ignore[no-untyped-def]
    pixels = grab(viewport)
    assert pixels.shape[0] == viewport.height() and pixels.shape[1] == viewport.width()
    assert pixels.std() > 10.0
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50


def test_halves_match_at_frame_0_and_differ_at_frame_4(viewport) -> None:  # type: ignore[no-untyped-def]
    left, right = halves(viewport, 0.0)
    assert_same_picture(left, right)  # no emphasis acts at frame 0
    left, right = halves(viewport, 4.0)
    changed = np.any(left != right, axis=2).mean()
    assert changed > 0.001, "the anticipation at frame 4 shows on the right"


def test_the_label_shows_the_frame(viewport) -> None:  # type: ignore[no-untyped-def]
    viewport.playhead.set_frame(16.0)
    pixels = grab(viewport)
    x, y, w, h = viewport.renderer.label_rect(pixels.shape[1], pixels.shape[0], "16")
    corner = pixels[y: y + h, x: x + w]
    assert corner.min() < 100, "dark label text in the corner"


def test_edits_repaint_the_emphasised_half(window, viewport) -> None:  # type: ignore[no-untyped-def]
    before_left, before_right = halves(viewport, 16.0)
    window.emphasis_panel.rows["a_rate"].box.setValue(1.0)
    after_left, after_right = halves(viewport, 16.0)
    assert np.array_equal(before_left, after_left)
    assert not np.array_equal(before_right, after_right)


def test_orbit_zoom_reset_and_overlay(window, viewport) -> None:  # type: ignore[no-untyped-def]
    default = viewport.camera()
    centre = QPointF(viewport.width() / 2, viewport.height() / 2)
    mouse_press(viewport, centre)
    mouse_move(viewport, QPointF(centre.x() + 50, centre.y() + 20))
    mouse_release(viewport, QPointF(centre.x() + 50, centre.y() + 20))
    orbited = viewport.camera()
    assert orbited.yaw == pytest.approx((default.yaw - 50 * 0.4) % 360.0)
    assert orbited.pitch == pytest.approx(default.pitch + 20 * 0.4)
    assert window.camera() is orbited
    shifted = QPointF(centre.x() + 30, centre.y())
    mouse_press(viewport, centre, Qt.MouseButton.MiddleButton)
    mouse_move(viewport, shifted, Qt.MouseButton.MiddleButton)
    mouse_release(viewport, shifted, Qt.MouseButton.MiddleButton)
    assert viewport.camera().target != orbited.target
    viewport.setFocus()
    from PySide6.QtTest import QTest

    QTest.keyClick(viewport, Qt.Key.Key_R)
    assert viewport.camera() == default
    side_by_side = grab(viewport)
    window.overlay_action.setChecked(True)
    overlay = grab(viewport)
    assert viewport.overlay and not np.array_equal(side_by_side, overlay)


def test_frames_started_on_a_change_finish_as_a_full_redraw_would(viewport) -> None:  # type: ignore[no-untyped-def]
    viewport.playhead.set_frame(4.0)  # starts the frame at once; grabbing finishes it
    assert viewport._started is not None
    finished = grab(viewport)
    viewport.forget_started_frame()
    full = grab(viewport)
    assert np.array_equal(finished, full)
    # A frame started for a state that has changed since is not finished: drawn again.
    viewport.playhead.set_frame(0.0)
    assert viewport._started is not None
    viewport.playhead.blockSignals(True)
    try:
        viewport.playhead.set_frame(4.0)
    finally:
        viewport.playhead.blockSignals(False)
    assert np.array_equal(grab(viewport), full)


def test_o_overlays_the_original_as_a_ghost_and_back(viewport, qtbot) -> None:  # type: ignore[no-untyped-def]
    viewport.playhead.set_frame(4.0)
    side_by_side = grab(viewport)
    qtbot.keyClick(viewport, Qt.Key.Key_O)
    assert viewport.overlay
    overlaid = grab(viewport)
    assert overlaid.shape == side_by_side.shape and overlaid.std() > 10.0
    assert not np.array_equal(overlaid, side_by_side)
    qtbot.keyClick(viewport, Qt.Key.Key_O)
    assert not viewport.overlay
    assert np.array_equal(grab(viewport), side_by_side)
