"""The modal mouse slider of the tween tools, Blender's way (issue 26).

Blender's Graph Editor slider operators (Key > Blend: Breakdown, Blend to Neighbor, Push Pull,
Ease, ...; Alt+D there) run modally: the factor follows the mouse left and right with no button
held, typed numbers set it exactly, Ctrl snaps it to steps, Shift slows it, a left click or
Enter confirms and a right click or Escape cancels. This module is that mapping without Qt
(Blender's ``ED_slider``, ``editors/util/ed_draw.cc``), for the four tween rules of
:mod:`engine.edits.tween`, whose amount runs from -1 to 1:

- the mouse: ``SLIDE_PIXELS`` (300) pixels cover the whole range, as Blender's
  ``SLIDE_PIXEL_DISTANCE`` does, so one pixel is ``2 / 300`` of the amount; with Shift held
  each pixel counts an eighth (Blender's precision mode); the amount starts at 0 (where the
  blend, push and ease rules change nothing) and is clamped to -1..1, unless the overshoot is on
  (Blender's E toggle, :meth:`SliderState.toggled_overshoot`: the amount then follows the mouse
  past the bounds, as Blender's ``raw_factor``);
- Ctrl held: the amount is rounded to a tenth (Blender's 10 % increments);
- typed: the number is a percentage (Blender's NumInput for a factor: ``50`` is 0.5), which
  replaces the mouse's amount (clamped to -100..100 % without the overshoot), never snapped.

Blender's other slider operators (:mod:`engine.edits.blend_tools`) have their own bounds and
start (Scale Average 0 .. 2 from 1, Blend to Default 0 .. 1, Time Offset -10 .. 10 *frames*:
a plain number, not a percentage, Ctrl steps of a frame), and some take no overshoot (Blend to
Ease, Match Slope): :meth:`SliderState.start`'s keywords; 300 pixels always cover the range.

The state is a small immutable record; each event gives a new one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from engine.edits.transform import parse_typed

#: Pixels of mouse travel from -100 % to +100 % (Blender's ``SLIDE_PIXEL_DISTANCE``, 300 at 1x).
SLIDE_PIXELS = 300.0
#: Shift: each pixel counts this fraction (Blender's precision mode divides by 8).
PRECISION = 1.0 / 8.0
#: Ctrl: the amount is rounded to multiples of this (Blender's 10 % increments).
INCREMENT = 0.1
LOW, HIGH = -1.0, 1.0
#: Ctrl's step of a slider in frames (Time Offset).
FRAME_INCREMENT = 1.0


@dataclass(frozen=True)
class SliderState:
    """One modal slider: ``raw`` the accumulated mouse amount (unclamped, as Blender's
    ``raw_factor``), ``last_x`` the mouse's last x (pixels), ``typed`` the typed text and
    ``increments`` whether Ctrl is held; ``low`` .. ``high`` the bounds, ``overshoot`` whether
    E lifted them (only when ``allow_overshoot``), ``percent`` whether the amount is a factor
    shown and typed in percent (else a plain number in ``unit``: frames, or none for Ease's
    sharpness)."""

    raw: float = 0.0
    last_x: float = 0.0
    typed: str = ""
    increments: bool = False
    low: float = LOW
    high: float = HIGH
    overshoot: bool = False
    allow_overshoot: bool = True
    percent: bool = True
    unit: str = "frames"
    step: float = 0.0

    @staticmethod
    def start(x: float, *, low: float = LOW, high: float = HIGH, at: float = 0.0,
              allow_overshoot: bool = True, percent: bool = True, unit: str = "frames",
              step: float = 0.0) -> SliderState:
        """A slider at ``at`` (0 by default) over ``low .. high`` with the mouse at ``x`` (pixels);
        ``unit`` names a plain number's unit in :meth:`percent_text` (``""`` for none), ``step``
        Ctrl's step (0: a tenth of a factor, a frame)."""
        return SliderState(float(at), float(x), low=float(low), high=float(high),
                           allow_overshoot=bool(allow_overshoot), percent=bool(percent), unit=str(unit),
                           step=float(step))

    def toggled_overshoot(self) -> SliderState:
        """E: the overshoot on or off (no change when the slider takes none)."""
        return replace(self, overshoot=not self.overshoot) if self.allow_overshoot else self

    def _bounded(self, value: float) -> float:
        return value if self.overshoot else min(self.high, max(self.low, value))

    def moved(self, x: float, precision: bool = False) -> SliderState:
        """The mouse at ``x`` (pixels); ``precision`` (Shift) counts the travel an eighth."""
        delta = (float(x) - self.last_x) * (self.high - self.low) / SLIDE_PIXELS
        if precision:
            delta *= PRECISION
        return replace(self, raw=self.raw + delta, last_x=float(x))

    def with_increments(self, on: bool) -> SliderState:
        """Ctrl pressed (``on``) or released."""
        return replace(self, increments=bool(on))

    def typed_key(self, key: str) -> SliderState:
        """One typed key: a digit, ``.`` (one), ``-`` (negates the number), or ``backspace``
        (the last character); any other text leaves the state as it is."""
        text = self.typed
        if key.isdigit() and len(key) == 1:
            text += key
        elif key in (".", ","):
            text += "" if "." in text else "."
        elif key == "-":
            text = text[1:] if text.startswith("-") else "-" + text
        elif key == "backspace":
            text = text[:-1]
        return replace(self, typed=text)

    def typed_amount(self) -> float | None:
        """The typed percentage as an amount (a plain number for a slider in frames), clamped
        to the bounds without the overshoot; None while nothing is typed that is a number."""
        value = parse_typed(self.typed)
        if value is None:
            return None
        return self._bounded(value / 100.0 if self.percent else value)

    def amount(self) -> float:
        """The amount the rule takes now: the typed one, else the mouse's, clamped to the
        bounds (-1..1) unless the overshoot is on and, with Ctrl, rounded to a tenth (a frame
        for a slider in frames)."""
        typed = self.typed_amount()
        if typed is not None:
            return typed
        value = self._bounded(self.raw)
        if self.increments:
            step = self.step or (INCREMENT if self.percent else FRAME_INCREMENT)
            value = round(value / step) * step
        return 0.0 if value == 0.0 or not math.isfinite(value) else float(value)

    def percent_text(self) -> str:
        """The amount as Blender's header shows it (``-40 %``; ``+2.5 frames`` for a slider
        in frames), with the typed text and the overshoot when on."""
        if self.percent:
            percent = round(self.amount() * 100.0) or 0  # never "-0 %"
            text = f"{percent:+d} %"
        else:
            text = f"{round(self.amount(), 2) or 0.0:+g} {self.unit}".rstrip()
        if self.typed:
            text += f" [typed {self.typed}]"
        if self.overshoot:
            text += " [overshoot]"
        return text


__all__ = ["FRAME_INCREMENT", "INCREMENT", "PRECISION", "SLIDE_PIXELS", "SliderState"]
