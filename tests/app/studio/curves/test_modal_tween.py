"""The tween tools as modal mouse gestures (Blender's slider operators) with real input events:
Shift+Alt+1..4 and the Alt+D Blend menu start them, the mouse's x sets the amount live, Ctrl
snaps to 10 %, Shift slows, typed numbers are percentages, Enter / a left click confirm one
undo step, Escape / a right click cancel exactly."""

from __future__ import annotations

import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from tests.app.ui_events import mouse_move, mouse_press, mouse_release

WAIST = ("waist", "x")
MIDDLE = frozenset({(WAIST, 1)})  # keys 0/0, 16/-10, 32/0: the middle key's neighbours are both 0
NONE = Qt.MouseButton.NoButton
ALT, SHIFT, CTRL = (Qt.KeyboardModifier.AltModifier, Qt.KeyboardModifier.ShiftModifier,
                    Qt.KeyboardModifier.ControlModifier)


@pytest.fixture
def ready(editor_window):  # type: ignore[no-untyped-def]
    editor = editor_window.curve_editor
    editor.set_key_selection(MIDDLE)
    editor.plot.setFocus()
    QApplication.processEvents()
    return editor_window


def _value(window) -> float:  # type: ignore[no-untyped-def]
    return float(window.document.motion.rotations[WAIST].values[1])


