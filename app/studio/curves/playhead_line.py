"""The playhead as a vertical line on a plot, shared by the curve editor, the size plot
and the contact strip: it follows the transport's frame, and dragging it scrubs."""

from __future__ import annotations

from typing import Any

import pyqtgraph as pg

from app.studio.panels.transport import Playhead

PLAYHEAD_PEN = pg.mkPen(255, 210, 0, width=2)
PLAYHEAD_HOVER_PEN = pg.mkPen(255, 255, 120, width=3)


class PlayheadLine(pg.InfiniteLine):
    """A vertical line at ``playhead``'s frame on ``plot``.

    It moves with the playhead (without echoing the move back); when ``movable``, a drag
    pauses playback and scrubs to the whole frame nearest the line, which then snaps there.
    """

    def __init__(self, plot: Any, playhead: Playhead, movable: bool = True, z: float | None = None,
                 hover: bool = False) -> None:
        super().__init__(pos=playhead.frame, angle=90, movable=movable, pen=PLAYHEAD_PEN,
                         hoverPen=PLAYHEAD_HOVER_PEN if hover else None)
        self.playhead = playhead
        if z is not None:
            self.setZValue(z)
        plot.addItem(self, ignoreBounds=True)
        if movable:
            self.sigPositionChanged.connect(self._scrub)
        playhead.frame_changed.connect(self.show_frame)

    def show_frame(self, frame: float) -> None:
        """Put the line at ``frame`` without emitting a scrub."""
        self.blockSignals(True)
        self.setValue(frame)
        self.blockSignals(False)

    def _scrub(self) -> None:
        self.playhead.pause()
        self.playhead.set_frame(round(float(self.value())))
        self.show_frame(self.playhead.frame)
