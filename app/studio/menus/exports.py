"""Studio menu items: File > Export > Filmstrip, Video and Curve plot.

``install(window)`` adds the actions to the main
window's Export menu. Each export uses the document's current emphasis result
(the current rates) and runs the same code as ``emphasis render`` / ``emphasis plot``
(:mod:`app.render.options`, :mod:`app.render.plot`) through a standalone GL context.
Filmstrip and Video first show :class:`RenderOptionsDialog`: the options
``emphasis render`` has (:class:`app.render.options.RenderOptions`), prefilled with the
current view's (the viewport's size, the motion's fps and frame range, the viewport's
camera mode, its trails and overlay), and the command line that makes the same picture.

Long exports show a :class:`QProgressDialog` with Cancel; cancelling (or any
failure) leaves no file behind, because every export writes a temporary file and
renames it at the end. The file and option questions go through module-level
functions so tests can answer them without modal dialogs.
"""

from __future__ import annotations

import shlex
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Literal, Protocol

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QOpenGLContext
from PySide6.QtWidgets import (
    QApplication,
    QCheckBox,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QInputDialog,
    QLineEdit,
    QProgressDialog,
    QSpinBox,
    QWidget,
)

from app.render.camera import Camera
from app.render.export import (
    MAX_PIXELS,
    ExportCancelledError,
    ExportError,
    check_filmstrip_rows,
    default_filmstrip_frames,
    frames_outside,
    parse_frames,
)
from app.render.headless import HeadlessUnavailableError
from app.render.methods import Figures
from app.render.options import (
    CAMERA_MODES,
    CAMERA_TITLES,
    CameraMode,
    RenderOptions,
    export_with_options,
    render_args,
)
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


Kind = Literal["filmstrip", "video"]


class RenderOptionsDialog(QDialog):
    """The options of a filmstrip or a video export (:class:`RenderOptions`), and the
    ``emphasis render`` command line that makes the same picture.

    ``options`` prefill it; ``motion_range`` and ``motion_fps`` are the motion's (a range or
    rate equal to them is the default, None in :meth:`options`); ``rows``: a filmstrip's rows
    as typed (:func:`format_frames`); ``source``: the input file named in the command line.
    The fields the dialog has no widget for (the angles, the fixed camera's place, the
    trails' joints and length) are kept from ``options``.
    """

    def __init__(self, parent: QWidget | None, kind: Kind, options: RenderOptions,
                 motion_range: tuple[float, float], motion_fps: float, rows: str = "",
                 source: str = "MOTION") -> None:
        super().__init__(parent)
        self.setObjectName(f"{kind}_options")
        self.setWindowTitle("Export filmstrip" if kind == "filmstrip" else "Export video")
        self.kind, self.base = kind, options
        self.motion_range, self.motion_fps, self.source = motion_range, motion_fps, source
        form = QFormLayout(self)
        self.width_box, self.height_box = QSpinBox(self), QSpinBox(self)
        for side, value in ((self.width_box, options.size[0]), (self.height_box, options.size[1])):
            side.setRange(16, MAX_PIXELS)
            side.setSingleStep(2)
            side.setSuffix(" px")
            side.setValue(value)
        size_row = QHBoxLayout()
        size_row.addWidget(self.width_box)
        size_row.addWidget(self.height_box)
        form.addRow("Size (one picture, every panel):", size_row)
        first, last = options.frame_range if options.frame_range is not None else motion_range
        self.first_box, self.last_box = QDoubleSpinBox(self), QDoubleSpinBox(self)
        for end, frame in ((self.first_box, first), (self.last_box, last)):
            end.setDecimals(2)
            end.setRange(motion_range[0], motion_range[1])
            end.setValue(frame)
        self.fps_box = QDoubleSpinBox(self)
        self.fps_box.setDecimals(3)
        self.fps_box.setRange(0.001, 1000.0)
        self.fps_box.setSuffix(" fps")
        self.fps_box.setValue(options.fps if options.fps is not None else motion_fps)
        self.rows_edit = QLineEdit(rows, self)
        # The boxes of the other kind stay out of the layout, hidden (they keep the defaults).
        unused: tuple[QWidget, ...] = ((self.rows_edit,) if kind == "video"
                                       else (self.first_box, self.last_box, self.fps_box))
        for widget in unused:
            widget.hide()
        if kind == "video":
            range_row = QHBoxLayout()
            range_row.addWidget(self.first_box)
            range_row.addWidget(self.last_box)
            form.addRow(f"Frames ({motion_range[0]:g} to {motion_range[1]:g}):", range_row)
            form.addRow("Frame rate:", self.fps_box)
        else:
            form.addRow(f"Rows, frames separated by commas ({motion_range[0]:g} to {motion_range[1]:g}):",
                        self.rows_edit)
        self.camera_box = QComboBox(self)
        for mode in CAMERA_MODES:
            self.camera_box.addItem(CAMERA_TITLES[mode], mode)
        self.camera_box.setCurrentIndex(CAMERA_MODES.index(options.camera or "motion"))
        form.addRow("Camera:", self.camera_box)
        self.trails_box = QCheckBox("Motion trails", self)
        self.trails_box.setChecked(options.trails.enabled)
        self.labels_box = QCheckBox("Labels: the frame number, every panel's name", self)
        self.labels_box.setChecked(options.labels)
        self.overlay_box = QCheckBox("Overlay the original as a ghost (one panel)", self)
        self.overlay_box.setChecked(options.overlay)
        for box in (self.trails_box, self.labels_box, self.overlay_box):
            form.addRow(box)
        self.command = QLineEdit(self)
        self.command.setObjectName("render_command")
        self.command.setReadOnly(True)
        self.command.setMinimumWidth(420)
        form.addRow("Same on the command line:", self.command)
        ok_cancel = QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel
        buttons = QDialogButtonBox(ok_cancel, parent=self)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)
        for spin in (self.width_box, self.height_box, self.first_box, self.last_box, self.fps_box):
            spin.valueChanged.connect(self._show_command)
        for check in (self.trails_box, self.labels_box, self.overlay_box):
            check.toggled.connect(self._show_command)
        self.camera_box.currentIndexChanged.connect(self._show_command)
        self.rows_edit.textChanged.connect(self._show_command)
        self._show_command()

    def options(self) -> RenderOptions:
        """The options as the dialog shows them (a filmstrip's rows are :meth:`rows_text`'s:
        ``frames`` stays None here). Raises :class:`ExportError` for a range backwards."""
        mode: CameraMode = self.camera_box.currentData()
        first, last = self.first_box.value(), self.last_box.value()
        frame_range: tuple[float, float] | None = None
        if self.kind == "video" and (first, last) != tuple(self.motion_range):
            if first > last:
                raise ExportError(f"the first frame {first:g} comes after the last {last:g}")
            frame_range = (first, last)
        elif self.kind == "filmstrip":
            frame_range = self.base.frame_range
        fps = self.fps_box.value() if self.kind == "video" else None
        if fps is not None and abs(fps - self.motion_fps) < 5e-4:
            fps = None
        fixed = mode == "fixed" and self.base.distance is not None
        return replace(self.base, size=(self.width_box.value(), self.height_box.value()), fps=fps,
                       frame_range=frame_range, frames=None, camera=mode,
                       distance=self.base.distance if fixed else None,
                       target=self.base.target if fixed else None,
                       trails=replace(self.base.trails, enabled=self.trails_box.isChecked()),
                       labels=self.labels_box.isChecked(), overlay=self.overlay_box.isChecked())

    def rows_text(self) -> str:
        """A filmstrip's rows as typed."""
        return self.rows_edit.text()

    def command_line(self) -> str:
        """The ``emphasis render`` command that makes the same picture."""
        try:
            options = self.options()
        except ExportError as exc:
            return str(exc)
        if self.kind == "filmstrip":
            try:
                options = replace(options, frames=tuple(parse_frames(self.rows_text())))
            except ExportError:
                pass
        out = "OUT.png" if self.kind == "filmstrip" else "OUT.mp4"
        return shlex.join(["emphasis", "render", self.source, "-o", out, *render_args(options)])

    def _show_command(self, *_args: object) -> None:
        self.command.setText(self.command_line())
        self.command.setCursorPosition(0)


