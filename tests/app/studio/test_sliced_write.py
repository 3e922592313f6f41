"""Files written in short steps on the GUI thread (app/studio/sliced_write.py), and the
recovery writer that uses them: bounded work a slice, atomic, a failed or killed writer
leaves the previous file."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest

from app.studio import sliced_write
from app.studio.sliced_write import SlicedWrite
from engine.formats.files import stale_temporaries_in
from engine.formats.motion_json import document_text, load_motion_json, motion_to_document
from tests.app.capture_motion import captured_jump

ROOT = Path(__file__).resolve().parents[3]


def _chunks(count: int, size: int = 1000, fail_at: int | None = None) -> Iterator[bytes]:
    for i in range(count):
        if i == fail_at:
            raise ValueError("no more")
        yield bytes([65 + i % 26]) * size


def _parts(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if p.name.endswith(".part")]


def test_the_target_is_replaced_only_once_whole(tmp_path: Path) -> None:
    target = tmp_path / "out.bin"
    target.write_bytes(b"previous")
    write = SlicedWrite(target, _chunks(50))
    for _ in range(20):
        assert not write.step(0.0)  # one chunk a step
    assert write.chunks_drawn == 20 and target.read_bytes() == b"previous"
    write.finish()
    assert write.error is None and not write.running()
    assert target.read_bytes() == b"".join(_chunks(50)) and _parts(tmp_path) == []


def test_a_failing_step_or_an_abort_leaves_the_previous_file(tmp_path: Path) -> None:
    target = tmp_path / "out.bin"
    target.write_bytes(b"previous")
    failing = SlicedWrite(target, _chunks(50, fail_at=30))
    failing.finish()
    assert isinstance(failing.error, ValueError) and target.read_bytes() == b"previous"
    aborted = SlicedWrite(target, _chunks(50))
    aborted.step(0.0)
    aborted.abort()
    assert isinstance(aborted.error, sliced_write.AbortedError) and target.read_bytes() == b"previous"
    assert _parts(tmp_path) == []


def test_a_failing_disk_ends_the_write_with_its_error(tmp_path: Path) -> None:
    target = tmp_path / "missing-folder" / "out.bin"
    write = SlicedWrite(target, _chunks(5000))
    write.finish()  # does not wait for an I/O thread that is gone
    assert isinstance(write.error, OSError) and not target.exists()


def test_the_queue_to_the_disk_is_bounded(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """While the I/O thread is behind, the slices draw nothing (memory stays bounded)."""
    import threading

    gate = threading.Event()
    monkeypatch.setattr(sliced_write, "BATCH_BYTES", 1000)
    monkeypatch.setattr(sliced_write, "MAX_IN_FLIGHT_BYTES", 5000)
    write = SlicedWrite(tmp_path / "out.bin", _chunks(100), before=lambda: gate.wait(30) and None)
    for _ in range(10):
        write.step(0.0)
    assert write.chunks_drawn == 6 and write.waiting()  # 6 batches of 1000 bytes queued, then it waits
    gate.set()
    write.finish()
    assert (tmp_path / "out.bin").stat().st_size == 100 * 1000


def test_a_killed_writer_leaves_the_previous_file_and_a_stale_temporary(tmp_path: Path) -> None:
    target = tmp_path / "out.bin"
    target.write_bytes(b"previous")
    script = textwrap.dedent(f"""
        import os, signal, time
        from pathlib import Path
        from app.studio.sliced_write import SlicedWrite
        def chunks():
            for _ in range(1000):
                yield b"x" * 100000
        write = SlicedWrite(Path({str(target)!r}), chunks())
        for _ in range(300):
            write.step(0.0)
        while write._written < 10 * 100000:  # some of it is in the temporary file
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env, timeout=60)
    assert done.returncode == -signal.SIGKILL
    assert target.read_bytes() == b"previous"
    left = _parts(tmp_path)
    assert len(left) == 1 and left[0].stat().st_size > 0
    assert stale_temporaries_in(tmp_path) == left  # its writer is dead: the next start removes it


