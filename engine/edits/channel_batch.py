"""Many rotation channels of a motion replaced at once (the curve tools' one copy per edit).

:meth:`engine.model.motion.Motion.with_channel` copies and re-validates the whole motion for
each channel; an edit of nine channels made nine copies. :func:`with_rotations` makes one
copy with the same result.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion


def with_rotations(motion: Motion, channels: Mapping[ChannelKey, Channel]) -> Motion:
    """``motion`` with each of ``channels`` replacing the rotation channel of its key: equal to
    calling :meth:`~engine.model.motion.Motion.with_channel` once per channel (in order).

    Parameters
    ----------
    motion
        Not modified.
    channels
        New channels by ``(object, axis)``; the caller's obligation: keys of existing rotation
        channels, channels valid (:meth:`engine.model.curves.Channel.make`).

    Returns
    -------
    Motion
        ``motion`` itself when ``channels`` is empty; otherwise one copy. An object with site
        controls takes the per-channel path, so its controls follow the keys exactly as
        ``with_channel`` moves them.
    """
    if not channels:
        return motion
    controls = motion.site_controls
    if any(obj in controls for obj, _axis in channels):
        out = motion
        for (obj, axis), channel in channels.items():
            out = out.with_channel(obj, axis, channel)
        return out
    rotations = dict(motion.rotations)
    rotations.update(channels)
    return replace(motion, rotations=rotations, site_controls=controls)


__all__ = ["with_rotations"]
