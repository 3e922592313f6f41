"""Modal transforms of selected keys (grab, scale, rotate), Blender's way, and the
normalised view's value mapping (issue 26).

A transform starts from the motion and the selection (:meth:`TransformSession.start`)
and is asked, at every mouse move or typed number, for the motion with the keys
transformed by an *amount* from where they were at the start, never from the previous
step (so rounding does not accumulate and a cancel is the start motion):

- **grab** ``(dt, dv)``: the keys move by ``dt`` frames and ``dv`` in value;
- **scale** ``(ft, fv)``: the keys' times scale by ``ft`` and their values by ``fv`` about the
  pivot, their Bézier handles with them (``ft`` stays above 0: keys never swap);
- **rotate** ``(degrees, 0)``: the keys turn about the pivot on the screen, counter-clockwise
  for a positive angle, in a space where one frame and ``aspect`` value units are the same
  length (the view's pixels per frame over its pixels per value unit: a circle drawn on the
  plot stays a circle); free and aligned Bézier handles turn with their keys.

**Pivots** (Blender's Graph Editor's): ``"bounding_box"`` the middle of the selected keys'
bounding box; ``"cursor"`` the 2D cursor (the playhead's frame and the cursor value);
``"individual"`` each key its own centre: the keys stay where they are and only their
Bézier handles scale or turn about them (Blender's Individual Centers; automatic and vector
handles become aligned first, as Blender converts them when handles are transformed).

**Values in a normalised view** (:class:`Normalization`): the amounts and the pivot are in
the units drawn, ``(value - centre) / half_range`` per channel; each channel's real values
follow through its own affine map, so one mouse movement moves every channel by the same
distance on the screen.

**Limits** (:mod:`engine.edits.drag`'s rules): a key never reaches or passes a key of its
channel that does not move. A grab stops short of the neighbours (:class:`DragLimits`:
one frame with snapping, 0.01 frame free); a scale or rotation that would pass one goes as
far as it can (the largest share of the amount that keeps every channel's keys in order,
at least :data:`~engine.edits.drag.FREE_GAP` apart), and the note says so.

**Snapping** (Ctrl, or the editor's snap toggle; Ctrl inverts it): a grab moves by whole
frames and whole value steps (:data:`VALUE_STEP` degrees, :data:`NORMALIZED_VALUE_STEP`
normalised), a scale by steps of :data:`SCALE_STEP`, a rotation by :data:`ANGLE_STEP`
degrees. A typed number is taken exactly (never snapped); Shift slows the mouse
(:func:`precise`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

import numpy as np

from engine.edits.drag import FREE_GAP, DragSession
from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef
from engine.errors import EditError
from engine.model.bezier import (
    ALIGNED,
    AUTO,
    FREE,
    LEFT_DT,
    LEFT_DV,
    LEFT_TYPE,
    RIGHT_DT,
    RIGHT_DV,
    RIGHT_TYPE,
    VECTOR,
)
from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion

TransformMode = Literal["grab", "scale", "rotate"]
MODES: tuple[TransformMode, ...] = ("grab", "scale", "rotate")
Pivot = Literal["bounding_box", "cursor", "individual"]
PIVOTS: tuple[Pivot, ...] = ("bounding_box", "cursor", "individual")
PIVOT_LABELS: dict[Pivot, str] = {"bounding_box": "Bounding box centre", "cursor": "2D cursor",
                                  "individual": "Individual centres"}
#: ``"both"``: no constraint; X constrains to ``"time"``, Y to ``"value"``.
Axis = Literal["both", "time", "value"]
#: Snapping steps: a grab's value step (degrees; in a normalised view
#: :data:`NORMALIZED_VALUE_STEP`), a scale factor's step, a rotation's step (degrees).
VALUE_STEP, NORMALIZED_VALUE_STEP, SCALE_STEP, ANGLE_STEP = 1.0, 0.05, 0.1, 5.0
#: Shift slows the mouse to this share of its movement.
PRECISION = 0.1
#: A scale or rotation that would pass a neighbour is searched back this many halvings.
_SEARCH_STEPS = 40

Amount = tuple[float, float]
#: How a scale or rotation places one channel's keys at a share of its amount: new times,
#: values and handle rows (None: all auto-clamped), or None when it cannot.
_Placed = tuple[np.ndarray, np.ndarray, np.ndarray | None] | None
_Placement = Callable[[ChannelKey, Channel, np.ndarray, float], _Placed]


def normalization(original: np.ndarray, emphasised: np.ndarray) -> tuple[float, float]:
    """``(centre, half_range)`` mapping both sample arrays of one channel into -1..1 (the
    normalised view's rule: the unemphasised and emphasised curves scaled together, half
    range 1 for a flat curve)."""
    both = np.concatenate([np.asarray(original, dtype=np.float64).reshape(-1),
                           np.asarray(emphasised, dtype=np.float64).reshape(-1)])
    lo, hi = float(both.min()), float(both.max())
    half = (hi - lo) / 2.0
    return (lo + hi) / 2.0, half if half > 1e-9 else 1.0


@dataclass(frozen=True)
class Normalization:
    """Per channel ``(centre, half_range)``: the value drawn is ``(value - centre) / half``.
    A channel not in ``scales`` is drawn as it is (the identity)."""

    scales: Mapping[ChannelKey, tuple[float, float]] = field(default_factory=dict)

    def of(self, key: ChannelKey) -> tuple[float, float]:
        """``(centre, half)`` of channel ``key`` ((0, 1) when it has none)."""
        return self.scales.get(key, (0.0, 1.0))

    def to_shown(self, key: ChannelKey, values: np.ndarray | float) -> np.ndarray:
        """Real values of channel ``key`` as drawn."""
        centre, half = self.of(key)
        return (np.asarray(values, dtype=np.float64) - centre) / half

    def to_real(self, key: ChannelKey, values: np.ndarray | float) -> np.ndarray:
        """Drawn values of channel ``key`` as real values."""
        centre, half = self.of(key)
        return np.asarray(values, dtype=np.float64) * half + centre

    def shown_values(self, motion: Motion, keys: Iterable[ChannelKey]) -> dict[ChannelKey, np.ndarray]:
        """The key values of ``keys`` as drawn (for :func:`engine.edits.selection.in_box`)."""
        return {key: self.to_shown(key, motion.rotations[key].values) for key in keys}


IDENTITY = Normalization(MappingProxyType({}))


def snap(value: float, step: float) -> float:
    """``value`` to the nearest multiple of ``step`` (``step`` above 0)."""
    return float(round(value / step) * step)


def precise(anchor: tuple[float, float], held: tuple[float, float], now: tuple[float, float],
            slow: bool) -> tuple[float, float]:
    """The effective mouse position (pixels) when Shift (``slow``) has been held since the
    mouse was at ``held`` and the effective position was then ``anchor``: the movement
    since counts :data:`PRECISION` of itself (all of it without ``slow``)."""
    share = PRECISION if slow else 1.0
    return (anchor[0] + (now[0] - held[0]) * share, anchor[1] + (now[1] - held[1]) * share)


def scale_factor(pivot: tuple[float, float], start: tuple[float, float], now: tuple[float, float]) -> float:
    """Blender's mouse scale: the distance of the mouse from the pivot (pixels) now over its
    distance at the start (1 when the start is on the pivot)."""
    first = math.hypot(start[0] - pivot[0], start[1] - pivot[1])
    if first < 1e-9:
        return 1.0
    return math.hypot(now[0] - pivot[0], now[1] - pivot[1]) / first


def rotation_angle(pivot: tuple[float, float], start: tuple[float, float], now: tuple[float, float]) -> float:
    """The mouse's turn about the pivot from ``start`` to ``now`` in degrees, counter-clockwise
    on the screen positive (pixel coordinates: y grows downwards), in (-180, 180]."""
    a = math.atan2(-(start[1] - pivot[1]), start[0] - pivot[0])
    b = math.atan2(-(now[1] - pivot[1]), now[0] - pivot[0])
    turn = math.degrees(b - a)
    while turn <= -180.0:
        turn += 360.0
    while turn > 180.0:
        turn -= 360.0
    return turn


def constrained(mode: TransformMode, axis: Axis, amount: Amount) -> Amount:
    """``amount`` held to ``axis`` (X: time, Y: value): the other part is no move (0 for a
    grab, factor 1 for a scale); a rotation has no axis."""
    a, b = amount
    if mode == "grab":
        return (a, 0.0) if axis == "time" else (0.0, b) if axis == "value" else (a, b)
    if mode == "scale":
        return (a, 1.0) if axis == "time" else (1.0, b) if axis == "value" else (a, b)
    return (a, 0.0)


def snapped(mode: TransformMode, amount: Amount, value_step: float = VALUE_STEP) -> Amount:
    """``amount`` snapped (module docstring): whole frames and ``value_step``s for a grab,
    :data:`SCALE_STEP` for a scale's factors, :data:`ANGLE_STEP` degrees for a rotation."""
    a, b = amount
    if mode == "grab":
        return snap(a, 1.0), snap(b, value_step)
    if mode == "scale":
        return snap(a, SCALE_STEP), snap(b, SCALE_STEP)
    return snap(a, ANGLE_STEP), 0.0


