"""Crash recovery: the open document's unsaved state is kept in a recovery file.

While the document has unsaved changes, :class:`RecoveryWriter` writes its motion
within :data:`WRITE_DELAY_MS` of each change (at most one write per delay, however
many changes arrive), in time slices of a few milliseconds between the window's events
(its disk work on an I/O thread), to ``<folder>/<session>.json``: a normal
motion file (``docs/file-format.md``, version 4 with the capture's dense data when there
is one), written atomically (``engine.formats.motion_json.write_atomic``). Beside it,
``<session>.info`` (JSON) records the document's file and name, and
``<session>.lock`` (a ``QLockFile``) says the session is alive. A save, undoing
back to the saved state, a new or opened document and a clean close remove the
recovery file.

On the next start :func:`orphaned_documents` lists the recovery files whose
session is gone (its lock is free: the process died); the studio offers them
(open, discard, keep for later). The folder is the platform's application-data
location (``QStandardPaths.AppDataLocation``) plus ``recovery/``, or
``$EMPHASIS_STUDIO_RECOVERY`` when set (tests).
"""

from __future__ import annotations

import json
import logging
import os
import secrets
import time
import weakref
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from PySide6.QtCore import QLockFile, QObject, QStandardPaths, QTimer, Signal
from PySide6.QtWidgets import (
    QAbstractItemView,
    QDialog,
    QDialogButtonBox,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QVBoxLayout,
    QWidget,
)

from app.studio.document import Document
from app.studio.sliced_write import PAUSE_MS, SLICE_SECONDS, CopyFrom, SlicedWrite, file_identity
from engine.errors import EmphasisError
from engine.formats.files import stale_temporaries_in
from engine.formats.motion_json import write_atomic
from engine.formats.motion_stream import CaptureSection, motion_file_chunks, motion_file_parts
from engine.model.motion import Capture, Motion

log = logging.getLogger(__name__)

#: Environment variable naming another recovery folder (tests, several installations).
FOLDER_VARIABLE = "EMPHASIS_STUDIO_RECOVERY"
#: A change is in the recovery file at most this long after it (plus the write).
WRITE_DELAY_MS = 1000
#: While a gesture (a drag, a live slider) is open, a write in progress looks again this
#: often instead of taking slices between the gesture's steps.
GESTURE_PAUSE_MS = 50
#: The recovery folder's size cap: beyond it, the oldest documents of dead sessions are
#: pruned (after every temporary file of a dead writer, which is never anyone's work).
FOLDER_CAP_BYTES = 1 << 30


def recovery_folder() -> Path:
    """Where recovery files live: ``$EMPHASIS_STUDIO_RECOVERY``, else the application-data
    location's ``recovery/`` (on Linux ``~/.local/share/EmphasisStudio/Emphasis Studio/recovery``)."""
    override = os.environ.get(FOLDER_VARIABLE)
    if override:
        return Path(override)
    base = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    if not base:
        base = str(Path.home() / ".local" / "share" / "EmphasisStudio")
    return Path(base) / "recovery"


def _lock(path: Path) -> QLockFile:
    lock = QLockFile(str(path))
    lock.setStaleLockTime(0)  # only a dead owner makes a lock stale, never its age
    return lock


@dataclass(frozen=True)
class RecoveredDocument:
    """A recovery file left by a studio that did not close cleanly."""

    motion_path: Path
    #: The document's own file when it had one (Save writes there), else None.
    original: Path | None
    name: str | None
    saved_at: float

    @property
    def session(self) -> str:
        return self.motion_path.stem

    def label(self) -> str:
        """How the list shows it: the document, its file and when it was written."""
        what = self.original.name if self.original else (self.name or "untitled")
        where = f" ({self.original})" if self.original else ""
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(self.saved_at))
        return f"{what}{where}, unsaved changes of {when}"

    def discard(self) -> None:
        """Delete the recovery file and its notes."""
        for path in (self.motion_path, self.motion_path.with_suffix(".info")):
            path.unlink(missing_ok=True)


def _read_info(path: Path) -> dict[str, Any]:
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return info if isinstance(info, dict) else {}


