"""Bézier keys: handle types recomputed and intervals evaluated as Blender's F-curves do.

A Bézier interval runs from key ``g`` to key ``g + 1`` as the cubic Bézier curve in
(time, value) through the key, its right handle, the next key's left handle and the next
key. Each key has two handles with a type per side (:data:`HANDLE_TYPES`); the automatic
types are recomputed from the neighbouring keys whenever the curve is evaluated, so a key
moved by an edit or by the emphasis carries its handles along (they are stored relative
to their key) and automatic handles follow their neighbours. The rules are Blender's
(F-curves with ``auto_smoothing`` none and constant extrapolation; docs/method.md §13):

- *auto*: both handles along ``a / |a|_t + b / |b|_t`` (``a``, ``b`` the vectors from the
  previous key and to the next one, ``|.|_t`` their time extents), each side's time
  length its neighbour interval over 2.5614, the neighbour distances capped at five
  times each other first;
- *auto-clamped*: as auto, then flat at a local extreme (or beside an equal key), and
  otherwise never beyond the neighbour's value (the other handle turned to keep the
  tangent);
- *vector*: one third of the way toward the neighbour;
- *aligned*: opposite the other handle, keeping its own length; when both sides are
  aligned the right handle follows the left;
- *free*: as given.

A channel's first and last key with automatic handles on both sides are flat (the curve
holds its end values outside its keys; on a side with another extrapolation,
:mod:`engine.model.extrapolation`, they follow the mirror rule instead, and on a channel
cyclic on both sides they are computed across the seam, :func:`_cycle_neighbours`), every handle's
time stays on its own side of its key, and at evaluation a handle longer in time than its
interval is scaled down toward its key (Blender's ``BKE_fcurve_correct_bezpart``), so the
time cubic is monotone and is solved for the curve parameter, then the value cubic is evaluated there.

Handle arrays are ``(K, 6)`` float64, one row per key: :data:`LEFT_DT`, :data:`LEFT_DV`,
:data:`RIGHT_DT`, :data:`RIGHT_DV` (the handles relative to their key; only the free and
aligned sides' are read) and :data:`LEFT_TYPE`, :data:`RIGHT_TYPE` (codes into
:data:`HANDLE_TYPES`). A row of zeros is two auto-clamped handles, the default.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.errors import KeyListError
from engine.types import FloatArray, IntArray

HandleType = Literal["auto_clamped", "auto", "vector", "aligned", "free"]
#: Handle type codes: index into this tuple (0, auto-clamped, is the default: Blender's too).
HANDLE_TYPES: tuple[HandleType, ...] = ("auto_clamped", "auto", "vector", "aligned", "free")
AUTO_CLAMPED, AUTO, VECTOR, ALIGNED, FREE = 0, 1, 2, 3, 4
#: Columns of a handle array.
LEFT_DT, LEFT_DV, RIGHT_DT, RIGHT_DV, LEFT_TYPE, RIGHT_TYPE = 0, 1, 2, 3, 4, 5
HANDLE_COLUMNS = 6
#: Blender's auto-handle factor: a handle's time length is its interval over this.
AUTO_FACTOR = 2.5614
#: Blender caps each neighbour distance at this many times the other before the auto rule.
AUTO_RATIO_CAP = 5.0
#: Below this length a handle gives no direction to align the other to (Blender's 1e-5).
_ALIGN_EPS = 1e-5
#: The parameter solve stops per value when the time residual is below this (in units of
#: the interval) or after :data:`_MAX_STEPS` steps; both per value, so a value's bits never
#: depend on the other values evaluated with it.
_SOLVE_TOLERANCE = 1e-15
_MAX_STEPS = 64


def _is_auto(code: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
    return np.asarray(code <= AUTO, dtype=np.bool_)


def frozen_handles(handles: npt.ArrayLike | None, times: FloatArray) -> FloatArray | None:
    """Validated, read-only handle rows for keys at ``times`` (a new array), or None.

    The automatic sides' offsets are zeroed (they are recomputed: two channels with the
    same keys and types are equal) and every free or aligned handle's time is kept on its
    own side of its key (Blender clamps them so).

    Raises
    ------
    KeyListError
        If the array is not ``(len(times), 6)``, holds NaN or infinity, or a type code
        is not one of :data:`HANDLE_TYPES`'.
    """
    if handles is None:
        return None
    h = np.array(handles, dtype=np.float64)
    if h.ndim != 2 or h.shape != (times.size, HANDLE_COLUMNS):
        raise KeyListError(f"{times.size} keys but handle rows of shape {h.shape}; expected "
                           f"({times.size}, {HANDLE_COLUMNS})")
    if not np.all(np.isfinite(h)):
        raise KeyListError("handle times and values must be finite numbers")
    types = h[:, LEFT_TYPE:]
    if np.any((types != np.round(types)) | (types < 0) | (types >= len(HANDLE_TYPES))):
        raise KeyListError(f"handle type codes must be 0..{len(HANDLE_TYPES) - 1}")
    h[_is_auto(h[:, LEFT_TYPE]) | (h[:, LEFT_TYPE] == VECTOR), LEFT_DT:LEFT_DV + 1] = 0.0
    h[_is_auto(h[:, RIGHT_TYPE]) | (h[:, RIGHT_TYPE] == VECTOR), RIGHT_DT:RIGHT_DV + 1] = 0.0
    np.minimum(h[:, LEFT_DT], 0.0, out=h[:, LEFT_DT])
    np.maximum(h[:, RIGHT_DT], 0.0, out=h[:, RIGHT_DT])
    h += 0.0  # no negative zeros: equal handles hash alike
    h.setflags(write=False)
    return h


def handle_rows(left: npt.ArrayLike, right: npt.ArrayLike, left_types: npt.ArrayLike,
                right_types: npt.ArrayLike, times: npt.ArrayLike, values: npt.ArrayLike) -> FloatArray:
    """Handle rows from absolute handle points (``(n, 2)`` arrays of time, value) and type
    codes (``(n,)`` each), for keys at ``times``, ``values`` (not validated: see
    :func:`frozen_handles`)."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    lp = np.asarray(left, dtype=np.float64).reshape(-1, 2)
    rp = np.asarray(right, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([lp[:, 0] - t, lp[:, 1] - v, rp[:, 0] - t, rp[:, 1] - v,
                            np.asarray(left_types, dtype=np.float64).reshape(-1),
                            np.asarray(right_types, dtype=np.float64).reshape(-1)])


def effective_handles(times: FloatArray, values: FloatArray, offsets: IntArray,
                      handles: FloatArray | None,
                      flat_ends: npt.NDArray[np.bool_] | None = None,
                      cyclic: npt.NDArray[np.bool_] | None = None) -> FloatArray:
    """Every key's handles as Blender recomputes them, absolute: ``(K, 4)`` columns left
    time, left value, right time, right value.

    Parameters
    ----------
    times, values, offsets
        Packed keys (channel ``c`` owns ``offsets[c]:offsets[c + 1]``; times strictly
        increasing within a channel).
    handles
        ``(K, 6)`` rows (module docstring), or None: every handle auto-clamped.
    flat_ends
        ``(channels, 2)``: whether each channel's first and last key's automatic handles
        are flat (a constant pre and post extrapolation, :mod:`engine.model.extrapolation`);
        None: both, everywhere.
    cyclic
        ``(channels,)``: whether each channel repeats on both sides (cycle or cycle with
        offset, :func:`engine.model.extrapolation.handle_ends`); None: none does. A cyclic
        channel whose first and last key are automatic on both sides has them computed as
        if the curve went on through the cycle (Blender's cycle-aware handles,
        :func:`_cycle_neighbours`), ``flat_ends`` unused for it.

    Returns
    -------
    numpy.ndarray
        A new array. Only the handles of keys of channels with two keys or more are
        meaningful (a single key has no interval).
    """
    return np.column_stack(handle_columns(times, values, offsets, handles, flat_ends, cyclic))


def handle_columns(times: FloatArray, values: FloatArray, offsets: IntArray, handles: FloatArray | None,
                   flat_ends: npt.NDArray[np.bool_] | None = None,
                   cyclic: npt.NDArray[np.bool_] | None = None,
                   ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`effective_handles` as four contiguous columns (left time, left value, right time,
    right value; the same bits), for callers that read them apart (the sampler's setup)."""
    t, v = times, values
    k = t.size
    if k == 0:
        return np.empty(0), np.empty(0), np.empty(0), np.empty(0)
    plain = handles is None  # every handle auto-clamped
    h = np.zeros((k, HANDLE_COLUMNS)) if handles is None else handles
    left_type, right_type = h[:, LEFT_TYPE], h[:, RIGHT_TYPE]
    if plain:
        lt = lv = rt = rv = t  # placeholders: every side is automatic, set below
    else:
        lt, lv = t + h[:, LEFT_DT], v + h[:, LEFT_DV]
        rt, rv = t + h[:, RIGHT_DT], v + h[:, RIGHT_DV]
    first, last = offsets[:-1], offsets[1:] - 1
    has_prev = np.ones(k, dtype=bool)
    has_prev[first] = False
    has_next = np.ones(k, dtype=bool)
    has_next[last] = False
    # Neighbours, mirrored through the key at a channel's ends (Blender's rule); a single
    # key mirrors itself (its handles are never used).
    prev_t, prev_v = np.empty(k), np.empty(k)
    next_t, next_v = np.empty(k), np.empty(k)
    prev_t[0], prev_v[0], next_t[-1], next_v[-1] = t[0], v[0], t[-1], v[-1]
    prev_t[1:], prev_v[1:] = t[:-1], v[:-1]
    next_t[:-1], next_v[:-1] = t[1:], v[1:]
    prev_t[first], prev_v[first] = 2.0 * t[first] - next_t[first], 2.0 * v[first] - next_v[first]
    next_t[last], next_v[last] = 2.0 * t[last] - prev_t[last], 2.0 * v[last] - prev_v[last]
    single = first == last
    any_single = bool(single.any())
    if any_single:
        prev_t[first[single]], prev_v[first[single]] = t[first[single]], v[first[single]]
        next_t[last[single]], next_v[last[single]] = t[last[single]], v[last[single]]
    cycle_first = cycle_last = None
    if cyclic is not None and cyclic.any():
        cycle_first, cycle_last = _cycle_neighbours(t, v, first, last, h, cyclic,
                                                    (prev_t, prev_v, next_t, next_v))
        has_prev[cycle_first] = True
        has_next[cycle_last] = True
    a_t, a_v = t - prev_t, v - prev_v
    b_t, b_v = next_t - t, next_v - v
    # Times increase strictly: only a single key (its own neighbour) or, to be safe, a seam's
    # shifted neighbour can be no time away.
    guard = any_single or cycle_first is not None
    len_a = np.where(a_t == 0.0, 1.0, a_t) if guard else a_t
    len_b = np.where(b_t == 0.0, 1.0, b_t) if guard else b_t

    auto_left, auto_right = (None, None) if plain else (_is_auto(left_type), _is_auto(right_type))
    if plain or bool(auto_left.any()) or bool(auto_right.any()):  # type: ignore[union-attr]
        neighbours = (prev_v, next_v, a_t, a_v, b_t, b_v, len_a, len_b)
        lt, lv, rt, rv = _auto_columns(None if plain else (lt, lv, rt, rv), t, v,
                                       None if plain else left_type, None if plain else right_type,
                                       neighbours, has_prev & has_next)

    if not plain:
        vector_left, vector_right = left_type == VECTOR, right_type == VECTOR
        if vector_left.any():
            np.copyto(lt, t - a_t / 3.0, where=vector_left)
            np.copyto(lv, v - a_v / 3.0, where=vector_left)
        if vector_right.any():
            np.copyto(rt, t + b_t / 3.0, where=vector_right)
            np.copyto(rv, v + b_v / 3.0, where=vector_right)
        aligned = ((left_type == ALIGNED) | (right_type == ALIGNED)) & (left_type != FREE) \
            & (right_type != FREE)
        if aligned.any():
            rows = np.flatnonzero(aligned)
            tr, vr = t[rows], v[rows]
            l_t, l_v = lt[rows] - tr, lv[rows] - vr
            r_t, r_v = rt[rows] - tr, rv[rows] - vr
            la = np.hypot(l_t, l_v)
            lb = np.hypot(r_t, r_v)
            la = np.where(la == 0.0, 1.0, la)
            lb = np.where(lb == 0.0, 1.0, lb)
            # The right side follows the left first, then the left the (new) right, as Blender
            # does when a key's left handle is selected (keys are, once inserted).
            follow = (right_type[rows] == ALIGNED) & (la > _ALIGN_EPS)
            r_t = np.where(follow, -(lb / la) * l_t, r_t)
            r_v = np.where(follow, -(lb / la) * l_v, r_v)
            follow = (left_type[rows] == ALIGNED) & (lb > _ALIGN_EPS)
            l_t = np.where(follow, -(la / lb) * r_t, l_t)
            l_v = np.where(follow, -(la / lb) * r_v, l_v)
            lt[rows], lv[rows] = tr + l_t, vr + l_v
            rt[rows], rv[rows] = tr + r_t, vr + r_v

    # A channel's end keys with automatic handles on both sides are flat (constant
    # extrapolation: the curve holds its end values).
    ends = np.concatenate([first, last])
    if not plain:
        both = _is_auto(left_type[ends]) & _is_auto(right_type[ends])
    else:
        both = np.ones(ends.size, dtype=bool)
    both &= ~(has_prev[ends] & has_next[ends])
    if flat_ends is not None:
        # A key both first and last (a single key) holds its value whatever the modes.
        both &= np.concatenate([flat_ends[:, 0] | single, flat_ends[:, 1] | single])
    flat = ends[both]
    lv[flat] = v[flat]
    rv[flat] = v[flat]
    if cycle_first is not None and cycle_last is not None and cycle_first.size:
        # Blender: a cyclic curve whose end key an auto-clamped side flattened (an extreme
        # across the seam) has both end keys flat, so the seam stays symmetric.
        locked = np.zeros(cycle_first.size, dtype=bool)
        for keys in (cycle_first, cycle_last):
            up1, up2 = prev_v[keys] - v[keys], next_v[keys] - v[keys]
            extreme = ((up1 <= 0.0) & (up2 <= 0.0)) | ((up1 >= 0.0) & (up2 >= 0.0))
            clamped = (left_type[keys] == AUTO_CLAMPED) | (right_type[keys] == AUTO_CLAMPED)
            locked |= extreme & clamped
        for keys in (cycle_first[locked], cycle_last[locked]):
            lv[keys] = v[keys]
            rv[keys] = v[keys]
    return lt, lv, rt, rv


def _cycle_neighbours(t: FloatArray, v: FloatArray, first: IntArray, last: IntArray, h: FloatArray,
                      cyclic: npt.NDArray[np.bool_],
                      neighbours: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
                      ) -> tuple[IntArray, IntArray]:
    """The neighbours across the seam of the cyclic channels' end keys, in place in
    ``neighbours`` (previous times, values, next times, values), as Blender's
    ``BKE_fcurve_handles_recalc`` takes them when a curve's first modifier is a plain Cycles
    modifier (both sides repeating, with or without offset) and its first and last key are
    automatic on both sides: the key before the first is the last key but one moved by
    (first - last) in time and value, the key after the last is the second key moved by
    (last - first). Returns the first and last keys of those channels."""
    both_auto = _is_auto(h[:, LEFT_TYPE]) & _is_auto(h[:, RIGHT_TYPE])
    use = cyclic & (last > first) & both_auto[first] & both_auto[last]
    f, l_ = first[use], last[use]
    prev_t, prev_v, next_t, next_v = neighbours
    prev_t[f] = t[l_ - 1] + (t[f] - t[l_])
    prev_v[f] = v[l_ - 1] + (v[f] - v[l_])
    next_t[l_] = t[f + 1] + (t[l_] - t[f])
    next_v[l_] = v[f + 1] + (v[l_] - v[f])
    return f, l_


def _auto_columns(columns: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None, t: FloatArray,
                  v: FloatArray, left_type: FloatArray | None, right_type: FloatArray | None,
                  neighbours: tuple[FloatArray, ...], interior: npt.NDArray[np.bool_],
                  ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The auto and auto-clamped sides of ``columns`` (left time, left value, right time, right
    value; see the module docstring), returned (``columns`` changed in place, or new arrays).
    ``columns``, ``left_type`` and ``right_type`` None: every side auto-clamped, the handles'
    stored offsets zero."""
    prev_v, next_v, a_t, a_v, b_t, b_v, len_a, len_b = neighbours
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # single keys: unused
        tan_t = b_t / len_b
        tan_t += a_t / len_a
        tan_v = b_v / len_b
        tan_v += a_v / len_a
        length = tan_t * AUTO_FACTOR
        cap_a = np.minimum(len_a, AUTO_RATIO_CAP * len_b)
        cap_b = np.minimum(len_b, AUTO_RATIO_CAP * cap_a)
        fa, fb = cap_a / length, cap_b / length
        ok = length != 0.0
        every = bool(ok.all())
        if left_type is None or right_type is None:
            set_left = set_right = ok
        else:
            set_left, set_right = _is_auto(left_type) & ok, _is_auto(right_type) & ok
            every = False
        if columns is None:  # (t + 0.0 and v + 0.0: what a zero offset gives, no negative zeros)
            columns = (t + 0.0, v + 0.0, t + 0.0, v + 0.0) if not every else (t, v, t, v)
        out = []
        for column, base, tan, f, sign, where in ((columns[0], t, tan_t, fa, -1.0, set_left),
                                                  (columns[1], v, tan_v, fa, -1.0, set_left),
                                                  (columns[2], t, tan_t, fb, 1.0, set_right),
                                                  (columns[3], v, tan_v, fb, 1.0, set_right)):
            value = tan * f
            value = np.subtract(base, value, out=value) if sign < 0.0 else np.add(base, value, out=value)
            if every:
                out.append(value)
            else:
                np.copyto(column, value, where=where)
                out.append(column)
        lt, lv, rt, rv = out
        # Auto-clamped (interior keys): flat at an extreme or beside an equal key, else the
        # handle's value never beyond its neighbour's; a clamped side turns the other. (With
        # a = v - prev and b = next - v: prev - v is -a exactly.)
        low1, low2 = a_v >= 0.0, b_v <= 0.0  # the neighbours' values at or below the key's
        extreme = (low1 & low2) | ((a_v <= 0.0) & (b_v >= 0.0))
        if left_type is None or right_type is None:
            clamp_left = set_left & interior
            clamp_right = clamp_left
        else:
            clamp_left = set_left & (left_type == AUTO_CLAMPED) & interior
            clamp_right = set_right & (right_type == AUTO_CLAMPED) & interior
        np.copyto(lv, v, where=clamp_left & extreme)
        np.copyto(rv, v, where=clamp_right & extreme)
        rising = low1  # previous below, next above (not an extreme)
        not_extreme = ~extreme
        left_over = clamp_left & not_extreme & np.where(rising, prev_v > lv, prev_v < lv)
        right_over = clamp_right & not_extreme & np.where(rising, next_v < rv, next_v > rv)
        if not (left_over.any() or right_over.any()):
            return lt, lv, rt, rv
        np.copyto(lv, prev_v, where=left_over)
        np.copyto(rv, next_v, where=right_over)
        h1_t = lt - t
        h2_t = t - rt
        np.copyto(rv, v + ((v - lv) / h1_t) * h2_t, where=left_over)
        np.copyto(lv, v + ((v - rv) / h2_t) * h1_t, where=right_over & ~left_over)
    return lt, lv, rt, rv


def bezier_values(t0: FloatArray, v0: FloatArray, t1: FloatArray, v1: FloatArray,
                  right: FloatArray, left: FloatArray, query: FloatArray) -> FloatArray:
    """Bézier intervals evaluated at one time each (all arrays one entry per value).

    Parameters
    ----------
    t0, v0, t1, v1
        The interval's keys (``t0 < t1``).
    right, left
        ``(n, 2)``: the first key's right handle and the second key's left handle
        (absolute time, value; as :func:`effective_handles` gives them).
    query
        Times; clamped into ``[t0, t1]``.

    Returns
    -------
    numpy.ndarray
        The values. Exactly ``v0`` at ``t0``; the same bits as :func:`piece_values` of
        the same intervals.
    """
    return piece_values(bezier_pieces(t0, v0, t1, v1, right, left), np.arange(query.size), query)


#: A block of Bézier pieces: ``(t0, width, a1, a2, a3, v0, c1, c2, c3)``, one entry per piece.
BezierPieces = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray,
                     FloatArray, FloatArray, FloatArray]


def bezier_pieces(t0: FloatArray, v0: FloatArray, t1: FloatArray, v1: FloatArray,
                  right: FloatArray, left: FloatArray) -> BezierPieces:
    """Each interval's time and value cubics in its parameter (arguments as for
    :func:`bezier_values`, one entry per interval).

    A handle longer in time than the interval is scaled toward its key to the interval's
    length (Blender's ``BKE_fcurve_correct_bezpart``): the time cubic
    ``x(s) = s (a1 + s (a2 + s a3))``, in units of the interval, then rises monotonically
    from 0 to 1; the value is ``v0 + s (c1 + s (c2 + s c3))``.
    """
    return piece_columns(t0, v0, t1, v1, (right[:, 0], right[:, 1], left[:, 0], left[:, 1]))


def piece_columns(t0: FloatArray, v0: FloatArray, t1: FloatArray, v1: FloatArray,
                  handles: tuple[FloatArray, FloatArray, FloatArray, FloatArray]) -> BezierPieces:
    """:func:`bezier_pieces` from the handles as columns: ``handles`` the first key's right
    handle time and value and the second key's left handle time and value (absolute; the same
    bits)."""
    right_t, right_v, left_t, left_v = handles
    width = t1 - t0
    r_t, r_v = right_t - t0, right_v - v0
    l_t, l_v = left_t - t1, left_v - v1  # relative to the second key
    with np.errstate(divide="ignore", invalid="ignore"):
        # (A handle within its interval keeps its bits: scaled by 1.0 or not at all.)
        over = np.abs(r_t) > width
        if over.any():
            fac = np.where(over, width / np.abs(r_t), 1.0)
            r_t, r_v = r_t * fac, r_v * fac
        over = np.abs(l_t) > width
        if over.any():
            fac = np.where(over, width / np.abs(l_t), 1.0)
            l_t, l_v = l_t * fac, l_v * fac
        x1 = r_t / width
        x2 = (width + l_t) / width
    a1 = 3.0 * x1
    a2 = 3.0 * (x2 - 2.0 * x1)
    a3 = 1.0 + 3.0 * (x1 - x2)
    y3 = v1 - v0
    y1, y2 = r_v, y3 + l_v
    c1 = 3.0 * y1
    c2 = 3.0 * (y2 - 2.0 * y1)
    c3 = y3 + 3.0 * (y1 - y2)
    return t0, width, a1, a2, a3, v0, c1, c2, c3


#: Values solved per block in :func:`piece_values` (its temporaries stay in the CPU cache).
_BLOCK = 1 << 14


def piece_values(pieces: BezierPieces, piece: IntArray, query: FloatArray) -> FloatArray:
    """The values at ``query[j]`` of pieces ``piece[j]`` (of :func:`bezier_pieces`): the
    parameter solved (:func:`_solve_monotone_cubic`), then the value cubic there. A value's
    bits depend on its piece and time alone, not on the others evaluated with it."""
    out = np.empty(query.size)
    t0, width, a1, a2, a3, v0, c1, c2, c3 = pieces
    # Per piece, the derivative's coefficients (once, not per value).
    b2, b3 = 2.0 * a2, 3.0 * a3
    for start in range(0, query.size, _BLOCK):
        k = piece[start: start + _BLOCK]
        u = query[start: start + _BLOCK] - t0.take(k)
        u /= width.take(k)
        np.clip(u, 0.0, 1.0, out=u)
        s = _solve_monotone_cubic(a1.take(k), a2.take(k), a3.take(k), u, b2.take(k), b3.take(k))
        out[start: start + _BLOCK] = horner_into(c3.take(k), s, c2.take(k), c1.take(k), v0.take(k))
    return out


def horner_into(r: FloatArray, s: FloatArray, c2: FloatArray, c1: FloatArray, c0: FloatArray) -> FloatArray:
    """The value cubic ``((r s + c2) s + c1) s + c0`` at parameters ``s``, computed in ``r`` (the
    cubic coefficients, a fresh array the caller gives up: overwritten and returned), in this
    order of operations (what every Bézier evaluation path shares, bit for bit)."""
    r *= s
    r += c2
    r *= s
    r += c1
    r *= s
    r += c0
    return r


#: A :func:`shape_table`: per piece its shape's row, per shape its first table entry and its
#: last offset (width - 1), and the table of parameters.
ShapeTable = tuple[IntArray, IntArray, IntArray, FloatArray]


def shape_table(pieces: BezierPieces) -> ShapeTable:
    """The parameters of every whole-frame offset of every distinct piece shape, for
    :func:`table_values` (every piece a whole number of frames wide: the caller's
    obligation).

    The time cubic is solved once per distinct (time cubic, width, offset), not per value:
    pieces with the same handle times (every automatic handle between evenly spaced keys)
    share one row of the table.
    """
    _t0, width, a1, a2, a3 = pieces[:5]
    rows = np.column_stack([a1, a2, a3, width])
    rows += 0.0  # no negative zeros: equal rows have equal bits
    # Distinct rows: one sort of a 64-bit hash of each row's bits (np.unique(axis=0) sorts byte
    # strings, far slower), checked against the rows; a collision takes a lexsort of the rows.
    bits = rows.view(np.uint64)
    mixed = bits[:, 0] * np.uint64(0x9E3779B97F4A7C15)
    for column, factor in ((1, 0xC2B2AE3D27D4EB4F), (2, 0x165667B19E3779F9), (3, 0x27D4EB2F165667C5)):
        mixed ^= bits[:, column] * np.uint64(factor)
    mixed ^= mixed >> np.uint64(29)
    sorted_hashes = np.sort(mixed)
    new_hash = np.empty(sorted_hashes.size, dtype=bool)
    new_hash[:1] = True
    np.not_equal(sorted_hashes[1:], sorted_hashes[:-1], out=new_hash[1:])
    hashes = sorted_hashes[new_hash]
    inverse = np.searchsorted(hashes, mixed)
    first_of = np.empty(hashes.size, dtype=np.intp)
    first_of[inverse] = np.arange(mixed.size)  # a row of each hash (all its rows are equal: checked)
    shapes = rows.take(first_of, axis=0)
    if not np.array_equal(shapes.take(inverse, axis=0), rows):
        order = np.lexsort((a3, a2, a1, width))
        ordered = rows[order]
        new_row = np.ones(order.size, dtype=bool)
        new_row[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
        shapes = ordered[new_row]
        inverse = np.empty(order.size, dtype=np.intp)
        inverse[order] = np.cumsum(new_row) - 1
    w = shapes[:, 3].astype(np.int64)
    start = np.zeros(w.size + 1, dtype=np.int64)
    np.cumsum(w, out=start[1:])
    shape = np.repeat(np.arange(w.size), w)
    j = np.arange(int(start[-1]), dtype=np.int64) - np.repeat(start[:-1], w)
    u = j.astype(np.float64)  # q - t0 exactly, as piece_values computes it
    u /= shapes[:, 3].take(shape)
    np.clip(u, 0.0, 1.0, out=u)
    table = _solve_monotone_cubic(shapes[:, 0].take(shape), shapes[:, 1].take(shape),
                                  shapes[:, 2].take(shape), u)
    return inverse, start[:-1], w - 1, table


def table_values(pieces: BezierPieces, table: ShapeTable, piece: IntArray, offset: IntArray) -> FloatArray:
    """:func:`piece_values` (the same bits) at the whole-frame times ``t0[piece] + offset``
    of pieces that start on whole frames (``table`` their :func:`shape_table`; an offset
    below 0 (before a channel's first key) is clamped onto it, as :func:`piece_values` clamps the
    parameter; an offset is never past its piece's last whole frame: the caller's obligation).
    For blocks of a few ten thousand values (temporaries in the CPU cache)."""
    _t0, _width, _a1, _a2, _a3, v0, c1, c2, c3 = pieces
    inverse, start, _last, params = table
    index = np.maximum(offset, 0)  # never past the piece: its queries precede the next key
    index += start.take(inverse.take(piece))
    s = params.take(index)
    return horner_into(c3.take(piece), s, c2.take(piece), c1.take(piece), v0.take(piece))


#: Plain Newton steps every value takes first (from ``s = u``); a value whose residual is
#: then above :data:`_SOLVE_TOLERANCE` is solved again by the safeguarded iteration.
_FAST_STEPS = 3


def _solve_monotone_cubic(a1: FloatArray, a2: FloatArray, a3: FloatArray, u: FloatArray,
                          b2: FloatArray | None = None, b3: FloatArray | None = None) -> FloatArray:
    """``s`` in [0, 1] with ``s (a1 + s (a2 + s a3)) = u`` for a cubic that rises from 0 to 1
    on [0, 1] (``b2``, ``b3``: ``2 a2`` and ``3 a3`` when the caller has them).

    First :data:`_FAST_STEPS` Newton steps from ``s = u`` (exact for a linear time cubic)
    on every value at once, the result clipped into [0, 1]; the values whose residual is then above
    :data:`_SOLVE_TOLERANCE` (a steep or flat stretch: a handle of no time extent) are
    solved from scratch by safeguarded Newton steps (:func:`_solve_safeguarded`). Either way
    a value's bits depend on its own cubic and ``u`` alone."""
    if b2 is None or b3 is None:
        b2, b3 = 2.0 * a2, 3.0 * a3
    s = u.copy()
    f = np.empty_like(u)
    d = np.empty_like(u)
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(_FAST_STEPS):
            # f = s (a1 + s (a2 + s a3)) - u, d = a1 + s (b2 + s b3), in place
            np.multiply(s, a3, out=f)
            f += a2
            f *= s
            f += a1
            f *= s
            f -= u
            np.multiply(s, b3, out=d)
            d += b2
            d *= s
            d += a1
            f /= d
            s -= f
        np.clip(s, 0.0, 1.0, out=s)
        np.multiply(s, a3, out=f)
        f += a2
        f *= s
        f += a1
        f *= s
        f -= u
    hard = np.flatnonzero(~(np.abs(f) <= _SOLVE_TOLERANCE))  # also NaN
    if hard.size:
        s[hard] = _solve_safeguarded(a1[hard], a2[hard], a3[hard], u[hard])
    return s


def _solve_safeguarded(a1: FloatArray, a2: FloatArray, a3: FloatArray, u: FloatArray) -> FloatArray:
    """:func:`_solve_monotone_cubic` for the hard values: safeguarded Newton steps from
    ``s = u``, each value frozen once its residual is below :data:`_SOLVE_TOLERANCE` or its
    bracket closed (so its bits never depend on the other values')."""
    s = u.copy()
    lo = np.zeros_like(u)
    hi = np.ones_like(u)
    moving = np.ones(u.shape, dtype=bool)
    for _ in range(_MAX_STEPS):
        f = s * (a1 + s * (a2 + s * a3)) - u
        below = f < 0.0
        np.copyto(lo, s, where=below & moving)
        np.copyto(hi, s, where=~below & moving)
        moving &= (np.abs(f) > _SOLVE_TOLERANCE) & (hi - lo > 4e-16)
        if not moving.any():
            break
        d = a1 + s * (2.0 * a2 + s * 3.0 * a3)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = s - f / d
        bisect = ~((step > lo) & (step < hi))  # also NaN: a zero derivative
        step = np.where(bisect, 0.5 * (lo + hi), step)
        np.copyto(s, step, where=moving)
    return s
