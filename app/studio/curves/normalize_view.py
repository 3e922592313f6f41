"""Normalize (issue 12): every shown curve drawn in -1..1, so channels of very different
ranges can be compared (N in the curves, View > Normalize curves).

Each channel is scaled by the range of its unemphasised and emphasised curves together
(the same scale for both, so the emphasis keeps its size relative to the motion):
``(value - centre) / half_range``. The view is for reading: while it is on, the
editable curves, handles and markers are hidden (so no key can be dragged in
normalized units) and a note says so; switching it off frames all curves again.
Nothing is computed while it is off.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QObject, Signal

from app.studio.curves.curve_set import CurveSet, dash_mask
from engine.model.motion import ChannelKey

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: Samples per normalized curve.
SAMPLES = 1200


def normalized(original: np.ndarray, emphasised: np.ndarray) -> tuple[float, float]:
    """``(centre, half_range)`` that maps both sample arrays into -1..1 (half range 1 for flat curves)."""
    both = np.concatenate([original, emphasised])
    lo, hi = float(both.min()), float(both.max())
    half = (hi - lo) / 2.0
    return (lo + hi) / 2.0, half if half > 1e-9 else 1.0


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
        self.keys = pg.ScatterPlotItem(size=7, pxMode=True, pen=pg.mkPen(30, 30, 34),
                                       brush=pg.mkBrush(235, 235, 235))
        self._added = False
        editor.document.changed.connect(self._refresh_if_on)
        editor.document.selection_changed.connect(self._refresh_if_on)
        editor.document.replaced.connect(self._refresh_if_on)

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
            for z, item in enumerate((self.originals, self.emphasised, self.keys)):
                item.setZValue(5 + z)
                self.editor.plot.addItem(item)
            self._added = True
        for item in self._editor_items():
            item.setVisible(not on)
        for item in (self.originals, self.emphasised, self.keys):
            item.setVisible(on)
        if on:
            self.refresh()
            self.editor.view_box.setYRange(-1.1, 1.1, padding=0)
            self.editor.message.emit("normalized: each curve in -1..1 (N again to edit)")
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
        self.scales = {}
        for key in shown:
            channel = result.channel(*key)
            o = channel.original.evaluate(grid, motion.interpolant)
            e = channel.emphasised.evaluate(grid, motion.interpolant)
            centre, half = normalized(o, e)
            self.scales[key] = (centre, half)
            originals[key] = (o - centre) / half
            emphasised[key] = (e - centre) / half
            keys = motion.rotations[key]
            kx.append(keys.times)
            ky.append((keys.values - centre) / half)
        self.originals.set_values(originals)
        self.emphasised.set_values(emphasised)
        self.keys.setData(x=np.concatenate(kx) if kx else np.zeros(0),
                          y=np.concatenate(ky) if ky else np.zeros(0))


__all__ = ["NormalizedView", "normalized"]
