"""The open document: the engine Motion being edited, its file, selections and undo history.

Every edit goes through :meth:`Document.apply` (one undo step) or a gesture
(:meth:`Document.begin_gesture`, any number of :meth:`Document.preview` calls
while the mouse moves, then :meth:`Document.end_gesture`, which pushes ONE undo
step from the motion before the gesture to the one after). Motions are immutable,
so the undo stack holds them directly and undo restores the exact arrays.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from app.render.follow import root_path
from app.render.poses import framing_poses
from engine.edits.selection import KeyRef, Selection
from engine.incremental.change import MotionChange, edit_change
from engine.incremental.session import EditSession
from engine.method.emphasis import EmphasisResult
from engine.model.motion import Motion


def prepared_session(motion: Motion) -> EditSession:
    """An :class:`EditSession` holding ``motion``'s emphasis and what a first sample of it
    computes (the sample plan, a capture's planting statistics and the planting corrections
    at the frames the viewport frames it with): made on the worker thread
    that read the file, so the document that takes it (:meth:`Document.replace`) does not
    compute them on the GUI thread. The session is handed over once made, never shared."""
    session = EditSession()
    result = session.emphasize(motion)
    session.sample(np.array([motion.frame_range()[0]], dtype=np.float64))
    # The frames the viewport frames the motion with: their planting corrections are kept.
    framing_poses(result)  # kept (app.render.poses) for the GUI thread's first paint
    if motion.capture is not None:
        root_path(result)  # the follow camera's (a capture's view follows its root)
    return session


class MotionCommand(QUndoCommand):
    """One undo step: replace the document's motion ``before`` with ``after``."""

    def __init__(self, document: Document, before: Motion, after: Motion, label: str) -> None:
        super().__init__(label)
        self._document = document
        self.before = before
        self.after = after

    def redo(self) -> None:
        self._document._set_motion(self.after)

    def undo(self) -> None:
        self._document._set_motion(self.before)


