"""The studio defects of issue 11 (item 10), each shown by a test that fails without its fix."""

from __future__ import annotations

from pathlib import Path

import pytest
from PySide6.QtCore import QByteArray, Qt
from PySide6.QtWidgets import QMessageBox

from engine.formats.capture_json import captures_equal
from engine.formats.motion_json import load_motion_json
from tests.app.capture_motion import captured_jump
from tests.app.conftest import make_settings


def _type_into(qtbot, box, text: str) -> None:  # type: ignore[no-untyped-def]
    box.setFocus()
    qtbot.waitUntil(box.hasFocus, timeout=2000)
    box.selectAll()
    qtbot.keyClicks(box, text)
    qtbot.keyClick(box, Qt.Key.Key_Return)


def test_ctrl_z_in_a_rate_box_after_typing_undoes_the_edit(qtbot, window) -> None:  # type: ignore[no-untyped-def]
    box = window.emphasis_panel.rows["a_rate"].box
    before = window.document.motion
    _type_into(qtbot, box, "0.8")
    assert window.document.motion.settings.a_rate == 0.8
    assert box.hasFocus()
    qtbot.keyClick(box, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    assert window.document.motion is before and box.value() == before.settings.a_rate
    qtbot.keyClick(box, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier | Qt.KeyboardModifier.ShiftModifier)
    assert window.document.motion.settings.a_rate == 0.8
    # While a typed value is pending, Ctrl+Z undoes the typing, not the document.
    box.selectAll()
    qtbot.keyClicks(box, "0.3")
    edited = window.document.motion
    qtbot.keyClick(box, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    assert window.document.motion is edited


def test_a_comma_is_a_decimal_point_and_out_of_range_is_said(qtbot, window) -> None:  # type: ignore[no-untyped-def]
    messages: list[str] = []
    window.emphasis_panel.message.connect(messages.append)
    box = window.emphasis_panel.rows["a_rate"].box
    _type_into(qtbot, box, "0,3")
    assert window.document.motion.settings.a_rate == pytest.approx(0.3)
    for typed in ("5", "-1"):
        before = window.document.motion
        _type_into(qtbot, box, typed)
        assert window.document.motion is before
        assert messages and messages[-1] == f"a_rate must be from 0 to 1; {typed} is not taken"
        assert box.value() == pytest.approx(0.3)
    assert "is not taken" in window.statusBar().currentMessage()


def test_no_stale_principle_labels_on_an_empty_plot(qtbot, window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    qtbot.waitUntil(lambda: bool(editor.shown_site_labels()), timeout=3000)
    # An object without channels selected (as after a BVH import: a capture rig shows none).
    window.document.set_selection(["hand_l"])
    assert editor.items == {}
    assert not editor.shown_site_labels()


def test_no_stale_labels_after_a_bvh_import(qtbot, make_window, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio.menus import mocap_actions
    from engine.capture.key_extraction import parse_keys_mode

    window = make_window()
    editor = window.curve_editor
    qtbot.waitUntil(lambda: bool(editor.shown_site_labels()), timeout=3000)
    actions = mocap_actions.install(window)
    assert actions.import_path(cmu_bvh, parse_keys_mode("poses"), wait=True)
    assert not editor.shown_site_labels()
    # Deliver 5: an imported BVH is in Open Recent.
    assert window.recent_files()[0] == str(cmu_bvh.resolve())
    assert window.recent_menu.actions()[0].text().endswith(str(cmu_bvh.resolve()))


def test_the_viewport_repaints_after_the_window_shrinks(qtbot, window) -> None:  # type: ignore[no-untyped-def]
    viewport = window.viewport
    qtbot.waitUntil(lambda: viewport.paint_count > 0, timeout=5000)
    qtbot.wait(200)
    count = viewport.paint_count
    window.resize(window.width() - 300, window.height() - 200)
    qtbot.waitUntil(lambda: viewport.paint_count > count, timeout=3000)


def test_a_squeezed_layout_is_not_saved_and_reset_layout_recovers(  # type: ignore[no-untyped-def]
        qtbot, make_window, settings_file: Path) -> None:
    window = make_window()
    assert window.save_layout()
    good = window.settings.value("window/state")
    assert isinstance(good, QByteArray)
    window.resize(150, 100)
    qtbot.waitUntil(lambda: window.width() < 640, timeout=2000)
    assert not window.layout_is_sane()
    assert not window.save_layout()
    assert window.settings.value("window/state") == good
    window.close()
    # The next start has the good layout, and the squeezed docks come back with Reset layout.
    second = make_window(settings=make_settings(settings_file))
    second.resize(150, 100)
    qtbot.waitUntil(lambda: second.width() < 640, timeout=2000)
    second.resize(1400, 900)
    qtbot.waitUntil(lambda: second.width() > 640, timeout=2000)
    second.panel_dock.setFloating(True)
    second.tree_dock.hide()
    assert second.reset_layout_action in second.menuBar().actions()[2].menu().actions()
    second.reset_layout_action.trigger()
    qtbot.waitUntil(lambda: second.layout_is_sane() and second.tree_dock.isVisible(), timeout=3000)
    assert not second.panel_dock.isFloating()
    assert second.dockWidgetArea(second.panel_dock) == Qt.DockWidgetArea.RightDockWidgetArea
    # Every part usable again (the test screen is 800 x 600, smaller than the default window;
    # the Emphasis panel's height leaves the curves about 160 px there).
    qtbot.waitUntil(lambda: (second.curves_dock.height() >= 150 and second.tree_dock.width() >= 120
                             and second.panel_dock.width() >= 200 and second.viewport.width() >= 200
                             and second.viewport.height() >= 200), timeout=3000)


def test_the_layout_is_saved_when_it_changes(qtbot, make_window) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    window.settings.remove("window/state")
    window.addDockWidget(Qt.DockWidgetArea.LeftDockWidgetArea, window.panel_dock)
    qtbot.waitUntil(lambda: isinstance(window.settings.value("window/state"), QByteArray), timeout=3000)


def test_left_and_right_reach_a_focused_slider_and_the_tree(qtbot, window) -> None:  # type: ignore[no-untyped-def]
    frame = window.playhead.frame
    slider = window.emphasis_panel.rows["t_rate"].slider
    slider.setFocus()
    qtbot.waitUntil(slider.hasFocus, timeout=2000)
    value = slider.value()
    qtbot.keyClick(slider, Qt.Key.Key_Right)
    assert slider.value() > value and window.playhead.frame == frame
    window.document.undo_stack.undo()
    tree = window.tree
    view = getattr(tree, "view", tree)
    view.setFocus()
    qtbot.waitUntil(view.hasFocus, timeout=2000)
    item = view.topLevelItem(0)
    view.setCurrentItem(item)
    item.setExpanded(False)
    qtbot.keyClick(view, Qt.Key.Key_Right)
    assert item.isExpanded() and window.playhead.frame == frame
    # Elsewhere Left/Right still step the playhead.
    window.curve_editor.plot.setFocus()
    qtbot.keyClick(window.curve_editor.plot, Qt.Key.Key_Right)
    assert window.playhead.frame == frame + 1


def test_open_reads_the_file_before_asking_about_unsaved_changes(  # type: ignore[no-untyped-def]
        window, tmp_path: Path) -> None:
    asked: list[bool] = []
    window.ask_save_changes = lambda: asked.append(True) or QMessageBox.StandardButton.Discard
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(a_rate=0.9)), "Set a_rate")
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "emphasis-motion", "version": 1, "objects": []}')
    assert not window.open_path(broken, wait=True)
    assert asked == [] and window.errors and "broken.json" in window.errors[0]
    assert window.document.is_modified()
    from engine.demos import demo_path

    assert window.open_path(demo_path("punch"), wait=True)
    assert asked == [True]


def test_a_capture_saved_as_json_keeps_its_dense_data(window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window.document.replace(captured_jump(), None, "jump")
    target = tmp_path / "jump.json"
    assert window.save_to(target, wait=True)
    assert window.open_path(target, wait=True)
    again = window.document.motion
    assert again == captured_jump() and captures_equal(again.capture, captured_jump().capture)
    assert load_motion_json(target).capture is not None


def test_a_process_that_exits_with_a_studio_window_open_prints_no_traceback(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[3]
    script = (
        "from app.studio.main import configure_qt\n"
        "configure_qt()\n"
        "from PySide6.QtCore import QSettings\n"
        "from PySide6.QtWidgets import QApplication\n"
        "from app.studio.main_window import MainWindow\n"
        "from engine.demos import load_demo\n"
        "app = QApplication([])\n"
        f"settings = QSettings({str(tmp_path / 's.ini')!r}, QSettings.Format.IniFormat)\n"
        "window = MainWindow(load_demo('punch'), name='punch', settings=settings, install_plugins=False)\n"
        "window.show()\n"
        "for _ in range(20):\n"
        "    app.processEvents()\n"
    )  # and the interpreter exits with the window open (a script, a test, a notebook)
    env = dict(os.environ, PYTHONPATH=str(root), EMPHASIS_STUDIO_RECOVERY=str(tmp_path / "recovery"))
    done = subprocess.run([sys.executable, "-c", script], cwd=root, env=env, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr, done.stderr
