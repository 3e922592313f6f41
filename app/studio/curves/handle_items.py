"""Bézier handles in the curve editor: drawn for the selected Bézier keys, dragged, typed (V).

The rules are :mod:`engine.edits.handles`; this module draws and maps input onto them:

* every selected key whose interval (or the one before it) is Bézier shows its two handles,
  a line from the key to each handle end and a round end;
* dragging a handle end moves it (the curve follows on every mouse move; the drag is one
  undo step on release; Escape or a right click cancels): aligned handles keep the opposite
  one colinear, automatic ones become aligned, a vector one free; with several handle ends
  selected (click, Shift+click, a box: :mod:`app.studio.curves.handle_selection`) a drag of a
  selected one moves them all by the same offset (:mod:`engine.edits.handle_group`);
* V opens Blender's handle-type menu (Free, Vector, Aligned, Automatic, Auto Clamped) for the
  selected keys, one undo step; Edit > Handle type offers the same.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QObject, QPoint, QPointF, Qt, Signal
from PySide6.QtGui import QAction, QCursor
from PySide6.QtWidgets import QMenu, QWidget

from app.studio.curves.pg_scatter import CachedBoundsScatter, move_points, points_at
from engine.edits.drag import DragSession
from engine.edits.handle_group import HandlesDrag
from engine.edits.handles import (
    HANDLE_CHOICES,
    Side,
    handle_types_of,
    set_handle_type,
    shows_handles,
)
from engine.edits.selection import KeyRef, by_channel
from engine.errors import EditError
from engine.model.bezier import HandleType, effective_handles
from engine.model.curves import Channel, PackedCurves
from engine.model.extrapolation import handle_ends

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor
    from app.studio.curves.handle_selection import HandleSelection

HANDLE_PEN = pg.mkPen(225, 225, 225, 200, width=1.0)
END_BRUSH = pg.mkBrush(235, 235, 235)
LABELS: dict[HandleType, str] = dict(HANDLE_CHOICES)


class HandleEnds(CachedBoundsScatter):
    """The round ends of the shown handles (each point's ``data`` is ``(key_ref, side)``).

    Signals
    -------
    drag_started(ref, side)
        A left drag began on a handle end.
    drag_moved(dt, dv)
        The mouse moved: offset from the press in data units.
    drag_finished()
        The button was released.
    drag_cancelled()
        A right click during the drag.
    clicked(ref, side, modifiers)
        A left click on a handle end (app.studio.curves.handle_selection selects it).
    """

    drag_started = Signal(object, str)
    drag_moved = Signal(float, float)
    drag_finished = Signal()
    drag_cancelled = Signal()
    clicked = Signal(object, str, object)

    def __init__(self) -> None:
        super().__init__(size=8, pen=pg.mkPen(30, 30, 34), brush=END_BRUSH, pxMode=True, hoverable=False)
        self.setZValue(36)  # over the keys (35): a handle end on a key is the handle
        self.dragging = False

    def end_at(self, pos: QPointF) -> tuple[KeyRef, Side] | None:
        """The handle end under ``pos`` (item coordinates), the topmost when several are."""
        if not len(self.data):
            return None
        hits = points_at(self, pos)
        if not hits.size:
            return None
        ref, side = self.data["data"][hits[-1]]
        return ref, side

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if self.dragging and ev.button() == Qt.MouseButton.RightButton:
            ev.accept()
            self.dragging = False
            self.drag_cancelled.emit()
            return
        hit = self.end_at(ev.pos())
        if hit is None:
            ev.ignore()
            return
        ev.accept()  # a click on a handle end keeps the key selection
        if ev.button() == Qt.MouseButton.LeftButton:
            self.clicked.emit(hit[0], hit[1], ev.modifiers())

    def mouseDragEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if ev.isStart():
            hit = self.end_at(ev.buttonDownPos()) if ev.button() == Qt.MouseButton.LeftButton else None
            if hit is None:
                ev.ignore()
                return
            self.dragging = True
            self.drag_started.emit(hit[0], hit[1])
        if not self.dragging:
            ev.ignore()
            return
        ev.accept()
        delta = ev.pos() - ev.buttonDownPos()
        self.drag_moved.emit(float(delta.x()), float(delta.y()))
        if ev.isFinish():
            self.dragging = False
            self.drag_finished.emit()


class BezierHandles(QObject):
    """The editor's handle lines and ends, the handle drag and the handle-type commands
    (one per editor; reaches it through its public names only)."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.lines = pg.PlotCurveItem(pen=HANDLE_PEN, connect="pairs")
        self.lines.setZValue(34)
        self.ends = HandleEnds()
        for item in (self.lines, self.ends):
            editor.plot.addItem(item, ignoreBounds=True)
        self.drag: HandlesDrag | None = None
        self.selection: HandleSelection | None = None  # the selected handles (handle_selection) set it
        self.last_menu: QMenu | None = None  # the V menu shown last (tests read it)
        self.shown: list[tuple[KeyRef, Side]] = []  # the drawn ends, in point order
        self._drawn: object = None  # the ends and segments last drawn (unchanged: no setData)
        self._grouping: tuple[object, dict[tuple[str, str], list[int]]] | None = None
        # Each drawn channel's handle points, by channel (see _handle_points).
        self._points_memo: dict[tuple[str, str], tuple[Channel, np.ndarray]] = {}
        self._have_handles = True  # some handle is drawn (see _show_items)
        self.ends.drag_started.connect(self.begin_drag)
        self.ends.drag_moved.connect(self.drag_to)
        self.ends.drag_finished.connect(self.end_drag)
        self.ends.drag_cancelled.connect(self.cancel_drag)
        document = editor.document
        document.changed.connect(self.refresh)
        document.replaced.connect(self.refresh)
        editor.normalize.toggled.connect(self._normalized)
        self.refresh()

    def _normalized(self, _on: bool) -> None:
        self._show_items(self._have_handles)

    def refresh(self) -> None:
        """Draw the handles of the selected keys that have them (:func:`shows_handles`)."""
        motion = self.editor.document.motion
        chosen: dict[tuple[str, str], tuple[Channel, list[int]]] = {}
        grouped = self._grouped(self.editor.selected_keys)
        for key in sorted(grouped):
            channel = motion.rotations.get(key)
            if channel is None or channel.modes is None:
                continue  # no Bézier interval: no key of it shows handles (shows_handles)
            indices = [i for i in grouped[key] if i < len(channel) and shows_handles(channel, i)]
            if indices:
                chosen[key] = (channel, indices)
        points = self._handle_points({key: channel for key, (channel, _i) in chosen.items()})
        refs: list[tuple[KeyRef, Side]] = []
        parts: list[np.ndarray] = []  # per channel: (keys, 6) rows t, v, left t, left v, right t, right v
        for key, (channel, indices) in chosen.items():
            at = np.asarray(indices, dtype=np.intp)
            parts.append(np.column_stack([channel.times[at], channel.values[at], points[key][at]]))
            for i in indices:
                refs += [((key, i), "left"), ((key, i), "right")]
        self.shown = refs
        rows = np.concatenate(parts) if parts else np.zeros((0, 6))
        # Each key's two segments, left then right: key to handle end.
        key_t, key_v = np.repeat(rows[:, 0], 2), np.repeat(rows[:, 1], 2)
        end_t, end_v = rows[:, [2, 4]].reshape(-1), rows[:, [3, 5]].reshape(-1)
        drawn = (tuple(refs), rows)
        last = self._drawn
        if isinstance(last, tuple) and last[0] == drawn[0] and np.array_equal(last[1], rows):
            return  # the same handles (a rate slider, an edit elsewhere): no item change, no repaint
        self._drawn = drawn
        self._show_items(bool(refs))
        if not refs:
            self.lines.setData(x=np.zeros(0), y=np.zeros(0))
            self.ends.setData(x=np.zeros(0), y=np.zeros(0))
            return
        xs = np.column_stack([key_t, end_t]).reshape(-1)
        ys = np.column_stack([key_v, end_v]).reshape(-1)
        self.lines.setData(x=xs, y=ys, connect="pairs")
        if isinstance(last, tuple) and last[0] == drawn[0] and len(self.ends.data) == len(refs):
            # The same handles moved (a drag): the ends keep their data and brushes (no restyling).
            move_points(self.ends, end_t, end_v)
            return
        data = np.empty(len(refs), dtype=object)
        data[:] = refs
        self.ends.setData(x=end_t, y=end_v, data=data)

    def _handle_points(self, channels: dict[tuple[str, str], Channel]) -> dict[tuple[str, str], np.ndarray]:
        """Each channel's :meth:`~engine.model.curves.Channel.handle_points` (the same values, bit
        for bit): remembered per channel object (channels are immutable), the new ones computed
        in one packed pass (:func:`~engine.model.bezier.effective_handles` over their keys)
        rather than one call per channel (a 9-channel drag changes all of them every step)."""
        memo = self._points_memo
        fresh = {key: channel for key, channel in channels.items()
                 if key not in memo or memo[key][0] is not channel}
        # Channels with and without handle rows apart: each group as handle_points computes it.
        for group in ([c for c in fresh.items() if c[1].handles is None],
                      [c for c in fresh.items() if c[1].handles is not None]):
            if not group:
                continue
            packed = PackedCurves.from_channels([channel for _key, channel in group])
            ends = np.array([channel.extrapolation for _key, channel in group], dtype=np.int8)
            flat, cyclic = handle_ends(ends.reshape(-1, 2))
            points = effective_handles(packed.times, packed.values, packed.offsets, packed.handles,
                                       flat, cyclic)
            offsets = packed.offsets.tolist()
            for (key, channel), lo, hi in zip(group, offsets[:-1], offsets[1:], strict=True):
                memo[key] = (channel, points[lo:hi])
        for key in [key for key in memo if key not in channels]:
            del memo[key]
        return {key: memo[key][1] for key in channels}

    def _show_items(self, shown: bool) -> None:
        """The lines and ends drawn only while there are handles (and not in the normalized
        view): an empty item is still painted on every repaint of the plot."""
        self._have_handles = shown
        visible = shown and not self.editor.normalize.on
        for item in (self.lines, self.ends):
            if item.isVisible() != visible:
                item.setVisible(visible)

    def _grouped(self, selected: frozenset[KeyRef] | set[KeyRef]) -> dict[tuple[str, str], list[int]]:
        """The selected keys' indices by channel, each list sorted (remembered for the selection
        object: the document's selection is a new frozenset whenever it changes, and a gesture's
        steps keep it)."""
        cached = self._grouping
        if cached is not None and cached[0] is selected and isinstance(selected, frozenset):
            return cached[1]
        grouped = by_channel(selected)
        self._grouping = (selected, grouped)
        return grouped

    def end_point(self, ref: KeyRef, side: Side) -> tuple[float, float]:
        """Where the handle end of ``ref``'s ``side`` is drawn (data coordinates)."""
        points = self.editor.document.motion.rotations[ref[0]].handle_points()[ref[1]]
        at = 0 if side == "left" else 2
        return float(points[at]), float(points[at + 1])

    # -- the drag: one undo step ------------------------------------------------------
    def begin_drag(self, ref: KeyRef, side: str) -> None:
        """Start dragging a handle end (a locked channel's is refused)."""
        if ref[0] not in self.editor.editable_channels():
            self.editor.message.emit(f"{ref[0][0]}.{ref[0][1]} is locked")
            return
        motion = self.editor.document.motion
        grabbed: tuple[KeyRef, Side] = (ref, "left" if side == "left" else "right")
        # Every selected handle moves with the grabbed one (app.studio.curves.handle_selection).
        self.drag = (self.selection.drag_for(grabbed) if self.selection is not None
                     else HandlesDrag.start(motion, [grabbed]))
        self.editor.document.begin_gesture()
        # The dragged channels in the editor's live items, as a key drag draws its channels.
        self.editor.live_drag(DragSession.start(motion, self.drag.keys, ref))

    def drag_to(self, dt: float, dv: float) -> None:
        """Move the dragged handle by ``(dt, dv)`` from where the drag started (live preview)."""
        if self.drag is not None:
            self.editor.document.preview(self.drag.moved(dt, dv))

    def end_drag(self) -> None:
        """Finish the drag: one undo step."""
        drag, self.drag = self.drag, None
        if drag is not None:
            self.editor.live_drag(None)
            self.editor.document.end_gesture(drag.label())

    def cancel_drag(self) -> bool:
        """Abandon the drag (Escape, a right click); True when one was open."""
        if self.drag is None:
            return False
        self.drag = None
        self.editor.live_drag(None)
        self.editor.document.cancel_gesture()
        return True

    # -- handle types (V) -------------------------------------------------------------
    def set_type(self, handle_type: HandleType) -> int:
        """Both handles of the selected keys become ``handle_type`` (one undo step)."""
        editor = self.editor
        try:
            result = set_handle_type(editor.document.motion, editor.selected_keys, handle_type)
        except EditError as exc:
            editor.message.emit(str(exc))
            return 0
        editor.apply_edit(result, f"Handle type {LABELS[handle_type].lower()} ({result.count} keys)")
        return result.count

    def fill_menu(self, menu: QMenu) -> None:
        """Blender's five handle types, checked by the selected keys' types when shown."""
        actions: dict[HandleType, QAction] = {}
        for handle_type, label in HANDLE_CHOICES:
            action = QAction(label, menu)
            action.setCheckable(True)
            action.setData(handle_type)
            action.triggered.connect(lambda _checked=False, h=handle_type: self.set_type(h))
            menu.addAction(action)
            actions[handle_type] = action

        def checks() -> None:
            types = handle_types_of(self.editor.document.motion, self.editor.selected_keys)
            for handle_type, action in actions.items():
                action.setChecked(types == {handle_type})
                action.setEnabled(bool(self.editor.selected_keys))

        menu.aboutToShow.connect(checks)

    def type_menu(self, parent: QWidget | None = None) -> QMenu:
        """The Set Keyframe Handle Type menu (V)."""
        menu = QMenu("Handle &type (V in the curves)", parent or self.editor)
        self.fill_menu(menu)
        return menu

    def open_type_menu(self, screen_pos: QPoint | None = None) -> None:
        """V: the handle-type menu at the pointer."""
        if not self.editor.selected_keys:
            self.editor.message.emit("select keys to set their handle type")
            return
        menu = self.type_menu()
        menu.setTitle("Set Keyframe Handle Type")
        self.last_menu = menu
        menu.popup(screen_pos if screen_pos is not None else QCursor.pos())


__all__ = ["BezierHandles", "HandleEnds"]
