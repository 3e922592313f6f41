"""Selecting several Bézier handles and dragging them together (Blender's Graph Editor) with
real mouse events: click, Shift+click, box (plain, Shift, Ctrl), a drag of a selected handle
moving every selected one by the same offset (one undo step, Ctrl+Z restores exactly), a drag
of an unselected one moving it alone, Escape cancelling exactly."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from app.studio.curves.handle_selection import SELECTED_BRUSH
from engine.edits.interpolation import set_interpolation
from engine.model.bezier import ALIGNED, LEFT_TYPE, RIGHT_TYPE
from tests.app.ui_events import drag, mouse_move, mouse_press, mouse_release, pixel_to_data, plot_pixel

WAIST = ("waist", "x")
SHIFT, CTRL = Qt.KeyboardModifier.ShiftModifier, Qt.KeyboardModifier.ControlModifier
R1, L2 = ((WAIST, 1), "right"), ((WAIST, 2), "left")


@pytest.fixture
def bezier(editor_window):  # type: ignore[no-untyped-def]
    """waist.x all Bézier (one undo step), keys 1 and 2 selected: four handle ends drawn."""
    window = editor_window
    document, editor = window.document, window.curve_editor
    keys = {(WAIST, i) for i in range(3)}
    document.apply(set_interpolation(document.motion, keys, "bezier").motion, "Bézier")
    window.playhead.set_frame(2.0)  # the yellow line away from the handles
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    QApplication.processEvents()
    return window


def _pixel(window, handle) -> QPointF:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    return plot_pixel(editor.plot, *editor.bezier_handles.end_point(*handle))


def _click(window, handle, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    viewport = window.curve_editor.plot.viewport()
    pixel = _pixel(window, handle)
    mouse_press(viewport, pixel, modifiers=modifiers)
    mouse_release(viewport, pixel, modifiers=modifiers)
    QApplication.processEvents()


def _offset(motion, handle) -> np.ndarray:  # type: ignore[no-untyped-def]
    (key, index), side = handle
    channel = motion.rotations[key]
    at = 0 if side == "left" else 2
    return channel.handle_points()[index, at:at + 2] - [channel.times[index], channel.values[index]]


def _orange(window) -> list:  # type: ignore[no-untyped-def]
    """The drawn handles whose ends are drawn selected."""
    handles = window.curve_editor.bezier_handles
    brushes = handles.ends.data["brush"]
    return [h for h, b in zip(handles.shown, brushes, strict=True) if b is SELECTED_BRUSH]


def test_click_and_shift_click_select_handles_and_a_drag_moves_them_all(bezier) -> None:  # type: ignore[no-untyped-def]
    window = bezier
    document, editor = window.document, window.curve_editor
    selection = editor.handle_selection
    before = document.motion
    steps = document.undo_stack.count()
    _click(window, R1)
    assert selection.selected == {R1} and _orange(window) == [R1]
    _click(window, L2, SHIFT)
    assert selection.selected == {R1, L2} and sorted(_orange(window)) == sorted([R1, L2])
    assert editor.selected_keys == {(WAIST, 1), (WAIST, 2)}  # clicks on handles keep the keys
    _click(window, L2, SHIFT)
    assert selection.selected == {R1}
    _click(window, L2, SHIFT)
    assert document.undo_stack.count() == steps  # selecting is no edit
    start = _pixel(window, R1)
    end = QPointF(start.x() + 12.0, start.y() - 50.0)
    changes: list[object] = []
    document.changed.connect(lambda: changes.append(document.motion))
    drag(editor.plot.viewport(), start, end, steps=5)
    QApplication.processEvents()
    assert len(changes) >= 3  # live while moving
    assert document.undo_stack.count() == steps + 1
    assert document.undo_stack.undoText() == "Move 2 handles"
    d_r1 = _offset(document.motion, R1) - _offset(before, R1)
    d_l2 = _offset(document.motion, L2) - _offset(before, L2)
    t0, v0 = pixel_to_data(editor.plot, start)
    t1, v1 = pixel_to_data(editor.plot, end)
    np.testing.assert_allclose(d_r1, [t1 - t0, v1 - v0], atol=0.3)
    np.testing.assert_allclose(d_l2, d_r1, atol=1e-9)  # the same offset
    rows = document.motion.rotations[WAIST].handle_rows()
    assert rows[1, LEFT_TYPE] == ALIGNED and rows[2, RIGHT_TYPE] == ALIGNED  # auto-clamped dragged
    assert selection.selected == {R1, L2}  # still selected after the drag
    document.undo_stack.undo()
    assert document.motion is before


def test_dragging_an_unselected_handle_moves_it_alone(bezier) -> None:  # type: ignore[no-untyped-def]
    window = bezier
    document, editor = window.document, window.curve_editor
    before = document.motion
    editor.handle_selection.set_selected(frozenset({R1}))
    start = _pixel(window, L2)
    drag(editor.plot.viewport(), start, QPointF(start.x(), start.y() + 40.0), steps=4)
    QApplication.processEvents()
    assert editor.handle_selection.selected == {L2}
    np.testing.assert_allclose(_offset(document.motion, R1), _offset(before, R1))
    assert _offset(document.motion, L2)[1] < _offset(before, L2)[1]
    assert document.undo_stack.undoText() == "Move handle of waist.x key 2"


def test_escape_cancels_a_group_drag_exactly(bezier) -> None:  # type: ignore[no-untyped-def]
    window = bezier
    document, editor = window.document, window.curve_editor
    before = document.motion
    steps = document.undo_stack.count()
    editor.handle_selection.set_selected(frozenset({R1, L2}))
    viewport = editor.plot.viewport()
    start = _pixel(window, L2)
    mouse_press(viewport, start)
    for dy in (10, 20, 30):
        mouse_move(viewport, QPointF(start.x(), start.y() + dy))
    assert document.motion is not before
    QTest.keyClick(editor.plot, Qt.Key.Key_Escape)
    mouse_release(viewport, QPointF(start.x(), start.y() + 30))
    assert document.motion is before and document.undo_stack.count() == steps


def test_a_box_selects_handle_ends_and_keeps_their_keys(bezier) -> None:  # type: ignore[no-untyped-def]
    window = bezier
    editor = window.curve_editor
    selection = editor.handle_selection
    viewport = editor.plot.viewport()
    r1 = _pixel(window, R1)
    l2 = _pixel(window, L2)

    def around(pixel: QPointF, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
        drag(viewport, QPointF(pixel.x() - 9, pixel.y() - 9), QPointF(pixel.x() + 9, pixel.y() + 9),
             modifiers=modifiers)
        QApplication.processEvents()

    # A box around R1's end only (no key inside): the handle, and its key stays selected.
    around(r1)
    assert selection.selected == {R1} and editor.selected_keys == {(WAIST, 1)}
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    QApplication.processEvents()
    assert selection.selected == {R1}  # still drawn: still selected
    around(l2, SHIFT)
    assert selection.selected == {R1, L2} and editor.selected_keys == {(WAIST, 1), (WAIST, 2)}
    around(r1, CTRL)
    assert selection.selected == {L2}
    # A key deselected: its handles are no longer drawn, nor selected.
    editor.set_key_selection({(WAIST, 1)})
    QApplication.processEvents()
    assert selection.selected == frozenset() and _orange(window) == []
    assert window.document.undo_stack.count() == 1  # only the Bézier step: selecting is no edit


def test_the_normalized_view_hides_the_handles_and_drops_their_selection(bezier) -> None:  # type: ignore[no-untyped-def]
    window = bezier
    editor = window.curve_editor
    editor.handle_selection.set_selected(frozenset({R1, L2}))
    assert editor.handle_selection.selected == {R1, L2}
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    assert editor.normalize.on and editor.handle_selection.selected == frozenset()
    editor.handle_selection.set_selected(frozenset({R1}))
    assert editor.handle_selection.selected == frozenset()  # not drawn: not selectable
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    editor.handle_selection.set_selected(frozenset({R1}))
    assert editor.handle_selection.selected == {R1}
