"""Key commands: insert, delete, typed time and value, copy/paste, nudge, scale.

Each takes a motion and valid key references into it (the caller's obligation;
:func:`engine.edits.selection.valid` cleans a stale selection) and returns an
:class:`EditResult`: the new motion (the same object when nothing changed), the
selection to show afterwards (indices renumbered where keys moved past each other
or were added) and a note for the status bar. They never mutate their input and
raise :class:`~engine.errors.EditError` when an edit cannot be made as asked.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from engine.edits.drag import DragSession
from engine.edits.selection import KeyRef, Selection, by_channel, refs_at
from engine.errors import EditError
from engine.model.bezier import LEFT_DT, LEFT_DV, RIGHT_DT, RIGHT_DV
from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion

#: Key times closer than this (frames) are the same time: an insert there is skipped,
#: a pasted key there replaces the key.
SAME_TIME = 1e-9


def _name(key: ChannelKey) -> str:
    return f"{key[0]}.{key[1]}"


def _plural(count: int, word: str = "key") -> str:
    return f"{count} {word}{'' if count == 1 else 's'}"


@dataclass(frozen=True, eq=False)
class EditResult:
    """What a key command made: the motion, the selection after it, a note for the user
    (empty when there is nothing to say) and how many keys it changed."""

    motion: Motion
    selection: Selection
    note: str = ""
    count: int = 0


def insert_keys(motion: Motion, channels: Iterable[ChannelKey], frame: float) -> EditResult:
    """A key at ``frame`` on each of ``channels``, on its curve (so the shape stays).

    Channels that already have a key there are left alone (named in the note). The
    selection is the new keys.
    """
    inserted: dict[ChannelKey, list[float]] = {}
    skipped = []
    for key in channels:
        channel = motion.rotations[key]
        if np.any(np.abs(channel.times - frame) <= SAME_TIME):
            skipped.append(_name(key))
            continue
        value = float(channel.evaluate(np.array([frame]), motion.interpolant)[0])
        motion = motion.with_channel(key[0], key[1], channel.with_inserted(frame, value))
        inserted[key] = [frame]
    note = f"already keyed at frame {frame:g}: " + ", ".join(skipped) if skipped else ""
    selection = refs_at({k: motion.rotations[k].times for k in inserted}, inserted)
    return EditResult(motion, selection, note, len(inserted))


def delete_keys(motion: Motion, selected: Iterable[KeyRef]) -> EditResult:
    """The motion without the selected keys; a channel keeps at least one key (its
    first selected one stays when all its keys are selected, named in the note)."""
    deleted = 0
    kept = []
    for key, indices in by_channel(selected).items():
        channel = motion.rotations[key]
        if len(indices) >= len(channel):
            kept.append(_name(key))
            indices = indices[1:]
        if indices:
            motion = motion.with_channel(key[0], key[1], channel.without(indices))
            deleted += len(indices)
    note = "kept one key on " + ", ".join(kept) + " (a channel needs a key)" if kept else ""
    return EditResult(motion, frozenset(), note, deleted)


def set_key(motion: Motion, ref: KeyRef, time: float | None = None, value: float | None = None) -> EditResult:
    """Key ``ref`` at a typed ``time`` and/or ``value`` (None keeps that one).

    Raises
    ------
    EditError
        When ``time`` is not strictly between the key's neighbours, or not finite.
    """
    key, index = ref
    channel = motion.rotations[key]
    t = float(channel.times[index]) if time is None else float(time)
    v = float(channel.values[index]) if value is None else float(value)
    if not (np.isfinite(t) and np.isfinite(v)):
        raise EditError("a key's frame and value must be finite numbers")
    low = float(channel.times[index - 1]) if index > 0 else -np.inf
    high = float(channel.times[index + 1]) if index + 1 < len(channel) else np.inf
    if not low < t < high:
        raise EditError(f"{_name(key)} key {index} must stay between its neighbours "
                        f"(frames {low:g} and {high:g}); {t:g} is not taken")
    if t == channel.times[index] and v == channel.values[index]:
        return EditResult(motion, frozenset({ref}))
    moved = motion.with_channel(key[0], key[1], channel.with_key(index, t, v))
    return EditResult(moved, frozenset({ref}), count=1)


@dataclass(frozen=True, eq=False)
class Clipboard:
    """Copied keys: per channel, key times relative to the earliest copied key
    (``start``) and their values; ``copied_at`` the playhead frame at the copy."""

    keys: Mapping[ChannelKey, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    start: float = 0.0
    copied_at: float = 0.0

    def __len__(self) -> int:
        return sum(int(t.size) for t, _v in self.keys.values())


def copy_keys(motion: Motion, selected: Iterable[KeyRef], frame: float = 0.0) -> Clipboard:
    """The selected keys as a :class:`Clipboard` (``frame``: the playhead's frame now)."""
    chosen = by_channel(selected)
    if not chosen:
        return Clipboard(start=frame, copied_at=frame)
    start = min(float(motion.rotations[k].times[i[0]]) for k, i in chosen.items())
    keys = {}
    for key, indices in chosen.items():
        channel = motion.rotations[key]
        times = channel.times[indices] - start
        values = channel.values[indices].copy()
        times.setflags(write=False)
        values.setflags(write=False)
        keys[key] = (times, values)
    return Clipboard(MappingProxyType(keys), start, float(frame))


def paste_keys(motion: Motion, clipboard: Clipboard, frame: float, relative: bool = False,
               channels: Iterable[ChannelKey] | None = None) -> EditResult:
    """The copied keys pasted into their channels.

    The earliest copied key lands at ``frame`` (the playhead), the others keep their
    spacing; with ``relative`` the keys keep their offset from the playhead frame at
    the copy (copied two frames after the playhead, pasted two frames after it). A pasted
    key at the time of an existing key replaces it. Channels missing from the motion,
    or not in ``channels`` (the editable ones) when given, are skipped and named.
    The selection is the pasted keys.
    """
    shift = (frame - clipboard.copied_at + clipboard.start) if relative else frame
    allowed = None if channels is None else set(channels)
    pasted: dict[ChannelKey, list[float]] = {}
    skipped = []
    for key, (offsets, values) in clipboard.keys.items():
        if key not in motion.rotations or (allowed is not None and key not in allowed):
            skipped.append(_name(key))
            continue
        channel = motion.rotations[key]
        times = offsets + shift
        clash = np.zeros(len(channel), dtype=bool)
        for t in times:
            clash |= np.abs(channel.times - t) <= SAME_TIME
        all_t = np.concatenate([channel.times[~clash], times])
        all_v = np.concatenate([channel.values[~clash], values])
        # Pasted keys inherit the motion's interpolant; the channel's own keys keep their modes.
        all_m = np.concatenate([channel.mode_codes()[~clash], np.zeros(times.size, dtype=np.int8)])
        order = np.argsort(all_t, kind="stable")
        handles = None  # pasted keys: auto-clamped handles (used if their interval is Bézier)
        if channel.handles is not None:
            pasted_rows = np.zeros((times.size, channel.handles.shape[1]))
            handles = np.concatenate([channel.handles[~clash], pasted_rows])[order]
        motion = motion.with_channel(key[0], key[1], Channel.make(all_t[order], all_v[order], all_m[order],
                                                                  handles, channel.extrapolation))
        pasted[key] = times.tolist()
    if not pasted and not skipped:
        return EditResult(motion, frozenset(), "nothing copied")
    note = "not pasted (missing or locked): " + ", ".join(skipped) if skipped else ""
    selection = refs_at({k: motion.rotations[k].times for k in pasted}, pasted)
    return EditResult(motion, selection, note, sum(len(t) for t in pasted.values()))


def nudge_keys(motion: Motion, selected: Iterable[KeyRef], dt: float, dv: float) -> EditResult:
    """The selected keys moved by ``dt`` frames and ``dv`` in value (the arrow keys);
    in time they stop short of their neighbours as in a drag (the note says so)."""
    chosen = frozenset(selected)
    if not chosen:
        return EditResult(motion, chosen, "no keys selected")
    session = DragSession.start(motion, chosen)
    allowed = session.limits.clamp(dt, free_time=True)
    note = "" if allowed == dt else "the keys stop before their neighbours"
    moved = session.shifted(allowed, dv) if (allowed, dv) != (0.0, 0.0) else motion
    return EditResult(moved, chosen, note, len(chosen) if moved is not motion else 0)


def selection_centre(motion: Motion, selected: Iterable[KeyRef]) -> tuple[float, float]:
    """The middle of the selected keys' bounding box: (frame, value)."""
    chosen = list(selected)
    if not chosen:
        raise EditError("no keys selected")
    times = np.array([motion.rotations[k].times[i] for k, i in chosen])
    values = np.array([motion.rotations[k].values[i] for k, i in chosen])
    return (float(times.min() + times.max()) / 2.0, float(values.min() + values.max()) / 2.0)


def scale_keys(motion: Motion, selected: Iterable[KeyRef], time_factor: float = 1.0,
               value_factor: float = 1.0, pivot_time: float | None = None,
               pivot_value: float | None = None) -> EditResult:
    """The selected keys scaled in time about ``pivot_time`` (the playhead) and in value
    about ``pivot_value`` (default: the middle of their values, :func:`selection_centre`).

    Raises
    ------
    EditError
        When ``time_factor`` is not above 0, a factor is not finite, nothing is selected,
        or a scaled key would reach or pass a key of its channel that is not scaled.
    """
    chosen = frozenset(selected)
    if not (np.isfinite(time_factor) and np.isfinite(value_factor)):
        raise EditError("scale factors must be finite numbers")
    if time_factor <= 0.0:
        raise EditError(f"the time factor must be above 0; {time_factor:g} is not taken")
    centre_t, centre_v = selection_centre(motion, chosen)
    pt = centre_t if pivot_time is None else float(pivot_time)
    pv = centre_v if pivot_value is None else float(pivot_value)
    new = motion
    for key, indices in by_channel(chosen).items():
        channel = motion.rotations[key]
        times, values = channel.times.copy(), channel.values.copy()
        times[indices] = pt + (times[indices] - pt) * time_factor
        values[indices] = pv + (values[indices] - pv) * value_factor
        if np.any(np.diff(times) <= 0.0):
            raise EditError(f"scaling {_name(key)} by {time_factor:g} in time about frame {pt:g} "
                            "would move a key past its neighbour")
        handles = None
        if channel.handles is not None:  # a scaled key's handles scale with it (as in Blender)
            handles = channel.handle_rows()
            handles[np.ix_(indices, [LEFT_DT, RIGHT_DT])] *= time_factor
            handles[np.ix_(indices, [LEFT_DV, RIGHT_DV])] *= value_factor
        new = new.with_channel(key[0], key[1], Channel.make(times, values, channel.modes, handles,
                                                            channel.extrapolation))
    if (time_factor, value_factor) == (1.0, 1.0):
        return EditResult(motion, chosen)
    return EditResult(new, chosen, count=len(chosen))
