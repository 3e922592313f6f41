"""The curve editor's channel list: objects with their x/y/z channels, and per channel
show, solo and lock switches (:class:`engine.edits.channels.ChannelFlags`).

It emits signals and never calls the editor: ``flags_changed`` with the new flags
when a switch is clicked, ``channels_chosen`` with the channels whose rows were
selected (the editor selects their keys).
"""

from __future__ import annotations

from typing import Any

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import QAbstractItemView, QTreeWidget, QTreeWidgetItem, QWidget

from engine.edits.channels import ChannelFlags, Flag
from engine.model.motion import ChannelKey

#: The switch columns, after the name column.
COLUMNS: tuple[tuple[Flag, str, str], ...] = (
    ("hidden", "show", "Show the channel's curves (unchecked: hidden)"),
    ("solo", "solo", "Show only the solo channels"),
    ("locked", "lock", "Locked keys are drawn but cannot be selected or moved"),
)
_KEY = Qt.ItemDataRole.UserRole


class ChannelList(QTreeWidget):
    """Objects and their channels with show / solo / lock check boxes (a check box on an
    object row switches all its channels).

    Signals
    -------
    flags_changed(ChannelFlags)
        A switch was clicked.
    channels_chosen(list)
        The selected channel rows changed: their channel keys (an object row stands for
        all its channels).
    """

    flags_changed = Signal(object)
    channels_chosen = Signal(list)

    def __init__(self, colours: dict[Any, tuple[int, int, int]], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.colours = colours
        self.setHeaderLabels(["channel", *(title for _flag, title, _tip in COLUMNS)])
        for column, (_flag, _title, tip) in enumerate(COLUMNS, start=1):
            self.headerItem().setToolTip(column, tip)
        self.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        self.setRootIsDecorated(True)
        self.setUniformRowHeights(True)
        self.flags = ChannelFlags()
        self.rows: dict[ChannelKey, QTreeWidgetItem] = {}
        self.objects: dict[str, QTreeWidgetItem] = {}
        self._showing = False
        self.itemChanged.connect(self._on_item_changed)
        self.itemSelectionChanged.connect(self._on_selection)
        self.header().setStretchLastSection(False)
        self.setMinimumWidth(150)

    def show_channels(self, channels: list[ChannelKey], flags: ChannelFlags) -> None:
        """List ``channels`` (grouped by object, in order) with ``flags`` checked."""
        self._showing = True
        self.flags = flags
        if list(self.rows) != channels:
            self.clear()
            self.rows, self.objects = {}, {}
            for key in channels:
                parent = self.objects.get(key[0])
                if parent is None:
                    parent = QTreeWidgetItem(self, [key[0]])
                    parent.setData(0, _KEY, key[0])
                    parent.setExpanded(True)
                    self.objects[key[0]] = parent
                row = QTreeWidgetItem(parent, [key[1]])
                row.setData(0, _KEY, key)
                self.rows[key] = row
            for column in range(self.columnCount()):
                self.resizeColumnToContents(column)
        for key, row in self.rows.items():
            colour = self.colours.get(key) or self.colours.get(key[1], (200, 200, 200))  # the curve's
            row.setForeground(0, QBrush(QColor(*colour)))
            for column, (flag, _title, _tip) in enumerate(COLUMNS, start=1):
                on = key in getattr(flags, flag)
                row.setCheckState(column, _state(not on if flag == "hidden" else on))
        for parent in self.objects.values():
            keys = self.channels_of(parent)
            for column, (flag, _title, _tip) in enumerate(COLUMNS, start=1):
                count = sum(k in getattr(flags, flag) for k in keys)
                if flag == "hidden":
                    count = len(keys) - count
                parent.setCheckState(column, Qt.CheckState.Checked if count == len(keys)
                                     else Qt.CheckState.Unchecked if count == 0
                                     else Qt.CheckState.PartiallyChecked)
        self._showing = False

    def channels_of(self, item: QTreeWidgetItem) -> list[ChannelKey]:
        """The channels a row stands for (an object row: all its channels)."""
        data = item.data(0, _KEY)
        if isinstance(data, tuple):
            return [data]
        children = (item.child(i) for i in range(item.childCount()))
        return [child.data(0, _KEY) for child in children if child is not None]

    def _on_item_changed(self, item: QTreeWidgetItem, column: int) -> None:
        if self._showing or column < 1:
            return
        flag = COLUMNS[column - 1][0]
        checked = item.checkState(column) == Qt.CheckState.Checked
        on = not checked if flag == "hidden" else checked
        flags = self.flags
        for key in self.channels_of(item):
            flags = flags.with_flag(flag, key, on)
        self.flags_changed.emit(flags)

    def _on_selection(self) -> None:
        chosen: list[ChannelKey] = []
        for item in self.selectedItems():
            chosen.extend(k for k in self.channels_of(item) if k not in chosen)
        self.channels_chosen.emit(chosen)


def _state(on: bool) -> Qt.CheckState:
    return Qt.CheckState.Checked if on else Qt.CheckState.Unchecked
