"""Finding and hiding channels: the channel list's filter box and Blender's hide hotkeys
(H hides the selected channels, Shift+H the unselected ones, Alt+H reveals all).

A channel is named ``object.axis`` (``LeftArm.x``). A filter pattern matches a channel
when, ignoring case, it is a substring of that name, or, when it holds a wildcard
(``*``, ``?`` or ``[...]``), when it matches the whole name as a shell pattern
(``*arm*.x``, ``Left*``). The empty pattern matches every channel.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Iterable
from dataclasses import replace
from typing import Literal

from engine.edits.channels import ChannelFlags
from engine.model.motion import ChannelKey

HideMode = Literal["selected", "unselected", "reveal"]
_WILDCARDS = frozenset("*?[")


def channel_name(key: ChannelKey) -> str:
    """``object.axis``: the name a filter pattern is matched against."""
    return f"{key[0]}.{key[1]}"


def matches(pattern: str, name: str) -> bool:
    """Whether ``pattern`` matches ``name`` (see the module docstring)."""
    wanted = pattern.strip().lower()
    if not wanted:
        return True
    text = name.lower()
    if _WILDCARDS & set(wanted):
        return fnmatch.fnmatchcase(text, wanted)
    return wanted in text


def filtered(channels: Iterable[ChannelKey], pattern: str) -> list[ChannelKey]:
    """The channels of ``channels`` the pattern matches (order kept). An object's name
    matching a pattern without a dot keeps all its channels (``arm`` keeps ``LeftArm.x``)."""
    return [key for key in channels if matches(pattern, channel_name(key))]


def hidden_after(flags: ChannelFlags, shown: Iterable[ChannelKey], chosen: Iterable[ChannelKey],
                 mode: HideMode) -> ChannelFlags:
    """``flags`` after a hide hotkey over the ``shown`` channels: ``selected`` hides the
    ``chosen`` ones (H), ``unselected`` hides the shown ones not chosen (Shift+H),
    ``reveal`` un-hides every channel (Alt+H). Solo and lock are kept. ``flags`` itself when
    nothing changes."""
    picked = frozenset(chosen)
    if mode == "reveal":
        hidden: frozenset[ChannelKey] = frozenset()
    elif mode == "selected":
        hidden = flags.hidden | picked
    elif mode == "unselected":
        hidden = flags.hidden | (frozenset(shown) - picked)
    else:
        raise ValueError(f"unknown hide mode {mode!r}")
    return flags if hidden == flags.hidden else replace(flags, hidden=hidden)
