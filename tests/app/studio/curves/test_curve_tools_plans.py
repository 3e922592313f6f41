"""The tween bar and the filter dialogs plan their keys once per gesture (engine.edits.tween.plan_tween,
engine.edits.filters.FilterPlan): with real input, a gesture after an edit reads the edited motion
(no stale plan), and a burst of values in a filter dialog is previewed once, at the latest value."""

from __future__ import annotations

import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest

from engine.edits import filters
from engine.edits.tween import tween_keys
from tests.app.studio.curves.test_tween_bar import MIDDLE, WAIST, _dialog, _handle_centre, _type, _value
from tests.app.ui_events import mouse_move, mouse_press, mouse_release


@pytest.fixture
def bar_window(editor_window):  # type: ignore[no-untyped-def]
    editor_window.curve_editor.set_key_selection(MIDDLE)
    return editor_window


def _drag(window, dx: float) -> int:  # type: ignore[no-untyped-def]
    bar = window.curve_editor.curve_tools.tween_bar
    start = _handle_centre(bar.slider)
    mouse_press(bar.slider, start)
    mouse_move(bar.slider, QPointF(start.x() + dx, start.y()))
    amount = bar.slider.value()
    mouse_release(bar.slider, QPointF(start.x() + dx, start.y()))
    return amount


def test_a_second_tween_gesture_plans_from_the_first_ones_result(bar_window) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    window.curve_editor.curve_tools.tween_bar.set_tool("push")
    base = window.document.motion
    first = _drag(window, 30.0)
    after_first = window.document.motion
    assert after_first == tween_keys(base, MIDDLE, "push", first / 100.0).motion and after_first != base
    second = _drag(window, 20.0)
    assert second != 0
    # Push reads the key's value: a plan kept from the first gesture would push from -10 again.
    expected = tween_keys(after_first, MIDDLE, "push", second / 100.0).motion
    assert window.document.motion == expected
    assert window.document.motion != tween_keys(base, MIDDLE, "push", second / 100.0).motion
    assert window.document.undo_stack.count() == 2


def test_a_filter_dialog_after_an_edit_previews_the_edited_keys(bar_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    window.curve_editor.curve_tools.tween_bar.set_tool("push")
    _drag(window, 30.0)
    edited = window.document.motion
    window.curve_editor.curve_tools.open_filter("gaussian")
    dialog = _dialog(window, qtbot)
    assert window.document.motion == filters.smooth_gaussian(edited, MIDDLE, 2.0).motion
    _type(dialog.box, "3")
    QTest.keyClick(dialog.box, Qt.Key.Key_Tab)
    assert window.document.motion == filters.smooth_gaussian(edited, MIDDLE, 3.0).motion


def test_a_burst_of_arrow_steps_previews_once_at_the_latest_value(bar_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    base = window.document.motion
    window.curve_editor.curve_tools.open_filter("gaussian")
    dialog = _dialog(window, qtbot)
    qtbot.wait(20)  # the opening preview's catch-up done
    dialog.box.setFocus()
    edits: list[object] = []
    window.document.edited.connect(edits.append)
    for _ in range(3):  # three Up presses before the event loop runs (a held key's repeats)
        QTest.keyClick(dialog.box, Qt.Key.Key_Up)
    assert dialog.box.value() == pytest.approx(3.5)  # 2.0 + 3 * 0.5
    assert window.document.motion == filters.smooth_gaussian(base, MIDDLE, 2.5).motion  # the first, at once
    qtbot.waitUntil(lambda: window.document.motion == filters.smooth_gaussian(base, MIDDLE, 3.5).motion,
                    timeout=3000)
    assert len(edits) == 2  # 2.5 then 3.5: 3.0 skipped
    QTest.keyClick(dialog.box, Qt.Key.Key_Up)
    QTest.keyClick(dialog.box, Qt.Key.Key_Return)  # OK at once: the last value is what commits
    assert not dialog.isVisible()
    assert window.document.motion == filters.smooth_gaussian(base, MIDDLE, 4.0).motion
    assert window.document.undo_stack.count() == 1
    assert _value(window) != float(base.rotations[WAIST].values[1])
