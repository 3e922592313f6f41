"""The selected Bézier handles of the curve editor: several handles dragged at once, as in
Blender's Graph Editor (issue 26).

The handles drawn are those of the selected Bézier keys (:mod:`app.studio.curves.handle_items`);
among them a set of handle ends is *selected*, drawn orange (Blender's selected-handle colour):

* a click on a handle end selects it alone; **Shift+click** adds it or takes it away;
* a box (left-drag on empty space) selects the handle ends inside it as well as the keys:
  plain replaces both selections, **Shift** adds, **Ctrl** removes; the keys of the boxed
  handles stay selected (their handles are drawn only while they are);
* dragging a **selected** handle end moves every selected handle by the same offset (each
  key's types as Blender changes them, :mod:`engine.edits.handle_group`), one undo step;
  dragging an unselected one selects it alone first and moves it alone (Blender's
  click-drag); Escape or a right click cancels exactly;
* handles that are no longer drawn (their key deselected, not Bézier any more, the normalized
  view) leave the selection.

The rules are :mod:`engine.edits.handle_group`; this module maps input onto them and reaches
the editor and its handles through their public names.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QObject, QRectF, Qt

from app.studio.curves.handle_items import END_BRUSH
from app.studio.curves.pg_scatter import restyle_points
from engine.edits.handle_group import HandleRef, HandlesDrag, handles_in_box, select_handles

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: A selected handle end (Blender's theme: selected handles are light orange).
SELECTED_BRUSH = pg.mkBrush(255, 170, 60)


class HandleSelection(QObject):
    """The editor's selected handle ends (``selected``), their drawing, and the group drag."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.handles = editor.bezier_handles
        self.selected: frozenset[HandleRef] = frozenset()
        self.handles.selection = self
        self.handles.ends.clicked.connect(self.click)
        # The box selects handles as well as keys: the editor's select_in_rect asks boxed()
        # before it selects the keys (which redraws the handles) and calls boxed_select() after.
        document = editor.document
        for signal in (document.changed, document.replaced, editor.keys_selected):
            signal.connect(self.refresh)  # after the handles' own refresh (connected before)
        editor.normalize.toggled.connect(lambda _on: self.refresh())  # N hides the handles
        self.refresh()

    # -- selecting ---------------------------------------------------------------------------
    def set_selected(self, handles: frozenset[HandleRef]) -> None:
        """Select ``handles`` (those drawn; the others are dropped)."""
        self.selected = frozenset(handles)
        self.refresh()

    def click(self, ref: Any, side: str, modifiers: Any) -> None:
        """A click on a handle end: it alone, or Shift toggles it."""
        hit: HandleRef = (ref, "left" if side == "left" else "right")
        shift = bool(Qt.KeyboardModifier(modifiers) & Qt.KeyboardModifier.ShiftModifier)
        self.set_selected(select_handles(self.selected, {hit}, "toggle" if shift else "replace"))

    def _drawn_ends(self) -> tuple[list[HandleRef], np.ndarray]:
        shown = list(self.handles.shown)
        if not shown or not self.handles.ends.isVisible():
            return [], np.zeros((0, 2))
        x, y = self.handles.ends.getData()
        return shown, np.column_stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)])

    def boxed(self, rect: QRectF) -> frozenset[HandleRef]:
        """The drawn handle ends inside a box (view coordinates), asked before the box
        selects keys."""
        shown, points = self._drawn_ends()
        return handles_in_box(shown, points, (rect.left(), rect.right()), (rect.top(), rect.bottom()))

    def boxed_select(self, boxed: frozenset[HandleRef], mode: str) -> None:
        """After the box selected keys: the handle selection by ``mode`` (replace, add,
        remove); the keys of boxed handles stay selected (their handles stay drawn)."""
        editor = self.editor
        if boxed and mode != "remove":
            editor.set_key_selection(set(editor.selected_keys) | {ref for ref, _side in boxed})
        self.set_selected(select_handles(self.selected, boxed, mode))

    # -- drawing ---------------------------------------------------------------------------
    def refresh(self) -> None:
        """Keep only drawn handles selected and colour their ends."""
        shown = self.handles.shown
        drawn = frozenset(shown) if not self.editor.normalize.on else frozenset()
        self.selected = self.selected & drawn
        ends = self.handles.ends
        count = len(ends.data)
        if count != len(shown) or count == 0:
            return
        brushes = np.empty(count, dtype=object)
        brushes[:] = [SELECTED_BRUSH if h in self.selected else END_BRUSH for h in shown]
        # Only the ends whose brush differs are restyled (a drag moves the ends, keeping theirs).
        current = ends.data["brush"]
        differ = np.flatnonzero(np.fromiter((a is not b for a, b in zip(current, brushes, strict=True)),
                                            dtype=bool, count=count))
        restyle_points(ends, differ, brushes[differ])

    # -- the drag ------------------------------------------------------------------------------
    def drag_for(self, grabbed: HandleRef) -> HandlesDrag:
        """The drag a press on ``grabbed`` starts: every selected handle of an editable
        channel when ``grabbed`` is selected, else ``grabbed`` alone (then selected alone)."""
        if grabbed not in self.selected:
            self.set_selected(frozenset({grabbed}))
        editable = self.editor.editable_channels()
        handles = [h for h in self.selected if h[0][0] in editable] or [grabbed]
        return HandlesDrag.start(self.editor.document.motion, handles, grabbed)


__all__ = ["SELECTED_BRUSH", "HandleSelection"]
