"""Pre and post infinity as an edit: the channels' extrapolation mode (issue 26; Blender's Graph
Editor, Channel > Extrapolation Mode, Shift+E).

The choices are Blender's: **Constant Extrapolation** and **Linear Extrapolation** set both
sides; **Make Cyclic** repeats the keyed range both sides (Blender adds a Cycles modifier);
**Make Cyclic with Offset** repeats it with the value offset accumulated (the Cycles
modifier's Repeat with Offset: a walk walks on); **Clear Cyclic** turns the cyclic sides
back to constant (Blender removes the modifier) and leaves linear and constant sides alone.

The command acts on the channels of the selected keys, or every shown, unlocked channel when
no key is selected (the caller chooses), and on the translation channels of their objects
(a walking root's travel), one undo step. The modes: :mod:`engine.model.extrapolation`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from typing import Literal

from engine.edits.keys import EditResult
from engine.errors import EditError
from engine.model.extrapolation import CONSTANT_EXTRAPOLATION, CYCLE, CYCLE_OFFSET, LINEAR_EXTRAPOLATION
from engine.model.motion import ChannelKey, Motion

ExtrapolationCommand = Literal["constant", "linear", "make_cyclic", "make_cyclic_offset", "clear_cyclic"]
#: The menu, in order, with its labels (Blender's, and the offset variant).
EXTRAPOLATION_CHOICES: tuple[tuple[ExtrapolationCommand, str], ...] = (
    ("constant", "Constant Extrapolation"),
    ("linear", "Linear Extrapolation"),
    ("make_cyclic", "Make Cyclic"),
    ("make_cyclic_offset", "Make Cyclic with Offset"),
    ("clear_cyclic", "Clear Cyclic"),
)


def _applied(command: ExtrapolationCommand, side: int) -> int:
    if command == "constant":
        return CONSTANT_EXTRAPOLATION
    if command == "linear":
        return LINEAR_EXTRAPOLATION
    if command == "make_cyclic":
        return CYCLE
    if command == "make_cyclic_offset":
        return CYCLE_OFFSET
    return CONSTANT_EXTRAPOLATION if side in (CYCLE, CYCLE_OFFSET) else side  # clear cyclic


def set_extrapolation(motion: Motion, channels: Iterable[ChannelKey],
                      command: ExtrapolationCommand) -> EditResult:
    """The motion with ``command`` applied to ``channels`` and to their objects' translations.

    Parameters
    ----------
    motion
        The motion (not modified).
    channels
        Rotation channels of ``motion`` (the caller's obligation).
    command
        One of :data:`EXTRAPOLATION_CHOICES`' commands.

    Returns
    -------
    EditResult
        The same motion object when nothing changes (``count`` 0: channels changed);
        the selection is empty (the caller keeps its own).

    Raises
    ------
    EditError
        For an unknown command, or no channels.
    """
    if command not in dict(EXTRAPOLATION_CHOICES):
        raise EditError(f"unknown extrapolation command {command!r}; known: "
                        f"{', '.join(c for c, _ in EXTRAPOLATION_CHOICES)}")
    chosen = list(dict.fromkeys(channels))
    if not chosen:
        raise EditError("no channels: select keys or show curves first")
    objects = {obj for obj, _axis in chosen}
    new = motion
    changed = 0
    for key in chosen:
        channel = motion.rotations[key]
        wanted = (_applied(command, channel.extrapolation[0]), _applied(command, channel.extrapolation[1]))
        if wanted != channel.extrapolation:
            new = new.with_channel(key[0], key[1], channel.with_extrapolation(wanted))
            changed += 1
    moved = dict(motion.translations)
    for key, channel in motion.translations.items():
        wanted = (_applied(command, channel.extrapolation[0]), _applied(command, channel.extrapolation[1]))
        if key[0] in objects and wanted != channel.extrapolation:
            moved[key] = channel.with_extrapolation(wanted)
            changed += 1
    if moved != dict(motion.translations):
        new = replace(new, translations=moved)
    label = dict(EXTRAPOLATION_CHOICES)[command].lower()
    if not changed:
        return EditResult(motion, frozenset(), f"already {label}")
    word = "channel" if changed == 1 else "channels"
    return EditResult(new, frozenset(), f"{changed} {word}: {label}", changed)


__all__ = ["EXTRAPOLATION_CHOICES", "ExtrapolationCommand", "set_extrapolation"]
