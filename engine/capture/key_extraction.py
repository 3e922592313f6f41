"""From dense capture (a value on every frame) to sparse, editable keys.

The paper's key tests (start, stop, reversal) see noise on data keyed on every
frame, so dense channels are reduced to keys first. Four modes
(:func:`parse_keys_mode`):

``all``
    every frame is a key (the capture itself);
``every:N``
    frames 0, N, 2N, ... and the last frame;
``auto``
    the algorithm below, documented in ``docs/bvh.md``;
``poses`` or ``poses:D``
    whole-body key poses shared by every channel, at the motion's steps (from the
    contacts), the extremes of the body and of its limbs, and the ends of its holds
    (:mod:`engine.capture.key_poses`); the density ``D`` in
    [0, 1] runs from coarse (0) to fine (1), 0.5 by default.

``auto``, per channel, vectorised over all channels at once:

1. **Holds.** A frame lies in a hold when some window of ``hold_frames``
   consecutive frames containing it spans at most ``tolerance``. Each maximal run
   of such frames whose whole span is at most ``2 * tolerance`` is a hold: its
   first and last frames become keys, both set to the run's mid-range value, so the
   curve is flat there (error at most ``tolerance``) and the paper's test sees a
   stop at the hold's start and a start at its end.
2. **Reversals.** Every local extremum with a prominence of at least
   :data:`REVERSAL_PROMINENCE` (outside holds) becomes a key at its capture value,
   so turns are emphasised where the motion really reverses.
3. **Tolerance.** The first and last frames are keys. Then, until the PCHIP curve
   through the keys stays within ``tolerance`` of the capture on every frame: in
   every key interval where it does not, the frame of largest error becomes a key
   (all intervals of all channels in one numpy pass per round). This terminates:
   each round adds a key to every failing interval, and a curve keyed on every
   frame has no error.

Tolerances: :data:`ROTATION_TOLERANCE` degrees for rotations; translations use
:data:`TRANSLATION_TOLERANCE_FRACTION` of the skeleton's rest-pose extent.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.model.curves import Interpolant, PackedCurves
from engine.signal import find_peaks
from engine.types import BoolArray, FloatArray

#: Largest distance (degrees) between the interpolated keys and the capture in ``auto`` mode.
ROTATION_TOLERANCE = 0.5
#: Same for translations, as a fraction of the skeleton's rest-pose extent.
TRANSLATION_TOLERANCE_FRACTION = 0.002
#: An extremum is a reversal key when the curve swings at least this far (degrees) about it.
REVERSAL_PROMINENCE = 1.0
#: A hold must last at least this long (the BVH reader turns it into frames).
HOLD_SECONDS = 0.1
KEYS_MODES = ("auto", "all", "every:N", "poses", "poses:D")
#: The keys mode a capture is read with when none is given: whole-body key poses.
DEFAULT_CAPTURE_KEYS = "poses"
#: Key pose density when ``poses`` is given without one.
DEFAULT_POSE_DENSITY = 0.5


@dataclass(frozen=True)
class KeySpec:
    """A parsed keys mode: ``"auto"``, ``"all"``, ``"every"`` with ``step`` N >= 1, or
    ``"poses"`` with ``density`` in [0, 1] (0 coarse, 1 fine).

    ``str`` gives the form :func:`parse_keys_mode` reads back to an equal spec.
    """

    mode: Literal["auto", "all", "every", "poses"]
    step: int = 1
    density: float = DEFAULT_POSE_DENSITY

    def __post_init__(self) -> None:
        if not 0.0 <= self.density <= 1.0:
            raise EmphasisError(f"key pose density {self.density!r}: expected a number in [0, 1]")

    def __str__(self) -> str:
        if self.mode == "every":
            return f"every:{self.step}"
        if self.mode == "poses":
            # repr: the shortest text that reads back as the same float.
            return f"poses:{float(self.density)!r}"
        return self.mode


_KEYS_MODE_FORMS = "auto, all or every:N with N >= 1, or poses or poses:D with D a number in [0, 1]"


def parse_keys_mode(text: str) -> KeySpec:
    """Parse ``auto``, ``all``, ``every:N`` (N a whole number >= 1), ``poses`` or
    ``poses:D`` (D a number in [0, 1], 0 coarse ... 1 fine; ``poses`` is
    ``poses:0.5``).

    Raises
    ------
    EmphasisError
        Naming the accepted forms.
    """
    t = text.strip().lower()
    if t in ("auto", "all"):
        return KeySpec(t)  # type: ignore[arg-type]
    if t == "poses":
        return KeySpec("poses", density=DEFAULT_POSE_DENSITY)
    if t.startswith("every:"):
        n = t[len("every:"):]
        if n.isdigit() and int(n) >= 1:
            return KeySpec("every", int(n))
    if t.startswith("poses:"):
        try:
            d = float(t[len("poses:"):])
        except ValueError:
            d = float("nan")
        if 0.0 <= d <= 1.0:
            return KeySpec("poses", density=d)
    raise EmphasisError(f"keys mode {text!r}: expected {_KEYS_MODE_FORMS}")


def unwrap_degrees(values: npt.ArrayLike) -> FloatArray:
    """Unwrap angle series along the last axis: no jump larger than 180 degrees between frames.

    Returns a new array; the first value of each series is kept. The same numbers as
    ``np.unwrap(values, period=360.0, axis=-1)``, which runs only on the series that jump
    somewhere (most captures' channels never do: theirs are numpy's ``series + 0.0``).
    """
    v = np.asarray(values, dtype=np.float64)
    if v.shape[-1] < 2:
        return v.copy()
    rows = v.reshape(-1, v.shape[-1])
    # np.unwrap corrects only where a step is not below half a turn (NaN steps included).
    jumps = (~(np.abs(np.diff(rows, axis=-1)) < 180.0)).any(axis=-1)
    out = rows.copy()
    out[:, 1:] += 0.0  # np.unwrap's zero correction: -0.0 becomes 0.0 as there
    if jumps.any():
        out[jumps] = np.unwrap(rows[jumps], period=360.0, axis=-1)
    return out.reshape(v.shape)


def pack_keys(frames: FloatArray, mask: BoolArray, key_values: FloatArray) -> PackedCurves:
    """:class:`PackedCurves` of the keys where ``mask`` ``(C, F)`` is set: times ``frames[f]``,
    values ``key_values[c, f]``, channel by channel; ``frames`` ``(F,)`` and ``key_values``
    ``(C, F)`` must match ``mask``."""
    rows, cols = np.nonzero(mask)
    offsets = np.zeros(mask.shape[0] + 1, dtype=np.intp)
    np.cumsum(mask.sum(axis=1), out=offsets[1:])
    return PackedCurves(frames[cols].astype(np.float64), key_values[rows, cols], offsets)


def _holds(values: FloatArray, tolerance: FloatArray, hold_frames: int) -> tuple[BoolArray, FloatArray]:
    """Hold frames ``(C, F)`` and the flattened key values (the run's mid-range inside holds)."""
    c, f = values.shape
    key_values = values.copy()
    in_hold = np.zeros((c, f), dtype=bool)
    w = hold_frames
    if f < w or w < 2:
        return in_hold, key_values
    # Window i covers frames [i, i + w); a frame is covered when a window through it is good.
    windows = np.lib.stride_tricks.sliding_window_view(values, w, axis=1)
    good = (windows.max(axis=-1) - windows.min(axis=-1)) <= tolerance[:, None]
    running = np.zeros((c, f - w + 2))
    np.cumsum(good, axis=1, out=running[:, 1:])
    idx = np.arange(f)
    covered = running[:, np.minimum(idx, f - w) + 1] - running[:, np.maximum(idx - w + 1, 0)] > 0
    if not covered.any():
        return in_hold, key_values
    # Runs of covered frames, as (channel, start, end) over the flattened array.
    padded = np.zeros((c, f + 2), dtype=np.int8)
    padded[:, 1:-1] = covered
    edges = np.diff(padded, axis=1)
    rs, cs = np.nonzero(edges == 1)
    re_, ce = np.nonzero(edges == -1)
    # Both come out row-major, so run k starts at cs[k] and ends before ce[k], in channel rs[k].
    flat = values.reshape(-1)
    begin = rs * f + cs
    end = re_ * f + ce
    bounds = np.empty(2 * begin.size, dtype=np.intp)
    bounds[0::2] = begin
    bounds[1::2] = end
    bounds_ok = bounds[bounds < flat.size]
    run_max = np.maximum.reduceat(flat, bounds_ok)[0::2][: begin.size]
    run_min = np.minimum.reduceat(flat, bounds_ok)[0::2][: begin.size]
    accept = (run_max - run_min) <= 2.0 * tolerance[rs]
    mid = (run_max + run_min) / 2.0
    for k in np.flatnonzero(accept):
        r, a, b = rs[k], cs[k], ce[k]
        in_hold[r, a:b] = True
        key_values[r, a:b] = mid[k]
    return in_hold, key_values


def _reversals(values: FloatArray, exclude: BoolArray, prominence: FloatArray) -> BoolArray:
    out = np.zeros(values.shape, dtype=bool)
    for c in range(values.shape[0]):
        for sign in (1.0, -1.0):
            peaks, _ = find_peaks(sign * values[c], float(prominence[c]))
            out[c, peaks] = True
    out &= ~exclude
    return out


def extract_keys(
    frames: npt.ArrayLike,
    values: npt.ArrayLike,
    spec: KeySpec,
    tolerance: npt.ArrayLike = ROTATION_TOLERANCE,
    hold_frames: int = 12,
    interpolant: Interpolant = "pchip",
    reversal_prominence: npt.ArrayLike = REVERSAL_PROMINENCE,
) -> PackedCurves:
    """Keys for dense channels.

    Parameters
    ----------
    frames
        ``(F,)`` strictly increasing frame numbers (the caller's obligation).
    values
        ``(C, F)`` dense values, one channel per row (rotations already unwrapped).
    spec
        The mode (:func:`parse_keys_mode`).
    tolerance
        Scalar or ``(C,)``: the largest allowed distance between the interpolated
        keys and the capture (``auto`` only).
    hold_frames
        Frames a window must span to count as a hold (``auto`` only; the BVH reader
        uses :data:`HOLD_SECONDS` worth).
    interpolant
        The interpolant the keys will be evaluated with.
    reversal_prominence
        Scalar or ``(C,)``; see :data:`REVERSAL_PROMINENCE` (the BVH reader uses twice
        the translation tolerance for translation channels).

    Returns
    -------
    PackedCurves
        One channel per row of ``values``, keys at frame numbers from ``frames``.
    """
    t = np.asarray(frames, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1, t.size)
    c, f = v.shape
    tol = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), (c,)).copy()
    mask = np.zeros((c, f), dtype=bool)
    if f == 0:
        raise EmphasisError("no frames to extract keys from")
    if spec.mode == "all":
        mask[:] = True
        return pack_keys(t, mask, v)
    if spec.mode == "every":
        mask[:, :: spec.step] = True
        mask[:, -1] = True
        return pack_keys(t, mask, v)
    in_hold, key_values = _holds(v, tol, hold_frames)
    # Hold ends: the first and last frame of every hold run.
    edge = np.zeros((c, f + 2), dtype=np.int8)
    edge[:, 1:-1] = in_hold
    d = np.diff(edge, axis=1)
    mask |= d[:, :-1] == 1  # run starts
    mask |= d[:, 1:] == -1  # run ends
    prominence = np.broadcast_to(np.asarray(reversal_prominence, dtype=np.float64), (c,))
    mask |= _reversals(v, in_hold, prominence)
    mask[:, 0] = True
    mask[:, -1] = True
    return _refine(t, v, key_values, mask, tol, interpolant)


