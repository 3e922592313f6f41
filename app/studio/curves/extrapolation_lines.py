"""A cyclic capture's curves beyond its frames, drawn to the view's edges (issue 26).

A keyed motion's curves are drawn on beyond its keys by the editor's own curves (the sample grid
widens to the view while a channel extrapolates: :mod:`app.studio.curves.extrapolation_menu`). A
motion with a capture has data only over the capture's frames; when every rotation channel
repeats on a side (Make Cyclic on the figure: :class:`engine.method.infinity.CaptureCycle`), the
figure plays on beyond them, and this module draws each shown channel's unemphasised (dashed)
and emphasised curve there, from the view's edge to the capture's, on each repeating side, under
the same shade as a keyed motion's curves beyond its keys (so dimmed, as Blender shades the time
outside the scene's range). The values are
:func:`engine.method.capture_infinity.capture_cycle_curves`: this module only chooses the times
(about one a pixel of the part in view) and draws.

Redrawn after every document change (so a key drag moves the repetitions live) and when the view
pans or zooms (once per burst of range changes); with no capture, or one that repeats on no side,
it hides its items and computes nothing (a comparison per document change); the normalized view
(N), which draws curves of its own, hides them too.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QObject, QTimer

from app.studio.curves.curve_editor import WIDE_CURVES_UP_TO
from app.studio.curves.curve_set import CurveSet, dash_mask
from app.studio.curves.extrapolation_menu import DRAWN_RANGES, SHADE
from engine.method.capture_infinity import capture_cycle_curves, capture_layers, cycle_frames, cycle_ranges
from engine.method.infinity import capture_cycle
from engine.method.sampling import capture_baseline
from engine.model.motion import ChannelKey

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: Opacity (0-255) of the curves beyond the capture (the shade over them dims them).
BEYOND_ALPHA = 255
#: Samples a pixel of the part in view (and at most this many a frame: 4).
SAMPLES_PER_FRAME = 4.0


class ExtrapolationLines(QObject):
    """The two curve sets (unemphasised dashed, emphasised solid) beyond a cyclic capture."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.originals = CurveSet()
        self.originals.setZValue(5)
        self.emphasised = CurveSet()
        self.emphasised.setZValue(6)
        for item in (self.originals, self.emphasised):
            item.setVisible(False)
            editor.plot.addItem(item, ignoreBounds=True)
        #: The shade over each repeating side (before, after), as the extrapolation menu's.
        self.shades = [pg.LinearRegionItem(values=(0.0, 1.0), movable=False, brush=SHADE, pen=pg.mkPen(None))
                       for _side in range(2)]
        for shade in self.shades:
            shade.setZValue(25)  # over the curves, under the playhead and the keys
            shade.setVisible(False)
            editor.plot.addItem(shade, ignoreBounds=True)
        self._layout: tuple[tuple[ChannelKey, tuple[int, int, int]], ...] = ()
        self._pending = False
        # The offset layers at the drawn times, kept while the times, the capture and the
        # channels' baselines stay (a key drag changes none of them).
        self._layers: tuple[tuple[object, ...], np.ndarray] | None = None
        editor.document.changed.connect(self.refresh)
        editor.document.replaced.connect(self.refresh)
        editor.document.selection_changed.connect(self.refresh)
        editor.view_box.sigRangeChanged.connect(lambda *_args: self._schedule())
        editor.normalize.toggled.connect(lambda _on: self.refresh())  # N shows its own curves

    def _schedule(self) -> None:
        if not self._pending and self.editor.document.motion.capture is not None:
            self._pending = True
            QTimer.singleShot(0, self.refresh)

    def _hide(self) -> None:
        for item in (self.originals, self.emphasised, *self.shades):
            if item.isVisible():
                item.setVisible(False)

    def _shade(self, span: tuple[float, float], repeats: tuple[bool, bool]) -> None:
        f0, f1 = span
        reach = DRAWN_RANGES * max(f1 - f0, 1.0) * 2.0
        for shade, region, on in zip(self.shades, ((f0 - reach, f0), (f1, f1 + reach)), repeats, strict=True):
            if on and tuple(shade.getRegion()) != region:
                shade.setRegion(region)
            if shade.isVisible() != on:
                shade.setVisible(on)

    def frames(self) -> np.ndarray:
        """The times drawn now (both sides, increasing; empty when nothing is drawn)."""
        drawn = bool(self._layout) and self.originals.isVisible()
        return self.originals.curve_data(self._layout[0][0])[0] if drawn else np.zeros(0)

    def refresh(self) -> None:
        """Draw the shown channels beyond the capture on its repeating sides, in view."""
        self._pending = False
        editor = self.editor
        motion = editor.document.motion
        if motion.capture is None or editor.normalize.on:
            self._hide()
            return
        cycle = capture_cycle(motion)
        keys = [key for key in editor.items if key in motion.rotations]
        if cycle is None or not keys:
            self._hide()
            return
        self._shade(cycle.span, cycle.repeats)
        (x0, x1), _ = editor.view_box.viewRange()
        sides = [side for side in cycle_ranges(cycle, (float(x0), float(x1))) if side is not None]
        if not sides:
            for item in (self.originals, self.emphasised):
                if item.isVisible():
                    item.setVisible(False)
            return
        pixels = max(float(editor.view_box.width()), 100.0)
        per_frame = min(pixels / max(float(x1 - x0), 1e-9), SAMPLES_PER_FRAME)
        parts = [np.linspace(a, b, max(int((b - a) * per_frame), 1) + 1) for a, b in sides]
        grid = np.concatenate(parts)
        dashes = np.concatenate([dash_mask(p.size, float(p[-1] - p[0]), (p[-1] - p[0]) * pixels / (x1 - x0))
                                 for p in parts])
        joins = np.ones(grid.size, dtype=bool)
        if len(parts) == 2:  # the two sides are not joined across the capture
            dashes[parts[0].size - 1] = joins[parts[0].size - 1] = False
        result = editor.document.result()
        rows = {key: i for i, key in enumerate(result.keys)}
        depends = (tuple((float(p[0]), float(p[-1]), p.size) for p in parts), cycle.span, tuple(keys),
                   motion.capture, *(capture_baseline(motion, k) for k in keys))
        kept = self._layers
        if kept is None or len(kept[0]) != len(depends) or not all(
                a is b or (i < 3 and a == b) for i, (a, b) in enumerate(zip(kept[0], depends, strict=True))):
            kept = self._layers = (depends, capture_layers(motion, keys, cycle_frames(cycle, grid)[0]))
        curves = capture_cycle_curves(motion, result.emphasised, [rows[k] for k in keys], keys, grid, cycle,
                                      kept[1])
        assert curves is not None
        layout = tuple((key, editor.channel_colours.get(key, (200, 200, 200))) for key in keys)
        if layout != self._layout:
            self._layout = layout
            wide = 2.0 if len(keys) <= WIDE_CURVES_UP_TO else 1.0  # as the editor's own curves
            for item, width in ((self.originals, 1.0), (self.emphasised, wide)):
                item.set_curves(keys, [pg.mkPen((*rgb, BEYOND_ALPHA), width=width) for _k, rgb in layout])
        for item, values, connect in ((self.originals, curves.original, dashes),
                                      (self.emphasised, curves.emphasised, joins)):
            if item.values_of(keys[0]) is None or not np.array_equal(item.x, grid):
                item.set_grid(grid, connect)
                item.set_values(dict(zip(keys, values, strict=True)))
                continue
            # The same times (a key drag): only the curves that moved are rebuilt.
            changed = {}
            for key, row in zip(keys, values, strict=True):
                drawn = item.values_of(key)
                if drawn is None or not np.array_equal(drawn, row):
                    changed[key] = row
            if changed:
                item.set_values(changed)
        for item in (self.originals, self.emphasised):
            if not item.isVisible():
                item.setVisible(True)


__all__ = ["BEYOND_ALPHA", "ExtrapolationLines"]
