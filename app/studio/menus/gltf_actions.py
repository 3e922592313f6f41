"""Studio menu item File > Import > glTF 2.0 (``.gltf``, ``.glb``).

The file is read first; when it has several animations a dialog asks which one;
when the chosen animation is dense (resampled at every frame) the keys-mode dialog
of :mod:`app.studio.menus.mocap_actions` asks how its capture becomes keys, as for BVH. The
questions go through module-level functions so tests can answer them without modal
dialogs. ``install(window)`` is called by :func:`app.studio.menus.mocap_actions.install`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from PySide6.QtGui import QAction
from PySide6.QtWidgets import QInputDialog, QWidget

from app.studio.io_worker import io_runner
from app.studio.menus import mocap_actions
from app.studio.menus.window import MenuWindow
from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, KeySpec, parse_keys_mode
from engine.capture.keying import rekey
from engine.errors import EmphasisError
from engine.formats.gltf_import import animation_names, load_gltf
from engine.formats.io import reading_notes
from engine.model.motion import Motion

PATTERN = "glTF 2.0 (*.glb *.gltf);;All files (*)"


def ask_animation(parent: QWidget, names: list[str]) -> int | None:
    """The index of the animation to import, or None when cancelled."""
    choice, ok = QInputDialog.getItem(parent, "Import glTF", "This file has several animations; import:",
                                      names, 0, False)
    return names.index(choice) if ok and choice in names else None


class GltfActions:
    """File > Import > glTF bound to one main window."""

    def __init__(self, window: MenuWindow) -> None:
        self.window = window
        #: The parent of the action and the dialogs.
        self.parent_widget = window.window()
        self.import_gltf = QAction("&glTF 2.0 (.glb, .gltf)\N{HORIZONTAL ELLIPSIS}", self.parent_widget)
        self.import_gltf.setObjectName("import_gltf")
        self.import_gltf.triggered.connect(self.run_import)

    def run_import(self, wait: bool = False) -> bool:
        """Pick a file, then (when needed) an animation and a keys mode; open it as the document."""
        path = mocap_actions.ask_open_path(self.parent_widget, "Import glTF", PATTERN)
        return False if path is None else self.import_path(path, wait=wait)

    def import_path(self, path: Path, animation: int | None = None, spec: KeySpec | None = None,
                    wait: bool = False) -> bool:
        """Load ``path`` (asking for the animation and keys mode unless given) and open it.
        The file is read, and re-keyed when another keys mode is chosen, on a worker thread
        (:mod:`app.studio.io_worker`); the document changes only once that is done, and a file
        that cannot be read leaves it. Returns whether the import started (or, with ``wait``,
        whether it opened)."""
        runner = io_runner(self.window)
        if runner.busy("read"):
            self.window.statusBar().showMessage(f"still {runner.labels()[0]}", 6000)
            return False
        path = Path(path)
        try:
            names = animation_names(path)
        except (EmphasisError, OSError) as exc:
            self.window.show_error("Cannot import glTF", str(exc))
            return False
        if animation is None and len(names) > 1:
            animation = ask_animation(self.parent_widget, names)
            if animation is None:
                return False
        opened: list[bool] = []
        label = f"importing {path.name}\N{HORIZONTAL ELLIPSIS}"

        def failed(exc: BaseException) -> None:
            self.window.show_error("Cannot import glTF", str(exc) if isinstance(exc, (EmphasisError, OSError))
                                   else f"{path}: unexpected error: {exc!r}")

        def keyed(motion: Motion) -> None:
            if not mocap_actions.open_imported(self.window, motion, path):
                return
            opened.append(True)
            keys = sum(len(c) for c in motion.rotations.values())
            shown = names[animation or 0] if names else "still pose"
            notes = reading_notes(motion)  # what the reader read differently from the literal file
            viewport = getattr(self.parent_widget, "viewport", None)
            character = f"; {viewport.character_load.summary()}" if viewport is not None else ""
            self.window.statusBar().showMessage(
                f"imported {path.name} ({shown}): {len(motion.skeleton)} joints, {keys} keys{character}"
                + "".join(f"; note: {note}" for note in notes), 15000 if notes else 10000)

        def read(motion: Motion) -> None:
            chosen = spec
            if motion.capture is not None:
                if chosen is None:
                    chosen = mocap_actions.ask_keys_mode(self.parent_widget, "Import glTF", None,
                                                         len(motion.capture.frames))
                    if chosen is None:
                        return
                if chosen != parse_keys_mode(DEFAULT_CAPTURE_KEYS):
                    runner.run(label, lambda: rekey(motion, chosen), keyed, failed)
                    return
            keyed(motion)

        runner.run(label, lambda: load_gltf(path, animation=animation), read, failed)
        if wait:
            runner.wait("read")
        return bool(opened) if wait else True


class GltfWindow(MenuWindow, Protocol):
    """The window :func:`install` adds the action to; it keeps it as ``gltf_actions``."""

    gltf_actions: GltfActions


def install(window: GltfWindow) -> GltfActions:
    """Add File > Import > glTF to ``window``."""
    actions = GltfActions(window)
    window.import_menu.addAction(actions.import_gltf)
    window.gltf_actions = actions
    return actions
