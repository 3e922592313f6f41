"""Dashed curves as Qt paths, built from numpy without the gaps' samples.

:class:`~app.studio.curves.curve_set.CurveSet` draws an unemphasised curve as one polyline
with gaps (one ``connect`` flag per sample: it joins the next one). pyqtgraph's
``arrayToQPath(x, y, connect=flags)`` hands Qt every sample, a ``MoveTo`` for each one that
starts nothing, and Qt's reader folds each run of ``MoveTo`` into its last one while it reads
them: half the samples of a dashed curve are read only to be dropped, and reading is what a
path costs. A :class:`DashTemplate` keeps, once per grid, the elements that remain (which
samples, of which kind, their times) as Qt's stream format; each curve then writes only its
values, so Qt reads the elements it keeps and nothing else. The path is the same, element for
element, as pyqtgraph's (tests/app/studio/curves/test_dashed_paths.py), so the same pixels.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from PySide6.QtCore import QByteArray, QDataStream
from PySide6.QtGui import QPainterPath

#: One element of Qt's QPainterPath stream: its kind (0 MoveTo, 1 LineTo), x, y, big-endian.
_ELEMENT = np.dtype([("c", ">i4"), ("x", ">f8"), ("y", ">f8")])
#: Before the elements their count, after them ``cStart`` and the fill rule (as pyqtgraph writes).
_HEAD, _TAIL = 4, 8


class DashTemplate:
    """The path elements of a dashed polyline over sample times ``x`` with joins ``connect``
    (``connect[i]``: sample ``i`` joins ``i + 1``; the last flag is not read), values to come.

    The elements are those Qt keeps from pyqtgraph's ``arrayToQPath(x, y, connect=connect,
    finiteCheck=False)``: every sample a line reaches, every sample a line starts from, and the
    last sample (a trailing ``MoveTo`` when it is in a gap). Values must be finite (the
    curves' samples are).
    """

    def __init__(self, x: npt.NDArray[np.float64],
                 connect: npt.NDArray[np.bool_] | npt.NDArray[np.int8]) -> None:
        n = int(x.size)
        joins = np.asarray(connect).astype(bool)[:n]
        line_to = np.zeros(n, dtype=bool)
        line_to[1:] = joins[:-1]  # reached by a line from the sample before
        starts = np.ones(n, dtype=bool)  # a MoveTo Qt keeps: the next sample is reached from it, or the last
        starts[:-1] = joins[:-1]
        self.index = np.flatnonzero(line_to | starts)
        record = np.zeros(_HEAD + self.index.size * _ELEMENT.itemsize + _TAIL, dtype=np.uint8)
        record[:_HEAD] = np.frombuffer(np.array([self.index.size], dtype=">i4").tobytes(), dtype=np.uint8)
        elements = self._elements(record)
        elements["c"] = line_to[self.index]
        elements["x"] = x[self.index]
        self._record = record
        self.count = n

    def _elements(self, record: npt.NDArray[np.uint8]) -> npt.NDArray[np.void]:
        return np.frombuffer(record.data, dtype=_ELEMENT, count=self.index.size, offset=_HEAD)

    def path(self, y: npt.NDArray[np.float64]) -> QPainterPath:
        """The path through values ``y`` (one per sample of the template's grid)."""
        if self.count == 0:
            return QPainterPath()
        record = self._record.copy()
        self._elements(record)["y"] = y[self.index]
        path = QPainterPath()
        stream = QDataStream(QByteArray(record.tobytes()))
        stream >> path  # noqa: B015 (Qt's stream operator reads into the path)
        return path


__all__ = ["DashTemplate"]
