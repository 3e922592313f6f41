"""The curve editor's key inspector (typed frame and value of the active key) and the
scale dialog. Both emit or return numbers; the editor applies them through
:mod:`engine.edits.keys`."""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QSizePolicy,
    QToolButton,
    QWidget,
)

#: Largest frame or value the boxes take (the motion file's limit for any number).
LIMIT = 1e9


def _box(decimals: int, tip: str) -> QDoubleSpinBox:
    box = QDoubleSpinBox()
    box.setRange(-LIMIT, LIMIT)
    box.setDecimals(decimals)
    box.setKeyboardTracking(False)
    box.setToolTip(tip)
    box.setFixedWidth(110)
    return box


class KeyInspector(QWidget):
    """One row: the Channels button (``channels_button``, shows the channel list), the
    active key's name, its frame and its value.

    Signals
    -------
    typed(frame, value)
        A number was typed: the new frame (or None when the value was typed) and the
        new value (or None when the frame was typed).
    """

    typed = Signal(object, object)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(4, 2, 4, 2)
        self.name = QLabel("no active key")
        self.name.setStyleSheet("color: gray")
        self.frame_box = _box(3, "The active key's frame (between its neighbours)")
        self.frame_box.setObjectName("key_frame_box")
        self.value_box = _box(3, "The active key's angle (degrees)")
        self.value_box.setObjectName("key_value_box")
        self.channels_button = QToolButton()
        self.channels_button.setText("Channels")
        self.channels_button.setCheckable(True)
        self.channels_button.setObjectName("channels_button")
        self.channels_button.setToolTip("Show the channel list: show, solo and lock per channel")
        # Narrow minimums: the row also holds the channel filter, the transform's snap and pivot
        # and the tween bar, and must never keep the window from being made narrow.
        self.name.setMinimumWidth(60)
        self.name.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        self.name.setToolTip("The active key (click a key)")
        for box in (self.frame_box, self.value_box):
            box.setMinimumWidth(80)
        layout.addWidget(self.channels_button)
        layout.addWidget(self.name, 1)
        layout.addWidget(QLabel("frame"))
        layout.addWidget(self.frame_box)
        layout.addWidget(QLabel("value"))
        layout.addWidget(self.value_box)
        self.frame_box.valueChanged.connect(lambda v: self.typed.emit(float(v), None))
        self.value_box.valueChanged.connect(lambda v: self.typed.emit(None, float(v)))
        self.show_key(None, 0.0, 0.0)

    def show_key(self, name: str | None, frame: float, value: float) -> None:
        """Show a key (``name`` None: no active key; the boxes are off)."""
        text = name or "no active key (click a key)"
        if self.name.text() != text:
            self.name.setText(text)
        for box, number in ((self.frame_box, frame), (self.value_box, value)):
            box.blockSignals(True)
            if box.value() != number:
                box.setValue(number)
            box.setEnabled(name is not None)
            box.blockSignals(False)


class ScaleDialog(QDialog):
    """Time and value factors for scaling the selected keys (time about the playhead,
    value about the keys' centre)."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setWindowTitle("Scale keys")
        form = QFormLayout(self)
        self.time_box = QDoubleSpinBox()
        self.time_box.setRange(0.01, 100.0)
        self.time_box.setValue(1.0)
        self.time_box.setToolTip("Time factor, about the playhead")
        self.value_box = QDoubleSpinBox()
        self.value_box.setRange(-100.0, 100.0)
        self.value_box.setValue(1.0)
        self.value_box.setToolTip("Value factor, about the middle of the selected keys' values")
        form.addRow("time x", self.time_box)
        form.addRow("value x", self.value_box)
        ok, cancel = QDialogButtonBox.StandardButton.Ok, QDialogButtonBox.StandardButton.Cancel
        buttons = QDialogButtonBox(ok | cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)

    def factors(self) -> tuple[float, float]:
        """(time factor, value factor)."""
        return float(self.time_box.value()), float(self.value_box.value())
