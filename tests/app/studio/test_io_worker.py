"""Open, import, save and re-key run on a worker thread; the document changes only on the GUI
thread once the work is done; a failed read leaves it; a quit waits for a running save."""

from __future__ import annotations

import gc
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from PySide6.QtCore import QTimer

from app.studio import io_worker, main_window
from engine.demos import demo_path, load_demo
from engine.errors import MotionFileError
from engine.formats.motion_json import load_motion_json

#: How long a blocked worker waits for the test to release it (never reached when the test works).
RELEASE_TIMEOUT_S = 30.0


def _blocked(function: Callable[..., Any]) -> tuple[Callable[..., Any], threading.Event, list[str]]:
    """``function`` held at its start until the returned event is set; the list gets the name
    of the thread each call ran on."""
    release = threading.Event()
    threads: list[str] = []

    def held(*args: Any, **kwargs: Any) -> Any:
        threads.append(threading.current_thread().name)
        release.wait(RELEASE_TIMEOUT_S)
        return function(*args, **kwargs)

    return held, release, threads


def test_open_runs_off_the_gui_thread_and_changes_the_document_when_done(  # type: ignore[no-untyped-def]
        window, qtbot, monkeypatch: pytest.MonkeyPatch) -> None:
    held, release, threads = _blocked(main_window.read_motion_file)
    monkeypatch.setattr(main_window, "read_motion_file", held)
    before = window.document.motion
    target = demo_path("punch")
    assert window.open_path(target)  # returns while the file is still being read
    assert window.document.motion is before and window.io.busy("read")
    qtbot.waitUntil(lambda: bool(threads))
    assert threads[0] != threading.main_thread().name
    assert window.document.motion is before
    with qtbot.waitSignal(window.document.replaced, timeout=10000):
        release.set()
    assert window.document.motion == load_demo("punch")
    assert window.document.path == target.resolve() and not window.io.busy()


def test_a_failing_open_leaves_the_document(window, qtbot, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(a_rate=0.3)), "edit")
    before, path = window.document.motion, window.document.path
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "emphasis-motion", "version": 1,', encoding="utf-8")
    assert window.open_path(broken)
    qtbot.waitUntil(lambda: bool(window.errors), timeout=10000)
    assert "broken.json" in window.errors[0]
    assert window.document.motion is before and window.document.path == path
    assert window.document.is_modified()


def test_save_writes_atomically_off_the_gui_thread(window, qtbot, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    held, release, threads = _blocked(main_window.write_motion_file)
    monkeypatch.setattr(main_window, "write_motion_file", held)
    target = tmp_path / "take.json"
    target.write_text("old", encoding="utf-8")
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(a_rate=0.3)), "edit")
    motion = window.document.motion
    assert window.save_to(target)
    qtbot.waitUntil(lambda: bool(threads))
    assert threads[0] != threading.main_thread().name
    # Until the write is done the old file is whole and the document unsaved.
    assert target.read_text(encoding="utf-8") == "old" and window.document.is_modified()
    release.set()
    qtbot.waitUntil(lambda: not window.document.is_modified(), timeout=10000)
    assert load_motion_json(target) == motion
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.json"]  # no temporary file left
    assert window.document.path == target.resolve()


def test_a_failing_save_leaves_the_old_file(window, qtbot, tmp_path: Path,  # type: ignore[no-untyped-def]
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    from engine.formats.motion_json import write_atomic

    def fail_midway(motion: Any, path: Path, name: str | None = None) -> None:
        def write(tmp: Path) -> None:
            tmp.write_text("half", encoding="utf-8")
            raise OSError(28, "No space left on device", str(path))

        write_atomic(path, write)

    monkeypatch.setattr(main_window, "write_motion_file", fail_midway)
    target = tmp_path / "take.json"
    target.write_text("old", encoding="utf-8")
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(a_rate=0.3)), "edit")
    assert window.save_to(target)
    qtbot.waitUntil(lambda: bool(window.errors), timeout=10000)
    assert "No space left" in window.errors[0]
    assert target.read_text(encoding="utf-8") == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.json"]
    assert window.document.is_modified()


