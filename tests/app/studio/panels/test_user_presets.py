"""The Emphasis panel's preset menu (issue 26): save, apply, delete user presets; body parts."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Qt, QTimer
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from engine.model.presets import body_part_objects, load_preset_file
from engine.model.settings import EmphasisSettings


def _choose(qtbot, button, name: str) -> None:  # type: ignore[no-untyped-def]
    """Click ``button`` and, in the menu it opens, click the action called ``name``."""
    done = []

    def pick() -> None:
        menu = QApplication.activePopupWidget()
        assert isinstance(menu, QMenu), "the menu opened"
        action = next(a for a in menu.actions() if a.objectName() == name)
        QTest.mouseClick(menu, Qt.MouseButton.LeftButton, pos=menu.actionGeometry(action).center())
        done.append(True)

    QTimer.singleShot(200, pick)
    QTest.mouseClick(button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: bool(done), timeout=3000)
    QApplication.processEvents()


def test_save_apply_and_delete_a_user_preset(window, qtbot, _private_presets_folder: Path) -> None:  # type: ignore[no-untyped-def]
    panel, document = window.emphasis_panel, window.document
    presets = panel.user_presets
    own = EmphasisSettings(a_rate=0.9, turn=False)
    document.apply(document.motion.with_settings(EmphasisSettings(t_rate=0.25, squash=False))
                   .with_override("chest", own), "setup")
    presets.ask_name = lambda: "Big swing"  # type: ignore[method-assign]
    _choose(qtbot, presets.button, "save_user_preset")
    path = _private_presets_folder / "Big swing.preset.json"
    assert path.is_file() and load_preset_file(path).overrides == {"chest": own}
    setup = document.motion
    document.apply(document.motion.with_settings(EmphasisSettings()).with_override("chest", None), "reset")
    count = document.undo_stack.count()
    _choose(qtbot, presets.button, "apply_user_preset_Big swing")
    assert document.motion.settings == setup.settings and dict(document.motion.overrides) == {"chest": own}
    assert document.undo_stack.count() == count + 1, "one undo step"
    assert panel.rows["t_rate"].box.value() == 0.25
    document.undo_stack.undo()
    assert document.motion.settings == EmphasisSettings()
    presets.rebuild()
    delete = next(a.menu() for a in presets.menu.actions() if a.menu() and a.text() == "Delete preset")
    delete.actions()[0].trigger()
    assert not path.exists()


def test_a_bad_file_is_listed_greyed_with_its_message(window, _private_presets_folder: Path) -> None:  # type: ignore[no-untyped-def]
    bad = _private_presets_folder / "broken.preset.json"
    bad.write_text('{"format": "emphasis-preset", "version": 1, "name": "b", "settings": {"a_rate": 7}}')
    presets = window.emphasis_panel.user_presets
    presets.rebuild()
    action = next(a for a in presets.menu.actions() if a.text() == "broken.preset.json")
    assert not action.isEnabled() and str(bad) in action.toolTip() and "a_rate" in action.toolTip()
    assert not presets.apply(bad)
    assert str(bad) in window.statusBar().currentMessage()


def test_body_part_preset_is_one_undo_step(window) -> None:  # type: ignore[no-untyped-def]
    panel, document = window.emphasis_panel, window.document
    panel.rows["a_rate"].box.setValue(0.8)
    count = document.undo_stack.count()
    parts = next(a.menu() for a in panel.user_presets.menu.actions() if a.menu() and "Body parts" in a.text())
    next(a for a in parts.actions() if a.objectName() == "body_part_arms").trigger()
    motion = document.motion
    arms = body_part_objects(motion, "arms")
    assert set(motion.overrides) == set(arms) and motion.settings_for(arms[0]).a_rate == 0.8
    assert motion.settings.a_rate == 0.0
    assert document.undo_stack.count() == count + 1
    assert "upper_arm_l" in window.statusBar().currentMessage()
    next(a for a in parts.actions() if a.objectName() == "body_part_legs").trigger()
    legs = body_part_objects(motion, "legs")
    assert set(document.motion.overrides) == {*arms, *legs}
    assert document.motion.settings_for(legs[0]).a_rate == 0.8, "the next part gets the same rates"
    document.undo_stack.undo()
    document.undo_stack.undo()
    assert document.motion.settings.a_rate == 0.8 and not document.motion.overrides
