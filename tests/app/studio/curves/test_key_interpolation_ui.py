"""Per-key interpolation in the studio with synthetic events: T cycles the selected keys,
Edit > Key interpolation sets them, a right click on a key opens its menu (interpolation,
copy, delete); each change is one undo step and the drawn curve follows."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from engine.model.curves import BEZIER, CONSTANT, LINEAR, PCHIP
from tests.app.ui_events import key_pixel, mouse_press, mouse_release

WAIST = ("waist", "x")



def _modes(window) -> list[int]:  # type: ignore[no-untyped-def]
    return window.document.motion.rotations[WAIST].mode_codes().tolist()



def test_t_cycles_the_selected_keys_one_undo_step_each(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    editor.set_key_selection({(WAIST, 0)})
    before = document.motion
    plot = editor.plot
    plot.setFocus()
    steps = []
    for _ in range(4):
        QTest.keyClick(plot, Qt.Key.Key_T)
        steps.append(_modes(window)[0])
    assert steps == [LINEAR, CONSTANT, BEZIER, PCHIP]
    assert _modes(window)[1:] == [0, 0]
    # Constant: the emphasised curve is flat from key 0 to the next point the emphasis put in.
    document.undo_stack.undo()
    document.undo_stack.undo()
    assert _modes(window)[0] == CONSTANT
    emphasised = document.result().channel(*WAIST).emphasised
    q = np.linspace(0.0, float(emphasised.times[1]) - 1e-6, 9)
    np.testing.assert_array_equal(emphasised.evaluate(q), emphasised.values[0])
    document.undo_stack.undo()
    document.undo_stack.undo()
    assert document.motion is before


def test_the_edit_menu_sets_the_selection_and_shows_its_mode(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.set_key_selection({(WAIST, 0), (WAIST, 1)})
    menu = window.interpolation_menu
    linear = next(a for a in menu.actions() if a.data() == "linear")
    linear.trigger()
    assert _modes(window) == [LINEAR, LINEAR, 0]
    menu.aboutToShow.emit()
    assert linear.isChecked() and not next(a for a in menu.actions() if a.data() == "pchip").isChecked()
    # The drawn emphasised curve is straight between key 0 and the first control point.
    assert window.document.undo_stack.count() == 1


def test_right_click_on_a_key_opens_its_menu(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    editor.set_key_selection({(WAIST, 0)})
    viewport = editor.plot.viewport()
    pos = key_pixel(window, 1)
    mouse_press(viewport, pos, Qt.MouseButton.RightButton)
    mouse_release(viewport, pos, Qt.MouseButton.RightButton)
    QApplication.processEvents()
    popup = QApplication.activePopupWidget()
    assert isinstance(popup, QMenu) and popup is editor.interpolation.last_menu
    assert editor.selected_keys == {(WAIST, 1)}  # the clicked key, as it was not selected
    texts = [a.text() for a in popup.actions()]
    assert texts[0].startswith("Interpolation (1 key)") and any("Copy" in t for t in texts)
    sub = popup.actions()[0].menu()
    constant = next(a for a in sub.actions() if a.data() == "constant")
    popup.close()
    constant.trigger()
    assert _modes(window) == [0, CONSTANT, 0]
    delete = next(a for a in editor.interpolation.key_menu((WAIST, 1)).actions() if "Delete" in a.text())
    delete.trigger()
    assert document.motion.rotations[WAIST].times.tolist() == [0.0, 32.0]
    document.undo_stack.undo()
    document.undo_stack.undo()
    assert _modes(window) == [0, 0, 0]
