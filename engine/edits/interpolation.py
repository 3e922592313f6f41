"""Per-key interpolation as an edit: the selected keys' intervals become pchip, linear,
constant, Bézier (their handles kept: auto-clamped unless set), or follow the motion's
interpolant again (issues 12, 26).

A key's mode shapes the curve from that key to the next (:data:`~engine.model.curves.KEY_MODES`).
"""

from __future__ import annotations

from collections.abc import Iterable

from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef, by_channel
from engine.errors import EditError
from engine.model.curves import KEY_MODES, KeyMode
from engine.model.motion import Motion

#: What the editor offers, in menu order, with their labels.
CHOICES: tuple[tuple[KeyMode, str], ...] = (
    ("pchip", "Shape-preserving (pchip)"),
    ("linear", "Linear"),
    ("constant", "Constant"),
    ("bezier", "Bézier (auto-clamped handles)"),
    ("inherit", "Motion default"),
)


def set_interpolation(motion: Motion, selected: Iterable[KeyRef], mode: KeyMode) -> EditResult:
    """The motion with every selected key's interval set to ``mode``.

    Parameters
    ----------
    motion
        The motion (not modified).
    selected
        Valid key references into ``motion`` (the caller's obligation).
    mode
        One of :data:`~engine.model.curves.KEY_MODES`; ``"inherit"`` follows the motion's
        interpolant again.

    Returns
    -------
    EditResult
        The same motion object when no key changes (``count`` 0); the selection is kept.

    Raises
    ------
    EditError
        For an unknown mode, or when nothing is selected.
    """
    if mode not in KEY_MODES:
        raise EditError(f"unknown interpolation {mode!r}; known: {', '.join(KEY_MODES)}")
    chosen = frozenset(selected)
    if not chosen:
        raise EditError("no keys selected")
    code = KEY_MODES.index(mode)
    new = motion
    changed = 0
    for key, indices in by_channel(chosen).items():
        channel = motion.rotations[key]
        modes = channel.mode_codes()
        here = int((modes[indices] != code).sum())
        if here:
            modes[indices] = code
            new = new.with_channel(key[0], key[1], channel.with_modes(modes))
            changed += here
    if not changed:
        return EditResult(motion, chosen, f"already {mode}")
    word = "key" if changed == 1 else "keys"
    return EditResult(new, chosen, f"{changed} {word} {mode}", changed)


def modes_of(motion: Motion, selected: Iterable[KeyRef]) -> frozenset[KeyMode]:
    """The modes the selected keys have (for a menu's check marks)."""
    return frozenset(KEY_MODES[int(motion.rotations[key].mode_codes()[i])] for key, i in selected)
