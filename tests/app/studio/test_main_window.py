"""Main window: files, demos, recent files, title, closing, docks, plug-ins, transport."""

from __future__ import annotations

import sys
import types
from pathlib import Path

import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QMessageBox

from engine.demos import demo_names, demo_path, load_demo
from engine.formats.motion_json import load_motion_json
from tests.app.conftest import make_settings


@pytest.mark.parametrize("name", demo_names())
def test_opens_every_bundled_motion(window, name: str) -> None:  # type: ignore[no-untyped-def]
    assert window.open_path(demo_path(name), wait=True)
    motion = window.document.motion
    assert motion == load_demo(name)
    assert window.windowTitle().startswith(f"{name}.json")
    assert set(window.curve_editor.items) == set(motion.rotations)
    assert window.frame_range() == motion.frame_range()
    assert set(window.tree.items) == set(motion.skeleton.names)
    assert window.open_demo(name)
    assert window.document.path is None and window.document.display_name() == name


def test_a_broken_file_shows_its_error_and_leaves_the_document(window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(a_rate=0.9)), "edit")
    before, steps = window.document.motion, window.document.undo_stack.count()
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "emphasis-motion", "version": 1, "objects": [{"name": 3}]}')
    assert not window.open_path(broken, wait=True)
    assert window.errors and "broken.json" in window.errors[-1] and "objects[0].name" in window.errors[-1]
    assert window.document.motion is before
    assert window.document.undo_stack.count() == steps
    assert not window.open_path(tmp_path / "missing.json", wait=True)
    assert "missing.json" in window.errors[-1]
    assert window.document.motion is before


def test_save_as_then_save_title_and_recent_files(window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(t_rate=0.25)), "edit")
    assert window.isWindowModified()
    target = tmp_path / "mine.json"
    assert window.save_to(target, wait=True)
    assert not window.isWindowModified()
    assert window.windowTitle() == "mine.json[*] — Emphasis Studio"
    assert load_motion_json(target) == window.document.motion
    assert window.recent_files()[0] == str(target.resolve())
    assert window.recent_menu.actions()[0].text().endswith(str(target.resolve()))
    # No temporary file is left next to it.
    assert [p.name for p in tmp_path.iterdir()] == ["mine.json"] or all(
        not p.name.endswith(".part") for p in tmp_path.iterdir())
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(t_rate=0.75)), "edit")
    assert window.save(wait=True)
    assert load_motion_json(target).settings.t_rate == 0.75


def test_an_unwritable_target_is_an_error_not_a_crash(window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    assert not window.save_to(tmp_path / "no-such-folder" / "x.json", wait=True)
    assert "no-such-folder" in window.errors[-1]
    assert window.document.path is None


def test_closing_with_unsaved_changes_asks(window) -> None:  # type: ignore[no-untyped-def]
    asked: list[int] = []

    def cancel() -> QMessageBox.StandardButton:
        asked.append(1)
        return QMessageBox.StandardButton.Cancel

    window.ask_save_changes = cancel
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(t_rate=0.1)), "edit")
    assert not window.close()
    assert asked and window.isVisible()
    assert not window.open_demo("punch"), "cancel keeps the document"
    window.ask_save_changes = lambda: QMessageBox.StandardButton.Discard
    assert window.open_demo("punch")
    assert window.close()


def test_new_document_is_flat_on_the_same_skeleton(window) -> None:  # type: ignore[no-untyped-def]
    skeleton = window.document.motion.skeleton
    window.new_document()
    motion = window.document.motion
    assert motion.skeleton is skeleton
    assert all(c.values.tolist() == [0.0, 0.0] for c in motion.rotations.values())
    assert window.document.display_name() == "untitled"


def test_docks_are_restored_on_the_next_start(make_window, settings_file: Path) -> None:  # type: ignore[no-untyped-def]
    first = make_window(settings=make_settings(settings_file))
    first.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, first.panel_dock)
    first.tree_dock.hide()
    first.close()
    second = make_window(settings=make_settings(settings_file))
    assert second.dockWidgetArea(second.panel_dock) == Qt.DockWidgetArea.RightDockWidgetArea
    assert not second.tree_dock.isVisible()
    assert second.curves_dock.isVisible()


