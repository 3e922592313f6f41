"""Studio menu items for motion capture: File > Import > BVH, File > Export > BVH and glTF.

``install(window)`` adds the actions to the main
window's menus. Importing asks for the key extraction mode in a small dialog
(key poses with a density from coarse to fine, the default; auto / all / every N
frames); exporting writes the document's emphasised
motion (``engine.formats.bvh`` / ``engine.formats.gltf``). The file and mode questions go through
module-level functions so tests can answer them without modal dialogs.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QSlider,
    QSpinBox,
    QWidget,
)

from app.studio.child_read import read_motion
from app.studio.document import prepared_session
from app.studio.io_worker import io_runner
from app.studio.menus.window import MenuWindow
from engine.capture.key_extraction import DEFAULT_POSE_DENSITY, ROTATION_TOLERANCE, KeySpec
from engine.errors import EmphasisError
from engine.formats.bvh import baked_bvh_text, write_bvh_file
from engine.formats.gltf import export_frames, write_glb
from engine.formats.gltf_keep import KEPT_SUFFIXES, gltf_origin, write_kept_gltf
from engine.formats.motion_json import write_atomic
from engine.incremental.session import EditSession
from engine.model.motion import Motion

if TYPE_CHECKING:  # gltf_actions imports this module: install() imports it when it runs
    from app.studio.menus.gltf_actions import GltfActions

MODES = ("poses", "auto", "all", "every")
MODE_LABELS = {
    "poses": "Key poses: whole-body poses at the steps, extremes and holds",
    "auto": f"Auto: holds, reversals, within {ROTATION_TOLERANCE:g}\N{DEGREE SIGN} of the capture",
    "all": "All: a key on every frame",
    "every": "Every N frames",
}
#: Steps of the key pose density slider (0 coarse .. DENSITY_STEPS fine).
DENSITY_STEPS = 100


class KeysModeDialog(QDialog):
    """Asks how dense capture becomes keys: key poses with a density (coarse 0 to fine 1,
    the default), auto, all, or every N frames; ``initial`` preselects a mode."""

    def __init__(self, parent: QWidget | None = None, frames: int | None = None,
                 title: str = "Import BVH", initial: KeySpec | None = None) -> None:
        super().__init__(parent)
        self.setWindowTitle(title)
        self.setObjectName("keys_mode_dialog")
        form = QFormLayout(self)
        if frames is not None:
            form.addRow(QLabel(f"{frames} frames of capture."))
        self.mode = QComboBox(self)
        self.mode.setObjectName("keys_mode")
        for m in MODES:
            self.mode.addItem(MODE_LABELS[m], m)
        form.addRow("Keys:", self.mode)
        self.density = QSlider(Qt.Orientation.Horizontal, self)
        self.density.setObjectName("keys_density")
        self.density.setRange(0, DENSITY_STEPS)
        self.density.setValue(round(DEFAULT_POSE_DENSITY * DENSITY_STEPS))
        self.density.setToolTip("fewer key poses (coarse) ... more (fine)")
        self.density_value = QLabel(self)
        row = QHBoxLayout()
        row.addWidget(QLabel("coarse", self))
        row.addWidget(self.density, 1)
        row.addWidget(QLabel("fine", self))
        row.addWidget(self.density_value)
        form.addRow("Density:", row)
        self.density.valueChanged.connect(self._show_density)
        self.step = QSpinBox(self)
        self.step.setObjectName("keys_step")
        self.step.setRange(1, 100000)
        self.step.setValue(10)
        self.step.setSuffix(" frames")
        form.addRow("N:", self.step)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Ok
                                   | QDialogButtonBox.StandardButton.Cancel, parent=self)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)
        self.mode.currentIndexChanged.connect(self._sync)
        if initial is not None:
            self.mode.setCurrentIndex(MODES.index(initial.mode))
            if initial.mode == "every":
                self.step.setValue(initial.step)
            if initial.mode == "poses":
                self.density.setValue(round(initial.density * DENSITY_STEPS))
        self._show_density()
        self._sync()

    def _sync(self) -> None:
        self.step.setEnabled(self.mode.currentData() == "every")
        self.density.setEnabled(self.mode.currentData() == "poses")

    def _show_density(self) -> None:
        self.density_value.setText(f"{self.density.value() / DENSITY_STEPS:.2f}")

    def spec(self) -> KeySpec:
        """The chosen mode."""
        mode = self.mode.currentData()
        if mode == "every":
            return KeySpec("every", int(self.step.value()))
        if mode == "poses":
            return KeySpec("poses", density=self.density.value() / DENSITY_STEPS)
        return KeySpec(mode)


def ask_keys_mode(parent: QWidget, title: str = "Import BVH", initial: KeySpec | None = None,
                  frames: int | None = None) -> KeySpec | None:
    """Show :class:`KeysModeDialog`; None when cancelled."""
    dialog = KeysModeDialog(parent, frames, title, initial)
    return dialog.spec() if dialog.exec() == QDialog.DialogCode.Accepted else None


def ask_open_path(parent: QWidget, title: str, pattern: str) -> Path | None:
    """A file to open, or None."""
    path, _ = QFileDialog.getOpenFileName(parent, title, "", pattern)
    return Path(path) if path else None


def ask_save_path(parent: QWidget, title: str, suggestion: str, pattern: str) -> Path | None:
    """A file to write, or None."""
    path, _ = QFileDialog.getSaveFileName(parent, title, suggestion, pattern)
    return Path(path) if path else None



def open_imported(window: MenuWindow, motion: Motion, path: Path, session: EditSession | None = None) -> bool:
    """Open an imported ``motion`` (already read: a file that cannot be read never asks about
    unsaved changes) as ``window``'s document, and add ``path`` to Open Recent; False when
    the user keeps the unsaved work. ``session``: its emphasis, when the worker made it
    (:func:`app.studio.document.prepared_session`)."""
    if not window.maybe_save():
        return False
    window.document.replace(motion, path.resolve(), None, session)
    window.add_recent(path.resolve())
    return True

class MocapActions:
    """The three actions bound to one main window."""

    def __init__(self, window: MenuWindow) -> None:
        self.window = window
        #: The parent of the actions and the dialogs.
        self.parent_widget = widget = window.window()
        self.import_bvh = QAction("&BVH motion capture\N{HORIZONTAL ELLIPSIS}", widget)
        self.import_bvh.setObjectName("import_bvh")
        self.import_bvh.triggered.connect(self.run_import)
        self.export_bvh = QAction("&BVH (emphasised)\N{HORIZONTAL ELLIPSIS}", widget)
        self.export_bvh.setObjectName("export_bvh")
        self.export_bvh.triggered.connect(self.run_export_bvh)
        self.export_gltf = QAction("&glTF 2.0 (.glb, .gltf)\N{HORIZONTAL ELLIPSIS}", widget)
        self.export_gltf.setObjectName("export_gltf")
        self.export_gltf.triggered.connect(self.run_export_gltf)

    def _status(self, text: str) -> None:
        self.window.statusBar().showMessage(text, 8000)

    def _error(self, title: str, text: str) -> None:
        self.window.show_error(title, text)

    def _stem(self) -> str:
        doc = self.window.document
        if doc.path is not None:
            return str(Path(doc.path).with_suffix(""))
        return doc.name or "motion"

    def run_import(self, wait: bool = False) -> bool:
        """File > Import > BVH: pick a file and a keys mode, open it as the document (see
        :meth:`import_path`)."""
        path = ask_open_path(self.parent_widget, "Import BVH", "BVH motion capture (*.bvh);;All files (*)")
        if path is None:
            return False
        spec = ask_keys_mode(self.parent_widget)
        if spec is None:
            return False
        return self.import_path(path, spec, wait)

    def import_path(self, path: Path, spec: KeySpec, wait: bool = False) -> bool:
        """Load ``path`` with ``spec`` on a worker thread (:mod:`app.studio.io_worker`) and open
        it once read (the unsaved-changes question comes only then; a file that cannot be read
        leaves the document), and add it to Open Recent. Returns whether the read started,
        or with ``wait`` whether it opened."""
        runner = io_runner(self.window)
        if runner.busy("read"):
            self._status(f"still {runner.labels()[0]}")
            return False
        path = Path(path)
        opened: list[bool] = []

        def read() -> tuple[Motion, EditSession]:
            motion: Motion = read_motion(path, str(spec))  # a long file in a child process
            return motion, prepared_session(motion)  # its emphasis too, off the GUI thread

        def done(imported: tuple[Motion, EditSession]) -> None:
            motion = imported[0]
            if open_imported(self.window, motion, path, imported[1]):
                keys = sum(len(c) for c in motion.rotations.values())
                self._status(f"imported {path.name}: {len(motion.skeleton)} joints, {keys} keys ({spec})")
                opened.append(True)

        def failed(exc: BaseException) -> None:
            self._error("Cannot import BVH", str(exc) if isinstance(exc, (EmphasisError, OSError))
                        else f"{path}: unexpected error: {exc!r}")

        runner.run(f"importing {path.name}\N{HORIZONTAL ELLIPSIS}", read, done, failed)
        if not wait:
            return True
        runner.wait("read")
        return bool(opened)

    def run_export_bvh(self) -> bool:
        """File > Export > BVH: the emphasised motion, the source's layout and frame time."""
        path = ask_save_path(self.parent_widget, "Export BVH", self._stem() + "-emphasised.bvh",
                             "BVH motion capture (*.bvh)")
        return False if path is None else self.export_bvh_to(_with_suffix(path, ".bvh"))

    def export_bvh_to(self, path: Path) -> bool:
        """Write the document's emphasised motion to ``path`` as BVH (atomically)."""
        result = self.window.document.result()
        try:
            text = baked_bvh_text(result, export_frames(result))
            write_atomic(path, lambda tmp: write_bvh_file(tmp, text))
        except (EmphasisError, OSError, ValueError) as exc:
            self._error("Cannot export BVH", f"{path}: {exc}")
            return False
        self._status(f"wrote {path}")
        return True

    def gltf_source(self) -> Path | None:
        """The glTF file the document was imported from (its motion came from it and it is
        still there), which File > Export > glTF gives back; None otherwise (box skeleton)."""
        doc = self.window.document
        path = Path(doc.path) if doc.path is not None else None
        if path is None or path.suffix.lower() not in KEPT_SUFFIXES or not path.is_file():
            return None
        return path if gltf_origin(doc.result()) is not None else None

    def run_export_gltf(self) -> bool:
        """File > Export > glTF: the imported glTF file with the emphasised animation added,
        else skeleton, box meshes and the emphasised animation."""
        source = self.gltf_source()
        if source is not None:
            suffix = source.suffix.lower()
            pattern = "glTF binary (*.glb)" if suffix == ".glb" else "glTF (*.gltf)"
            path = ask_save_path(self.parent_widget, "Export glTF", self._stem() + "-emphasised" + suffix,
                                 pattern)
            if path is None:
                return False
            return self.export_gltf_to(path if path.suffix.lower() in KEPT_SUFFIXES else
                                       _with_suffix(path, suffix))
        path = ask_save_path(self.parent_widget, "Export glTF", self._stem() + ".glb", "glTF binary (*.glb)")
        return False if path is None else self.export_gltf_to(_with_suffix(path, ".glb"))

    def export_gltf_to(self, path: Path) -> bool:
        """Write the document at ``path`` (atomically): the imported glTF file kept whole with the
        emphasised animation beside the original (:mod:`engine.formats.gltf_keep`), else a
        ``.glb`` box skeleton (:mod:`engine.formats.gltf`)."""
        result = self.window.document.result()
        source = self.gltf_source()
        try:
            if source is not None and path.suffix.lower() in KEPT_SUFFIXES:
                made = write_kept_gltf(result, source, path)
                self._status(f"wrote {path}: {source.name} kept, animation {made.animation!r} added")
                return True
            write_glb(result, export_frames(result), path)
        except (EmphasisError, OSError, ValueError) as exc:
            self._error("Cannot export glTF", f"{path}: {exc}")
            return False
        self._status(f"wrote {path}")
        return True


def _with_suffix(path: Path, suffix: str) -> Path:
    return path if path.suffix.lower() == suffix else path.with_suffix(suffix)


class MocapWindow(MenuWindow, Protocol):
    """The window :func:`install` adds the actions to; it keeps them as ``mocap_actions`` (and
    the glTF import's as ``gltf_actions``)."""

    mocap_actions: MocapActions
    gltf_actions: GltfActions


def install(window: MocapWindow) -> MocapActions:
    """Add Import > BVH, Export > BVH and Export > glTF to ``window`` (one of the main
    window's optional menu modules, :data:`app.studio.main_window.PLUGIN_MODULES`)."""
    actions = MocapActions(window)
    window.import_menu.addAction(actions.import_bvh)
    from app.studio.menus import gltf_actions  # File > Import > glTF, beside BVH

    gltf_actions.install(window)
    window.export_menu.addAction(actions.export_bvh)
    window.export_menu.addAction(actions.export_gltf)
    window.mocap_actions = actions
    return actions
