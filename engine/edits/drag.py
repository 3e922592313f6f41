"""The key drag session: where dragged keys may go, snapping and the axis lock.

:meth:`DragSession.start` records the motion at the press and, from the selection,
how far the moving keys may travel in time: a run of moving keys never reaches the
nearest key of its channel that stays (a key cannot pass its neighbours). Each mouse
move asks :meth:`DragSession.moved` for the motion with the keys offset from where
they were at the press, never from the previous step, so rounding does not
accumulate and a cancel is just the start motion.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from engine.edits.selection import KeyRef, masks
from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion

#: Smallest gap kept between a dragged key and its neighbours (frames): with snapping
#: (whole frames) and free (Ctrl).
SNAP_GAP, FREE_GAP = 1.0, 0.01


@dataclass(frozen=True)
class DragLimits:
    """How far the moving keys may travel in time (frames, relative to the press)."""

    low_free: float = -np.inf
    high_free: float = np.inf
    low_snap: float = -np.inf
    high_snap: float = np.inf

    @staticmethod
    def of(moving: Mapping[ChannelKey, np.ndarray], motion: Motion) -> DragLimits:
        """The limits of moving the keys ``moving[key]`` (boolean masks) of ``motion``."""
        low_free, high_free, low_snap, high_snap = -np.inf, np.inf, -np.inf, np.inf
        for key, mask in moving.items():
            times = motion.rotations[key].times
            index = np.flatnonzero(mask)
            before = index[(index > 0)]
            before = before[~mask[before - 1]]
            if before.size:
                gap = float(np.min(times[before] - times[before - 1]))
                low_free, low_snap = max(low_free, -gap + FREE_GAP), max(low_snap, -gap + SNAP_GAP)
            after = index[index + 1 < times.size]
            after = after[~mask[after + 1]]
            if after.size:
                gap = float(np.min(times[after + 1] - times[after]))
                high_free, high_snap = min(high_free, gap - FREE_GAP), min(high_snap, gap - SNAP_GAP)
        return DragLimits(low_free, high_free, low_snap, high_snap)

    def clamp(self, dt: float, free_time: bool) -> float:
        """``dt`` within the limits (the free ones with ``free_time``, or when a neighbour
        is closer than :data:`SNAP_GAP`, so the snapped limits would push the keys away
        from where they are); 0 when no move fits."""
        low, high = (self.low_free, self.high_free) if free_time else (self.low_snap, self.high_snap)
        if low > high or low > 0.0 or high < 0.0:
            low, high = self.low_free, self.high_free
        return float(min(max(dt, low), high)) if low <= high else 0.0


def locked_offset(dt: float, dv: float, screen_dx: float | None = None,
                  screen_dy: float | None = None) -> tuple[float, float]:
    """Shift's axis lock: keep only the larger movement (judged in screen pixels when
    ``screen_dx`` / ``screen_dy`` are given, else in data units)."""
    sx = abs(dt) if screen_dx is None else abs(screen_dx)
    sy = abs(dv) if screen_dy is None else abs(screen_dy)
    return (dt, 0.0) if sx >= sy else (0.0, dv)


@dataclass(frozen=True, eq=False)
class DragSession:
    """One drag of selected keys (see the module docstring).

    ``base`` is the motion at the press, ``grabbed`` the key under the mouse (its time
    is the one snapped to whole frames), ``moving`` a read-only boolean mask per
    channel with a moving key.
    """

    base: Motion
    grabbed: KeyRef
    grab_time: float
    moving: Mapping[ChannelKey, np.ndarray]
    limits: DragLimits

    @staticmethod
    def start(motion: Motion, selected: Iterable[KeyRef], grabbed: KeyRef | None = None) -> DragSession:
        """Begin dragging ``selected`` (``grabbed`` included) of ``motion``.

        Parameters
        ----------
        motion
            The motion at the press.
        selected
            Valid references into ``motion`` (the caller's obligation).
        grabbed
            The key under the mouse; None (a nudge): the earliest selected key.

        Raises
        ------
        ValueError
            When nothing is selected and nothing grabbed.
        """
        chosen = set(selected)
        if grabbed is not None:
            chosen.add(grabbed)
        if not chosen:
            raise ValueError("no keys to drag")
        moving = masks(motion, chosen)
        for mask in moving.values():
            mask.setflags(write=False)
        if grabbed is None:
            grabbed = min(chosen, key=lambda ref: (float(motion.rotations[ref[0]].times[ref[1]]), ref))
        key, index = grabbed
        return DragSession(motion, grabbed, float(motion.rotations[key].times[index]),
                           MappingProxyType(moving), DragLimits.of(moving, motion))

    def offset(self, dt: float, dv: float, free_time: bool = False, lock_axis: bool = False,
               screen_dx: float | None = None, screen_dy: float | None = None) -> tuple[float, float]:
        """The offset the keys actually move by for a mouse offset ``(dt, dv)`` from the press.

        Without ``free_time`` the grabbed key's time snaps to whole frames; ``lock_axis``
        keeps the larger movement only (:func:`locked_offset`); time stays within
        :attr:`limits`.
        """
        if lock_axis:
            dt, dv = locked_offset(dt, dv, screen_dx, screen_dy)
        if not free_time:
            dt = round(self.grab_time + dt) - self.grab_time
        return self.limits.clamp(dt, free_time), float(dv)

    def moved(self, dt: float, dv: float, free_time: bool = False, lock_axis: bool = False,
              screen_dx: float | None = None, screen_dy: float | None = None) -> Motion:
        """:attr:`base` with the moving keys offset as :meth:`offset` says (a new motion)."""
        dt, dv = self.offset(dt, dv, free_time, lock_axis, screen_dx, screen_dy)
        return self.shifted(dt, dv)

    def shifted(self, dt: float, dv: float) -> Motion:
        """:attr:`base` with the moving keys offset by exactly ``(dt, dv)``; ``dt`` must be
        within the free limits (the caller's obligation; :meth:`moved` clamps)."""
        motion = self.base
        for key, mask in self.moving.items():
            channel = self.base.rotations[key]
            # Handles are relative to their key: they move with it.
            moved = Channel.make(channel.times + dt * mask, channel.values + dv * mask, channel.modes,
                                 channel.handles, channel.extrapolation)
            motion = motion.with_channel(key[0], key[1], moved)
        return motion
