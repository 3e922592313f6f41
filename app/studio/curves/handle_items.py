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

from app.studio.curves.pg_scatter import CachedBoundsScatter, points_at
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
from engine.model.bezier import HandleType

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
        self.ends.drag_started.connect(self.begin_drag)
        self.ends.drag_moved.connect(self.drag_to)
        self.ends.drag_finished.connect(self.end_drag)
        self.ends.drag_cancelled.connect(self.cancel_drag)
        document = editor.document
        document.changed.connect(self.refresh)
        document.replaced.connect(self.refresh)
        editor.normalize.toggled.connect(self._normalized)
        self.refresh()

    def _normalized(self, on: bool) -> None:
        for item in (self.lines, self.ends):
            item.setVisible(not on)

    def refresh(self) -> None:
        """Draw the handles of the selected keys that have them (:func:`shows_handles`)."""
        motion = self.editor.document.motion
        refs: list[tuple[KeyRef, Side]] = []
        segments: list[tuple[float, float, float, float]] = []
        by_key: dict[tuple[str, str], list[int]] = {}
        grouped = self._grouped(self.editor.selected_keys)
        for key in sorted(grouped):
            channel = motion.rotations.get(key)
            if channel is None or channel.modes is None:
                continue  # no Bézier interval: no key of it shows handles (shows_handles)
            for index in grouped[key]:
                if index < len(channel) and shows_handles(channel, index):
                    by_key.setdefault(key, []).append(index)
        for key, indices in by_key.items():
            channel = motion.rotations[key]
            points = channel.handle_points()
            for i in indices:
                t, v = float(channel.times[i]), float(channel.values[i])
                lt, lv, rt, rv = (float(x) for x in points[i])
                segments += [(t, v, lt, lv), (t, v, rt, rv)]
                refs += [((key, i), "left"), ((key, i), "right")]
        self.shown = refs
        drawn = (tuple(refs), tuple(segments))
        if drawn == self._drawn:
            return  # the same handles (a rate slider, an edit elsewhere): no item change, no repaint
        self._drawn = drawn
        if not segments:
            self.lines.setData(x=np.zeros(0), y=np.zeros(0))
            self.ends.setData(x=np.zeros(0), y=np.zeros(0))
            return
        s = np.array(segments)
        xs = np.column_stack([s[:, 0], s[:, 2]]).reshape(-1)
        ys = np.column_stack([s[:, 1], s[:, 3]]).reshape(-1)
        self.lines.setData(x=xs, y=ys, connect="pairs")
        data = np.empty(len(refs), dtype=object)
        data[:] = refs
        self.ends.setData(x=s[:, 2], y=s[:, 3], data=data)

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
