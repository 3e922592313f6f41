"""Crash recovery: the open document's unsaved state is kept in a recovery file.

While the document has unsaved changes, :class:`RecoveryWriter` writes its motion
within :data:`WRITE_DELAY_MS` of each change (at most one write per delay, however
many changes arrive) to ``<folder>/<session>.json``: a normal motion file
(``docs/file-format.md``, version 2 with the capture's dense data when there is
one), written atomically (``engine.formats.motion_json.write_atomic``). Beside it,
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
from engine.errors import EmphasisError
from engine.formats.capture_json import BINARY_CAPTURE_VERSION, capture_to_document
from engine.formats.motion_json import motion_to_document, write_atomic
from engine.model.motion import Capture, Motion

log = logging.getLogger(__name__)

#: Environment variable naming another recovery folder (tests, several installations).
FOLDER_VARIABLE = "EMPHASIS_STUDIO_RECOVERY"
#: A change is in the recovery file at most this long after it (plus the write).
WRITE_DELAY_MS = 1000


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

    ``message`` reports a failed write once (the studio shows it in the status bar).
    """

    message = Signal(str)

    def __init__(self, document: Document, folder: Path | None = None, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.folder = recovery_folder() if folder is None else folder
        self.session = f"{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}-{secrets.token_hex(3)}"
        self.path = self.folder / f"{self.session}.json"
        self._lock: QLockFile | None = None
        self._capture: tuple[Capture, str] | None = None  # the capture's JSON, written once per capture
        self._written: tuple[Motion, Path | None, str | None] | None = None
        self._failed = False
        self.timer = QTimer(self)
        self.timer.setSingleShot(True)
        self.timer.setInterval(WRITE_DELAY_MS)
        self.timer.timeout.connect(self.write_now)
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

    def text(self, motion: Motion) -> str:
        """The recovery file's content for ``motion``: a motion file (version 4 with a capture)."""
        doc = motion_to_document(motion, self.document.name, capture=False)
        if motion.capture is None:
            return json.dumps(doc) + "\n"
        if self._capture is None or self._capture[0] is not motion.capture:
            self._capture = (motion.capture, json.dumps(capture_to_document(motion.capture, motion.skeleton)))
        doc["version"] = max(doc["version"], BINARY_CAPTURE_VERSION)
        head = json.dumps(doc)
        return f'{head[:-1]}, "capture": {self._capture[1]}}}\n'

    def write_now(self) -> bool:
        """Write the recovery file now (when there are unsaved changes); whether it worked."""
        self.timer.stop()
        document = self.document
        if not document.is_modified():
            self.remove()
            return True
        state = (document.motion, document.path, document.name)
        if self._written is not None and all(a is b for a, b in zip(state, self._written, strict=True)):
            return True
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            if self._lock is None:
                lock = _lock(self.folder / f"{self.session}.lock")
                if not lock.tryLock(0):
                    raise OSError(f"cannot lock {lock.fileName()}: error {int(lock.error().value)}")
                self._lock = lock
            text = self.text(document.motion)
            info = json.dumps({"path": str(document.path) if document.path else None, "name": document.name,
                               "saved_at": time.time(), "pid": os.getpid()})
            write_atomic(self.path.with_suffix(".info"), lambda tmp: tmp.write_text(info, encoding="utf-8"))
            write_atomic(self.path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
        except (OSError, EmphasisError, ValueError) as exc:
            if not self._failed:
                self._failed = True
                self.message.emit(f"cannot write the recovery file {self.path}: {exc}")
            log.warning("recovery file %s not written: %s", self.path, exc)
            return False
        self._failed = False
        self._written = state
        return True

    def remove(self) -> None:
        """Delete this session's recovery file (nothing unsaved, or a clean close)."""
        self._written = None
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
