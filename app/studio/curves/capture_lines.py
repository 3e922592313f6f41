"""Motion capture in the curve editor: the dense capture line and the offset layer.

A motion read from capture keeps its dense per-frame series (``motion.capture``) and
is emphasised as an offset layer on it (:func:`engine.method.emphasis.sample`): the
figure shows ``capture + I - B`` unemphasised and ``capture + E - B`` emphasised,
with I the interpolated keys, E the emphasised curve through them and B the keys
extracted from the capture (the channel's ``Capture.baseline``; its current keys
when it has none). So that the editor draws what the figures do:

- :class:`CaptureLines` draws each shown channel's capture as a thin, faint line in
  the channel's colour under the keys and curves. It changes only with the motion's
  capture and the shown channels, and is painted in the editor's static layer
  (never on a rate step).
- :class:`CaptureLayer` gives ``capture - B`` on the editor's sample grid per
  channel, which the editor adds to I and E (and to the site markers) so that its
  dashed and solid curves are the figure's unemphasised and emphasised angles.
  It is computed once per grid and channel change and reused on every rate step.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt
import pyqtgraph as pg
from PySide6.QtCore import QRectF
from PySide6.QtGui import QColor, QPainter, QPen, QPolygonF
from PySide6.QtWidgets import QStyleOptionGraphicsItem, QWidget

from engine.method.sampling import capture_baseline, capture_offset
from engine.model.motion import Capture, ChannelKey, Motion

FloatArray = npt.NDArray[np.float64]
#: Opacity (0-255) of the capture lines: faint, so the keys and curves read over them.
CAPTURE_ALPHA = 110


def capture_pen(rgb: tuple[int, int, int]) -> QPen:
    """The thin, faint pen of a capture line in colour ``rgb`` (1 px, cosmetic)."""
    pen = QPen(QColor(*rgb, CAPTURE_ALPHA))
    pen.setWidthF(1.0)
    pen.setCosmetic(True)
    return pen


class CaptureLines(pg.GraphicsObject):
    """The dense capture series of the shown channels as thin polylines.

    :meth:`show` takes the motion's capture and the shown channels; it rebuilds the
    lines only when those differ from what is drawn (compared by identity of the
    series), so calling it on every document change costs a few comparisons.
    ``on_change`` (if set) is called after every change (the editor's static layer).
    """

    def __init__(self, colour_of: Callable[[ChannelKey], tuple[int, int, int]]) -> None:
        super().__init__()
        self.on_change: Callable[[], None] | None = None
        self._colour_of = colour_of
        self._frames: FloatArray | None = None
        self._series: list[tuple[ChannelKey, FloatArray]] = []
        self._lines: list[tuple[QPen, QPolygonF]] = []
        self._rect = QRectF()

    def channels(self) -> list[ChannelKey]:
        """The channels whose capture is drawn, in drawing order."""
        return [key for key, _series in self._series]

    def line_data(self, key: ChannelKey) -> tuple[FloatArray, FloatArray]:
        """``(frames, degrees)`` of the capture line drawn for channel ``key``."""
        assert self._frames is not None
        return self._frames, dict(self._series)[key]

    def pen(self, key: ChannelKey) -> QPen:
        return self._lines[self.channels().index(key)][0]

    def show(self, capture: Capture | None, keys: Sequence[ChannelKey]) -> bool:
        """Draw the capture lines of ``keys`` (those ``capture`` has); returns whether
        the drawing changed."""
        frames = None if capture is None else np.asarray(capture.frames, dtype=np.float64)
        wanted = [] if capture is None else [(k, capture.rotations[k])
                                             for k in keys if k in capture.rotations]
        same_frames = (frames is None) == (self._frames is None) and (
            frames is None or self._frames is None or frames is self._frames
            or np.array_equal(frames, self._frames))
        if same_frames and len(wanted) == len(self._series) and all(
                a[0] == b[0] and a[1] is b[1] for a, b in zip(wanted, self._series, strict=True)):
            return False
        self._frames = frames
        self._series = [(k, np.asarray(s, dtype=np.float64)) for k, s in wanted]
        self._lines = []
        lo, hi = np.inf, -np.inf
        if frames is not None:
            for key, series in self._series:
                if series.shape != frames.shape:
                    continue
                self._lines.append((capture_pen(self._colour_of(key)),
                                    pg.functions.arrayToQPolygonF(frames, series)))
                finite = series[np.isfinite(series)]
                if finite.size:
                    lo, hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
        self._rect = (QRectF(float(frames[0]), lo, float(frames[-1] - frames[0]), hi - lo)
                      if frames is not None and frames.size and lo <= hi and self._lines else QRectF())
        self.prepareGeometryChange()
        self.informViewBoundsChanged()
        self.update()
        if self.on_change is not None:
            self.on_change()
        return True

    def value_range(self) -> tuple[float, float] | None:
        """Lowest and highest drawn angle, None when nothing is drawn."""
        return None if self._rect.isNull() else (self._rect.top(), self._rect.bottom())

    # -- QGraphicsItem / pyqtgraph ------------------------------------------------------------
    def dataBounds(self, ax: int, frac: float = 1.0, orthoRange: object = None) -> tuple[float, float] | None:  # noqa: N802, N803 (pyqtgraph's API)
        if self._rect.isNull():
            return None
        r = self._rect
        return (r.left(), r.right()) if ax == 0 else (r.top(), r.bottom())

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt override)
        return QRectF(self._rect)

    def paint(self, painter: QPainter, option: QStyleOptionGraphicsItem,
              widget: QWidget | None = None) -> None:
        for pen, line in self._lines:
            painter.setPen(pen)
            painter.drawPolyline(line)


class CaptureLayer:
    """``capture(t) - B(t)`` per channel on the editor's sample grid (see the module
    docstring): what turns the keyed curves I and E into the figure's angles.

    Cached per channel by the grid and what the value depends on (the capture series,
    the baseline, or the current keys for a channel without one), so a rate step
    only looks it up.
    """

    def __init__(self) -> None:
        self._cache: dict[ChannelKey, tuple[tuple[object, ...], FloatArray]] = {}

    def offset(self, motion: Motion, key: ChannelKey, grid: FloatArray, grid_id: int) -> FloatArray | None:
        """The offset of channel ``key`` at ``grid`` (``grid_id`` names the grid), None when
        the motion has no capture of it."""
        cap = motion.capture
        base = capture_baseline(motion, key)  # the engine's rule (engine.method.sampling)
        if cap is None or base is None:
            if cap is None or key not in cap.rotations:
                self._cache.pop(key, None)
            return None
        depends = (grid_id, cap.rotations[key], base, cap.frames, motion.interpolant)
        hit = self._cache.get(key)
        if hit is not None and len(hit[0]) == len(depends) and all(
                a is b for a, b in zip(hit[0], depends, strict=True)):
            return hit[1]
        values = capture_offset(motion, key, grid)
        assert values is not None
        values.setflags(write=False)
        self._cache[key] = (depends, values)
        return values

    def at(self, key: ChannelKey, grid: FloatArray, grid_id: int,
           times: FloatArray | float) -> FloatArray | float:
        """The offset of ``key`` computed last on grid ``grid_id`` (``grid``), at ``times``
        (0 without one)."""
        hit = self._cache.get(key)
        if hit is None or hit[0][0] != grid_id or hit[1].shape != grid.shape or grid.size == 0:
            return 0.0
        return np.interp(times, grid, hit[1])

    def forget(self, keep: Sequence[ChannelKey]) -> None:
        """Drop the offsets of channels not in ``keep``."""
        wanted = set(keep)
        for key in [k for k in self._cache if k not in wanted]:
            del self._cache[key]


__all__ = ["CAPTURE_ALPHA", "CaptureLayer", "CaptureLines", "capture_pen"]
