"""The Emphasis panel's preset menu (issue 26): the user's named presets and body-part presets.

- **Save preset...** asks a name and writes the document's emphasis setup (every rate and
  switch of the figure, and the per-object overrides) as ``NAME.preset.json`` in the user's
  config folder (``QStandardPaths.AppConfigLocation`` + ``presets/``, on Linux
  ``~/.config/EmphasisStudio/Emphasis Studio/presets/``; ``$EMPHASIS_STUDIO_PRESETS`` when
  set). Saving a name again replaces its file.
- The saved presets are listed (read when the menu opens): choosing one applies it (one undo
  step). A file that cannot be read is listed greyed, its tooltip the reader's message
  (file, place, problem); applying it says the message.
- **Delete preset** removes one file.
- **Body parts**: arms, legs, spine, root: the current rates (the panel's, in its scope) on
  just those objects, found by their names (:data:`engine.model.presets.BODY_PARTS`), as
  their own rates, the figure's rates 0 (one undo step). Parts add up: right after one, the
  figure's rates are 0, and the next part gets the rates the previous one got (arms, then legs).

The rules and the file format are :mod:`engine.model.presets`.
"""

from __future__ import annotations

import os
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, QStandardPaths
from PySide6.QtWidgets import QInputDialog, QMenu, QPushButton

from engine.errors import EmphasisError
from engine.model.presets import (
    BODY_PART_NAMES,
    PRESET_SUFFIX,
    UserPreset,
    body_part_objects,
    load_preset_file,
    preset_file_name,
    preset_of,
    save_preset_file,
    with_rates_on,
    with_user_preset,
)
from engine.model.settings import EmphasisSettings

if TYPE_CHECKING:
    from app.studio.panels.emphasis_panel import EmphasisPanel

#: Environment variable naming the presets folder (tests; else the config folder's presets/).
FOLDER_VARIABLE = "EMPHASIS_STUDIO_PRESETS"


def presets_folder() -> Path:
    """Where user presets are kept (see the module docstring)."""
    chosen = os.environ.get(FOLDER_VARIABLE)
    if chosen:
        return Path(chosen)
    base = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppConfigLocation)
    return Path(base) / "presets"


class UserPresets(QObject):
    """The "my presets" button and its menu on ``panel`` (see the module docstring)."""

    def __init__(self, panel: EmphasisPanel, folder: Path | None = None) -> None:
        super().__init__(panel)
        self.panel = panel
        self.document = panel.document
        self.folder = folder if folder is not None else presets_folder()
        self.button = QPushButton("my presets")
        self.button.setObjectName("user_presets_button")
        self.button.setToolTip("Save the emphasis setup (rates, switches, per-object rates) as a named "
                               "preset, apply or delete one; body parts: the current rates on just the "
                               "arms, legs, spine or root")
        self.menu = QMenu(self.button)
        self.menu.setObjectName("user_presets_menu")
        self.menu.aboutToShow.connect(self.rebuild)
        # (figure settings a body-part preset left, the rates it gave the part): the next part
        # gets those rates while the figure is still as it was left.
        self._last_part: tuple[EmphasisSettings, EmphasisSettings] | None = None
        self.button.setMenu(self.menu)
        self.rebuild()

    # -- files -------------------------------------------------------------------------
    def files(self) -> list[Path]:
        """The preset files in the folder, by name."""
        if not self.folder.is_dir():
            return []
        return sorted(self.folder.glob("*" + PRESET_SUFFIX), key=lambda p: p.name.lower())

    def read(self) -> list[tuple[Path, UserPreset | str]]:
        """Each preset file with its preset, or the reader's message when it cannot be read."""
        out: list[tuple[Path, UserPreset | str]] = []
        for path in self.files():
            try:
                out.append((path, load_preset_file(path)))
            except (EmphasisError, OSError) as exc:
                out.append((path, str(exc)))
        return out

    def ask_name(self) -> str | None:
        """The name to save under (a dialog; tests replace this)."""
        name, ok = QInputDialog.getText(self.panel, "Save emphasis preset", "Preset name:")
        return name if ok else None

    def save(self, name: str | None = None) -> Path | None:
        """Save the document's emphasis setup as preset ``name`` (asked when None)."""
        if name is None:
            name = self.ask_name()
        if name is None or not name.strip():
            return None
        path = self.folder / preset_file_name(name)
        try:
            save_preset_file(path, preset_of(self.document.motion, name))
        except OSError as exc:
            self.panel.message.emit(f"cannot save the preset: {path}: {exc.strerror or exc}")
            return None
        self.panel.message.emit(f"saved preset {name.strip()!r} to {path}")
        self.rebuild()
        return path

    def apply(self, path: Path) -> bool:
        """Apply the preset in ``path`` (one undo step); a file that cannot be read is said."""
        try:
            preset = load_preset_file(path)
        except (EmphasisError, OSError) as exc:
            self.panel.message.emit(str(exc))
            return False
        motion = with_user_preset(self.document.motion, preset)
        if motion is not self.document.motion:
            self.document.apply(motion, f"Preset {preset.name}")
        return True

    def delete(self, path: Path) -> None:
        """Remove the preset file ``path``."""
        try:
            path.unlink()
        except OSError as exc:
            self.panel.message.emit(f"cannot delete {path}: {exc.strerror or exc}")
        self.rebuild()

    # -- body parts ----------------------------------------------------------------------
    def apply_body_part(self, part: str) -> bool:
        """The panel's current rates on just the objects of ``part`` (one undo step)."""
        motion = self.document.motion
        objects = body_part_objects(motion, part)
        if not objects:
            self.panel.message.emit(f"no {part} found in this skeleton (by the objects' names)")
            return False
        rates = self.panel.shown_settings()
        last = self._last_part
        if last is not None and self.panel.targets() is None and motion.settings == last[0]:
            rates = last[1]  # the figure is at rates 0 from the previous part: the same rates again
        after = with_rates_on(motion, objects, rates)
        self._last_part = (after.settings, rates)
        if after is not motion:
            self.document.apply(after, f"Rates on the {part} only ({len(objects)} objects)")
        shown = ", ".join(objects[:4]) + (f" and {len(objects) - 4} more" if len(objects) > 4 else "")
        self.panel.message.emit(f"the current rates on the {part} only: {shown}")
        return True

    # -- the menu ------------------------------------------------------------------------
    def rebuild(self) -> None:
        """Fill the menu from the folder."""
        menu = self.menu
        menu.clear()
        menu.addAction("Save preset...", lambda: self.save()).setObjectName("save_user_preset")
        presets = self.read()
        if presets:
            menu.addSeparator()
        delete = QMenu("Delete preset", menu)
        for path, preset in presets:
            text = preset.name if isinstance(preset, UserPreset) else path.name
            action = menu.addAction(text, partial(self.apply, path))
            action.setObjectName(f"apply_user_preset_{text}")
            if not isinstance(preset, UserPreset):
                action.setEnabled(False)
                action.setToolTip(preset)
            delete.addAction(text, partial(self.delete, path))
        menu.setToolTipsVisible(True)
        menu.addSeparator()
        menu.addMenu(delete).setEnabled(bool(presets))
        parts = menu.addMenu("Body parts (the current rates on just them)")
        for part in BODY_PART_NAMES:
            parts.addAction(part, partial(self.apply_body_part, part)).setObjectName(f"body_part_{part}")