class Document(QObject):
    """The motion the studio edits (see the module docstring for the editing protocol).

    Signals
    -------
    changed
        The motion changed (an edit, a live preview, undo/redo, a new file).
    edited
        Emitted just before ``changed``, with what the edit changed: the
        :class:`~engine.incremental.change.MotionChange` from the motion before to the new one
        (channels, settings, site controls, translations, capture), computed once per edit
        and also handed to the engine; None when no record describes it (a new file, another
        skeleton, channel set or loop): views redraw everything. The same record is
        :attr:`last_change` (and :meth:`change_from`) for views that redraw later.
    replaced
        A different motion was opened (new skeleton possible): views rebuild.
    selection_changed
        The selected objects changed.
    key_selection_changed
        The selected keys changed (:attr:`selected_keys`, the one key selection every view
        shows); carries the selection before (a ``frozenset`` of
        :data:`engine.edits.selection.KeyRef`), so a view restyles only the keys that changed.
    path_changed
        The file name or the unsaved-changes state changed (for the title bar).
    gesture_ended
        A gesture closed (ended or cancelled): views that draw cheaper while one is open
        (the curve editor's labels and dragged curves) redraw in full.
    """

    changed = Signal()
    edited = Signal(object)  # MotionChange | None
    replaced = Signal()
    selection_changed = Signal()
    key_selection_changed = Signal(object)  # the previous frozenset[KeyRef]
    path_changed = Signal()
    gesture_ended = Signal()

    def __init__(self, motion: Motion, path: Path | None = None, name: str | None = None,
                 parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.motion = motion
        self.path = path
        self.name = name
        self.undo_stack = QUndoStack(self)
        self.undo_stack.cleanChanged.connect(self._on_clean_changed)
        # The emphasis of the current motion and what makes the next edit's cheap.
        self.session = EditSession()
        #: The latest edit's change (see ``edited``); None after a new file.
        self.last_change: MotionChange | None = None
        self._gesture_base: Motion | None = None
        self.selected: tuple[str, ...] = ()
        #: The selected keys, ``((object, axis), key index)`` into the current motion's channels
        #: (:mod:`engine.edits.selection` has the rules that make them): one selection for every view.
        self.selected_keys: Selection = frozenset()

    # -- reading -----------------------------------------------------------------
    def result(self) -> EmphasisResult:
        """The emphasis of the current motion, computed once per motion (cached).

        Through the document's :class:`engine.incremental.session.EditSession`: only what
        the edit changed is recomputed (when only angle settings changed, a t_rate or a_rate
        slider, the previous result's shape emphasis is reused).
        """
        return self.session.emphasize(self.motion, self.last_change)

    def change_from(self, drawn: Motion | None) -> MotionChange | None:
        """What changed since ``drawn``, the motion a view last drew: the latest edit's
        :class:`~engine.incremental.change.MotionChange` when that edit was of ``drawn``; None
        otherwise (the view missed an edit, or none describes it: it compares for itself)."""
        change = self.last_change
        return change if change is not None and drawn is not None and change.is_from(drawn) else None

    def is_modified(self) -> bool:
        """Whether there are changes since the last open or save."""
        return not self.undo_stack.isClean()

    def display_name(self) -> str:
        """The file name, the demo name, or "untitled"."""
        if self.path is not None:
            return self.path.name
        return self.name or "untitled"

    # -- editing -----------------------------------------------------------------
    def apply(self, new_motion: Motion, label: str, session: EditSession | None = None) -> None:
        """Make ``new_motion`` current as one undo step called ``label`` (no-op when equal).
        ``session``: one already holding ``new_motion``'s emphasis (:func:`prepared_session`,
        a re-key's worker made it), taken instead of computing it again; another's is ignored."""
        if self._gesture_base is not None:
            # An edit arriving mid-gesture (a key press during a drag) ends the gesture first.
            self.end_gesture(label)
        if new_motion is self.motion:
            return
        if session is not None and session.result is not None and session.result.motion is new_motion:
            self.session = session  # what the views ask for next is its result
        self.undo_stack.push(MotionCommand(self, self.motion, new_motion, label))

    def begin_gesture(self) -> None:
        """Start a drag or slider gesture: previews follow until :meth:`end_gesture`."""
        if self._gesture_base is None:
            self._gesture_base = self.motion

    def in_gesture(self) -> bool:
        """Whether a gesture is open."""
        return self._gesture_base is not None

    def preview(self, motion: Motion) -> None:
        """Show ``motion`` live without an undo step (call inside a gesture)."""
        if self._gesture_base is None:
            self.begin_gesture()
        self._set_motion(motion)

    def end_gesture(self, label: str) -> None:
        """Close the gesture with one undo step from its start to the current motion."""
        base, self._gesture_base = self._gesture_base, None
        if base is None or base is self.motion or base == self.motion:
            if base is not None and base is not self.motion:
                self._set_motion(base)
            if base is not None:
                self.gesture_ended.emit()
            return
        after = self.motion
        command = MotionCommand(self, base, after, label)
        # QUndoStack.push calls redo(), which sets `after` again: harmless and no repaint needed.
        self.undo_stack.push(command)
        self.gesture_ended.emit()

    def cancel_gesture(self) -> None:
        """Abandon the gesture and return to the motion before it."""
        base, self._gesture_base = self._gesture_base, None
        if base is not None and base is not self.motion:
            self._set_motion(base)
        if base is not None:
            self.gesture_ended.emit()

    def replace(self, motion: Motion, path: Path | None, name: str | None = None,
                session: EditSession | None = None) -> None:
        """Open another motion: clears undo history and selection, marks the document clean.
        ``session``: one already holding ``motion``'s emphasis (:func:`prepared_session`),
        taken instead of computing it again; another motion's is ignored."""
        self._gesture_base = None  # no gesture_ended: replaced rebuilds every view
        self.undo_stack.clear()
        self.path = path
        self.name = name
        before = self.selected
        self.selected = tuple(n for n in self.selected if n in motion.skeleton.names)
        self.selected_keys = frozenset()  # no key of the old motion (no signal: replaced rebuilds every view)
        self.motion = motion
        self.last_change = None
        if session is not None and session.result is not None and session.result.motion is motion:
            self.session = session
        else:
            self.session.forget()
        self.undo_stack.setClean()
        self.replaced.emit()
        self.edited.emit(None)
        self.changed.emit()
        if self.selected != before:  # views rebuilt for ``replaced`` show the selection kept
            self.selection_changed.emit()
        self.path_changed.emit()

    def mark_saved(self, path: Path) -> None:
        """Record a successful save to ``path``."""
        self.path = path
        self.undo_stack.setClean()
        self.path_changed.emit()

    def set_selection(self, names: tuple[str, ...] | list[str]) -> None:
        """Select objects by name (skeleton order kept)."""
        order = self.motion.skeleton.names
        chosen = tuple(n for n in order if n in set(names))
        if chosen != self.selected:
            self.selected = chosen
            self.selection_changed.emit()

    def set_key_selection(self, keys: Iterable[KeyRef]) -> None:
        """Select exactly the keys ``keys`` (references into the current motion's channels: the
        caller cleans them, :func:`engine.edits.selection.valid`); emits
        ``key_selection_changed`` when the selection differs."""
        new = frozenset(keys)
        if new != self.selected_keys:
            previous, self.selected_keys = self.selected_keys, new
            self.key_selection_changed.emit(previous)

    def _on_clean_changed(self, _clean: bool) -> None:
        self.path_changed.emit()

    def _set_motion(self, motion: Motion) -> None:
        if motion is self.motion:
            return
        # What the edit changed, computed once: the views and the engine read this record.
        self.last_change = edit_change(self.motion, motion)
        self.motion = motion
        self.edited.emit(self.last_change)
        self.changed.emit()
