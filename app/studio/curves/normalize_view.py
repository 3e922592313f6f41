"""Normalize (issues 12 and 26): every shown curve drawn in -1..1, so channels of very
different ranges can be compared and edited together (N in the curves, View > Normalize curves).

Each channel is scaled by the range of its unemphasised and emphasised curves together
(the same scale for both, so the emphasis keeps its size relative to the motion):
``(value - centre) / half_range`` (the rule: :func:`engine.edits.transform.normalization`).
While it is on, the degree curves, handles and markers are hidden and this view's keys are
the editable ones: click, box-select, drag (Ctrl: free time; Shift: one axis; Escape or a
right click cancels), G / S / R, insert (double-click on a normalized curve) and the snap
commands work in normalized units, each channel's values mapped back through its own range
(:class:`engine.edits.transform.Normalization`). The scales stay as they were for the whole of a
gesture (as Blender keeps a curve's normalization factor while it is transformed), so the keys
stay under the mouse; they are recomputed when it ends. Switching it off frames all curves
again. Nothing is computed while it is off.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QObject, QPointF, Signal

from app.studio.curves.curve_set import CurveSet, dash_mask
from app.studio.curves.key_items import CTRL, SHIFT, KeyHandles
from engine.edits.drag import DragSession
from engine.edits.keys import insert_keys
from engine.edits.snapping import snapped_drag_value
from engine.edits.transform import NORMALIZED_VALUE_STEP, Normalization, normalization, normalized_drag
from engine.model.motion import ChannelKey

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: Samples per normalized curve.
SAMPLES = 1200


#: Pixel distance from a normalized curve within which a double-click inserts a key on it.
PICK_PIXELS = 12.0
SELECTED_BRUSH = pg.mkBrush(255, 220, 40)
KEY_BRUSH = pg.mkBrush(235, 235, 235)


def normalized(original: np.ndarray, emphasised: np.ndarray) -> tuple[float, float]:
    """``(centre, half_range)`` that maps both sample arrays into -1..1 (half range 1 for flat
    curves): :func:`engine.edits.transform.normalization`."""
    return normalization(original, emphasised)


class NormalizedView(QObject):
    """The normalize toggle of one curve editor."""

    toggled = Signal(bool)

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.on = False
        #: Per shown channel, the ``(centre, half_range)`` last used.
        self.scales: dict[ChannelKey, tuple[float, float]] = {}
        # Its own items, added to the plot the first time it is switched on.
        self.originals = CurveSet()
        self.emphasised = CurveSet()
        # The keys in normalized units: handles as the editor's (click, box, drag, menu).
        self.keys = KeyHandles()
        self.keys.setSize(9)
        self.keys.setPen(pg.mkPen(30, 30, 34))
        self.keys.opts["tip"] = self._tip  # the drawn value and the degrees it stands for
        self._drag: DragSession | None = None
        self._added = False
        self.keys.key_clicked.connect(
            lambda ref, mods: editor.click_key(ref, bool(mods & SHIFT), bool(mods & CTRL)))
        self.keys.drag_started.connect(self._begin_drag)
        self.keys.drag_moved.connect(self._drag_to)
        self.keys.drag_finished.connect(self._end_drag)
        self.keys.drag_cancelled.connect(self._cancel_drag)
        self.keys.menu_requested.connect(lambda ref, pos: editor.interpolation.open_key_menu(ref, pos))
        editor.keys_selected.connect(self._restyle)
        editor.document.changed.connect(self._refresh_if_on)
        editor.document.selection_changed.connect(self._refresh_if_on)
        editor.document.replaced.connect(self._refresh_if_on)
        editor.document.gesture_ended.connect(self._refresh_if_on)

    def _tip(self, x: float, y: float, data: tuple[ChannelKey, int]) -> str:
        (obj, axis), index = data
        real = float(self.normalization().to_real((obj, axis), y))
        return (f"{obj}.{axis} key {index}: frame {x:.4g}, {y:.3g} normalized ({real:.4g}°)\n"
                "(drag; Ctrl: free time; Shift: one axis)")

    # -- editing in normalized units ----------------------------------------------------
    def normalization(self) -> Normalization:
        """The scales in use, as the engine's mapping."""
        return Normalization(dict(self.scales))

    def shown_key_values(self) -> dict[ChannelKey, np.ndarray] | None:
        """Per shown channel, its key values as drawn (None while off: the degrees are drawn)."""
        if not self.on:
            return None
        motion = self.editor.document.motion
        return self.normalization().shown_values(motion, [k for k in self.scales if k in motion.rotations])

    def _begin_drag(self, ref: tuple[ChannelKey, int]) -> None:
        editor = self.editor
        editor.begin_key_drag(ref)
        if editor.dragging():
            self._drag = DragSession.start(editor.document.motion, editor.selected_keys, ref)

    def _drag_to(self, dt: float, dv: float, free_time: bool, lock_axis: bool, sx: float, sy: float) -> None:
        drag = self._drag
        if drag is None:
            return
        norm = self.normalization()
        if self.editor.transform.snapping:  # the Snap toggle: the grabbed key on a whole normalized step
            key, index = drag.grabbed
            shown = float(norm.to_shown(key, drag.base.rotations[key].values[index]))
            dv = snapped_drag_value(shown, dv, NORMALIZED_VALUE_STEP)
        self.editor.document.preview(normalized_drag(drag, norm, dt, dv, free_time, lock_axis, sx, sy))

    def _end_drag(self) -> None:
        self._drag = None
        self.editor.end_key_drag()

    def _cancel_drag(self) -> None:
        self._drag = None
        self.editor.cancel_key_drag()

    def insert_key_near(self, view_pos: QPointF, scene_pos: QPointF, free_time: bool = False) -> bool:
        """A double-click in the normalized view: a key on the normalized curve nearest to the
        click (within :data:`PICK_PIXELS`), at the clicked frame (whole unless ``free_time``)."""
        editor = self.editor
        motion = editor.document.motion
        x = float(view_pos.x())
        best: tuple[float, ChannelKey] | None = None
        norm = self.normalization()
        for key in editor.editable_channels():
            if key not in self.scales:
                continue
            value = float(motion.rotations[key].evaluate(np.array([x]), motion.interpolant)[0])
            shown = float(norm.to_shown(key, value))
            distance = abs(editor.view_box.mapViewToScene(QPointF(x, shown)).y() - scene_pos.y())
            if best is None or distance < best[0]:
                best = (distance, key)
        if best is None or best[0] > PICK_PIXELS:
            return False
        key = best[1]
        time = x if free_time else float(round(x))
        return editor.apply_edit(insert_keys(motion, [key], time), f"Insert key on {key[0]}.{key[1]}")

    def _restyle(self) -> None:
        if not self.on or not len(self.keys.data):
            return
        selected = self.editor.selected_keys
        brushes = [SELECTED_BRUSH if tuple(ref) in selected else KEY_BRUSH for ref in self.keys.data["data"]]
        self.keys.setBrush(brushes)

    def _editor_items(self) -> list[Any]:
        e = self.editor
        return [e.capture_lines, e.original_curves, e.live_originals, e.emphasised_curves, e.live_emphasised,
                e.key_handles, e.live_handles, e.site_markers, e.live_sites, e.site_controls.overlay]

    def toggle(self) -> None:
        self.set_on(not self.on)

    def set_on(self, on: bool) -> None:
        """Show the normalized curves (True) or the editable ones again (False)."""
        if on == self.on:
            return
        self.on = on
        if not self._added:
            items: tuple[Any, ...] = (self.originals, self.emphasised, self.keys)
            for z, item in enumerate(items):
                item.setZValue(5 + z)
                self.editor.plot.addItem(item)
            self.keys.setZValue(35)  # above the playhead (30), as the editor's keys
            self._added = True
        for item in self._editor_items():
            item.setVisible(not on)
        for item in (self.originals, self.emphasised, self.keys):
            item.setVisible(on)
        if on:
            self.refresh()
            self.editor.view_box.setYRange(-1.1, 1.1, padding=0)
            self.editor.message.emit("normalized: each curve in -1..1, keys edited in these units "
                                     "(N again: degrees)")
        else:
            self.scales = {}
            self.editor.frame_all()
        self.editor.plot.invalidate_static()
        self.toggled.emit(on)

    def _refresh_if_on(self, *_args: object) -> None:
        if self.on:
            self.refresh()

    def refresh(self) -> None:
        """Recompute the normalized curves of the shown channels."""
        editor = self.editor
        editor.hide_site_labels()  # the editable curves' names sit at their own values
        result = editor.document.result()
        motion = result.motion
        shown = [k for k in editor.shown_channels() if k in motion.rotations]
        lo, hi = motion.frame_range()
        grid = np.linspace(lo, max(hi, lo + 1.0), SAMPLES)
        colours = editor.channel_colours
        pens = [pg.mkPen(colours.get(k, (200, 200, 200)), width=1.0) for k in shown]
        self.originals.set_curves(shown, pens)
        self.emphasised.set_curves(shown, [pg.mkPen(p.color(), width=2.0) for p in pens])
        self.originals.set_grid(grid, dash_mask(grid.size, float(grid[-1] - grid[0]),
                                                max(float(editor.view_box.width()), 100.0)))
        self.emphasised.set_grid(grid)
        originals, emphasised, kx, ky = {}, {}, [], []
        refs: list[tuple[ChannelKey, int]] = []
        # Mid-gesture the scales stay (the keys stay under the mouse); recomputed at its end.
        keep = dict(self.scales) if editor.document.in_gesture() else {}
        self.scales = {}
        for key in shown:
            channel = result.channel(*key)
            o = channel.original.evaluate(grid, motion.interpolant)
            e = channel.emphasised.evaluate(grid, motion.interpolant)
            centre, half = keep[key] if key in keep else normalized(o, e)
            self.scales[key] = (centre, half)
            originals[key] = (o - centre) / half
            emphasised[key] = (e - centre) / half
            keys = motion.rotations[key]
            kx.append(keys.times)
            ky.append((keys.values - centre) / half)
            refs.extend((key, i) for i in range(len(keys)))
        self.originals.set_values(originals)
        self.emphasised.set_values(emphasised)
        data: np.ndarray[Any, Any] = np.empty(len(refs), dtype=np.object_)
        for i, ref in enumerate(refs):
            data[i] = ref
        selected = editor.selected_keys
        self.keys.setData(x=np.concatenate(kx) if kx else np.zeros(0),
                          y=np.concatenate(ky) if ky else np.zeros(0), data=data,
                          brush=[SELECTED_BRUSH if ref in selected else KEY_BRUSH for ref in refs])


__all__ = ["NormalizedView", "normalized"]
