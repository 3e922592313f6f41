"""Crash recovery: a killed studio's unsaved edits come back on the next start; the
recovery file is a normal motion file, removed by a save, by undoing to the saved
state and by a clean close; the dialog opens, discards or keeps."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from PySide6.QtCore import Qt

from app.cli.main import main as cli_main
from app.studio.recovery import RecoveryDialog, orphaned_documents
from engine.formats.capture_json import captures_equal
from engine.formats.motion_json import load_motion_json, save_motion_json
from tests.app.capture_motion import captured_jump

ROOT = Path(__file__).resolve().parents[3]


def _recovery_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.json")) if folder.is_dir() else []


def test_a_killed_studio_is_offered_and_restored_on_the_next_start(  # type: ignore[no-untyped-def]
        qtbot, make_window, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-m", "tests.app.recovery_child", str(tmp_path)], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == -signal.SIGKILL, done.stderr
    expected = load_motion_json(tmp_path / "expected.json")
    folder = tmp_path / "recovery"
    found = orphaned_documents(folder)
    assert len(found) == 1 and found[0].original == (tmp_path / "jump.json").resolve()
    # The recovery file is a motion file the command-line tools read.
    assert load_motion_json(found[0].motion_path) == expected

    monkeypatch.setenv("EMPHASIS_STUDIO_RECOVERY", str(folder))
    window = make_window()
    offered = []

    def choose(documents):  # type: ignore[no-untyped-def]
        offered.append(list(documents))
        return ("open", documents[0])

    window.choose_recovery = choose
    assert window.offer_recovery()
    assert [d.motion_path for d in offered[0]] == [found[0].motion_path]
    document = window.document
    assert document.motion == expected and captures_equal(document.motion.capture, expected.capture)
    assert document.motion.capture is not None
    assert document.motion.settings.a_rate == 0.8 and not document.motion.settings.turn
    assert document.is_modified() and document.path == (tmp_path / "jump.json").resolve()
    assert window.windowTitle().startswith("jump.json[*]") and window.isWindowModified()
    # The dead session's file is gone; this session keeps its own, which no one else is offered.
    assert not found[0].motion_path.exists()
    assert [p.name for p in _recovery_files(folder)] == [window.recovery.path.name]
    assert orphaned_documents(folder) == []
    # Saving writes the document's own file and removes the recovery file.
    assert window.save(wait=True)
    assert _recovery_files(folder) == []
    assert load_motion_json(tmp_path / "jump.json") == expected


def test_every_change_is_in_the_recovery_file_until_saved_or_closed(  # type: ignore[no-untyped-def]
        qtbot, make_window, recovery_folder: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    window = make_window()
    recovery = window.recovery
    assert recovery.folder == recovery_folder and not recovery.path.exists()
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(a_rate=0.9)), "Set a_rate")
    qtbot.waitUntil(recovery.path.exists, timeout=5000)
    assert load_motion_json(recovery.path) == window.document.motion
    assert cli_main(["keys", str(recovery.path)]) == 0  # `emphasis keys` reads it
    capsys.readouterr()
    info = json.loads(recovery.path.with_suffix(".info").read_text(encoding="utf-8"))
    assert info["name"] == "arch-and-spread" and info["path"] is None
    # A live session's file is not offered to another studio.
    assert orphaned_documents(recovery_folder) == []
    # Undo back to the opened state: nothing unsaved, nothing to recover.
    window.document.undo_stack.undo()
    assert not recovery.path.exists()
    window.document.undo_stack.redo()
    qtbot.waitUntil(recovery.path.exists, timeout=5000)
    # A later change is written too (one write per delay however many changes).
    window.emphasis_panel.switches["reaction"].click()
    qtbot.waitUntil(lambda: not load_motion_json(recovery.path).settings.reaction, timeout=5000)
    assert window.save_to(tmp_path / "saved.json", wait=True)
    assert not recovery.path.exists()
    window.emphasis_panel.switches["reaction"].click()
    qtbot.waitUntil(recovery.path.exists, timeout=5000)
    window.close()  # a clean close (make_window discards the changes)
    assert _recovery_files(recovery_folder) == []
    assert not (recovery_folder / f"{recovery.session}.lock").exists()


def test_a_capture_keeps_its_dense_data_in_the_recovery_file(  # type: ignore[no-untyped-def]
        qtbot, make_window) -> None:
    window = make_window()
    window.document.replace(captured_jump(), None, "jump")
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(t_rate=0.7)), "Set t_rate")
    assert window.recovery.write_now()
    again = load_motion_json(window.recovery.path)
    assert again == window.document.motion and captures_equal(again.capture, motion.capture)


def _orphan(folder: Path, name: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.json"
    save_motion_json(captured_jump(), path)
    path.with_suffix(".info").write_text(json.dumps({"path": None, "name": name, "saved_at": 1.0e9}))
    return path


def test_the_dialog_opens_discards_or_keeps(qtbot, recovery_folder: Path) -> None:  # type: ignore[no-untyped-def]
    first, second = _orphan(recovery_folder, "one"), _orphan(recovery_folder, "two")
    documents = orphaned_documents(recovery_folder)
    assert {d.motion_path for d in documents} == {first, second}
    dialog = RecoveryDialog(documents)
    qtbot.addWidget(dialog)
    assert dialog.list.count() == 2 and "unsaved changes of 2001-09-09" in dialog.list.item(0).text()
    dialog.list.setCurrentRow(0)
    dialog.list.item(0).setSelected(True)
    discarded = dialog.documents[0].motion_path
    qtbot.mouseClick(dialog.discard_button, Qt.MouseButton.LeftButton)
    assert not discarded.exists() and not discarded.with_suffix(".info").exists()
    assert dialog.list.count() == 1
    qtbot.mouseClick(dialog.keep_button, Qt.MouseButton.LeftButton)
    assert dialog.choice == ("keep", None)
    kept = orphaned_documents(recovery_folder)  # kept for later: offered again
    assert len(kept) == 1 and kept[0].motion_path.exists()
    dialog = RecoveryDialog(kept)
    qtbot.addWidget(dialog)
    qtbot.mouseClick(dialog.open_button, Qt.MouseButton.LeftButton)
    assert dialog.choice == ("open", kept[0])


def test_an_unreadable_recovery_file_is_reported_and_kept(  # type: ignore[no-untyped-def]
        make_window, recovery_folder: Path) -> None:
    path = _orphan(recovery_folder, "broken")
    path.write_text('{"format": "emphasis-motion", "version": 1, "objects": []}', encoding="utf-8")
    window = make_window()
    before = window.document.motion
    window.choose_recovery = lambda documents: ("open", documents[0])
    assert not window.offer_recovery()
    assert window.errors and str(path) in window.errors[0] and "objects" in window.errors[0]
    assert window.document.motion is before and path.exists()


def test_the_window_keeps_running_while_the_recovery_file_is_written(  # type: ignore[no-untyped-def]
        qtbot, make_window) -> None:
    window = make_window()
    recovery = window.recovery
    recovery.slice_seconds = 0.0  # one step of the write a slice: the write spans many events
    window.document.replace(captured_jump(), None, "jump")
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(t_rate=0.7)), "Set t_rate")
    recovery.write_soon()
    # The write is under way in slices between events: a timer fires and an edit is
    # applied while it is in progress, and the recovery file is not there until it is whole.
    assert recovery.writing() and not recovery.path.exists()
    seen: list[bool] = []
    from PySide6.QtCore import QTimer

    QTimer.singleShot(0, lambda: seen.append(recovery.writing()))
    qtbot.waitUntil(lambda: seen == [True], timeout=5000)
    later = window.document.motion.with_settings(window.document.motion.settings.updated(a_rate=0.2))
    window.document.apply(later, "Set a_rate")
    # The change made during the write is written by the next one.
    qtbot.waitUntil(lambda: recovery.path.exists() and not recovery.writing()
                    and load_motion_json(recovery.path).settings.a_rate == 0.2, timeout=20000)
    assert captures_equal(load_motion_json(recovery.path).capture, motion.capture)


def test_a_save_during_a_recovery_write_leaves_no_recovery_file(  # type: ignore[no-untyped-def]
        qtbot, make_window, tmp_path: Path) -> None:
    window = make_window()
    recovery = window.recovery
    recovery.slice_seconds = 0.0
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(a_rate=0.9)), "Set a_rate")
    recovery.write_soon()
    assert recovery.writing()
    assert window.save_to(tmp_path / "saved.json", wait=True)  # the save aborts the write
    assert not recovery.writing()
    qtbot.wait(50)
    assert _recovery_files(recovery.folder) == []
    assert not [p for p in recovery.folder.iterdir() if p.name.endswith(".part")]
    window.close()
    assert not (recovery.folder / f"{recovery.session}.lock").exists()


def test_temporary_files_of_dead_writers_are_removed_at_start_up(  # type: ignore[no-untyped-def]
        make_window, recovery_folder: Path) -> None:
    from app.studio.recovery import tidy_folder

    recovery_folder.mkdir(parents=True, exist_ok=True)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True).stdout.strip()  # a PID that has exited
    left = recovery_folder / f".20261222-000000-{dead}-abcdef.json.{dead}-0123abcd.part"
    left.write_text("half a recovery file")
    own = recovery_folder / f".mine.json.{os.getpid()}-0123abcd.part"  # a live writer's: kept
    own.write_text("being written")
    kept = _orphan(recovery_folder, "older")
    window = make_window()
    assert not left.exists() and own.exists() and kept.exists()
    assert orphaned_documents(recovery_folder)[0].motion_path == kept
    # Over the size cap, the oldest dead sessions' documents go first; a live one's never.
    newer = _orphan(recovery_folder, "newer")
    os.utime(kept, (1.0e9, 1.0e9))
    import json as _json

    kept.with_suffix(".info").write_text(_json.dumps({"path": None, "name": "older", "saved_at": 1.0e9}))
    newer.with_suffix(".info").write_text(_json.dumps({"path": None, "name": "newer", "saved_at": 2.0e9}))
    size = sum(p.stat().st_size for p in recovery_folder.iterdir() if p.is_file())
    removed = tidy_folder(recovery_folder, cap=size - 1)
    assert kept in removed and not kept.exists() and newer.exists() and own.exists()
    window.close()
    own.unlink()
