"""Bézier handles in the studio with real input events: the selected Bézier keys show their
handles, dragging a handle end moves it (one undo step, Ctrl+Z restores exactly), Escape
cancels, V opens the handle-type menu."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from engine.edits.interpolation import set_interpolation
from engine.model.bezier import ALIGNED, FREE, LEFT_TYPE, RIGHT_TYPE
from tests.app.ui_events import drag, mouse_move, mouse_press, pixel_to_data, plot_pixel

WAIST = ("waist", "x")


def _bezier(window):  # type: ignore[no-untyped-def]
    """waist.x all Bézier (one undo step), key 1 selected; returns the motion after it."""
    document, editor = window.document, window.curve_editor
    keys = {(WAIST, i) for i in range(3)}
    document.apply(set_interpolation(document.motion, keys, "bezier").motion, "Bézier")
    editor.set_key_selection({(WAIST, 1)})
    QApplication.processEvents()
    return document.motion


def test_t_reaches_bezier_and_the_selected_key_shows_its_handles(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_key_selection({(WAIST, 1)})
    assert editor.bezier_handles.shown == []  # a pchip key has no handles to show
    editor.plot.setFocus()
    for _ in range(3):
        QTest.keyClick(editor.plot, Qt.Key.Key_T)
    assert window.document.motion.rotations[WAIST].mode_codes().tolist() == [0, 4, 0]
    assert editor.bezier_handles.shown == [((WAIST, 1), "left"), ((WAIST, 1), "right")]
    x, y = editor.bezier_handles.ends.getData()
    # Key 1 (16, -10) is a minimum: auto-clamped handles are flat, 16 / 2.5614 frames long.
    np.testing.assert_allclose(x, [16 - 16 / 2.5614, 16 + 16 / 2.5614])
    np.testing.assert_allclose(y, [-10.0, -10.0])


def test_dragging_a_handle_end_is_one_undo_step(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    document, editor = window.document, window.curve_editor
    before = _bezier(window)
    steps = document.undo_stack.count()
    start = plot_pixel(editor.plot, *editor.bezier_handles.end_point((WAIST, 1), "right"))
    end = QPointF(start.x(), start.y() - 60.0)
    changes: list[object] = []
    document.changed.connect(lambda: changes.append(document.motion))
    drag(editor.plot.viewport(), start, end, steps=6)
    QApplication.processEvents()
    assert len(changes) >= 3  # it emitted while moving
    assert document.undo_stack.count() == steps + 1
    channel = document.motion.rotations[WAIST]
    rows = channel.handle_rows()
    assert rows[1, LEFT_TYPE] == ALIGNED and rows[1, RIGHT_TYPE] == ALIGNED  # auto-clamped dragged
    _t, v = pixel_to_data(editor.plot, end)
    assert channel.handle_points()[1, 3] == pytest.approx(v, abs=0.5)
    left = channel.handle_points()[1, :2] - [16.0, -10.0]
    right = channel.handle_points()[1, 2:] - [16.0, -10.0]
    assert left[0] * right[1] - left[1] * right[0] == pytest.approx(0.0, abs=1e-9)  # colinear
    # The drawn curve follows: the emphasised curve is redone from the new handles.
    assert document.result().channel(*WAIST).original == channel
    document.undo_stack.undo()
    assert document.motion is before


def test_escape_cancels_a_handle_drag(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    document, editor = window.document, window.curve_editor
    before = _bezier(window)
    steps = document.undo_stack.count()
    start = plot_pixel(editor.plot, *editor.bezier_handles.end_point((WAIST, 1), "left"))
    viewport = editor.plot.viewport()
    mouse_press(viewport, start)
    for dy in (10, 20, 30):
        mouse_move(viewport, QPointF(start.x(), start.y() + dy))
    assert document.motion is not before
    QTest.keyClick(editor.plot, Qt.Key.Key_Escape)
    assert document.motion is before and document.undo_stack.count() == steps


def test_v_opens_the_handle_type_menu(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    document, editor = window.document, window.curve_editor
    before = _bezier(window)
    steps = document.undo_stack.count()
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_V)
    QApplication.processEvents()
    popup = QApplication.activePopupWidget()
    assert isinstance(popup, QMenu) and popup is editor.bezier_handles.last_menu
    assert [a.text() for a in popup.actions()] == ["Free", "Vector", "Aligned", "Automatic", "Auto Clamped"]
    free = popup.actions()[0]
    QTest.mouseClick(popup, Qt.MouseButton.LeftButton, pos=popup.actionGeometry(free).center())
    QApplication.processEvents()
    rows = document.motion.rotations[WAIST].handle_rows()
    assert rows[1, LEFT_TYPE] == FREE and rows[1, RIGHT_TYPE] == FREE
    assert document.undo_stack.count() == steps + 1
    # Free keeps the handles where they were drawn: the curve does not move.
    q = np.linspace(0.0, 32.0, 65)
    np.testing.assert_allclose(document.motion.rotations[WAIST].evaluate(q),
                               before.rotations[WAIST].evaluate(q), atol=1e-9)
    document.undo_stack.undo()
    assert document.motion is before


def test_the_key_menu_offers_the_handle_types(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    _bezier(window)
    menu = editor.interpolation.key_menu((WAIST, 1))
    handle_menu = next(a.menu() for a in menu.actions() if a.text() == "Handle type (V)")
    handle_menu.aboutToShow.emit()
    auto = next(a for a in handle_menu.actions() if a.text() == "Auto Clamped")
    assert auto.isChecked()
    next(a for a in handle_menu.actions() if a.text() == "Vector").trigger()
    rows = document.motion.rotations[WAIST].handle_rows()
    assert rows[1, LEFT_TYPE] == rows[1, RIGHT_TYPE] == 2  # vector


def _ends_are_the_channels_handle_points(editor) -> None:  # type: ignore[no-untyped-def]
    """The drawn handle ends are, bit for bit, each shown key's own ``Channel.handle_points``."""
    handles = editor.bezier_handles
    motion = editor.document.motion
    expected_x, expected_y = [], []
    for (key, index), side in handles.shown:
        lt, lv, rt, rv = motion.rotations[key].handle_points()[index]
        expected_x.append(lt if side == "left" else rt)
        expected_y.append(lv if side == "left" else rv)
    x, y = handles.ends.getData()
    assert np.array_equal(x, expected_x) and np.array_equal(y, expected_y)
    lx, ly = handles.lines.getData()
    assert np.array_equal(lx[1::2], expected_x) and np.array_equal(ly[1::2], expected_y)


