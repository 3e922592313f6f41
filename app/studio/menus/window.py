"""What the menus may use of the main window: the :class:`MenuWindow` protocol.

The menus (capture, exports, mocap and glTF actions) are given the main window typed as this
protocol, not as :class:`app.studio.main_window.MainWindow`: they may use these members and no
others, and they never import the window (the studio's import contract, docs/architecture.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from PySide6.QtWidgets import QMenu, QStatusBar, QWidget

from app.render.camera import Camera
from app.studio.document import Document
from app.studio.panels.transport import Playhead
from app.studio.viewport.viewport import Viewport


class MenuWindow(Protocol):
    """The main window as the menus see it (``MainWindow`` is one)."""

    document: Document
    playhead: Playhead
    viewport: Viewport
    #: File > Import and File > Export, which the optional menu modules add their actions to.
    import_menu: QMenu
    export_menu: QMenu

    def window(self) -> QWidget:
        """The window as a widget (Qt's ``QWidget.window()``): the parent of actions and dialogs."""
        ...

    def statusBar(self) -> QStatusBar:  # noqa: N802 (Qt's name)
        """Where a finished command says what it did."""
        ...

    def show_error(self, title: str, text: str) -> None:
        """A command failed: tell the user (a dialog)."""
        ...

    def camera(self) -> Camera:
        """The viewport's camera (exports draw from it)."""
        ...

    def frame_range(self) -> tuple[float, float]:
        """First and last frame of the motion."""
        ...

    def maybe_save(self) -> bool:
        """Offer to save unsaved changes before the document is replaced; False: keep it."""
        ...

    def add_recent(self, path: Path) -> None:
        """Put ``path`` first in File > Open Recent."""
        ...


__all__ = ["MenuWindow"]