def ask_render_options(dialog: RenderOptionsDialog) -> bool:
    """Show ``dialog``; True when it was accepted (tests answer it instead)."""
    return dialog.exec() == QDialog.DialogCode.Accepted


def format_frames(frames: list[float]) -> str:
    """``[0.0, 4.0, 8.5]`` -> ``"0, 4, 8.5"`` (what :func:`parse_frames` reads back)."""
    return ", ".join(f"{f:g}" for f in frames)


def _with_default_suffix(path: Path, allowed: tuple[str, ...]) -> Path:
    return path if path.suffix.lower() in allowed else path.with_suffix(allowed[0])


def release_qt_context() -> None:
    """Release the Qt OpenGL context current on this thread, if any.

    A repaint leaves the viewport's (GLX) context current, and while it is the export's
    standalone (EGL) context cannot be made current: the export would draw into the
    viewport's context (rows empty or drawn over once the camera moves between frames).
    Called before an export and after every event processing during one."""
    current = QOpenGLContext.currentContext()
    if current is not None:
        current.doneCurrent()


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
        release_qt_context()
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
        #: Size of one picture (every panel) for filmstrip rows and video frames; None: the
        #: viewport's (:meth:`view_size`).
        self.size: tuple[int, int] | None = None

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
        release_qt_context()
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

    # -- the options ---------------------------------------------------------------------

    def view_size(self) -> tuple[int, int]:
        """:attr:`size`, else the viewport's size (even, for MP4)."""
        if self.size is not None:
            return self.size
        viewport = self.window.viewport
        return (min(max(16, viewport.width() // 2 * 2), MAX_PIXELS),
                min(max(16, viewport.height() // 2 * 2), MAX_PIXELS))

    def view_options(self) -> RenderOptions:
        """The options of the current view: the viewport's size, camera mode (following the
        root; the whole motion until the camera is moved; else that view, fixed) and angles,
        its trails and overlay; the motion's fps and the window's frame range."""
        viewport = self.window.viewport
        camera: Camera = viewport.camera()
        mode: CameraMode = "follow" if viewport.follow_root else (
            "motion" if viewport.camera_is_default() else "fixed")
        first, last = self.window.frame_range()
        whole = self.window.document.motion.frame_range()
        fixed = mode == "fixed"
        span = None if (first, last) == whole else (first, last)
        return RenderOptions(size=self.view_size(), frame_range=span,
                             camera=mode, yaw=camera.yaw, pitch=camera.pitch,
                             distance=camera.distance if fixed else None,
                             target=camera.target if fixed else None,
                             trails=viewport.trails, overlay=viewport.overlay)

    def _dialog(self, kind: Kind, options: RenderOptions, rows: str = "") -> RenderOptionsDialog:
        motion = self.window.document.motion
        return RenderOptionsDialog(self.parent_widget, kind, options, self.window.frame_range(), motion.fps,
                                   rows, source=str(self.window.document.path or "MOTION"))

    # -- filmstrip ---------------------------------------------------------------------

    def run_filmstrip(self) -> bool:
        """File > Export > Filmstrip: ask for the options and the rows (prefilled with the view's
        and :meth:`frames`) and a file, then :meth:`export_filmstrip_to`. A bad frame list is one
        error dialog."""
        options = self.view_options()
        dialog = self._dialog("filmstrip", options, format_frames(self.frames(options.size[1])))
        try:
            if not ask_render_options(dialog):
                return False
            options = dialog.options()
            frames = self.check_frames(dialog.rows_text(), options.size)
        except ExportError as exc:
            self.window.show_error("Cannot export", str(exc))
            return False
        finally:
            dialog.deleteLater()
        path = ask_save_path(self.parent_widget, "Export filmstrip", self._stem() + "-filmstrip.png",
                             "PNG image (*.png)")
        if path is None:
            return False
        return self.export_filmstrip_to(_with_default_suffix(path, (".png",)), frames, options)

    def frames(self, row_height: int | None = None) -> list[float]:
        """The default rows: every 4th frame of the window's frame range (the paper's layout)
        when that is at most 12 rows, else about 12 whole frames a nice step apart."""
        height = row_height if row_height is not None else self.view_size()[1]
        return default_filmstrip_frames(self.window.document.motion, self.window.frame_range(), height)

    def check_frames(self, text: str, size: tuple[int, int] | None = None) -> list[float]:
        """The frames typed in ``text``; :class:`ExportError` when they do not parse, lie outside
        the frame range or would make too tall a picture (messages name no command-line flag)."""
        frames = parse_frames(text)
        first, last = self.window.frame_range()
        outside = frames_outside(frames, (first, last))
        if outside:
            raise ExportError(f"frame {outside[0]:g} is outside the motion, which runs from frame "
                              f"{first:g} to {last:g}")
        check_filmstrip_rows(len(frames), (size or self.view_size())[1])
        return frames

    def export_filmstrip_to(self, path: Path, frames: list[float] | None = None,
                            options: RenderOptions | None = None) -> bool:
        """Write the filmstrip of ``frames`` (default :meth:`frames`) with the current rates and
        ``options`` (default :meth:`view_options`) to ``path``."""
        result = self.window.document.result()
        options = options if options is not None else self.view_options()
        rows = list(frames) if frames is not None else self.frames(options.size[1])
        ok = self._run(f"Rendering {path.name}\N{HORIZONTAL ELLIPSIS}", export_with_options, result, path,
                       replace(options, frames=tuple(rows)), self.figures())
        if ok:
            self._status(f"wrote {path}")
        return ok

    def figures(self) -> Figures:
        """What the exported pictures show: the paper's figures, as the character where the
        viewport draws one (else boxes); the trails and labels come from the options."""
        viewport = self.window.viewport
        character = viewport.character if viewport.mesh_shown() else None
        return Figures(character=character)

    # -- video -------------------------------------------------------------------------

    def run_video(self) -> bool:
        """File > Export > Video: ask for the options (prefilled with the view's) and a file
        (.mp4 or .gif), then :meth:`export_video_to`."""
        dialog = self._dialog("video", self.view_options())
        try:
            if not ask_render_options(dialog):
                return False
            options = dialog.options()
        except ExportError as exc:
            self.window.show_error("Cannot export", str(exc))
            return False
        finally:
            dialog.deleteLater()
        path = ask_save_path(self.parent_widget, "Export video", self._stem() + ".mp4",
                             "MP4 video (*.mp4);;GIF animation (*.gif)")
        if path is None:
            return False
        return self.export_video_to(_with_default_suffix(path, (".mp4", ".gif")), options)

    def export_video_to(self, path: Path, options: RenderOptions | None = None) -> bool:
        """Write the video ``options`` (default :meth:`view_options`) describe to ``path``."""
        result = self.window.document.result()
        options = options if options is not None else self.view_options()
        ok = self._run(f"Rendering {path.name}\N{HORIZONTAL ELLIPSIS}", export_with_options, result, path,
                       options, self.figures())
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
