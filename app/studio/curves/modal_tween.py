"""The tween tools as modal mouse gestures, Blender's slider operators' way (issue 26).

Blender's Graph Editor runs its Key > Blend tools (Breakdown, Blend to Neighbor, Push Pull,
Ease, ...; the menu is Alt+D there) modally: the mouse moving left and right sets the factor
live with no button held, the header shows it, typed numbers set it exactly, Ctrl snaps it to
10 % steps, Shift slows it, a left click or Enter confirms and a right click or Escape cancels.
Here, with the curves focused and keys selected:

* **Alt+D** opens the Blend menu (Blender's key): Tween between neighbours (Breakdown), Blend
  to neighbour, Push / pull from the line, Ease in / out; each starts the modal gesture at the
  mouse;
* **Shift+Alt+1** .. **Shift+Alt+4** start those four directly (Alt+1..4 give the tween bar's
  slider the keyboard, :mod:`app.studio.curves.tween_bar`);
* the Blend menu's other entries, Blender's (:mod:`engine.edits.blend_tools`): Blend offset,
  Blend to ease, Blend to default value, Match slope, Shear keys, Scale average, Time offset,
  Gaussian smooth, Butterworth smooth, Ease (Blender),
  each with Blender's range and start (Scale average 0 .. 200 % from 100 %, Time offset
  -10 .. 10 frames);
* during the gesture: the mouse's x (300 pixels from -100 % to +100 %, starting at 0), Shift
  (held: an eighth of the speed), Ctrl (held: 10 % steps), digits, ``.``, ``-`` and Backspace
  (a typed percentage, which replaces the mouse's), **E** (Blender's overshoot: the amount goes
  past its bounds; again: back within them; not for Blend to ease and Match slope; Shift+E
  too, as Blender's slider toggles on any E press), **Tab** (Ease (Blender): its sharpness on
  the slider; Butterworth smooth: its cutoff; again: the factor back), **D**
  (Shear keys: from the left key or the right), Enter / Return or a left click confirm
  (one undo step), Escape or a right click cancel (the motion is exactly the one before).

The rules are :mod:`engine.edits.tween` (the four tools, computed from the motion at the start
on every step) and :mod:`engine.edits.slider` (the mouse, Ctrl, Shift and typed mapping); this
module maps Qt's events onto them and reaches the editor through its public names.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, cast

from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QCursor, QKeyEvent, QMouseEvent
from PySide6.QtWidgets import QMenu

from engine.edits.blend_tools import (
    BLEND_TOOLS,
    SPECS,
    TARGET_TOOLS,
    BlendTool,
    ShearDirection,
    blend_keys,
    smoothed_target,
)
from engine.edits.butterworth_blend import CUTOFF, butterworth_target
from engine.edits.ease_blend import SHARPNESS, SHARPNESS_HIGH, SHARPNESS_LOW
from engine.edits.selection import KeyRef, valid
from engine.edits.slider import SliderState
from engine.edits.tween import TOOL_NAMES, TOOLS, TweenTool, tween_keys
from engine.errors import EditError
from engine.model.motion import Motion

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

CTRL, SHIFT, ALT = (Qt.KeyboardModifier.ControlModifier, Qt.KeyboardModifier.ShiftModifier,
                    Qt.KeyboardModifier.AltModifier)
LABELS: dict[str, str] = dict(TOOLS)
LABELS.update((spec.name, spec.label) for spec in BLEND_TOOLS)
#: Shift+Alt+1..4: with Shift a keyboard may report the shifted character (US: ! @ # $).
_SHIFTED = ((Qt.Key.Key_1, Qt.Key.Key_Exclam), (Qt.Key.Key_2, Qt.Key.Key_At),
            (Qt.Key.Key_3, Qt.Key.Key_NumberSign), (Qt.Key.Key_4, Qt.Key.Key_Dollar))
START_KEYS: dict[int, TweenTool] = {
    int(key): tool for (tool, _label), keys in zip(TOOLS, _SHIFTED, strict=True) for key in keys}
TYPED = {int(getattr(Qt.Key, f"Key_{d}")): str(d) for d in range(10)}
TYPED.update({int(Qt.Key.Key_Period): ".", int(Qt.Key.Key_Comma): ".", int(Qt.Key.Key_Minus): "-",
              int(Qt.Key.Key_Backspace): "backspace"})
HINT = ("Enter / click confirms, Esc / right-click cancels; type a percentage; Ctrl 10 % steps; "
        "Shift precise; E overshoot")


class ModalTween(QObject):
    """The modal tween gesture of one curve editor: ``tool``, ``state`` (the
    :class:`~engine.edits.slider.SliderState`) and ``active``; ``last_menu`` the Alt+D menu
    shown last (tests read it)."""

    def __init__(self, editor: CurveEditor) -> None:
        super().__init__(editor)
        self.editor = editor
        self.tool: TweenTool | BlendTool = "tween"
        self.state = SliderState()
        self.direction: ShearDirection = "left"  # Shear keys: D flips it
        self.sharpness = SHARPNESS  # Ease (Blender): Tab puts its sharpness on the slider
        self.cutoff = CUTOFF  # Butterworth smooth: Tab puts its cutoff (Hz) on the slider
        self._bend: SliderState | None = None  # the factor's slider while Tab's parameter is on it
        self.note = ""
        self.last_menu: QMenu | None = None
        self._base: Motion | None = None
        self._target: Motion | None = None  # Gaussian / Butterworth smooth: the smoothed keys, once a gesture
        self._keys: frozenset[KeyRef] = frozenset()
        self._mouse_x: float | None = None
        self._previewed: float | None = None  # the amount the document shows
        self._swallow_release = False
        editor.plot.installEventFilter(self)
        editor.plot.viewport().installEventFilter(self)
        editor.document.replaced.connect(self._on_replaced)

    @property
    def active(self) -> bool:
        """Whether a modal tween runs."""
        return self._base is not None

    # -- the gesture -------------------------------------------------------------------------
    def _mouse_now(self) -> float:
        if self._mouse_x is not None:
            return self._mouse_x
        viewport = self.editor.plot.viewport()
        return float(viewport.mapFromGlobal(QCursor.pos()).x())

    def start(self, tool: TweenTool | BlendTool) -> bool:
        """Begin ``tool`` on the selected, editable keys at the mouse; False (with a message)
        when none is selected or another gesture runs."""
        editor = self.editor
        if self._base is not None:
            return False
        if editor.dragging() or editor.document.in_gesture():
            editor.message.emit("finish the gesture under way first")
            return False
        motion = editor.document.motion
        keys = valid(motion, editor.selected_keys, editor.editable_channels())
        if not keys:
            editor.message.emit(f"select keys to {LABELS[tool].lower()}")
            return False
        self.tool, self._base, self._keys = tool, motion, keys
        self._target = smoothed_target(motion, keys, cast(BlendTool, tool)) if tool in TARGET_TOOLS else None
        spec = SPECS.get(tool)
        self.direction = "left"
        self.sharpness, self.cutoff, self._bend = SHARPNESS, CUTOFF, None
        self.state = SliderState.start(self._mouse_now()) if spec is None else SliderState.start(
            self._mouse_now(), low=spec.low, high=spec.high, at=spec.start, allow_overshoot=spec.overshoot,
            percent=spec.percent)
        self._previewed = None
        editor.document.begin_gesture()
        editor.preview_live({key for key, _index in keys})  # drawn as dragged channels are
        self._update()
        return True

    def _update(self) -> None:
        base = self._base
        if base is None:
            return
        amount = self.state.amount()
        factor, sharpness = amount, self.sharpness
        if self._bend is not None and self.tool == "ease_blender":  # the slider is the sharpness (Tab)
            factor, sharpness = self._bend.amount(), max(SHARPNESS_LOW, amount)
            self.sharpness = sharpness
        elif self._bend is not None:  # Butterworth smooth's cutoff (Tab): filtered again when it changes
            factor = self._bend.amount()
            if amount != self.cutoff:
                self.cutoff = amount
                self._target = butterworth_target(base, self._keys, cutoff=amount)
        if amount == self._previewed:  # the same amount (a modifier pressed, the mouse within a step)
            self.editor.message.emit(self.status())
            return
        self._previewed = amount
        try:
            tool, over = self.tool, self.state.overshoot
            if tool in TOOL_NAMES:
                result = tween_keys(base, self._keys, tool, amount, overshoot=over)
            else:
                result = blend_keys(base, self._keys, cast(BlendTool, tool), factor,
                                    direction=self.direction, overshoot=over and self._bend is None,
                                    target=self._target, sharpness=sharpness)
        except EditError as exc:
            self.editor.message.emit(str(exc))
            return
        self.note = result.note
        if result.motion is not self.editor.document.motion:
            self.editor.document.preview(result.motion)
        self.editor.message.emit(self.status())

    def toggle_parameter(self) -> None:
        """Tab, as Blender's Ease Keys and Butterworth Smooth: the slider takes Ease (Blender)'s
        sharpness (0.001 .. 10 from its value; E lifts the upper bound) or Butterworth smooth's
        cutoff (0 .. half the fps in Hz from its value, Ctrl a twentieth of the fps, no
        overshoot; Blender's modal slider), or, again, the factor back; other tools: nothing."""
        if self.tool not in ("ease_blender", "butterworth_smooth") or self._base is None:
            return
        if self._bend is None:
            self._bend = self.state
            if self.tool == "ease_blender":
                self.state = SliderState.start(self._mouse_now(), low=SHARPNESS_LOW, high=SHARPNESS_HIGH,
                                               at=self.sharpness, percent=False, unit="")
            else:
                fps = self._base.fps
                self.state = SliderState.start(self._mouse_now(), low=0.0, high=fps / 2.0, at=self.cutoff,
                                               allow_overshoot=False, percent=False, unit="Hz",
                                               step=fps / 20.0)
        else:
            self.state = replace(self._bend, last_x=self._mouse_now())
            self._bend = None
        self._previewed = None  # the same amount, another meaning
        self._update()

    def _amount_text(self) -> str:
        if self.tool not in ("ease_blender", "butterworth_smooth"):
            return self.state.percent_text()
        bend = self.state if self._bend is None else self._bend
        if self.tool == "ease_blender":
            text, what = f"{bend.percent_text()}, sharpness {self.sharpness:.3g}", "sharpness"
        else:
            text, what = f"{bend.percent_text()}, cutoff {round(self.cutoff, 2):g} Hz", "cutoff"
        return text + (f" [Tab: {what} on the slider]" if self._bend is not None else "")

    def status(self) -> str:
        """The live amount, as Blender's header shows a slider's factor."""
        text = f"{LABELS[self.tool]}: {self._amount_text()}"
        if self.tool in ("ease_blender", "butterworth_smooth") and self._bend is None:
            text += f" (Tab: the {'sharpness' if self.tool == 'ease_blender' else 'cutoff'})"
        if self.tool == "shear":
            text += f" (from the {self.direction}; D flips)"
        if self.note:
            text += f"; {self.note}"
        return f"{text}. {HINT}"

    def confirm(self) -> bool:
        """Make the gesture one undo step (Enter, a left click)."""
        base, self._base = self._base, None
        if base is None:
            return False
        count = len(self._keys)
        amount = self._amount_text().split(" [", 1)[0]  # "+40 %", "+2.5 frames"
        label = f"{LABELS[self.tool]} {amount} ({count} key{'s' * (count != 1)})"
        self.editor.document.end_gesture(label)
        self.editor.set_key_selection(self._keys)
        self.editor.message.emit(label)
        return True

    def cancel(self) -> bool:
        """Abandon the gesture (Escape, a right click): the keys go back exactly."""
        base, self._base = self._base, None
        if base is None:
            return False
        self.editor.document.cancel_gesture()
        self.editor.set_key_selection(self._keys)
        self.editor.message.emit(f"{LABELS[self.tool].lower()} cancelled")
        return True

    def _on_replaced(self) -> None:
        self._base = None  # another document: nothing to confirm or cancel

    # -- the Blend menu (Alt+D) ----------------------------------------------------------
    def blend_menu(self, parent: QObject | None = None) -> QMenu:
        """Blender's Key > Blend menu (Alt+D): each tool as a modal gesture."""
        menu = QMenu("&Blend (Alt+D in the curves)", parent if isinstance(parent, QMenu) else self.editor)
        for number, (tool, label) in enumerate(TOOLS, start=1):
            action = menu.addAction(f"{label} (Shift+Alt+{number})")
            action.setData(tool)
            action.triggered.connect(lambda _checked=False, t=tool: self._start_from_menu(t))
        menu.addSeparator()  # Blender's other slider operators (engine.edits.blend_tools)
        for spec in BLEND_TOOLS:
            action = menu.addAction(spec.label)
            action.setData(spec.name)
            action.triggered.connect(lambda _checked=False, t=spec.name: self._start_from_menu(t))
        return menu

    def _start_from_menu(self, tool: TweenTool | BlendTool) -> None:
        self.editor.plot.setFocus()
        self.start(tool)

    def open_menu(self) -> None:
        """Alt+D: the Blend menu at the pointer."""
        if not self.editor.selected_keys:
            self.editor.message.emit("select keys to blend")
            return
        menu = self.blend_menu()
        menu.setTitle("Blend")
        self.last_menu = menu
        menu.popup(QCursor.pos())

    # -- input ---------------------------------------------------------------------------
    @staticmethod
    def _mods(ev: QKeyEvent) -> Qt.KeyboardModifier:
        return ev.modifiers() & ~Qt.KeyboardModifier.KeypadModifier

    def takes_key(self, ev: QKeyEvent) -> bool:
        """Every key during the gesture; Alt+D and Shift+Alt+1..4 otherwise."""
        if self._base is not None:
            return True
        if self.editor.dragging():
            return False  # a key drag or G / S / R owns the keys
        mods = self._mods(ev)
        return ((ev.key() == Qt.Key.Key_D and mods == ALT)
                or (ev.key() in START_KEYS and mods == (SHIFT | ALT)))

    def handle_key(self, ev: QKeyEvent) -> bool:
        """A key press on the plot; True when it was the gesture's."""
        key = ev.key()
        if self._base is None:
            if self.editor.dragging():
                return False  # a key drag or G / S / R owns the keys
            mods = self._mods(ev)
            if key == Qt.Key.Key_D and mods == ALT:
                self.open_menu()
                return True
            if key in START_KEYS and mods == (SHIFT | ALT):
                self.start(START_KEYS[key])
                return True
            return False
        if key in (Qt.Key.Key_Return, Qt.Key.Key_Enter):
            self.confirm()
        elif key == Qt.Key.Key_Escape:
            self.cancel()
        elif key == Qt.Key.Key_Control:
            self.state = self.state.with_increments(True)
            self._update()
        elif key == Qt.Key.Key_E and not self._mods(ev) & (CTRL | ALT):  # Blender's overshoot toggle
            self.state = self.state.toggled_overshoot()
            self._update()
        elif key in (Qt.Key.Key_Tab, Qt.Key.Key_Backtab):
            self.toggle_parameter()
        elif key == Qt.Key.Key_D and self.tool == "shear" and not self._mods(ev) & (CTRL | ALT):
            self.direction = "right" if self.direction == "left" else "left"
            self._previewed = None  # the same amount, another result
            self._update()
        elif key in TYPED and not self._mods(ev) & (CTRL | ALT):
            self.state = self.state.typed_key(TYPED[key])
            self._update()
        return True  # every key is the gesture's while it runs

    def _moved(self, ev: QMouseEvent) -> None:
        x = float(ev.position().x())
        self._mouse_x = x
        if self._base is None:
            return
        mods = ev.modifiers()
        self.state = self.state.with_increments(bool(mods & CTRL)).moved(x, precision=bool(mods & SHIFT))
        self._update()

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        kind = event.type()
        if watched is self.editor.plot:
            overrides = kind == QEvent.Type.ShortcutOverride and isinstance(event, QKeyEvent)
            if overrides and isinstance(event, QKeyEvent) and self.takes_key(event):
                event.accept()
                return True
            if kind == QEvent.Type.KeyPress and isinstance(event, QKeyEvent):
                return self.handle_key(event)
            if kind == QEvent.Type.KeyRelease and isinstance(event, QKeyEvent) and self._base is not None:
                if event.key() == Qt.Key.Key_Control:
                    self.state = self.state.with_increments(False)
                    self._update()
                return True
            if kind == QEvent.Type.FocusOut and self._base is not None:
                self.cancel()
            return False
        if not isinstance(event, QMouseEvent):
            return False
        if kind == QEvent.Type.MouseMove:
            self._moved(event)
            return self._base is not None
        if kind == QEvent.Type.MouseButtonPress and self._base is not None:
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


__all__ = ["ModalTween", "START_KEYS"]
