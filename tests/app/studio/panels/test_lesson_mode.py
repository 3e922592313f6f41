"""Lesson mode: View > Lesson mode (F9), the Fig. 3 steps on the selected channel, effect switches
named on the viewport, and the lesson exported."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.app.studio.viewport.test_viewport import grab

pytestmark = [pytest.mark.gui, pytest.mark.gl]


@pytest.fixture
def mode(window, qtbot):  # type: ignore[no-untyped-def]
    qtbot.waitUntil(lambda: window.viewport.paint_count > 0, timeout=5000)
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5)), "rates")
    return window.lesson_mode


def test_lesson_mode_steps_through_fig3_on_the_selected_channel(window, mode, qtbot) -> None:  # type: ignore[no-untyped-def]
    font = window.font().pointSizeF()
    assert mode.action in window.menuBar().actions()[2].menu().actions()  # under View
    before = grab(window.viewport)
    mode.action.trigger()
    assert mode.on and mode.dock.isVisible()
    assert window.font().pointSizeF() > 1.5 * font  # the presenter's type
    window.document.set_selection(["chest"])
    panel = mode.panel
    panel.axis_box.setCurrentText("x")
    assert panel.channel() == ("chest", "x")
    assert panel.lesson is not None
    assert [s.kind for s in panel.lesson.steps] == ["keys", "point", "point", "point", "curve"]
    assert "(a)" in panel.caption.text() and not panel.back.isEnabled()
    first = panel.picture.pixmap().toImage()
    panel.next.click()
    assert panel.step == 1 and "(b) control point 1 of 3: ▲ anticipation" in panel.caption.text()
    # The playhead goes to the step's frame: the figure shows the pose explained.
    assert window.playhead.frame == pytest.approx(panel.lesson.sites[0].time)
    assert panel.picture.pixmap().toImage() != first
    for _ in range(5):
        panel.next.click()
    assert panel.step == 4 and "(c)" in panel.caption.text() and not panel.next.isEnabled()
    # The effects are named in the dock (the viewport's caption is the frame number alone);
    # switching one off changes the lesson and the motion.
    assert window.viewport.label_suffix == "" and "turn on" in panel.effects.text()
    assert "stretch off" in panel.effects.text()
    assert not np.array_equal(grab(window.viewport), before)  # the playhead moved
    panel.switches["turn"].click()
    assert window.document.motion.settings.turn is False
    assert [s.kind for s in panel.lesson.sites] == ["anticipation", "reaction"]
    assert "turn off" in panel.effects.text()
    window.document.undo_stack.undo()
    assert window.document.motion.settings.turn is True
    qtbot.waitUntil(lambda: panel.switches["turn"].isChecked(), timeout=3000)  # redrawn after a pause
    assert len(panel.lesson.sites) == 3
    mode.action.trigger()
    assert not mode.on and not mode.dock.isVisible()
    assert window.font().pointSizeF() == font and window.viewport.label_suffix == ""
    # Out of lesson mode the panel does not follow edits (no drawing on every slider step).
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(turn=False)), "turn off")
    qtbot.wait(300)
    assert panel.switches["turn"].isChecked()


def test_the_lesson_exports_as_a_gif(window, mode, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    mode.set_on(True)
    window.document.set_selection(["chest"])
    mode.panel.axis_box.setCurrentText("x")
    out = mode.panel.export(tmp_path / "lesson.gif")
    assert out is not None
    with Image.open(out) as im:
        assert im.n_frames == len(mode.panel.lesson.steps)


def test_lesson_mode_is_a_presenter_layout_and_puts_the_window_back(window, mode, qtbot) -> None:  # type: ignore[no-untyped-def]
    from PySide6.QtCore import Qt
    from PySide6.QtGui import QFontInfo

    window.resize(1280, 720)
    qtbot.waitUntil(lambda: window.size().toTuple() == (1280, 720), timeout=3000)
    docks = (window.tree_dock, window.panel_dock, window.curves_dock, window.transport)
    before = [d.geometry() for d in docks]
    window.document.set_selection(["chest"])
    qtbot.keyClick(window, Qt.Key.Key_F9)
    assert mode.on
    # The rest hidden; the viewport and the lesson share the window.
    for hidden in (window.tree_dock, window.panel_dock, window.curves_dock, window.transport,
                   window.statusBar()):
        assert not hidden.isVisible()
    qtbot.waitUntil(lambda: mode.dock.width() > 0.5 * window.width(), timeout=3000)
    assert window.viewport.width() > 0.3 * window.width()
    # Type and equations at least 18 px.
    panel = mode.panel
    for label in (panel.caption, panel.equations, panel.effects):
        assert QFontInfo(label.font()).pixelSize() >= 18
    # ... and the viewport's caption (it had shrunk to ~13 px to fit the effects beside it).
    view = window.viewport
    from app.render.headless import frame_label
    from app.render.text import text_image

    caption = frame_label(window.playhead.frame) + view.label_suffix
    _, _, _, caption_height = view.renderer.label_rect(view.width(), view.height(), caption)
    assert caption_height >= text_image(caption, 18, (0, 0, 0)).shape[0]  # drawn at 18 px or more
    panel.next.click()
    assert "Theta_p" in panel.equations.text()
    panel.next.click()
    assert panel.step == 2 and window.playhead.frame == pytest.approx(panel.lesson.steps[2].frame)
    panel.back.click()
    assert window.playhead.frame == pytest.approx(panel.lesson.sites[0].time)
    qtbot.keyClick(window, Qt.Key.Key_F9)
    assert not mode.on
    qtbot.waitUntil(lambda: window.size().toTuple() == (1280, 720), timeout=3000)
    qtbot.waitUntil(lambda: [d.geometry() for d in docks] == before, timeout=3000)
    assert not mode.dock.isVisible() and window.statusBar().isVisible()
