"""Finding and hiding channels in the curve editor (issue 26).

- **Filter box** (in the key inspector's row; Ctrl+F with the plot focused): only the
  channels whose ``object.axis`` name matches are listed and drawn: a case-insensitive
  substring (``arm``), or a shell pattern when it holds ``*``, ``?`` or ``[...]``
  (``Left*.x``). With objects selected it filters their channels; with none, every channel
  of the motion (so typing a name finds a capture rig's channels). Empty: as before.
- **Hide** (plot focused, Blender's keys): H hides the selected channels' curves (those with
  selected keys, else the rows selected in the channel list), Shift+H hides the shown
  channels that are not selected, Alt+H reveals every hidden channel. The hidden state is
  the channel list's show switch (:class:`engine.edits.channels.ChannelFlags`), not an edit.

The rules are :mod:`engine.edits.channel_filter`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from PySide6.QtCore import QObject
from PySide6.QtWidgets import QHBoxLayout, QLineEdit

from engine.edits.channel_filter import HideMode, hidden_after
from engine.model.motion import ChannelKey

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor


class ChannelTools(QObject):
    """The filter box and the hide hotkeys of ``editor`` (see the module docstring)."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.filter_box = QLineEdit()
        self.filter_box.setObjectName("channel_filter")
        self.filter_box.setPlaceholderText("filter channels")
        self.filter_box.setClearButtonEnabled(True)
        self.filter_box.setToolTip("Show only the channels whose name (object.axis) holds this text, "
                                   "any case; * ? [..] match whole names (Left*.x). Ctrl+F in the curves")
        self.filter_box.setMinimumWidth(40)  # never what keeps the window from being made narrow
        self.filter_box.setMaximumWidth(160)
        self.filter_box.textChanged.connect(self.set_pattern)
        row = editor.inspector.layout()
        assert isinstance(row, QHBoxLayout)
        row.insertWidget(1, self.filter_box)  # after the Channels button

    def set_pattern(self, pattern: str) -> None:
        """Filter the listed and drawn channels by ``pattern`` (see the module docstring)."""
        editor = self.editor
        if pattern.strip() == editor.name_filter:
            return
        editor.name_filter = pattern.strip()
        editor.rebuild()
        editor.frame_all()
        editor.channel_list.show_channels(editor.candidate_channels(), editor.channel_flags)
        editor.keys_selected.emit()

    def chosen_channels(self) -> list[ChannelKey]:
        """The channels H acts on: those with selected keys, else the channel list's selected rows."""
        editor = self.editor
        with_keys = sorted({key for key, _i in editor.selected_keys})
        if with_keys:
            return with_keys
        rows: list[ChannelKey] = []
        for item in editor.channel_list.selectedItems():
            rows.extend(k for k in editor.channel_list.channels_of(item) if k not in rows)
        return rows

    def hide(self, mode: HideMode) -> bool:
        """H (``selected``), Shift+H (``unselected``) or Alt+H (``reveal``); returns whether
        anything changed (a status message says when nothing was chosen)."""
        editor = self.editor
        chosen = self.chosen_channels() if mode != "reveal" else []
        if mode != "reveal" and not chosen:
            editor.message.emit("select keys (or channel rows) to hide their channels; Alt+H reveals all")
            return False
        flags = hidden_after(editor.channel_flags, editor.shown_channels(), chosen, mode)
        if flags is editor.channel_flags:
            return False
        count = len(flags.hidden - editor.channel_flags.hidden)
        editor.set_channel_flags(flags)
        editor.message.emit("all channels shown" if mode == "reveal" else
                            f"{count} channel{'s' if count != 1 else ''} hidden (Alt+H reveals)")
        return True

    def focus_filter(self) -> None:
        """Ctrl+F: type in the filter box."""
        self.filter_box.setFocus()
        self.filter_box.selectAll()
