"""Jumping to keys and the preview range with real key and mouse events (issue 26)."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from engine.edits.navigation import PreviewRange
from tests.app.ui_events import drag, plot_pixel

WAIST = ("waist", "x")
CTRL, ALT = Qt.KeyboardModifier.ControlModifier, Qt.KeyboardModifier.AltModifier


def _press(window, key: Qt.Key, modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    plot = window.curve_editor.plot
    plot.setFocus()
    QTest.keyClick(plot, key, modifiers)


def test_up_and_down_jump_when_no_key_is_selected(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window  # waist.x keyed at 0, 16, 32
    assert window.current_frame() == 0.0
    _press(window, Qt.Key.Key_Up)
    assert window.current_frame() == 16.0
    _press(window, Qt.Key.Key_Up)
    _press(window, Qt.Key.Key_Up)  # no key after 32: stays, said in the status bar
    assert window.current_frame() == 32.0
    assert "no key after" in window.statusBar().currentMessage()
    _press(window, Qt.Key.Key_Down)
    assert window.current_frame() == 16.0
    assert window.document.undo_stack.count() == 0  # jumping is not an edit


def test_with_keys_selected_up_nudges_and_ctrl_up_jumps(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_key_selection({(WAIST, 1)})
    _press(window, Qt.Key.Key_Up)
    assert window.document.motion.rotations[WAIST].values.tolist() == [0.0, -9.0, 0.0]
    assert window.current_frame() == 0.0
    _press(window, Qt.Key.Key_Up, CTRL)
    assert window.current_frame() == 16.0
    assert window.document.undo_stack.count() == 1
    # Ctrl+Down is window-wide: it jumps with the focus in the skeleton tree too.
    window.tree.setFocus()
    QTest.keyClick(window.tree, Qt.Key.Key_Down, CTRL)
    assert window.current_frame() == 0.0


def test_ctrl_p_sets_the_range_to_the_selected_keys_and_alt_p_clears_it(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    _press(window, Qt.Key.Key_P, CTRL)
    assert window.playhead.preview == PreviewRange(16.0, 32.0)
    label = window.transport.range_label
    assert label.text().strip() == "range 16-32" and window.transport.range_action.isVisible()
    assert all(shade.isVisible() for shade in editor.navigation.shades)
    _press(window, Qt.Key.Key_P, ALT)
    assert window.playhead.preview is None
    assert not window.transport.range_action.isVisible()
    assert not any(shade.isVisible() for shade in editor.navigation.shades)
    assert window.document.undo_stack.count() == 0


def test_ctrl_p_without_selection_takes_the_next_box(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    plot = editor.plot
    _press(window, Qt.Key.Key_P, CTRL)
    assert editor.navigation.boxing
    drag(plot.viewport(), plot_pixel(plot, 3.6, -14.0), plot_pixel(plot, 20.2, 3.0))
    assert window.playhead.preview == PreviewRange(3.0, 21.0)
    assert editor.selected_keys == set(), "the box did not select"
    drag(plot.viewport(), plot_pixel(plot, 10.0, -14.0), plot_pixel(plot, 20.0, 3.0))
    assert editor.selected_keys == {(WAIST, 1)}, "the next box selects again"


def test_playback_loops_within_the_range(editor_window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import app.studio.panels.transport as transport

    window = editor_window
    playhead = window.playhead
    playhead.set_preview(PreviewRange(8.0, 12.0))
    clock = [100.0]
    monkeypatch.setattr(transport.time, "perf_counter", lambda: clock[0])
    playhead.play()  # the playhead (frame 0) is outside the range: play starts at its first frame
    assert playhead.frame == 8.0
    seen = []
    for _ in range(12):
        clock[0] += 1.0 / 24.0
        playhead._waiting_since = None
        playhead.tick()
        seen.append(playhead.frame)
    playhead.pause()
    assert min(seen) >= 8.0 and max(seen) <= 12.0 and seen.count(8.0) >= 2, seen


def test_opening_another_document_clears_the_range(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    window.playhead.set_preview(PreviewRange(2.0, 10.0))
    window.open_demo("punch")
    QApplication.processEvents()
    assert window.playhead.preview is None