def test_handles_of_many_channels_are_each_channels_own_and_follow_every_change(window) -> None:  # type: ignore[no-untyped-def]
    """The ends of several channels' handles (computed in one packed pass, remembered per
    channel) are each channel's own: mixed handle types, a cyclic channel, and after edits that
    change some channels (a handle drag, a nudge of every key, undo) never a stale one."""
    from engine.edits.extrapolation import set_extrapolation
    from engine.edits.handles import set_handle_type

    document, editor = window.document, window.curve_editor
    document.set_selection(["waist", "chest", "upper_arm_l"])
    editor.frame_all()
    shown = editor.shown_channels()
    every = {(k, i) for k in shown for i in range(len(document.motion.rotations[k]))}
    motion = set_interpolation(document.motion, every - {(shown[-1], 0)}, "bezier").motion
    motion = set_handle_type(motion, {(shown[0], 1)}, "free").motion
    motion = set_handle_type(motion, {(shown[1], 0), (shown[1], 2)}, "vector").motion
    motion = set_extrapolation(motion, [shown[1]], "make_cyclic").motion
    document.apply(motion, "Bézier")
    editor.set_key_selection(every)
    QApplication.processEvents()
    assert {ref[0] for ref, _side in editor.bezier_handles.shown} == set(shown)
    _ends_are_the_channels_handle_points(editor)
    # A handle drag on one channel: its ends move, the others' stay (and are still right).
    handles = editor.bezier_handles
    grabbed = ((shown[0], 1), "right")
    start = plot_pixel(editor.plot, *handles.end_point(*grabbed))
    view = editor.plot.viewport()
    mouse_press(view, start)
    for step in range(1, 4):
        mouse_move(view, QPointF(start.x() + 3.0 * step, start.y() - 15.0 * step))
        QApplication.processEvents()
        _ends_are_the_channels_handle_points(editor)
    from tests.app.ui_events import mouse_release

    mouse_release(view, QPointF(start.x() + 9.0, start.y() - 45.0))
    QApplication.processEvents()
    assert document.motion.rotations[shown[0]] != motion.rotations[shown[0]]
    _ends_are_the_channels_handle_points(editor)
    # Every key nudged up (every channel changes), then undone twice.
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_Up)
    QApplication.processEvents()
    assert all(document.motion.rotations[k] != motion.rotations[k] for k in shown)
    _ends_are_the_channels_handle_points(editor)
    document.undo_stack.undo()
    document.undo_stack.undo()
    QApplication.processEvents()
    assert document.motion is motion
    _ends_are_the_channels_handle_points(editor)


def test_the_handle_items_are_hidden_while_no_handle_is_drawn(editor_window) -> None:  # type: ignore[no-untyped-def]
    """Without handles to draw the lines and ends are not painted (hidden), with some they are,
    and the normalized view (N) hides them either way."""
    window = editor_window
    editor = window.curve_editor
    handles = editor.bezier_handles
    editor.set_key_selection({(WAIST, 1)})
    assert handles.shown == [] and not handles.ends.isVisible() and not handles.lines.isVisible()
    _bezier(window)
    assert handles.shown and handles.ends.isVisible() and handles.lines.isVisible()
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    assert editor.normalize.on and not handles.ends.isVisible() and not handles.lines.isVisible()
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    assert not editor.normalize.on and handles.ends.isVisible() and handles.lines.isVisible()
    editor.set_key_selection(set())
    assert not handles.ends.isVisible() and not handles.lines.isVisible()
