"""Pre and post infinity in the curve editor: the Extrapolation menu (Channel menu, Shift+E in
the curves), the curves drawn on beyond the keys (dimmed), playback past the keys.

The rules are :mod:`engine.edits.extrapolation` (which channels, which modes) and
:mod:`engine.model.extrapolation` (the curves); this module maps input onto them:

* Channel > Extrapolation and Shift+E (Blender's Extrapolation Mode menu): Constant, Linear,
  Make Cyclic, Make Cyclic with Offset, Clear Cyclic on the channels of the selected keys (every
  shown, unlocked channel when none is selected) and their objects' translations, one undo step;
* while a shown channel extrapolates, the curves are drawn over the whole view and the time
  before the motion's first key and after its last is shaded (the curves there dimmed);
* *Play on past the keys* makes the playback range three times the keyed range, so a cyclic
  channel plays as a loop (a walk with offset walks on); off, the keyed range again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pyqtgraph as pg
from PySide6.QtCore import QObject, QPoint, Signal
from PySide6.QtGui import QAction, QCursor
from PySide6.QtWidgets import QMenu, QWidget

from engine.edits.extrapolation import EXTRAPOLATION_CHOICES, ExtrapolationCommand, set_extrapolation
from engine.errors import EditError
from engine.model.extrapolation import NO_EXTRAPOLATION
from engine.model.motion import ChannelKey, Motion

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: The shade over the curves beyond the keys.
SHADE = (10, 10, 14, 120)
#: With Play on past the keys, the playback range is this many keyed ranges.
PLAY_ON_RANGES = 3.0
#: How far beyond the keys the curves may be drawn (in keyed ranges; the view clips it).
DRAWN_RANGES = 100.0


class ExtrapolationMenu(QObject):
    """The editor's extrapolation commands, menu, shading and play-on switch (one per editor;
    reaches it through its public names only).

    Signals
    -------
    range_changed()
        The playback range changed (the window's transport updates its frame box).
    """

    range_changed = Signal()

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.last_menu: QMenu | None = None  # the Shift+E menu shown last (tests read it)
        self.shades = [pg.LinearRegionItem(values=(0.0, 1.0), movable=False, brush=SHADE, pen=pg.mkPen(None))
                       for _side in range(2)]
        for shade in self.shades:
            shade.setZValue(25)  # over the curves (5, 6), under the playhead (30) and the keys (35)
            shade.setVisible(False)
            editor.plot.addItem(shade, ignoreBounds=True)
        self.play_on = QAction(f"Play on past the keys ({PLAY_ON_RANGES:g}x the keyed range)", self)
        self.play_on.setCheckable(True)
        self.play_on.toggled.connect(self._set_play_range)
        editor.document.changed.connect(self.refresh)
        editor.document.replaced.connect(self._on_replaced)

    # -- what is extrapolated -----------------------------------------------------------
    def extrapolates(self, motion: Motion) -> bool:
        """Whether a shown channel of ``motion`` goes on beyond its keys other than held
        (a capture's curves are sampled by its layer, not extrapolated)."""
        if motion.capture is not None:
            return False
        return any(motion.rotations[k].extrapolation != NO_EXTRAPOLATION
                   for k in self.editor.shown_channels() if k in motion.rotations)

    def drawn_range(self, motion: Motion) -> tuple[float, float]:
        """The frames the curves are drawn over (the view clips them): the motion's frame
        range, widened far beyond it while a shown channel extrapolates."""
        lo, hi = motion.frame_range()
        if not self.extrapolates(motion):
            return lo, hi
        reach = DRAWN_RANGES * max(hi - lo, 1.0)
        return lo - reach, hi + reach

    def refresh(self) -> None:
        """Shade beyond the keys while a shown channel extrapolates; keep the play-on range."""
        motion = self.editor.document.motion
        on = self.extrapolates(motion)
        lo, hi = motion.frame_range()
        reach = DRAWN_RANGES * max(hi - lo, 1.0) * 2.0
        for shade, region in zip(self.shades, ((lo - reach, lo), (hi, hi + reach)), strict=True):
            if on and tuple(shade.getRegion()) != region:
                shade.setRegion(region)
            shade.setVisible(on)
        if self.play_on.isChecked():
            self._set_play_range(True)

    def _on_replaced(self) -> None:
        self.play_on.setChecked(False)
        self.refresh()

    def _set_play_range(self, on: bool) -> None:
        motion = self.editor.document.motion
        lo, hi = motion.frame_range()
        last = lo + PLAY_ON_RANGES * (hi - lo) if on else hi
        playhead = self.editor.playhead
        if (playhead.first, playhead.last) != (lo, last):
            playhead.set_range(lo, last, motion.fps)
            self.range_changed.emit()

    # -- the command: one undo step -------------------------------------------------------
    def targets(self) -> list[ChannelKey]:
        """The channels of the selected keys; every shown, unlocked channel when none is selected."""
        editor = self.editor
        if editor.selected_keys:
            return list(dict.fromkeys(key for key, _i in sorted(editor.selected_keys)))
        return editor.editable_channels()

    def apply(self, command: ExtrapolationCommand) -> int:
        """Apply ``command`` to :meth:`targets` (one undo step); returns the channels changed."""
        editor = self.editor
        try:
            result = set_extrapolation(editor.document.motion, self.targets(), command)
        except EditError as exc:
            editor.message.emit(str(exc))
            return 0
        editor.message.emit(result.note)
        if result.motion is not editor.document.motion:
            editor.document.apply(result.motion, dict(EXTRAPOLATION_CHOICES)[command])
        return result.count

    def fill_menu(self, menu: QMenu) -> None:
        """The commands, then the play-on switch."""
        for command, label in EXTRAPOLATION_CHOICES:
            action = QAction(label, menu)
            action.setData(command)
            action.triggered.connect(lambda _checked=False, c=command: self.apply(c))
            menu.addAction(action)
        menu.addSeparator()
        menu.addAction(self.play_on)

    def menu(self, parent: QWidget | None = None) -> QMenu:
        """Channel > Extrapolation (Shift+E in the curves)."""
        menu = QMenu("E&xtrapolation (Shift+E in the curves)", parent or self.editor)
        self.fill_menu(menu)
        return menu

    def open_menu(self, screen_pos: QPoint | None = None) -> None:
        """Shift+E: the Extrapolation Mode menu at the pointer."""
        menu = self.menu()
        menu.setTitle("Extrapolation Mode")
        self.last_menu = menu
        menu.popup(screen_pos if screen_pos is not None else QCursor.pos())


__all__ = ["ExtrapolationMenu"]
