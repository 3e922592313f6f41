"""Edit > Selection sets (issue 26): name the current selection, recall it, delete it.

A set holds the selected objects (the skeleton tree) and the channels with selected keys in
the curve editor. **Save selection as set...** asks a name (an existing name is replaced);
choosing a set selects its objects again and every key of its channels (what the motion
still has); **Delete set** removes one. The sets are kept in the studio's settings
(``selection_sets``, JSON), so they outlive the session and follow the user from file to
file: a set recalled on another rig selects the objects and channels it has.

The rules are :mod:`engine.edits.selection_sets`.
"""

from __future__ import annotations

from functools import partial

from PySide6.QtCore import QSettings, QTimer, Signal
from PySide6.QtWidgets import QInputDialog, QMenu, QWidget

from app.studio.curves.curve_editor import CurveEditor
from engine.edits import selection as sel
from engine.edits.selection_sets import (
    SelectionSet,
    capture,
    deleted,
    named,
    recalled,
    saved,
    sets_from_json,
    sets_to_json,
)
from engine.errors import EditError

#: The settings key the sets are kept under.
SETS_SETTING = "selection_sets"


class SelectionSetsMenu(QMenu):
    """The submenu (see the module docstring); ``sets`` the sets as kept."""

    #: A line for the status bar.
    message = Signal(str)

    def __init__(self, editor: CurveEditor, settings: QSettings, parent: QWidget | None = None) -> None:
        super().__init__("Selection &sets", parent)
        self.setObjectName("selection_sets_menu")
        self.editor = editor
        self.document = editor.document
        self.settings = settings
        self.sets: tuple[SelectionSet, ...] = ()
        raw = settings.value(SETS_SETTING, "")
        if isinstance(raw, str) and raw:
            try:
                self.sets = sets_from_json(raw, f"{settings.fileName()}: {SETS_SETTING}")
            except EditError as exc:  # a damaged setting: said once, the sets start empty
                QTimer.singleShot(0, partial(self.message.emit, str(exc)))
        self.delete_menu = QMenu("&Delete set", self)
        self._rebuild()

    def ask_name(self) -> str | None:
        """The name for a new set (a dialog; tests replace this)."""
        name, ok = QInputDialog.getText(self, "Save selection set", "Name:")
        return name if ok else None

    def save_current(self, name: str | None = None) -> SelectionSet | None:
        """Keep the current selection as set ``name`` (asked when None)."""
        if name is None:
            name = self.ask_name()
        if name is None or not name.strip():
            return None
        channels = sorted({key for key, _i in self.editor.selected_keys})
        new = capture(name, self.document.selected, channels)
        self._store(saved(self.sets, new))
        self.message.emit(f"selection set {new.name!r}: {len(new.objects)} objects, "
                          f"{len(new.channels)} channels")
        return new

    def recall(self, name: str) -> None:
        """Select set ``name``'s objects and every key of its channels."""
        objects, channels = recalled(named(self.sets, name), self.document.motion)
        self.document.set_selection(objects)
        self.editor.set_key_selection(sel.all_keys(self.document.motion, channels))
        self.message.emit(f"selected set {name!r}")

    def delete(self, name: str) -> None:
        """Forget set ``name``."""
        self._store(deleted(self.sets, name))
        self.message.emit(f"deleted selection set {name!r}")

    def _store(self, sets: tuple[SelectionSet, ...]) -> None:
        self.sets = sets
        self.settings.setValue(SETS_SETTING, sets_to_json(sets))
        self._rebuild()

    def _rebuild(self) -> None:
        self.clear()
        self.delete_menu.clear()
        self.save_action = self.addAction("Save selection as set...", lambda: self.save_current())
        self.save_action.setObjectName("save_selection_set")
        self.addSeparator()
        for s in self.sets:
            self.addAction(s.name, partial(self.recall, s.name)).setObjectName(f"recall_set_{s.name}")
            self.delete_menu.addAction(s.name, partial(self.delete, s.name))
        self.addSeparator()
        self.addMenu(self.delete_menu)
        self.delete_menu.setEnabled(bool(self.sets))
