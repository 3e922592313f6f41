"""The emphasis panel's preset menu: sets the rates of the current scope, one undo step."""

from __future__ import annotations

from PySide6.QtWidgets import QApplication

from app.studio.panels.emphasis_panel import SCOPE_SELECTED
from engine.model.presets import PRESETS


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
