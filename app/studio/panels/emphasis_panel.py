"""The emphasis panel: rate sliders with numeric boxes, effect switches, and their scope.

The values apply to the whole figure (the motion's settings) or, when the user
chooses "selected objects", as per-object overrides (``Motion.with_override``),
which the skeleton tree marks. Moving a slider previews live; releasing it makes
one undo step. A typed value or a switch is one undo step at once.
"""

from __future__ import annotations

import re

from PySide6.QtCore import QEvent, QObject, Qt, QTimer, Signal
from PySide6.QtGui import QFocusEvent, QKeyEvent, QKeySequence, QValidator
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QMenu,
    QPushButton,
    QSlider,
    QVBoxLayout,
    QWidget,
)

from app.studio.document import Document
from engine.edits.scopes import clear_overrides, set_setting
from engine.errors import EmphasisError
from engine.model.motion import Motion
from engine.model.presets import PRESET_NAMES, PRESETS, matching_preset, with_preset
from engine.model.settings import EFFECTS, EmphasisSettings

SLIDER_STEPS = 1000
#: (field, label, slider range, box maximum, decimals, tooltip)
RATE_ROWS = (
    ("t_rate", "t_rate", (0.0, 1.0), 1.0, 3,
     "time rate: how far into the neighbouring interval anticipation and reaction act (eqs. 1, 3)"),
    ("a_rate", "a_rate", (0.0, 1.0), 1.0, 3,
     "angle rate: how far anticipation, turn and reaction swing past the keys (eqs. 2, 4, 6)"),
    ("shape_rate", "shape rate", (0.0, 0.05), 1.0, 4,
     "shape rate: size change per degree-per-frame of the joint (eq. 7; the paper's Fig. 8 uses 0.02)"),
)
SCOPE_FIGURE, SCOPE_SELECTED = 0, 1
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)")
_PARTIAL = {"", "+", "-", ".", "+.", "-."}


def _undo_or_redo(event: QKeyEvent) -> bool:
    """Whether the key is one of the window's Undo / Redo shortcuts."""
    combo = event.keyCombination()
    ctrl = Qt.KeyboardModifier.ControlModifier
    return (event.matches(QKeySequence.StandardKey.Undo) or event.matches(QKeySequence.StandardKey.Redo)
            or (combo.keyboardModifiers() == ctrl and combo.key() == Qt.Key.Key_Y))