def test_the_recovery_writer_does_one_bounded_step_a_slice(qtbot, make_window) -> None:  # type: ignore[no-untyped-def]
    """The GUI thread's part of a recovery write: each slice draws at most one step when
    its share is 0, and the steps together make the whole motion file."""
    window = make_window()
    recovery = window.recovery
    recovery.slice_seconds = 0.0
    window.document.replace(captured_jump(), None, "jump")
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(t_rate=0.7)), "Set t_rate")
    recovery.write_soon()
    job = recovery._job[0]
    drawn = [job.chunks_drawn]
    while not job.drawn:
        recovery._slice()
        drawn.append(job.chunks_drawn)
    assert max(b - a for a, b in zip(drawn, drawn[1:], strict=False)) == 1 and len(drawn) > 100
    recovery.wait()
    expected = document_text(motion_to_document(window.document.motion, "jump")).encode("utf-8")
    assert recovery.path.read_bytes() == expected
    assert load_motion_json(recovery.path) == window.document.motion


def test_write_now_finishes_a_write_in_progress_then_writes_the_latest(  # type: ignore[no-untyped-def]
        qtbot, make_window) -> None:
    window = make_window()
    recovery = window.recovery
    recovery.slice_seconds = 0.0
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(a_rate=0.9)), "Set a_rate")
    recovery.write_soon()
    assert recovery.writing()
    later = window.document.motion.with_settings(window.document.motion.settings.updated(a_rate=0.3))
    window.document.apply(later, "Set a_rate")
    assert recovery.write_now() and not recovery.writing()
    assert load_motion_json(recovery.path) == window.document.motion
    assert _parts(recovery.folder) == []


def test_a_later_write_copies_the_capture_section_from_the_file(  # type: ignore[no-untyped-def]
        qtbot, make_window) -> None:
    """The capture is immutable: once in the recovery file, its section is copied from there
    by the I/O thread (not encoded again), and the file is still exactly the motion file;
    a new capture, or a file changed behind the writer's back, is encoded afresh."""
    window = make_window()
    recovery = window.recovery
    document = window.document
    document.replace(captured_jump(), None, "jump")

    def edit_and_write(a_rate: float) -> SlicedWrite:
        settings = document.motion.settings.updated(a_rate=a_rate)
        document.apply(document.motion.with_settings(settings), "a_rate")
        recovery.write_soon()
        job = recovery._job[0]
        recovery.wait()
        expected = document_text(motion_to_document(document.motion, "jump")).encode("utf-8")
        assert recovery.path.read_bytes() == expected
        return job

    assert edit_and_write(0.9).copied == 0  # the first write encodes the capture
    second = edit_and_write(0.8)
    assert second.copied > 0.5 * recovery.path.stat().st_size  # the arrays: most of the file
    assert edit_and_write(0.7).copied == second.copied
    os.utime(recovery.path, ns=(1, 1))  # changed behind its back: made again
    assert edit_and_write(0.6).copied == 0
    assert edit_and_write(0.5).copied > 0
    document.replace(captured_jump(contacts=False), None, "jump")  # another capture
    assert edit_and_write(0.4).copied == 0


def test_no_slice_runs_while_a_gesture_is_open(qtbot, make_window) -> None:  # type: ignore[no-untyped-def]
    """A drag's or a live slider's steps keep the event loop: a write waits for the gesture's
    end, and a write in progress takes no slice meanwhile."""
    window = make_window()
    recovery = window.recovery
    recovery.slice_seconds = 0.0
    document = window.document
    document.replace(captured_jump(), None, "jump")
    document.apply(document.motion.with_settings(document.motion.settings.updated(a_rate=0.9)), "a_rate")
    recovery.write_soon()
    job = recovery._job[0]
    document.begin_gesture()
    drawn = job.chunks_drawn
    for _ in range(20):
        recovery._slice()
    assert job.chunks_drawn == drawn and not job.drawn
    document.end_gesture("nothing")
    recovery._slice()
    assert job.chunks_drawn == drawn + 1
    recovery.wait()
    document.begin_gesture()
    document.preview(document.motion.with_settings(document.motion.settings.updated(a_rate=0.2)))
    recovery.write_soon()
    assert not recovery.writing() and recovery.timer.isActive()  # postponed
    document.end_gesture("Set a_rate")
    qtbot.waitUntil(lambda: not recovery.writing() and load_motion_json(recovery.path).settings.a_rate == 0.2,
                    timeout=10000)