def tidy_folder(folder: Path | None = None, cap: int = FOLDER_CAP_BYTES) -> list[Path]:
    """Remove what dead sessions left in the recovery folder; returns the files removed.

    Every temporary file whose writer is gone (``.NAME.PID-XXXXXXXX.part``, a write cut
    short by a kill) goes; then, while the folder holds more than ``cap`` bytes, the
    oldest recovery documents of dead sessions (unlocked), with their notes. A running
    studio's files are never touched.
    """
    folder = recovery_folder() if folder is None else folder
    removed = []
    for path in stale_temporaries_in(folder):
        try:
            path.unlink()
            removed.append(path)
        except OSError as exc:
            log.warning("cannot remove %s: %s", path, exc)

    def size() -> int:
        total = 0
        for entry in folder.glob("*"):
            try:
                total += entry.stat().st_size if entry.is_file() else 0
            except OSError:
                pass
        return total

    if size() <= cap:
        return removed
    for document in sorted(orphaned_documents(folder), key=lambda d: d.saved_at):
        paths = (document.motion_path, document.motion_path.with_suffix(".info"))
        removed += [p for p in paths if p.exists()]
        document.discard()
        if size() <= cap:
            break
    return removed


def orphaned_documents(folder: Path | None = None) -> list[RecoveredDocument]:
    """The recovery files in ``folder`` whose studio is gone, newest first."""
    folder = recovery_folder() if folder is None else folder
    found = []
    try:
        candidates = sorted(folder.glob("*.json"))
    except OSError:
        return []
    for path in candidates:
        lock = _lock(path.with_suffix(".lock"))
        if not lock.tryLock(0):
            continue  # a running studio owns it
        lock.unlock()
        info = _read_info(path.with_suffix(".info"))
        original = info.get("path")
        name = info.get("name")
        saved_at = info.get("saved_at")
        try:
            mtime = path.stat().st_mtime
        except OSError:
            continue
        found.append(RecoveredDocument(
            path, Path(original) if isinstance(original, str) else None,
            name if isinstance(name, str) else None,
            float(saved_at) if isinstance(saved_at, (int, float)) else mtime))
    found.sort(key=lambda d: d.saved_at, reverse=True)
    return found


