"""The curve editor: angle curves of the selected objects, draggable keys, emphasis sites.

For every shown channel (object, axis) it draws the unemphasised curve dashed and
the emphasised curve solid over it (paper Figs. 4 and 5), x/y/z in fixed colours,
the keys as draggable handles and the control points the engine computed
(anticipation, turn, reaction) with their own symbols, a label naming the
principle and a hover tooltip with the equation and its numbers
(:mod:`engine.explain`). All numbers come from the engine; this module only maps
mouse gestures to key edits (``Channel`` copies) and engine results to plot items.

Mouse and keys
--------------
- drag a key: moves it (and every selected key) in time and angle; time snaps to
  whole frames, Ctrl frees it; Shift locks the drag to the axis it moves most along;
  a key never passes its neighbours in time. The emphasised curve follows live;
  the whole drag is one undo step.
- click selects a key, Shift-click adds/removes one, Shift-drag on the background
  box-selects, a click on the background clears the selection.
- Delete / Backspace removes the selected keys; double-click on a curve inserts a key.
- drag the playhead (yellow line) to scrub; F or Home frames everything;
  wheel and right-drag zoom, left-drag pans (pyqtgraph's usual mouse).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPointF, QRectF, Qt, QTimer, Signal
from PySide6.QtGui import QKeyEvent
from PySide6.QtWidgets import QVBoxLayout, QWidget

from app.studio.document import Document
from app.studio.transport import Playhead
from engine.curves import Channel
from engine.emphasis import EmphasisResult, Site
from engine.explain import PRINCIPLE_NAMES, number, site_explanation
from engine.motion import ChannelKey, Motion
from engine.skeleton import AXES

#: Fixed axis colours (red, green, blue family, distinct for colour-blind viewers too).
AXIS_COLOURS: dict[str, tuple[int, int, int]] = {
    "x": (235, 80, 70),
    "y": (70, 190, 90),
    "z": (80, 140, 255),
}
#: Site symbols: anticipation a triangle, turn a diamond, reaction a square.
SITE_SYMBOLS: dict[str, str] = {"anticipation": "t1", "turn": "d", "reaction": "s"}
SELECTED_BRUSH = pg.mkBrush(255, 220, 40)
KEY_BRUSH = pg.mkBrush(30, 30, 34)
PLAYHEAD_PEN = pg.mkPen(255, 210, 0, width=2)
#: With more sites than this on screen the principle labels are left out (markers stay).
MAX_LABELS = 60
#: With no object selected, all channels are shown when there are at most this many.
MAX_UNSELECTED_CHANNELS = 30
#: Pixel distance from a curve within which a double-click inserts a key on it.
PICK_PIXELS = 12.0
#: Smallest gap kept between a dragged key and its neighbours (frames), snapped / free.
SNAP_GAP, FREE_GAP = 1.0, 0.01

KeyRef = tuple[ChannelKey, int]


def sample_grid(first: float, last: float) -> np.ndarray:
    """Times at which curves are drawn: four samples a frame, between 200 and 6000 points."""
    count = int(min(max((last - first) * 4.0 + 1.0, 200.0), 6000.0))
    return np.linspace(first, last, count)


def _axis_pen(axis: str, dashed: bool, width: float) -> Any:
    style = Qt.PenStyle.DashLine if dashed else Qt.PenStyle.SolidLine
    return pg.mkPen(AXIS_COLOURS.get(axis, (200, 200, 200)), width=width, style=style)


class KeyHandles(pg.ScatterPlotItem):
    """The keys of one channel, as handles the editor drags and selects."""

    def __init__(self, editor: CurveEditor, key: ChannelKey) -> None:
        super().__init__(size=11, pen=_axis_pen(key[1], False, 2.0), brush=KEY_BRUSH,
                         hoverable=True, tip=self._tip, pxMode=True)
        self.editor = editor
        self.channel_key = key
        self.setZValue(20)

    def _tip(self, x: float, y: float, data: object) -> str:
        obj, axis = self.channel_key
        return (f"{obj}.{axis} key {data}: frame {number(x)}, {number(y)}°\n"
                "(drag; Ctrl: free time; Shift: one axis)")

    def _index_at(self, pos: QPointF) -> int | None:
        points = self.pointsAt(pos)
        return int(points[0].index()) if len(points) else None

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        index = self._index_at(ev.pos()) if ev.button() == Qt.MouseButton.LeftButton else None
        if index is None:
            ev.ignore()
            return
        ev.accept()
        shift = bool(ev.modifiers() & Qt.KeyboardModifier.ShiftModifier)
        self.editor.click_key((self.channel_key, index), shift)

    def mouseDragEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if ev.isStart():
            index = self._index_at(ev.buttonDownPos()) if ev.button() == Qt.MouseButton.LeftButton else None
            if index is None:
                ev.ignore()
                return
            self.editor.begin_key_drag((self.channel_key, index))
        if not self.editor.dragging():
            ev.ignore()
            return
        ev.accept()
        delta = ev.pos() - ev.buttonDownPos()
        screen = ev.scenePos() - ev.buttonDownScenePos()
        mods = ev.modifiers()
        self.editor.drag_keys_to(
            float(delta.x()), float(delta.y()),
            free_time=bool(mods & Qt.KeyboardModifier.ControlModifier),
            lock_axis=bool(mods & Qt.KeyboardModifier.ShiftModifier),
            screen_dx=float(screen.x()), screen_dy=float(screen.y()),
        )
        if ev.isFinish():
            self.editor.end_key_drag()


class EditorViewBox(pg.ViewBox):
    """A ViewBox adding box selection (Shift-drag), background clicks and double-click insert."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__()
        self.editor = editor

    def mouseDragEvent(self, ev: Any, axis: int | None = None) -> None:  # noqa: N802 (Qt override)
        shift = bool(ev.modifiers() & Qt.KeyboardModifier.ShiftModifier)
        if ev.button() == Qt.MouseButton.LeftButton and shift and axis is None:
            ev.accept()
            self.updateScaleBox(ev.buttonDownPos(), ev.pos())
            if ev.isFinish():
                self.rbScaleBox.hide()
                rect = QRectF(ev.buttonDownPos(), ev.pos()).normalized()
                self.editor.select_in_rect(self.childGroup.mapRectFromParent(rect))
            return
        super().mouseDragEvent(ev, axis)

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if ev.button() == Qt.MouseButton.LeftButton:
            ev.accept()
            if ev.double():
                ctrl = bool(ev.modifiers() & Qt.KeyboardModifier.ControlModifier)
                self.editor.insert_key_near(self.mapSceneToView(ev.scenePos()), ev.scenePos(), free_time=ctrl)
            elif not ev.modifiers() & Qt.KeyboardModifier.ShiftModifier:
                self.editor.set_key_selection(set())
            return
        super().mouseClickEvent(ev)


