"""The viewport's third figure: original | paper | CAF, toggled with C."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt

from app.render.headless import frame_label
from app.render.methods import CAF_LABEL
from tests.app.studio.viewport.test_viewport import grab

pytestmark = [pytest.mark.gui, pytest.mark.gl]



def thirds(viewport, frame: float) -> list[np.ndarray]:  # type: ignore[no-untyped-def]
    """The three panels at ``frame``, the labels masked out."""
    viewport.playhead.set_frame(frame)
    pixels = grab(viewport)
    height, width = pixels.shape[:2]
    panel = width // 3
    out = [pixels[:, i * panel: (i + 1) * panel].copy() for i in range(3)]
    for text in (frame_label(frame), CAF_LABEL):  # the same place in every panel
        x, y, w, h = viewport.renderer.label_rect(width, height, text)
        for p in out:
            p[max(0, y - 2): y + h + 2, max(0, x - 2): x + w + 2] = 0
    return out


def test_c_shows_the_caf_figure_as_a_third_panel_and_back(viewport, qtbot) -> None:  # type: ignore[no-untyped-def]
    viewport.playhead.set_frame(8.0)
    two = grab(viewport)
    qtbot.keyClick(viewport, Qt.Key.Key_C)
    assert viewport.caf_shown
    original, paper, caf = thirds(viewport, 0.0)
    assert np.array_equal(original, paper), "no paper emphasis acts at frame 0"
    assert original.std() > 10.0 and caf.std() > 10.0
    original, paper, caf = thirds(viewport, 8.0)
    assert np.any(original != paper, axis=2).mean() > 0.001
    assert np.any(original != caf, axis=2).mean() > 0.001, "the filter moves the figure at frame 8"
    assert not np.array_equal(paper, caf)
    qtbot.keyClick(viewport, Qt.Key.Key_C)
    assert not viewport.caf_shown
    viewport.playhead.set_frame(8.0)
    assert np.array_equal(grab(viewport), two)


def test_an_edit_refilters(window, viewport) -> None:  # type: ignore[no-untyped-def]
    viewport.set_caf_shown(True)
    viewport.playhead.set_frame(8.0)
    before = viewport.caf_view.result(window.document.result())
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(a_rate=0.1)), "a_rate")
    grab(viewport)
    after = viewport.caf_view.result(window.document.result())
    assert after is not before and after.result is window.document.result()
