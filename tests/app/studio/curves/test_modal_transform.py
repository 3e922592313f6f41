"""Modal transforms in the curve editor with real input events (issue 26): G / S / R without a
mouse button, X / Y, typed numbers, Enter / click confirm as one undo step, Esc / right-click
cancel exactly, Ctrl snapping, the pivot, Shift+S snapping, Ctrl+G, Shift+Tab, and editing in
the normalized view."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest

from tests.app.ui_events import (
    drag,
    key_pixel,
    mouse_double_click,
    mouse_move,
    mouse_press,
    mouse_release,
    plot_pixel,
)

WAIST = ("waist", "x")
NONE = Qt.MouseButton.NoButton
CTRL, SHIFT = Qt.KeyboardModifier.ControlModifier, Qt.KeyboardModifier.ShiftModifier


def _keys(window, *keys: Qt.Key | str, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    plot = window.curve_editor.plot
    plot.setFocus()
    for key in keys:
        if isinstance(key, str):
            for char in key:
                QTest.keyClick(plot, char)
        else:
            QTest.keyClick(plot, key, modifiers)


def _channel(window):  # type: ignore[no-untyped-def]
    return window.document.motion.rotations[WAIST]


def _hover(window, x: float, y: float) -> QPointF:  # type: ignore[no-untyped-def]
    """Move the mouse (no button) over the data point (x, y); returns the pixel."""
    pixel = plot_pixel(window.curve_editor.plot, x, y)
    mouse_move(window.curve_editor.plot.viewport(), pixel, buttons=NONE)
    return pixel


@pytest.fixture
def ready(editor_window):  # type: ignore[no-untyped-def]
    window = editor_window
    window.curve_editor.set_key_selection({(WAIST, 1)})
    return window


def test_g_x_typed_frames_enter_is_one_undo_step(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    before = window.document.motion
    _hover(window, 16.0, -8.0)
    _keys(window, Qt.Key.Key_G, Qt.Key.Key_X, "10")
    assert editor.transform.active and _channel(window).times.tolist() == [0.0, 26.0, 32.0]
    assert "frame 10" in window.statusBar().currentMessage()
    # The mouse does not move the keys while a number is typed.
    mouse_move(editor.plot.viewport(), plot_pixel(editor.plot, 8.0, 5.0), buttons=NONE)
    assert _channel(window).times[1] == 26.0
    _keys(window, Qt.Key.Key_Return)
    assert not editor.transform.active
    assert _channel(window).times.tolist() == [0.0, 26.0, 32.0] and _channel(window).values[1] == -10.0
    stack = window.document.undo_stack
    assert stack.count() == 1 and stack.undoText().startswith("Move 1 key")
    stack.undo()
    assert window.document.motion is before


def test_g_follows_the_mouse_and_a_click_confirms(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G)
    for x, y in ((17.0, -9.0), (19.0, -6.0), (20.0, -4.0)):
        mouse_move(viewport, plot_pixel(editor.plot, x, y), buttons=NONE)
    channel = _channel(window)
    assert channel.times[1] == pytest.approx(20.0, abs=0.3)
    assert channel.values[1] == pytest.approx(-4.0, abs=0.3)
    assert window.document.undo_stack.count() == 0  # a preview until confirmed
    end = plot_pixel(editor.plot, 20.0, -4.0)
    mouse_press(viewport, end)
    mouse_release(viewport, end)
    assert not editor.transform.active and window.document.undo_stack.count() == 1
    assert editor.selected_keys == {(WAIST, 1)}  # the click confirmed; it selected nothing


def test_escape_and_a_right_click_cancel_exactly(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    before = window.document.motion
    for cancel in ("escape", "right"):
        _hover(window, 16.0, -10.0)
        _keys(window, Qt.Key.Key_S)
        mouse_move(viewport, plot_pixel(editor.plot, 30.0, 10.0), buttons=NONE)
        assert window.document.motion is not before
        if cancel == "escape":
            _keys(window, Qt.Key.Key_Escape)
        else:
            pixel = plot_pixel(editor.plot, 30.0, 10.0)
            mouse_press(viewport, pixel, Qt.MouseButton.RightButton)
            mouse_release(viewport, pixel, Qt.MouseButton.RightButton)
        assert not editor.transform.active
        assert window.document.motion is before and window.document.undo_stack.count() == 0


def test_s_y_typed_factor_about_the_pivot(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})  # values -10 and 0: centre -5
    _hover(window, 20.0, 0.0)
    _keys(window, Qt.Key.Key_S, Qt.Key.Key_Y, "1.5", Qt.Key.Key_Enter)
    assert _channel(window).values.tolist() == [0.0, -12.5, 2.5]
    assert _channel(window).times.tolist() == [0.0, 16.0, 32.0]
    window.document.undo_stack.undo()
    # The 2D cursor: the playhead's frame and the cursor value (0).
    editor.transform.set_pivot("cursor")
    assert editor.transform.pivot_box.currentText() == "2D cursor"
    window.playhead.set_frame(0.0)
    _keys(window, Qt.Key.Key_S, "0.5", Qt.Key.Key_Return)
    assert _channel(window).times.tolist() == [0.0, 8.0, 16.0]
    assert _channel(window).values.tolist() == [0.0, -5.0, 0.0]
    assert window.document.undo_stack.count() == 1


def test_typed_minus_decimal_and_backspace(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G, Qt.Key.Key_Y, "2", Qt.Key.Key_Minus, ".", "57", Qt.Key.Key_Backspace)
    assert window.curve_editor.transform.typed == "-2.5"
    _keys(window, Qt.Key.Key_Return)
    assert _channel(window).values[1] == -12.5 and _channel(window).times[1] == 16.0


def test_r_typed_degrees_rotates_about_the_cursor(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    editor.transform.set_pivot("cursor")
    window.playhead.set_frame(16.0)
    editor.transform.set_cursor_value(-20.0)
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_R, "180", Qt.Key.Key_Return)  # (16, -10) about (16, -20): (16, -30)
    assert _channel(window).times[1] == pytest.approx(16.0)
    assert _channel(window).values[1] == pytest.approx(-30.0)
    assert window.document.undo_stack.count() == 1


def test_ctrl_snaps_a_mouse_grab_to_whole_frames_and_value_steps(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G)
    mouse_move(viewport, plot_pixel(editor.plot, 19.3, -7.6), buttons=NONE, modifiers=CTRL)
    channel = _channel(window)
    assert float(channel.times[1]).is_integer() and float(channel.values[1]).is_integer()
    assert "snapping" in window.statusBar().currentMessage()
    _keys(window, Qt.Key.Key_Escape)
    # Shift+Tab turns snapping on (the Snap button), Ctrl then frees the move.
    _keys(window, Qt.Key.Key_Backtab, modifiers=SHIFT)
    assert editor.transform.snapping and editor.transform.snap_button.isChecked()
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G)
    mouse_move(viewport, plot_pixel(editor.plot, 19.3, -7.6), buttons=NONE)
    assert float(_channel(window).values[1]).is_integer()
    mouse_move(viewport, plot_pixel(editor.plot, 19.3, -7.6), buttons=NONE, modifiers=CTRL)
    assert not float(_channel(window).values[1]).is_integer()
    _keys(window, Qt.Key.Key_Escape)


def test_a_key_drag_snaps_its_value_with_snapping_on(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    editor.transform.set_snapping(True)
    start = key_pixel(window, 1)
    drag(editor.plot.viewport(), start, QPointF(start.x() + 3.0, start.y() - 37.0))
    value = float(_channel(window).values[1])
    assert value != -10.0 and value.is_integer() and window.document.undo_stack.count() == 1


def test_shift_s_snaps_keys_and_ctrl_g_jumps_the_playhead(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    window.playhead.set_frame(10.0)
    _keys(window, Qt.Key.Key_S, modifiers=SHIFT)
    menu = editor.transform.last_menu
    assert menu is not None and not editor.transform.active
    menu.close()
    next(a for a in menu.actions() if "Current" in a.text().replace("&", "")).trigger()
    assert _channel(window).times.tolist() == [0.0, 10.0, 32.0]
    assert window.document.undo_stack.count() == 1
    editor.transform.set_cursor_value(3.0)
    next(a for a in menu.actions() if a.text().replace("&", "") == "Selection to Cursor Value").trigger()
    assert _channel(window).values[1] == 3.0 and window.document.undo_stack.count() == 2
    # Ctrl+G (the ghost elsewhere) jumps the playhead to the selected keys in the curves.
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    ghost = window.overlay_action.isChecked()
    _keys(window, Qt.Key.Key_G, modifiers=CTRL)
    assert window.current_frame() == 21.0 and editor.transform.cursor_value == 1.5
    assert window.overlay_action.isChecked() == ghost


def test_the_pivot_menu_and_individual_centres_keep_keys(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    _keys(window, Qt.Key.Key_Period)
    menu = editor.transform.last_menu
    assert menu is not None
    menu.close()
    next(a for a in menu.actions() if a.text() == "Individual centres").trigger()
    assert editor.transform.pivot == "individual"
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_S, "2", Qt.Key.Key_Return)
    assert _channel(window).times.tolist() == [0.0, 16.0, 32.0] and _channel(window).values[1] == -10.0


def test_modal_transforms_and_drags_in_the_normalized_view(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    _keys(window, Qt.Key.Key_N)
    view = editor.normalize
    assert view.on and view.keys.isVisible()
    centre, half = view.scales[WAIST]
    # G Y 0.1: a tenth of the drawn range, mapped back through the channel's half range.
    _hover(window, 16.0, -0.5)
    _keys(window, Qt.Key.Key_G, Qt.Key.Key_Y, "0.1", Qt.Key.Key_Return)
    assert _channel(window).values[1] == pytest.approx(-10.0 + 0.1 * half)
    assert window.document.undo_stack.count() == 1
    # A mouse drag of a normalized key handle.
    y = (float(_channel(window).values[1]) - view.scales[WAIST][0]) / view.scales[WAIST][1]
    start = plot_pixel(editor.plot, 16.0, y)
    drag(editor.plot.viewport(), start, QPointF(start.x(), start.y() - 30.0))
    assert window.document.undo_stack.count() == 2 and _channel(window).values[1] > -10.0 + 0.1 * half
    # Box selection and a double-click insert work on the drawn curves.
    drag(editor.plot.viewport(), plot_pixel(editor.plot, 28.0, 1.05), plot_pixel(editor.plot, 33.0, -1.05))
    assert editor.selected_keys == {(WAIST, 2)}
    assert np.isfinite(centre)
    motion = window.document.motion
    centre, half = view.scales[WAIST]
    shown = (float(motion.rotations[WAIST].evaluate([8.0], motion.interpolant)[0]) - centre) / half
    mouse_double_click(editor.plot.viewport(), plot_pixel(editor.plot, 8.0, shown))
    assert _channel(window).times.tolist() == [0.0, 8.0, 16.0, 32.0]
    assert window.document.undo_stack.count() == 3


def test_r_follows_the_mouse_about_the_pivot(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    editor.transform.set_pivot("cursor")
    window.playhead.set_frame(16.0)
    editor.transform.set_cursor_value(0.0)  # the pivot (16, 0), ten degrees above the key
    pivot = plot_pixel(editor.plot, 16.0, 0.0)
    mouse_move(viewport, QPointF(pivot.x() + 60.0, pivot.y()), buttons=NONE)
    _keys(window, Qt.Key.Key_R)
    mouse_move(viewport, QPointF(pivot.x(), pivot.y() - 60.0), buttons=NONE)  # a quarter turn up
    assert editor.transform.last is not None
    assert editor.transform.last.amount[0] == pytest.approx(90.0, abs=1.5)
    assert "Rotate: " in window.statusBar().currentMessage()
    _keys(window, Qt.Key.Key_Return)
    # Below the pivot, turned a quarter counter-clockwise: to its right, at its height.
    channel = _channel(window)
    assert 16.5 < channel.times[1] < 32.0 and abs(channel.values[1]) < 1.0
    assert window.document.undo_stack.count() == 1


def test_shift_slows_the_mouse_to_a_tenth(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    start = _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G, Qt.Key.Key_Y)
    mouse_move(viewport, QPointF(start.x(), start.y() - 100.0), buttons=NONE)
    fast = float(_channel(window).values[1]) + 10.0
    _keys(window, Qt.Key.Key_Escape)
    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G, Qt.Key.Key_Y)
    mouse_move(viewport, QPointF(start.x(), start.y()), buttons=NONE, modifiers=SHIFT)
    mouse_move(viewport, QPointF(start.x(), start.y() - 100.0), buttons=NONE, modifiers=SHIFT)
    slow = float(_channel(window).values[1]) + 10.0
    _keys(window, Qt.Key.Key_Escape)
    assert fast > 0.0 and slow == pytest.approx(fast / 10.0, rel=0.05)
    assert window.document.undo_stack.count() == 0


def test_edit_menu_transform_keys_reaches_every_command(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    menu = window.transform_menu
    texts = [a.text().replace("&", "") for a in menu.actions()]
    assert any(t.startswith("Grab") for t in texts) and any(t.startswith("Scale by factors") for t in texts)
    snap = next(a.menu() for a in menu.actions() if a.menu() is not None and "Snap" in a.text())

    def run(text: str) -> None:
        next(a for a in snap.actions() if a.text().replace("&", "") == text).trigger()

    _hover(window, 16.0, -10.0)
    _keys(window, Qt.Key.Key_G, "0.5", Qt.Key.Key_Return)  # frame 16.5
    run("Selection to Nearest Second")  # 24 fps: frame 24
    assert _channel(window).times.tolist() == [0.0, 24.0, 32.0]
    _keys(window, Qt.Key.Key_G, "0.4", Qt.Key.Key_Return)
    run("Selection to Nearest Frame")
    assert _channel(window).times.tolist() == [0.0, 24.0, 32.0]
    run("Flatten Handles")
    handles = _channel(window).handles
    assert handles is not None and handles[1, 1] == 0.0 and handles[1, 3] == 0.0
    run("Cursor Value to Selection")
    assert editor.transform.cursor_value == -10.0
    count = window.document.undo_stack.count()
    assert count == 5  # two moves, two snaps, the flatten; the cursor is not an edit
    next(a for a in menu.actions() if a.text().replace("&", "").startswith("Rotate")).trigger()
    assert editor.transform.active and editor.transform.mode == "rotate"
    _keys(window, Qt.Key.Key_Escape)
    assert window.document.undo_stack.count() == count


def test_a_normalized_key_tip_names_its_degrees(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    _keys(window, Qt.Key.Key_N)
    view = editor.normalize
    centre, half = view.scales[WAIST]
    tip = view.keys.opts["tip"](16.0, (-10.0 - centre) / half, (WAIST, 1))
    assert "waist.x key 1" in tip and "(-10°)" in tip and "normalized" in tip


def test_a_normalized_drag_snaps_to_normalized_steps(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    _keys(window, Qt.Key.Key_N)
    view = editor.normalize
    editor.transform.set_snapping(True)
    centre, half = view.scales[WAIST]
    start = plot_pixel(editor.plot, 16.0, (-10.0 - centre) / half)
    drag(editor.plot.viewport(), start, QPointF(start.x(), start.y() - 33.0))
    shown = (float(_channel(window).values[1]) - centre) / half
    assert shown > (-10.0 - centre) / half and round(shown / 0.05) * 0.05 == pytest.approx(shown)


def test_each_g_step_repaints_the_status_bar_not_the_window_behind_it(ready) -> None:  # type: ignore[no-untyped-def]
    """G shows its offsets in the status bar on every mouse move: the bar repaints, the window
    behind it does not (the bar paints its own background)."""
    from PySide6.QtCore import QEvent, QObject
    from PySide6.QtWidgets import QApplication

    window = ready
    editor = window.curve_editor
    editor.set_key_selection({(WAIST, 0), (WAIST, 1), (WAIST, 2)})  # no active key: its row stays
    _hover(window, 16.0, -8.0)
    _keys(window, Qt.Key.Key_G)
    assert editor.transform.active
    painted: list[QObject] = []

    class Paints(QObject):
        def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
            if event.type() == QEvent.Type.Paint:
                painted.append(watched)
                if watched is window:
                    behind.append(event.rect())
            return False

    behind: list[object] = []  # the window's repainted rects
    paints = Paints()
    QApplication.instance().installEventFilter(paints)
    messages = []
    try:
        for step in range(1, 6):
            _hover(window, 16.0 + step, -8.0 + 0.5 * step)
            QApplication.processEvents()
            messages.append(window.statusBar().currentMessage())
    finally:
        QApplication.instance().removeEventFilter(paints)
    _keys(window, Qt.Key.Key_Escape)
    assert len(set(messages)) == 5 and painted.count(window.statusBar()) >= 5
    bar = window.statusBar().geometry()
    assert not [rect for rect in behind if rect.intersects(bar)], "the window repainted behind the bar"