def _at(window, x: float, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    """The mouse (no button) at viewport x (pixels), y in the middle."""
    viewport = window.curve_editor.plot.viewport()
    mouse_move(viewport, QPointF(x, viewport.height() / 2), buttons=NONE, modifiers=modifiers)


def _start(window, number: int) -> None:  # type: ignore[no-untyped-def]
    QTest.keyClick(window.curve_editor.plot, getattr(Qt.Key, f"Key_{number}"), SHIFT | ALT)


def test_shift_alt_3_pushes_with_the_mouse_and_a_click_is_one_undo_step(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor, document = window.curve_editor, window.document
    before = document.motion
    steps = document.undo_stack.count()
    _at(window, 200.0)
    _start(window, 3)
    modal = editor.modal_tween
    assert modal.active and modal.tool == "push" and _value(window) == -10.0
    changes: list[object] = []
    document.changed.connect(lambda: changes.append(document.motion))
    for x in (220.0, 250.0, 275.0):  # 75 px right: +50 %
        _at(window, x)
    assert len(changes) == 3  # live, every move
    assert _value(window) == pytest.approx(-15.0)  # L = 0, v = 0 + 1.5 * (-10 - 0)
    assert "Push / pull from the line: +50 %" in window.statusBar().currentMessage()
    viewport = editor.plot.viewport()
    mouse_press(viewport, QPointF(275.0, viewport.height() / 2))
    mouse_release(viewport, QPointF(275.0, viewport.height() / 2))
    assert not modal.active and _value(window) == pytest.approx(-15.0)
    assert document.undo_stack.count() == steps + 1
    assert document.undo_stack.undoText() == "Push / pull from the line +50 % (1 key)"
    assert editor.selected_keys == MIDDLE
    document.undo_stack.undo()
    assert document.motion is before


def test_typed_percent_replaces_the_mouse_and_enter_confirms(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    document, plot = window.document, window.curve_editor.plot
    _at(window, 100.0)
    _start(window, 2)  # blend to neighbour
    _at(window, 190.0)  # +60 %
    assert _value(window) == pytest.approx(-10.0 + 0.6 * 10.0)
    for key in (Qt.Key.Key_4, Qt.Key.Key_0, Qt.Key.Key_Minus):
        QTest.keyClick(plot, key)
    assert _value(window) == pytest.approx(-10.0 + 0.4 * 10.0)  # -40 %: towards the previous key
    assert "Blend to neighbour: -40 % [typed -40]" in window.statusBar().currentMessage()
    _at(window, 20.0)  # the mouse no longer counts
    assert _value(window) == pytest.approx(-6.0)
    QTest.keyClick(plot, Qt.Key.Key_Return)
    assert not window.curve_editor.modal_tween.active
    assert document.undo_stack.undoText() == "Blend to neighbour -40 % (1 key)"


@pytest.mark.parametrize("how", ["escape", "right click"])
def test_escape_or_a_right_click_cancels_exactly(ready, how) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor, document = window.curve_editor, window.document
    before = document.motion
    steps = document.undo_stack.count()
    _at(window, 200.0)
    _start(window, 1)
    _at(window, 100.0)
    assert document.motion is not before
    if how == "escape":
        QTest.keyClick(editor.plot, Qt.Key.Key_Escape)
    else:
        viewport = editor.plot.viewport()
        mouse_press(viewport, QPointF(100.0, 50.0), Qt.MouseButton.RightButton)
        mouse_release(viewport, QPointF(100.0, 50.0), Qt.MouseButton.RightButton)
    assert not editor.modal_tween.active
    assert document.motion is before and document.undo_stack.count() == steps
    assert editor.selected_keys == MIDDLE


def test_ctrl_snaps_to_tenths_and_shift_slows(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    plot = window.curve_editor.plot
    _at(window, 100.0)
    _start(window, 3)
    _at(window, 150.0, CTRL)  # +33 % snapped to +30 %
    assert _value(window) == pytest.approx(-13.0)
    assert "+30 %" in window.statusBar().currentMessage()
    QTest.keyRelease(plot, Qt.Key.Key_Control)
    assert _value(window) == pytest.approx(-10.0 - 10.0 / 3.0)  # released: the mouse's amount again
    _at(window, 230.0, SHIFT)  # 80 px more, an eighth of it
    assert _value(window) == pytest.approx(-10.0 * (1.0 + 1.0 / 3.0 + 80.0 * 2.0 / 300.0 / 8.0))
    QTest.keyClick(plot, Qt.Key.Key_Escape)


def test_alt_d_opens_blenders_blend_menu(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    QTest.keyClick(editor.plot, Qt.Key.Key_D, ALT)
    QApplication.processEvents()
    menu = editor.modal_tween.last_menu
    assert isinstance(menu, QMenu) and QApplication.activePopupWidget() is menu
    assert [a.data() for a in menu.actions() if not a.isSeparator()] == [
        "tween", "blend", "push", "ease", "blend_offset", "blend_ease", "blend_default", "match_slope",
        "shear", "scale_average", "time_offset", "gaussian_smooth", "butterworth_smooth",
        "ease_blender"]  # Blender's others, after a separator
    ease = menu.actions()[3]
    QTest.mouseClick(menu, Qt.MouseButton.LeftButton, pos=menu.actionGeometry(ease).center())
    QApplication.processEvents()
    assert editor.modal_tween.active and editor.modal_tween.tool == "ease"
    QTest.keyClick(editor.plot, Qt.Key.Key_Escape)
    assert not editor.modal_tween.active
    # The Curve tools menu holds it too.
    titles = [a.text() for a in window.curve_tools_menu.actions()]
    assert "&Blend (Alt+D in the curves)" in titles


def test_without_keys_nothing_starts(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_key_selection(set())
    editor.plot.setFocus()
    _start(window, 1)
    assert not editor.modal_tween.active
    assert window.statusBar().currentMessage() == "select keys to tween between neighbours"
    assert not window.document.in_gesture()


def test_other_keys_do_nothing_while_it_runs_and_losing_focus_cancels(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor, document = window.curve_editor, window.document
    before = document.motion
    steps = document.undo_stack.count()
    _at(window, 100.0)
    _start(window, 3)
    _at(window, 175.0)
    previewed = document.motion
    for key, mods in ((Qt.Key.Key_Delete, Qt.KeyboardModifier.NoModifier), (Qt.Key.Key_Z, CTRL),
                      (Qt.Key.Key_G, Qt.KeyboardModifier.NoModifier), (Qt.Key.Key_3, SHIFT | ALT)):
        QTest.keyClick(editor.plot, key, mods)
    assert editor.modal_tween.active and not editor.transform.active
    assert document.motion is previewed and len(document.motion.rotations[WAIST]) == 3
    editor.inspector.setFocus()  # the plot loses the keyboard: cancelled
    QApplication.processEvents()
    assert not editor.modal_tween.active
    assert document.motion is before and document.undo_stack.count() == steps


def test_it_does_not_start_during_a_g_transform(ready) -> None:  # type: ignore[no-untyped-def]
    window = ready
    editor = window.curve_editor
    _at(window, 100.0)
    QTest.keyClick(editor.plot, Qt.Key.Key_G)
    assert editor.transform.active
    _start(window, 1)
    assert not editor.modal_tween.active and editor.transform.active
    QTest.keyClick(editor.plot, Qt.Key.Key_Escape)
    assert not editor.transform.active
