"""The curve editor's tween bar and curve tools (issue 26): the Curve tools menu, the filter
dialogs and their shortcuts in the curves.

The rules are :mod:`engine.edits.tween` and :mod:`engine.edits.filters`; this module maps
input onto them, each tool one undo step on the selected keys of the shown, unlocked channels:

* Alt+1 / Alt+2 / Alt+3 / Alt+4 (curves focused) pick tween, blend to neighbour, push/pull or
  ease in the tween bar and give its slider the keyboard (:mod:`app.studio.curves.tween_bar`);
* Curve tools > Euler filter applies at once;
* Curve tools > Smooth (Gaussian)... (Alt+O in the curves, Blender's Smooth Keys), Smooth
  (Butterworth)..., Decimate..., Clean keys... open a dialog with the parameter: the curves
  preview every value typed or stepped (the selection planned once per dialog,
  :class:`engine.edits.filters.FilterPlan`; values that arrive faster than they are drawn, a
  held arrow key, are coalesced: the latest is shown), OK commits one undo step, Cancel
  (Escape) puts the keys back.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, Qt, QTimer
from PySide6.QtGui import QKeyEvent
from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QMenu,
    QSizePolicy,
    QVBoxLayout,
    QWidget,
)

from app.studio.curves.tween_bar import TOOL_KEYS, TweenBar
from engine.edits import filters
from engine.edits.keys import EditResult
from engine.edits.selection import Selection, valid
from engine.edits.tween import TOOLS
from engine.errors import EditError
from engine.model.motion import Motion

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor


@dataclass(frozen=True)
class FilterSpec:
    """A filter with one parameter: its menu label, the parameter's name, unit, range, default
    and step, and the engine rule."""

    label: str
    parameter: str
    unit: str
    low: float
    high: float
    default: float
    step: float
    rule: Callable[[Motion, Selection, float], EditResult]
    #: The same rule on a selection planned once (:class:`engine.edits.filters.FilterPlan`).
    planned: Callable[[filters.FilterPlan, float], EditResult]


FILTERS: dict[str, FilterSpec] = {
    "gaussian": FilterSpec("Smooth (Gaussian)", "sigma", "frames", 0.1, 100.0, 2.0, 0.5,
                           filters.smooth_gaussian, filters.FilterPlan.gaussian),
    "butterworth": FilterSpec("Smooth (Butterworth)", "cutoff", "Hz", 0.1, 1000.0, 6.0, 0.5,
                              filters.smooth_butterworth, filters.FilterPlan.butterworth),
    "decimate": FilterSpec("Decimate", "tolerance", "degrees", 0.0, 90.0, 0.5, 0.1, filters.decimate_keys,
                           filters.FilterPlan.decimate),
    "clean": FilterSpec("Clean keys", "tolerance", "degrees", 0.0, 90.0, 0.01, 0.01, filters.clean_keys,
                        filters.FilterPlan.clean),
}


class FilterDialog(QDialog):
    """One filter's parameter (``box``) with a live preview on the selected keys; OK commits one
    undo step, Cancel puts the keys back (the editor's :meth:`CurveTools.open_filter` opens it)."""

    def __init__(self, tools: CurveTools, kind: str, keys: Selection, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.tools, self.kind, self.keys = tools, kind, keys
        spec = FILTERS[kind]
        self.spec = spec
        self.setWindowTitle(spec.label)
        self.setObjectName(f"filter_dialog_{kind}")
        editor = tools.editor
        self.base = editor.document.motion
        layout = QVBoxLayout(self)
        form = QFormLayout()
        self.box = QDoubleSpinBox()
        self.box.setObjectName("filter_parameter")
        high = spec.high if kind != "butterworth" else min(spec.high, self.base.fps / 2.0 - 0.01)
        self.box.setRange(spec.low, high)
        self.box.setDecimals(2)
        self.box.setSingleStep(spec.step)
        self.box.setValue(min(spec.default, high))
        self.box.setKeyboardTracking(False)
        form.addRow(f"{spec.parameter} ({spec.unit})", self.box)
        layout.addLayout(form)
        count = len(keys)
        self.note = QLabel(f"{count} selected key{'s' * (count != 1)}")
        layout.addWidget(self.note)
        ok, cancel = QDialogButtonBox.StandardButton.Ok, QDialogButtonBox.StandardButton.Cancel
        self.buttons = QDialogButtonBox(ok | cancel)
        self.buttons.accepted.connect(self.accept)
        self.buttons.rejected.connect(self.reject)
        layout.addWidget(self.buttons)
        self.result_edit: EditResult | None = None
        # What every value's preview shares (the keys grouped, the curves sampled), planned once.
        self.plan = filters.FilterPlan(self.base, keys)
        self._previewed: float | None = None  # the value the curves show
        # Values arriving while one was just previewed (a held arrow key, the wheel) wait for the
        # event loop to drain: the latest is previewed once, the ones between are skipped.
        self._coalesce = QTimer(self)
        self._coalesce.setSingleShot(True)
        self._coalesce.setInterval(0)
        self._coalesce.timeout.connect(self._catch_up)
        editor.document.begin_gesture()
        editor.preview_live({key for key, _index in keys})  # drawn as dragged channels are
        self.box.valueChanged.connect(self._on_value)
        self.preview()

    def _on_value(self, _value: float) -> None:
        if self._coalesce.isActive():
            return  # previewed by _catch_up when the queued input is done
        self.preview()
        self._coalesce.start()

    def _catch_up(self) -> None:
        if self._previewed != float(self.box.value()):
            self.preview()

    def preview(self) -> None:
        """Show the filter at the box's value (no undo step)."""
        value = float(self.box.value())
        self._previewed = value
        try:
            self.result_edit = self.spec.planned(self.plan, value)
        except EditError as exc:
            self.note.setText(str(exc))
            return
        self.note.setText(self.result_edit.note)
        self.tools.editor.document.preview(self.result_edit.motion)

    def accept(self) -> None:
        self.box.interpretText()  # a value typed but not yet taken counts (OK clicked at once)
        self.box.valueChanged.disconnect()
        self._coalesce.stop()
        self._catch_up()  # the last value shown before it commits
        editor = self.tools.editor
        done = self.result_edit
        editor.document.end_gesture(f"{self.spec.label} ({self.box.value():g} {self.spec.unit})")
        if done is not None:
            editor.set_key_selection(done.selection)
            if done.note:
                editor.message.emit(done.note)
        super().accept()

    def reject(self) -> None:
        self.box.valueChanged.disconnect()
        self._coalesce.stop()
        self.tools.editor.document.cancel_gesture()
        self.tools.editor.set_key_selection(self.keys)
        super().reject()


class CurveTools(QObject):
    """The editor's tween bar (``tween_bar``, in the key inspector's row above the plot), the
    Curve tools menu and its keys."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.tween_bar = TweenBar(editor)
        # In the key inspector's row above the plot (a row of its own would take the plot's
        # height, which small windows cannot spare: app.studio.layout).
        row = editor.inspector.layout()
        assert isinstance(row, QHBoxLayout)
        # It takes the row's room left over (never widening the window's minimum: a squeezed window
        # still fits; the shortcuts and the menu reach the tools whatever its width).
        self.tween_bar.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        row.addWidget(self.tween_bar, 2)
        self.dialog: FilterDialog | None = None  # the filter dialog open now (tests read it)

    def selected(self) -> Selection:
        editor = self.editor
        return valid(editor.document.motion, editor.selected_keys, editor.editable_channels())

    def euler_filter(self) -> int:
        """The Euler filter on the objects of the selected keys (one undo step); how many keys changed."""
        keys = self.selected()
        if not keys:
            self.editor.message.emit("select keys of the objects to Euler-filter")
            return 0
        result = filters.euler_filter(self.editor.document.motion, keys)
        self.editor.apply_edit(result, "Euler filter")
        return result.count

    def open_filter(self, kind: str) -> FilterDialog | None:
        """Open ``kind``'s dialog (:data:`FILTERS`) over the selected keys (None, with a message,
        when no key is selected)."""
        keys = self.selected()
        if not keys:
            self.editor.message.emit(f"select keys to {FILTERS[kind].label.lower()}")
            return None
        self.dialog = FilterDialog(self, kind, keys, self.editor)
        self.dialog.open()
        return self.dialog

    @staticmethod
    def dialog_label(kind: str) -> str:
        """The menu text that opens ``kind``'s dialog starts with this."""
        return f"{FILTERS[kind].label}..."

    def menu(self, parent: QWidget) -> QMenu:
        """The window's Curve tools menu."""
        menu = QMenu("Curve &tools", parent)
        menu.setObjectName("curve_tools_menu")
        for number, (tool, label) in enumerate(TOOLS, start=1):
            menu.addAction(f"{label} (Alt+{number} in the curves: the tween slider)",
                           partial(self.tween_bar.focus_tool, tool))
        menu.addSeparator()
        menu.addAction("&Euler filter (objects of the selected keys)", self.euler_filter)
        for kind in FILTERS:
            shortcut = " (Alt+O in the curves)" if kind == "gaussian" else ""
            menu.addAction(f"{self.dialog_label(kind)}{shortcut}", partial(self.open_filter, kind))
        return menu

    def handle_key(self, ev: QKeyEvent) -> bool:
        """Alt+1..4 (a tween tool on the slider), Alt+O (Gaussian smooth); True when used."""
        mods = ev.modifiers() & ~Qt.KeyboardModifier.KeypadModifier
        if mods != Qt.KeyboardModifier.AltModifier:
            return False
        key = ev.key()
        if key in TOOL_KEYS:
            self.tween_bar.focus_tool(TOOLS[TOOL_KEYS.index(Qt.Key(key))][0])
            return True
        if key == Qt.Key.Key_O:
            self.open_filter("gaussian")
            return True
        return False


__all__ = ["FILTERS", "CurveTools", "FilterDialog", "FilterSpec"]