class _PlotWidget(pg.PlotWidget):
    """The plot, forwarding editing keys to the editor before pyqtgraph sees them."""

    def __init__(self, editor: CurveEditor, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._editor = editor
        self.setFocusPolicy(Qt.FocusPolicy.StrongFocus)

    def keyPressEvent(self, ev: QKeyEvent) -> None:  # noqa: N802 (Qt override)
        if self._editor.handle_key(ev):
            ev.accept()
            return
        super().keyPressEvent(ev)


@dataclass
class _ChannelItems:
    """The plot items of one shown channel and the engine data they currently show."""

    key: ChannelKey
    original_curve: pg.PlotDataItem
    emphasised_curve: pg.PlotDataItem
    handles: KeyHandles
    sites: pg.ScatterPlotItem
    name_label: pg.TextItem
    labels: list[pg.TextItem] = field(default_factory=list)
    original: Channel | None = None
    emphasised: Channel | None = None
    shown_sites: tuple[Site, ...] | None = None
    grid_id: int = -1


@dataclass
class _DragState:
    grabbed: KeyRef
    base: Motion
    grab_time: float
    # per channel: times, values, boolean mask of moving keys
    channels: dict[ChannelKey, tuple[np.ndarray, np.ndarray, np.ndarray]]
    low_free: float
    high_free: float
    low_snap: float
    high_snap: float
    moved: bool = False


class CurveEditor(QWidget):
    """The curve editor widget (see the module docstring for the gestures).

    ``plot`` is the pyqtgraph PlotWidget; ``items[channel_key]`` the plot items of
    each shown channel (tests read their data); ``selected_keys`` the selected keys
    as ``((object, axis), key_index)``.
    """

    #: A user-facing message for the status bar (e.g. why a delete was refused).
    message = Signal(str)

    def __init__(self, document: Document, playhead: Playhead, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.playhead = playhead
        self.view_box = EditorViewBox(self)
        self.plot = _PlotWidget(self, viewBox=self.view_box, background=(24, 24, 28))
        self.plot.showGrid(x=True, y=True, alpha=0.18)
        self.plot.setLabel("bottom", "frame")
        self.plot.setLabel("left", "angle", units="°")
        self.plot.getPlotItem().setMenuEnabled(False)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.plot)
        self.playhead_line = pg.InfiniteLine(pos=playhead.frame, angle=90, movable=True, pen=PLAYHEAD_PEN,
                                             hoverPen=pg.mkPen(255, 255, 120, width=3))
        self.playhead_line.setZValue(30)
        self.playhead_line.sigPositionChanged.connect(self._scrub)
        self.plot.addItem(self.playhead_line, ignoreBounds=True)
        self.hint = pg.TextItem("select objects in the skeleton tree", color=(160, 160, 160),
                                anchor=(0.5, 0.5))
        self.items: dict[ChannelKey, _ChannelItems] = {}
        self.selected_keys: set[KeyRef] = set()
        self._drag: _DragState | None = None
        self._grid = np.zeros(0)
        self._grid_id = 0
        self._grid_range: tuple[float, float] | None = None
        self._labels_dirty = False
        self._declutter_pending = False
        self.view_box.sigRangeChanged.connect(lambda *_args: self._schedule_declutter())
        document.changed.connect(self.refresh)
        document.selection_changed.connect(self.rebuild)
        document.replaced.connect(self._on_replaced)
        playhead.frame_changed.connect(self._show_frame)
        self.rebuild()

    # -- which channels are shown -----------------------------------------------------
    def shown_channels(self) -> list[ChannelKey]:
        """The channels of the selected objects; with nothing selected, every keyed channel
        when there are at most :data:`MAX_UNSELECTED_CHANNELS` of them (a small rig), else none."""
        motion = self.document.motion
        keys = motion.channel_keys()
        if self.document.selected:
            chosen = set(self.document.selected)
            return [k for k in keys if k[0] in chosen]
        return keys if len(keys) <= MAX_UNSELECTED_CHANNELS else []

    def _on_replaced(self) -> None:
        self.selected_keys.clear()
        self._drag = None
        self.rebuild()
        self.frame_all()

    def rebuild(self) -> None:
        """Recreate the plot items for the shown channels."""
        for items in self.items.values():
            for item in (items.original_curve, items.emphasised_curve, items.handles, items.sites,
                         items.name_label, *items.labels):
                self.plot.removeItem(item)
        self.items.clear()
        shown = self.shown_channels()
        self.selected_keys = {k for k in self.selected_keys if k[0] in shown}
        for key in shown:
            self.items[key] = self._make_items(key)
        if shown:
            self.plot.removeItem(self.hint)
        elif self.hint.scene() is None:
            self.plot.addItem(self.hint, ignoreBounds=True)
        self.refresh()

    def _make_items(self, key: ChannelKey) -> _ChannelItems:
        axis = key[1]
        original = pg.PlotDataItem(pen=_axis_pen(axis, True, 1.6))
        original.setZValue(5)
        emphasised = pg.PlotDataItem(pen=_axis_pen(axis, False, 2.4))
        emphasised.setZValue(6)
        handles = KeyHandles(self, key)
        sites = pg.ScatterPlotItem(size=13, pen=pg.mkPen(255, 255, 255, width=1.2), hoverable=True,
                                   tip=lambda x, y, data: str(data), pxMode=True)
        sites.setZValue(15)
        name = pg.TextItem(f"{key[0]}.{axis}", color=AXIS_COLOURS.get(axis, (200, 200, 200)),
                           anchor=(-0.12, 0.5))
        name.setZValue(10)
        for item in (original, emphasised, handles, sites):
            self.plot.addItem(item)
        self.plot.addItem(name, ignoreBounds=True)
        return _ChannelItems(key, original, emphasised, handles, sites, name)

    # -- showing the engine's data --------------------------------------------------------
    def refresh(self) -> None:
        """Bring the shown channels up to date with the document (redraws only what changed)."""
        motion = self.document.motion
        if set(self.shown_channels()) != set(self.items):
            self.rebuild()
            return
        if not self.items:
            return
        result = self.document.result()
        frame_range = motion.frame_range()
        if frame_range != self._grid_range:
            self._grid_range = frame_range
            self._grid = sample_grid(*frame_range)
            self._grid_id += 1
        label_budget = MAX_LABELS
        for items in self.items.values():
            label_budget -= self._refresh_channel(items, motion, result, label_budget > 0)
        if self._labels_dirty:
            self._schedule_declutter()

    def _schedule_declutter(self) -> None:
        if not self._declutter_pending:
            self._declutter_pending = True
            QTimer.singleShot(0, self.declutter_labels)

    def declutter_labels(self) -> None:
        """Hide principle labels that would overlap a curve name or an earlier label on screen."""
        self._declutter_pending = False
        self._labels_dirty = False
        placed: list[QRectF] = []
        ordered = [i.name_label for i in self.items.values()]
        ordered += [label for i in self.items.values() for label in i.labels]
        for label in ordered:
            if label.scene() is None:
                continue
            label.show()
            rect = label.sceneBoundingRect().adjusted(2, 2, -2, -2)
            if any(rect.intersects(other) for other in placed) and label not in ordered[:len(self.items)]:
                label.hide()
            else:
                placed.append(rect)

    def _refresh_channel(self, items: _ChannelItems, motion: Motion, result: EmphasisResult,
                         labels_allowed: bool) -> int:
        channel = motion.rotations[items.key]
        grid_changed = items.grid_id != self._grid_id
        if grid_changed or channel is not items.original:
            items.original_curve.setData(self._grid, channel.evaluate(self._grid, motion.interpolant))
            items.original = channel
            self._show_keys(items)
            # Name the curve at its most distinctive key: the one farthest from its start.
            far = int(np.argmax(np.abs(channel.values - channel.values[0])))
            items.name_label.setPos(float(channel.times[far]), float(channel.values[far]))
            self._labels_dirty = True
        emphasis = result.channel(*items.key)
        if grid_changed or items.emphasised is None or emphasis.emphasised != items.emphasised:
            values = emphasis.emphasised.evaluate(self._grid, motion.interpolant)
            items.emphasised_curve.setData(self._grid, values)
            items.emphasised = emphasis.emphasised
        items.grid_id = self._grid_id
        if emphasis.sites != items.shown_sites:
            self._show_sites(items, emphasis.sites, channel, motion, labels_allowed)
        return len(emphasis.sites)

    def _show_keys(self, items: _ChannelItems) -> None:
        channel = items.original
        assert channel is not None
        brushes = [SELECTED_BRUSH if (items.key, i) in self.selected_keys else KEY_BRUSH
                   for i in range(len(channel))]
        items.handles.setData(x=channel.times, y=channel.values, brush=brushes,
                              data=list(range(len(channel))))

    def _show_sites(self, items: _ChannelItems, sites: tuple[Site, ...], channel: Channel, motion: Motion,
                    labels_allowed: bool) -> None:
        for label in items.labels:
            self.plot.removeItem(label)
        items.labels.clear()
        colour = AXIS_COLOURS.get(items.key[1], (200, 200, 200))
        spots = []
        for site in sites:
            text = site_explanation(channel, site, motion.settings_for(site.object))
            spots.append({"pos": (site.time, site.angle), "symbol": SITE_SYMBOLS[site.kind],
                          "brush": pg.mkBrush(*colour), "data": text})
            if labels_allowed:
                # Label above a peak, below a trough, judged against the key the site belongs to.
                above = site.angle >= float(channel.values[site.key])
                label = pg.TextItem(site.kind, color=(235, 235, 235), anchor=(0.5, 1.25 if above else -0.25))
                label.setPos(site.time, site.angle)
                label.setToolTip(PRINCIPLE_NAMES[site.kind])
                label.setZValue(16)
                self.plot.addItem(label, ignoreBounds=True)
                items.labels.append(label)
        items.sites.setData(spots)
        items.shown_sites = sites
        self._labels_dirty = True

    def _show_frame(self, frame: float) -> None:
        self.playhead_line.blockSignals(True)
        self.playhead_line.setValue(frame)
        self.playhead_line.blockSignals(False)

    def _scrub(self) -> None:
        self.playhead.pause()
        self.playhead.set_frame(round(float(self.playhead_line.value())))
        self._show_frame(self.playhead.frame)

    def frame_all(self) -> None:
        """Zoom to show every shown curve and site (F / Home)."""
        xs: list[np.ndarray] = []
        ys: list[np.ndarray] = []
        for items in self.items.values():
            for curve in (items.original_curve, items.emphasised_curve):
                x, y = curve.getData()
                if x is not None and len(x):
                    xs.append(np.asarray(x))
                    ys.append(np.asarray(y))
        if xs:
            x_all, y_all = np.concatenate(xs), np.concatenate(ys)
            x0, x1 = float(x_all.min()), float(x_all.max())
            y0, y1 = float(y_all.min()), float(y_all.max())
            # Room above and below for the principle labels, a little at the ends for the handles.
            dy = max(y1 - y0, 1.0) * 0.16
            dx = max(x1 - x0, 1.0) * 0.03
            self.view_box.setRange(xRange=(x0 - dx, x1 + dx), yRange=(y0 - dy, y1 + dy), padding=0)
        else:
            lo, hi = self.document.motion.frame_range()
            self.view_box.setRange(xRange=(lo, max(hi, lo + 1)), yRange=(-10, 10))
        rect = self.view_box.viewRect()
        self.hint.setPos(rect.center())

    # -- selection --------------------------------------------------------------------------
    def set_key_selection(self, keys: Iterable[KeyRef]) -> None:
        """Select exactly ``keys``."""
        new = set(keys)
        if new == self.selected_keys:
            return
        touched = {k[0] for k in new ^ self.selected_keys}
        self.selected_keys = new
        for key in touched:
            if key in self.items and self.items[key].original is not None:
                self._show_keys(self.items[key])

    def click_key(self, ref: KeyRef, extend: bool) -> None:
        """A click on a key: select it alone, or toggle it with Shift."""
        if extend:
            self.set_key_selection(self.selected_keys ^ {ref})
        else:
            self.set_key_selection({ref})

    def select_in_rect(self, rect: QRectF) -> None:
        """Select every shown key inside ``rect`` (view coordinates)."""
        chosen = set()
        for key, items in self.items.items():
            channel = items.original
            if channel is None:
                continue
            inside = ((channel.times >= rect.left()) & (channel.times <= rect.right())
                      & (channel.values >= rect.top()) & (channel.values <= rect.bottom()))
            chosen.update((key, int(i)) for i in np.flatnonzero(inside))
        self.set_key_selection(chosen)

    # -- dragging keys ------------------------------------------------------------------------
    def dragging(self) -> bool:
        return self._drag is not None

    def begin_key_drag(self, grabbed: KeyRef) -> None:
        """Start dragging: the grabbed key joins the selection (alone if it was not in it)."""
        if grabbed not in self.selected_keys:
            self.set_key_selection({grabbed})
        motion = self.document.motion
        channels: dict[ChannelKey, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        for key, index in self.selected_keys:
            channel = motion.rotations[key]
            if key not in channels:
                channels[key] = (channel.times.copy(), channel.values.copy(), np.zeros(len(channel), bool))
            channels[key][2][index] = True
        low_free, high_free, low_snap, high_snap = -np.inf, np.inf, -np.inf, np.inf
        for times, _values, moving in channels.values():
            # Each run of moving keys may not reach the nearest key that stays.
            for i in np.flatnonzero(moving):
                if i > 0 and not moving[i - 1]:
                    low_free = max(low_free, times[i - 1] - times[i] + FREE_GAP)
                    low_snap = max(low_snap, times[i - 1] - times[i] + SNAP_GAP)
                if i + 1 < times.size and not moving[i + 1]:
                    high_free = min(high_free, times[i + 1] - times[i] - FREE_GAP)
                    high_snap = min(high_snap, times[i + 1] - times[i] - SNAP_GAP)
        key, index = grabbed
        self._drag = _DragState(grabbed, motion, float(motion.rotations[key].times[index]), channels,
                                low_free, high_free, low_snap, high_snap)
        self.document.begin_gesture()

    def drag_keys_to(self, dt: float, dv: float, free_time: bool = False, lock_axis: bool = False,
                     screen_dx: float | None = None, screen_dy: float | None = None) -> None:
        """Move the dragged keys by ``(dt, dv)`` from where the drag started (live preview).

        ``free_time`` turns off snapping to whole frames; ``lock_axis`` keeps only the
        larger of the two movements (judged on screen when ``screen_dx/dy`` are given).
        """
        drag = self._drag
        if drag is None:
            return
        if lock_axis:
            sx = abs(dt) if screen_dx is None else abs(screen_dx)
            sy = abs(dv) if screen_dy is None else abs(screen_dy)
            if sx >= sy:
                dv = 0.0
            else:
                dt = 0.0
        if free_time:
            low, high = drag.low_free, drag.high_free
        else:
            dt = round(drag.grab_time + dt) - drag.grab_time
            low, high = drag.low_snap, drag.high_snap
            if low > high:  # neighbours closer than a frame: fall back to the free limits
                low, high = drag.low_free, drag.high_free
        dt = float(min(max(dt, low), high)) if low <= high else 0.0
        motion = drag.base
        for key, (times, values, moving) in drag.channels.items():
            channel = Channel.make(times + dt * moving, values + dv * moving)
            motion = motion.with_channel(key[0], key[1], channel)
        drag.moved = True
        self.document.preview(motion)

    def end_key_drag(self) -> None:
        """Finish the drag: one undo step for the whole gesture."""
        drag, self._drag = self._drag, None
        if drag is None:
            return
        count = len(self.selected_keys)
        self.document.end_gesture(f"Move {count} key{'s' if count != 1 else ''}")

    # -- inserting and deleting -------------------------------------------------------------
    def insert_key_near(self, view_pos: QPointF, scene_pos: QPointF, free_time: bool = False) -> bool:
        """Insert a key on the shown curve nearest to ``view_pos`` (within a few pixels).

        The key goes at the clicked time (snapped to a whole frame unless ``free_time``)
        on the unemphasised curve, so the curve keeps its shape. Returns whether a key
        was inserted.
        """
        motion = self.document.motion
        time = float(view_pos.x()) if free_time else float(round(view_pos.x()))
        best: tuple[float, ChannelKey, float] | None = None
        for key in self.items:
            channel = motion.rotations[key]
            value = float(channel.evaluate(np.array([float(view_pos.x())]), motion.interpolant)[0])
            on_scene = self.view_box.mapViewToScene(QPointF(float(view_pos.x()), value))
            distance = abs(on_scene.y() - scene_pos.y())
            if best is None or distance < best[0]:
                best = (distance, key, float(channel.evaluate(np.array([time]), motion.interpolant)[0]))
        if best is None or best[0] > PICK_PIXELS:
            return False
        _distance, key, value = best
        channel = motion.rotations[key]
        if np.any(np.abs(channel.times - time) < 1e-9):
            self.message.emit(f"{key[0]}.{key[1]} already has a key at frame {number(time)}")
            return False
        new_channel = channel.with_inserted(time, value)
        self.document.apply(motion.with_channel(key[0], key[1], new_channel),
                            f"Insert key on {key[0]}.{key[1]}")
        index = int(np.searchsorted(new_channel.times, time))
        self.set_key_selection({(key, index)})
        return True

    def delete_selected(self) -> int:
        """Delete the selected keys (one undo step); a channel keeps at least one key.

        Returns the number of keys deleted.
        """
        motion = self.document.motion
        by_channel: dict[ChannelKey, list[int]] = {}
        for key, index in self.selected_keys:
            by_channel.setdefault(key, []).append(index)
        deleted = 0
        kept_last = []
        for key, indices in by_channel.items():
            channel = motion.rotations[key]
            if len(indices) >= len(channel):
                kept_last.append(f"{key[0]}.{key[1]}")
                indices = sorted(indices)[1:]  # keep the first key: a channel needs one
            if indices:
                motion = motion.with_channel(key[0], key[1], channel.without(indices))
                deleted += len(indices)
        self.selected_keys = set()
        if deleted:
            self.document.apply(motion, f"Delete {deleted} key{'s' if deleted != 1 else ''}")
        if kept_last:
            self.message.emit("kept one key on " + ", ".join(kept_last) + " (a channel needs a key)")
        self.rebuild()
        return deleted

    def handle_key(self, ev: QKeyEvent) -> bool:
        """Editor shortcuts: Delete/Backspace, F/Home (frame all), Escape (cancel a drag)."""
        key = ev.key()
        if key in (Qt.Key.Key_Delete, Qt.Key.Key_Backspace):
            self.delete_selected()
            return True
        if key in (Qt.Key.Key_F, Qt.Key.Key_Home):
            self.frame_all()
            return True
        if key == Qt.Key.Key_Escape and self._drag is not None:
            self._drag = None
            self.document.cancel_gesture()
            return True
        return False


__all__ = ["AXES", "AXIS_COLOURS", "CurveEditor", "KeyHandles", "SITE_SYMBOLS", "sample_grid"]
