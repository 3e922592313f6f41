"""Blender's overshoot toggle (E) and its other Blend entries in the modal tween, with real input
events (app.studio.curves.modal_tween; the rules engine.edits.blend_tools, engine.edits.slider):
E lifts the bounds and toggles back, the Alt+D menu starts Scale average at 100 %, Shear keys
flips its direction with D, Time offset takes typed frames; each confirmed gesture is one undo
step, Escape puts the keys back."""

from __future__ import annotations

import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from engine.edits.blend_tools import blend_keys
from engine.model.curves import Channel
from tests.app.ui_events import mouse_move, mouse_press, mouse_release

WAIST = ("waist", "x")
NONE = Qt.MouseButton.NoButton
ALT, SHIFT = Qt.KeyboardModifier.AltModifier, Qt.KeyboardModifier.ShiftModifier


@pytest.fixture
def keyed(editor_window):  # type: ignore[no-untyped-def]
    """The waist's x keyed 0/0, 8/5, 16/-10, 24/3, 32/20 (linear), keys 1..3 selected."""
    window = editor_window
    document, editor = window.document, window.curve_editor
    channel = Channel.make([0, 8, 16, 24, 32], [0, 5, -10, 3, 20], modes=[2] * 5)
    document.apply(document.motion.with_channel("waist", "x", channel), "test keys")
    editor.set_key_selection({(WAIST, 1), (WAIST, 2), (WAIST, 3)})
    editor.plot.setFocus()
    QApplication.processEvents()
    return window


def _values(window) -> list[float]:  # type: ignore[no-untyped-def]
    return [float(v) for v in window.document.motion.rotations[WAIST].values]


def _at(window, x: float) -> None:  # type: ignore[no-untyped-def]
    viewport = window.curve_editor.plot.viewport()
    mouse_move(viewport, QPointF(x, viewport.height() / 2), buttons=NONE)


def _click(window, x: float) -> None:  # type: ignore[no-untyped-def]
    viewport = window.curve_editor.plot.viewport()
    mouse_press(viewport, QPointF(x, viewport.height() / 2))
    mouse_release(viewport, QPointF(x, viewport.height() / 2))


def _menu_entry(window, label: str) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    QTest.keyClick(editor.plot, Qt.Key.Key_D, ALT)
    QApplication.processEvents()
    menu = editor.modal_tween.last_menu
    assert isinstance(menu, QMenu) and QApplication.activePopupWidget() is menu
    action = next(a for a in menu.actions() if a.text() == label)
    QTest.mouseClick(menu, Qt.MouseButton.LeftButton, pos=menu.actionGeometry(action).center())
    QApplication.processEvents()


def test_e_toggles_blenders_overshoot_in_blend_to_neighbour(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document, plot, modal = window.document, window.curve_editor.plot, window.curve_editor.modal_tween
    window.curve_editor.set_key_selection({(WAIST, 2)})  # -10 between 5 and 3
    steps = document.undo_stack.count()
    _at(window, 100.0)
    QTest.keyClick(plot, Qt.Key.Key_2, SHIFT | ALT)
    assert modal.active and modal.tool == "blend"
    _at(window, 550.0)  # 450 px: +300 % raw, clamped to +100 %: the next key's value
    assert _values(window)[2] == pytest.approx(3.0)
    QTest.keyClick(plot, Qt.Key.Key_E)
    assert _values(window)[2] == pytest.approx(-10.0 + 3.0 * 13.0)  # past the next key
    assert "+300 % [overshoot]" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_E)
    assert _values(window)[2] == pytest.approx(3.0)
    QTest.keyClick(plot, Qt.Key.Key_E)
    QTest.keyClick(plot, Qt.Key.Key_Return)
    assert not modal.active and _values(window)[2] == pytest.approx(29.0)
    assert document.undo_stack.count() == steps + 1
    assert document.undo_stack.undoText() == "Blend to neighbour +300 % (1 key)"


