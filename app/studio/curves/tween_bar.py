"""The tween bar above the curves (in the key inspector's row): a tool picker and a live
slider on the selected keys (issue 26; AnimBot, AnimAide, tweenMachine).

The rules are :func:`engine.edits.tween.tween_keys`; this module maps input onto them. One
slider gesture is one undo step:

* mouse: pressing the slider opens a gesture on the selected keys (the motion and selection
  then are its base, planned once: :func:`engine.edits.tween.plan_tween`), every value while it
  moves previews ``plan.apply(tool, value / 100)`` (``tween_keys(base, keys, tool, value /
  100)``; the curves and viewport follow), the release commits; Escape while it is
  held cancels (the keys go back, the release then does nothing);
* keyboard (the slider focused: Alt+1..4 in the curves, or a click): the arrows (1 %), Page
  Up / Page Down (10 %), Home / End change the value and preview the same way; Return commits,
  Escape cancels; leaving the slider or a Ctrl shortcut (Ctrl+Z) commits first.

After each gesture the slider goes back to 0 (no change for blend, push and ease; the middle
for tween), without a preview.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QKeyEvent
from PySide6.QtWidgets import QComboBox, QHBoxLayout, QLabel, QSlider, QWidget

from engine.edits.selection import KeyRef, valid
from engine.edits.tween import TOOLS, TweenPlan, TweenTool, plan_tween
from engine.errors import EditError
from engine.model.motion import Motion

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: The slider's range (percent of the tool's amount).
PERCENT = 100
#: The keys that pick a tool in the curves (with Alt), in :data:`engine.edits.tween.TOOLS` order.
TOOL_KEYS = (Qt.Key.Key_1, Qt.Key.Key_2, Qt.Key.Key_3, Qt.Key.Key_4)
LABELS = dict(TOOLS)
#: The tools' names in the bar's picker (the full labels are its tooltips and the menu's).
SHORT = {"tween": "tween", "blend": "blend", "push": "push/pull", "ease": "ease"}


class TweenBar(QWidget):
    """Tool picker (``tool_box``) and slider (``slider``, -100..100 %) over the editor's
    selected keys; ``gesture_open()`` says whether a gesture is previewing."""

    def __init__(self, editor: CurveEditor, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("tween_bar")
        # Opaque (its own background): a slider step repaints the slider and the amount alone,
        # not every widget behind them up to the window.
        self.setAutoFillBackground(True)
        self.editor = editor
        layout = QHBoxLayout(self)
        layout.setContentsMargins(4, 0, 4, 0)
        self.tool_box = QComboBox()
        self.tool_box.setObjectName("tween_tool")
        for number, (tool, label) in enumerate(TOOLS, start=1):
            self.tool_box.addItem(SHORT[tool], tool)
            self.tool_box.setItemData(number - 1, f"{label} (Alt+{number} in the curves)",
                                      Qt.ItemDataRole.ToolTipRole)
        # Narrow: the bar shares the key inspector's row, and a small window must still fit it.
        self.tool_box.setSizeAdjustPolicy(QComboBox.SizeAdjustPolicy.AdjustToContents)
        self.tool_box.setToolTip("The tween tool the slider drives on the selected keys: "
                                 + "; ".join(f"{label} (Alt+{n})" for n, (_t, label) in enumerate(TOOLS, 1)))
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setObjectName("tween_slider")
        self.slider.setRange(-PERCENT, PERCENT)
        self.slider.setSingleStep(1)
        self.slider.setPageStep(10)
        self.slider.setMinimumWidth(40)
        self.slider.setToolTip("Drag (or arrows, Page Up / Down) to preview on the selected keys; release "
                               "(or Return) commits one undo step, Escape cancels")
        self.amount_label = QLabel()
        # A fixed size, as wide as its widest text: a new amount never asks for a new layout
        # (a label that may resize lays the window out again and repaints its docks behind it
        # on every slider step).
        widest = self.amount_label.fontMetrics().horizontalAdvance(f"{-PERCENT:+d} %")
        self.amount_label.setFixedSize(max(48, widest + 2 * self.amount_label.margin() + 4),
                                       self.amount_label.sizeHint().height())
        layout.addWidget(QLabel("Tween"))
        layout.addWidget(self.tool_box)
        layout.addWidget(self.slider, 1)
        layout.addWidget(self.amount_label)
        self._base: Motion | None = None
        self._keys: frozenset[KeyRef] = frozenset()
        self._plan: TweenPlan | None = None  # the gesture's keys and neighbours, planned once at its start
        self.slider.sliderPressed.connect(self.begin)
        self.slider.valueChanged.connect(self._on_value)
        self.slider.sliderReleased.connect(self.commit)
        self.slider.installEventFilter(self)
        self.tool_box.currentIndexChanged.connect(lambda _i: self._show_amount())
        self._show_amount()

    # -- the gesture -----------------------------------------------------------------------
    def tool(self) -> TweenTool:
        tool: TweenTool = self.tool_box.currentData()
        return tool

    def set_tool(self, tool: TweenTool) -> None:
        self.tool_box.setCurrentIndex(self.tool_box.findData(tool))

    def gesture_open(self) -> bool:
        return self._base is not None

    def begin(self) -> bool:
        """Open a gesture on the selected (editable) keys; False (with a message) when none."""
        if self._base is not None:
            return True
        editor = self.editor
        motion = editor.document.motion
        keys = valid(motion, editor.selected_keys, editor.editable_channels())
        if not keys:
            editor.message.emit("select keys to tween")
            return False
        self._base, self._keys = motion, keys
        self._plan = plan_tween(motion, keys)
        editor.document.begin_gesture()
        editor.preview_live({key for key, _index in keys})  # drawn as dragged channels are
        return True

    def _on_value(self, value: int) -> None:
        self._show_amount()
        if self._base is None and not self.slider.isSliderDown() and not self.begin():
            self._reset()
            return
        if self._base is None or self._plan is None:
            return  # a press without keys: nothing to preview
        try:
            result = self._plan.apply(self.tool(), value / PERCENT)
        except EditError as exc:
            self.editor.message.emit(str(exc))
            return
        self.editor.document.preview(result.motion)

    def commit(self) -> None:
        """Close the gesture as one undo step (nothing when no gesture is open)."""
        base, self._base, self._plan = self._base, None, None
        if base is None:
            self._reset()
            return
        amount = self.slider.value()
        count = len(self._keys)
        keys = f"{count} key{'s' * (count != 1)}"
        self.editor.document.end_gesture(f"{LABELS[self.tool()]} {amount:+d} % ({keys})")
        self.editor.set_key_selection(self._keys)
        self._reset()

    def cancel(self) -> bool:
        """Abandon the gesture (Escape): the keys go back. Returns whether one was open."""
        base, self._base, self._plan = self._base, None, None
        self._reset()
        if base is None:
            return False
        self.editor.document.cancel_gesture()
        self.editor.set_key_selection(self._keys)
        return True

    def _reset(self) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(0)
        self.slider.blockSignals(False)
        self._show_amount()

    def _show_amount(self) -> None:
        self.amount_label.setText(f"{self.slider.value():+d} %")

    def focus_tool(self, tool: TweenTool) -> None:
        """Alt+1..4 in the curves: pick ``tool`` and give the slider the keyboard."""
        self.set_tool(tool)
        self.slider.setFocus(Qt.FocusReason.ShortcutFocusReason)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        if watched is self.slider:
            kind = event.type()
            if kind == QEvent.Type.KeyPress and isinstance(event, QKeyEvent):
                if event.key() == Qt.Key.Key_Escape:
                    self.cancel()
                    return True
                if event.key() in (Qt.Key.Key_Return, Qt.Key.Key_Enter):
                    self.commit()
                    return True
            elif (kind == QEvent.Type.ShortcutOverride and isinstance(event, QKeyEvent)
                  and event.modifiers() & Qt.KeyboardModifier.ControlModifier):
                self.commit()  # a window shortcut (Ctrl+Z) acts on the committed step, not mid-gesture
            elif kind == QEvent.Type.FocusOut and not self.slider.isSliderDown():
                self.commit()
        return False


__all__ = ["PERCENT", "TOOL_KEYS", "TweenBar"]
