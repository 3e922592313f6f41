"""Blender's other Key > Blend tools (Graph Editor slider operators; issue 26): the rules, without Qt.

The four tween tools (:mod:`engine.edits.tween`) go by each selected key's nearest unselected
neighbours. These go by Blender's *segments*: each run of consecutive selected keys of a
channel, with its *left* key L (the key before the run, or the run's first key when the run
starts the channel) and its *right* key R (the key after the run, or the run's last key when it
ends the channel), as ``find_fcurve_segments`` and ``fcurve_segment_start_get`` /
``fcurve_segment_end_get`` in Blender's ``keyframes_general.cc`` take them. Each tool moves the
values of the selected keys (never their times; a Bézier key's handles, stored relative to it,
move with it as Blender's ``BKE_fcurve_keyframe_move_value_with_handles`` moves them). With a
key's value ``v0`` at time ``t``, the run's keys ``v_1 .. v_m`` and the factor ``f``:

``blend_default`` (Blend to Default Value; slider 0 .. 1, from 0)
    ``v = v0 + f (d - v0)``, ``d`` = 0 degrees, a rotation's default (Blender reads the
    property's default; every rotation channel here has 0): 1 puts the keys at 0.
``blend_offset`` (Blend Offset; -1 .. 1, from 0)
    the run moves as a block: ``v = v0 + |f| delta`` with ``delta = v_R - v_m`` for ``f > 0``
    (towards the right key) and ``delta = v_L - v_1`` for ``f < 0``.
``blend_ease`` (Blend to Ease; -1 .. 1, from 0; no overshoot)
    with ``x = (t - t_L) / (t_R - t_L)`` and Blender's C-shaped ease (its ``s_curve``, slope 3):
    ``s(x) = 2 u^3 / (u^3 + (2 - u)^3) - 1`` with ``u = x + 1`` for ``f > 0`` (ease out: fast
    from L, slow into R) and ``s(x) = 2 x^3 / (x^3 + (2 - x)^3)`` for ``f < 0`` (ease in),
    ``v = v0 + |f| (v_L + s(x) (v_R - v_L) - v0)``.
``shear`` (Shear Keys; -1 .. 1, from 0; D flips the direction)
    ``v = v0 + f (v_R - v_L) x``, ``x = (t - t_L) / (t_R - t_L)`` from the left (the left key
    stays, the right end moves most) or ``(t_R - t) / (t_R - t_L)`` from the right.
``scale_average`` (Scale Average; 0 .. 2, from 1)
    ``v = a + f (v0 - a)``, ``a`` the mean of the run's values: 0 flattens the run onto its
    mean, 1 changes nothing, 2 doubles each key's distance from it.
``time_offset`` (Time Offset; -10 .. 10 frames, from 0)
    each key takes the channel's value ``offset`` frames later, the whole channel repeated with
    its change of value (first key ``t_0, v_0`` to last ``t_n, v_n``, period ``P = t_n - t_0``):
    with ``q = t + offset``, ``v = c(t_0 + (q - t_0) mod P) + (v_n - v_0) floor((q - t_0) / P)``,
    ``c`` the channel's curve at the gesture's start.
``match_slope`` (Match Slope; -1 .. 1, from 0; no overshoot)
    for ``f >= 0`` the line through R and the key after it (for ``f < 0``, L and the key before
    it): ``v = v0 + |f| (line(t) - v0)``; a run without that second key is left alone.
``gaussian_smooth`` (Gaussian Smooth; 0 .. 1, from 0; no overshoot)
    ``v = v0 + f (s - v0)``, ``s`` the key's value smoothed by the studio's Gaussian filter
    (:func:`engine.edits.filters.smooth_gaussian`) at :data:`GAUSSIAN_SIGMA` frames, Blender's
    default (sigma 0.33 of its 6-frame filter width): 1 is Smooth (Gaussian) at that sigma.
``butterworth_smooth`` (Butterworth Smooth; 0 .. 1, from 0; no overshoot)
    ``v = v0 + f (s - v0)``, ``s`` Blender's Butterworth-smoothed key at its defaults
    (:func:`engine.edits.butterworth_blend.butterworth_target`: 3 Hz, order 4, a sample a
    frame, blend in / out 1), computed once a gesture.
``ease_blender`` (Ease Keys; -1 .. 1, from 0; no overshoot; ``sharpness``, default 2)
    the run's keys placed on Blender's sigmoid from L to R
    (:func:`engine.edits.ease_blend.ease_run`), whatever their values: at 0 a symmetric S.

A run whose L and R share a time (every key of a one-key channel selected) is left alone by the
tools that divide by ``t_R - t_L``, as Blender skips it; the note says how many keys were left.
``blend_default`` and ``scale_average`` need no neighbours. The slider's range and whether the
tool takes an overshoot (Blender's E) are :data:`BLEND_TOOLS`' records.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from engine.edits.butterworth_blend import butterworth_target
from engine.edits.channel_batch import with_rotations
from engine.edits.ease_blend import SHARPNESS, ease_run
from engine.edits.filters import smooth_gaussian
from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef, by_channel, runs
from engine.errors import EditError
from engine.model.curves import Channel, Interpolant, PackedCurves
from engine.model.motion import ChannelKey, Motion
from engine.types import FloatArray

BlendTool = Literal["blend_default", "blend_offset", "blend_ease", "shear", "scale_average", "time_offset",
                    "match_slope", "gaussian_smooth", "butterworth_smooth", "ease_blender"]
ShearDirection = Literal["left", "right"]
#: A rotation channel's default value (Blender's property default for an Euler angle).
DEFAULT_VALUE = 0.0
#: Gaussian Smooth's sigma in frames: Blender's defaults, sigma 0.33 of a 6-frame filter width.
GAUSSIAN_SIGMA = 0.33 * 6.0


@dataclass(frozen=True)
class BlendToolSpec:
    """One tool's slider, as Blender's operator sets it: ``low`` .. ``high`` from ``start``,
    whether E may lift the bounds (``overshoot``) and whether the amount is a percentage of a
    factor (``percent``) or frames."""

    name: BlendTool
    label: str
    low: float
    high: float
    start: float
    overshoot: bool = True
    percent: bool = True


#: The tools in menu order (Blender's Key > Blend order, after the tween tools).
BLEND_TOOLS: tuple[BlendToolSpec, ...] = (
    BlendToolSpec("blend_offset", "Blend offset", -1.0, 1.0, 0.0),
    BlendToolSpec("blend_ease", "Blend to ease", -1.0, 1.0, 0.0, overshoot=False),
    BlendToolSpec("blend_default", "Blend to default value", 0.0, 1.0, 0.0),
    BlendToolSpec("match_slope", "Match slope", -1.0, 1.0, 0.0, overshoot=False),
    BlendToolSpec("shear", "Shear keys", -1.0, 1.0, 0.0),
    BlendToolSpec("scale_average", "Scale average", 0.0, 2.0, 1.0),
    BlendToolSpec("time_offset", "Time offset", -10.0, 10.0, 0.0, percent=False),
    BlendToolSpec("gaussian_smooth", "Gaussian smooth", 0.0, 1.0, 0.0, overshoot=False),
    BlendToolSpec("butterworth_smooth", "Butterworth smooth", 0.0, 1.0, 0.0, overshoot=False),
    BlendToolSpec("ease_blender", "Ease (Blender)", -1.0, 1.0, 0.0, overshoot=False),
)
#: The tools that blend towards a target computed once a gesture (:func:`smoothed_target`).
TARGET_TOOLS = ("gaussian_smooth", "butterworth_smooth")
SPECS: dict[str, BlendToolSpec] = {spec.name: spec for spec in BLEND_TOOLS}


def _check(tool: str, amount: float, overshoot: bool) -> BlendToolSpec:
    spec = SPECS.get(tool)
    if spec is None:
        raise EditError(f"unknown blend tool {tool!r}; known: {', '.join(SPECS)}")
    if not math.isfinite(amount):
        raise EditError(f"a {spec.label.lower()} amount must be a finite number; {amount!r} is not taken")
    if not (overshoot and spec.overshoot) and not spec.low <= amount <= spec.high:
        unit = "%" if spec.percent else " frames"
        scale = 100.0 if spec.percent else 1.0
        raise EditError(f"a {spec.label.lower()} amount must be between {spec.low * scale:g}{unit} and "
                        f"{spec.high * scale:g}{unit}"
                        f"{' (E allows an overshoot)' if spec.overshoot else ''}; {amount!r} is not taken")
    return spec


def _ease_curve(x: FloatArray, out_side: bool) -> FloatArray:
    """Blender's C-shaped ease (its ``s_curve`` with slope 3, width and height 2) over ``x`` in
    [0, 1]: 0 at 0 and 1 at 1; the S's upper half (``out_side``, fast start) or lower half."""
    u = np.clip(x + 1.0 if out_side else x, 0.0, 2.0)
    shape: FloatArray = 2.0 * u**3 / (u**3 + (2.0 - u) ** 3)
    return shape - 1.0 if out_side else shape


