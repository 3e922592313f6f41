"""The contact strip under the size plot: when each limb is planted, one labelled row per limb.

A row per effector that has detected contacts (``motion.capture.contacts``) or a
user hold (``motion.planting.holds``), named on the left. Bars:

- **contact** (teal): a detected contact that is planted;
- **hold** (amber): a user hold;
- grey: a contact or hold that is not planted now (its limb switched off, or
  planting off as a whole).

What is planted is exactly ``motion.plant_intervals()``. The strip's time axis is
linked to the curve editor's and shows the same playhead; it is hidden when the
motion has no contacts and no holds. It is redrawn only when the capture or the
planting change, never on a rate step.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtWidgets import QVBoxLayout, QWidget

from app.studio.curves.playhead_line import PlayheadLine
from app.studio.document import Document
from app.studio.panels.transport import Playhead
from engine.model.motion import Motion

#: Bar colours: planted contact, user hold, not planted.
CONTACT_COLOUR = (60, 200, 190)
HOLD_COLOUR = (240, 180, 60)
OFF_COLOUR = (95, 95, 105)
#: Pixels per row (the strip's height follows its row count).
ROW_PIXELS = 18
#: Bar height as a fraction of a row.
BAR_HEIGHT = 0.6

#: One bar: (start frame, end frame, kind) with kind "contact", "hold" or "off".
Bar = tuple[float, float, str]


def contact_rows(motion: Motion) -> dict[str, list[Bar]]:
    """The strip's rows: effector -> bars (see the module docstring), effectors with
    contacts first (in the capture's order), then those with holds only."""
    contacts = motion.capture.contacts if motion.capture is not None else {}
    planted = motion.plant_intervals()
    planting = motion.planting
    rows: dict[str, list[Bar]] = {}
    for effector, spans in contacts.items():
        kind = "contact" if effector in planted and effector not in planting.off else "off"
        rows[effector] = [(float(a), float(b), kind) for a, b in spans]
    for hold in planting.holds:
        kind = "hold" if planting.enabled else "off"
        rows.setdefault(hold.effector, []).append((float(hold.start), float(hold.end), kind))
    return {e: bars for e, bars in rows.items() if bars}


class ContactStrip(QWidget):
    """The contact strip (see the module docstring); ``rows`` is what it draws."""

    def __init__(self, document: Document, playhead: Playhead, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.playhead = playhead
        self.plot = pg.PlotWidget(background=(24, 24, 28))
        self.plot.getPlotItem().setMenuEnabled(False)
        self.plot.setMouseEnabled(x=True, y=False)
        self.plot.enableAutoRange(axis="x", enable=False)
        self.plot.hideButtons()
        self.plot.getAxis("bottom").hide()
        self.plot.getAxis("left").setWidth(110)
        self.plot.getPlotItem().layout.setContentsMargins(0, 0, 4, 0)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.plot)
        self.bars = {kind: pg.BarGraphItem(x0=[], x1=[], y0=[], y1=[], brush=pg.mkBrush(*colour), pen=None)
                     for kind, colour in (("off", OFF_COLOUR), ("contact", CONTACT_COLOUR),
                                          ("hold", HOLD_COLOUR))}
        for item in self.bars.values():
            self.plot.addItem(item)
        self.playhead_line = PlayheadLine(self.plot, playhead, movable=False)
        self.rows: dict[str, list[Bar]] = {}
        self._shown_for: tuple[object, object] | None = None
        document.changed.connect(self.refresh)
        self.refresh()

    def refresh(self) -> None:
        """Redraw when the capture or the planting changed (a few comparisons otherwise)."""
        motion = self.document.motion
        shown_for = (motion.capture, motion.planting)
        last = self._shown_for
        if last is not None and shown_for[0] is last[0] and shown_for[1] == last[1]:
            return
        self._shown_for = shown_for
        self.rows = contact_rows(motion)
        names = list(self.rows)
        for kind, item in self.bars.items():
            spans = [(a, b, i) for i, e in enumerate(names) for a, b, k in self.rows[e] if k == kind]
            # A contact is at least half a frame wide and ends by the last frame (a one-frame
            # motion's is centred on its frame), so no bar runs past the curves' frames.
            first_frame, last_frame = motion.frame_range()
            end = last_frame if last_frame > first_frame else last_frame + 0.25
            x1 = np.array([min(max(b, a + 0.5), max(end, b)) for a, b, _i in spans], dtype=np.float64)
            x0 = np.minimum([a for a, _b, _i in spans], x1 - 0.5) if spans else np.zeros(0)
            y = np.array([i for _a, _b, i in spans], dtype=np.float64)
            item.setOpts(x0=x0, x1=x1, y0=y - BAR_HEIGHT / 2.0, y1=y + BAR_HEIGHT / 2.0)
        self.plot.getAxis("left").setTicks([[(float(i), name) for i, name in enumerate(names)], []])
        self.plot.setYRange(-0.6, max(len(names), 1) - 0.4, padding=0)
        self.setFixedHeight(ROW_PIXELS * len(names) + 8 if names else 0)
        self.setVisible(bool(names))


__all__ = ["ContactStrip", "contact_rows"]
