"""Which emphasis sites actually change the curve (beyond the paper).

At rates 0 the paper's classification still finds every start, stop and reversal,
but their control points sit on the unemphasised curve: nothing changes. An editor
that draws and counts those sites as emphasis misleads (issue 14). A site is
*effective* when its control point lies more than a tolerance off the unemphasised
curve at the point's time:

- a turn: ``|Theta_t - theta_i|`` (the key itself is moved, equations 5-6);
- an anticipation or reaction point: ``|Theta - theta(T)|``, with ``theta(T)`` the
  unemphasised curve (the motion's interpolant) at the point's time: the point is
  inserted into the key interval it lies in, so the curve there moves by this much.

Everything is vectorised over all sites of all channels.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from engine.model.bezier import bezier_values, effective_handles
from engine.model.curves import (
    BEZIER,
    CONSTANT,
    LINEAR,
    FloatArray,
    Interpolant,
    PackedCurves,
    effective_modes,
    key_derivatives,
)
from engine.types import BoolArray, IntArray


def original_at(curves: PackedCurves, segment: IntArray, query: FloatArray,
                method: Interpolant = "pchip") -> FloatArray:
    """The curves' values at ``query[j]`` on the key interval starting at global key ``segment[j]``.

    Parameters
    ----------
    curves
        The packed curves (not modified).
    segment
        Global key indices g; each query lies in ``[t_g, t_{g+1}]`` of one channel.
    query
        The times, shape of ``segment``.
    method
        The interpolant (the same Hermite rules as :meth:`PackedCurves.evaluate`).

    Returns
    -------
    numpy.ndarray
        One value per query.
    """
    t, v = curves.times, curves.values
    g = np.asarray(segment, dtype=np.intp)
    if g.size == 0:
        return np.zeros(0)
    t0, t1, v0, v1 = t[g], t[g + 1], v[g], v[g + 1]
    h = t1 - t0
    s = (np.asarray(query, dtype=np.float64) - t0) / h
    if curves.modes is not None:  # per-key interpolation: pchip, then the other intervals
        mode = effective_modes(curves.modes[g], method)
        out = original_at(PackedCurves(t, v, curves.offsets), g, query, "pchip")
        linear = mode == LINEAR
        out[linear] = (v0 + s * (v1 - v0))[linear]
        out[mode == CONSTANT] = v0[mode == CONSTANT]
        bez = np.flatnonzero(mode == BEZIER)
        if bez.size:
            points = effective_handles(t, v, curves.offsets, curves.handles)
            gb = g[bez]
            out[bez] = bezier_values(t0[bez], v0[bez], t1[bez], v1[bez], points[gb, 2:4], points[gb + 1, 0:2],
                                     np.asarray(query, dtype=np.float64)[bez])
        return out
    d = key_derivatives(curves, method)
    if d is None:
        return np.asarray(v0 + s * (v1 - v0), dtype=np.float64)
    s2 = s * s
    s3 = s2 * s
    return np.asarray((2 * s3 - 3 * s2 + 1) * v0 + (s3 - 2 * s2 + s) * h * d[g]
                      + (-2 * s3 + 3 * s2) * v1 + (s3 - s2) * h * d[g + 1], dtype=np.float64)


def site_bases(curves: PackedCurves, channel: IntArray, kind: npt.NDArray[np.int8], key: IntArray,
               time: FloatArray, method: Interpolant = "pchip") -> FloatArray:
    """The unemphasised angle ``theta(T)`` at each site's time (degrees): what
    :func:`site_displacement` measures a control point from.

    Parameters
    ----------
    curves
        The unemphasised keys the sites were computed from (not modified).
    channel, kind, key, time
        The sites (as in :class:`~engine.method.emphasis.SiteArrays`; ``kind`` indexes
        ``SITE_KINDS``: 0 anticipation, 1 turn, 2 reaction; ``key`` within its channel).
    method
        The motion's interpolant.

    Returns
    -------
    numpy.ndarray
        ``theta(T)`` per site, a fresh array: a turn's key value; for an anticipation
        point the curve in the interval after its key, for a reaction point the one before.
    """
    g = curves.offsets[np.asarray(channel, dtype=np.intp)] + np.asarray(key, dtype=np.intp)
    base = curves.values[g].astype(np.float64, copy=True) if g.size else np.zeros(0)
    rea = kind == 2
    inserted = np.flatnonzero((kind == 0) | rea)
    if inserted.size:
        # An anticipation point lies after key i, in the interval (i, i+1); a reaction point
        # before it, in (i-1, i). One pass for both (the curves' derivatives computed once).
        base[inserted] = original_at(curves, g[inserted] - rea[inserted], time[inserted], method)
    return base


def site_displacement(curves: PackedCurves, channel: IntArray, kind: npt.NDArray[np.int8], key: IntArray,
                      time: FloatArray, angle: FloatArray, method: Interpolant = "pchip") -> FloatArray:
    """How far each site's control point lies off the unemphasised curve (degrees).

    Parameters
    ----------
    curves
        The unemphasised keys the sites were computed from (not modified).
    channel, kind, key, time, angle
        The sites (as in :class:`~engine.method.emphasis.SiteArrays`; ``kind`` indexes
        ``SITE_KINDS``: 0 anticipation, 1 turn, 2 reaction; ``key`` within its channel).
    method
        The motion's interpolant.

    Returns
    -------
    numpy.ndarray
        ``|Theta - theta(T)|`` per site (see the module docstring and :func:`site_bases`).
    """
    base = site_bases(curves, channel, kind, key, time, method)
    return np.asarray(np.abs(np.asarray(angle, dtype=np.float64) - base), dtype=np.float64)


def effective_sites(curves: PackedCurves, channel: IntArray, kind: npt.NDArray[np.int8], key: IntArray,
                    time: FloatArray, angle: FloatArray, method: Interpolant = "pchip",
                    tolerance: float = 1e-6) -> BoolArray:
    """Whether each site moves the curve by more than ``tolerance`` degrees (see
    :func:`site_displacement`)."""
    return site_displacement(curves, channel, kind, key, time, angle, method) > tolerance
