"""One key selection: the document holds it (Document.selected_keys); the curve editor's
selection API delegates to it and every view shows it."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from app.studio.curves.curve_editor import KEY_BRUSH, SELECTED_BRUSH
from engine.demos import load_demo
from tests.app.ui_events import key_pixel, mouse_press, mouse_release

WAIST = ("waist", "x")


def _brushes(editor) -> dict[tuple[tuple[str, str], int], object]:  # type: ignore[no-untyped-def]
    return {p.data(): p.brush() for p in editor.key_handles.points()}


def test_a_click_selects_in_the_document(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    seen: list[object] = []
    document.key_selection_changed.connect(seen.append)
    viewport = editor.plot.viewport()
    mouse_press(viewport, key_pixel(window, 1))
    mouse_release(viewport, key_pixel(window, 1))
    assert document.selected_keys == {(WAIST, 1)} and editor.selected_keys == {(WAIST, 1)}
    assert seen == [frozenset()]  # the selection before
    shift = Qt.KeyboardModifier.ShiftModifier
    mouse_press(viewport, key_pixel(window, 2), modifiers=shift)
    mouse_release(viewport, key_pixel(window, 2), modifiers=shift)
    assert document.selected_keys == {(WAIST, 1), (WAIST, 2)}
    editor.select_all()
    assert document.selected_keys == {(WAIST, 0), (WAIST, 1), (WAIST, 2)}


def test_a_selection_made_elsewhere_shows_in_the_curve_editor(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    document.set_key_selection({(WAIST, 0), (WAIST, 2)})  # another view (or a script) selects
    QApplication.processEvents()
    assert editor.selected_keys == {(WAIST, 0), (WAIST, 2)}
    brushes = _brushes(editor)
    assert brushes[(WAIST, 0)] == SELECTED_BRUSH and brushes[(WAIST, 2)] == SELECTED_BRUSH
    assert brushes[(WAIST, 1)] == KEY_BRUSH
    document.set_key_selection({(WAIST, 1)})
    QApplication.processEvents()
    assert editor.active_key == (WAIST, 1)  # one key selected: the one the inspector edits
    brushes = _brushes(editor)
    assert brushes[(WAIST, 1)] == SELECTED_BRUSH and brushes[(WAIST, 0)] == KEY_BRUSH


def test_the_selection_follows_undo_and_a_new_file_clears_it(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    editor.set_key_selection({(WAIST, 1)})
    assert editor.delete_selected() == 1
    assert document.selected_keys == frozenset()
    document.undo_stack.undo()
    QApplication.processEvents()
    editor.set_key_selection({(WAIST, 2)})
    document.replace(load_demo("punch"), None)
    QApplication.processEvents()
    assert document.selected_keys == frozenset() and editor.selected_keys == frozenset()