class RecoveryWriter(QObject):
    """Keeps ``document``'s unsaved state in a recovery file (see the module docstring).

    A timed write (:meth:`write_soon`) never stalls the window: the document is immutable,
    so the write takes a snapshot (motion, file, name) and makes the file's bytes from it in
    short steps on the GUI thread, a few milliseconds at a time between events
    (:class:`app.studio.sliced_write.SlicedWrite`, driven by a timer with a 1 ms pause between
    slices: no worker thread holds Python's lock against the GUI thread), while an I/O thread writes them to a
    temporary file that replaces the recovery file only once complete. At most one write
    runs at a time; a change during it is written by the next one. :meth:`write_now` and
    :meth:`close` first finish a write in progress, :meth:`remove` aborts it (the file is
    removed anyway), so a removed file never comes back and a quit never leaves a
    half-written one.

    ``message`` reports a failed write once (the studio shows it in the status bar);
    ``written`` is emitted after each write ends (whether it worked).
    """

    message = Signal(str)
    written = Signal(bool)
    #: A write's I/O thread ended (the write): delivered on the GUI thread.
    _io_done = Signal(object)

    def __init__(self, document: Document, folder: Path | None = None, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.folder = recovery_folder() if folder is None else folder
        self.session = f"{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}-{secrets.token_hex(3)}"
        self.path = self.folder / f"{self.session}.json"
        for path in tidy_folder(self.folder):  # what killed sessions left (never a live one's)
            log.info("removed %s, left by a session that is gone", path)
        self._lock: QLockFile | None = None
        self._written: tuple[Motion, Path | None, str | None] | None = None
        self._failed = False
        #: The write in progress and its snapshot.
        self._job: tuple[SlicedWrite, tuple[Motion, Path | None, str | None]] | None = None
        #: Where the recovery file on disk holds its capture's section: (the capture, offset,
        #: length, the file's identity). A later write of the same capture copies those bytes
        #: (the I/O thread, the system's copy) instead of encoding the arrays again.
        self._section: tuple[weakref.ref[Capture], int, int, tuple[int, int, int, int]] | None = None
        #: The section the write in progress puts in the file: (capture, offset, length).
        self._placing: tuple[weakref.ref[Capture], int, int] | None = None
        #: The GUI thread's share of each slice of a write (tests make it 0: one step a slice).
        self.slice_seconds = SLICE_SECONDS
        self._io_done.connect(self._io_ended)
        self.timer = QTimer(self)
        self.timer.setSingleShot(True)
        self.timer.setInterval(WRITE_DELAY_MS)
        self.timer.timeout.connect(self.write_soon)
        #: Draws the write's next slice after :data:`PAUSE_MS` of the event loop's own work.
        self.slices = QTimer(self)
        self.slices.setInterval(PAUSE_MS)
        self.slices.timeout.connect(self._slice)
        document.changed.connect(self.schedule)
        document.path_changed.connect(self.schedule)

    def schedule(self) -> None:
        """After a change: write within the delay (never postponed by later changes), or
        remove the file when there is nothing unsaved any more."""
        if not self.document.is_modified():
            self.timer.stop()
            self.remove()
        elif not self.timer.isActive():
            self.timer.start()

    def chunks(self, motion: Motion, name: str | None = None) -> Iterator[bytes]:
        """The recovery file's content for ``motion`` in chunks, each made by one short step
        (:func:`engine.formats.motion_stream.motion_file_chunks`: a motion file, version 4
        with the capture's dense data when there is one)."""
        return motion_file_chunks(motion, name if name is not None else self.document.name)

    def _parts(self, motion: Motion, name: str | None) -> Iterator[bytes | CopyFrom]:
        """:meth:`chunks`, except that a capture section already in the recovery file (the
        same capture, the file as this writer left it) is a :class:`CopyFrom` of it."""
        position = 0
        for part in motion_file_parts(motion, name if name is not None else self.document.name):
            if not isinstance(part, CaptureSection):
                position += len(part)
                yield part
                continue
            known = self._section
            start = position
            if (known is not None and known[0]() is part.capture
                    and file_identity(self.path) == known[3]):
                yield CopyFrom(self.path, known[1], known[2], known[3])
                position += known[2]
            else:
                for chunk in part.chunks():
                    position += len(chunk)
                    yield chunk
            self._placing = (weakref.ref(part.capture), start, position - start)

    def pieces(self, motion: Motion) -> list[str]:
        """:meth:`chunks` as text pieces (they join to the recovery file's content)."""
        return [chunk.decode("ascii") for chunk in self.chunks(motion)]

    def text(self, motion: Motion) -> str:
        """The recovery file's content for ``motion`` as one string."""
        return b"".join(self.chunks(motion)).decode("ascii")

    def _snapshot(self) -> tuple[Motion, Path | None, str | None] | None:
        """What to write now, or None when there is nothing new (the file removed if need be)."""
        document = self.document
        if not document.is_modified():
            self.remove()
            return None
        state = (document.motion, document.path, document.name)
        if self._written is not None and all(a is b for a, b in zip(state, self._written, strict=True)):
            return None
        return state

    def _ensure_lock(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        if self._lock is None:
            lock = _lock(self.folder / f"{self.session}.lock")
            if not lock.tryLock(0):
                raise OSError(f"cannot lock {lock.fileName()}: error {int(lock.error().value)}")
            self._lock = lock

    def _start(self, state: tuple[Motion, Path | None, str | None]) -> SlicedWrite:
        """Start writing ``state``'s recovery file and notes (the notes first, by the I/O thread)."""
        motion, path, name = state
        info = json.dumps({"path": str(path) if path else None, "name": name,
                           "saved_at": time.time(), "pid": os.getpid()})

        def write_info(tmp: Path) -> None:
            tmp.write_text(info, encoding="utf-8")

        def before() -> None:
            write_atomic(self.path.with_suffix(".info"), write_info, durable=False)

        # Not flushed to the disk (durable=False): the file guards against the studio's death,
        # and flushing a six-minute capture's 47 MB every second stalled the window (the disk).
        self._placing = None
        job = SlicedWrite(self.path, self._parts(motion, name), before, self._io_done.emit, durable=False)
        self._job = (job, state)
        return job

    def write_soon(self) -> None:
        """Start writing the recovery file in slices (when there are unsaved changes and no
        write is running; a running one is followed by another once it ends)."""
        self.timer.stop()
        if self.writing():
            return  # _io_ended schedules the next write
        if self.document.in_gesture():
            # A drag or a slider is live: its steps keep the event loop (the gesture's end is
            # an edit, written within the delay after it).
            self.timer.start()
            return
        state = self._snapshot()
        if state is None:
            return
        try:
            self._ensure_lock()
        except OSError as exc:
            self._done(None, str(exc))
            return
        job = self._start(state)
        self._slice()
        if not job.drawn:
            self.slices.start()

    def _slice(self) -> None:
        """One slice of the write in progress (the slice timer's work)."""
        if self._job is None:
            self.slices.stop()
            return
        job = self._job[0]
        if self.document.in_gesture():
            self.slices.setInterval(GESTURE_PAUSE_MS)  # the gesture's steps first
            return
        if job.step(self.slice_seconds):
            self.slices.stop()
        else:
            # The I/O thread behind: look again in a moment rather than spin.
            self.slices.setInterval(max(PAUSE_MS, 2) if job.waiting() else PAUSE_MS)

    def writing(self) -> bool:
        """Whether a write is in progress (being made or being written)."""
        return self._job is not None

    def wait(self) -> None:
        """Finish a write in progress now (and take its result)."""
        if self._job is not None:
            self.slices.stop()
            job, state = self._job
            job.finish()
            self._finish(job, state)

    def _io_ended(self, job: SlicedWrite) -> None:
        if self._job is not None and self._job[0] is job:
            self._finish(job, self._job[1])
        # else: finished already (wait), or aborted by a removal

    def _finish(self, job: SlicedWrite, state: tuple[Motion, Path | None, str | None]) -> None:
        self.slices.stop()
        job.finish()  # the I/O thread has ended (or ends now)
        self._job = None
        placing, self._placing = self._placing, None
        identity = file_identity(self.path) if job.error is None else None
        self._section = None if placing is None or identity is None else (*placing, identity)
        if job.error is None:
            self._done(state, "")
        else:
            if not isinstance(job.error, (OSError, EmphasisError, ValueError)):
                log.error("recovery write failed", exc_info=job.error)
            self._done(None, str(job.error))

    def _done(self, state: tuple[Motion, Path | None, str | None] | None, error: str) -> None:
        self.written.emit(state is not None)
        if state is None:
            if not self._failed:
                self._failed = True
                self.message.emit(f"cannot write the recovery file {self.path}: {error}")
            log.warning("recovery file %s not written: %s", self.path, error)
            return
        self._failed = False
        self._written = state
        if not self.document.is_modified():
            self.remove()  # saved while it was being written
        elif self._snapshot() is not None and not self.timer.isActive():
            self.timer.start()  # changed while it was being written

    def write_now(self) -> bool:
        """Write the recovery file now, on this thread (when there are unsaved changes);
        whether it worked."""
        self.timer.stop()
        self.wait()
        state = self._snapshot()
        if state is None:
            return True
        try:
            self._ensure_lock()
        except OSError as exc:
            self._done(None, str(exc))
            return False
        job = self._start(state)
        job.finish()
        self._finish(job, state)
        return job.error is None

    def remove(self) -> None:
        """Delete this session's recovery file (nothing unsaved, or a clean close), after
        aborting a write in progress (which would bring it back)."""
        if self._job is not None:
            self.slices.stop()
            job, self._job = self._job[0], None
            job.abort()
        self._written = None
        self._section = self._placing = None
        for path in (self.path, self.path.with_suffix(".info")):
            try:
                path.unlink(missing_ok=True)
            except OSError as exc:
                log.warning("cannot remove %s: %s", path, exc)

    def close(self) -> None:
        """A clean close: remove the file and free the session's lock."""
        self.timer.stop()
        self.remove()
        if self._lock is not None:
            self._lock.unlock()
            self._lock = None


class RecoveryDialog(QDialog):
    """Offers the recovered documents: **Open** one (in this window), **Discard** the
    selected ones (deleted), or **Keep for later** (offered again on the next start,
    and by File > Recover unsaved documents)."""

    def __init__(self, documents: list[RecoveredDocument], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setWindowTitle("Recover unsaved documents")
        self.documents = list(documents)
        #: ("open", the document) or ("keep", None) once the dialog is closed.
        self.choice: tuple[str, RecoveredDocument | None] = ("keep", None)
        layout = QVBoxLayout(self)
        note = QLabel("The studio did not close normally last time. These documents had unsaved "
                      "changes; each was saved in a recovery file.")
        note.setWordWrap(True)
        layout.addWidget(note)
        self.list = QListWidget()
        self.list.setObjectName("recovery_list")
        self.list.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        for document in self.documents:
            item = QListWidgetItem(document.label())
            item.setToolTip(str(document.motion_path))
            self.list.addItem(item)
        self.list.setCurrentRow(0)
        self.list.itemDoubleClicked.connect(lambda _item: self.open_selected())
        layout.addWidget(self.list)
        buttons = QDialogButtonBox()
        self.open_button = buttons.addButton("Open", QDialogButtonBox.ButtonRole.AcceptRole)
        self.discard_button = buttons.addButton("Discard", QDialogButtonBox.ButtonRole.DestructiveRole)
        self.keep_button = buttons.addButton("Keep for later", QDialogButtonBox.ButtonRole.RejectRole)
        self.open_button.clicked.connect(self.open_selected)
        self.discard_button.clicked.connect(self.discard_selected)
        self.keep_button.clicked.connect(self.reject)
        layout.addWidget(buttons)
        self.resize(640, 260)

    def open_selected(self) -> None:
        row = self.list.currentRow()
        if 0 <= row < len(self.documents):
            self.choice = ("open", self.documents[row])
            self.accept()

    def discard_selected(self) -> None:
        rows = sorted({self.list.row(item) for item in self.list.selectedItems()}, reverse=True)
        for row in rows:
            self.documents.pop(row).discard()
            self.list.takeItem(row)
        if not self.documents:
            self.reject()
