"""The tween bar and the curve tools with real input: the slider dragged with the mouse or
stepped with the keyboard, Alt+1..4 and Alt+O in the curves, the filter dialogs typed into and
confirmed; each gesture one undo step that Ctrl+Z undoes exactly."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QEvent, QObject, QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QDialogButtonBox, QSlider, QStyle, QStyleOptionSlider

from engine.edits import filters
from engine.edits.tween import tween_keys
from engine.model.curves import Channel
from tests.app.ui_events import mouse_move, mouse_press, mouse_release

WAIST = ("waist", "x")
MIDDLE = frozenset({(WAIST, 1)})  # keys 0/0, 16/-10, 32/0: the middle key's neighbours are both 0
ALT, CTRL = Qt.KeyboardModifier.AltModifier, Qt.KeyboardModifier.ControlModifier


def _handle_centre(slider: QSlider) -> QPointF:
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    rect = slider.style().subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                         QStyle.SubControl.SC_SliderHandle, slider)
    return QPointF(rect.center())


def _value(window) -> float:  # type: ignore[no-untyped-def]
    return float(window.document.motion.rotations[WAIST].values[1])


def _undo(window) -> None:  # type: ignore[no-untyped-def]
    """Ctrl+Z to the window (made active again after a dialog: window shortcuts need it)."""
    window.activateWindow()
    for _ in range(300):
        if window.isActiveWindow():
            break
        QTest.qWait(10)
    QTest.keyClick(window, Qt.Key.Key_Z, CTRL)


@pytest.fixture
def bar_window(editor_window):  # type: ignore[no-untyped-def]
    editor_window.curve_editor.set_key_selection(MIDDLE)
    return editor_window


def test_the_bar_sits_above_the_plot_with_every_tool(bar_window) -> None:  # type: ignore[no-untyped-def]
    tools = bar_window.curve_editor.curve_tools
    bar = tools.tween_bar
    assert bar.isVisible() and bar.slider.value() == 0
    assert bar.parentWidget() is bar_window.curve_editor.inspector  # in its row, above the plot
    assert bar.mapTo(bar_window, bar.rect().bottomLeft()).y() <= \
        bar_window.curve_editor.plot.mapTo(bar_window, bar_window.curve_editor.plot.rect().topLeft()).y()
    tools_listed = [bar.tool_box.itemData(i) for i in range(bar.tool_box.count())]
    assert tools_listed == ["tween", "blend", "push", "ease"]
    assert bar_window.curve_tools_menu.title() == "Curve &tools"


def test_a_mouse_drag_of_the_slider_previews_live_and_commits_one_undo_step(bar_window) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    bar = window.curve_editor.curve_tools.tween_bar
    bar.set_tool("blend")
    base = window.document.motion
    slider = bar.slider
    start = _handle_centre(slider)
    mouse_press(slider, start)
    assert slider.isSliderDown() and bar.gesture_open()
    seen = []
    for dx in (10.0, 25.0, 40.0):
        mouse_move(slider, QPointF(start.x() + dx, start.y()))
        QApplication.processEvents()
        seen.append((slider.value(), _value(window)))
        assert window.document.undo_stack.count() == 0  # previews only
    amounts = [v for v, _ in seen]
    assert amounts[0] > 0 and amounts == sorted(amounts) and len(set(amounts)) == 3
    for amount, value in seen:  # towards the next key (0) from -10
        assert value == pytest.approx(-10.0 + amount / 100.0 * 10.0)
    # The drawn curve followed the preview, drawn by the live items as a dragged channel's.
    assert window.curve_editor.live_channels == [WAIST]
    x, y = window.curve_editor.live_originals.curve_data(WAIST)
    assert np.interp(16.0, x, y) == pytest.approx(seen[-1][1], abs=0.05)
    final = seen[-1][0]
    mouse_release(slider, QPointF(start.x() + 40.0, start.y()))
    assert window.document.undo_stack.count() == 1 and not bar.gesture_open()
    assert window.document.motion == tween_keys(base, MIDDLE, "blend", final / 100.0).motion
    assert slider.value() == 0  # back to no change, without a preview
    assert window.curve_editor.live_channels == []
    x, y = window.curve_editor.original_curves.curve_data(WAIST)
    assert np.interp(16.0, x, y) == pytest.approx(seen[-1][1], abs=0.05)
    assert window.document.undo_stack.count() == 1
    assert window.curve_editor.selected_keys == set(MIDDLE)
    _undo(window)
    assert window.document.motion is base


def test_escape_while_dragging_cancels(bar_window) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    bar = window.curve_editor.curve_tools.tween_bar
    bar.set_tool("push")
    base = window.document.motion
    start = _handle_centre(bar.slider)
    mouse_press(bar.slider, start)
    mouse_move(bar.slider, QPointF(start.x() + 30.0, start.y()))
    assert _value(window) < -10.0  # pushed away from the line (0)
    QTest.keyClick(bar.slider, Qt.Key.Key_Escape)
    assert window.document.motion is base
    mouse_release(bar.slider, QPointF(start.x() + 30.0, start.y()))
    assert window.document.motion is base and window.document.undo_stack.count() == 0


@pytest.mark.parametrize(("key", "tool"), [(Qt.Key.Key_1, "tween"), (Qt.Key.Key_2, "blend"),
                                           (Qt.Key.Key_3, "push"), (Qt.Key.Key_4, "ease")])
def test_alt_number_picks_a_tool_and_the_arrows_step_it_live(bar_window, key, tool) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    editor = window.curve_editor
    bar = editor.curve_tools.tween_bar
    base = window.document.motion
    plot = editor.plot
    plot.setFocus()
    QTest.keyClick(plot, key, ALT)
    assert bar.tool() == tool and bar.slider.hasFocus()
    for _ in range(3):
        QTest.keyClick(bar.slider, Qt.Key.Key_Right)
    QTest.keyClick(bar.slider, Qt.Key.Key_PageUp)  # 3 % + 10 %
    assert bar.slider.value() == 13 and bar.gesture_open()
    expected = tween_keys(base, MIDDLE, tool, 0.13).motion
    assert window.document.motion == expected
    assert window.document.undo_stack.count() == 0
    QTest.keyClick(bar.slider, Qt.Key.Key_Return)
    assert window.document.undo_stack.count() == 1 and window.document.motion == expected
    _undo(window)
    assert window.document.motion is base


def test_ctrl_z_mid_gesture_commits_the_step_then_undoes_it(bar_window) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    editor = window.curve_editor
    bar = editor.curve_tools.tween_bar
    base = window.document.motion
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_2, ALT)
    QTest.keyClick(bar.slider, Qt.Key.Key_PageUp)
    assert bar.gesture_open() and _value(window) == pytest.approx(-9.0)
    QTest.keyClick(bar.slider, Qt.Key.Key_Z, CTRL)  # the window's undo, the slider focused
    assert not bar.gesture_open()
    assert window.document.motion is base
    assert window.document.undo_stack.count() == 1 and window.document.undo_stack.index() == 0


def test_keyboard_escape_cancels_and_no_selection_says_so(bar_window) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    editor = window.curve_editor
    bar = editor.curve_tools.tween_bar
    base = window.document.motion
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_2, ALT)
    QTest.keyClick(bar.slider, Qt.Key.Key_PageDown)
    assert _value(window) == pytest.approx(-9.0)  # 10 % towards the previous key (0)
    QTest.keyClick(bar.slider, Qt.Key.Key_Escape)
    assert window.document.motion is base and window.document.undo_stack.count() == 0
    messages = []
    editor.message.connect(messages.append)
    editor.set_key_selection(set())
    QTest.keyClick(bar.slider, Qt.Key.Key_PageUp)
    assert window.document.motion is base and bar.slider.value() == 0 and "select keys" in messages[-1]


def _dialog(window, qtbot):  # type: ignore[no-untyped-def]
    dialog = window.curve_editor.curve_tools.dialog
    assert dialog is not None and dialog.isVisible()
    dialog.activateWindow()
    qtbot.waitUntil(dialog.isActiveWindow, timeout=3000)  # typed keys and Tab go to it
    return dialog


def _type(box, text: str) -> None:  # type: ignore[no-untyped-def]
    box.setFocus()
    box.selectAll()
    QTest.keyClicks(box, text)


def test_alt_o_smooths_with_a_typed_sigma_live_and_enter_commits(bar_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    base = window.document.motion
    plot = window.curve_editor.plot
    plot.setFocus()
    QTest.keyClick(plot, Qt.Key.Key_O, ALT)
    dialog = _dialog(window, qtbot)
    assert dialog.kind == "gaussian"
    preview_default = filters.smooth_gaussian(base, MIDDLE, 2.0).motion
    assert window.document.motion == preview_default  # the default previews at once
    _type(dialog.box, "4")
    QTest.keyClick(dialog.box, Qt.Key.Key_Return)  # the value, then the default button
    assert not dialog.isVisible()
    expected = filters.smooth_gaussian(base, MIDDLE, 4.0).motion
    assert window.document.motion == expected and _value(window) > -10.0
    assert window.document.undo_stack.count() == 1
    _undo(window)
    assert window.document.motion is base


@pytest.mark.parametrize(("kind", "typed", "rule"), [
    ("butterworth", "3", filters.smooth_butterworth),
    ("decimate", "20", filters.decimate_keys),
    ("clean", "20", filters.clean_keys),
])
def test_each_filter_dialog_previews_and_ok_is_one_undo_step(bar_window, qtbot, kind, typed, rule) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    base = window.document.motion
    for action in window.curve_tools_menu.actions():
        if action.text().startswith(window.curve_editor.curve_tools.dialog_label(kind)):
            action.trigger()
            break
    dialog = _dialog(window, qtbot)
    assert dialog.kind == kind
    _type(dialog.box, typed)
    QTest.keyClick(dialog.box, Qt.Key.Key_Tab)  # the value taken, focus on
    expected = rule(base, MIDDLE, float(typed)).motion
    assert window.document.motion == expected and expected != base
    assert window.document.undo_stack.count() == 0
    ok = dialog.buttons.button(QDialogButtonBox.StandardButton.Ok)
    QTest.mouseClick(ok, Qt.MouseButton.LeftButton)
    assert window.document.undo_stack.count() == 1 and window.document.motion == expected
    _undo(window)
    assert window.document.motion is base


def test_cancel_puts_the_keys_back(bar_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    base = window.document.motion
    window.curve_editor.curve_tools.open_filter("decimate")
    dialog = _dialog(window, qtbot)
    _type(dialog.box, "20")
    QTest.keyClick(dialog.box, Qt.Key.Key_Tab)
    assert len(window.document.motion.rotations[WAIST]) == 2
    QTest.keyClick(dialog, Qt.Key.Key_Escape)
    assert not dialog.isVisible()
    assert window.document.motion is base and window.document.undo_stack.count() == 0
    assert window.curve_editor.selected_keys == set(MIDDLE)


def test_euler_filter_from_the_menu_unwraps_and_undoes(bar_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = bar_window
    document = window.document
    flipped = document.motion.with_channel("waist", "x", Channel.make([0, 16, 32], [170, -175, -170]))
    document.apply(flipped, "test: flipped")
    # Clicked as a user does: the menu bar's Curve tools, then the entry.
    bar, menu = window.menuBar(), window.curve_tools_menu
    QTest.mouseClick(bar, Qt.MouseButton.LeftButton, pos=bar.actionGeometry(menu.menuAction()).center())
    qtbot.waitUntil(menu.isVisible, timeout=3000)
    action = next(a for a in menu.actions() if a.text().startswith("&Euler filter"))
    QTest.mouseClick(menu, Qt.MouseButton.LeftButton, pos=menu.actionGeometry(action).center())
    qtbot.waitUntil(lambda: not menu.isVisible(), timeout=3000)
    assert document.motion.rotations[WAIST].values.tolist() == [170, 185, 190]
    assert document.undo_stack.count() == 2
    _undo(window)
    assert document.motion is flipped


class _Paints(QObject):
    """Counts the paint events of every widget (the application's event filter)."""

    def __init__(self) -> None:
        super().__init__()
        self.painted: list[QObject] = []

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        if event.type() == QEvent.Type.Paint:
            self.painted.append(watched)
        return False


def test_a_slider_step_repaints_the_bar_not_the_window_behind_it(bar_window) -> None:  # type: ignore[no-untyped-def]
    """Each slider step shows the new amount and the slider (and the curves, the views):
    not the window, its docks or the rows behind the bar (its amount keeps its size, so a step
    does not lay the window out again, and the bar paints its own background)."""
    window = bar_window
    bar = window.curve_editor.curve_tools.tween_bar
    slider = bar.slider
    start = _handle_centre(slider)
    mouse_press(slider, start)
    for dx in (5.0, 12.0):  # the gesture's first steps
        mouse_move(slider, QPointF(start.x() + dx, start.y()))
        QApplication.processEvents()
    paints = _Paints()
    QApplication.instance().installEventFilter(paints)
    try:
        for dx in (30.0, 60.0, -80.0, 8.0, 45.0):  # amounts of one, two and three digits, both signs
            label_width = bar.amount_label.width()
            mouse_move(slider, QPointF(start.x() + dx, start.y()))
            QApplication.processEvents()
            assert bar.amount_label.width() == label_width
    finally:
        QApplication.instance().removeEventFilter(paints)
    mouse_release(slider, QPointF(start.x() + 45.0, start.y()))
    assert paints.painted.count(bar.amount_label) == 5 and slider in paints.painted
    # Behind the bar: nothing on any step (the window's one relayout of a gesture, when some
    # other view's contents change, repaints it once; a bar that resizes or is see-through
    # repaints them on every step).
    behind = [w for w in paints.painted if w in {window.curves_dock, window.curve_editor,
                                                 window.curve_editor.inspector}]
    assert not behind and paints.painted.count(window) <= 1, [type(w).__name__ for w in behind]
