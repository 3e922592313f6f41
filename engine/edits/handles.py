"""Bézier handles as edits: handle types on the selected keys and a handle drag (issue 26).

The rules are Blender's Graph Editor's:

- **Set handle type** (V): Free, Vector, Aligned, Automatic, Auto Clamped on both sides of
  every selected key. A key going from an automatic or vector type to free or aligned keeps
  its handles where they were drawn (their recomputed positions become its stored offsets),
  so the curve does not jump; vector and automatic handles are recomputed from the
  neighbours (:mod:`engine.model.bezier`). *Break tangents* is Free, *unify tangents*
  Aligned (the right handle then turns to be colinear with the left one, keeping its length).
- **Dragging a handle end** (:class:`HandleDrag`) moves that handle by the mouse offset,
  its time kept on its own side of its key. An automatic or auto-clamped handle dragged
  *aligned*, and an automatic other side of its key too (it keeps its drawn length and
  turns to stay colinear); a vector handle dragged becomes *free* (the other side keeps its
  type, or becomes aligned if automatic); an aligned handle keeps the opposite one colinear
  with it, the opposite keeping its length; a free handle moves alone, an automatic other side
  becoming aligned where it is drawn (Blender's rule for a partly selected key,
  ``BKE_nurb_bezt_handle_test``: every automatic side of it becomes aligned; without it the
  auto-clamped side's limits would move the free handle away from the mouse;
  ``tests/blender/test_handle_group.py``).
- **Weighted tangents**: a handle's length is free (its time extent as well as its value),
  as Blender's always are; a handle longer in time than its interval is shortened toward
  its key when the curve is evaluated (:func:`engine.model.bezier.bezier_pieces`), never in
  the stored key.

Handles shape only Bézier intervals (T, or the key menu's interpolation): a type set on a
pchip key is stored and used once the key is Bézier, as Blender does.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef, by_channel
from engine.errors import EditError
from engine.model.bezier import (
    ALIGNED,
    AUTO,
    AUTO_CLAMPED,
    FREE,
    HANDLE_TYPES,
    LEFT_DT,
    LEFT_DV,
    LEFT_TYPE,
    RIGHT_DT,
    RIGHT_DV,
    RIGHT_TYPE,
    VECTOR,
    HandleType,
)
from engine.model.curves import BEZIER, Channel
from engine.model.motion import ChannelKey, Motion

Side = Literal["left", "right"]
#: Blender's Set Keyframe Handle Type menu (V), in its order, with its labels.
HANDLE_CHOICES: tuple[tuple[HandleType, str], ...] = (
    ("free", "Free"),
    ("vector", "Vector"),
    ("aligned", "Aligned"),
    ("auto", "Automatic"),
    ("auto_clamped", "Auto Clamped"),
)


def _frozen_sides(channel: Channel, rows: np.ndarray, index: int) -> None:
    """Store key ``index``'s drawn (recomputed) handle positions as its offsets, in place."""
    points = channel.handle_points()
    t, v = float(channel.times[index]), float(channel.values[index])
    rows[index, LEFT_DT] = points[index, 0] - t
    rows[index, LEFT_DV] = points[index, 1] - v
    rows[index, RIGHT_DT] = points[index, 2] - t
    rows[index, RIGHT_DV] = points[index, 3] - v


def set_handle_type(motion: Motion, selected: Iterable[KeyRef], handle_type: HandleType) -> EditResult:
    """The motion with both handles of every selected key of type ``handle_type``.

    Parameters
    ----------
    motion
        The motion (not modified).
    selected
        Valid key references into ``motion`` (the caller's obligation).
    handle_type
        One of :data:`~engine.model.bezier.HANDLE_TYPES`.

    Returns
    -------
    EditResult
        The same motion object when no key changes (``count`` 0); the selection is kept.
        The note says how many keys changed and, when none of them is Bézier, that
        handles shape Bézier keys only.

    Raises
    ------
    EditError
        For an unknown type, or when nothing is selected.
    """
    if handle_type not in HANDLE_TYPES:
        raise EditError(f"unknown handle type {handle_type!r}; known: {', '.join(HANDLE_TYPES)}")
    chosen = frozenset(selected)
    if not chosen:
        raise EditError("no keys selected")
    code = float(HANDLE_TYPES.index(handle_type))
    new = motion
    changed = 0
    bezier = False
    for key, indices in by_channel(chosen).items():
        channel = motion.rotations[key]
        modes = channel.mode_codes()
        bezier = bezier or bool(np.any(modes[indices] == BEZIER)) or any(
            i > 0 and modes[i - 1] == BEZIER for i in indices)
        rows = channel.handle_rows()
        here = 0
        for i in indices:
            if rows[i, LEFT_TYPE] == code and rows[i, RIGHT_TYPE] == code:
                continue
            if code in (ALIGNED, FREE):
                _frozen_sides(channel, rows, i)  # keep the handles where they are drawn
            rows[i, LEFT_TYPE] = rows[i, RIGHT_TYPE] = code
            here += 1
        if here:
            new = new.with_channel(key[0], key[1], channel.with_handles(rows))
            changed += here
    label = dict(HANDLE_CHOICES)[handle_type].lower()
    if not changed:
        return EditResult(motion, chosen, f"handles already {label}")
    word = "key" if changed == 1 else "keys"
    note = f"{changed} {word}: handles {label}"
    if not bezier:
        note += " (handles shape Bézier keys only: T or the key menu makes them Bézier)"
    return EditResult(new, chosen, note, changed)


