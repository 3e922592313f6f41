"""Key selection: sets of ``((object, axis), key index)`` references.

A selection is a ``frozenset`` of :data:`KeyRef`. The functions take the motion and
the channels the user may select (the shown, unlocked ones: see
:class:`engine.edits.channels.ChannelFlags`) and return a new selection; they never
mutate their input. Indices refer to the keys of ``motion.rotations[channel]`` in
time order (the caller passes a selection made on the same motion, or one cleaned by
:func:`valid`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Literal

import numpy as np

from engine.model.motion import ChannelKey, Motion

KeyRef = tuple[ChannelKey, int]
Selection = frozenset[KeyRef]
BoxMode = Literal["replace", "add", "remove", "toggle"]
#: Two key times closer than this (frames) are "the same frame" for :func:`columns`.
SAME_FRAME = 1e-6


def all_keys(motion: Motion, channels: Iterable[ChannelKey]) -> Selection:
    """Every key of ``channels`` (A / Ctrl+A)."""
    return frozenset((key, i) for key in channels for i in range(len(motion.rotations[key])))


def valid(motion: Motion, selected: Iterable[KeyRef],
          channels: Iterable[ChannelKey] | None = None) -> Selection:
    """``selected`` without references to missing channels or keys (after an undo, say),
    and, when ``channels`` is given, without keys outside them (hidden or locked)."""
    allowed = None if channels is None else set(channels)
    out: set[KeyRef] = set()
    for key, index in selected:
        channel = motion.rotations.get(key)
        if channel is None or (allowed is not None and key not in allowed):
            continue
        if 0 <= index < len(channel):
            out.add((key, int(index)))
    return frozenset(out)


def invert(motion: Motion, channels: Iterable[ChannelKey], selected: Iterable[KeyRef]) -> Selection:
    """The keys of ``channels`` that are not in ``selected`` (Ctrl+I)."""
    return all_keys(motion, channels) - frozenset(selected)


def columns(motion: Motion, channels: Iterable[ChannelKey], selected: Iterable[KeyRef],
            tolerance: float = SAME_FRAME) -> Selection:
    """Every key of ``channels`` at the frame of a selected key (within ``tolerance``),
    the selected keys included (K: a column of keys)."""
    chosen = list(selected)
    frames = np.unique(np.array([motion.rotations[key].times[i] for key, i in chosen], dtype=np.float64))
    out = set(chosen)
    if frames.size == 0:
        return frozenset(out)
    for key in channels:
        times = motion.rotations[key].times
        near = np.searchsorted(frames, times)
        lower = np.abs(times - frames[np.clip(near - 1, 0, frames.size - 1)])
        upper = np.abs(times - frames[np.clip(near, 0, frames.size - 1)])
        out.update((key, int(i)) for i in np.flatnonzero(np.minimum(lower, upper) <= tolerance))
    return frozenset(out)


def in_box(motion: Motion, channels: Iterable[ChannelKey], time_range: tuple[float, float],
           value_range: tuple[float, float],
           shown_values: Mapping[ChannelKey, np.ndarray] | None = None) -> Selection:
    """The keys of ``channels`` inside a box, ends included (either order).

    ``shown_values`` optionally gives, per channel, the values the keys are drawn at
    (a normalised view) instead of their angles.
    """
    t0, t1 = sorted(time_range)
    v0, v1 = sorted(value_range)
    out: set[KeyRef] = set()
    for key in channels:
        channel = motion.rotations[key]
        values = channel.values if shown_values is None or key not in shown_values else shown_values[key]
        inside = (channel.times >= t0) & (channel.times <= t1) & (values >= v0) & (values <= v1)
        out.update((key, int(i)) for i in np.flatnonzero(inside))
    return frozenset(out)


def combine(current: Iterable[KeyRef], hits: Iterable[KeyRef], mode: BoxMode) -> Selection:
    """The selection after a box or click gesture: ``replace`` it with ``hits``, ``add``
    them (Shift), ``remove`` them (Ctrl) or ``toggle`` them."""
    now, new = frozenset(current), frozenset(hits)
    if mode == "replace":
        return new
    if mode == "add":
        return now | new
    if mode == "remove":
        return now - new
    if mode == "toggle":
        return now ^ new
    raise ValueError(f"unknown selection mode {mode!r}")


def by_channel(selected: Iterable[KeyRef]) -> dict[ChannelKey, list[int]]:
    """Selected key indices per channel, each list sorted (channels in first-seen order
    of the sorted references)."""
    groups: dict[ChannelKey, list[int]] = {}
    for key, index in selected:  # grouped first: sorting a few channels and their ints is cheap
        groups.setdefault(key, []).append(int(index))
    return {key: sorted(groups[key]) for key in sorted(groups)}


def masks(motion: Motion, selected: Iterable[KeyRef]) -> dict[ChannelKey, np.ndarray]:
    """Per channel with a selected key, a boolean array over its keys: True where selected."""
    out: dict[ChannelKey, np.ndarray] = {}
    for key, indices in by_channel(selected).items():
        mask = np.zeros(len(motion.rotations[key]), dtype=bool)
        mask[indices] = True
        out[key] = mask
    return out


def refs_at(channel_times: Mapping[ChannelKey, np.ndarray], times: Mapping[ChannelKey, Sequence[float]],
            tolerance: float = 1e-9) -> Selection:
    """References to the keys of each channel (``channel_times[key]``, sorted) at ``times[key]``:
    how an edit that renumbers keys says which keys are now selected."""
    out: set[KeyRef] = set()
    for key, wanted in times.items():
        keyed = channel_times[key]
        for t in wanted:
            i = int(np.searchsorted(keyed, t - tolerance))
            if i < keyed.size and abs(float(keyed[i]) - float(t)) <= tolerance:
                out.add((key, i))
    return frozenset(out)


def runs(indices: Iterable[int]) -> list[tuple[int, int]]:
    """Runs of consecutive key indices (Blender's segments of a channel's selected keys).

    Parameters
    ----------
    indices
        Key indices of one channel, in any order, repeats allowed (not modified).

    Returns
    -------
    list of tuple of int
        ``[(first, last), ...]``, inclusive, in ascending order.
    """
    out: list[tuple[int, int]] = []
    for i in sorted(set(int(i) for i in indices)):
        if out and i == out[-1][1] + 1:
            out[-1] = (out[-1][0], i)
        else:
            out.append((i, i))
    return out
