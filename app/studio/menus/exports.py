"""Studio menu items: File > Export > Filmstrip, Video and Curve plot.

``install(window)`` adds the actions to the main
window's Export menu. Each export uses the document's current emphasis result
(the current rates), the viewport's camera and the motion's frame range, and
runs the same code as ``emphasis render`` / ``emphasis plot``
(:mod:`app.render.export`, :mod:`app.render.plot`) through a standalone GL context.

Long exports show a :class:`QProgressDialog` with Cancel; cancelling (or any
failure) leaves no file behind, because every export writes a temporary file and
renames it at the end. The file and option questions go through module-level
functions so tests can answer them without modal dialogs.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QApplication, QFileDialog, QInputDialog, QProgressDialog, QWidget

from app.render.export import (
    DEFAULT_SIZE,
    ExportCancelledError,
    ExportError,
    check_filmstrip_rows,
    default_filmstrip_frames,
    export_filmstrip,
    export_video,
    frames_outside,
    parse_frames,
)
from app.render.headless import HeadlessUnavailableError
from app.render.methods import Figures
from app.render.plot import export_plot
from app.studio.menus.window import MenuWindow
from engine.errors import EmphasisError

#: Export errors shown in a dialog (anything else is a bug and propagates).
_USER_ERRORS = (ExportError, HeadlessUnavailableError, EmphasisError, OSError)


def ask_save_path(parent: QWidget, title: str, suggestion: str, pattern: str) -> Path | None:
    """A file to write, or None when cancelled."""
    path, _ = QFileDialog.getSaveFileName(parent, title, suggestion, pattern)
    return Path(path) if path else None


def ask_object(parent: QWidget, names: list[str], current: str | None) -> str | None:
    """The object to plot, or None when cancelled."""
    index = names.index(current) if current in names else 0
    name, ok = QInputDialog.getItem(parent, "Export curve plot", "Object:", names, index, False)
    return str(name) if ok and name else None


def ask_frames(parent: QWidget, default: str, first: float, last: float) -> str | None:
    """The filmstrip's frames as typed (comma-separated), or None when cancelled."""
    text, ok = QInputDialog.getText(
        parent, "Export filmstrip",
        f"Frames, one row each, separated by commas ({first:g} to {last:g}):", text=default)
    return str(text) if ok else None


def format_frames(frames: list[float]) -> str:
    """``[0.0, 4.0, 8.5]`` -> ``"0, 4, 8.5"`` (what :func:`parse_frames` reads back)."""
    return ", ".join(f"{f:g}" for f in frames)


def _with_default_suffix(path: Path, allowed: tuple[str, ...]) -> Path:
    return path if path.suffix.lower() in allowed else path.with_suffix(allowed[0])


class ProgressDialogReporter:
    """A progress callback driving a :class:`QProgressDialog`; Cancel raises
    :class:`ExportCancelledError` from inside the export's frame loop."""

    def __init__(self, parent: QWidget, title: str) -> None:
        self.dialog = QProgressDialog(title, "Cancel", 0, 1, parent)
        self.dialog.setObjectName("export_progress")
        self.dialog.setWindowTitle("Export")
        self.dialog.setWindowModality(Qt.WindowModality.WindowModal)
        self.dialog.setMinimumDuration(300)  # short exports never flash a dialog
        self.dialog.setAutoClose(False)
        self.dialog.setAutoReset(False)
        self.dialog.setValue(0)

    def __call__(self, done: int, total: int) -> None:
        if self.dialog.maximum() != total:
            self.dialog.setMaximum(total)
        self.dialog.setValue(done)
        QApplication.processEvents()
        if self.dialog.wasCanceled():
            raise ExportCancelledError

    def close(self) -> None:
        self.dialog.close()
        self.dialog.deleteLater()


