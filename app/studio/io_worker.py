"""Heavy file work off the GUI thread: opening, importing, saving and re-keying.

Reading a six-minute capture, writing its motion file or re-keying it takes seconds;
on the GUI thread the window would freeze. :class:`IoRunner` runs such work on a worker
thread instead. Motions are immutable, so the worker gets a snapshot (the motion, a path)
and never touches the document or a widget; its result comes back by a signal and is
applied on the GUI thread by the caller's ``done`` function, its error (the work raised)
by ``failed``: a failed read never touches the open document. Work running longer than
:data:`PROGRESS_DELAY_MS` shows a progress dialog that does not block the window, which
keeps repainting and accepting input throughout.

:meth:`IoRunner.wait` waits for every running task (an event loop runs meanwhile, so the
window repaints and the results are applied): the window's close waits for a running save,
so it is finished before the process exits. Each window has one runner,
:func:`io_runner`.
"""

from __future__ import annotations

import gc
import logging
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from PySide6.QtCore import QEventLoop, QObject, Qt, QTimer, Signal
from PySide6.QtWidgets import QProgressDialog, QWidget

from engine.model.motion import Motion

log = logging.getLogger(__name__)

#: A save writes the file's chunks joined in batches of about this many bytes.
SAVE_BATCH_BYTES = 1 << 20

#: Work that takes longer than this shows a progress dialog.
PROGRESS_DELAY_MS = 500

#: The interpreter's thread switch interval while a task runs (seconds; Python's default is
#: 5 ms). The GUI thread takes the interpreter lock back after every call into Qt that released
#: it; with a worker running Python it waited up to the interval each time, and an event-loop
#: turn that needs the lock a few times (a timer, a repaint) stalled by several intervals.
WORKER_SWITCH_INTERVAL = 0.0005

#: A save's writer sleeps :data:`SAVE_PAUSE_SECONDS` after each :data:`SAVE_STEP_SECONDS` of
#: making chunks: numpy releases the interpreter lock for an instant in every array copy of
#: 500 items or more, so the writer let go of the lock and took it back many times a
#: millisecond; every such hand-back restarts the waiting GUI thread's switch interval, and it
#: waited tens of milliseconds (faulthandler dumps of the worker at the GUI's gaps: in
#: ``motion_stream._chunks``, the key lists). A sleep lets go of the lock long enough for the
#: waiting thread to take it.
SAVE_STEP_SECONDS = 0.002
SAVE_PAUSE_SECONDS = 0.0002

_frozen: list[bool] = []
#: The switch interval before the first running task changed it (empty when none runs).
_switch_before: list[float] = []


def _tasks_started() -> None:
    if not _switch_before:
        _switch_before.append(sys.getswitchinterval())
        sys.setswitchinterval(min(WORKER_SWITCH_INTERVAL, _switch_before[0]))


def _tasks_ended() -> None:
    if _switch_before:
        sys.setswitchinterval(_switch_before.pop())


def freeze_startup_objects() -> None:
    """Once per process (the first task): move every object alive into the collector's
    permanent generation (:func:`gc.freeze`). The studio's own objects (modules, widgets, the
    first document) live as long as the process; left in the collector's oldest generation,
    every full pass walked them all, 10-30 ms holding the interpreter lock, and the
    allocations of a worker's reading or re-keying set such passes off on the GUI thread
    while it waited. Objects made later are collected as before; reference counting frees
    frozen ones as ever (only a reference cycle among them stays)."""
    if not _frozen:
        _frozen.append(True)
        gc.freeze()


@dataclass
class _Task:
    label: str
    kind: str
    done: Callable[[Any], None]
    failed: Callable[[BaseException], None]
    thread: threading.Thread | None = None
    dialog: QProgressDialog | None = None
    finished: bool = False
    outcome: list[Any] = field(default_factory=list)


