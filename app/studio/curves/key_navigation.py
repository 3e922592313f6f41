"""Key navigation and the preview range in the curve editor (issue 26).

- **Jump to keys**: Up / Down with no key selected (with keys selected they nudge values),
  and Ctrl+Up / Ctrl+Down always, move the playhead to the next / previous key frame of the
  shown channels (Blender's Up / Down in the timeline).
- **Preview range**: Ctrl+P sets it to the selected keys' frames, or, with none selected,
  by the next box dragged in the plot (or drag on the dope strip); P on the dope strip (the
  timeline) asks for that drag too, as Blender's timeline does; Alt+P clears it. Playback loops within it
  (:meth:`app.studio.panels.transport.Playhead.set_preview`), the transport bar names it and
  the plot dims the frames outside it. It is kept for the session, per document (opening
  another motion clears it), not written into the motion file.

The rules are :mod:`engine.edits.navigation`; this module maps keys onto them and draws.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QPen
from PySide6.QtWidgets import QGraphicsRectItem

from engine.edits.navigation import PreviewRange, jump_target, key_times, range_from_span, range_of_keys
from engine.method.explain import number

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: The shade over the frames outside the preview range.
DIM_COLOUR = (0, 0, 0, 120)
#: How far the shades reach (frames and degrees): beyond any view.
_FAR = 1e7


class _Shade(QGraphicsRectItem):
    """A dark rectangle over the plot that takes no mouse input."""

    def __init__(self) -> None:
        super().__init__()
        self.setBrush(QBrush(QColor(*DIM_COLOUR)))
        self.setPen(QPen(Qt.PenStyle.NoPen))
        self.setAcceptedMouseButtons(Qt.MouseButton.NoButton)
        self.setAcceptHoverEvents(False)
        self.setZValue(25)  # over the curves and sites, under the playhead (30) and the keys (35)
        self.setVisible(False)


class KeyNavigation(QObject):
    """Jumps and the preview range for ``editor`` (see the module docstring)."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.playhead = editor.playhead
        self.shades = (_Shade(), _Shade())
        for shade in self.shades:
            editor.view_box.addItem(shade, ignoreBounds=True)
        self.boxing = False  # the next box dragged in the plot sets the range
        self.playhead.preview_changed.connect(self._show)
        editor.document.replaced.connect(lambda: self.playhead.set_preview(None))
        self._show(self.playhead.preview)

    # -- jumps -----------------------------------------------------------------------
    def jump(self, direction: int) -> float | None:
        """Move the playhead to the next (``direction`` > 0) or previous key frame of the
        shown channels; returns the frame, or None (said in the status bar) when there is none."""
        motion = self.editor.document.motion
        times = key_times(motion, self.editor.shown_channels())
        target = jump_target(times, self.playhead.frame, direction)
        if target is None:
            where = "after" if direction > 0 else "before"
            self.editor.message.emit(f"no key {where} frame {number(self.playhead.frame)}")
            return None
        self.playhead.go_to(target)
        return target

    # -- the preview range ----------------------------------------------------------------
    def set_range(self) -> None:
        """Ctrl+P: the range of the selected keys, or (none selected) by the next box."""
        editor = self.editor
        if editor.selected_keys:
            preview = range_of_keys(editor.document.motion, editor.selected_keys)
            if preview is None:
                editor.message.emit("select keys on at least two frames to set the preview range")
                return
            self.playhead.set_preview(preview)
            editor.message.emit(f"preview range {preview.label()} (Alt+P clears it)")
            return
        self.ask_for_box()

    def ask_for_box(self) -> None:
        """The next box in the curves (or drag on the dope strip) sets the preview range."""
        editor = self.editor
        if not self.boxing:
            self.boxing = True
            editor.view_box.box_selected.disconnect(editor.select_in_rect)
            editor.view_box.box_selected.connect(self._range_box)
        editor.message.emit("drag over the frames of the preview range, in the curves or on the key strip "
                            "(Alt+P: cancel)")

    def clear_range(self) -> None:
        """Alt+P: no preview range (and no box pending)."""
        self._stop_boxing()
        if self.playhead.preview is not None:
            self.playhead.set_preview(None)
            self.editor.message.emit("preview range cleared")

    def _range_box(self, rect: QRectF, _mode: str) -> None:
        self.set_range_between(rect.left(), rect.right())

    def set_range_between(self, start: float, end: float) -> None:
        """The preview range from frame ``start`` to ``end`` (a box or a drag on the strip,
        rounded out to whole frames); ends a pending box."""
        self._stop_boxing()
        preview = range_from_span(start, end, self.editor.document.motion.frame_range())
        if preview is None:
            self.editor.message.emit("the box holds less than two frames: no preview range")
            return
        self.playhead.set_preview(preview)
        self.editor.message.emit(f"preview range {preview.label()} (Alt+P clears it)")

    def _stop_boxing(self) -> None:
        if self.boxing:
            self.boxing = False
            box = self.editor.view_box.box_selected
            box.disconnect(self._range_box)
            box.connect(self.editor.select_in_rect)

    def _show(self, preview: PreviewRange | None) -> None:
        """Dim the frames outside ``preview`` (nothing without one)."""
        before, after = self.shades
        if preview is None:
            before.setVisible(False)
            after.setVisible(False)
            return
        before.setRect(QRectF(-_FAR, -_FAR, preview.first + _FAR, 2 * _FAR))
        after.setRect(QRectF(preview.last, -_FAR, _FAR - preview.last, 2 * _FAR))
        before.setVisible(True)
        after.setVisible(True)
