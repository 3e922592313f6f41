"""Modal transforms of keys in the curve editor, Blender's way (issue 26): G grabs, S scales,
R rotates the selected keys without a mouse button; pivots, snapping and the snap commands.

While a transform runs the mouse previews it live (the keys follow as in a key drag; the whole
gesture is one undo step), and:

- a left click or Enter / Return confirms, a right click or Escape cancels (the motion is
  exactly the one before G);
- X / Y constrain to time / value (again: free);
- digits, ``.`` (or ``,``), ``-`` (negates) and Backspace type the exact amount (frames and
  value for G, the factor for S, degrees for R), which replaces the mouse's;
- Ctrl snaps (inverts the Snap toggle): whole frames and value steps, factor steps of 0.1,
  rotation steps of 5 degrees; Shift slows the mouse to a tenth;
- G, S and R switch to the other transform, starting afresh from the same keys.

The status bar shows the live amount as Blender's header does. Outside a transform:
``.`` opens the pivot menu (bounding box centre, 2D cursor, individual centres; also the
Pivot box of the editor's row), Shift+S the snap menu (selection to current frame / cursor
value / nearest frame / nearest second, flatten handles, cursor to selected, cursor value to
selection), Ctrl+G jumps the playhead to the selected keys (Blender's Jump to Keyframes; the
cursor value goes to their mean too), Shift+Tab toggles snapping (the Snap button of the
editor's row), which key drags use for their values too.

The rules are :mod:`engine.edits.transform` and :mod:`engine.edits.snapping`; this module maps
input onto them and shows what they say. It reaches the editor through its public methods.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pyqtgraph as pg
from PySide6.QtCore import QEvent, QObject, QPointF, Qt
from PySide6.QtGui import QAction, QActionGroup, QCursor, QKeyEvent, QMouseEvent
from PySide6.QtWidgets import QComboBox, QMenu, QToolButton, QWidget

from engine.edits.drag import DragSession
from engine.edits.keys import EditResult
from engine.edits.snapping import (
    flatten_handles,
    keys_to_frame,
    keys_to_nearest,
    keys_to_value,
    selection_mean,
    snapped_drag_value,
)
from engine.edits.transform import (
    NORMALIZED_VALUE_STEP,
    PIVOT_LABELS,
    PIVOTS,
    VALUE_STEP,
    Amount,
    Axis,
    Normalization,
    Pivot,
    TransformMode,
    TransformResult,
    TransformSession,
    constrained,
    parse_typed,
    precise,
    rotation_angle,
    scale_factor,
    snapped,
    typed_amount,
)
from engine.errors import EditError
from engine.method.explain import number

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

CTRL, SHIFT, ALT = (Qt.KeyboardModifier.ControlModifier, Qt.KeyboardModifier.ShiftModifier,
                    Qt.KeyboardModifier.AltModifier)
MODE_KEYS: dict[int, TransformMode] = {Qt.Key.Key_G: "grab", Qt.Key.Key_S: "scale", Qt.Key.Key_R: "rotate"}
MODE_NAMES: dict[TransformMode, str] = {"grab": "Move", "scale": "Scale", "rotate": "Rotate"}
DIGITS = {getattr(Qt.Key, f"Key_{d}"): str(d) for d in range(10)}
HINT = ("Enter / click confirms, Esc / right-click cancels; X / Y axis; type a number; Ctrl snaps; "
        "Shift precise")


def _pixel(event: QMouseEvent) -> tuple[float, float]:
    pos = event.position()
    return float(pos.x()), float(pos.y())


class ModalTransform(QObject):
    """The curve editor's modal transforms, pivot, snapping and snap commands (one per editor).

    ``pivot`` (:data:`engine.edits.transform.PIVOTS`), ``snapping`` (the Snap toggle),
    ``cursor_value`` (the 2D cursor's value, as drawn; its frame is the playhead's) and, while
    a transform runs, ``mode``, ``axis``, ``typed`` (the typed text) and ``last`` (the
    :class:`~engine.edits.transform.TransformResult` previewed).
    """

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.pivot: Pivot = "bounding_box"
        self.snapping = False
        self.cursor_value = 0.0
        self.session: TransformSession | None = None
        self.mode: TransformMode = "grab"
        self.axis: Axis = "both"
        self.typed = ""
        self.last: TransformResult | None = None
        self.last_menu: QMenu | None = None  # the pivot or snap menu shown last (tests read it)
        self._mouse: tuple[float, float] | None = None  # the last mouse position over the plot (pixels)
        self._start = (0.0, 0.0)  # effective pixels at the start
        self._effective = (0.0, 0.0)
        self._held = (0.0, 0.0)  # raw and effective pixels when Shift last changed
        self._anchor = (0.0, 0.0)
        self._slow = False
        self._ctrl = False
        self._swallow_release = False
        pen = pg.mkPen(120, 170, 255, 160, width=1, style=Qt.PenStyle.DashLine)
        self.cursor_line = pg.InfiniteLine(angle=0, movable=False, pen=pen)
        self.cursor_line.setZValue(29)
        self.cursor_line.setVisible(False)
        editor.plot.addItem(self.cursor_line, ignoreBounds=True)
        self._build_row()
        editor.plot.installEventFilter(self)
        editor.plot.viewport().installEventFilter(self)
        editor.document.replaced.connect(self._on_replaced)

    # -- the editor's row: Snap toggle and Pivot box -------------------------------------
    def _build_row(self) -> None:
        self.snap_button = QToolButton()
        self.snap_button.setObjectName("snap_button")
        self.snap_button.setText("Snap")
        self.snap_button.setCheckable(True)
        self.snap_button.setToolTip("Snapping (Shift+Tab): drags and G put values on whole steps and G moves "
                                    "whole frames; S by 0.1, R by 5 degrees. Ctrl inverts it while you move.")
        self.snap_button.toggled.connect(self.set_snapping)
        self.pivot_box = QComboBox()
        self.pivot_box.setObjectName("pivot_box")
        for pivot in PIVOTS:
            self.pivot_box.addItem(PIVOT_LABELS[pivot], pivot)
        self.pivot_box.setToolTip("The pivot S and R turn about ('.' in the curves): the selected keys' "
                                  "bounding box centre, the 2D cursor (the playhead's frame, the cursor "
                                  "value) or each key itself (its Bézier handles scale and turn)")
        self.pivot_box.currentIndexChanged.connect(lambda i: self.set_pivot(PIVOTS[i]))
        # Compact: the row above the plot must never keep the window from being made narrow
        # (the list shows the labels whole; the tooltip names the box).
        self.pivot_box.setMinimumWidth(72)
        self.pivot_box.setAccessibleName("pivot")
        layout = self.editor.inspector.layout()
        if layout is not None:
            layout.addWidget(self.snap_button)
            layout.addWidget(self.pivot_box)

    def set_snapping(self, on: bool) -> None:
        """The Snap toggle (Shift+Tab)."""
        self.snapping = bool(on)
        if self.snap_button.isChecked() != self.snapping:
            self.snap_button.setChecked(self.snapping)
        self.editor.message.emit(f"snapping {'on' if self.snapping else 'off'}")

    def set_pivot(self, pivot: Pivot) -> None:
        """The pivot of S and R ('.' menu, the Pivot box)."""
        self.pivot = pivot
        index = PIVOTS.index(pivot)
        if self.pivot_box.currentIndex() != index:
            self.pivot_box.setCurrentIndex(index)
        self._show_cursor()

    def _show_cursor(self) -> None:
        self.cursor_line.setPos(self.cursor_value)
        self.cursor_line.setVisible(self.pivot == "cursor")

    def set_cursor_value(self, value: float) -> None:
        """The 2D cursor's value (as drawn)."""
        self.cursor_value = float(value)
        self._show_cursor()

    # -- the gesture -----------------------------------------------------------------------
    @property
    def active(self) -> bool:
        """Whether a modal transform runs."""
        return self.session is not None

    def _normalization(self) -> Normalization | None:
        view = self.editor.normalize
        return Normalization(dict(view.scales)) if view.on else None

    def _to_data(self, pixel: tuple[float, float]) -> tuple[float, float]:
        """Data coordinates (frame, value as drawn) of a viewport pixel, fractions kept."""
        inverse, _ok = self.editor.plot.viewportTransform().inverted()
        point = self.editor.view_box.mapSceneToView(inverse.map(QPointF(*pixel)))
        return float(point.x()), float(point.y())

    def _to_pixel(self, point: tuple[float, float]) -> tuple[float, float]:
        """The viewport pixel (fractional) of data coordinates."""
        scene = self.editor.view_box.mapViewToScene(QPointF(*point))
        pixel = self.editor.plot.viewportTransform().map(scene)
        return float(pixel.x()), float(pixel.y())

    def _mouse_now(self) -> tuple[float, float]:
        if self._mouse is not None:
            return self._mouse
        viewport = self.editor.plot.viewport()
        pos = viewport.mapFromGlobal(QCursor.pos())
        if viewport.rect().contains(pos):
            return float(pos.x()), float(pos.y())
        return viewport.width() / 2.0, viewport.height() / 2.0

    def start(self, mode: TransformMode) -> bool:
        """Begin ``mode`` on the selected keys at the mouse (G, S, R); False, with a message,
        when no key is selected or a drag runs."""
        editor = self.editor
        if self.session is not None:
            self._switch(mode)
            return True
        if editor.dragging():
            return False
        if not editor.selected_keys:
            editor.message.emit(f"select keys to {MODE_NAMES[mode].lower()}")
            return False
        try:
            session = TransformSession.start(editor.document.motion, editor.selected_keys, self.pivot,
                                             (float(editor.playhead.frame), self.cursor_value),
                                             self._normalization())
        except EditError as exc:
            editor.message.emit(str(exc))
            return False
        self.session, self.mode, self.axis, self.typed = session, mode, "both", ""
        self._start = self._effective = self._held = self._anchor = self._mouse_now()
        self._slow = self._ctrl = False
        self.last = None
        editor.begin_transform(session.drag)
        self._update()
        return True

    def _switch(self, mode: TransformMode) -> None:
        """Another transform key during a transform: the keys go back and the new one starts
        from the mouse where it is."""
        self.mode, self.axis, self.typed = mode, "both", ""
        self._start = self._effective
        self._update()

    def _amount(self) -> Amount:
        session = self.session
        assert session is not None
        typed = parse_typed(self.typed)
        if typed is not None:
            return typed_amount(self.mode, self.axis, typed)
        if self.mode == "grab":
            t0, v0 = self._to_data(self._start)
            t1, v1 = self._to_data(self._effective)
            amount: Amount = (t1 - t0, v1 - v0)
        else:
            pivot = self._to_pixel(session.pivot_point)
            if self.mode == "scale":
                factor = scale_factor(pivot, self._start, self._effective)
                amount = (factor, factor)
            else:
                amount = (rotation_angle(pivot, self._start, self._effective), 0.0)
        amount = constrained(self.mode, self.axis, amount)
        if self.snapping != self._ctrl:
            step = NORMALIZED_VALUE_STEP if session.normalization.scales else VALUE_STEP
            amount = snapped(self.mode, amount, step)
        return amount

    def _aspect(self) -> float:
        """Value units (drawn) as long on the screen as one frame."""
        frames, values = self.editor.view_box.viewPixelSize()
        return float(values / frames) if frames > 0 and values > 0 else 1.0

    def _update(self) -> None:
        session = self.session
        if session is None:
            return
        try:
            result = session.at(self.mode, self._amount(), self._aspect(),
                                snap_time=self.snapping != self._ctrl)
        except EditError as exc:
            self.editor.message.emit(str(exc))
            return
        self.last = result
        if self.editor.document.motion is not result.motion:
            self.editor.document.preview(result.motion)
        self.editor.message.emit(self.status())

    def status(self) -> str:
        """The live amount, as Blender's header shows it."""
        result = self.last
        a, b = result.amount if result is not None else (0.0, 0.0)
        if self.mode == "grab":
            text = f"Move: frame {number(a)}, value {number(b)}"
        elif self.mode == "scale":
            text = f"Scale: time x{number(a)}, value x{number(b)}"
        else:
            text = f"Rotate: {number(a)}°"
        if self.axis != "both" and self.mode != "rotate":
            text += f" along {self.axis} ({'X' if self.axis == 'time' else 'Y'})"
        if self.typed:
            text += f" [typed {self.typed}]"
        if self.mode != "grab":
            text += f"; pivot {PIVOT_LABELS[self.pivot].lower()}"
        if self.snapping != self._ctrl:
            text += "; snapping"
        if result is not None and result.note:
            text += f"; {result.note}"
        return f"{text}. {HINT}"

    def confirm(self) -> bool:
        """Make the transform one undo step (Enter, a left click)."""
        session, self.session = self.session, None
        if session is None:
            return False
        count = len(session.selection)
        label = f"{MODE_NAMES[self.mode]} {count} key{'s' if count != 1 else ''}"
        self.editor.end_key_drag(label)
        self.editor.message.emit(self.status().split(". ")[0] if self.last is not None else label)
        return True

    def cancel(self) -> bool:
        """Abandon the transform (Escape, a right click): the keys go back exactly."""
        if self.session is None:
            return False
        self.session = None
        self.editor.cancel_key_drag()
        self.editor.message.emit("transform cancelled")
        return True

    def _on_replaced(self) -> None:
        self.session = None  # the document was replaced: nothing to confirm or cancel

    def _typed_key(self, ev: QKeyEvent) -> bool:
        key = ev.key()
        if key in DIGITS:
            self.typed += DIGITS[key]
        elif key in (Qt.Key.Key_Period, Qt.Key.Key_Comma):
            if "." not in self.typed:
                self.typed += "."
        elif key == Qt.Key.Key_Minus:
            self.typed = self.typed[1:] if self.typed.startswith("-") else "-" + self.typed
        elif key == Qt.Key.Key_Backspace:
            self.typed = self.typed[:-1]
        else:
            return False
        self._update()
        return True

    def modal_key(self, ev: QKeyEvent) -> bool:
        """A key press during a transform (every key is the transform's)."""
        key = ev.key()
        if key in (Qt.Key.Key_Return, Qt.Key.Key_Enter):
            self.confirm()
        elif key == Qt.Key.Key_Escape:
            self.cancel()
        elif key in (Qt.Key.Key_X, Qt.Key.Key_Y):
            wanted: Axis = "time" if key == Qt.Key.Key_X else "value"
            self.axis = "both" if self.axis == wanted else wanted
            self._update()
        elif key in MODE_KEYS:
            self._switch(MODE_KEYS[key])
        elif key == Qt.Key.Key_Control:
            self._ctrl = True
            self._update()
        elif key == Qt.Key.Key_Shift:
            self._set_slow(True)
        else:
            self._typed_key(ev)
        return True

    def _set_slow(self, slow: bool) -> None:
        if slow != self._slow:
            self._slow = slow
            self._held, self._anchor = self._mouse_now(), self._effective

    def _moved(self, ev: QMouseEvent) -> None:
        self._mouse = _pixel(ev)
        if self.session is None:
            return
        mods = ev.modifiers()
        self._set_slow(bool(mods & SHIFT))
        self._ctrl = bool(mods & CTRL)
        self._effective = precise(self._anchor, self._held, self._mouse, self._slow)
        self._update()

    # -- input: the plot's keys and its viewport's mouse -----------------------------------
    def takes_key(self, ev: QKeyEvent) -> bool:
        """Whether ``ev`` is the editor's rather than a window shortcut: every key during a
        transform; Ctrl+G with keys selected (else it toggles the ghost)."""
        if self.session is not None:
            return True
        mods = ev.modifiers() & ~Qt.KeyboardModifier.KeypadModifier
        return ev.key() == Qt.Key.Key_G and mods == CTRL and bool(self.editor.selected_keys)

    def handle_key(self, ev: QKeyEvent) -> bool:
        """The transform keys (module docstring); True when ``ev`` was one."""
        if self.session is not None:
            return self.modal_key(ev)
        key = ev.key()
        mods = ev.modifiers() & ~Qt.KeyboardModifier.KeypadModifier
        if key in MODE_KEYS and not mods and not self.editor.dragging():
            return self.start(MODE_KEYS[key]) or True
        if key == Qt.Key.Key_S and mods == SHIFT:
            self.popup(self.snap_menu(self.editor))
        elif key == Qt.Key.Key_G and mods == CTRL and self.editor.selected_keys:
            self.jump_to_keys()
        elif key == Qt.Key.Key_Backtab or (key == Qt.Key.Key_Tab and mods == SHIFT):
            self.set_snapping(not self.snapping)
        elif key == Qt.Key.Key_Period and not mods:
            self.popup(self.pivot_menu(self.editor))
        else:
            return False
        return True

    def popup(self, menu: QMenu) -> None:
        self.last_menu = menu
        menu.popup(QCursor.pos())

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        kind = event.type()
        if watched is self.editor.plot:
            overrides = kind == QEvent.Type.ShortcutOverride and isinstance(event, QKeyEvent)
            if overrides and isinstance(event, QKeyEvent) and self.takes_key(event):
                event.accept()
                return True
            if kind == QEvent.Type.KeyPress and isinstance(event, QKeyEvent):
                return self.handle_key(event)
            if kind == QEvent.Type.KeyRelease and isinstance(event, QKeyEvent) and self.session is not None:
                if event.key() == Qt.Key.Key_Control:
                    self._ctrl = False
                    self._update()
                elif event.key() == Qt.Key.Key_Shift:
                    self._set_slow(False)
                return True
            if kind == QEvent.Type.FocusOut and self.session is not None:
                self.cancel()
            return False
        if not isinstance(event, QMouseEvent):
            return False
        if kind == QEvent.Type.MouseMove:
            self._moved(event)
            return self.session is not None
        if kind == QEvent.Type.MouseButtonPress and self.session is not None:
            self._mouse = _pixel(event)
            if event.button() == Qt.MouseButton.LeftButton:
                self.confirm()
            else:
                self.cancel()
            self._swallow_release = True
            return True
        after = kind in (QEvent.Type.MouseButtonRelease, QEvent.Type.MouseButtonDblClick)
        if after and self._swallow_release:
            self._swallow_release = kind != QEvent.Type.MouseButtonRelease
            return True
        return False

    # -- key drags' value snapping -----------------------------------------------------------
    def drag_value(self, drag: DragSession | None, dv: float) -> float:
        """A key drag's value offset: with Snap on, the grabbed key lands on a whole value step."""
        if drag is None or not self.snapping or self.editor.normalize.on:
            return dv
        key, index = drag.grabbed
        return snapped_drag_value(float(drag.base.rotations[key].values[index]), dv, VALUE_STEP)

    # -- snap commands (each one undo step) -----------------------------------------------
    def _apply(self, result: EditResult, label: str) -> bool:
        return self.editor.apply_edit(result, label)

    def _selected_or_say(self) -> bool:
        if not self.editor.selected_keys:
            self.editor.message.emit("select keys first")
            return False
        return True

    def to_current_frame(self) -> bool:
        """Selection to Current Frame."""
        if not self._selected_or_say():
            return False
        editor = self.editor
        frame = float(editor.playhead.frame)
        return self._apply(keys_to_frame(editor.document.motion, editor.selected_keys, frame),
                           f"Snap keys to frame {number(frame)}")

    def to_nearest_frame(self) -> bool:
        """Selection to Nearest Frame."""
        if not self._selected_or_say():
            return False
        editor = self.editor
        return self._apply(keys_to_nearest(editor.document.motion, editor.selected_keys),
                           "Snap keys to frames")

    def to_nearest_second(self) -> bool:
        """Selection to Nearest Second."""
        if not self._selected_or_say():
            return False
        editor = self.editor
        motion = editor.document.motion
        return self._apply(keys_to_nearest(motion, editor.selected_keys, float(motion.fps)),
                           "Snap keys to seconds")

    def to_cursor_value(self) -> bool:
        """Selection to Cursor Value (in the normalised view each channel's own value there)."""
        if not self._selected_or_say():
            return False
        editor = self.editor
        norm = self._normalization()
        values = None
        if norm is not None:
            values = {key: float(norm.to_real(key, self.cursor_value)) for key, _i in editor.selected_keys}
        result = keys_to_value(editor.document.motion, editor.selected_keys, self.cursor_value, values)
        return self._apply(result, f"Snap keys to value {number(self.cursor_value)}")

    def flatten(self) -> bool:
        """Flatten Handles."""
        if not self._selected_or_say():
            return False
        editor = self.editor
        return self._apply(flatten_handles(editor.document.motion, editor.selected_keys), "Flatten handles")

    def _mean(self) -> tuple[float, float] | None:
        editor = self.editor
        try:
            frame, value = selection_mean(editor.document.motion, editor.selected_keys)
        except EditError as exc:
            editor.message.emit(str(exc))
            return None
        norm = self._normalization()
        if norm is not None:  # the mean as drawn
            shown = [float(norm.to_shown(k, editor.document.motion.rotations[k].values[i]))
                     for k, i in editor.selected_keys]
            value = sum(shown) / len(shown)
        return frame, value

    def jump_to_keys(self) -> bool:
        """Jump to Keyframes (Ctrl+G) / Cursor to Selected: the playhead to the selected keys'
        mean frame (rounded), the cursor value to their mean value."""
        mean = self._mean()
        if mean is None:
            return False
        self.editor.playhead.pause()
        self.editor.playhead.set_frame(round(mean[0]))
        self.set_cursor_value(mean[1])
        self.editor.message.emit(f"playhead at frame {round(mean[0])}, cursor value {number(mean[1])}")
        return True

    def cursor_value_to_selection(self) -> bool:
        """Cursor Value to Selection: the cursor value to the selected keys' mean value."""
        mean = self._mean()
        if mean is None:
            return False
        self.set_cursor_value(mean[1])
        return True

    # -- menus -----------------------------------------------------------------------------
    def snap_menu(self, parent: QWidget) -> QMenu:
        """Shift+S: Blender's Snap menu."""
        menu = QMenu("&Snap (Shift+S in the curves)", parent)
        for text, slot in (("Selection to Current &Frame", self.to_current_frame),
                           ("Selection to Cursor &Value", self.to_cursor_value),
                           ("Selection to &Nearest Frame", self.to_nearest_frame),
                           ("Selection to Nearest &Second", self.to_nearest_second),
                           ("Flatten &Handles", self.flatten),
                           ("&Cursor to Selected (Ctrl+G)", self.jump_to_keys),
                           ("Cursor Value to Se&lection", self.cursor_value_to_selection)):
            action = menu.addAction(text)
            action.triggered.connect(lambda _checked=False, s=slot: s())
        return menu

    def pivot_menu(self, parent: QWidget) -> QMenu:
        """'.': the pivot of S and R."""
        menu = QMenu("&Pivot ('.' in the curves)", parent)
        group = QActionGroup(menu)
        for pivot in PIVOTS:
            action = QAction(PIVOT_LABELS[pivot], menu)
            action.setCheckable(True)
            action.setChecked(pivot == self.pivot)
            action.triggered.connect(lambda _checked=False, p=pivot: self.set_pivot(p))
            group.addAction(action)
            menu.addAction(action)
        return menu

    def edit_menu(self, parent: QWidget) -> QMenu:
        """Edit > Transform keys: G / S / R, the scale dialog, snapping, the snap and pivot menus."""
        menu = QMenu("&Transform keys (G / S / R in the curves)", parent)
        for text, mode in (("&Grab / move (G)", "grab"), ("&Scale (S)", "scale"), ("&Rotate (R)", "rotate")):
            action = menu.addAction(text)
            action.triggered.connect(lambda _checked=False, m=mode: self._start_from_menu(m))
        menu.addAction("Scale by &factors... (dialog)", self.editor.open_scale_dialog)
        menu.addSeparator()
        snap = menu.addAction("Snapping (Shift+Tab in the curves)")
        snap.setCheckable(True)
        menu.aboutToShow.connect(lambda: snap.setChecked(self.snapping))
        snap.toggled.connect(self.set_snapping)
        menu.addMenu(self.snap_menu(menu))
        menu.addMenu(self.pivot_menu(menu))
        return menu

    def _start_from_menu(self, mode: TransformMode) -> None:
        self.editor.plot.setFocus()
        self.start(mode)


__all__ = ["ModalTransform"]