def _run_values(tool: BlendTool, channel: Channel, first: int, last: int, amount: float,
                direction: ShearDirection, method: Interpolant,
                sharpness: float = SHARPNESS) -> FloatArray | None:
    """The new values of keys ``first .. last`` (a run), None when the tool leaves it alone
    (``time_offset`` is :func:`_time_offset`, every channel at once)."""
    t, v = channel.times, channel.values
    n = t.size
    tk, v0 = t[first:last + 1], v[first:last + 1]
    left = first - 1 if first > 0 else first
    right = last + 1 if last + 1 < n else last
    t_l, v_l, t_r, v_r = float(t[left]), float(v[left]), float(t[right]), float(v[right])
    span = t_r - t_l
    if tool == "blend_default":
        return v0 + amount * (DEFAULT_VALUE - v0)
    if tool == "scale_average":
        mean = float(v0.mean())
        return mean + amount * (v0 - mean)
    if tool == "blend_offset":
        delta = v_r - float(v0[-1]) if amount > 0.0 else v_l - float(v0[0])
        return v0 + abs(amount) * delta
    if tool == "match_slope":
        if amount >= 0.0:
            if last + 2 > n - 1:  # no key beyond the right one
                return None
            t_ref, v_ref, t_far, v_far = t_r, v_r, float(t[last + 2]), float(v[last + 2])
        else:
            if first - 2 < 0:  # no key beyond the left one
                return None
            t_ref, v_ref, t_far, v_far = t_l, v_l, float(t[first - 2]), float(v[first - 2])
        if t_far == t_ref:
            return None
        line = v_ref + (tk - t_ref) * (v_far - v_ref) / (t_far - t_ref)
        return v0 + abs(amount) * (line - v0)
    if tool == "ease_blender":
        return ease_run(tk, t_l, v_l, t_r, v_r, amount, sharpness)
    if not span > 0.0:
        return None
    x = (tk - t_l) / span
    if tool == "blend_ease":
        base = v_l + _ease_curve(x, amount > 0.0) * (v_r - v_l)
        return v0 + abs(amount) * (base - v0)
    # shear (the tool was checked)
    along = x if direction == "left" else (t_r - tk) / span
    return v0 + amount * (v_r - v_l) * along


