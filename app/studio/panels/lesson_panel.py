"""Lesson mode (View > Lesson mode, F9): a presenter's layout for teaching the paper's method.

Switched on, the window is rearranged for a projector: the skeleton, emphasis and curves
docks, the transport bar and the status bar are hidden; the viewport and a "Lesson" dock
beside it (:data:`LESSON_SHARE` of the width) share the window; the type grows
(:data:`PRESENTER_SCALE`, at least :data:`PRESENTER_PX` pixels). The dock shows the
paper's Fig. 3 on the selected object's channel one step at a time
(:mod:`engine.method.lesson`, the plot drawn by :mod:`app.render.lesson` at the dock's
size, the title and equations written as text in the presenter's type): (a) the keys
classified and labelled, (b) the control points appearing (▲ anticipation, ◆ turn,
■ reaction, as in the curve editor) with their equations and numbers, (c) the
interpolated curve; Back / Next step through it and move the playhead to the step's
frame, so the figure shows the pose explained. A row of switches turns each effect on or
off for the whole figure (one undo step each), and the dock names every effect's state
(the viewport's caption is the frame number alone, large enough for a projector).
Switched off, the window's layout is as before.
Export lesson… writes the steps as a GIF or MP4 (``emphasis lesson`` does the same headless).
"""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QByteArray, QSize, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QFont, QImage, QKeySequence, QPixmap, QResizeEvent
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
from app.render.lesson import DPI, LABEL_PT, lesson_image
from app.studio.document import Document
from engine.errors import EmphasisError
from engine.method.lesson import Lesson, build_lesson, effects_line
from engine.model.settings import EFFECTS

#: How much larger the presenter's type is than the window's usual type.
PRESENTER_SCALE = 1.6
#: ... and the least pixel size of the presenter's type (and of the lesson plot's labels).
PRESENTER_PX = 18
#: The lesson dock's share of the window's width in lesson mode.
LESSON_SHARE = 0.6
#: How long after the last edit the lesson is redrawn, milliseconds.
REBUILD_DELAY_MS = 150
#: The lesson plot's type size scale in the dock: its smallest labels are PRESENTER_PX pixels.
PLOT_TYPE_SCALE = PRESENTER_PX / (LABEL_PT * DPI / 72)


class LessonPanel(QWidget):
    """The lesson dock's contents: channel chooser, the step's title, plot and equations,
    Back / Next, effect switches.

    Signals
    -------
    frame_chosen(frame)
        A step was shown: the frame whose pose it explains.
    """

    frame_chosen = Signal(float)

    def __init__(self, document: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("lesson_panel")
        self.document = document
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
        self.caption = QLabel()
        self.caption.setObjectName("lesson_caption")
        self.caption.setWordWrap(True)
        bold = QFont(self.caption.font())
        bold.setBold(True)
        self.caption.setFont(bold)
        layout.addWidget(self.caption)
        self.picture = QLabel()
        self.picture.setObjectName("lesson_picture")
        self.picture.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.picture.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Ignored)
        self.picture.setMinimumSize(240, 120)
        layout.addWidget(self.picture, 1)
        # The step's equations and the effects in force, as text: in the presenter's type
        # at any dock width (wrapped), not shrunk with a picture.
        self.equations = QLabel()
        self.equations.setObjectName("lesson_equations")
        self.equations.setWordWrap(True)
        self.equations.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        layout.addWidget(self.equations)
        self.effects = QLabel()
        self.effects.setObjectName("lesson_effects")
        self.effects.setWordWrap(True)
        layout.addWidget(self.effects)
        self._shown_size = QSize()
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
        self.go(self.step)

    def go(self, step: int) -> None:
        """Show step ``step`` (clamped to the lesson's)."""
        if self.lesson is None:
            self.picture.clear()
            self.equations.clear()
            self.effects.clear()
            self.caption.setText("Select an object with keys.")
            return
        moved = step != self.step
        self.step = max(0, min(step, len(self.lesson.steps) - 1))
        s = self.lesson.steps[self.step]
        self._draw_picture()
        self.caption.setText(f"Step {self.step + 1} of {len(self.lesson.steps)}: {s.title}")
        self.equations.setText("\n".join(split_equation(line) for line in s.equations))
        self.effects.setText("effects: " + effects_line(self.lesson.effects))
        self.back.setEnabled(self.step > 0)
        self.next.setEnabled(self.step < len(self.lesson.steps) - 1)
        if moved or self.step == 0:
            self.frame_chosen.emit(float(s.frame))

    def _draw_picture(self) -> None:
        """Draw the step's plot at the picture's own size (its type stays PRESENTER_PX pixels)."""
        if self.lesson is None:
            return
        size = self.picture.size()
        w, h = max(size.width(), 160), max(size.height(), 90)
        image = lesson_image(self.lesson, self.lesson.steps[self.step], (w, h), plot_only=True,
                             type_scale=PLOT_TYPE_SCALE)
        qimage = QImage(image.data, w, h, 3 * w, QImage.Format.Format_RGB888).copy()
        self.picture.setPixmap(QPixmap.fromImage(qimage))
        self._shown_size = QSize(w, h)

    def resizeEvent(self, event: QResizeEvent) -> None:  # noqa: N802 (Qt override)
        super().resizeEvent(event)
        if self.active and self.lesson is not None and self.picture.size() != self._shown_size:
            self._timer.start()  # redrawn at the new size once the resizing pauses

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


