"""The dope-sheet strip under the curves: one tick per key frame of the shown channels.

:func:`ticks` says where the ticks are and which are selected; :func:`keys_at` which keys a
click on a tick selects; :func:`tick_drag` the drag that moves the selected keys in time as
one block (the rules of :class:`engine.edits.drag.DragSession`, time only).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from engine.edits.drag import DragSession
from engine.edits.navigation import key_times
from engine.edits.selection import SAME_FRAME, KeyRef, Selection, by_channel
from engine.model.motion import ChannelKey, Motion


@dataclass(frozen=True, eq=False)
class Ticks:
    """The strip's ticks: ``times`` (sorted, distinct), ``selected`` (True where a key at
    that frame is selected) and ``counts`` (how many shown keys sit at each frame)."""

    times: np.ndarray
    selected: np.ndarray
    counts: np.ndarray


def ticks(motion: Motion, channels: Iterable[ChannelKey],
          selected: Iterable[KeyRef] | Mapping[ChannelKey, Sequence[int]]) -> Ticks:
    """The ticks of ``channels`` with ``selected`` (valid references) highlighted.

    ``selected`` may also be given grouped, as :func:`engine.edits.selection.by_channel` returns
    it (channel -> key indices): a caller that keeps the grouping of one selection across edits
    (a drag's steps) then pays no loop over its references per call.
    """
    chosen = list(channels)
    times = key_times(motion, chosen)
    counts = np.zeros(times.size, dtype=np.int64)
    for key in chosen:
        if key in motion.rotations and times.size:
            counts += _nearest_hits(times, motion.rotations[key].times)
    picked = np.zeros(times.size, dtype=bool)
    grouped = selected if isinstance(selected, Mapping) else by_channel(selected)
    parts = [motion.rotations[key].times[np.asarray(indices, dtype=np.intp)]
             for key, indices in grouped.items() if key in motion.rotations and len(indices)]
    if parts and times.size:
        picked = _nearest_hits(times, np.concatenate(parts)) > 0
    return Ticks(times, picked, counts)


def _nearest_hits(times: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Per entry of ``times``, how many of ``wanted`` lie within SAME_FRAME of it."""
    index = np.clip(np.searchsorted(times, wanted), 0, times.size - 1)
    below = np.clip(index - 1, 0, times.size - 1)
    closer = np.where(np.abs(times[below] - wanted) < np.abs(times[index] - wanted), below, index)
    near = np.abs(times[closer] - wanted) <= SAME_FRAME
    return np.bincount(closer[near], minlength=times.size)


def tick_near(tick_times: np.ndarray, frame: float, tolerance: float) -> float | None:
    """The tick time nearest ``frame`` within ``tolerance`` frames (a click), or None."""
    if tick_times.size == 0:
        return None
    i = int(np.argmin(np.abs(tick_times - frame)))
    return float(tick_times[i]) if abs(float(tick_times[i]) - frame) <= tolerance else None


def keys_at(motion: Motion, channels: Iterable[ChannelKey], frame: float) -> Selection:
    """Every key of ``channels`` at ``frame`` (within SAME_FRAME): what a click on its tick selects."""
    out: set[KeyRef] = set()
    for key in channels:
        channel = motion.rotations.get(key)
        if channel is None:
            continue
        out.update((key, int(i)) for i in np.flatnonzero(np.abs(channel.times - frame) <= SAME_FRAME))
    return frozenset(out)


def grabbed_key(motion: Motion, selected: Iterable[KeyRef], grabbed_frame: float) -> KeyRef:
    """The key a tick drag grabs: the selected key (valid, not empty) nearest ``grabbed_frame``
    (ties: the first in order), whose time then snaps to whole frames.

    Raises
    ------
    ValueError
        When nothing is selected.
    """
    chosen = sorted(selected)
    if not chosen:
        raise ValueError("no keys to drag")
    return min(chosen, key=lambda ref: (abs(float(motion.rotations[ref[0]].times[ref[1]]) - grabbed_frame),
                                        ref))


def tick_drag(motion: Motion, selected: Iterable[KeyRef], grabbed_frame: float) -> DragSession:
    """The drag of a tick: the ``selected`` keys (valid, not empty) move in time together, the
    earliest key at ``grabbed_frame`` snapping to whole frames; call
    ``session.moved(dt, 0.0)`` per mouse move (values never change).

    Raises
    ------
    ValueError
        When nothing is selected.
    """
    chosen = sorted(selected)
    return DragSession.start(motion, chosen, grabbed_key(motion, chosen, grabbed_frame))