class IoRunner(QObject):
    """Runs work on worker threads for one window (see the module docstring).

    ``finished`` is emitted (on the GUI thread) after each task's ``done`` or ``failed``
    ran, with the task's kind.
    """

    finished = Signal(str)
    #: (the task, its result or None, its error or None): from the worker, delivered on
    #: the GUI thread.
    _delivered = Signal(object, object, object)

    def __init__(self, parent: QWidget) -> None:
        super().__init__(parent)
        self.window = parent
        self._tasks: list[_Task] = []
        self._delivered.connect(self._deliver)

    def run(self, label: str, work: Callable[[], Any], done: Callable[[Any], None],
            failed: Callable[[BaseException], None], kind: str = "read") -> None:
        """Run ``work()`` on a worker thread; then ``done(result)`` or ``failed(error)`` on the
        GUI thread. ``work`` must not touch Qt objects or the document (hand it a snapshot).
        ``label`` is the progress dialog's text; ``kind`` groups tasks (:meth:`busy`)."""
        task = _Task(label, kind, done, failed)
        freeze_startup_objects()
        _tasks_started()

        def body() -> None:
            try:
                result = work()
            except BaseException as exc:  # every error goes to failed(): never a silent worker death
                self._delivered.emit(task, None, exc)
            else:
                self._delivered.emit(task, result, None)

        # A save is not a daemon: the interpreter waits for it rather than cut a write short.
        task.thread = threading.Thread(target=body, name=f"studio-{kind}", daemon=kind != "save")
        self._tasks.append(task)
        QTimer.singleShot(PROGRESS_DELAY_MS, lambda: self._show_progress(task))
        task.thread.start()

    def busy(self, kind: str | None = None) -> bool:
        """Whether a task (of ``kind``, when given) is running or its result not yet applied."""
        return any(not t.finished and (kind is None or t.kind == kind) for t in self._tasks)

    def labels(self) -> list[str]:
        """The labels of the tasks running."""
        return [t.label for t in self._tasks if not t.finished]

    def wait(self, kind: str | None = None) -> None:
        """Return once no task (of ``kind``) is running and their results were applied; the
        event loop runs meanwhile (the window repaints; input to it waits, a progress dialog
        over it after :data:`PROGRESS_DELAY_MS`)."""
        if not self.busy(kind):
            return
        loop = QEventLoop()

        def check(_kind: str = "") -> None:
            if not self.busy(kind):
                loop.quit()

        self.finished.connect(check)
        for task in self._tasks:
            if not task.finished and task.dialog is None:
                # While waiting the window takes no input: nothing starts beside the work waited for.
                QTimer.singleShot(PROGRESS_DELAY_MS, lambda task=task: self._show_progress(
                    task, Qt.WindowModality.WindowModal))
        QTimer.singleShot(0, check)
        loop.exec(QEventLoop.ProcessEventsFlag.ExcludeUserInputEvents)
        self.finished.disconnect(check)

    def _show_progress(self, task: _Task, modality: Qt.WindowModality = Qt.WindowModality.NonModal) -> None:
        if task.finished or task.dialog is not None:
            return
        dialog = QProgressDialog(task.label, "", 0, 0, self.window)
        dialog.setObjectName("io_progress")
        dialog.setWindowTitle("Working")
        dialog.setCancelButton(None)  # the work cannot be cut short safely
        dialog.setWindowModality(modality)
        dialog.setMinimumDuration(0)
        dialog.show()
        task.dialog = dialog

    def _deliver(self, task: _Task, result: Any, error: BaseException | None) -> None:
        if task.thread is not None:
            task.thread.join()
        if task.dialog is not None:
            task.dialog.close()
            task.dialog.deleteLater()
            task.dialog = None
        try:
            if error is None:
                task.done(result)
            else:
                if not isinstance(error, Exception):
                    log.error("%s stopped: %r", task.label, error)
                task.failed(error)
        finally:
            task.finished = True
            self._tasks.remove(task)
            if not self._tasks:
                _tasks_ended()
            self.finished.emit(task.kind)


def write_motion_file(motion: Motion, path: Path, name: str | None = None) -> None:
    """Write ``motion``'s file to ``path`` atomically, the bytes
    :func:`engine.formats.motion_json.save_motion_json` writes, for a worker thread: made by
    :func:`engine.formats.motion_stream.motion_file_chunks` (each chunk a short step), so no
    single call holds the interpreter lock for long (the whole document's ``json.dumps`` and
    the capture's base64 held it for tens of milliseconds at a time, and the window waited),
    and the writer pauses briefly every :data:`SAVE_STEP_SECONDS` (:data:`SAVE_PAUSE_SECONDS`)."""
    from engine.formats.files import write_atomic
    from engine.formats.motion_json import check_writable
    from engine.formats.motion_stream import motion_file_chunks

    check_writable(motion)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as out:
            batch: list[bytes] = []
            size = 0
            pause_at = time.perf_counter() + SAVE_STEP_SECONDS
            for chunk in motion_file_chunks(motion, name):
                batch.append(chunk)
                size += len(chunk)
                if time.perf_counter() >= pause_at:
                    time.sleep(SAVE_PAUSE_SECONDS)  # the GUI thread takes the lock meanwhile
                    pause_at = time.perf_counter() + SAVE_STEP_SECONDS
                if size >= SAVE_BATCH_BYTES:
                    out.write(b"".join(batch))
                    batch, size = [], 0
            out.write(b"".join(batch))

    write_atomic(path, write)


def io_runner(window: Any) -> IoRunner:
    """``window``'s runner (made on first use, as ``window.io``)."""
    runner = getattr(window, "io", None)
    if not isinstance(runner, IoRunner):
        runner = IoRunner(window)
        window.io = runner
    return runner