def test_plugins_get_installed(make_window, monkeypatch: pytest.MonkeyPatch) -> None:  # type: ignore[no-untyped-def]
    installed = []
    fake = types.ModuleType("app.studio.menus.exports")
    fake.install = lambda window: (installed.append(window), window.export_menu.addAction("Filmstrip..."))  # type: ignore[attr-defined]
    broken = types.ModuleType("app.studio.menus.mocap_actions")

    def explode(window) -> None:  # type: ignore[no-untyped-def]
        raise RuntimeError("boom")

    broken.install = explode  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "app.studio.menus.exports", fake)
    monkeypatch.setitem(sys.modules, "app.studio.menus.mocap_actions", broken)
    window = make_window(install_plugins=True)
    assert installed == [window]
    assert [a.text() for a in window.export_menu.actions()] == ["Filmstrip..."]
    assert "boom" in window.plugin_errors["app.studio.menus.mocap_actions"]


def test_the_real_plugin_menus_install_when_present(make_window) -> None:  # type: ignore[no-untyped-def]
    import importlib.util

    plugins = ("app.studio.menus.exports", "app.studio.menus.mocap_actions")
    present = [m for m in plugins if importlib.util.find_spec(m)]
    if not present:
        pytest.skip("no plug-in modules in this tree")
    window = make_window(install_plugins=True)
    assert window.plugin_errors == {}
    assert window.import_menu.actions() or window.export_menu.actions()


def test_undo_redo_shortcuts(window) -> None:  # type: ignore[no-untyped-def]
    assert QKeySequence("Ctrl+Z") in window.undo_action.shortcuts()
    assert QKeySequence("Ctrl+Shift+Z") in window.redo_action.shortcuts()


def test_undo_redo_through_the_keyboard(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    before = window.document.motion
    window.emphasis_panel.rows["a_rate"].box.setValue(0.8)
    window.curve_editor.plot.setFocus()
    qtbot.keyClick(window.curve_editor.plot, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    assert window.document.motion == before
    qtbot.keyClick(window.curve_editor.plot, Qt.Key.Key_Z,
                   Qt.KeyboardModifier.ControlModifier | Qt.KeyboardModifier.ShiftModifier)
    assert window.document.motion.settings.a_rate == 0.8


def test_transport_keys_and_status_bar(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window.curve_editor.plot.setFocus()
    qtbot.keyClick(window.curve_editor.plot, Qt.Key.Key_Right)
    qtbot.keyClick(window.curve_editor.plot, Qt.Key.Key_Right)
    assert window.current_frame() == 2.0
    assert "frame 2 / 32" in window.status_label.text()
    assert "time 0.083 s" in window.status_label.text() and "24 fps" in window.status_label.text()
    qtbot.keyClick(window.curve_editor.plot, Qt.Key.Key_Left)
    assert window.current_frame() == 1.0
    window.viewport.setFocus()
    qtbot.keyClick(window.viewport, Qt.Key.Key_End)
    assert window.current_frame() == 32.0
    qtbot.keyClick(window.viewport, Qt.Key.Key_Home)
    assert window.current_frame() == 0.0
    qtbot.keyClick(window.viewport, Qt.Key.Key_Space)
    assert window.playhead.is_playing()
    qtbot.waitUntil(lambda: window.current_frame() >= 3.0, timeout=3000)
    assert "playing at" in window.status_label.text() or window.playhead.is_playing()
    qtbot.keyClick(window.viewport, Qt.Key.Key_Space)
    assert not window.playhead.is_playing()


def test_playback_follows_the_motion_fps_and_loops(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    import time

    playhead = window.playhead
    playhead.loop = False
    start = time.perf_counter()
    playhead.play()
    qtbot.waitUntil(lambda: not playhead.is_playing(), timeout=5000)
    elapsed = time.perf_counter() - start
    assert playhead.frame == 32.0
    assert elapsed >= 32 / 24 * 0.9  # not faster than 24 fps
    playhead.loop = True
    playhead.set_frame(30.0)
    playhead.play()
    qtbot.waitUntil(lambda: playhead.frame < 30.0, timeout=3000)
    playhead.pause()
