"""A distinct colour per shown channel (issue 12): each axis keeps its colour family (x red,
y green, z blue) and the channels of one axis spread over nearby hues, alternating light and
dark, so ten x-channels are no longer all the same red. Computed once per channel set (when
the editor rebuilds), never per repaint or drag step."""

from __future__ import annotations

import colorsys
from collections.abc import Mapping, Sequence

from engine.model.motion import ChannelKey

Rgb = tuple[int, int, int]
#: The widest hue spread of one axis's channels (degrees), reached from this many channels.
MAX_SPREAD_DEGREES = 70.0
FULL_SPREAD_FROM = 6


def channel_colours(keys: Sequence[ChannelKey], axis_colours: Mapping[str, Rgb]) -> dict[ChannelKey, Rgb]:
    """Per channel of ``keys`` a colour of its axis's family (``axis_colours``; a lone channel
    of an axis gets the axis colour itself). The order of ``keys`` decides the shades."""
    by_axis: dict[str, list[ChannelKey]] = {}
    for key in keys:
        by_axis.setdefault(key[1], []).append(key)
    out: dict[ChannelKey, Rgb] = {}
    for axis, group in by_axis.items():
        base = axis_colours.get(axis, (200, 200, 200))
        n = len(group)
        if n == 1:
            out[group[0]] = base
            continue
        h, s, v = colorsys.rgb_to_hsv(*(c / 255.0 for c in base))
        spread = MAX_SPREAD_DEGREES * min(1.0, (n - 1) / (FULL_SPREAD_FROM - 1)) / 360.0
        for i, key in enumerate(group):
            hue = (h + spread * (i / (n - 1) - 0.5)) % 1.0
            value = v if i % 2 == 0 else max(0.45, v * 0.72)
            sat = s if i % 2 == 0 else min(1.0, s * 1.1)
            r, g, b = colorsys.hsv_to_rgb(hue, sat, value)
            out[key] = (round(r * 255), round(g * 255), round(b * 255))
    return out