def _time_offset(motion: Motion, grouped: dict[ChannelKey, list[int]],
                 offset: float) -> dict[ChannelKey, FloatArray]:
    """``time_offset``'s new values of every channel's selected keys (in ``grouped``'s order),
    channels of one key (no period) left out: all the channels evaluated at once, at the union
    of the times they need (one packed evaluation; the same values as one channel's
    :meth:`~engine.model.curves.Channel.evaluate`, which is pointwise)."""
    keys = [key for key in grouped if motion.rotations[key].times[-1] > motion.rotations[key].times[0]]
    if not keys:
        return {}
    wrapped: list[FloatArray] = []
    added: list[FloatArray] = []
    for key in keys:
        channel = motion.rotations[key]
        t, v = channel.times, channel.values
        period = float(t[-1] - t[0])
        q = t[np.asarray(grouped[key], dtype=np.intp)] + offset
        turns = np.floor((q - t[0]) / period)
        wrapped.append(t[0] + np.mod(q - t[0], period))
        added.append(float(v[-1] - v[0]) * turns)
    times, at = np.unique(np.concatenate(wrapped), return_inverse=True)
    packed = PackedCurves.from_channels([motion.rotations[key] for key in keys])
    rows = packed.evaluate(times, motion.interpolant)
    out: dict[ChannelKey, FloatArray] = {}
    start = 0
    for row, (key, extra) in enumerate(zip(keys, added, strict=True)):
        size = extra.size
        out[key] = rows[row, at[start:start + size]] + extra
        start += size
    return out


