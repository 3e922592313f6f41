"""Dragging several Bézier handles at once, Blender's way (issue 26).

In Blender's Graph Editor a drag (or G) with several handles selected moves every selected
handle by the same offset; each key then follows its handle types as
``BKE_nurb_bezt_handle_test`` and ``BKE_nurb_handle_calc`` make it (the single-handle rules
of :class:`engine.edits.handles.HandleDrag`, which this extends to a group):

- a key with **one** dragged side: exactly :meth:`HandleDrag.start` / :meth:`HandleDrag.moved`
  (every automatic or auto-clamped side of the key becomes aligned, at its drawn position; a
  vector dragged side becomes free; an aligned pair keeps the other side colinear, the other
  keeping its length; a free side moves alone);
- a key with **both** sides dragged: each automatic or auto-clamped side becomes aligned and
  each vector side free (Blender: a partly selected key, the key itself not being moved);
  both sides move by the offset, and when both are aligned the right side then turns to be
  colinear with the left one, keeping its moved length (Blender aligns to the left handle
  first when it is selected);
- every dragged side keeps its time on its own side of its key (a left handle at or before
  it, a right one at or after it), as one handle does.

The drag is computed from the motion it started with on every step (never from the previous
step), so cancelling gives that motion back exactly.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from engine.edits.channel_batch import with_rotations
from engine.edits.handles import HandleDrag, Side
from engine.edits.selection import KeyRef
from engine.errors import EditError
from engine.model.bezier import (
    ALIGNED,
    AUTO,
    AUTO_CLAMPED,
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

#: A handle: its key and side.
HandleRef = tuple[KeyRef, Side]
_COLUMNS = {"left": (LEFT_DT, LEFT_DV, LEFT_TYPE), "right": (RIGHT_DT, RIGHT_DV, RIGHT_TYPE)}


def _start_rows(motion: Motion, key: ChannelKey, sides_by_index: dict[int, frozenset[Side]]) -> np.ndarray:
    """The channel's handle rows at the drag's start: the dragged keys' drawn positions
    stored and the types the drag gives them (read-only)."""
    channel = motion.rotations[key]
    rows = channel.handle_rows()
    stored = channel.handle_rows()
    for index, sides in sides_by_index.items():
        if len(sides) == 1:
            (side,) = sides
            rows[index] = HandleDrag.start(motion, (key, index), side).rows[index]
            continue
        # Both sides: the drawn positions kept, automatic -> aligned, vector -> free.
        rows[index] = HandleDrag.start(motion, (key, index), "left").rows[index]
        for column in (LEFT_TYPE, RIGHT_TYPE):
            code = stored[index, column]
            if code in (AUTO, AUTO_CLAMPED):
                rows[index, column] = ALIGNED
            elif code == VECTOR:
                rows[index, column] = FREE
    rows.setflags(write=False)
    return rows


def _clamped(side: Side, dt: float) -> float:
    return min(dt, 0.0) if side == "left" else max(dt, 0.0)


@dataclass(frozen=True)
class HandlesDrag:
    """Several handle ends dragged by one offset: made by :meth:`start` when the button goes
    down; :meth:`moved` gives the motion for each offset (module docstring for the rules).

    Attributes
    ----------
    motion
        The motion when the drag started (never modified).
    handles
        The dragged handles, sorted.
    grabbed
        The handle under the mouse (one of ``handles``).
    rows
        Per dragged channel, its handle rows at the start with the dragged keys' drawn
        positions stored and their new types (read-only).
    sides
        Per dragged channel, per key index, the dragged sides.
    """

    motion: Motion
    handles: tuple[HandleRef, ...]
    grabbed: HandleRef
    rows: dict[ChannelKey, np.ndarray]
    sides: dict[ChannelKey, dict[int, frozenset[Side]]]

    @staticmethod
    def start(motion: Motion, handles: Iterable[HandleRef], grabbed: HandleRef | None = None) -> HandlesDrag:
        """Begin dragging ``handles`` (valid key references of channels of ``motion``, the
        caller's obligation), ``grabbed`` the one under the mouse (the first when None).

        Raises
        ------
        EditError
            For no handle, a side that is not ``"left"`` or ``"right"``, or a ``grabbed``
            handle that is not among ``handles``.
        """
        chosen = tuple(sorted(set(handles)))
        if not chosen:
            raise EditError("no handles to drag")
        for _ref, side in chosen:
            if side not in ("left", "right"):
                raise EditError(f"a handle side is 'left' or 'right', not {side!r}")
        grab = chosen[0] if grabbed is None else grabbed
        if grab not in chosen:
            raise EditError(f"the grabbed handle {grab!r} is not among the dragged handles")
        sides: dict[ChannelKey, dict[int, set[Side]]] = {}
        for (key, index), side in chosen:
            sides.setdefault(key, {}).setdefault(int(index), set()).add(side)
        frozen = {key: {i: frozenset(s) for i, s in by_index.items()} for key, by_index in sides.items()}
        rows = {key: _start_rows(motion, key, by_index) for key, by_index in frozen.items()}
        return HandlesDrag(motion, chosen, grab, rows, frozen)

    @property
    def keys(self) -> frozenset[KeyRef]:
        """The keys whose handles are dragged."""
        return frozenset(ref for ref, _side in self.handles)

    def start_point(self, handle: HandleRef | None = None) -> tuple[float, float]:
        """A dragged handle end's absolute (time, value) at the start (the grabbed one's by default)."""
        (key, index), side = self.grabbed if handle is None else handle
        dt, dv, _type = _COLUMNS[side]
        channel = self.motion.rotations[key]
        rows = self.rows[key]
        return float(channel.times[index] + rows[index, dt]), float(channel.values[index] + rows[index, dv])

    def moved(self, dt: float, dv: float) -> Motion:
        """The motion with every dragged handle moved by ``(dt, dv)`` (frames, degrees) from
        where the drag started (a new motion; the start motion when nothing would change): the
        changed channels replaced in one copy (:func:`~engine.edits.channel_batch.with_rotations`)."""
        replaced: dict[ChannelKey, Channel] = {}
        for key, by_index in self.sides.items():
            rows = np.array(self.rows[key])
            for i, sides in by_index.items():
                for side in sides:
                    ct, cv, _ctype = _COLUMNS[side]
                    rows[i, ct] = _clamped(side, rows[i, ct] + float(dt))
                    rows[i, cv] = rows[i, cv] + float(dv)
                both_aligned = rows[i, LEFT_TYPE] == ALIGNED and rows[i, RIGHT_TYPE] == ALIGNED
                if not both_aligned:
                    continue
                # The side to follow: the dragged one (the left when both are, as Blender).
                lead: Side = "left" if "left" in sides else "right"
                follow: Side = "right" if lead == "left" else "left"
                lt, lv, _lt = _COLUMNS[lead]
                ft, fv, _ft = _COLUMNS[follow]
                length = float(np.hypot(rows[i, lt], rows[i, lv]))
                other = float(np.hypot(rows[i, ft], rows[i, fv]))
                if length > 1e-5:
                    rows[i, ft] = -other / length * rows[i, lt]
                    rows[i, fv] = -other / length * rows[i, lv]
            channel = self.motion.rotations[key]
            changed = channel.with_handles(rows)
            if changed != channel:
                replaced[key] = changed
        return with_rotations(self.motion, replaced)

    def label(self) -> str:
        """The undo step's name."""
        if len(self.handles) == 1:
            ((key, index), _side), = self.handles
            return f"Move handle of {key[0]}.{key[1]} key {index}"
        return f"Move {len(self.handles)} handles"


