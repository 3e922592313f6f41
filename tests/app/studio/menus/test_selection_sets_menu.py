"""Edit > Selection sets (issue 26): save, recall, delete; kept in the settings."""

from __future__ import annotations

from PySide6.QtWidgets import QApplication

from app.studio.menus.selection_sets_menu import SETS_SETTING

WAIST, CHEST = ("waist", "x"), ("chest", "x")


def _action(menu, name: str):  # type: ignore[no-untyped-def]
    return next(a for a in menu.actions() if a.objectName() == name)


def test_save_recall_delete_and_keep(make_window) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    menu = window.selection_sets_menu
    editor = window.curve_editor
    window.document.set_selection(["waist", "chest"])
    editor.set_key_selection({(WAIST, 0), (CHEST, 1)})
    menu.ask_name = lambda: "torso"  # type: ignore[method-assign]
    _action(menu, "save_selection_set").trigger()
    assert [s.name for s in menu.sets] == ["torso"]
    window.document.set_selection(["head"])
    assert editor.selected_keys == set()
    _action(menu, "recall_set_torso").trigger()
    QApplication.processEvents()
    assert window.document.selected == ("waist", "chest")
    motion = window.document.motion
    assert editor.selected_keys == ({(WAIST, i) for i in range(len(motion.rotations[WAIST]))}
                                    | {(CHEST, i) for i in range(len(motion.rotations[CHEST]))})
    assert window.tree.items["chest"].isSelected()
    assert window.document.undo_stack.count() == 0
    # Kept in the settings: a new window has the set.
    settings = window.settings
    settings.sync()
    assert "torso" in str(settings.value(SETS_SETTING))
    second = make_window(settings=settings)
    assert [s.name for s in second.selection_sets_menu.sets] == ["torso"]
    second.selection_sets_menu.delete_menu.actions()[0].trigger()
    assert second.selection_sets_menu.sets == ()
    assert second.settings.value(SETS_SETTING) == "[]"


def test_a_damaged_setting_is_said_and_ignored(make_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    window.settings.setValue(SETS_SETTING, "[{")
    window.settings.sync()
    other = make_window(settings=window.settings)
    assert other.selection_sets_menu.sets == ()
    qtbot.waitUntil(lambda: "not JSON" in other.statusBar().currentMessage(), timeout=3000)