def shows_handles(channel: Channel, index: int) -> bool:
    """Whether key ``index``'s handles shape the curve: its own interval or the one before
    it is Bézier (the keys whose handles the editor draws when they are selected)."""
    if channel.modes is None:
        return False
    m = channel.modes
    return bool((index < m.size - 1 and m[index] == BEZIER) or (index > 0 and m[index - 1] == BEZIER))


@dataclass(frozen=True)
class HandleDrag:
    """One handle end being dragged: made by :meth:`start` when the button goes down;
    :meth:`moved` gives the motion for each mouse position (module docstring for the rules).

    Attributes
    ----------
    motion
        The motion when the drag started (never modified).
    key
        The dragged key's channel; ``index`` the key; ``side`` which handle.
    rows
        The key's channel's handle rows at the start with the key's recomputed positions
        stored (read-only), and the types the drag gives it.
    """

    motion: Motion
    key: ChannelKey
    index: int
    side: Side
    rows: np.ndarray

    @staticmethod
    def start(motion: Motion, ref: KeyRef, side: Side) -> HandleDrag:
        """Begin dragging ``side``'s handle of key ``ref`` (a valid reference).

        Raises
        ------
        EditError
            For a side that is not ``"left"`` or ``"right"``.
        """
        if side not in ("left", "right"):
            raise EditError(f"a handle side is 'left' or 'right', not {side!r}")
        key, index = ref
        channel = motion.rotations[key]
        rows = channel.handle_rows()
        _frozen_sides(channel, rows, index)
        own, other = (LEFT_TYPE, RIGHT_TYPE) if side == "left" else (RIGHT_TYPE, LEFT_TYPE)
        # Blender's rule for a partly selected key (BKE_nurb_bezt_handle_test): both automatic
        # sides become aligned (at their drawn positions), a dragged vector side free.
        for column in (own, other):
            if rows[index, column] in (AUTO, AUTO_CLAMPED):
                rows[index, column] = ALIGNED
        if rows[index, own] == VECTOR:
            rows[index, own] = FREE
        rows.setflags(write=False)
        return HandleDrag(motion, key, int(index), side, rows)

    def start_point(self) -> tuple[float, float]:
        """The dragged handle end's absolute (time, value) when the drag started."""
        channel = self.motion.rotations[self.key]
        dt, dv = (LEFT_DT, LEFT_DV) if self.side == "left" else (RIGHT_DT, RIGHT_DV)
        return (float(channel.times[self.index] + self.rows[self.index, dt]),
                float(channel.values[self.index] + self.rows[self.index, dv]))

    def moved(self, dt: float, dv: float) -> Motion:
        """The motion with the handle moved by ``(dt, dv)`` (frames, degrees) from where the
        drag started (a new motion; the start motion when nothing would change)."""
        rows = np.array(self.rows)
        i = self.index
        own_t, own_v, other_t, other_v, other_type = (
            (LEFT_DT, LEFT_DV, RIGHT_DT, RIGHT_DV, RIGHT_TYPE) if self.side == "left"
            else (RIGHT_DT, RIGHT_DV, LEFT_DT, LEFT_DV, LEFT_TYPE))
        new_t = rows[i, own_t] + float(dt)
        new_t = min(new_t, 0.0) if self.side == "left" else max(new_t, 0.0)
        new_v = rows[i, own_v] + float(dv)
        rows[i, own_t], rows[i, own_v] = new_t, new_v
        own_type = LEFT_TYPE if self.side == "left" else RIGHT_TYPE
        if rows[i, other_type] == ALIGNED and rows[i, own_type] == ALIGNED:
            length = float(np.hypot(new_t, new_v))
            other = float(np.hypot(rows[i, other_t], rows[i, other_v]))
            if length > 1e-5:
                rows[i, other_t] = -other / length * new_t
                rows[i, other_v] = -other / length * new_v
        channel = self.motion.rotations[self.key]
        new = channel.with_handles(rows)
        if new == channel:
            return self.motion
        return self.motion.with_channel(self.key[0], self.key[1], new)


def handle_types_of(motion: Motion, selected: Iterable[KeyRef]) -> frozenset[HandleType]:
    """The handle types the selected keys' sides have (for a menu's check marks)."""
    out: set[HandleType] = set()
    for key, i in selected:
        rows = motion.rotations[key].handle_rows()
        out.add(HANDLE_TYPES[int(rows[i, LEFT_TYPE])])
        out.add(HANDLE_TYPES[int(rows[i, RIGHT_TYPE])])
    return frozenset(out)


__all__ = ["HANDLE_CHOICES", "HandleDrag", "Side", "handle_types_of", "set_handle_type", "shows_handles"]
