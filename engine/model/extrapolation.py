"""Pre and post infinity: how a channel's curve goes on before its first key and after its last
(issue 26), as Blender's F-curve extrapolation and its Cycles modifier do.

Per channel, one mode for each side (:data:`EXTRAPOLATIONS`):

- ``constant`` (the default): the end key's value held (Blender's Constant Extrapolation);
- ``linear``: a straight line on with the curve's slope at its end key (Blender's Linear
  Extrapolation): the end interval's own slope for a linear interval, 0 for a constant
  one, PCHIP's end derivative for pchip, and for a Bézier end key its outer handle's
  direction (the first key's left handle, the last key's right handle, as Blender does;
  automatic end handles are then not flattened: they point along the end interval);
- ``cycle``: the keyed range repeated (Blender's Cycles modifier, mode Repeat Motion): the
  value at ``t`` is the value at ``t0 + (t - t0) mod (t1 - t0)``;
- ``cycle_offset``: repeated with each repetition offset by the range's change of value
  ``v1 - v0`` (Repeat with Offset): a walk's root keeps walking.

A channel with one key (no range) holds its value whatever the mode. Inside its keys a
channel is unchanged, except that a Bézier end key with automatic handles is flat only on a
constant side (Blender's rule). The emphasis works on the keyed range (its control points
are among the keys); the sampled curves, original and emphasised, are extended by the same
modes beyond their own keys (docs/method.md, "Pre and post infinity").
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.errors import KeyListError
from engine.types import FloatArray

ExtrapolationMode = Literal["constant", "linear", "cycle", "cycle_offset"]
#: Extrapolation codes: index into this tuple (0, constant, the default).
EXTRAPOLATIONS: tuple[ExtrapolationMode, ...] = ("constant", "linear", "cycle", "cycle_offset")
CONSTANT_EXTRAPOLATION, LINEAR_EXTRAPOLATION, CYCLE, CYCLE_OFFSET = 0, 1, 2, 3
#: A channel's (pre, post) codes.
Extrapolation = tuple[int, int]
NO_EXTRAPOLATION: Extrapolation = (0, 0)


def frozen_extrapolation(value: object) -> Extrapolation:
    """Validated ``(pre, post)`` codes from codes or mode names (None: constant both sides).

    Raises
    ------
    KeyListError
        If it is not two known modes.
    """
    if value is None:
        return NO_EXTRAPOLATION
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise KeyListError(f"extrapolation must be (pre, post), got {value!r}")
    out: list[int] = []
    for side in value:
        if isinstance(side, str):
            if side not in EXTRAPOLATIONS:
                raise KeyListError(f"unknown extrapolation {side!r}; known: {', '.join(EXTRAPOLATIONS)}")
            out.append(EXTRAPOLATIONS.index(side))
        elif isinstance(side, (int, np.integer)) and not isinstance(side, bool) \
                and 0 <= int(side) < len(EXTRAPOLATIONS):
            out.append(int(side))
        else:
            raise KeyListError(f"extrapolation codes must be 0..{len(EXTRAPOLATIONS) - 1}, got {side!r}")
    return (out[0], out[1])


def names(extrapolation: Extrapolation) -> tuple[ExtrapolationMode, ExtrapolationMode]:
    """The ``(pre, post)`` mode names."""
    return EXTRAPOLATIONS[extrapolation[0]], EXTRAPOLATIONS[extrapolation[1]]


def cycled(q: FloatArray, t0: FloatArray, t1: FloatArray, v0: FloatArray, v1: FloatArray,
           offset: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """Times outside ``[t0, t1]`` mapped into it by whole periods, and the value to add.

    Parameters
    ----------
    q, t0, t1, v0, v1
        One entry per value: the time and its channel's first and last key (``t1 > t0``).
    offset
        Per value, whether the repetitions are offset (``cycle_offset``).

    Returns
    -------
    tuple of numpy.ndarray
        ``(mapped, added)``: the time inside the range (``[t0, t1)`` before it, ``(t0, t1]``
        after it) and ``n (v1 - v0)`` for the ``n`` periods moved (0 where not offset).
    """
    period = t1 - t0
    # Before the keys, whole periods down to [t0, t1); after them, up to (t0, t1]: a time a
    # whole number of periods after the last key is the last key (Blender's Cycles modifier:
    # a cycle whose ends differ shows its last value there, not its first).
    n = np.where(q > t1, np.ceil((q - t1) / period), np.floor((q - t0) / period))
    mapped = q - n * period
    np.clip(mapped, t0, t1, out=mapped)
    added = np.where(offset, n * (v1 - v0), 0.0)
    return mapped, added


def handle_ends(extrapolation: npt.NDArray[np.int8]) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """How each channel's end keys' automatic handles are computed, as Blender's
    ``BKE_fcurve_handles_recalc`` does for the F-curve the add-on writes for these modes
    (docs/method.md §15, "Cyclic Bézier end handles").

    Parameters
    ----------
    extrapolation
        ``(channels, 2)`` pre and post codes.

    Returns
    -------
    tuple of numpy.ndarray
        ``(flat, cyclic)``: ``(channels, 2)`` whether the first and the last key is flat, and
        ``(channels,)`` whether the channel repeats on both sides (its end handles are then
        computed across the seam: :func:`engine.model.bezier.effective_handles`). With one
        side cyclic, Blender's F-curve extrapolation is the other side's mode and flattens
        both ends when it is constant; with no side cyclic each constant side's key is flat.
    """
    ext = np.asarray(extrapolation).reshape(-1, 2)
    repeats = (ext == CYCLE) | (ext == CYCLE_OFFSET)
    cyclic = repeats[:, 0] & repeats[:, 1]
    flat = ext == CONSTANT_EXTRAPOLATION
    one = repeats[:, 0] ^ repeats[:, 1]
    other_constant = np.where(repeats[:, 0], flat[:, 1], flat[:, 0])
    flat[one] = other_constant[one][:, None]
    flat[cyclic] = False
    return flat, np.asarray(cyclic, dtype=np.bool_)


__all__ = ["CONSTANT_EXTRAPOLATION", "CYCLE", "CYCLE_OFFSET", "EXTRAPOLATIONS", "LINEAR_EXTRAPOLATION",
           "NO_EXTRAPOLATION", "Extrapolation", "ExtrapolationMode", "cycled", "frozen_extrapolation",
           "handle_ends", "names"]