class RateBox(QDoubleSpinBox):
    """A rate's number box: a comma is read as a decimal point (``0,3`` is 0.3), a typed
    value out of range is refused with a message (``refused``) instead of silently,
    and Ctrl+Z / Ctrl+Shift+Z reach the document's undo unless a typed value is pending
    (then they undo the typing)."""

    refused = Signal(str)

    def __init__(self, label: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.label = label
        self.installEventFilter(self)

    @staticmethod
    def _normal(text: str) -> str:
        return text.strip().replace(",", ".")

    def validate(self, text: str, pos: int) -> tuple[QValidator.State, str, int]:  # noqa: D102 (Qt override)
        t = self._normal(text)
        if t in _PARTIAL:
            return (QValidator.State.Intermediate, text, pos)
        if not _NUMBER.fullmatch(t) or len(t.partition(".")[2]) > self.decimals():
            return (QValidator.State.Invalid, text, pos)
        inside = self.minimum() <= float(t) <= self.maximum()
        return (QValidator.State.Acceptable if inside else QValidator.State.Intermediate, text, pos)

    def valueFromText(self, text: str) -> float:  # noqa: N802 (Qt override)
        try:
            return float(self._normal(text))
        except ValueError:
            return self.value()

    def pending(self) -> bool:
        """Whether the box shows typing not yet made a value."""
        return self._normal(self.cleanText()) != self._normal(self.textFromValue(self.value()))

    def check_typed(self) -> None:
        """Say why a typed number out of range is not taken (the box then shows the value in force)."""
        t = self._normal(self.cleanText())
        if _NUMBER.fullmatch(t) and not self.minimum() <= float(t) <= self.maximum():
            self.refused.emit(f"{self.label} must be from {self.minimum():g} to {self.maximum():g}; "
                              f"{t} is not taken")

    def keyPressEvent(self, event: QKeyEvent) -> None:  # noqa: N802 (Qt override)
        if event.key() in (Qt.Key.Key_Return, Qt.Key.Key_Enter):
            self.check_typed()
        super().keyPressEvent(event)

    def focusOutEvent(self, event: QFocusEvent) -> None:  # noqa: N802 (Qt override)
        self.check_typed()
        super().focusOutEvent(event)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        if (watched is self and event.type() == QEvent.Type.ShortcutOverride and isinstance(event, QKeyEvent)
                and _undo_or_redo(event) and not self.pending()):
            # Not accepted: the window's Undo/Redo shortcut acts (the line edit would take it).
            event.ignore()
            return True
        return super().eventFilter(watched, event)


class RateRow(QWidget):
    """A slider and a numeric box bound to one rate."""

    def __init__(self, field: str, label: str, slider_range: tuple[float, float], box_max: float,
                 decimals: int, tooltip: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.field = field
        self.label = label
        self.low, self.high = slider_range
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setRange(0, SLIDER_STEPS)
        self.slider.setToolTip(tooltip)
        self.slider.setObjectName(f"{field}_slider")
        self.box = RateBox(label)
        self.box.setRange(0.0, box_max)
        self.box.setDecimals(decimals)
        self.box.setSingleStep((self.high - self.low) / 100.0)
        self.box.setKeyboardTracking(False)
        self.box.setToolTip(tooltip)
        self.box.setObjectName(f"{field}_box")
        # A fixed size keeps a changing number from re-laying out the whole window
        # (with it, every live slider step repainted every dock).
        self.box.setFixedSize(self.box.sizeHint())
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.slider, 1)
        layout.addWidget(self.box)

    def slider_value(self) -> float:
        return self.low + (self.high - self.low) * self.slider.value() / SLIDER_STEPS

    def show_value(self, value: float) -> None:
        """Show ``value`` without emitting edits."""
        for widget in (self.slider, self.box):
            widget.blockSignals(True)
        position = round((value - self.low) / (self.high - self.low) * SLIDER_STEPS)
        if not self.slider.isSliderDown() and position != self.slider.value():
            self.slider.setValue(position)
        if value != self.box.value():
            self.box.setValue(value)
        for widget in (self.slider, self.box):
            widget.blockSignals(False)


class EmphasisPanel(QWidget):
    """Rates, effect switches and the scope they apply to."""

    message = Signal(str)

    def __init__(self, document: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.document = document
        # Opaque: a slider step repaints the slider and its number without repainting the
        # dock and the window underneath first.
        self.setAutoFillBackground(True)
        outer = QVBoxLayout(self)
        scope_row = QFormLayout()
        self.scope = QComboBox()
        self.scope.addItems(["whole figure", "selected objects (own rates)"])
        self.scope.setToolTip("Apply the rates to the whole figure, or only to the objects selected in the "
                              "skeleton tree as their own rates")
        self.scope.currentIndexChanged.connect(lambda _i: self.show_settings())
        scope_row.addRow("apply to", self.scope)
        # Strength presets (engine.model.presets): rates only, in the current scope, one undo step.
        self.preset_button = QPushButton("preset")
        self.preset_button.setObjectName("preset_button")
        self.preset_button.setToolTip("Set the rates to a strength preset (subtle: 10% exaggeration, "
                                      "below the ~20% where viewers' judgements change; cartoony 30%; "
                                      "extreme 50%)")
        self.preset_menu = QMenu(self.preset_button)
        for name in PRESET_NAMES:
            t_rate, a_rate, shape_rate = PRESETS[name]
            action = self.preset_menu.addAction(f"{name} (t {t_rate:g}, a {a_rate:g}, shape {shape_rate:g})")
            action.setObjectName(f"preset_{name}")
            action.triggered.connect(lambda _checked=False, name=name: self.apply_preset(name))
        self.preset_button.setMenu(self.preset_menu)
        scope_row.addRow("strength", self.preset_button)
        from app.studio.panels.user_presets import UserPresets

        self.user_presets = UserPresets(self)  # the user's preset files and body-part presets
        scope_row.addRow("presets", self.user_presets.button)
        outer.addLayout(scope_row)
        # The note on what the scope edits goes under the effects: its length changes with
        # the scope, and above the rates it moved their rows under the pointer.
        self.scope_note = QLabel()
        self.scope_note.setWordWrap(True)
        self.scope_note.setStyleSheet("color: gray")

        rates = QGroupBox("rates")
        grid = QGridLayout(rates)
        self.rows: dict[str, RateRow] = {}
        for r, (field, label, slider_range, box_max, decimals, tip) in enumerate(RATE_ROWS):
            row = RateRow(field, label, slider_range, box_max, decimals, tip)
            self.rows[field] = row
            grid.addWidget(QLabel(label), r, 0)
            grid.addWidget(row, r, 1)
            row.slider.sliderPressed.connect(self.document.begin_gesture)
            row.slider.valueChanged.connect(lambda _v, row=row: self._slider_moved(row))
            row.slider.sliderReleased.connect(lambda row=row: self._slider_released(row))
            row.box.valueChanged.connect(lambda value, row=row: self._set(row.field, float(value)))
            row.box.refused.connect(self.message.emit)
        outer.addWidget(rates)

        effects = QGroupBox("effects")
        effect_layout = QGridLayout(effects)
        self.switches: dict[str, QCheckBox] = {}
        for i, name in enumerate(EFFECTS):
            box = QCheckBox(name)
            box.setObjectName(f"{name}_switch")
            box.toggled.connect(lambda on, name=name: self._set(name, bool(on)))
            self.switches[name] = box
            effect_layout.addWidget(box, i // 2, i % 2)
        # Beyond the paper: volume-preserving squash and stretch (engine.method.volume) and
        # spacing-independent emphasis (engine.method.beat); same scope and undo as the switches.
        volume = QCheckBox("preserve volume")
        volume.setObjectName("preserve_volume_switch")
        volume.setToolTip("Squash and stretch keep the volume: the cross-section scales by 1/sqrt(s)")
        volume.toggled.connect(lambda on: self._set("preserve_volume", bool(on)))
        self.switches["preserve_volume"] = volume
        effect_layout.addWidget(volume, (len(EFFECTS) + 1) // 2, 0)
        beat = QCheckBox("beat spacing")
        beat.setObjectName("beat_spacing_switch")
        beat.setToolTip("Control points from the local beat (starts, stops, reversals), not the "
                        "neighbouring key interval: an added in-between key changes little")
        beat.toggled.connect(lambda on: self._set("spacing", "beat" if on else "keys"))
        self.beat_switch = beat
        effect_layout.addWidget(beat, (len(EFFECTS) + 1) // 2, 1)
        # On a capture, the root's heading stays within 30 degrees of the capture's
        # (engine.method.heading); off: the paper's emphasis on the root's heading.
        heading = QCheckBox("heading follows the path")
        heading.setObjectName("bound_heading_switch")
        heading.setToolTip("On a capture, the figure never faces more than 30 degrees away from the "
                           "capture's heading; off: the root's heading is emphasised like any joint")
        heading.toggled.connect(lambda on: self._set("bound_heading", bool(on)))
        self.switches["bound_heading"] = heading
        effect_layout.addWidget(heading, (len(EFFECTS) + 1) // 2 + 1, 0, 1, 2)
        outer.addWidget(effects)
        outer.addWidget(self.scope_note)

        self.clear_button = QPushButton("use the figure's rates for the selected objects")
        self.clear_button.setToolTip("Remove the selected objects' own rates")
        self.clear_button.clicked.connect(self.clear_overrides)
        outer.addWidget(self.clear_button)
        outer.addStretch(1)
        document.changed.connect(self.show_settings)
        document.selection_changed.connect(self.show_settings)
        document.replaced.connect(self._on_replaced)
        self.show_settings()

    def _on_replaced(self) -> None:
        """A new document: the rates apply to the whole figure again (the objects differ)."""
        if self.scope.currentIndex() != SCOPE_FIGURE:
            self.scope.setCurrentIndex(SCOPE_FIGURE)  # shows the settings
        else:
            self.show_settings()

    # -- what the controls show ---------------------------------------------------------
    def targets(self) -> list[str] | None:
        """The objects the controls edit: None for the whole figure, else the selected names."""
        if self.scope.currentIndex() == SCOPE_SELECTED:
            return list(self.document.selected)
        return None

    def shown_settings(self) -> EmphasisSettings:
        motion = self.document.motion
        targets = self.targets()
        return motion.settings_for(targets[0]) if targets else motion.settings

    def show_settings(self) -> None:
        """Make the controls show the settings of the current scope."""
        settings = self.shown_settings()
        for field, row in self.rows.items():
            row.show_value(float(getattr(settings, field)))
        for name, box in self.switches.items():
            box.blockSignals(True)
            box.setChecked(bool(getattr(settings, name)))
            box.blockSignals(False)
        self.beat_switch.blockSignals(True)
        self.beat_switch.setChecked(settings.spacing == "beat")
        self.beat_switch.blockSignals(False)
        targets = self.targets()
        # Nothing to edit with "selected objects" and no selection: the controls are off
        # rather than showing values that would not be applied.
        editable = targets is None or bool(targets)
        preset = matching_preset(settings)
        preset_text = f"preset: {preset}" if preset is not None else "preset"
        if self.preset_button.text() != preset_text:
            self.preset_button.setText(preset_text)
        for widget in [*self.rows.values(), *self.switches.values(), self.preset_button, self.beat_switch]:
            if widget.isEnabled() != editable:
                widget.setEnabled(editable)
        if targets is None:
            note = "editing the figure's rates (objects with own rates keep theirs)"
        elif not targets:
            note = "select objects in the skeleton tree to give them their own rates"
        else:
            shown = ", ".join(targets[:4]) + (f" and {len(targets) - 4} more" if len(targets) > 4 else "")
            note = f"editing the own rates of {shown}"
        if note != self.scope_note.text():
            self.scope_note.setText(note)
        can_clear = any(n in self.document.motion.overrides for n in self.document.selected)
        if can_clear != self.clear_button.isEnabled():
            self.clear_button.setEnabled(can_clear)

    # -- edits ---------------------------------------------------------------------------
    def motion_with(self, field: str, value: float | bool | str) -> Motion | None:
        """The document's motion with ``field`` set in the current scope (None: nothing to edit)."""
        motion = self.document.motion
        targets = self.targets()
        if targets is not None and not targets:
            self.message.emit("select objects in the skeleton tree first")
            QTimer.singleShot(0, self.show_settings)
            return None
        try:
            return set_setting(motion, field, value, targets)  # the rule: engine.edits.scopes
        except EmphasisError as exc:
            self.message.emit(str(exc))
            # Show the values in force again once this change's signals are done.
            QTimer.singleShot(0, self.show_settings)
            return None

    def _label(self, field: str) -> str:
        where = "figure" if self.targets() is None else ", ".join(self.targets() or [])
        return f"Set {field} ({where})"

    def _slider_moved(self, row: RateRow) -> None:
        value = round(row.slider_value(), 6)
        row.box.blockSignals(True)
        row.box.setValue(value)
        row.box.blockSignals(False)
        motion = self.motion_with(row.field, value)
        if motion is None:
            return
        if row.slider.isSliderDown():
            self.document.preview(motion)  # live while dragging; one undo step on release
        else:
            self.document.apply(motion, self._label(row.field))

    def _slider_released(self, row: RateRow) -> None:
        self.document.end_gesture(self._label(row.field))

    def _set(self, field: str, value: float | bool | str) -> None:
        motion = self.motion_with(field, value)
        if motion is None:
            return
        targets = self.targets()
        before = self.document.motion.overrides
        created = [n for n in targets or [] if n in motion.overrides and n not in before]
        self.document.apply(motion, self._label(field))
        if targets and isinstance(value, bool):
            # Said, not silent: a switch in "selected objects" gives those objects their own settings.
            shown = ", ".join(targets[:4]) + (f" and {len(targets) - 4} more" if len(targets) > 4 else "")
            news = f" ({', '.join(created)} now have their own rates, marked in the tree)" if created else ""
            self.message.emit(f"{field} {'on' if value else 'off'} for {shown} only{news}; "
                              "'use the figure's rates' undoes it")

    def apply_preset(self, name: str) -> None:
        """Set the rates of the current scope to preset ``name`` (one undo step)."""
        targets = self.targets()
        if targets is not None and not targets:
            self.message.emit("select objects in the skeleton tree first")
            return
        motion = with_preset(self.document.motion, name, targets)
        if motion is not self.document.motion:
            where = "figure" if targets is None else ", ".join(targets)
            self.document.apply(motion, f"Preset {name} ({where})")

    def clear_overrides(self) -> None:
        """Let the selected objects follow the figure's rates again (one undo step)."""
        motion = self.document.motion
        names = [n for n in self.document.selected if n in motion.overrides]
        motion = clear_overrides(motion, names)
        if names:
            self.document.apply(motion, "Use the figure's rates for " + ", ".join(names))
