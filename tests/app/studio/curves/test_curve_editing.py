"""Curve editor gestures of issue 12 with synthetic events: a key under the playhead is
dragged, box selection on empty space, middle-drag pan, one-axis wheel zoom, ruler
scrubbing, the selection and key-editing shortcuts, locked channels, and undo of each edit."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt, QTimer
from PySide6.QtGui import QWheelEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from app.studio.curves.key_inspector import ScaleDialog
from tests.app.ui_events import drag, key_pixel, mouse_move, mouse_press, mouse_release, plot_pixel

WAIST = ("waist", "x")
CTRL, SHIFT, ALT = (Qt.KeyboardModifier.ControlModifier, Qt.KeyboardModifier.ShiftModifier,
                    Qt.KeyboardModifier.AltModifier)



def _times(window) -> list[float]:  # type: ignore[no-untyped-def]
    return window.document.motion.rotations[WAIST].times.tolist()



def _press(window, key: Qt.Key, modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    plot = window.curve_editor.plot
    plot.setFocus()
    QTest.keyClick(plot, key, modifiers)


def _wheel(widget, pos: QPointF, delta: int, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    event = QWheelEvent(pos, QPointF(widget.mapToGlobal(pos.toPoint())), QPoint(0, 0), QPoint(0, delta),
                        Qt.MouseButton.NoButton, modifiers, Qt.ScrollPhase.NoScrollPhase, False)
    QApplication.sendEvent(widget, event)


@pytest.mark.parametrize("frame,index", [(0.0, 0), (16.0, 1)])
def test_a_key_under_the_playhead_is_dragged_not_the_playhead(editor_window, frame, index) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    window.playhead.set_frame(frame)  # files open at frame 0: the first key is under the line
    plot = window.curve_editor.plot
    start = key_pixel(window, index)
    drag(plot.viewport(), start, QPointF(start.x() + 40.0, start.y() + 30.0))
    channel = window.document.motion.rotations[WAIST]
    assert channel.times[index] > frame and channel.values[index] < [0.0, -10.0][index]
    assert window.current_frame() == frame, "the playhead stayed"
    assert window.document.undo_stack.count() == 1
    window.document.undo_stack.undo()
    assert _times(window) == [0.0, 16.0, 32.0]


def test_left_drag_on_empty_space_box_selects_and_ctrl_drag_deselects(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    viewport, plot = editor.plot.viewport(), editor.plot
    window.playhead.set_frame(6.0)  # the yellow line is not where the boxes start
    view_before = editor.view_box.viewRange()
    drag(viewport, plot_pixel(plot, 10.0, -14.0), plot_pixel(plot, 33.0, 2.0))
    assert editor.selected_keys == {(WAIST, 1), (WAIST, 2)}
    assert editor.view_box.viewRange() == view_before, "no pan"
    drag(viewport, plot_pixel(plot, 12.0, -14.0), plot_pixel(plot, 20.0, -6.0), modifiers=CTRL)
    assert editor.selected_keys == {(WAIST, 2)}
    drag(viewport, plot_pixel(plot, -0.6, -3.0), plot_pixel(plot, 2.0, 3.0), modifiers=SHIFT)
    assert editor.selected_keys == {(WAIST, 0), (WAIST, 2)}
    assert window.document.undo_stack.count() == 0  # selection is not an edit


def test_middle_drag_pans_and_the_wheel_zooms_one_axis_with_ctrl_or_shift(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    viewport, plot = editor.plot.viewport(), editor.plot
    (x0, x1), (y0, y1) = editor.view_box.viewRange()
    start = plot_pixel(plot, 16.0, -5.0)
    middle = Qt.MouseButton.MiddleButton
    mouse_press(viewport, start, middle)
    for i in range(1, 6):
        mouse_move(viewport, QPointF(start.x() - 10.0 * i, start.y()), buttons=middle)
    mouse_release(viewport, QPointF(start.x() - 50.0, start.y()), middle)
    (a0, a1), (b0, b1) = editor.view_box.viewRange()
    assert a0 > x0 and a1 - a0 == pytest.approx(x1 - x0) and b0 == pytest.approx(y0)
    assert editor.selected_keys == set()
    centre = plot_pixel(plot, 16.0, -5.0)
    _wheel(viewport, centre, 120, CTRL)  # time only
    (c0, c1), (d0, d1) = editor.view_box.viewRange()
    assert c1 - c0 < a1 - a0 and d1 - d0 == pytest.approx(b1 - b0)
    _wheel(viewport, centre, 120, SHIFT)  # angle only
    (e0, e1), (f0, f1) = editor.view_box.viewRange()
    assert e1 - e0 == pytest.approx(c1 - c0) and f1 - f0 < d1 - d0
    _wheel(viewport, centre, -120)  # both
    (g0, g1), (h0, h1) = editor.view_box.viewRange()
    assert g1 - g0 > e1 - e0 and h1 - h0 > f1 - f0


def test_clicking_and_dragging_the_time_ruler_scrubs(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    plot = editor.plot
    # Under the view box (the axis' own rect spans the grid too).
    below = (editor.view_box.sceneBoundingRect().bottom()
             + editor.time_ruler.sceneBoundingRect().bottom()) / 2

    def ruler_pixel(frame: float) -> QPointF:
        x = editor.view_box.mapViewToScene(QPointF(frame, 0.0)).x()
        return QPointF(plot.mapFromScene(QPointF(x, below)))

    mouse_press(plot.viewport(), ruler_pixel(10.0))
    mouse_release(plot.viewport(), ruler_pixel(10.0))
    assert window.current_frame() == 10.0
    drag(plot.viewport(), ruler_pixel(10.0), ruler_pixel(24.2))
    assert window.current_frame() == 24.0
    assert editor.playhead_line.value() == 24.0
    assert window.document.undo_stack.count() == 0


def test_selection_shortcuts_and_frame_selected(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor  # the small demo: every channel shown
    motion = window.document.motion
    total = sum(len(motion.rotations[k]) for k in editor.items)
    _press(window, Qt.Key.Key_A)
    assert len(editor.selected_keys) == total
    _press(window, Qt.Key.Key_A, ALT)
    assert editor.selected_keys == set()
    editor.set_key_selection({(WAIST, 1)})
    _press(window, Qt.Key.Key_I, CTRL)
    assert len(editor.selected_keys) == total - 1 and (WAIST, 1) not in editor.selected_keys
    editor.set_key_selection({(WAIST, 1)})
    _press(window, Qt.Key.Key_K)  # every key at frame 16
    expected = {(k, int(i)) for k in editor.items for i in np.flatnonzero(motion.rotations[k].times == 16.0)}
    assert editor.selected_keys == expected and len(expected) > 1
    editor.set_key_selection({(WAIST, 0), (WAIST, 1)})
    _press(window, Qt.Key.Key_F)
    (x0, x1), (y0, y1) = editor.view_box.viewRange()
    assert x0 < 0.0 < 16.0 < x1 < 32.0 and y0 < -10.0 and 0.0 < y1
    _press(window, Qt.Key.Key_Home)
    (x0, x1), _ = editor.view_box.viewRange()
    assert x1 > 32.0
    assert window.document.undo_stack.count() == 0


def test_insert_at_the_playhead_copy_paste_nudge_each_one_undo_step(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    stack = window.document.undo_stack
    window.playhead.set_frame(8.0)
    _press(window, Qt.Key.Key_I)
    assert _times(window) == [0.0, 8.0, 16.0, 32.0] and stack.count() == 1
    assert editor.selected_keys == {(WAIST, 1)}
    stack.undo()
    assert _times(window) == [0.0, 16.0, 32.0]
    # Copy keys 1 and 2, paste at frame 40: spacing kept.
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    _press(window, Qt.Key.Key_C, CTRL)
    window.playhead.set_frame(24.0)
    _press(window, Qt.Key.Key_V, CTRL)
    assert _times(window) == [0.0, 16.0, 24.0, 32.0, 40.0] and stack.index() == 1
    values = window.document.motion.rotations[WAIST].values.tolist()
    assert values == [0.0, -10.0, -10.0, 0.0, 0.0]
    stack.undo()
    assert _times(window) == [0.0, 16.0, 32.0]
    # The arrows nudge the selected keys (not the playhead) while the editor has focus.
    editor.set_key_selection({(WAIST, 1)})
    frame = window.current_frame()
    _press(window, Qt.Key.Key_Right)
    _press(window, Qt.Key.Key_Up, SHIFT)
    assert window.current_frame() == frame
    channel = window.document.motion.rotations[WAIST]
    assert channel.times[1] == 17.0 and channel.values[1] == 0.0
    assert stack.count() == 2
    stack.undo()
    stack.undo()
    assert window.document.motion.rotations[WAIST].values[1] == -10.0
    # With no key selected the arrows step the playhead as before.
    editor.set_key_selection(set())
    _press(window, Qt.Key.Key_Right)
    assert window.current_frame() == frame + 1.0


def test_delete_keeps_one_key_and_scale_about_the_playhead(editor_window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    stack = window.document.undo_stack
    window.playhead.set_frame(0.0)
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    # Edit > Transform keys > Scale by factors opens the dialog (S is the modal scale);
    # accept it with time x 0.5 and value x 2.
    monkeypatch.setattr(ScaleDialog, "exec", lambda self: 1)
    monkeypatch.setattr(ScaleDialog, "factors", lambda self: (0.5, 2.0))
    next(a for a in window.transform_menu.actions() if a.text().startswith("Scale by")).trigger()
    channel = window.document.motion.rotations[WAIST]
    assert channel.times.tolist() == [0.0, 8.0, 16.0]
    assert channel.values.tolist() == [0.0, -15.0, 5.0]  # about their centre, -5
    assert stack.count() == 1
    # A refused scale says why and changes nothing.
    messages: list[str] = []
    editor.message.connect(messages.append)
    editor.set_key_selection({(WAIST, 1)})
    assert not editor.scale_selected(3.0, 1.0)
    assert messages and "past its neighbour" in messages[-1] and stack.count() == 1
    stack.undo()
    _press(window, Qt.Key.Key_A)
    _press(window, Qt.Key.Key_Delete)
    assert _times(window) == [0.0] and "kept one key" in messages[-1]
    stack.undo()
    assert _times(window) == [0.0, 16.0, 32.0]


def test_typed_frame_and_value_of_the_active_key(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    mouse_press(viewport, key_pixel(window, 1))
    mouse_release(viewport, key_pixel(window, 1))
    inspector = editor.inspector
    assert editor.active_key == (WAIST, 1)
    assert inspector.frame_box.value() == 16.0 and inspector.value_box.value() == -10.0
    inspector.frame_box.setValue(20.0)
    inspector.value_box.setValue(-4.5)
    channel = window.document.motion.rotations[WAIST]
    assert channel.times.tolist() == [0.0, 20.0, 32.0] and channel.values[1] == -4.5
    assert window.document.undo_stack.count() == 2
    inspector.frame_box.setValue(40.0)  # past the next key: refused, the box shows 20 again
    assert _times(window) == [0.0, 20.0, 32.0] and inspector.frame_box.value() == 20.0
    window.document.undo_stack.undo()
    window.document.undo_stack.undo()
    assert _times(window) == [0.0, 16.0, 32.0]
    assert inspector.frame_box.value() == 16.0


def test_escape_cancels_a_drag(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window

    def escape() -> None:
        _press(window, Qt.Key.Key_Escape)

    start = key_pixel(window, 1)
    drag(window.curve_editor.plot.viewport(), start, QPointF(start.x() + 40, start.y()), during=escape)
    assert _times(window) == [0.0, 16.0, 32.0]
    assert window.document.undo_stack.count() == 0


def test_locked_channel_keys_cannot_be_selected_or_moved(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_channel_flags(editor.channel_flags.with_flag("locked", WAIST, True))
    _press(window, Qt.Key.Key_A)
    assert editor.selected_keys == set()
    start = key_pixel(window, 1)
    drag(editor.plot.viewport(), start, QPointF(start.x() + 40, start.y() + 20))
    assert _times(window) == [0.0, 16.0, 32.0] and window.document.undo_stack.count() == 0
    assert WAIST in editor.items  # still shown
    editor.set_channel_flags(editor.channel_flags.with_flag("hidden", WAIST, True))
    assert WAIST not in editor.items


def test_scale_dialog_returns_its_factors(qtbot) -> None:  # type: ignore[no-untyped-def]
    dialog = ScaleDialog()
    qtbot.addWidget(dialog)
    dialog.time_box.setValue(2.0)
    dialog.value_box.setValue(-1.0)
    QTimer.singleShot(0, dialog.accept)
    assert dialog.exec() and dialog.factors() == (2.0, -1.0)


def test_the_channel_list_shows_hides_solos_locks_and_selects(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    channels = editor.channel_list
    window.document.set_selection(["upper_arm_r", "waist"])
    assert not channels.isVisibleTo(window)
    width = editor.plot.width()
    editor.inspector.channels_button.click()
    assert channels.isVisibleTo(window) and editor.plot.width() == width  # the time axes stay aligned
    arm_x, arm_z = ("upper_arm_r", "x"), ("upper_arm_r", "z")
    assert set(channels.rows) == {WAIST, arm_x, arm_z}
    assert set(channels.objects) == {"waist", "upper_arm_r"}
    # Each row in its curve's colour (a shade of its axis's family).
    assert channels.rows[arm_z].foreground(0).color().getRgb()[:3] == editor.channel_colours[arm_z]
    show, solo, lock = 1, 2, 3
    channels.rows[arm_x].setCheckState(show, Qt.CheckState.Unchecked)  # what a click on the box does
    assert arm_x not in editor.items and WAIST in editor.items
    assert channels.objects["upper_arm_r"].checkState(show) == Qt.CheckState.PartiallyChecked
    channels.rows[arm_x].setCheckState(show, Qt.CheckState.Checked)
    channels.rows[arm_z].setCheckState(solo, Qt.CheckState.Checked)
    assert list(editor.items) == [arm_z]
    channels.rows[arm_z].setCheckState(solo, Qt.CheckState.Unchecked)
    assert set(editor.items) == {WAIST, arm_x, arm_z}
    # Lock the whole object from its row: its keys cannot be selected.
    channels.objects["upper_arm_r"].setCheckState(lock, Qt.CheckState.Checked)
    assert editor.channel_flags.locked == {arm_x, arm_z}
    _press(window, Qt.Key.Key_A)
    assert {k for k, _i in editor.selected_keys} == {WAIST}
    # Selecting rows selects their channels' keys.
    channels.objects["upper_arm_r"].setCheckState(lock, Qt.CheckState.Unchecked)
    channels.clearSelection()
    channels.rows[arm_z].setSelected(True)
    motion = window.document.motion
    assert editor.selected_keys == {(arm_z, i) for i in range(len(motion.rotations[arm_z]))}
    assert window.document.undo_stack.count() == 0


def test_f_on_a_single_key_frames_it_with_context(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    pixel = key_pixel(window, 1)  # the waist's key at frame 16, -10 degrees
    mouse_press(viewport, pixel)
    mouse_release(viewport, pixel)
    assert editor.selected_keys == {(WAIST, 1)}
    _press(window, Qt.Key.Key_F)
    (x0, x1), (y0, y1) = editor.view_box.viewRange()
    assert x1 - x0 >= 8.0 and x0 < 16.0 - 3.0 and x1 > 16.0 + 3.0  # frames around it, not +-0.5
    assert y1 - y0 >= 2.0 and y0 < -10.0 - 0.5 and y1 > -10.0 + 0.5