def test_scale_average_from_the_blend_menu_starts_at_100_percent(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document = window.document
    before = document.motion
    _at(window, 300.0)
    _menu_entry(window, "Scale average")
    modal = window.curve_editor.modal_tween
    assert modal.active and modal.tool == "scale_average" and document.motion.rotations[WAIST] is \
        before.rotations[WAIST]  # 100 %: nothing moves
    _at(window, 225.0)  # 75 px left over 0 .. 200 %: 50 %
    mean = (5.0 - 10.0 + 3.0) / 3.0
    assert _values(window) == pytest.approx([0, mean + 0.5 * (5 - mean), mean + 0.5 * (-10 - mean),
                                             mean + 0.5 * (3 - mean), 20])
    assert "Scale average: +50 %" in window.statusBar().currentMessage()
    QTest.keyClick(window.curve_editor.plot, Qt.Key.Key_Escape)
    assert not modal.active and document.motion is before


def test_shear_flips_with_d_and_a_click_is_one_undo_step(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document, plot = window.document, window.curve_editor.plot
    before = document.motion
    steps = document.undo_stack.count()
    _at(window, 100.0)
    _menu_entry(window, "Shear keys")
    _at(window, 175.0)  # +50 %: v + 0.5 * 20 * x, x = 1/4, 1/2, 3/4 from the left
    assert _values(window) == pytest.approx([0, 7.5, -5, 10.5, 20])
    assert "from the left" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_D)
    assert _values(window) == pytest.approx([0, 12.5, -5, 5.5, 20])  # from the right: 3/4, 1/2, 1/4
    _click(window, 175.0)
    assert not window.curve_editor.modal_tween.active
    assert document.undo_stack.count() == steps + 1
    assert document.undo_stack.undoText() == "Shear keys +50 % (3 keys)"
    document.undo_stack.undo()
    assert document.motion is before


def test_time_offset_takes_typed_frames(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document, plot, editor = window.document, window.curve_editor.plot, window.curve_editor
    base, keys = document.motion, editor.selected_keys
    _at(window, 100.0)
    _menu_entry(window, "Time offset")
    _at(window, 145.0)  # 45 px over -10 .. 10 frames: +3 frames
    assert _values(window) == pytest.approx(
        [float(v) for v in blend_keys(base, keys, "time_offset", 3.0).motion.rotations[WAIST].values])
    assert "Time offset: +3 frames" in window.statusBar().currentMessage()
    for key in (Qt.Key.Key_1, Qt.Key.Key_2):  # 12 frames: beyond the range, clamped to 10 without E
        QTest.keyClick(plot, key)
    assert "+10 frames" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_E)
    expected = blend_keys(base, keys, "time_offset", 12.0, overshoot=True).motion.rotations[WAIST].values
    assert _values(window) == pytest.approx([float(v) for v in expected])
    QTest.keyClick(plot, Qt.Key.Key_Return)
    assert document.undo_stack.undoText() == "Time offset +12 frames (3 keys)"


def test_blend_to_ease_takes_no_overshoot(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    base, keys = window.document.motion, window.curve_editor.selected_keys
    _at(window, 100.0)
    _menu_entry(window, "Blend to ease")
    _at(window, 550.0)
    full = [float(v) for v in blend_keys(base, keys, "blend_ease", 1.0).motion.rotations[WAIST].values]
    assert _values(window) == pytest.approx(full)
    QTest.keyClick(window.curve_editor.plot, Qt.Key.Key_E)  # ignored: Blender allows none here
    assert _values(window) == pytest.approx(full)
    assert "[overshoot]" not in window.statusBar().currentMessage()
    QTest.keyClick(window.curve_editor.plot, Qt.Key.Key_Escape)
    assert window.document.motion is base


def test_gaussian_smooth_blends_to_the_smoothed_keys_computed_once(  # type: ignore[no-untyped-def]
        keyed, monkeypatch) -> None:
    import app.studio.curves.modal_tween as modal_module
    from engine.edits.blend_tools import smoothed_target

    window = keyed
    base, keys = window.document.motion, window.curve_editor.selected_keys
    computed: list[object] = []
    monkeypatch.setattr(modal_module, "smoothed_target",
                        lambda m, k, *tool: (computed.append(m), smoothed_target(m, k, *tool))[1])
    _at(window, 100.0)
    _menu_entry(window, "Gaussian smooth")
    for x in (160.0, 220.0, 250.0):  # 150 px over 0 .. 100 %: 50 %
        _at(window, x)
    assert len(computed) == 1  # the smoothed keys once a gesture, not once a step
    half = blend_keys(base, keys, "gaussian_smooth", 0.5).motion.rotations[WAIST].values
    assert _values(window) == pytest.approx([float(v) for v in half])
    QTest.keyClick(window.curve_editor.plot, Qt.Key.Key_Return)
    assert window.document.undo_stack.undoText() == "Gaussian smooth +50 % (3 keys)"
