"""Tween tools: the selected keys' values moved relative to their unselected neighbours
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
step of a slider: the studio plans a gesture once (:func:`plan_tween`: the selection grouped
by channel, every selected key's neighbours) with the motion as it was when the gesture
began, and each step is :meth:`TweenPlan.apply` (flat arrays over every channel at once).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.edits.channel_batch import with_rotations
from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef, Selection, by_channel
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion
from engine.types import FloatArray, IntArray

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


@dataclass(frozen=True, eq=False)
class TweenPlan:
    """What every step of a tween gesture reads, computed once per gesture
    (:func:`plan_tween`): the selected keys of every channel in flat arrays, with their
    neighbours' times and values. Plain data; :meth:`apply` makes a step."""

    #: The motion the gesture began with (never modified).
    motion: Motion
    #: The selection (valid references into ``motion``).
    selection: Selection
    #: The channels with selected keys, in :func:`engine.edits.selection.by_channel` order.
    keys: tuple[ChannelKey, ...]
    #: Per channel, its selected key indices (sorted).
    indices: tuple[IntArray, ...]
    #: Where each channel's selected keys start in the flat arrays (``len(keys) + 1`` entries).
    starts: IntArray
    #: Flat over the selected keys: value, time, neighbours' values and times (NaN where none).
    v0: FloatArray
    tk: FloatArray
    vp: FloatArray
    vn: FloatArray
    tp: FloatArray
    tn: FloatArray
    has_p: npt.NDArray[np.bool_]
    has_n: npt.NDArray[np.bool_]
    #: Flat: the mean of the channel's selected values (push without neighbours).
    mean: FloatArray

    def apply(self, tool: TweenTool, amount: float, overshoot: bool = False) -> EditResult:
        """:func:`tween_keys` of the plan's motion and selection (the same result, bit for bit).

        Raises
        ------
        EditError
            For an unknown tool or an amount that is not a finite number in -1..1 (any finite
            number with ``overshoot``).
        """
        _check(tool, amount, overshoot)
        new, ok = _new_values(self, tool, float(amount))
        changed_at = new != self.v0
        moved = np.add.reduceat(changed_at, self.starts[:-1]) if self.keys else np.zeros(0, dtype=np.intp)
        replaced: dict[ChannelKey, Channel] = {}
        for c, key in enumerate(self.keys):
            if not moved[c]:
                continue
            channel = self.motion.rotations[key]
            values = channel.values.copy()
            values[self.indices[c]] = new[self.starts[c]: self.starts[c + 1]]
            replaced[key] = Channel(channel.times, _frozen(values), channel.modes, channel.handles,
                                    channel.extrapolation)
        changed = int(moved.sum())
        left = int((~ok).sum())
        note = f"{left} key{'s' if left != 1 else ''} without a neighbour to go by left alone" if left else ""
        motion = with_rotations(self.motion, replaced) if changed else self.motion
        return EditResult(motion, self.selection, note, changed)


def plan_tween(motion: Motion, selected: Iterable[KeyRef]) -> TweenPlan:
    """The :class:`TweenPlan` of a gesture on ``selected`` keys of ``motion`` (valid references,
    the caller's obligation); ``plan.apply(tool, amount)`` is :func:`tween_keys`.

    Raises
    ------
    EditError
        When nothing is selected.
    """
    chosen = frozenset(selected)
    if not chosen:
        raise EditError("no keys selected")
    grouped = by_channel(chosen)
    keys = tuple(grouped)
    indices: list[IntArray] = []
    parts: dict[str, list[FloatArray]] = {name: [] for name in ("v0", "tk", "vp", "vn", "tp", "tn", "mean")}
    has_p: list[npt.NDArray[np.bool_]] = []
    has_n: list[npt.NDArray[np.bool_]] = []
    for key in keys:
        channel = motion.rotations[key]
        t, v = channel.times, channel.values
        mask = np.zeros(t.size, dtype=bool)
        sel = np.asarray(grouped[key], dtype=np.intp)
        mask[sel] = True
        prev_all, next_all = neighbours(mask)
        p, q = prev_all[sel], next_all[sel]
        hp, hn = p >= 0, q >= 0
        v0 = v[sel]
        indices.append(sel)
        has_p.append(hp)
        has_n.append(hn)
        parts["v0"].append(v0)
        parts["tk"].append(t[sel])
        parts["vp"].append(np.where(hp, v[np.maximum(p, 0)], np.nan))
        parts["vn"].append(np.where(hn, v[np.maximum(q, 0)], np.nan))
        parts["tp"].append(np.where(hp, t[np.maximum(p, 0)], np.nan))
        parts["tn"].append(np.where(hn, t[np.maximum(q, 0)], np.nan))
        parts["mean"].append(np.full(sel.size, float(v0.mean())))
    starts = np.zeros(len(keys) + 1, dtype=np.intp)
    np.cumsum([s.size for s in indices], out=starts[1:])
    flat = {name: np.concatenate(arrays) for name, arrays in parts.items()}
    return TweenPlan(motion, chosen, keys, tuple(indices), starts, flat["v0"], flat["tk"], flat["vp"],
                     flat["vn"], flat["tp"], flat["tn"], np.concatenate(has_p), np.concatenate(has_n),
                     flat["mean"])


