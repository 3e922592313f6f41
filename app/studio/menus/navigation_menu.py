"""The Playback menu (issue 26): jumping between keys and the preview range, window-wide.

- **Jump to next key** (Ctrl+Up; Up in the curves with no key selected) and **previous key**
  (Ctrl+Down; Down): the playhead to the next / previous key frame of the curve editor's
  shown channels. Ctrl+Up / Ctrl+Down always jump, wherever the focus is; plain Up / Down
  nudge the selected keys' values in the curves, so they jump only when no key is selected.
- **Set preview range** (Ctrl+P): to the selected keys' frames, or by the next box dragged
  in the curves; **Clear preview range** (Alt+P).

The rules are :mod:`engine.edits.navigation`; the curve editor's
:class:`app.studio.curves.key_navigation.KeyNavigation` does the work.
"""

from __future__ import annotations

from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QMenu, QWidget

from app.studio.curves.key_navigation import KeyNavigation


class NavigationMenu(QMenu):
    """The Playback menu over ``navigation`` (see the module docstring)."""

    def __init__(self, navigation: KeyNavigation, parent: QWidget | None = None) -> None:
        super().__init__("Pla&yback", parent)
        self.setObjectName("playback_menu")
        self.navigation = navigation
        self.next_key = self._add("Jump to &next key (Up in the curves)", "Ctrl+Up",
                                  lambda: navigation.jump(1))
        self.previous_key = self._add("Jump to &previous key (Down in the curves)", "Ctrl+Down",
                                      lambda: navigation.jump(-1))
        self.addSeparator()
        self.set_range = self._add("&Set preview range (the selected keys, or drag a box in the curves)",
                                   "Ctrl+P", navigation.set_range)
        self.clear_range = self._add("&Clear preview range", "Alt+P", navigation.clear_range)

    def _add(self, text: str, shortcut: str, slot: object) -> QAction:
        action = QAction(text, self)
        action.setShortcut(QKeySequence(shortcut))
        action.triggered.connect(lambda _checked=False: slot())  # type: ignore[operator]
        self.addAction(action)
        return action
