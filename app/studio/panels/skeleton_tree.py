"""The skeleton tree: the object hierarchy, which objects carry emphasis, which have their own rates.

Selecting objects here chooses the curves the curve editor and size plot show
and the objects a per-object emphasis override applies to.

Marks in the "emphasis" column: A anticipation, T turn, R reaction (from the
engine's sites that move the curve: none at rates 0), + stretch, - squash (from its
size keys). The "rates" column says "own" for an object with a per-object override, with its
rates as a tooltip.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QSize
from PySide6.QtGui import QFont
from PySide6.QtWidgets import QAbstractItemView, QTreeWidget, QTreeWidgetItem, QWidget

from app.studio.document import Document
from engine.incremental.change import MotionChange
from engine.method.explain import number

MARK_LETTERS = {"anticipation": "A", "turn": "T", "reaction": "R", "stretch": "+", "squash": "-"}
#: Pixels of indentation per tree level (Qt's 20 makes a capture rig's hands, ten levels
#: down, start 200 px in).
INDENTATION = 12


class SkeletonTree(QTreeWidget):
    """A QTreeWidget mirroring the document's skeleton; selection goes to the document."""

    def __init__(self, document: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.setColumnCount(3)
        self.setHeaderLabels(["object", "emphasis", "rates"])
        self.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        self.setUniformRowHeights(True)
        self.setIndentation(INDENTATION)
        self.items: dict[str, QTreeWidgetItem] = {}
        self._syncing = False
        self.itemSelectionChanged.connect(self._selection_to_document)
        document.replaced.connect(self.rebuild)
        # Marks follow committed edits (undo steps), not every live preview of a drag; they are
        # computed again only when an edit since the last ones touched an object's emphasis
        # (the document's record of each edit, MotionChange.touched_objects).
        self._marks: dict[str, str] | None = None
        document.edited.connect(self._note_edit)
        document.undo_stack.indexChanged.connect(self._on_undo_index)
        document.selection_changed.connect(self._selection_from_document)
        self.rebuild()

    def rebuild(self) -> None:
        """Recreate the tree for the document's skeleton."""
        self._syncing = True
        self.clear()
        self.items.clear()
        skeleton = self.document.motion.skeleton
        for obj in skeleton.objects:
            parent = self.items.get(obj.parent) if obj.parent is not None else None
            item = QTreeWidgetItem(parent) if parent is not None else QTreeWidgetItem(self)
            item.setText(0, obj.name)
            self.items[obj.name] = item
        self.expandAll()
        self._syncing = False
        self._marks = None  # another motion
        self.refresh_marks()
        self._selection_from_document()
        for column in range(3):
            self.resizeColumnToContents(column)
        self.updateGeometry()  # the size hint follows the names

    def wanted_width(self) -> int:
        """The width that shows every name (at its depth) and both mark columns without
        a horizontal scroll bar."""
        columns = sum(max(self.columnWidth(c), self.sizeHintForColumn(c)) for c in range(self.columnCount()))
        return columns + 2 * self.frameWidth() + self.verticalScrollBar().sizeHint().width() + 4

    def sizeHint(self) -> QSize:  # noqa: N802 (Qt override)
        return QSize(self.wanted_width(), super().sizeHint().height())

    def marks(self) -> dict[str, str]:
        """The emphasis marks of every object that carries emphasis (e.g. ``"ATR"``)."""
        result = self.document.result()
        # Vectorised summaries: a capture-sized motion has thousands of sites and size keys.
        found_kinds = result.site_kinds_by_object(effective_only=True)  # none at rates 0
        kinds: dict[str, set[str]] = {name: set(found) for name, found in found_kinds.items()}
        motion = self.document.motion
        if any(motion.settings_for(name).shape_rate > 0.0 for name in motion.skeleton.names):
            for name, shape in result.shapes.items():
                if motion.settings_for(name).shape_rate <= 0.0:
                    continue
                sizes = shape.curve.values
                if bool(np.any(sizes > 1.0)):
                    kinds.setdefault(name, set()).add("stretch")
                if bool(np.any(sizes < 1.0)):
                    kinds.setdefault(name, set()).add("squash")
        return {name: "".join(MARK_LETTERS[k] for k in MARK_LETTERS if k in found)
                for name, found in kinds.items()}

    def _note_edit(self, change: MotionChange | None) -> None:
        if change is None or change.touched_objects:
            self._marks = None  # computed again at the next refresh

    def refresh_marks(self) -> None:
        """Update the emphasis and override columns from the current result (the emphasis
        marks computed again only after an edit that touched some object's emphasis)."""
        marks = self._marks
        if marks is None:
            marks = self._marks = self.marks()
        motion = self.document.motion
        for name, item in self.items.items():
            mark = marks.get(name, "")
            item.setText(1, mark)
            item.setToolTip(1, ", ".join(k for k, letter in MARK_LETTERS.items() if letter in mark)
                            or "no emphasis")
            own = motion.overrides.get(name)
            item.setText(2, "own" if own is not None else "")
            item.setToolTip(2, (f"own rates: t_rate {number(own.t_rate)}, a_rate {number(own.a_rate)}, "
                                f"shape {number(own.shape_rate)}") if own is not None else "figure's rates")
            font = QFont(item.font(0))
            font.setBold(own is not None)
            item.setFont(0, font)

    def _on_undo_index(self, _index: int) -> None:
        self.refresh_marks()

    def _selection_to_document(self) -> None:
        if self._syncing:
            return
        names = [item.text(0) for item in self.selectedItems()]
        self.document.set_selection(names)

    def _selection_from_document(self) -> None:
        self._syncing = True
        chosen = set(self.document.selected)
        for name, item in self.items.items():
            item.setSelected(name in chosen)
        self._syncing = False