def _new_values(plan: TweenPlan, tool: TweenTool,
                amount: float) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """The selected keys' new values (flat) and where a key had a neighbour to go by."""
    v0, tk, vp, vn, tp, tn = plan.v0, plan.tk, plan.vp, plan.vn, plan.tp, plan.tn
    has_p, has_n = plan.has_p, plan.has_n
    both = has_p & has_n
    # One neighbour only: it stands for both (tween, push); none: the tool's own rule.
    vp1 = np.where(has_p, vp, vn)
    vn1 = np.where(has_n, vn, vp)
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
        line = np.where(ok, line, plan.mean)
        ok = np.ones(v0.size, dtype=bool)
        new = line + (1.0 + amount) * (v0 - line)
    else:  # ease (the tool was checked)
        ok = both
        with np.errstate(invalid="ignore"):
            x = np.where(both, (tk - tp) / np.where(both, tn - tp, 1.0), 0.0)
        e = x**3 if amount < 0.0 else 1.0 - (1.0 - x) ** 3
        target = np.where(both, vp + e * (vn - vp), v0)
        new = np.where(ok, v0 + abs(amount) * (target - v0), v0)
    if amount == 0.0 and tool != "tween":
        ok = np.ones(v0.size, dtype=bool)  # nothing moves: no key is "left alone"
    return new, ok


def _check(tool: str, amount: float, overshoot: bool = False) -> None:
    if tool not in TOOL_NAMES:
        raise EditError(f"unknown tween tool {tool!r}; known: {', '.join(TOOL_NAMES)}")
    if overshoot and np.isfinite(amount):
        return
    if not (np.isfinite(amount) and -1.0 <= amount <= 1.0):
        raise EditError(f"a tween amount must be between -1 and 1 (-100 % and +100 %); "
                        f"{amount!r} is not taken")


def tween_keys(motion: Motion, selected: Iterable[KeyRef], tool: TweenTool, amount: float,
               overshoot: bool = False) -> EditResult:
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
        -1..1 (the slider's -100 % .. +100 %); any finite number with ``overshoot``.
    overshoot
        Blender's E in the modal tween: the formulas go on past -1..1 (tween beyond a
        neighbour, blend past it, push / pull and ease beyond their targets).

    Returns
    -------
    EditResult
        The new motion (the same object when no value changes), the selection kept, a note
        naming keys left alone, and the number of keys whose value changed.

    Raises
    ------
    EditError
        For an unknown tool, an amount that is not a finite number in -1..1, or no selection.

    Notes
    -----
    A gesture's steps share everything but the tool and the amount: it calls
    :func:`plan_tween` once and :meth:`TweenPlan.apply` per step (the same results).
    """
    _check(tool, amount, overshoot)
    return plan_tween(motion, selected).apply(tool, amount, overshoot)


def _frozen(values: FloatArray) -> FloatArray:
    values.setflags(write=False)
    return values


__all__ = ["TOOLS", "TOOL_NAMES", "TweenPlan", "TweenTool", "neighbours", "plan_tween", "tween_keys"]
