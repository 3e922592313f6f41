"""The channel filter box and the hide hotkeys with real events (issue 26)."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtTest import QTest

ALT, SHIFT, CTRL = (Qt.KeyboardModifier.AltModifier, Qt.KeyboardModifier.ShiftModifier,
                    Qt.KeyboardModifier.ControlModifier)


def _press(window, key: Qt.Key, modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    plot = window.curve_editor.plot
    plot.setFocus()
    QTest.keyClick(plot, key, modifiers)


def test_typing_in_the_filter_box_filters_list_and_curves(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    box = editor.channel_tools.filter_box
    everything = editor.shown_channels()
    assert len(everything) > 6
    box.setFocus()
    QTest.keyClicks(box, "ARM_L")
    shown = editor.shown_channels()
    assert shown and all("arm_l" in f"{o}.{a}".lower() for o, a in shown)
    assert set(editor.items) == set(shown)
    assert list(editor.channel_list.rows) == shown
    box.clear()
    QTest.keyClicks(box, "*.x")
    assert editor.shown_channels() == [k for k in everything if k[1] == "x"]
    box.clear()
    assert editor.shown_channels() == everything
    assert window.document.undo_stack.count() == 0


def test_filter_finds_channels_of_unselected_objects_and_ctrl_f_focuses(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    window.document.set_selection(["waist"])
    _press(window, Qt.Key.Key_F, CTRL)
    box = editor.channel_tools.filter_box
    assert box.hasFocus()
    QTest.keyClicks(box, "head")  # not among the selected objects' channels
    assert editor.shown_channels() == []
    window.document.set_selection([])
    assert editor.shown_channels() and all(k[0] == "head" for k in editor.shown_channels())


def test_h_shift_h_alt_h(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    window.document.set_selection(["waist", "chest"])
    shown = editor.shown_channels()
    chest = [k for k in shown if k[0] == "chest"]
    editor.set_key_selection({(chest[0], 0)})
    _press(window, Qt.Key.Key_H)
    assert chest[0] not in editor.shown_channels() and len(editor.shown_channels()) == len(shown) - 1
    editor.set_key_selection({(shown[0], 0)})
    _press(window, Qt.Key.Key_H, SHIFT)
    assert editor.shown_channels() == [shown[0]]
    _press(window, Qt.Key.Key_H, ALT)
    assert editor.shown_channels() == shown
    assert editor.channel_flags.hidden == frozenset()
    editor.set_key_selection(set())
    _press(window, Qt.Key.Key_H)  # nothing chosen: nothing hidden, said
    assert editor.shown_channels() == shown and "select keys" in window.statusBar().currentMessage()
    assert window.document.undo_stack.count() == 0
