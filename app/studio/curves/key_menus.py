"""Per-key interpolation and the key's right-click menu in the curve editor (issue 12).

The rules are :mod:`engine.edits.interpolation`; this module maps input onto them:

* Edit > Key interpolation (and the key menu): pchip, linear, constant or the motion's
  default for the selected keys, one undo step;
* T in the curves cycles the selected keys pchip -> linear -> constant -> Bézier -> pchip;
* a right click on a key selects it (unless it is already selected) and opens its menu:
  interpolation, handle type, copy, delete.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, QPoint
from PySide6.QtGui import QAction, QActionGroup
from PySide6.QtWidgets import QMenu, QWidget

from engine.edits.interpolation import CHOICES, modes_of, set_interpolation
from engine.edits.selection import KeyRef
from engine.errors import EditError
from engine.model.curves import KeyMode

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: The order T steps through.
CYCLE: tuple[KeyMode, ...] = ("pchip", "linear", "constant", "bezier")
LABELS = dict(CHOICES)


class KeyInterpolation(QObject):
    """The editor's interpolation commands and menus (one per editor)."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.last_menu: QMenu | None = None  # the key menu shown last (tests read it)

    def set_selected(self, mode: KeyMode) -> int:
        """The selected keys' intervals become ``mode`` (one undo step); returns how many changed."""
        editor = self.editor
        try:
            result = set_interpolation(editor.document.motion, editor.selected_keys, mode)
        except EditError as exc:
            editor.message.emit(str(exc))
            return 0
        editor.apply_edit(result, f"Interpolation {LABELS[mode].lower()} ({result.count} keys)")
        return result.count

    def cycle(self) -> int:
        """T: pchip -> linear -> constant -> Bézier -> pchip, from the selected keys' current mode (a key
        that follows the motion's interpolant counts as that one; several modes: pchip)."""
        motion = self.editor.document.motion
        chosen = modes_of(motion, self.editor.selected_keys)
        modes = {motion.interpolant if m == "inherit" else m for m in chosen}
        now = next(iter(modes)) if len(modes) == 1 else None
        following = CYCLE[(CYCLE.index(now) + 1) % len(CYCLE)] if now in CYCLE else CYCLE[0]
        return self.set_selected(following)

    def fill_menu(self, menu: QMenu) -> None:
        """Add the four choices to ``menu``, checked by the selected keys' modes when shown."""
        group = QActionGroup(menu)
        actions: dict[KeyMode, QAction] = {}
        for mode, label in CHOICES:
            action = QAction(label, menu)
            action.setCheckable(True)
            action.setData(mode)
            action.triggered.connect(lambda _checked=False, m=mode: self.set_selected(m))
            group.addAction(action)
            menu.addAction(action)
            actions[mode] = action
        group.setExclusive(False)

        def checks() -> None:
            modes = modes_of(self.editor.document.motion, self.editor.selected_keys)
            for mode, action in actions.items():
                action.setChecked(modes == {mode})
                action.setEnabled(bool(self.editor.selected_keys))

        menu.aboutToShow.connect(checks)

    def edit_menu(self, parent: QWidget) -> QMenu:
        """Edit > Key interpolation (T in the curves cycles)."""
        menu = QMenu("Key &interpolation (T in the curves cycles)", parent)
        self.fill_menu(menu)
        return menu

    def key_menu(self, ref: KeyRef) -> QMenu:
        """The menu of the key ``ref``: it is selected first unless it already is."""
        editor = self.editor
        if ref not in editor.selected_keys:
            editor.set_key_selection({ref})
        count = len(editor.selected_keys)
        menu = QMenu(editor)
        sub = menu.addMenu(f"Interpolation ({count} key{'s' if count != 1 else ''})")
        self.fill_menu(sub)
        editor.bezier_handles.fill_menu(menu.addMenu("Handle type (V)"))  # app.studio.curves.handle_items
        menu.addAction("Copy (Ctrl+C)", editor.copy_selected)
        menu.addAction("Delete (Del)", editor.delete_selected)
        menu.addAction("Scale by factors... (S: with the mouse)", editor.open_scale_dialog)
        self.last_menu = menu
        return menu

    def open_key_menu(self, ref: KeyRef, screen_pos: QPoint) -> None:
        """Right click on a key: its menu at the pointer."""
        self.key_menu(ref).popup(screen_pos)


__all__ = ["CYCLE", "KeyInterpolation"]
