"""While a task runs the interpreter switches threads every WORKER_SWITCH_INTERVAL (the GUI
thread waits less for the lock after each call into Qt); the interval is restored when the
last task is done, also after a failure. A save that pauses between chunks writes the same
bytes."""

from __future__ import annotations

import sys
import threading
from pathlib import Path

import pytest

from app.studio import io_worker
from engine.demos import load_demo
from engine.formats.motion_json import save_motion_json


def test_the_switch_interval_is_short_while_tasks_run_and_restored_after(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    before = sys.getswitchinterval()
    release = threading.Event()
    seen: list[float] = []

    def work() -> int:
        seen.append(sys.getswitchinterval())
        release.wait(30.0)
        return 1

    def fail() -> int:
        seen.append(sys.getswitchinterval())
        raise ValueError("no")

    done: list[object] = []
    runner = io_worker.io_runner(window)
    runner.run("one", work, done.append, done.append)
    runner.run("two", fail, done.append, done.append, kind="other")
    qtbot.waitUntil(lambda: len(seen) == 2 and len(done) == 1)  # the failing one is delivered
    assert seen == [pytest.approx(io_worker.WORKER_SWITCH_INTERVAL)] * 2
    assert sys.getswitchinterval() == pytest.approx(io_worker.WORKER_SWITCH_INTERVAL)  # one still runs
    release.set()
    qtbot.waitUntil(lambda: not runner.busy())
    assert sys.getswitchinterval() == pytest.approx(before)


def test_a_paced_save_writes_the_same_bytes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(io_worker, "SAVE_STEP_SECONDS", 0.0)  # a pause after every chunk
    motion = load_demo("jump")
    io_worker.write_motion_file(motion, tmp_path / "paced.json", name="jump")
    save_motion_json(motion, tmp_path / "whole.json", name="jump")
    assert (tmp_path / "paced.json").read_bytes() == (tmp_path / "whole.json").read_bytes()
