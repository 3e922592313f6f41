"""Lesson mode (View > Lesson mode, F9): a presenter's layout for teaching the paper's method.

Switched on, the window's type grows (:data:`PRESENTER_SCALE`), a "Lesson" dock shows the
paper's Fig. 3 on the selected object's channel one step at a time
(:mod:`engine.method.lesson`, drawn by :mod:`app.render.lesson`): (a) the keys
classified and labelled, (b) the control points appearing with their equations and
numbers, (c) the interpolated curve; Back / Next step through it. A row of switches turns
each effect on or off for the whole figure (one undo step each), and the viewport names
the effects and their state after the frame number. Export lesson… writes the steps as a
GIF or MP4 (``emphasis lesson`` does the same headless).
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QAction, QFont, QImage, QKeySequence, QPixmap
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDockWidget,
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QMessageBox,
    QPushButton,
    QSizePolicy,
    QVBoxLayout,
    QWidget,
)

from app.render.export import ExportError
from app.render.lesson import lesson_image
from app.studio.document import Document
from engine.errors import EmphasisError
from engine.method.lesson import Lesson, build_lesson, effects_line
from engine.model.settings import EFFECTS


class EffectLabel(Protocol):
    """What the lesson needs of the viewport: the text after its frame label (the effects named)."""

    def set_label_suffix(self, suffix: str) -> None: ...


#: How much larger the presenter's type is than the window's usual type.
PRESENTER_SCALE = 1.6
#: How long after the last edit the lesson is redrawn, milliseconds.
REBUILD_DELAY_MS = 150
#: The lesson picture's size in the dock, pixels (16:9).
PICTURE_SIZE = (960, 540)


class LessonPanel(QWidget):
    """The lesson dock's contents: channel chooser, the step picture, Back / Next, effect switches."""

    def __init__(self, document: Document, viewport: EffectLabel, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("lesson_panel")
        self.document, self.viewport = document, viewport
        self.lesson: Lesson | None = None
        self.step = 0
        #: Only in lesson mode does the panel follow the document (drawing a step takes a while).
        self.active = False
        # Edits (a slider's every step) redraw the lesson once they pause, not per step.
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(REBUILD_DELAY_MS)
        self._timer.timeout.connect(self.rebuild)
        layout = QVBoxLayout(self)
        top = QHBoxLayout()
        self.object_box = QComboBox()
        self.object_box.setObjectName("lesson_object")
        self.axis_box = QComboBox()
        self.axis_box.setObjectName("lesson_axis")
        top.addWidget(QLabel("Channel:"))
        top.addWidget(self.object_box, 1)
        top.addWidget(self.axis_box)
        layout.addLayout(top)
        self.picture = QLabel()
        self.picture.setObjectName("lesson_picture")
        self.picture.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.picture.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Ignored)
        self.picture.setMinimumSize(320, 180)
        layout.addWidget(self.picture, 1)
        self.caption = QLabel()
        self.caption.setObjectName("lesson_caption")
        self.caption.setWordWrap(True)
        layout.addWidget(self.caption)
        steps = QHBoxLayout()
        self.back = QPushButton("◀ Back")
        self.next = QPushButton("Next ▶")
        self.export_button = QPushButton("Export lesson…")
        self.back.clicked.connect(lambda: self.go(self.step - 1))
        self.next.clicked.connect(lambda: self.go(self.step + 1))
        self.export_button.clicked.connect(self._export_dialog)
        for b in (self.back, self.next):
            steps.addWidget(b)
        steps.addStretch(1)
        steps.addWidget(self.export_button)
        layout.addLayout(steps)
        switches = QHBoxLayout()
        self.switches: dict[str, QCheckBox] = {}
        for name in EFFECTS:
            box = QCheckBox(name)
            box.setObjectName(f"lesson_{name}")
            box.toggled.connect(lambda on, n=name: self.set_effect(n, bool(on)))
            switches.addWidget(box)
            self.switches[name] = box
        layout.addLayout(switches)
        self.object_box.currentTextChanged.connect(self._object_chosen)
        self.axis_box.currentTextChanged.connect(lambda _t: self.rebuild())
        document.changed.connect(self._later)
        document.replaced.connect(self._fill_objects)
        document.selection_changed.connect(self._from_selection)
        self._fill_objects()

    # -- channel -------------------------------------------------------------------------

    def _keyed(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for obj, axis in self.document.result().keys:
            out.setdefault(obj, []).append(axis)
        return out

    def _fill_objects(self) -> None:
        keyed = self._keyed()
        self.object_box.blockSignals(True)
        self.object_box.clear()
        self.object_box.addItems(list(keyed))
        self.object_box.blockSignals(False)
        self._from_selection()

    def _from_selection(self) -> None:
        keyed = self._keyed()
        chosen = next((n for n in self.document.selected if n in keyed), None)
        if chosen is None and self.object_box.count():
            chosen = self.object_box.currentText() or self.object_box.itemText(0)
        if chosen is not None:
            self.object_box.setCurrentText(chosen)
            self._object_chosen(chosen)

    def _object_chosen(self, obj: str) -> None:
        axes = self._keyed().get(obj, [])
        current = self.axis_box.currentText()
        self.axis_box.blockSignals(True)
        self.axis_box.clear()
        self.axis_box.addItems(axes)
        if current in axes:
            self.axis_box.setCurrentText(current)
        self.axis_box.blockSignals(False)
        self.step = 0
        self.rebuild()

    def channel(self) -> tuple[str, str] | None:
        """The channel the lesson is on, or None."""
        obj, axis = self.object_box.currentText(), self.axis_box.currentText()
        return (obj, axis) if obj and axis else None

    # -- steps ---------------------------------------------------------------------------

    def _later(self) -> None:
        if self.active:
            self._timer.start()

    def rebuild(self) -> None:
        """Rebuild the lesson from the document (after an edit, a new channel); in lesson mode only."""
        self._timer.stop()
        if not self.active:
            return
        chosen = self.channel()
        result = self.document.result()
        try:
            self.lesson = build_lesson(result, *chosen) if chosen is not None else None
        except KeyError:
            self.lesson = None
        for name, box in self.switches.items():
            box.blockSignals(True)
            box.setChecked(bool(getattr(self.document.motion.settings, name)))
            box.blockSignals(False)
        if self.lesson is not None:
            self.viewport.set_label_suffix("   " + effects_line(self.lesson.effects))
        self.go(self.step)

    def go(self, step: int) -> None:
        """Show step ``step`` (clamped to the lesson's)."""
        if self.lesson is None:
            self.picture.clear()
            self.caption.setText("Select an object with keys.")
            return
        self.step = max(0, min(step, len(self.lesson.steps) - 1))
        s = self.lesson.steps[self.step]
        image = lesson_image(self.lesson, s, PICTURE_SIZE)
        h, w = image.shape[:2]
        qimage = QImage(image.data, w, h, 3 * w, QImage.Format.Format_RGB888).copy()
        pixmap = QPixmap.fromImage(qimage)
        size = self.picture.size()
        self.picture.setPixmap(pixmap.scaled(max(size.width(), 1), max(size.height(), 1),
                                             Qt.AspectRatioMode.KeepAspectRatio,
                                             Qt.TransformationMode.SmoothTransformation))
        self.caption.setText(f"Step {self.step + 1} of {len(self.lesson.steps)}: {s.title}")
        self.back.setEnabled(self.step > 0)
        self.next.setEnabled(self.step < len(self.lesson.steps) - 1)

    # -- effects -------------------------------------------------------------------------

    def set_effect(self, name: str, on: bool) -> None:
        """Switch effect ``name`` for the figure and every object's own settings (one undo step)."""
        motion = self.document.motion
        if bool(getattr(motion.settings, name)) == on and all(
                bool(getattr(s, name)) == on for s in motion.overrides.values()):
            return
        new = motion.with_settings(motion.settings.updated(**{name: on}))
        for obj, s in motion.overrides.items():
            new = new.with_override(obj, s.updated(**{name: on}))
        self.document.apply(new, f"{name} {'on' if on else 'off'}")
        self.rebuild()

    # -- export --------------------------------------------------------------------------

    def _export_dialog(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Export lesson", "lesson.gif", "GIF (*.gif);;MP4 (*.mp4)")
        if path:
            self.export(Path(path))

    def export(self, path: Path) -> Path | None:
        """Write the lesson to ``path`` (.gif or .mp4); a message box says what failed."""
        from app.render.lesson import export_lesson

        if self.lesson is None:
            return None
        try:
            return export_lesson(self.lesson, path)
        except (ExportError, EmphasisError, OSError) as exc:
            QMessageBox.warning(self, "Export lesson", str(exc))
            return None


class LessonMode:
    """The View menu's toggle: the presenter's type, the dock and the viewport's effect names."""

    def __init__(self, window: QMainWindow, document: Document, viewport: EffectLabel) -> None:
        self.window, self.viewport = window, viewport
        self.panel = LessonPanel(document, viewport)
        self.dock = QDockWidget("Lesson", window)
        self.dock.setObjectName("lesson_dock")
        self.dock.setWidget(self.panel)
        window.addDockWidget(Qt.DockWidgetArea.BottomDockWidgetArea, self.dock)
        self.dock.hide()
        self.action = QAction("&Lesson mode (presenter)", window)
        self.action.setObjectName("lesson_mode")
        self.action.setCheckable(True)
        self.action.setShortcut(QKeySequence("F9"))
        self.action.toggled.connect(self.set_on)
        self._font: QFont | None = None

    @property
    def on(self) -> bool:
        return self.action.isChecked()

    def set_on(self, on: bool) -> None:
        """Enter or leave lesson mode."""
        if on:
            self._font = QFont(self.window.font())
            big = QFont(self._font)
            big.setPointSizeF(max(big.pointSizeF(), 9.0) * PRESENTER_SCALE)
            self.window.setFont(big)
            self.dock.show()
            self.panel.active = True
            self.panel.rebuild()
        else:
            self.panel.active = False
            if self._font is not None:
                self.window.setFont(self._font)
            self.dock.hide()
            self.viewport.set_label_suffix("")
        if self.action.isChecked() != on:
            self.action.setChecked(on)

