"""View > Motion trails: a toggle (Ctrl+T) and the trail length, for the viewport's figures.

The trails follow the end effectors (app.render.trails); the length is asked for in frames.
File > Export's filmstrips and videos draw them too while they are on (``emphasis render
--trails`` headless).
"""

from __future__ import annotations

from dataclasses import replace

from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QInputDialog, QMenu, QWidget

from app.studio.viewport.viewport import Viewport
from engine.model.trails import MAX_LENGTH

#: The lengths offered in the menu, frames.
LENGTHS = (6.0, 12.0, 24.0, 48.0)


class TrailMenu(QMenu):
    """The submenu; its actions drive ``viewport.set_trails``."""

    def __init__(self, viewport: Viewport, parent: QWidget | None = None) -> None:
        super().__init__("Motion &trails", parent)
        self.setObjectName("trail_menu")
        self.viewport = viewport
        self.toggle = QAction("&Show motion trails (end effectors)", self)
        self.toggle.setObjectName("trails_toggle")
        self.toggle.setCheckable(True)
        self.toggle.setShortcut(QKeySequence("Ctrl+T"))
        self.toggle.toggled.connect(self._toggled)
        viewport.trails_changed.connect(self.toggle.setChecked)
        self.addAction(self.toggle)
        self.addSeparator()
        self.length_actions: dict[float, QAction] = {}
        for length in LENGTHS:
            action = QAction(f"Length {length:g} frames", self)
            action.setCheckable(True)
            action.triggered.connect(lambda _=False, n=length: self.set_length(n))
            self.addAction(action)
            self.length_actions[length] = action
        self.addAction("Length…", self._ask_length)
        self._sync()

    def _toggled(self, on: bool) -> None:
        self.viewport.set_trails(replace(self.viewport.trails, enabled=bool(on)))

    def set_length(self, length: float) -> None:
        """Trails ``length`` frames long (switched on)."""
        self.viewport.set_trails(replace(self.viewport.trails, length=float(length), enabled=True))
        self._sync()

    def _ask_length(self) -> None:
        value, ok = QInputDialog.getDouble(self, "Motion trail length", "Frames back:",
                                           self.viewport.trails.length, 0.5, MAX_LENGTH, 1)
        if ok:
            self.set_length(value)

    def _sync(self) -> None:
        for length, action in self.length_actions.items():
            action.setChecked(length == self.viewport.trails.length)