def test_an_edit_during_a_save_stays_unsaved(window, qtbot, tmp_path: Path,  # type: ignore[no-untyped-def]
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    held, release, threads = _blocked(main_window.write_motion_file)
    monkeypatch.setattr(main_window, "write_motion_file", held)
    document = window.document
    document.apply(document.motion.with_settings(document.motion.settings.updated(a_rate=0.3)), "edit")
    saved = document.motion
    target = tmp_path / "take.json"
    assert window.save_to(target)
    qtbot.waitUntil(lambda: bool(threads))
    document.apply(saved.with_settings(saved.settings.updated(a_rate=0.7)), "edit during the save")
    release.set()
    qtbot.waitUntil(lambda: not window.io.busy(), timeout=10000)
    assert load_motion_json(target) == saved  # the snapshot was written
    assert document.path == target.resolve() and document.is_modified()


def test_quit_during_a_save_finishes_the_save(window, qtbot, tmp_path: Path,  # type: ignore[no-untyped-def]
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    held, release, threads = _blocked(main_window.write_motion_file)
    monkeypatch.setattr(main_window, "write_motion_file", held)
    asked: list[bool] = []
    window.ask_save_changes = lambda: asked.append(True) or main_window.QMessageBox.StandardButton.Cancel
    window.document.apply(window.document.motion.with_settings(
        window.document.motion.settings.updated(a_rate=0.3)), "edit")
    motion = window.document.motion
    target = tmp_path / "take.json"
    assert window.save_to(target)
    qtbot.waitUntil(lambda: bool(threads))
    QTimer.singleShot(0, release.set)  # runs in the close's wait for the save
    assert window.close()
    assert load_motion_json(target) == motion
    assert asked == []  # saved before the unsaved-changes question: nothing to ask
    assert not window.document.is_modified()


def test_bvh_import_runs_off_the_gui_thread(make_window, qtbot, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio.menus import mocap_actions
    from engine.capture.key_extraction import KeySpec

    window = make_window()
    actions = mocap_actions.install(window)
    held, release, threads = _blocked(mocap_actions.read_motion)
    monkeypatch.setattr(mocap_actions, "read_motion", held)
    before = window.document.motion
    assert actions.import_path(cmu_bvh, KeySpec("every", 20))
    qtbot.waitUntil(lambda: bool(threads))
    assert threads[0] != threading.main_thread().name and window.document.motion is before
    with qtbot.waitSignal(window.document.replaced, timeout=30000):
        release.set()
    assert len(window.document.motion.skeleton) == 31 and window.document.path == cmu_bvh.resolve()


def test_a_failing_import_leaves_the_document(make_window, qtbot, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from app.studio.menus import mocap_actions
    from engine.capture.key_extraction import KeySpec

    window = make_window()
    actions = mocap_actions.install(window)
    before = window.document.motion
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n", encoding="utf-8")
    assert actions.import_path(bad, KeySpec("auto"))
    qtbot.waitUntil(lambda: bool(window.errors), timeout=10000)
    assert "bad.bvh" in window.errors[0] and window.document.motion is before


def test_rekey_runs_off_the_gui_thread_as_one_undo_step(make_window, qtbot, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio.menus import mocap_actions
    from engine.capture import keying
    from engine.capture.key_extraction import KeySpec

    window = make_window()
    actions = mocap_actions.install(window)
    assert actions.import_path(cmu_bvh, KeySpec("every", 40), wait=True)
    document = window.document
    before, steps = document.motion, document.undo_stack.count()
    held, release, threads = _blocked(keying.rekey)
    monkeypatch.setattr(keying, "rekey", held)
    assert window.capture_menu.rekey(KeySpec("every", 20))
    qtbot.waitUntil(lambda: bool(threads))
    assert threads[0] != threading.main_thread().name and document.motion is before
    release.set()
    qtbot.waitUntil(lambda: document.undo_stack.count() == steps + 1, timeout=30000)
    assert len(document.motion.rotations[("Hips", "z")]) > len(before.rotations[("Hips", "z")])
    document.undo_stack.undo()
    assert document.motion is before


def test_a_worker_error_of_any_kind_is_shown(window, qtbot, monkeypatch: pytest.MonkeyPatch) -> None:  # type: ignore[no-untyped-def]
    def broken(_path: Path) -> None:
        raise MotionFileError("x.json", "line 1", "not valid JSON")

    monkeypatch.setattr(main_window, "read_motion_file", broken)
    before = window.document.motion
    assert window.open_path(Path("x.json"), wait=True) is False
    assert window.errors and "x.json" in window.errors[0] and window.document.motion is before


def test_the_streamed_save_writes_the_bytes_of_save_motion_json(tmp_path: Path, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio import io_worker
    from engine.formats.io import load_motion
    from engine.formats.motion_json import save_motion_json

    monkeypatch.setattr(io_worker, "SAVE_BATCH_BYTES", 1000)  # many batches, the last one short
    for motion, name in ((load_motion(cmu_bvh, keys="every:40"), "take"), (load_demo("punch"), None)):
        streamed, whole = tmp_path / "streamed.json", tmp_path / "whole.json"
        io_worker.write_motion_file(motion, streamed, name=name)
        save_motion_json(motion, whole, name=name)
        assert streamed.read_bytes() == whole.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["streamed.json", "whole.json"]


def test_a_long_open_shows_progress_and_the_new_document_keeps_the_worker_s_emphasis(  # type: ignore[no-untyped-def]
        window, qtbot, monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio import io_worker

    monkeypatch.setattr(io_worker, "PROGRESS_DELAY_MS", 0)
    held, release, threads = _blocked(main_window.read_motion_file)
    monkeypatch.setattr(main_window, "read_motion_file", held)
    assert window.open_path(demo_path("punch"))
    qtbot.waitUntil(lambda: window.findChild(main_window.QWidget, "io_progress") is not None, timeout=10000)
    assert window.findChild(main_window.QWidget, "io_progress").isVisible()
    with qtbot.waitSignal(window.document.replaced, timeout=10000):
        release.set()
    session = window.document.session
    assert threads[0] != threading.main_thread().name
    # The emphasis was computed on the worker, with the motion: the document took it as it was.
    assert session.result is not None and session.result.motion is window.document.motion
    assert window.document.result() is session.result
    qtbot.waitUntil(lambda: window.findChild(main_window.QWidget, "io_progress") is None, timeout=10000)


def test_the_first_task_freezes_the_objects_alive_then_once(  # type: ignore[no-untyped-def]
        window, qtbot, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(io_worker, "_frozen", [])
    gc.unfreeze()
    assert gc.get_freeze_count() == 0
    assert window.open_path(demo_path("punch"), wait=True)
    frozen = gc.get_freeze_count()
    assert frozen > 0  # the studio's objects: the collector's full passes skip them
    assert window.open_path(demo_path("punch"), wait=True)
    assert gc.get_freeze_count() <= frozen  # not frozen again: later objects are collected as ever
