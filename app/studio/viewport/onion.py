"""Onion skin in the viewport (issue 12): each panel's figure at N frames before and after
the current one, drawn faintly (warm before, cool after) by
:meth:`app.render.figure_renderer.FigureRenderer.set_onion`. Off by default; only when it
is on are the extra poses computed and drawn.

How many figures and how far apart are :class:`OnionSettings` (View > Onion skin settings),
kept in the studio's settings. The spacing is in seconds by default, so a 120 fps capture
shows its ghosts as far apart in time as a 24 fps demo does (1/12 s: 2 frames at 24 fps,
10 at 120) instead of piling them up two frames apart; in frames it is the same count of
frames at any rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, cast

import numpy as np
from PySide6.QtCore import QSettings
from PySide6.QtGui import QAction
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFormLayout,
    QSpinBox,
    QWidget,
)

from app.render.figure_renderer import FigureRenderer
from app.render.poses import poses_at
from engine.method.emphasis import EmphasisResult

#: Frames shown before and after the current one, by default.
ONION_FRAMES = 3
#: Frames between two onion-skin figures at 24 fps (the paper's demos), by default.
ONION_STEP = 2.0
#: The default spacing: ONION_STEP frames at 24 fps, in seconds (1/12 s).
ONION_SECONDS = ONION_STEP / 24.0
#: The most figures each side, and the widest spacing (frames, or seconds).
MAX_ONION_COUNT = 20
MAX_ONION_SPACING = 1000.0
SpacingUnit = Literal["frames", "seconds"]
UNITS: tuple[SpacingUnit, ...] = ("seconds", "frames")
#: The settings' keys.
COUNT_KEY, SPACING_KEY, UNIT_KEY = "onion/count", "onion/spacing", "onion/unit"


@dataclass(frozen=True)
class OnionSettings:
    """``count`` figures before and after the current frame, ``spacing`` apart in ``unit``."""

    count: int = ONION_FRAMES
    spacing: float = ONION_SECONDS
    unit: SpacingUnit = "seconds"

    def __post_init__(self) -> None:
        if not 1 <= self.count <= MAX_ONION_COUNT:
            raise ValueError(f"onion skin count must be 1 to {MAX_ONION_COUNT}, got {self.count!r}")
        if not (math.isfinite(self.spacing) and 0.0 < self.spacing <= MAX_ONION_SPACING):
            raise ValueError(f"onion skin spacing must be positive, got {self.spacing!r}")
        if self.unit not in UNITS:
            raise ValueError(f"onion skin spacing unit must be frames or seconds, got {self.unit!r}")

    def step(self, fps: float) -> float:
        """Frames between two figures for a motion at ``fps``."""
        return self.spacing * fps if self.unit == "seconds" else self.spacing

    def describe(self) -> str:
        """``"3 before and after, every 0.083 s"``: what the menu says."""
        spacing = f"{self.spacing:.3g} s" if self.unit == "seconds" else f"{self.spacing:g} frames"
        return f"{self.count} before and after, every {spacing}"


def load_onion_settings(settings: QSettings) -> OnionSettings:
    """The onion skin settings kept in ``settings`` (the defaults where missing or unreadable)."""
    try:
        return OnionSettings(int(str(settings.value(COUNT_KEY, ONION_FRAMES))),
                             float(str(settings.value(SPACING_KEY, ONION_SECONDS))),
                             cast(SpacingUnit, str(settings.value(UNIT_KEY, "seconds"))))
    except (TypeError, ValueError):
        return OnionSettings()


def save_onion_settings(settings: QSettings, onion: OnionSettings) -> None:
    """Keep ``onion`` in ``settings``."""
    settings.setValue(COUNT_KEY, onion.count)
    settings.setValue(SPACING_KEY, onion.spacing)
    settings.setValue(UNIT_KEY, onion.unit)


class OnionSettingsDialog(QDialog):
    """How many onion-skin figures, and how far apart (frames or seconds)."""

    def __init__(self, parent: QWidget | None, onion: OnionSettings, fps: float) -> None:
        super().__init__(parent)
        self.setObjectName("onion_settings")
        self.setWindowTitle("Onion skin")
        self.fps = fps
        form = QFormLayout(self)
        self.count_box = QSpinBox(self)
        self.count_box.setRange(1, MAX_ONION_COUNT)
        self.count_box.setValue(onion.count)
        form.addRow("Figures before and after:", self.count_box)
        self.spacing_box = QDoubleSpinBox(self)
        self.spacing_box.setDecimals(4)
        self.spacing_box.setRange(0.0001, MAX_ONION_SPACING)
        self.spacing_box.setValue(onion.spacing)
        self.unit_box = QComboBox(self)
        for unit in UNITS:
            self.unit_box.addItem(unit, unit)
        self.unit_box.setCurrentIndex(UNITS.index(onion.unit))
        self.unit_box.currentIndexChanged.connect(self._convert)
        form.addRow("Spacing:", self.spacing_box)
        form.addRow("in:", self.unit_box)
        ok_cancel = QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel
        buttons = QDialogButtonBox(ok_cancel, parent=self)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)
        self._unit: SpacingUnit = onion.unit
        self._exact = onion.spacing

    def _spacing(self) -> float:
        """The spacing shown, exactly as given or converted when the box shows it rounded."""
        shown = self.spacing_box.value()
        return self._exact if abs(self._exact - shown) <= 0.5 * 10 ** -self.spacing_box.decimals() else shown

    def _convert(self) -> None:
        """Keep the spacing the same length of time when the unit changes."""
        unit: SpacingUnit = self.unit_box.currentData()
        if unit != self._unit:
            value = self._spacing()
            self._exact = value * self.fps if unit == "frames" else value / self.fps
            self.spacing_box.setValue(self._exact)
            self._unit = unit

    def settings(self) -> OnionSettings:
        return OnionSettings(self.count_box.value(), self._spacing(), self.unit_box.currentData())


def ask_onion_settings(dialog: OnionSettingsDialog) -> bool:
    """Show ``dialog``; True when accepted (tests answer it instead)."""
    return dialog.exec() == QDialog.DialogCode.Accepted


class OnionMenu:
    """View > Onion skin (Shift+O) and View > Onion skin settings, kept in the window's settings."""

    def __init__(self, window: Any, view_menu: Any) -> None:
        self.window = window
        viewport = window.viewport
        viewport.set_onion_settings(load_onion_settings(window.settings))
        self.toggle = QAction(window)
        self.toggle.setObjectName("onion_skin")
        self.toggle.setCheckable(True)
        self.toggle.setShortcut("Shift+O")
        self.toggle.toggled.connect(viewport.set_onion)
        viewport.onion_changed.connect(self.toggle.setChecked)
        self.settings_action = QAction("Onion skin &settings\N{HORIZONTAL ELLIPSIS}", window)
        self.settings_action.setObjectName("onion_settings")
        self.settings_action.triggered.connect(lambda _checked=False: self.edit())
        view_menu.addAction(self.toggle)
        view_menu.addAction(self.settings_action)
        self._show()

    def _show(self) -> None:
        self.toggle.setText(f"O&nion skin ({self.window.viewport.onion_settings.describe()})")

    def edit(self) -> bool:
        """Ask for the settings; keep and use them when accepted."""
        viewport = self.window.viewport
        dialog = OnionSettingsDialog(self.window, viewport.onion_settings, self.window.document.motion.fps)
        try:
            if not ask_onion_settings(dialog):
                return False
            onion = dialog.settings()
        finally:
            dialog.deleteLater()
        save_onion_settings(self.window.settings, onion)
        viewport.set_onion_settings(onion)
        self._show()
        return True


def onion_frames(frame: float, count: int, first: float, last: float,
                 step: float = ONION_STEP) -> tuple[np.ndarray, int]:
    """The frames to show (before ones first, nearest last; then after ones, nearest first)
    within ``first..last``, and how many are before ``frame``."""
    offsets = step * np.arange(1, count + 1, dtype=np.float64)
    before = (frame - offsets[::-1])
    after = frame + offsets
    before = before[before >= first]
    after = after[after <= last]
    return np.concatenate([before, after]), int(before.size)


def update_onion(renderer: FigureRenderer, result: EmphasisResult | None, frame: float,
                 count: int, step: float = ONION_STEP) -> None:
    """Give ``renderer`` the onion-skin poses around ``frame``, ``step`` frames apart
    (``count`` 0 or no result: off)."""
    if count <= 0 or result is None:
        renderer.set_onion(None, None)
        return
    lo, hi = result.motion.frame_range()
    frames, before = onion_frames(frame, count, lo, hi, step)
    if frames.size == 0:
        renderer.set_onion(None, None)
        return
    left, right = poses_at(result, frames)
    renderer.set_onion(left, right, before)