class ExportActions:
    """The three actions bound to one main window."""

    def __init__(self, window: MenuWindow) -> None:
        self.window = window
        #: The parent of the actions and the dialogs.
        self.parent_widget = window.window()
        self.filmstrip = self._action("&Filmstrip (PNG)\N{HORIZONTAL ELLIPSIS}", "export_filmstrip",
                                      self.run_filmstrip)
        self.video = self._action("&Video (MP4, GIF)\N{HORIZONTAL ELLIPSIS}", "export_video", self.run_video)
        self.plot = self._action("&Curve plot (PNG, SVG)\N{HORIZONTAL ELLIPSIS}", "export_plot",
                                 self.run_plot)
        #: Size of one picture (both halves) for filmstrip rows and video frames.
        self.size = DEFAULT_SIZE

    def _action(self, text: str, name: str, slot: Callable[[], object]) -> QAction:
        action = QAction(text, self.parent_widget)
        action.setObjectName(name)
        action.triggered.connect(lambda _checked=False: slot())
        return action

    def _stem(self) -> str:
        doc = self.window.document
        if doc.path is not None:
            return str(Path(doc.path).with_suffix(""))
        return doc.name or "motion"

    def _status(self, text: str) -> None:
        self.window.statusBar().showMessage(text, 8000)

    def _run(self, title: str, export: Callable[..., object], *args: object, **kwargs: object) -> bool:
        """Run one export with a progress dialog; errors go to a dialog, Cancel to the status bar."""
        reporter = ProgressDialogReporter(self.parent_widget, title)
        try:
            export(*args, progress=reporter, **kwargs)
        except ExportCancelledError:
            self._status("export cancelled: nothing written")
            return False
        except _USER_ERRORS as exc:
            self.window.show_error("Cannot export", str(exc))
            return False
        finally:
            reporter.close()
        return True

    # -- filmstrip ---------------------------------------------------------------------

    def run_filmstrip(self) -> bool:
        """File > Export > Filmstrip: ask for the frames (prefilled with :meth:`frames`) and a
        file, then :meth:`export_filmstrip_to`. A bad frame list is one error dialog."""
        first, last = self.window.frame_range()
        text = ask_frames(self.parent_widget, format_frames(self.frames()), first, last)
        if text is None:
            return False
        try:
            frames = self.check_frames(text)
        except ExportError as exc:
            self.window.show_error("Cannot export", str(exc))
            return False
        path = ask_save_path(self.parent_widget, "Export filmstrip", self._stem() + "-filmstrip.png",
                             "PNG image (*.png)")
        if path is None:
            return False
        return self.export_filmstrip_to(_with_default_suffix(path, (".png",)), frames)

    def frames(self) -> list[float]:
        """The default rows: every 4th frame of the window's frame range (the paper's layout)
        when that is at most 12 rows, else about 12 whole frames a nice step apart."""
        return default_filmstrip_frames(self.window.document.motion, self.window.frame_range(), self.size[1])

    def check_frames(self, text: str) -> list[float]:
        """The frames typed in ``text``; :class:`ExportError` when they do not parse, lie outside
        the frame range or would make too tall a picture (messages name no command-line flag)."""
        frames = parse_frames(text)
        first, last = self.window.frame_range()
        outside = frames_outside(frames, (first, last))
        if outside:
            raise ExportError(f"frame {outside[0]:g} is outside the motion, which runs from frame "
                              f"{first:g} to {last:g}")
        check_filmstrip_rows(len(frames), self.size[1])
        return frames

    def export_filmstrip_to(self, path: Path, frames: list[float] | None = None) -> bool:
        """Write the filmstrip of ``frames`` (default :meth:`frames`) with the current rates
        and camera to ``path``."""
        result = self.window.document.result()
        rows = list(frames) if frames is not None else self.frames()
        ok = self._run(f"Rendering {path.name}\N{HORIZONTAL ELLIPSIS}", export_filmstrip, result, path,
                       rows, self.size, self.window.camera(), figures=self.figures())
        if ok:
            self._status(f"wrote {path}")
        return ok

    def figures(self) -> Figures:
        """What the exported pictures show: the paper's figures, with the viewport's motion
        trails when they are on (View > Motion trails), as the character where the viewport
        draws one (else boxes)."""
        viewport = self.window.viewport
        character = viewport.character if viewport.mesh_shown() else None
        return Figures(trails=viewport.trails, character=character)

    # -- video -------------------------------------------------------------------------

    def run_video(self) -> bool:
        """File > Export > Video: ask for a file (.mp4 or .gif), then :meth:`export_video_to`."""
        path = ask_save_path(self.parent_widget, "Export video", self._stem() + ".mp4",
                             "MP4 video (*.mp4);;GIF animation (*.gif)")
        return False if path is None else self.export_video_to(_with_default_suffix(path, (".mp4", ".gif")))

    def export_video_to(self, path: Path) -> bool:
        """Write the frame range side by side at the motion's fps to ``path``."""
        result = self.window.document.result()
        ok = self._run(f"Rendering {path.name}\N{HORIZONTAL ELLIPSIS}", export_video, result, path,
                       self.size, None, self.window.camera(), frame_range=self.window.frame_range(),
                       figures=self.figures())
        if ok:
            self._status(f"wrote {path}")
        return ok

    # -- curve plot --------------------------------------------------------------------

    def run_plot(self) -> bool:
        """File > Export > Curve plot: ask for the object and a file, then :meth:`export_plot_to`."""
        motion = self.window.document.motion
        keyed = [n for n in motion.skeleton.names if any((n, a) in motion.rotations for a in "xyz")]
        if not keyed:
            self.window.show_error("Cannot export", "the motion has no keys to plot")
            return False
        # The skeleton tree's selection (Document.selected, skeleton order): the first keyed one.
        current = next((n for n in self.window.document.selected if n in keyed), None)
        obj = ask_object(self.parent_widget, keyed, current)
        if obj is None:
            return False
        path = ask_save_path(self.parent_widget, "Export curve plot", f"{self._stem()}-{obj}.png",
                             "PNG image (*.png);;SVG drawing (*.svg)")
        if path is None:
            return False
        return self.export_plot_to(_with_default_suffix(path, (".png", ".svg")), obj)

    def export_plot_to(self, path: Path, obj: str, axis: str | None = None) -> bool:
        """Write the curve figure of ``obj`` with the current rates to ``path`` (progress
        after each panel, with Cancel)."""
        result = self.window.document.result()
        ok = self._run(f"Plotting {path.name}\N{HORIZONTAL ELLIPSIS}", export_plot, result, path, obj, axis)
        if ok:
            self._status(f"wrote {path}")
        return ok


class ExportsWindow(MenuWindow, Protocol):
    """The window :func:`install` adds the actions to; it keeps them as ``export_actions``."""

    export_actions: ExportActions


def install(window: ExportsWindow) -> ExportActions:
    """Add Export > Filmstrip, Video and Curve plot to ``window`` (one of the main window's
    optional menu modules, :data:`app.studio.main_window.PLUGIN_MODULES`)."""
    actions = ExportActions(window)
    window.export_menu.addAction(actions.filmstrip)
    window.export_menu.addAction(actions.video)
    window.export_menu.addAction(actions.plot)
    window.export_actions = actions
    return actions