def split_equation(line: str) -> str:
    """An equation ``symbols = numbers = result`` on two lines (the numbers under the symbols),
    so a long one wraps where it reads best."""
    parts = line.split(" = ")
    if len(parts) < 3:
        return line
    return f"{parts[0]} = {parts[1]}\n    = {' = '.join(parts[2:])}"


class LessonMode:
    """The View menu's toggle: the presenter's layout and type and the dock (which names the
    effects; the viewport's caption stays the frame number alone, large enough to read).

    ``playhead`` (``set_frame``, ``pause``), when given, follows the steps."""

    def __init__(self, window: QMainWindow, document: Document, playhead: object | None = None) -> None:
        self.window = window
        self.panel = LessonPanel(document)
        self.dock = QDockWidget("Lesson", window)
        self.dock.setObjectName("lesson_dock")
        self.dock.setWidget(self.panel)
        window.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.dock)
        self.dock.hide()
        self.playhead = playhead
        self.panel.frame_chosen.connect(self._show_frame)
        #: The window's layout before lesson mode (dock state, size), restored after it.
        self.saved_state: QByteArray | None = None
        self._saved_size: QSize | None = None
        self._hidden: list[QWidget] = []
        self.action = QAction("&Lesson mode (presenter)", window)
        self.action.setObjectName("lesson_mode")
        self.action.setCheckable(True)
        self.action.setShortcut(QKeySequence("F9"))
        self.action.toggled.connect(self.set_on)
        self._font: QFont | None = None

    @property
    def on(self) -> bool:
        return self.action.isChecked()

    def _show_frame(self, frame: float) -> None:
        if self.on and self.playhead is not None:
            self.playhead.pause()  # type: ignore[attr-defined]
            self.playhead.set_frame(frame)  # type: ignore[attr-defined]

    def presenter_font(self, font: QFont) -> QFont:
        """``font`` scaled by PRESENTER_SCALE, and at least PRESENTER_PX pixels high."""
        big = QFont(font)
        dpi = self.window.logicalDpiY() or 96
        big.setPointSizeF(max(max(big.pointSizeF(), 9.0) * PRESENTER_SCALE, PRESENTER_PX * 72.0 / dpi))
        return big

    def set_on(self, on: bool) -> None:
        """Enter or leave lesson mode."""
        if on == (self.saved_state is not None):
            if self.action.isChecked() != on:
                self.action.setChecked(on)
            return
        window = self.window
        if on:
            self.saved_state = window.saveState()
            self._saved_size = window.size()
            self._font = QFont(window.font())
            self._hidden = [w for w in self._presenter_hides() if not w.isHidden()]
            for widget in self._hidden:
                widget.hide()
            window.setFont(self.presenter_font(self._font))
            self.dock.setFloating(False)
            window.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.dock)
            self.dock.show()
            window.resizeDocks([self.dock], [round(LESSON_SHARE * window.width())], Qt.Orientation.Horizontal)
            self.panel.active = True
            self.panel.rebuild()
        else:
            self.panel.active = False
            if self._font is not None:
                window.setFont(self._font)
            self.dock.hide()
            for widget in self._hidden:
                widget.show()
            self._hidden = []
            state, self.saved_state = self.saved_state, None
            if state is not None:
                window.restoreState(state)
            if self._saved_size is not None and not (window.isMaximized() or window.isFullScreen()):
                window.resize(self._saved_size)
                # Again once the docks are back and the smaller type laid out (the presenter's
                # minimum size may have grown the window).
                size = self._saved_size
                QTimer.singleShot(0, lambda: window.resize(size))
        if self.action.isChecked() != on:
            self.action.setChecked(on)

    def _presenter_hides(self) -> list[QWidget]:
        """What lesson mode hides: every other dock, the tool bars and the status bar."""
        from PySide6.QtWidgets import QToolBar

        window = self.window
        docks = [d for d in window.findChildren(QDockWidget) if d is not self.dock and d.parent() is window]
        bars = [b for b in window.findChildren(QToolBar) if b.parent() is window]
        return [*docks, *bars, window.statusBar()]

