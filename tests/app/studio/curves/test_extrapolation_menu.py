"""Pre and post infinity in the studio with real input events: Shift+E opens the Extrapolation
Mode menu, a click on Make Cyclic is one undo step (Ctrl+Z restores exactly), the curves are
drawn on beyond the keys under a shade, Play on past the keys lengthens the playback range."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from engine.method.emphasis import sample
from engine.model.skeleton import AXES

WAIST = ("waist", "x")  # keys 0/0, 16/-10, 32/0


def _click(menu: QMenu, text: str) -> None:
    action = next(a for a in menu.actions() if a.text() == text)
    QTest.mouseClick(menu, Qt.MouseButton.LeftButton, pos=menu.actionGeometry(action).center())
    QApplication.processEvents()


def test_shift_e_make_cyclic_is_one_undo_step(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    document, editor = window.document, window.curve_editor
    editor.set_key_selection({(WAIST, 1)})
    before = document.motion
    steps = document.undo_stack.count()
    assert not any(s.isVisible() for s in editor.extrapolation.shades)
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_E, Qt.KeyboardModifier.ShiftModifier)
    QApplication.processEvents()
    popup = QApplication.activePopupWidget()
    assert isinstance(popup, QMenu) and popup is editor.extrapolation.last_menu
    assert [a.text() for a in popup.actions()][:5] == [
        "Constant Extrapolation", "Linear Extrapolation", "Make Cyclic", "Make Cyclic with Offset",
        "Clear Cyclic"]
    _click(popup, "Make Cyclic")
    assert document.motion.rotations[WAIST].extrapolation == (2, 2)
    assert document.undo_stack.count() == steps + 1
    # Drawn on beyond the keys, under the shade: the view is wider than the keys (padding).
    assert all(s.isVisible() for s in editor.extrapolation.shades)
    editor.view_box.setXRange(-40.0, 72.0, padding=0)
    QApplication.processEvents()
    grid = editor._grid  # noqa: SLF001 (the sample times drawn)
    assert grid[0] < -30.0 and grid[-1] > 60.0
    drawn = editor.original_curves.values_of(WAIST)
    channel = document.motion.rotations[WAIST]
    np.testing.assert_allclose(drawn, channel.evaluate(grid), atol=1e-12)
    np.testing.assert_allclose(channel.evaluate([40.0]), channel.evaluate([8.0]), atol=1e-12)
    # The viewport's figure (the engine's sample) cycles too.
    result = document.result()
    i, a = document.motion.skeleton.names.index("waist"), AXES.index("x")
    s = sample(result, [8.0, 40.0])
    assert s.emphasised[0, i, a] == s.emphasised[1, i, a] != 0.0
    window.activateWindow()
    QTest.keyClick(editor.plot, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    QApplication.processEvents()
    assert document.motion is before
    assert not any(s.isVisible() for s in editor.extrapolation.shades)


def test_play_on_past_the_keys_and_the_channel_menu(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    assert window.extrapolation_menu.actions()[0].text() == "Constant Extrapolation"
    editor.set_key_selection(set())
    linear = next(a for a in window.extrapolation_menu.actions() if a.data() == "make_cyclic_offset")
    linear.trigger()  # no key selected: every shown channel
    assert window.document.motion.rotations[WAIST].extrapolation == (3, 3)
    editor.extrapolation.play_on.trigger()
    first, last = window.document.motion.frame_range()
    assert (window.playhead.first, window.playhead.last) == (first, first + 3 * (last - first))
    assert window.transport.frame_box.maximum() == window.playhead.last
    window.playhead.set_frame(last + 10)
    assert window.playhead.frame == last + 10
    editor.extrapolation.play_on.trigger()
    assert window.playhead.last == last