def smoothed_target(motion: Motion, selected: Iterable[KeyRef],
                    tool: BlendTool = "gaussian_smooth") -> Motion:
    """What ``gaussian_smooth`` (or ``butterworth_smooth``) blends towards: ``motion`` with the
    selected keys smoothed at :data:`GAUSSIAN_SIGMA` (Blender's Butterworth defaults; a gesture
    computes it once and hands it to every step)."""
    if tool == "butterworth_smooth":
        return butterworth_target(motion, selected)
    return smooth_gaussian(motion, selected, GAUSSIAN_SIGMA).motion


def blend_keys(motion: Motion, selected: Iterable[KeyRef], tool: BlendTool, amount: float, *,
               direction: ShearDirection = "left", overshoot: bool = False,
               target: Motion | None = None, sharpness: float = SHARPNESS) -> EditResult:
    """The motion with the selected keys' values moved by ``tool`` at ``amount`` (the module
    docstring states each tool's formula).

    Parameters
    ----------
    motion
        The motion (not modified): in a live gesture, the motion at the gesture's start, so
        every step is computed from the same keys.
    selected
        Valid key references into ``motion`` (the caller's obligation), of editable channels.
    tool
        One of :data:`BLEND_TOOLS`' names.
    amount
        The factor (or, for ``time_offset``, frames), within the tool's ``low .. high`` unless
        ``overshoot`` is on and the tool takes it.
    direction
        ``shear`` only: from the ``left`` key (it stays) or the ``right``.
    overshoot
        Blender's E: the amount may leave the tool's range (tools that take it).
    target
        ``gaussian_smooth`` and ``butterworth_smooth`` only: :func:`smoothed_target` of
        ``motion``, ``selected`` and ``tool`` when the caller kept it (computed otherwise; the
        caller's obligation that it is that).
    sharpness
        ``ease_blender`` only: Blender's sharpness, positive (default 2).

    Returns
    -------
    EditResult
        The new motion (the same object when no value changes), the selection kept, a note
        naming the keys left alone, the number of keys whose value changed.

    Raises
    ------
    EditError
        For an unknown tool, an amount that is not finite or out of range, or no selection.
    """
    _check(tool, float(amount), overshoot)
    chosen = frozenset(selected)
    if not chosen:
        raise EditError("no keys selected")
    replaced: dict[ChannelKey, Channel] = {}
    changed = left_alone = 0
    grouped = by_channel(chosen)
    shifted = _time_offset(motion, grouped, float(amount)) if tool == "time_offset" else {}
    if tool in TARGET_TOOLS:
        smooth = smoothed_target(motion, chosen, tool) if target is None else target
        for key, indices in grouped.items():
            at = np.asarray(indices, dtype=np.intp)
            v0 = motion.rotations[key].values[at]
            shifted[key] = v0 + float(amount) * (smooth.rotations[key].values[at] - v0)
    for key, indices in grouped.items():
        channel = motion.rotations[key]
        values = channel.values.copy()
        for first, last in runs(indices):
            if tool in ("time_offset", *TARGET_TOOLS):
                new = shifted.get(key)
                if new is not None:
                    new = new[np.searchsorted(np.asarray(indices), first) + np.arange(last - first + 1)]
            else:
                new = _run_values(tool, channel, first, last, float(amount), direction, motion.interpolant,
                                  float(sharpness))
            if new is None:
                left_alone += last - first + 1
                continue
            values[first:last + 1] = new
        moved = int(np.count_nonzero(values != channel.values))
        if moved:
            values.setflags(write=False)
            replaced[key] = Channel(channel.times, values, channel.modes, channel.handles,
                                    channel.extrapolation)
            changed += moved
    note = (f"{left_alone} key{'s' if left_alone != 1 else ''} without the neighbours to go by left alone"
            if left_alone else "")
    if not changed:
        return EditResult(motion, chosen, note, 0)
    return EditResult(with_rotations(motion, replaced), chosen, note, changed)


__all__ = ["BLEND_TOOLS", "DEFAULT_VALUE", "GAUSSIAN_SIGMA", "SPECS", "BlendTool", "BlendToolSpec",
           "TARGET_TOOLS", "ShearDirection", "blend_keys", "runs", "smoothed_target"]