def _refine(t: FloatArray, v: FloatArray, key_values: FloatArray, mask: BoolArray,
            tol: FloatArray, interpolant: Interpolant) -> PackedCurves:
    """Insert keys at the worst frame of every failing interval until all are within ``tol``."""
    c, f = v.shape
    active = np.arange(c)
    for _ in range(f + 1):
        packed = pack_keys(t, mask[active], key_values[active])
        err = np.abs(packed.evaluate(t, interpolant) - v[active])
        bad_rows = np.flatnonzero((err > tol[active, None]).any(axis=1))
        if bad_rows.size == 0:
            break
        rows = active[bad_rows]
        e = err[bad_rows]
        m = mask[rows]
        # Interval id of every frame: keys start intervals; ids run on across channels.
        ids = np.cumsum(m, axis=1) - 1 + (np.cumsum(m.sum(axis=1)) - m.sum(axis=1))[:, None]
        flat_ids = ids.reshape(-1)
        flat_err = e.reshape(-1)
        starts = np.flatnonzero(np.diff(flat_ids, prepend=-1))
        group_max = np.maximum.reduceat(flat_err, starts)
        lengths = np.diff(np.append(starts, flat_ids.size))
        per_frame_max = np.repeat(group_max, lengths)
        limit = np.repeat(tol[rows], f)
        worst = (flat_err == per_frame_max) & (flat_err > limit)
        cand = np.flatnonzero(worst)
        _, first = np.unique(flat_ids[cand], return_index=True)
        chosen = cand[first]
        rr, cc = np.divmod(chosen, f)
        mask[rows[rr], cc] = True
        key_values[rows[rr], cc] = v[rows[rr], cc]
        active = rows
    return pack_keys(t, mask, key_values)


def max_error(frames: npt.ArrayLike, values: npt.ArrayLike, keys: PackedCurves,
              interpolant: Interpolant = "pchip") -> FloatArray:
    """The largest distance between each channel's interpolated keys and its dense values.

    Parameters
    ----------
    frames
        ``(F,)`` frame times of the dense values.
    values
        ``(C, F)`` dense values, one row per channel of ``keys`` (not modified).
    keys
        The keys of the ``C`` channels.
    interpolant
        How the keys are interpolated (as in :mod:`engine.model.curves`).

    Returns
    -------
    ndarray
        ``(C,)`` maximum absolute error per channel.
    """
    t = np.asarray(frames, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1, t.size)
    return np.asarray(np.abs(keys.evaluate(t, interpolant) - v).max(axis=1, initial=0.0))