def handles_in_box(shown: Sequence[HandleRef], points: npt.ArrayLike, time_range: tuple[float, float],
                   value_range: tuple[float, float]) -> frozenset[HandleRef]:
    """The handles among ``shown`` whose ends lie inside a box, edges included (either order).

    Parameters
    ----------
    shown
        The handles drawn (the caller's obligation: those of the selected Bézier keys).
    points
        ``(len(shown), 2)`` their ends' (time, value), as drawn.
    time_range, value_range
        The box's two edges in time and in value.
    """
    xy = np.asarray(points, dtype=float).reshape(-1, 2)
    if xy.shape[0] != len(shown):
        raise EditError(f"{len(shown)} handles but {xy.shape[0]} handle ends")
    t0, t1 = sorted(time_range)
    v0, v1 = sorted(value_range)
    inside = (xy[:, 0] >= t0) & (xy[:, 0] <= t1) & (xy[:, 1] >= v0) & (xy[:, 1] <= v1)
    return frozenset(shown[int(i)] for i in np.flatnonzero(inside))


def select_handles(current: Iterable[HandleRef], hits: Iterable[HandleRef],
                   mode: str) -> frozenset[HandleRef]:
    """The handle selection after a click or box (as key selection does,
    :func:`engine.edits.selection.combine`): ``replace`` (a click, a box), ``add`` (a Shift
    box), ``remove`` (a Ctrl box) or ``toggle`` (a Shift click).

    Raises
    ------
    EditError
        For another mode.
    """
    now, new = frozenset(current), frozenset(hits)
    if mode == "replace":
        return new
    if mode == "add":
        return now | new
    if mode == "remove":
        return now - new
    if mode == "toggle":
        return now ^ new
    raise EditError(f"unknown selection mode {mode!r}; known: replace, add, remove, toggle")


__all__ = ["HandleRef", "HandlesDrag", "handles_in_box", "select_handles"]
