"""The rule as it was before it was planned and flattened (the reference for
tests/engine/edits/test_planned_rules.py; not used by the studio).

Tween tools: the selected keys' values moved relative to their unselected neighbours
(as AnimBot, AnimAide and tweenMachine do; issue 26).

Each selected key has a *previous* neighbour P = (t_p, v_p), the nearest unselected key
before it on its channel, and a *next* neighbour N = (t_n, v_n), the nearest unselected
key after it (a run of selected keys shares its two neighbours). Every tool takes an
``amount`` in -1..1 (the studio's slider, -100 % .. +100 %) and moves each selected key's
value ``v0`` (never its time) to ``v``:

``tween``
    ``v = v_p + f * (v_n - v_p)`` with ``f = (amount + 1) / 2``: -100 % is the previous
    key's value, 0 the middle, +100 % the next key's (tweenMachine's breakdown). Every key of
    a run gets the same value.
``blend``
    Blend to neighbour: ``v = v0 + |amount| * (v_q - v0)``, ``q`` the previous key for a
    negative amount and the next for a positive one (0 changes nothing).
``push``
    Push/pull from the straight line between the neighbours: with
    ``L(t) = v_p + (t - t_p) / (t_n - t_p) * (v_n - v_p)`` at the key's time ``t``,
    ``v = L(t) + (1 + amount) * (v0 - L(t))``: -100 % puts the keys on the line, 0 changes
    nothing, +100 % doubles their distance from it.
``ease``
    Ease towards one neighbour: with ``x = (t - t_p) / (t_n - t_p)`` and the ease curve
    ``e(x) = x**3`` for a negative amount (slow out of the previous key: the keys bunch near
    it) or ``e(x) = 1 - (1 - x)**3`` for a positive one (near the next key),
    ``v = v0 + |amount| * (v_p + e(x) * (v_n - v_p) - v0)``: 0 changes nothing, +-100 %
    puts the keys on the ease curve.

Edges: a run without a previous (next) key uses the other neighbour for both in ``tween``
and as a flat line ``L = v_q`` in ``push``; ``blend`` leaves it alone in the missing
direction and ``ease`` leaves it alone. A channel whose keys are all selected has no
neighbours: ``push`` scales it about the mean of its values, the other tools leave it alone
(the note says how many keys were left).

The functions are pure (the motion is not modified) and cheap enough to be called on every
step of a slider: the studio calls them with the motion as it was when the gesture began.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Literal

import numpy as np

from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion
from engine.types import FloatArray, IntArray


def by_channel(selected: Iterable[KeyRef]) -> dict[ChannelKey, list[int]]:
    """engine.edits.selection.by_channel as it was (sorting every reference)."""
    out: dict[ChannelKey, list[int]] = {}
    for key, index in sorted(selected):
        out.setdefault(key, []).append(int(index))
    return out

TweenTool = Literal["tween", "blend", "push", "ease"]
#: The tools in menu order, with their labels.
TOOLS: tuple[tuple[TweenTool, str], ...] = (
    ("tween", "Tween between neighbours"),
    ("blend", "Blend to neighbour"),
    ("push", "Push / pull from the line"),
    ("ease", "Ease in / out"),
)
TOOL_NAMES: tuple[TweenTool, ...] = tuple(name for name, _label in TOOLS)


def neighbours(selected_mask: np.ndarray) -> tuple[IntArray, IntArray]:
    """For every key of a channel, the index of the nearest unselected key before it and
    after it (``-1`` where there is none).

    Parameters
    ----------
    selected_mask
        ``(n,)`` booleans: True where the key is selected.

    Returns
    -------
    tuple of ndarray
        ``(previous, next)``, each ``(n,)`` integer indices (for an unselected key, itself
        is not counted: its previous is the unselected key before it).
    """
    n = selected_mask.size
    index = np.arange(n)
    free = np.where(~selected_mask, index, -1)
    prev = np.empty(n, dtype=np.intp)
    prev[0] = -1
    if n > 1:
        prev[1:] = np.maximum.accumulate(free)[:-1]
    free_next = np.where(~selected_mask, index, n)
    nxt = np.empty(n, dtype=np.intp)
    nxt[-1] = n
    if n > 1:
        nxt[:-1] = np.minimum.accumulate(free_next[::-1])[::-1][1:]
    nxt[nxt == n] = -1
    return prev, nxt


def _channel_values(tool: TweenTool, channel: Channel, indices: list[int],
                    amount: float) -> tuple[FloatArray, int]:
    """The channel's key values after ``tool`` on keys ``indices``, and how many keys were left
    alone (no neighbour to go by)."""
    t, v = channel.times, channel.values
    mask = np.zeros(t.size, dtype=bool)
    mask[indices] = True
    prev_all, next_all = neighbours(mask)
    sel = np.asarray(indices, dtype=np.intp)
    p, q = prev_all[sel], next_all[sel]
    has_p, has_n = p >= 0, q >= 0
    v0 = v[sel]
    tk = t[sel]
    vp = np.where(has_p, v[np.maximum(p, 0)], np.nan)
    vn = np.where(has_n, v[np.maximum(q, 0)], np.nan)
    tp = np.where(has_p, t[np.maximum(p, 0)], np.nan)
    tn = np.where(has_n, t[np.maximum(q, 0)], np.nan)
    both = has_p & has_n
    # One neighbour only: it stands for both (tween, push); none: the tool's own rule.
    vp1 = np.where(has_p, vp, vn)
    vn1 = np.where(has_n, vn, vp)
    new = v0.copy()
    if tool == "tween":
        f = (amount + 1.0) / 2.0
        ok = has_p | has_n
        new = np.where(ok, vp1 + f * (vn1 - vp1), v0)
    elif tool == "blend":
        target, ok = (vp, has_p) if amount < 0.0 else (vn, has_n)
        new = np.where(ok, v0 + abs(amount) * (np.where(ok, target, 0.0) - v0), v0)
    elif tool == "push":
        with np.errstate(invalid="ignore"):
            x = np.where(both, (tk - tp) / np.where(both, tn - tp, 1.0), 0.0)
        line = np.where(both, vp1 + x * (vn1 - vp1), vp1)
        ok = has_p | has_n
        line = np.where(ok, line, float(v0.mean()))
        ok = np.ones(sel.size, dtype=bool)
        new = line + (1.0 + amount) * (v0 - line)
    elif tool == "ease":
        ok = both
        with np.errstate(invalid="ignore"):
            x = np.where(both, (tk - tp) / np.where(both, tn - tp, 1.0), 0.0)
        e = x**3 if amount < 0.0 else 1.0 - (1.0 - x) ** 3
        target = np.where(both, vp + e * (vn - vp), v0)
        new = np.where(ok, v0 + abs(amount) * (target - v0), v0)
    else:
        raise EditError(f"unknown tween tool {tool!r}; known: {', '.join(TOOL_NAMES)}")
    if amount == 0.0 and tool != "tween":
        ok = np.ones(sel.size, dtype=bool)  # nothing moves: no key is "left alone"
    out = v.copy()
    out[sel] = new
    return out, int((~ok).sum())


def tween_keys(motion: Motion, selected: Iterable[KeyRef], tool: TweenTool, amount: float) -> EditResult:
    """The motion with the selected keys' values moved by ``tool`` at ``amount`` (the module
    docstring states each tool's formula).

    Parameters
    ----------
    motion
        The motion (not modified): in a live gesture, the motion as it was when the gesture
        began, so that every step is computed from the same keys.
    selected
        Valid key references into ``motion`` (the caller's obligation), of editable channels.
    tool
        One of :data:`TOOL_NAMES`.
    amount
        -1..1 (the slider's -100 % .. +100 %).

    Returns
    -------
    EditResult
        The new motion (the same object when no value changes), the selection kept, a note
        naming keys left alone, and the number of keys whose value changed.

    Raises
    ------
    EditError
        For an unknown tool, an amount that is not a finite number in -1..1, or no selection.
    """
    if tool not in TOOL_NAMES:
        raise EditError(f"unknown tween tool {tool!r}; known: {', '.join(TOOL_NAMES)}")
    if not (np.isfinite(amount) and -1.0 <= amount <= 1.0):
        raise EditError(f"a tween amount must be between -1 and 1 (-100 % and +100 %); "
                        f"{amount!r} is not taken")
    chosen = frozenset(selected)
    if not chosen:
        raise EditError("no keys selected")
    new = motion
    changed = 0
    left = 0
    for key, indices in by_channel(chosen).items():
        channel = motion.rotations[key]
        values, alone = _channel_values(tool, channel, indices, float(amount))
        left += alone
        moved = int(np.count_nonzero(values != channel.values))
        if moved:
            new = new.with_channel(key[0], key[1], Channel(channel.times, _frozen(values), channel.modes,
                                                           channel.handles, channel.extrapolation))
            changed += moved
    note = f"{left} key{'s' if left != 1 else ''} without a neighbour to go by left alone" if left else ""
    return EditResult(new if changed else motion, chosen, note, changed)


def _frozen(values: FloatArray) -> FloatArray:
    values.setflags(write=False)
    return values


__all__ = ["TOOLS", "TOOL_NAMES", "TweenTool", "neighbours", "tween_keys"]
