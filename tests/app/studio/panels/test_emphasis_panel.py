"""Emphasis panel: live sliders, one undo step per gesture, scope and per-object overrides, the
preset menu (the rates of the current scope, one undo step) and the method switches."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF
from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider

from app.studio.panels.emphasis_panel import SCOPE_SELECTED
from engine.model.presets import PRESETS
from tests.app.ui_events import mouse_move, mouse_press, mouse_release

WAIST = ("waist", "x")


def _overlay(window) -> np.ndarray:  # type: ignore[no-untyped-def]
    return np.array(window.curve_editor.emphasised_curves.curve_data(WAIST)[1])


def _handle_centre(slider) -> QPointF:  # type: ignore[no-untyped-def]
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    rect = slider.style().subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                         QStyle.SubControl.SC_SliderHandle, slider)
    return QPointF(rect.center())


def test_slider_drag_with_the_mouse_is_live_and_one_undo_step(window) -> None:  # type: ignore[no-untyped-def]
    panel = window.emphasis_panel
    slider = panel.rows["a_rate"].slider
    before_motion = window.document.motion
    before = _overlay(window)
    start = _handle_centre(slider)
    mouse_press(slider, start)
    assert slider.isSliderDown()
    overlays = []
    for dx in (10, 25, 40):
        mouse_move(slider, QPointF(start.x() + dx, start.y()))
        QApplication.processEvents()
        overlays.append(_overlay(window))
        assert window.document.undo_stack.count() == 0
    mouse_release(slider, QPointF(start.x() + 40, start.y()))
    assert not np.array_equal(overlays[0], before), "the curve follows the slider while it moves"
    assert not np.array_equal(overlays[1], overlays[2])
    assert window.document.motion.settings.a_rate > 0.5
    assert panel.rows["a_rate"].box.value() == pytest.approx(window.document.motion.settings.a_rate, abs=1e-3)
    assert window.document.undo_stack.count() == 1
    window.document.undo_stack.undo()
    assert window.document.motion == before_motion
    assert np.array_equal(_overlay(window), before)
    assert panel.rows["a_rate"].box.value() == 0.5
    window.document.undo_stack.redo()
    assert window.document.motion.settings.a_rate > 0.5


def test_slider_gesture_updates_viewport_and_commits_once(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    slider = window.emphasis_panel.rows["t_rate"].slider
    paints = window.viewport.paint_count
    slider.setSliderDown(True)  # what a press on the handle does
    for value in (600, 700, 800, 900):
        slider.setValue(value)
    qtbot.waitUntil(lambda: window.viewport.paint_count > paints, timeout=3000)
    assert window.document.motion.settings.t_rate == pytest.approx(0.9)
    assert window.document.undo_stack.count() == 0
    slider.setSliderDown(False)
    assert window.document.undo_stack.count() == 1
    anticipation = next(s for s in window.document.result().sites if s.object == "waist")
    assert anticipation.time == pytest.approx(16 / 2 * 0.9)


def test_numeric_box_and_switches_are_one_step_each(window) -> None:  # type: ignore[no-untyped-def]
    panel = window.emphasis_panel
    panel.rows["shape_rate"].box.setValue(0.02)
    assert window.document.motion.settings.shape_rate == 0.02
    panel.switches["anticipation"].setChecked(False)
    assert not window.document.motion.settings.anticipation
    assert all(s.kind != "anticipation" for s in window.document.result().sites)
    assert window.document.undo_stack.count() == 2


def test_selected_objects_get_their_own_rates_shown_in_the_tree(window) -> None:  # type: ignore[no-untyped-def]
    panel = window.emphasis_panel
    window.document.set_selection(["upper_arm_r"])
    panel.scope.setCurrentIndex(1)
    panel.rows["a_rate"].box.setValue(1.0)
    motion = window.document.motion
    assert motion.overrides["upper_arm_r"].a_rate == 1.0
    assert motion.settings.a_rate == 0.5
    assert window.tree.items["upper_arm_r"].text(2) == "own"
    assert window.tree.items["upper_arm_r"].font(0).bold()
    assert window.tree.items["chest"].text(2) == ""
    turn = next(s for s in window.document.result().sites
                if s.object == "upper_arm_r" and s.axis == "x" and s.kind == "turn")
    assert "* 1 =" in window.curve_editor.site_tooltip(("upper_arm_r", "x"), 1)
    assert turn.kind == "turn"
    panel.clear_overrides()
    assert "upper_arm_r" not in window.document.motion.overrides
    assert window.tree.items["upper_arm_r"].text(2) == ""
    assert window.document.undo_stack.count() == 2


def test_tree_marks_objects_that_carry_emphasis(window) -> None:  # type: ignore[no-untyped-def]
    marks = window.tree.marks()
    assert marks["waist"] == "ATR"
    assert "hand_l" not in marks
    assert window.tree.items["waist"].text(1) == "ATR"
    window.emphasis_panel.rows["shape_rate"].box.setValue(0.02)
    assert any(m.endswith(("+", "-", "+-")) for m in window.tree.marks().values())


def test_own_rates_with_nothing_selected_turn_the_controls_off(window) -> None:  # type: ignore[no-untyped-def]
    panel = window.emphasis_panel
    window.document.set_selection([])
    panel.scope.setCurrentIndex(1)
    rows, switches = panel.rows.values(), panel.switches.values()
    assert not any(r.isEnabled() for r in rows) and not any(s.isEnabled() for s in switches)
    assert "select objects" in panel.scope_note.text()
    window.document.set_selection(["chest"])
    assert all(r.isEnabled() for r in rows) and all(s.isEnabled() for s in switches)
    panel.scope.setCurrentIndex(0)
    window.document.set_selection([])
    assert all(r.isEnabled() for r in rows), "the figure's rates need no selection"


def test_a_refused_value_is_not_left_showing(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    panel = window.emphasis_panel
    window.document.set_selection(["chest"])
    panel.scope.setCurrentIndex(1)
    # The selection goes away behind the panel's back (no signal), then a value is typed.
    window.document.selected = ()
    panel.rows["a_rate"].box.setValue(0.9)
    assert "chest" not in window.document.motion.overrides
    qtbot.waitUntil(lambda: panel.rows["a_rate"].box.value() == 0.5, timeout=2000)
    assert window.document.undo_stack.count() == 0


def test_preset_menu_for_figure_then_selected_object(window) -> None:  # type: ignore[no-untyped-def]
    panel, document = window.emphasis_panel, window.document
    actions = {a.objectName(): a for a in panel.preset_menu.actions()}
    assert list(actions) == ["preset_subtle", "preset_cartoony", "preset_extreme"]
    before = document.motion
    actions["preset_cartoony"].trigger()
    QApplication.processEvents()
    s = document.motion.settings
    assert (s.t_rate, s.a_rate, s.shape_rate) == PRESETS["cartoony"]
    assert panel.rows["a_rate"].box.value() == PRESETS["cartoony"][1]
    assert panel.preset_button.text() == "preset: cartoony"
    document.undo_stack.undo()
    assert document.motion.settings == before.settings
    document.set_selection(["chest"])
    panel.scope.setCurrentIndex(SCOPE_SELECTED)
    actions["preset_extreme"].trigger()
    QApplication.processEvents()
    assert document.motion.settings == before.settings
    assert document.motion.settings_for("chest").a_rate == PRESETS["extreme"][1]
    assert panel.preset_button.text() == "preset: extreme"


def test_volume_and_beat_spacing_switches(window) -> None:  # type: ignore[no-untyped-def]
    panel, document = window.emphasis_panel, window.document
    panel.switches["preserve_volume"].setChecked(True)
    panel.beat_switch.setChecked(True)
    QApplication.processEvents()
    assert document.motion.settings.preserve_volume
    assert document.motion.settings.spacing == "beat"
    document.undo_stack.undo()
    QApplication.processEvents()
    assert document.motion.settings.spacing == "keys" and not panel.beat_switch.isChecked()
    assert document.motion.settings.preserve_volume


def test_heading_switch(window) -> None:  # type: ignore[no-untyped-def]
    panel, document = window.emphasis_panel, window.document
    switch = panel.switches["bound_heading"]
    assert switch.isChecked() and switch.objectName() == "bound_heading_switch"
    switch.setChecked(False)
    QApplication.processEvents()
    assert not document.motion.settings.bound_heading
    document.undo_stack.undo()
    QApplication.processEvents()
    assert document.motion.settings.bound_heading and switch.isChecked()


def test_the_rate_rows_stay_put_when_apply_to_changes(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    from PySide6.QtCore import Qt

    panel = window.emphasis_panel
    window.document.set_selection(["chest", "upper_arm_r"])
    qtbot.wait(50)
    before = {f: row.mapTo(window, row.rect().topLeft()) for f, row in panel.rows.items()}
    panel.scope.setFocus()
    qtbot.waitUntil(panel.scope.hasFocus, timeout=2000)
    qtbot.keyClick(panel.scope, Qt.Key.Key_Down)  # "selected objects"
    assert panel.scope.currentIndex() == 1
    qtbot.wait(50)
    assert {f: row.mapTo(window, row.rect().topLeft()) for f, row in panel.rows.items()} == before


def test_apply_to_goes_back_to_the_figure_on_opening_a_file(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    panel = window.emphasis_panel
    panel.scope.setCurrentIndex(1)
    assert window.open_demo("arch-and-spread")
    assert panel.scope.currentIndex() == 0 and panel.targets() is None


def test_an_effect_ticked_for_selected_objects_says_it_gives_them_own_settings(  # type: ignore[no-untyped-def]
        window, qtbot) -> None:
    from PySide6.QtCore import Qt

    panel = window.emphasis_panel
    messages: list[str] = []
    panel.message.connect(messages.append)
    window.document.set_selection(["chest"])
    panel.scope.setCurrentIndex(1)
    box = panel.switches["turn"]
    from PySide6.QtCore import QPoint

    qtbot.mouseClick(box, Qt.MouseButton.LeftButton, pos=QPoint(8, box.height() // 2))  # on the tick box
    assert window.document.motion.overrides["chest"].turn is False
    assert window.document.motion.settings.turn is True
    assert messages and messages[-1].startswith("turn off for chest only (chest now have their own rates")
    assert "turn off for chest only" in window.statusBar().currentMessage()
