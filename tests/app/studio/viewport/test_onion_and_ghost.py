"""The viewport's ghost (O) in its own translucent violet and the onion skin (Shift+O,
View > Onion skin): read back the window's pixels."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from app.render.figure_renderer import Style
from app.studio.viewport.onion import ONION_FRAMES, onion_frames
from tests.app.studio.viewport.test_viewport import grab

pytestmark = [pytest.mark.gui, pytest.mark.gl]



def _violet(pixels: np.ndarray) -> int:
    """Pixels whose blue and red clearly exceed green (the ghost's hue; no figure colour has it)."""
    p = pixels.astype(np.int32)
    r, g, b = p[..., 0], p[..., 1], p[..., 2]
    return int(np.sum((b - g > 25) & (r - g > 10)))


def test_the_ghost_is_violet_and_translucent(viewport, qtbot) -> None:  # type: ignore[no-untyped-def]
    viewport.playhead.set_frame(4.0)
    plain = grab(viewport)
    assert _violet(plain) < 20
    qtbot.keyClick(viewport, Qt.Key.Key_O)
    overlaid = grab(viewport)
    assert _violet(overlaid) > 200
    style = Style()
    assert style.ghost_alpha < 0.6 and style.ghost_mix >= 0.7


def test_the_onion_skin_draws_frames_around_and_goes_off_again(window, viewport, qtbot) -> None:  # type: ignore[no-untyped-def]
    viewport.playhead.set_frame(8.0)
    plain = grab(viewport)
    action = window.onion_action
    assert action.shortcut().toString() == "Shift+O" and not action.isChecked()
    action.trigger()
    QApplication.processEvents()
    assert viewport.onion == ONION_FRAMES and viewport.renderer is not None
    onion = grab(viewport)
    changed = np.any(onion != plain, axis=-1)
    assert changed.sum() > 200  # the extra figures
    # Warm frames before, cool frames after: both tints appear.
    p = onion.astype(np.int32)
    warm = np.sum(changed & (p[..., 0] - p[..., 2] > 30))
    cool = np.sum(changed & (p[..., 2] - p[..., 0] > 30))
    assert warm > 20 and cool > 20
    action.trigger()
    QApplication.processEvents()
    assert viewport.onion == 0 and not viewport.renderer.onion_shown
    assert np.array_equal(grab(viewport), plain)


def test_onion_frames_stay_inside_the_motion() -> None:
    frames, before = onion_frames(3.0, 3, 0.0, 40.0, step=2.0)
    assert frames.tolist() == [1.0, 5.0, 7.0, 9.0] and before == 1
    frames, before = onion_frames(20.0, 2, 0.0, 21.0, step=1.0)
    assert frames.tolist() == [18.0, 19.0, 21.0] and before == 2
