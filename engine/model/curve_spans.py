"""Where two versions of a channel interpolate differently.

Both interpolants are local: the piece between keys ``j`` and ``j + 1`` reads only
those two keys and their derivatives, and a pchip derivative reads the key and its
two neighbours (at the ends, the first or last three keys); a Bézier piece reads its
two keys' handles, and an automatic handle its key's two neighbours, the same reach. So after an edit that
changes keys ``k0 .. k1`` (a drag, an insert, a delete), the curve is the same,
bit for bit, outside the keys ``k0 - 2 .. k1 + 2``, and a view that shows the curve
sampled at many times needs to sample only the times in between again
(:func:`changed_span`; the curve editor does this while a key is dragged).
"""

from __future__ import annotations

import math

import numpy as np

from engine.model.curves import Channel
from engine.model.extrapolation import NO_EXTRAPOLATION

#: Keys beyond the changed ones whose pieces may change: a pchip derivative reads one
#: neighbour each side, and a piece its two end keys' derivatives (one more for margin).
REACH = 3


def _same_keys(a: Channel, b: Channel, ia: slice, ib: slice) -> np.ndarray:
    """Per key of the slices, whether time, value, mode and handles agree."""
    same = (a.times[ia] == b.times[ib]) & (a.values[ia] == b.values[ib])
    if a.modes is not None or b.modes is not None:
        same &= a.mode_codes()[ia] == b.mode_codes()[ib]
    if a.handles is not None or b.handles is not None:
        same &= np.all(a.handle_rows()[ia] == b.handle_rows()[ib], axis=1)
    return np.asarray(same)


def changed_span(old: Channel, new: Channel) -> tuple[float, float] | None:
    """The closed time interval outside of which ``old`` and ``new`` interpolate the same.

    Parameters
    ----------
    old, new
        Two versions of a channel (not modified).

    Returns
    -------
    tuple of float or None
        ``(start, end)``: at every time outside it, :meth:`Channel.evaluate` of the two
        gives bit-identical values with either interpolant (``-inf`` / ``inf`` when the
        change reaches the first / last key, where the curve holds its end values);
        None when the two are the same everywhere.

    Notes
    -----
    The changed keys are those between the longest common prefix and the longest
    common suffix of the two key lists (time, value and mode all equal); the span runs
    from the key :data:`REACH` keys before the first changed key to the key
    :data:`REACH` keys after the last one, in ``new``'s times. With a linear or cyclic
    extrapolation (either version) any change is everywhere: ``(-inf, inf)``.
    """
    if old.extrapolation != NO_EXTRAPOLATION or new.extrapolation != NO_EXTRAPOLATION:
        # Linear or cyclic infinity: a change anywhere reaches every time beyond the keys.
        return None if old == new else (-math.inf, math.inf)
    n_old, n_new = old.times.size, new.times.size
    shortest = min(n_old, n_new)
    equal_prefix = _same_keys(old, new, slice(0, shortest), slice(0, shortest))
    prefix = shortest if bool(equal_prefix.all()) else int(np.argmin(equal_prefix))
    if prefix == n_old == n_new:
        return None
    tail = shortest - prefix  # a common suffix may not overlap the common prefix
    if tail:
        equal_suffix = _same_keys(old, new, slice(n_old - tail, n_old), slice(n_new - tail, n_new))[::-1]
        suffix = tail if bool(equal_suffix.all()) else int(np.argmin(equal_suffix))
    else:
        suffix = 0
    first = prefix - REACH  # in new's keys; the changed keys are prefix .. n_new - suffix - 1
    last = n_new - suffix - 1 + REACH
    start = -math.inf if first <= 0 else float(new.times[first])
    end = math.inf if last >= n_new - 1 else float(new.times[last])
    return (start, end)


__all__ = ["REACH", "changed_span"]