def typed_amount(mode: TransformMode, axis: Axis, number: float) -> Amount:
    """The amount a typed number means (Blender's numeric input): a grab moves ``number``
    frames (``axis`` "value": ``number`` in value; unconstrained: in time, as Blender's first
    field), a scale multiplies by ``number`` (both, or the constrained axis), a rotation
    turns by ``number`` degrees."""
    if mode == "grab":
        return (0.0, number) if axis == "value" else (number, 0.0)
    if mode == "scale":
        return constrained("scale", axis, (number, number))
    return (number, 0.0)


def parse_typed(text: str) -> float | None:
    """The number typed so far (digits, one decimal point, a leading minus), None while it
    is not a number yet (empty, ``-``, ``.``)."""
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


@dataclass(frozen=True, eq=False)
class TransformResult(EditResult):
    """An :class:`EditResult` and the amount the keys actually moved by (after the limits)."""

    amount: Amount = (0.0, 0.0)


def _automatic_to_aligned(channel: Channel, rows: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """``rows`` (a copy of ``channel``'s handle rows) with the automatic and vector handles of
    keys ``indices`` replaced by aligned ones at their current shape (Blender converts them so
    when handles are transformed)."""
    points = channel.handle_points()
    times, values = channel.times, channel.values
    sides = ((0, LEFT_DT, LEFT_DV, LEFT_TYPE), (2, RIGHT_DT, RIGHT_DV, RIGHT_TYPE))
    for side, dt_col, dv_col, type_col in sides:
        codes = rows[indices, type_col]
        auto = indices[(codes <= AUTO) | (codes == VECTOR)]
        rows[auto, dt_col] = points[auto, side] - times[auto]
        rows[auto, dv_col] = points[auto, side + 1] - values[auto]
        rows[auto, type_col] = ALIGNED
    return rows


@dataclass(frozen=True, eq=False)
class TransformSession:
    """One modal transform of selected keys (module docstring).

    ``base`` is the motion at the start; ``drag`` the :class:`DragSession` of the same keys
    (their masks per channel and their time limits); ``pivot_point`` the pivot as drawn
    (frame, value in ``normalization``'s units); ``centre`` the selection's bounding-box
    middle, drawn.
    """

    base: Motion
    drag: DragSession
    pivot: Pivot
    pivot_point: tuple[float, float]
    normalization: Normalization = IDENTITY
    #: The transformed keys (their indices never change: keys keep their order).
    selection: frozenset[KeyRef] = frozenset()

    @staticmethod
    def start(motion: Motion, selected: Iterable[KeyRef], pivot: Pivot = "bounding_box",
              cursor: tuple[float, float] = (0.0, 0.0),
              normalization: Normalization | None = None) -> TransformSession:
        """Begin transforming ``selected`` (valid references into ``motion``; the caller's
        obligation) about ``pivot``; ``cursor`` is the 2D cursor (frame, value as drawn).

        Raises
        ------
        EditError
            When nothing is selected, or ``pivot`` is not one of :data:`PIVOTS`.
        """
        chosen = frozenset(selected)
        if not chosen:
            raise EditError("no keys selected")
        if pivot not in PIVOTS:
            raise EditError(f"unknown pivot {pivot!r}; expected one of {', '.join(PIVOTS)}")
        norm = IDENTITY if normalization is None else normalization
        drag = DragSession.start(motion, chosen)
        if pivot == "cursor":
            point = (float(cursor[0]), float(cursor[1]))
        else:
            times = np.concatenate([motion.rotations[k].times[m] for k, m in drag.moving.items()])
            shown = np.concatenate([norm.to_shown(k, motion.rotations[k].values[m])
                                    for k, m in drag.moving.items()])
            point = ((float(times.min()) + float(times.max())) / 2.0,
                     (float(shown.min()) + float(shown.max())) / 2.0)
        return TransformSession(motion, drag, pivot, point, norm, chosen)

    def at(self, mode: TransformMode, amount: Amount, aspect: float = 1.0,
           snap_time: bool = False) -> TransformResult:
        """The base motion with the keys transformed by ``amount`` (module docstring); a new
        motion (the base itself for no move). ``snap_time``: a grab stops a whole frame from
        the neighbours rather than 0.01 frame (``aspect``: a rotation's value units per frame)."""
        if mode == "grab":
            return self.grab(*amount, snap_time=snap_time)
        if mode == "scale":
            return self.scale(*amount)
        if mode == "rotate":
            return self.rotate(amount[0], aspect)
        raise EditError(f"unknown transform {mode!r}; expected one of {', '.join(MODES)}")

    def _result(self, motion: Motion, amount: Amount, note: str = "") -> TransformResult:
        count = 0 if motion is self.base else len(self.selection)
        return TransformResult(motion, self.selection, note, count, amount)

    def grab(self, dt: float, dv: float, snap_time: bool = False) -> TransformResult:
        """Move the keys by ``dt`` frames and ``dv`` (drawn units), stopping short of their
        neighbours in time."""
        if not (math.isfinite(dt) and math.isfinite(dv)):
            raise EditError("a move must be finite numbers")
        allowed = self.drag.limits.clamp(dt, free_time=not snap_time)
        note = "" if allowed == dt else "the keys stop before their neighbours"
        if (allowed, dv) == (0.0, 0.0):
            return self._result(self.base, (0.0, 0.0), note)
        motion = self.base
        for key, mask in self.drag.moving.items():
            channel = self.base.rotations[key]
            real_dv = dv * self.normalization.of(key)[1]
            moved = Channel.make(channel.times + allowed * mask, channel.values + real_dv * mask,
                                 channel.modes, channel.handles, channel.extrapolation)
            motion = motion.with_channel(key[0], key[1], moved)
        return self._result(motion, (allowed, float(dv)), note)

    def _moved(self, share: float, place: _Placement) -> Motion | None:
        """The base motion with every channel's keys placed by ``place`` at ``share`` of the
        amount, None when some key would reach or pass a neighbour."""
        motion = self.base
        for key, mask in self.drag.moving.items():
            channel = self.base.rotations[key]
            made = place(key, channel, mask, share)
            if made is None:
                return None
            times, values, handles = made
            gaps = np.diff(times)
            if gaps.size and float(gaps.min()) < FREE_GAP * (1.0 - 1e-9):
                return None
            motion = motion.with_channel(key[0], key[1], Channel.make(times, values, channel.modes, handles,
                                                                       channel.extrapolation))
        return motion

    def _farthest(self, place: _Placement) -> tuple[Motion, float]:
        """The motion at the whole amount, or at the largest share of it (searched) that keeps
        every channel's keys in order."""
        whole = self._moved(1.0, place)
        if whole is not None:
            return whole, 1.0
        low, high = 0.0, 1.0
        for _ in range(_SEARCH_STEPS):
            middle = (low + high) / 2.0
            if self._moved(middle, place) is None:
                high = middle
            else:
                low = middle
        found = self._moved(low, place) if low > 0.0 else None
        return (self.base, 0.0) if found is None else (found, low)

    def scale(self, ft: float, fv: float) -> TransformResult:
        """Scale the keys' times by ``ft`` and values by ``fv`` about the pivot (handles with
        them); individual centres: only the Bézier handles scale."""
        if not (math.isfinite(ft) and math.isfinite(fv)):
            raise EditError("scale factors must be finite numbers")
        if (ft, fv) == (1.0, 1.0):
            return self._result(self.base, (1.0, 1.0))
        pt, pv = self.pivot_point
        individual = self.pivot == "individual"
        note = ""
        if ft <= 0.0 and not individual:
            ft, note = FREE_GAP / 100.0, "the time factor stays above 0 (keys keep their order)"

        def place(key: ChannelKey, channel: Channel, mask: np.ndarray, share: float) -> _Placed:
            f_t = 1.0 + (ft - 1.0) * share
            f_v = 1.0 + (fv - 1.0) * share
            index = np.flatnonzero(mask)
            times, values = channel.times.copy(), channel.values.copy()
            rows = channel.handle_rows()
            if individual:
                rows = _automatic_to_aligned(channel, rows, index)
            else:
                times[index] = pt + (times[index] - pt) * f_t
                shown = self.normalization.to_shown(key, values[index])
                values[index] = self.normalization.to_real(key, pv + (shown - pv) * f_v)
            rows[np.ix_(index, np.array([LEFT_DT, RIGHT_DT]))] *= f_t
            rows[np.ix_(index, np.array([LEFT_DV, RIGHT_DV]))] *= f_v
            if f_t < 0.0:  # individual centres, mirrored in time: the handles change sides
                swap = np.array([RIGHT_DT, RIGHT_DV, LEFT_DT, LEFT_DV, RIGHT_TYPE, LEFT_TYPE])
                rows[index] = rows[index][:, swap]
            return times, values, rows if rows.any() else None

        motion, share = self._farthest(place)
        if share < 1.0:
            note = "; ".join(filter(None, [note, "the keys stop before their neighbours"]))
        amount = (1.0 + (ft - 1.0) * share, 1.0 + (fv - 1.0) * share)
        return self._result(motion, amount, note)

    def rotate(self, degrees: float, aspect: float = 1.0) -> TransformResult:
        """Turn the keys by ``degrees`` about the pivot (counter-clockwise on the screen);
        ``aspect`` is how many value units (drawn) are as long as a frame on the screen.
        Individual centres: only the Bézier handles turn (automatic ones become aligned)."""
        if not (math.isfinite(degrees) and math.isfinite(aspect)) or aspect <= 0.0:
            raise EditError("a rotation needs a finite angle and an aspect above 0")
        if degrees == 0.0:
            return self._result(self.base, (0.0, 0.0))
        pt, pv = self.pivot_point
        individual = self.pivot == "individual"

        def place(key: ChannelKey, channel: Channel, mask: np.ndarray, share: float) -> _Placed:
            turn = math.radians(degrees * share)
            c, s = math.cos(turn), math.sin(turn)
            index = np.flatnonzero(mask)
            times, values = channel.times.copy(), channel.values.copy()
            half = self.normalization.of(key)[1]
            rows = channel.handle_rows()
            if individual:
                rows = _automatic_to_aligned(channel, rows, index)
            else:
                x = times[index] - pt
                y = (self.normalization.to_shown(key, values[index]) - pv) / aspect
                times[index] = pt + x * c - y * s
                values[index] = self.normalization.to_real(key, pv + (x * s + y * c) * aspect)
            # Free and aligned handles turn with their key (automatic ones are recomputed).
            for dt_col, dv_col, type_col in ((LEFT_DT, LEFT_DV, LEFT_TYPE), (RIGHT_DT, RIGHT_DV, RIGHT_TYPE)):
                turned = index[(rows[index, type_col] == ALIGNED) | (rows[index, type_col] == FREE)]
                hx = rows[turned, dt_col].copy()
                hy = rows[turned, dv_col] / (half * aspect)
                rows[turned, dt_col] = hx * c - hy * s
                rows[turned, dv_col] = (hx * s + hy * c) * half * aspect
            # A handle turned past its key's time is clamped back to it (Blender keeps
            # handles on their own side).
            return times, values, rows if rows.any() else None

        motion, share = self._farthest(place)
        note = "" if share == 1.0 else "the keys stop before their neighbours"
        return self._result(motion, (degrees * share, 0.0), note)


def grab_keys(motion: Motion, selected: Iterable[KeyRef], dt: float, dv: float,
              normalization: Normalization | None = None) -> TransformResult:
    """The selected keys moved by ``(dt, dv)`` (a typed grab: ``G X 10 Enter``)."""
    return TransformSession.start(motion, selected, normalization=normalization).grab(dt, dv)


def scale_about(motion: Motion, selected: Iterable[KeyRef], ft: float, fv: float,
                pivot: Pivot = "bounding_box", cursor: tuple[float, float] = (0.0, 0.0),
                normalization: Normalization | None = None) -> TransformResult:
    """The selected keys scaled by ``(ft, fv)`` about ``pivot`` (a typed scale: ``S Y 1.5 Enter``)."""
    return TransformSession.start(motion, selected, pivot, cursor, normalization).scale(ft, fv)


def rotate_about(motion: Motion, selected: Iterable[KeyRef], degrees: float, aspect: float = 1.0,
                 pivot: Pivot = "bounding_box", cursor: tuple[float, float] = (0.0, 0.0),
                 normalization: Normalization | None = None) -> TransformResult:
    """The selected keys turned by ``degrees`` about ``pivot`` (a typed rotation: ``R 90 Enter``)."""
    return TransformSession.start(motion, selected, pivot, cursor, normalization).rotate(degrees, aspect)


def normalized_drag(session: DragSession, normalization: Normalization, dt: float, dv: float,
                    free_time: bool = False, lock_axis: bool = False, screen_dx: float | None = None,
                    screen_dy: float | None = None) -> Motion:
    """A key drag in the normalised view: :meth:`DragSession.moved`'s rules with ``dv`` in
    drawn units, each channel's value offset mapped back through its own half range."""
    dt, dv = session.offset(dt, dv, free_time, lock_axis, screen_dx, screen_dy)
    motion = session.base
    for key, mask in session.moving.items():
        channel = session.base.rotations[key]
        real = dv * normalization.of(key)[1]
        moved = Channel.make(channel.times + dt * mask, channel.values + real * mask, channel.modes,
                             channel.handles, channel.extrapolation)
        motion = motion.with_channel(key[0], key[1], moved)
    return motion


__all__ = ["ANGLE_STEP", "IDENTITY", "MODES", "NORMALIZED_VALUE_STEP", "PIVOTS", "PIVOT_LABELS", "PRECISION",
           "SCALE_STEP", "VALUE_STEP", "Axis", "Normalization", "Pivot", "TransformMode", "TransformResult",
           "TransformSession", "constrained", "grab_keys", "normalization", "normalized_drag", "parse_typed",
           "precise", "rotate_about", "rotation_angle", "scale_about", "scale_factor", "snap",
           "snapped", "typed_amount"]
