"""The studio's main window: docks, menus, file handling, undo/redo, status bar.

What the menus may use of the window is the protocol ``app.studio.menus.window.MenuWindow``
(this class is one; mypy checks it); at startup ``app.studio.menus.exports`` and
``app.studio.menus.mocap_actions`` get ``install(window)`` called when they import.
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable
from functools import partial
from pathlib import Path

import shiboken6
from PySide6.QtCore import QByteArray, QEvent, QObject, QSettings, Qt, QTimer
from PySide6.QtGui import QAction, QCloseEvent, QKeyEvent, QKeySequence, QMoveEvent, QResizeEvent
from PySide6.QtWidgets import (
    QAbstractItemView,
    QAbstractSlider,
    QAbstractSpinBox,
    QApplication,
    QComboBox,
    QDockWidget,
    QFileDialog,
    QLabel,
    QLineEdit,
    QMainWindow,
    QMessageBox,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from app.render.camera import Camera
from app.studio.child_read import read_motion
from app.studio.curves.contact_strip import ContactStrip
from app.studio.curves.curve_editor import CurveEditor
from app.studio.curves.size_plot import SizePlot
from app.studio.document import Document, prepared_session
from app.studio.io_worker import io_runner, write_motion_file
from app.studio.layout import DEFAULT_CURVES_DOCK_SHARE, keep_curves_share, scrolling, tab_with_curves
from app.studio.menus.capture_menu import CaptureMenu
from app.studio.menus.navigation_menu import NavigationMenu
from app.studio.menus.selection_sets_menu import SelectionSetsMenu
from app.studio.menus.trail_menu import TrailMenu
from app.studio.panels.emphasis_panel import EmphasisPanel
from app.studio.panels.lesson_panel import LessonMode
from app.studio.panels.skeleton_tree import SkeletonTree
from app.studio.panels.transport import Playhead, TransportBar
from app.studio.recovery import RecoveredDocument, RecoveryDialog, RecoveryWriter, orphaned_documents
from app.studio.viewport.onion import OnionMenu
from app.studio.viewport.viewport import Viewport
from engine.demos import DEFAULT_DEMO, demo_names, demo_path, load_demo
from engine.errors import EmphasisError
from engine.formats.io import load_motion
from engine.incremental.session import EditSession
from engine.method.planting import start_capture_limbs
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.settings import EmphasisSettings

log = logging.getLogger(__name__)

APP_NAME = "Emphasis Studio"
PLUGIN_MODULES = ("app.studio.menus.exports", "app.studio.menus.mocap_actions")
MAX_RECENT = 8
#: Frames of a new document (one second at 24 fps).
NEW_DOCUMENT_FRAMES = 24.0
#: The default window size and dock sizes (View > Reset layout goes back to them).
DEFAULT_WINDOW_SIZE = (1500, 950)
DEFAULT_SIDE_DOCKS = (290, 300)
#: A layout is saved only when the window is at least this large and every docked dock
#: shown is at least MIN_SAVED_DOCK pixels wide and high (a layout squeezed smaller
#: would come back broken on the next start).
MIN_SAVED_WINDOW = (640, 420)
MIN_SAVED_DOCK = 60
#: The layout is saved this long after it last changed.
LAYOUT_SAVE_DELAY_MS = 500
#: Keys that step the playhead from anywhere except widgets that use them themselves.
STEP_KEYS = (Qt.Key.Key_Left, Qt.Key.Key_Right)


def default_settings() -> QSettings:
    """The user's studio settings (dock layout, recent files)."""
    return QSettings("EmphasisStudio", "studio")


def new_motion_like(motion: Motion) -> Motion:
    """A fresh motion on ``motion``'s skeleton: the same channels, each flat at 0 degrees
    from frame 0 to :data:`NEW_DOCUMENT_FRAMES`, default settings."""
    flat = Channel.make([0.0, NEW_DOCUMENT_FRAMES], [0.0, 0.0])
    rotations = {key: flat for key in motion.rotations} or {(motion.skeleton.names[0], "x"): flat}
    return Motion(motion.skeleton, rotations, motion.fps, EmphasisSettings())


def load_motion_file(path: Path) -> Motion:
    """Read a motion file through the engine's one format dispatch (:func:`engine.formats.io.load_motion`,
    which imports the slower readers, BVH and glTF, only when one is read), and start a long
    capture's planting statistics on their own thread beside the rest of the opening."""
    motion = load_motion(path)
    start_capture_limbs(motion)
    return motion


def read_motion_file(path: Path) -> Motion:
    """:func:`load_motion_file` for a worker thread (File > Open): a long file is read in a
    child process (:func:`app.studio.child_read.read_motion`), whose parser cannot hold
    the studio's interpreter lock."""
    motion: Motion = read_motion(path)
    start_capture_limbs(motion)
    return motion


def _error_text(exc: BaseException, path: Path | None) -> str:
    """What a failed read or write says: the error's own text for the expected ones (they
    name their file), else the path and the error."""
    if isinstance(exc, (EmphasisError, OSError)):
        return str(exc)
    log.error("unexpected error", exc_info=exc)
    where = f"{path}: " if path is not None else ""
    return f"{where}unexpected error: {exc!r}"


