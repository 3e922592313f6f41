"""Snapping commands of the curve editor (Blender's Graph Editor's Key > Snap, Shift+S, and
View > Jump to Keyframes, Ctrl+G), and the value snap of a key drag (issue 26).

Each command takes a motion and valid key references into it (the caller's obligation) and
returns an :class:`~engine.edits.keys.EditResult` (the motion, the selection after it, a note
naming what was left alone, how many keys changed); none mutates its input. A key never
reaches or passes a key of its channel (as in a drag): a command that would make it is
refused for that key, and the note names its channel.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from engine.edits.keys import EditResult, selection_centre  # selection_centre: the bounding-box pivot
from engine.edits.selection import KeyRef, by_channel
from engine.errors import EditError
from engine.model.bezier import (
    ALIGNED,
    AUTO,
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


def _name(key: ChannelKey) -> str:
    return f"{key[0]}.{key[1]}"


def _skipped(names: list[str], why: str) -> str:
    return f"{why}: " + ", ".join(sorted(set(names))) if names else ""


def _retimed(motion: Motion, selected: Iterable[KeyRef], wanted: dict[ChannelKey, dict[int, float]],
             why: str) -> EditResult:
    """``motion`` with each channel's keys ``wanted[key][index]`` at new times, where the
    channel's keys stay strictly in order; a channel where they would not keeps its keys."""
    chosen = frozenset(selected)
    skipped: list[str] = []
    count = 0
    new = motion
    for key, moves in wanted.items():
        channel = motion.rotations[key]
        times = channel.times.copy()
        for index, time in moves.items():
            times[index] = time
        changed = int(np.count_nonzero(times != channel.times))
        if not changed:
            continue
        if np.any(np.diff(times) <= 0.0):
            skipped.append(_name(key))
            continue
        new = new.with_channel(key[0], key[1], Channel.make(times, channel.values, channel.modes,
                                                            channel.handles, channel.extrapolation))
        count += changed
    return EditResult(new, chosen, _skipped(skipped, why), count)


def keys_to_frame(motion: Motion, selected: Iterable[KeyRef], frame: float) -> EditResult:
    """Selection to Current Frame: each channel's selected key moves to ``frame``.

    A channel with more than one selected key, or whose key would reach or pass another
    key on the way, keeps its keys (named in the note: two keys cannot share a frame).
    """
    chosen = frozenset(selected)
    wanted: dict[ChannelKey, dict[int, float]] = {}
    crowded = []
    for key, indices in by_channel(chosen).items():
        if len(indices) > 1:
            crowded.append(_name(key))
            continue
        wanted[key] = {indices[0]: float(frame)}
    result = _retimed(motion, chosen, wanted, f"another key is in the way of frame {frame:g} on")
    note = _skipped(crowded, "several keys selected (they cannot share a frame) on")
    if note:
        note = f"{result.note}; {note}" if result.note else note
        return EditResult(result.motion, result.selection, note, result.count)
    return result


def keys_to_nearest(motion: Motion, selected: Iterable[KeyRef], step: float = 1.0) -> EditResult:
    """Selection to Nearest Frame (``step`` 1) or to Nearest Second (``step`` the fps): each
    selected key's time to the nearest multiple of ``step``; a channel where two keys would
    meet keeps its keys (named in the note).

    Raises
    ------
    EditError
        When ``step`` is not above 0.
    """
    if not step > 0.0:
        raise EditError(f"a snapping step must be above 0; {step:g} is not taken")
    wanted = {key: {i: float(np.round(motion.rotations[key].times[i] / step) * step) for i in indices}
              for key, indices in by_channel(selected).items()}
    return _retimed(motion, selected, wanted, "two keys would share a frame on")


def keys_to_value(motion: Motion, selected: Iterable[KeyRef], value: float,
                  values: dict[ChannelKey, float] | None = None) -> EditResult:
    """Selection to Cursor Value: every selected key's value becomes ``value`` (or, per
    channel, ``values[key]`` when given: the cursor value mapped into a normalised channel)."""
    chosen = frozenset(selected)
    if not np.isfinite(value):
        raise EditError("a value must be a finite number")
    new, count = motion, 0
    for key, indices in by_channel(chosen).items():
        channel = motion.rotations[key]
        target = value if values is None else float(values.get(key, value))
        after = channel.values.copy()
        after[indices] = target
        changed = int(np.count_nonzero(after != channel.values))
        if changed:
            new = new.with_channel(key[0], key[1], Channel.make(channel.times, after, channel.modes,
                                                                channel.handles, channel.extrapolation))
            count += changed
    return EditResult(new, chosen, "", count)


def flatten_handles(motion: Motion, selected: Iterable[KeyRef]) -> EditResult:
    """Flatten Handles: the selected keys' Bézier handles horizontal (each at its key's
    value, its time length kept); automatic and vector handles become aligned, as Blender
    does. Keys whose intervals are not Bézier keep the flat handles for when they are."""
    chosen = frozenset(selected)
    new, count = motion, 0
    for key, indices in by_channel(chosen).items():
        channel = motion.rotations[key]
        index = np.array(indices, dtype=np.intp)
        points = channel.handle_points()
        rows = channel.handle_rows()
        for side, dt_col, dv_col, type_col in ((0, LEFT_DT, LEFT_DV, LEFT_TYPE),
                                               (2, RIGHT_DT, RIGHT_DV, RIGHT_TYPE)):
            rows[index, dt_col] = points[index, side] - channel.times[index]
            rows[index, dv_col] = 0.0
            codes = rows[index, type_col]
            rows[index[(codes <= AUTO) | (codes == VECTOR)], type_col] = ALIGNED
        flat = channel.with_handles(rows)
        if flat != channel:
            new = new.with_channel(key[0], key[1], flat)
            count += len(indices)
    return EditResult(new, chosen, "" if count else "the handles are flat already", count)


def selection_mean(motion: Motion, selected: Iterable[KeyRef]) -> tuple[float, float]:
    """Jump to Keyframes (Ctrl+G) and Cursor to Selected: the selected keys' average frame
    and value.

    Raises
    ------
    EditError
        When nothing is selected.
    """
    chosen = list(selected)
    if not chosen:
        raise EditError("no keys selected")
    times = np.array([motion.rotations[k].times[i] for k, i in chosen])
    values = np.array([motion.rotations[k].values[i] for k, i in chosen])
    return float(times.mean()), float(values.mean())


def snapped_drag_value(value: float, dv: float, step: float) -> float:
    """A key drag's value offset with value snapping on: the grabbed key (at ``value``
    before the drag) lands on a multiple of ``step`` (as its time lands on a whole frame)."""
    return float(np.round((value + dv) / step) * step - value)


__all__ = ["flatten_handles", "keys_to_frame", "keys_to_nearest", "keys_to_value", "selection_centre",
           "selection_mean", "snapped_drag_value"]