class MainWindow(QMainWindow):
    """The studio window (see the module docstring)."""

    def __init__(self, motion: Motion | None = None, path: Path | None = None, name: str | None = None,
                 settings: QSettings | None = None, install_plugins: bool = True,
                 recovery_folder: Path | None = None) -> None:
        super().__init__()
        self.setObjectName("main_window")
        self.settings = settings if settings is not None else default_settings()
        if motion is None:
            motion, name = load_demo(DEFAULT_DEMO), DEFAULT_DEMO
        self.document = Document(motion, path, name, self)
        self.playhead = Playhead(self)
        self.plugin_errors: dict[str, str] = {}

        self.viewport = Viewport(self.document, self.playhead)
        self.setCentralWidget(self.viewport)
        self.curve_editor = CurveEditor(self.document, self.playhead)
        self.size_plot = SizePlot(self.document, self.playhead)
        self.size_plot.plot.setXLink(self.curve_editor.plot)
        self.tree = SkeletonTree(self.document)
        self.emphasis_panel = EmphasisPanel(self.document)

        curves = QSplitter(Qt.Orientation.Vertical)
        curves.setObjectName("curves_splitter")
        curves.addWidget(self.curve_editor)
        # The contact strip (planted limbs) under the size plot, on the same time axis.
        self.contact_strip = ContactStrip(self.document, self.playhead)
        self.contact_strip.plot.setXLink(self.curve_editor.plot)
        sizes = QWidget()
        sizes_layout = QVBoxLayout(sizes)
        sizes_layout.setContentsMargins(0, 0, 0, 0)
        sizes_layout.setSpacing(0)
        sizes_layout.addWidget(self.curve_editor.dope_strip)  # key ticks, right under the curves
        sizes_layout.addWidget(self.size_plot)
        sizes_layout.addWidget(self.contact_strip)
        curves.addWidget(sizes)
        curves.setStretchFactor(0, 4)
        curves.setStretchFactor(1, 1)
        # Dragging the splitter never collapses the curves (their share: app.studio.layout).
        curves.setChildrenCollapsible(False)
        self.curves_splitter = curves
        left = Qt.DockWidgetArea.LeftDockWidgetArea
        self.tree_dock = self._dock("skeleton_dock", "Skeleton", self.tree, left)
        # The emphasis panel scrolls rather than holding the window's height up (the curves' share).
        self.panel_dock = self._dock("emphasis_dock", "Emphasis", scrolling(self.emphasis_panel),
                                     Qt.DockWidgetArea.RightDockWidgetArea)
        self.curves_dock = self._dock("curves_dock", "Curves", curves, Qt.DockWidgetArea.BottomDockWidgetArea)
        self.transport = TransportBar(self.playhead, self)
        self.addToolBar(Qt.ToolBarArea.BottomToolBarArea, self.transport)

        self.status_label = QLabel()
        self.statusBar().addPermanentWidget(self.status_label)
        # Opaque: a new message (every step of G / S / R) repaints the bar, not the window behind it.
        self.statusBar().setAutoFillBackground(True)
        self._status_timer = QTimer(self)
        self._status_timer.setInterval(500)
        self._status_timer.timeout.connect(self._show_status)

        self._build_menus()
        self.document.path_changed.connect(self._show_title)
        self.document.replaced.connect(self._on_replaced)
        self.playhead.frame_changed.connect(lambda _f: self._show_status())
        self.playhead.playing_changed.connect(self._on_playing)
        self.curve_editor.message.connect(lambda text: self.statusBar().showMessage(text, 6000))
        self.emphasis_panel.message.connect(lambda text: self.statusBar().showMessage(text, 6000))
        self.viewport.gl_error.connect(lambda text: self.statusBar().showMessage(text))
        self.viewport.message.connect(lambda text: self.statusBar().showMessage(text, 10000))
        # Crash recovery: the unsaved state is in a recovery file within seconds of a change.
        self.recovery = RecoveryWriter(self.document, recovery_folder, self)
        self.recovery.message.connect(lambda text: self.statusBar().showMessage(text, 10000))
        self._share_timer = QTimer(self)
        self._share_timer.setSingleShot(True)
        self._share_timer.setInterval(0)
        self._share_timer.timeout.connect(self.keep_curves_share)
        self.curve_editor.inspector.channels_button.toggled.connect(lambda _on: self._share_timer.start())
        self.resize(*DEFAULT_WINDOW_SIZE)
        self._default_dock_sizes()
        self._restore_layout()
        # The layout is saved whenever it changes (after a short pause), not only on close.
        self._layout_timer = QTimer(self)
        self._layout_timer.setSingleShot(True)
        self._layout_timer.setInterval(LAYOUT_SAVE_DELAY_MS)
        self._layout_timer.timeout.connect(self.save_layout)
        for dock in (self.tree_dock, self.panel_dock, self.curves_dock, self.lesson_mode.dock):
            dock.dockLocationChanged.connect(
                lambda area, dock=dock: tab_with_curves(self, self.curves_dock, dock, area))
        for dock in (self.tree_dock, self.panel_dock, self.curves_dock):
            dock.dockLocationChanged.connect(lambda _area: self.layout_changed())
            dock.topLevelChanged.connect(lambda _floating: self.layout_changed())
            dock.visibilityChanged.connect(lambda _visible: self.layout_changed())
            dock.installEventFilter(self)
        self.transport.topLevelChanged.connect(lambda _floating: self.layout_changed())
        self.transport.visibilityChanged.connect(lambda _visible: self.layout_changed())
        self.curves_splitter.splitterMoved.connect(lambda _pos, _index: self.layout_changed())
        # Left/Right step the playhead unless the focused widget uses them (see eventFilter).
        app = QApplication.instance()
        if app is not None:
            app.installEventFilter(self)
        self._on_replaced()
        if self.document.path is not None and self.document.path.suffix.lower() in (".glb", ".gltf"):
            self.statusBar().showMessage(self.viewport.character_load.summary(), 10000)
        if install_plugins:
            self.install_plugins()

    # -- layout ------------------------------------------------------------------------
    def _dock(self, object_name: str, title: str, widget: QWidget, area: Qt.DockWidgetArea) -> QDockWidget:
        dock = QDockWidget(title, self)
        dock.setObjectName(object_name)
        dock.setWidget(widget)
        self.addDockWidget(area, dock)
        return dock

    def _restore_layout(self) -> None:
        geometry = self.settings.value("window/geometry")
        state = self.settings.value("window/state")
        if isinstance(geometry, QByteArray):
            self.restoreGeometry(geometry)
        if isinstance(state, QByteArray):
            self.restoreState(state)
        splitter = self.settings.value("window/curves_splitter")
        if isinstance(splitter, QByteArray):
            self.curves_splitter.restoreState(splitter)

    def _default_dock_sizes(self) -> None:
        """The docks' default sizes, in proportion when the window is smaller than its default."""
        across = min(1.0, self.width() / DEFAULT_WINDOW_SIZE[0])
        self.resizeDocks([self.tree_dock, self.panel_dock], [round(w * across) for w in DEFAULT_SIDE_DOCKS],
                         Qt.Orientation.Horizontal)
        self.resizeDocks([self.curves_dock], [round(DEFAULT_CURVES_DOCK_SHARE * self.height())],
                         Qt.Orientation.Vertical)
        self.keep_curves_share()
        self.fit_tree_dock()

    def keep_curves_share(self) -> None:
        """The angle plot gets its share of the window's height (app.studio.layout)."""
        if self.lesson_mode.on:
            return
        keep_curves_share(self, self.curves_dock, self.curves_splitter, self.curve_editor.plot,
                          self.curve_editor.channel_list)

    def layout_changed(self) -> None:
        """A dock, the splitter or the window moved or changed size: save after a pause."""
        if not shiboken6.isValid(self):
            return  # a dock's signal at interpreter exit, after the window was deleted
        share_timer = getattr(self, "_share_timer", None)
        if share_timer is not None:
            share_timer.start()  # once the layout settled: the plot's share
        timer = getattr(self, "_layout_timer", None)
        if timer is not None and self.isVisible():
            timer.start()

    def layout_is_sane(self) -> bool:
        """Whether the layout is worth keeping: the window not squeezed below
        :data:`MIN_SAVED_WINDOW` and no docked dock crushed below :data:`MIN_SAVED_DOCK`."""
        if self.isMinimized():
            return False
        if self.width() < MIN_SAVED_WINDOW[0] or self.height() < MIN_SAVED_WINDOW[1]:
            return False
        for dock in (self.tree_dock, self.panel_dock, self.curves_dock):
            if dock.isVisible() and not dock.isFloating() and (
                    dock.width() < MIN_SAVED_DOCK or dock.height() < MIN_SAVED_DOCK):
                return False
        return self.viewport.width() >= MIN_SAVED_DOCK and self.viewport.height() >= MIN_SAVED_DOCK

    def reset_layout(self) -> None:
        """View > Reset layout: lesson mode off, the channel list closed, every dock back in
        its place at its default size, the transport bar shown, the window its default size
        (within the screen)."""
        self.lesson_mode.set_on(False)
        self.curve_editor.inspector.channels_button.setChecked(False)
        areas = ((self.tree_dock, Qt.DockWidgetArea.LeftDockWidgetArea),
                 (self.panel_dock, Qt.DockWidgetArea.RightDockWidgetArea),
                 (self.curves_dock, Qt.DockWidgetArea.BottomDockWidgetArea))
        if self.isMaximized() or self.isFullScreen():
            self.showNormal()
        for dock, area in areas:
            dock.setFloating(False)
            self.addDockWidget(area, dock)
            dock.show()
        self.addToolBar(Qt.ToolBarArea.BottomToolBarArea, self.transport)
        self.transport.show()
        width, height = DEFAULT_WINDOW_SIZE
        screen = self.screen().availableGeometry() if self.screen() is not None else None
        if screen is not None:
            width, height = min(width, screen.width()), min(height, screen.height())
        # The dock sizes again once the window has its size (X resizes it later).
        self._dock_reset_pending = (width, height) != (self.width(), self.height())
        self.resize(width, height)
        self._default_dock_sizes()
        # Again once the docks shown above are laid out (and on the resize, see resizeEvent).
        QTimer.singleShot(0, self._default_dock_sizes)
        self.curves_splitter.setSizes([4 * 1000, 1000])
        self.fit_tree_dock()
        self.layout_changed()
        self.statusBar().showMessage("layout reset", 4000)

    def save_layout(self) -> bool:
        """Remember the dock layout and window geometry for the next start; a squeezed
        layout (:meth:`layout_is_sane`) is not saved, the last good one stays. Returns
        whether it was saved."""
        if self.lesson_mode.saved_state is not None:
            return False  # the presenter's layout is lesson mode's, not the user's
        if not self.layout_is_sane():
            return False
        self.settings.setValue("window/geometry", self.saveGeometry())
        self.settings.setValue("window/state", self.saveState())
        self.settings.setValue("window/curves_splitter", self.curves_splitter.saveState())
        self.settings.sync()
        return True

    def resizeEvent(self, event: QResizeEvent) -> None:  # noqa: N802 (Qt override)
        super().resizeEvent(event)
        share_timer = getattr(self, "_share_timer", None)
        if share_timer is not None:
            share_timer.start()
        if getattr(self, "_dock_reset_pending", False):
            self._dock_reset_pending = False
            self._default_dock_sizes()
            self.curves_splitter.setSizes([4 * 1000, 1000])
            self.fit_tree_dock()
        self.layout_changed()

    def moveEvent(self, event: QMoveEvent) -> None:  # noqa: N802 (Qt override)
        super().moveEvent(event)
        self.layout_changed()

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        kind = event.type()
        if kind == QEvent.Type.Resize and watched in (self.tree_dock, self.panel_dock, self.curves_dock):
            self.layout_changed()  # a dock separator dragged
        elif kind == QEvent.Type.ShortcutOverride and isinstance(event, QKeyEvent):
            # Left/Right are the transport's window-wide shortcuts; a focused slider, list,
            # tree, text or number box uses them itself, so it gets the key instead.
            if (event.key() in STEP_KEYS and event.modifiers() == Qt.KeyboardModifier.NoModifier
                    and isinstance(watched, (QAbstractSlider, QAbstractItemView, QLineEdit,
                                             QAbstractSpinBox, QComboBox))):
                event.accept()
                return True
        return super().eventFilter(watched, event)

    # -- menus -------------------------------------------------------------------------
    def _action(self, text: str, slot: Callable[[], object],
                shortcut: QKeySequence | QKeySequence.StandardKey | str | None = None) -> QAction:
        action = QAction(text, self)
        action.triggered.connect(lambda _checked=False: slot())
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
        return action

    def _build_menus(self) -> None:
        bar = self.menuBar()
        self.file_menu = bar.addMenu("&File")
        self.file_menu.setObjectName("file_menu")
        self.new_action = self._action("&New", self.new_document, QKeySequence.StandardKey.New)
        self.open_action = self._action("&Open...", self.open_dialog, QKeySequence.StandardKey.Open)
        self.file_menu.addAction(self.new_action)
        self.file_menu.addAction(self.open_action)
        self.recent_menu = self.file_menu.addMenu("Open &Recent")
        self.recover_action = self._action("Recover unsaved documents...",
                                           lambda: self.offer_recovery(always=True))
        self.file_menu.addAction(self.recover_action)
        self.demos_menu = self.file_menu.addMenu("&Demos")
        for name in demo_names():
            self.demos_menu.addAction(self._action(name, partial(self.open_demo, name)))
        self.file_menu.addSeparator()
        self.save_action = self._action("&Save", self.save, QKeySequence.StandardKey.Save)
        self.save_as_action = self._action("Save &As...", self.save_as_dialog, QKeySequence("Ctrl+Shift+S"))
        self.file_menu.addAction(self.save_action)
        self.file_menu.addAction(self.save_as_action)
        self.file_menu.addSeparator()
        self.import_menu = self.file_menu.addMenu("&Import")
        self.export_menu = self.file_menu.addMenu("&Export")
        self.file_menu.addSeparator()
        self.file_menu.addAction(self._action("&Quit", self.close, QKeySequence.StandardKey.Quit))
        self._rebuild_recent_menu()

        edit = bar.addMenu("&Edit")
        self.undo_action = self.document.undo_stack.createUndoAction(self, "&Undo")
        self.undo_action.setShortcuts([QKeySequence("Ctrl+Z")])
        self.redo_action = self.document.undo_stack.createRedoAction(self, "&Redo")
        self.redo_action.setShortcuts([QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")])
        edit.addAction(self.undo_action)
        edit.addAction(self.redo_action)
        edit.addSeparator()
        edit.addAction(self._action("Delete selected keys (Del in the curves)",
                                    self.curve_editor.delete_selected))
        edit.addAction(self._action("Frame all curves (Home in the curves; F frames the selected keys)",
                                    self.curve_editor.frame_all))
        edit.addSeparator()
        self.bake_action = self._action("&Bake emphasis to keys (objects of the selected keys)",
                                        self.curve_editor.site_controls.bake_selected, "Ctrl+Shift+B")
        self.bake_action.setToolTip("The emphasised curves of the objects with selected keys (every shown "
                                    "channel when none is) become plain keys; their angle rates go to 0")
        edit.addAction(self.bake_action)
        self.interpolation_menu = self.curve_editor.interpolation.edit_menu(self)
        edit.addMenu(self.interpolation_menu)
        self.selection_sets_menu = SelectionSetsMenu(self.curve_editor, self.settings, self)
        self.selection_sets_menu.message.connect(lambda text: self.statusBar().showMessage(text, 6000))
        edit.addMenu(self.selection_sets_menu)
        self.transform_menu = self.curve_editor.transform.edit_menu(self)  # G/S/R, scale dialog, snap, pivot
        edit.addMenu(self.transform_menu)
        edit.addMenu(self.curve_editor.bezier_handles.type_menu(self))  # V in the curves

        view = bar.addMenu("&View")
        self.overlay_action = QAction("&Overlay the original as a ghost", self)
        self.overlay_action.setCheckable(True)
        self.overlay_action.setShortcut(QKeySequence("Ctrl+G"))
        self.overlay_action.toggled.connect(self.viewport.set_overlay)
        self.viewport.overlay_changed.connect(self.overlay_action.setChecked)
        view.addAction(self.overlay_action)
        self.onion_menu = OnionMenu(self, view)  # Shift+O and its settings, kept in self.settings
        self.onion_action = self.onion_menu.toggle
        # The boxes instead of the user's character (a glTF file's skinned mesh); kept in the settings.
        self.boxes_action = QAction("Draw &boxes instead of the character (B in the viewport)", self)
        self.boxes_action.setObjectName("draw_boxes")
        self.boxes_action.setCheckable(True)
        self.boxes_action.setShortcut(QKeySequence("Ctrl+B"))
        boxes = self.settings.value(BOXES_SETTING, False)
        self.viewport.set_show_mesh(not (boxes is True or str(boxes).lower() == "true"))
        self.boxes_action.setChecked(not self.viewport.show_mesh)
        self.boxes_action.setEnabled(self.viewport.character is not None)
        self.boxes_action.toggled.connect(lambda on: self.viewport.set_show_mesh(not on))
        self.viewport.mesh_changed.connect(self._on_mesh_changed)
        self.viewport.character_changed.connect(self.boxes_action.setEnabled)
        view.addAction(self.boxes_action)
        self.normalize_action = QAction("&Normalize curves (N in the curves: each in -1..1)", self)
        self.normalize_action.setCheckable(True)
        self.normalize_action.toggled.connect(self.curve_editor.normalize.set_on)
        self.curve_editor.normalize.toggled.connect(self.normalize_action.setChecked)
        view.addAction(self.normalize_action)
        self.caf_action = QAction("Show the &Cartoon Animation Filter's figure (C)", self)
        self.caf_action.setCheckable(True)
        self.caf_action.toggled.connect(self.viewport.set_caf_shown)
        self.viewport.caf_changed.connect(self.caf_action.setChecked)
        view.addAction(self.caf_action)
        self.trail_menu = TrailMenu(self.viewport, self)
        view.addMenu(self.trail_menu)
        self.lesson_mode = LessonMode(self, self.document, self.playhead)
        view.addAction(self.lesson_mode.action)
        view.addAction(self._action("&Reset camera (R in the viewport)", self.viewport.reset_camera))
        self.follow_action = QAction("&Follow the root", self)
        self.follow_action.setObjectName("follow_root")
        self.follow_action.setCheckable(True)
        self.follow_action.setChecked(self.viewport.follow_root)
        self.follow_action.setShortcut(QKeySequence("Ctrl+Shift+F"))
        self.follow_action.toggled.connect(self.viewport.set_follow_root)
        self.viewport.follow_changed.connect(self.follow_action.setChecked)
        view.addAction(self.follow_action)
        view.addSeparator()
        for dock in (self.tree_dock, self.panel_dock, self.curves_dock):
            view.addAction(dock.toggleViewAction())
        view.addAction(self.transport.toggleViewAction())
        view.addSeparator()
        self.reset_layout_action = self._action("Reset &layout", self.reset_layout)
        self.reset_layout_action.setObjectName("reset_layout")
        view.addAction(self.reset_layout_action)

        self.navigation_menu = NavigationMenu(self.curve_editor.navigation, self)  # key jumps, preview range
        bar.addMenu(self.navigation_menu)
        self.curve_tools_menu = self.curve_editor.curve_tools.menu(self)  # tween tools, filters
        blend = self.curve_editor.modal_tween.blend_menu(self.curve_tools_menu)  # Alt+D: modal tween tools
        self.curve_tools_menu.addMenu(blend)
        bar.addMenu(self.curve_tools_menu)
        channel_menu = bar.addMenu("&Channel")  # pre and post infinity (Shift+E in the curves)
        self.extrapolation_menu = self.curve_editor.extrapolation.menu(self)
        channel_menu.addMenu(self.extrapolation_menu)
        self.curve_editor.extrapolation.range_changed.connect(self.transport.sync_range)

        self.capture_menu = CaptureMenu(self)
        bar.addMenu(self.capture_menu.menu)

        help_menu = bar.addMenu("&Help")
        help_menu.addAction(self._action("&Shortcuts", self.show_shortcuts,
                                         QKeySequence.StandardKey.HelpContents))

    def install_plugins(self) -> None:
        """Call ``install(window)`` of each optional menu module (:data:`PLUGIN_MODULES`) that imports."""
        for module_name in PLUGIN_MODULES:
            try:
                module = importlib.import_module(module_name)
            except ModuleNotFoundError as exc:
                if exc.name == module_name:
                    continue
                self.plugin_errors[module_name] = str(exc)
                log.warning("could not import %s: %s", module_name, exc)
                continue
            try:
                module.install(self)
            except Exception as exc:  # a broken plug-in must not keep the studio from opening
                self.plugin_errors[module_name] = f"{type(exc).__name__}: {exc}"
                log.warning("install(window) of %s failed: %s", module_name, exc)
        if self.plugin_errors:
            self.statusBar().showMessage(
                "some menus are missing: " + "; ".join(f"{m}: {e}" for m, e in self.plugin_errors.items()))

    # -- what the optional menu modules read of the window ------------------------------
    def current_frame(self) -> float:
        """The playhead's frame."""
        return self.playhead.frame

    def camera(self) -> Camera:
        """The viewport's camera."""
        return self.viewport.camera()

    def frame_range(self) -> tuple[float, float]:
        """First and last frame of the motion."""
        return self.document.motion.frame_range()

    def _on_mesh_changed(self, shown: bool) -> None:
        self.boxes_action.setChecked(not shown)
        self.settings.setValue(BOXES_SETTING, not shown)

    # -- document life cycle ---------------------------------------------------------
    def _on_replaced(self) -> None:
        motion = self.document.motion
        first, last = motion.frame_range()
        self.playhead.pause()
        self.playhead.set_range(first, last, motion.fps)
        self.playhead.set_frame(first)
        self.transport.sync_range()
        self._show_title()
        self._show_status()
        self.fit_tree_dock()

    def fit_tree_dock(self) -> None:
        """Widen the Skeleton dock to show every object's name (capture rigs have long,
        deeply nested ones), up to a third of the window; it is never narrowed."""
        wanted = min(self.tree.wanted_width(), max(self.width() // 3, 200))
        dock = self.tree_dock
        if not dock.isHidden() and not dock.isFloating() and dock.width() < wanted:
            self.resizeDocks([self.tree_dock], [wanted], Qt.Orientation.Horizontal)

    def _show_title(self) -> None:
        self.setWindowTitle(f"{self.document.display_name()}[*] — {APP_NAME}")
        self.setWindowModified(self.document.is_modified())

    def _on_playing(self, playing: bool) -> None:
        if playing:
            self._status_timer.start()
        else:
            self._status_timer.stop()
        self._show_status()

    def _show_status(self) -> None:
        ph = self.playhead
        fps = self.document.motion.fps
        text = f"frame {ph.frame:g} / {ph.last:g}   time {ph.frame / fps:.3f} s   {fps:g} fps"
        if ph.is_playing():
            text += f"   playing at {ph.measured_rate():.1f} fps"
        self.status_label.setText(text)

    def show_error(self, title: str, text: str) -> None:
        """Show an error dialog (tests replace this to record the message)."""
        QMessageBox.critical(self, title, text)

    def ask_save_changes(self) -> QMessageBox.StandardButton:
        """Ask whether to save unsaved changes: Save, Discard or Cancel (tests replace this)."""
        return QMessageBox.question(
            self, APP_NAME, f"Save the changes to {self.document.display_name()}?",
            QMessageBox.StandardButton.Save | QMessageBox.StandardButton.Discard
            | QMessageBox.StandardButton.Cancel, QMessageBox.StandardButton.Save)

    def maybe_save(self) -> bool:
        """Before the document goes away: True to go on (saved or discarded), False to stay."""
        if not self.document.is_modified():
            return True
        answer = self.ask_save_changes()
        if answer == QMessageBox.StandardButton.Save:
            return self.save(wait=True)
        return answer == QMessageBox.StandardButton.Discard

    def new_document(self) -> None:
        """A flat motion on the current skeleton (asks about unsaved changes first)."""
        if self.maybe_save():
            self.document.replace(new_motion_like(self.document.motion), None, None)

    def open_dialog(self) -> None:
        from engine.formats.io import READABLE  # imported when needed: format readers load slowly

        patterns = " ".join(f"*{ext}" for ext in READABLE)
        start = str(self.document.path.parent) if self.document.path else ""
        path, _ = QFileDialog.getOpenFileName(self, "Open motion", start,
                                              f"Motions ({patterns});;All files (*)")
        if path:
            self.open_path(Path(path))

    def open_path(self, path: Path, wait: bool = False) -> bool:
        """Open ``path``: read on a worker thread (:mod:`app.studio.io_worker`), the document
        replaced once it is read; on failure show the error and leave the open document as
        it was. The unsaved-changes question comes only once the file is read. Returns whether
        the read started (another still running: no), or with ``wait`` whether it opened."""
        runner = io_runner(self)
        if runner.busy("read"):
            self.statusBar().showMessage(f"still {runner.labels()[0]}", 6000)
            return False
        path = Path(path)
        opened: list[bool] = []

        def read() -> tuple[Motion, EditSession]:
            motion = read_motion_file(path)
            return motion, prepared_session(motion)  # its emphasis too, off the GUI thread

        def done(read: tuple[Motion, EditSession]) -> None:
            if self.maybe_save():
                self.document.replace(read[0], path.resolve(), None, read[1])
                self.add_recent(path.resolve())
                opened.append(True)

        def failed(exc: BaseException) -> None:
            self.show_error("Cannot open motion", _error_text(exc, path))

        runner.run(f"reading {path.name}\N{HORIZONTAL ELLIPSIS}", read, done, failed)
        if not wait:
            return True
        runner.wait("read")
        return bool(opened)

    def open_demo(self, name: str) -> bool:
        """Open bundled demo ``name`` as an untitled document (Save asks where)."""
        if not self.maybe_save():
            return False
        try:
            motion = load_demo(name)
        except (EmphasisError, OSError, KeyError) as exc:
            self.show_error("Cannot open demo", str(exc))
            return False
        self.document.replace(motion, None, name)
        return True

    def save(self, wait: bool = False) -> bool:
        """Save to the document's file, or ask for one. Returns whether it was saved (or, not
        waiting, whether the save started: see :meth:`save_to`)."""
        path = self.document.path
        if path is None or self._is_bundled(path) or path.suffix.lower() != ".json":
            return self.save_as_dialog(wait)
        return self.save_to(path, wait)

    def save_as_dialog(self, wait: bool = False) -> bool:
        start = self.document.path.with_suffix(".json") if self.document.path else Path(
            f"{self.document.display_name()}.json")
        path, _ = QFileDialog.getSaveFileName(self, "Save motion", str(start), "Motions (*.json)")
        if not path:
            return False
        target = Path(path)
        if target.suffix.lower() != ".json":
            target = target.with_suffix(".json")
        return self.save_to(target, wait)

    def save_to(self, path: Path, wait: bool = False) -> bool:
        """Write the motion to ``path`` atomically (engine JSON) on a worker thread: a snapshot
        of the document (motion and name) is written; once written the document is marked
        saved, unless it changed meanwhile (then only its file is ``path``). Returns whether
        the save started (a save still running is waited for first), or with ``wait`` whether
        it worked. The window's close waits for a running save."""
        runner = io_runner(self)
        runner.wait("save")
        path = Path(path)
        document = self.document
        motion, name, index = document.motion, document.name, document.undo_stack.index()
        saved: list[bool] = []

        def done(_result: object) -> None:
            resolved = path.resolve()
            if document.motion is motion and document.undo_stack.index() == index:
                document.mark_saved(resolved)
            else:  # edited while it was written: the file is the document's, the edits unsaved
                document.path = resolved
                document.path_changed.emit()
            self.add_recent(resolved)
            self.statusBar().showMessage(f"saved {path}", 4000)
            saved.append(True)

        def failed(exc: BaseException) -> None:
            self.show_error("Cannot save motion", f"{path}: {_error_text(exc, None)}")

        runner.run(f"saving {path.name}\N{HORIZONTAL ELLIPSIS}",
                   lambda: write_motion_file(motion, path, name=name), done, failed, kind="save")
        if not wait:
            return True
        runner.wait("save")
        return bool(saved)

    @staticmethod
    def _is_bundled(path: Path) -> bool:
        try:
            return any(path.resolve() == demo_path(n).resolve() for n in demo_names())
        except KeyError:
            return False

    # -- recent files ------------------------------------------------------------------
    def recent_files(self) -> list[str]:
        value = self.settings.value("recent_files", [])
        if isinstance(value, str):  # QSettings' ini format returns a one-item list as a string
            return [value]
        return [str(v) for v in value] if isinstance(value, list) else []

    def add_recent(self, path: Path) -> None:
        files = [str(path)] + [f for f in self.recent_files() if f != str(path)]
        self.settings.setValue("recent_files", files[:MAX_RECENT])
        self._rebuild_recent_menu()

    def _rebuild_recent_menu(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for i, name in enumerate(files):
            action = self._action(f"&{i + 1} {name}", partial(self.open_path, Path(name)))
            self.recent_menu.addAction(action)
        self.recent_menu.setEnabled(bool(files))

    # -- closing ------------------------------------------------------------------------
    def closeEvent(self, event: QCloseEvent) -> None:  # noqa: N802 (Qt override)
        io_runner(self).wait("save")  # a save running when the user quits is finished first
        if not self.maybe_save():
            event.ignore()
            return
        self.playhead.pause()
        self._layout_timer.stop()
        self.save_layout()
        self.recovery.close()  # a clean close: nothing to recover
        app = QApplication.instance()
        if app is not None:
            app.removeEventFilter(self)
        event.accept()

    # -- crash recovery -------------------------------------------------------------------
    def choose_recovery(self, documents: list[RecoveredDocument]) -> tuple[str, RecoveredDocument | None]:
        """Ask what to do with recovered documents (tests replace this): ("open", one of
        them) or ("keep", None); the dialog's Discard deletes files itself."""
        dialog = RecoveryDialog(documents, self)
        dialog.exec()
        return dialog.choice

    def offer_recovery(self, always: bool = False) -> bool:
        """Offer the recovery files of studios that did not close cleanly (at start, and
        File > Recover unsaved documents); returns whether one was opened."""
        documents = orphaned_documents(self.recovery.folder)
        if not documents:
            if always:
                self.statusBar().showMessage(
                    f"no unsaved documents to recover in {self.recovery.folder}", 6000)
            return False
        action, chosen = self.choose_recovery(documents)
        if action != "open" or chosen is None:
            return False
        return self.open_recovered(chosen)

    def open_recovered(self, recovered: RecoveredDocument) -> bool:
        """Open a recovery file as the document, with unsaved changes (Save writes to the
        document's own file, or asks), then delete the recovery file: this session keeps its own."""
        from engine.formats.motion_json import load_motion_json

        try:
            motion = load_motion_json(recovered.motion_path)
        except (EmphasisError, OSError) as exc:
            self.show_error("Cannot recover the document", str(exc))
            return False
        if not self.maybe_save():
            return False
        self.document.replace(motion, recovered.original, recovered.name)
        self.document.undo_stack.resetClean()  # unsaved: the changes are not in any file yet
        if self.recovery.write_now():
            recovered.discard()
        self.statusBar().showMessage(f"recovered {recovered.label()}", 8000)
        return True

    def show_shortcuts(self) -> None:
        QMessageBox.information(self, "Shortcuts", SHORTCUTS)


#: Settings key: draw boxes instead of a glTF file's character (View > Draw boxes).
BOXES_SETTING = "view/boxes"

SHORTCUTS = """\
Space  play / pause           Left / Right  step one frame
Home / End (viewport)  first / last frame
Ctrl+Z  undo                  Ctrl+Shift+Z  redo
Curves: drag a key to move it (Ctrl: free time, Shift: one axis);
  click / Shift-click select; drag on empty space box-selects (Ctrl: deselect);
  middle-drag pans; wheel zooms (Ctrl: time, Shift: angle); Del deletes;
  double-click inserts; F frames the selected keys, Home frames all;
  A / Alt+A / Ctrl+I select all / none / invert; K column; I insert at the playhead;
  Ctrl+C / Ctrl+V (Ctrl+Shift+V relative) copy / paste; arrows nudge;
  G / S / R move / scale / rotate the selected keys with the mouse, no button held:
    click or Enter confirms, right-click or Esc cancels, X / Y time / value only,
    type a number (- . Backspace) for the exact amount, Ctrl snaps, Shift precise;
  . pivot (box centre, 2D cursor, each key); Shift+S snap menu; Ctrl+G playhead to the
    selected keys; Shift+Tab snapping on/off; Edit > Transform keys > Scale by factors...;
  T cycles the selected keys' interpolation (pchip, linear, constant, Bezier); N normalizes to -1..1;
  V sets the selected keys' handle type (Free, Vector, Aligned, Automatic, Auto Clamped);
  drag a selected Bezier key's handle end to shape it (aligned keep the other colinear);
    click / Shift+click a handle end (or box it) to select handles: dragging a selected one
    moves every selected handle by the same offset (Esc / right-click cancels);
  Shift+E extrapolation (Constant, Linear, Make Cyclic, with Offset, Clear Cyclic);
  right-click a key for its menu (interpolation, handle type, copy, delete);
  tween bar: Alt+1..4 tween / blend / push-pull / ease on the slider (drag it, or arrows and
  Page Up / Down; Return or release commits, Escape cancels); Alt+O smooths (Curve tools menu);
  Shift+Alt+1..4 (or Alt+D, the Blend menu) the same tools with the mouse, no button held:
    left / right sets the amount, Ctrl 10 % steps, Shift precise, type a percentage,
    E (or Shift+E, as Blender) overshoot (past -100 .. +100 %; again: back), click or Enter
    confirms, right-click or Esc cancels; the Blend menu also holds Blend offset, Blend to ease,
    Blend to default value, Match slope, Shear keys (D flips its direction), Scale average,
    Time offset (frames), Gaussian smooth, Butterworth smooth (Tab: its cutoff in Hz on the
    slider, again: the blend) and Ease (Blender) (Tab: its sharpness, again: the factor);
  click the time ruler or drag the yellow line to scrub.
  Up / Down with no key selected, or Ctrl+Up / Ctrl+Down anywhere: jump to the next / previous key;
  Ctrl+P preview range (the selected keys, or drag a box; P on the key strip), Alt+P clears it;
  Ctrl+F filters channels by name (text, or * ? wildcards); H / Shift+H hide the selected /
  unselected channels, Alt+H reveals all; the strip under the curves: click a diamond to select
  that frame's keys, drag it to move them in time. Edit > Selection sets saves and recalls selections.
  Control points: click one to inspect it (on, scale 0..2 in the row above the plot),
  right-click for its menu (switch off, scale); Ctrl+Shift+B bakes emphasis to keys.
Viewport: drag orbits, Shift/middle-drag pans, wheel zooms,
  R or double-click resets the camera, O or Ctrl+G overlays the ghost,
  Shift+O onion skin (View > Onion skin settings: how many, how far apart),
  C shows the Cartoon Animation Filter's figure as a third panel,
  B or Ctrl+B draws boxes instead of a glTF file's character (and back),
  Ctrl+Shift+F follows the root; click a bone to select its object (Shift-click adds).
Emphasis panel: my presets saves, applies and deletes presets; Body parts puts the rates
  on just the arms, legs, spine or root.
Capture: Ctrl+Shift+P plant contacts, Ctrl+Shift+H hold the selected limb,
  Ctrl+Shift+K re-key the capture."""
