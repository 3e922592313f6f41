"""Key indices carried across an edit that replaced one channel's keys.

When an edit changes how many keys a channel has (a decimate or clean filter, an insert or
a delete), a selected key's index no longer names the same key. :func:`renumbered_keys` maps
the indices of one channel's selected keys to the new keys at the same frames, all at once
(the curve editor's selection after such an edit).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.intp]


def renumbered_keys(old_times: npt.NDArray[np.float64] | None, new_times: npt.NDArray[np.float64],
                    indices: npt.ArrayLike) -> IntArray:
    """The index in ``new_times`` of the key at each of ``indices``' frames, -1 where none.

    Parameters
    ----------
    old_times
        The channel's key times before the edit (strictly increasing), or None when they are
        not known: then an index is kept as it is where it is within ``new_times`` (-1 beyond).
    new_times
        The channel's key times after the edit (strictly increasing, as every channel's).
    indices
        Indices into ``old_times`` (any order, repeats allowed; -1 for one out of range).

    Returns
    -------
    numpy.ndarray
        ``(len(indices),)`` intp: the new key at the old key's exact frame (compared with
        ``==``), -1 when the old index is out of ``old_times`` or no new key sits there.
    """
    index = np.asarray(indices, dtype=np.intp).reshape(-1)
    n_new = new_times.size
    if old_times is None:
        return np.where((index >= 0) & (index < n_new), index, -1).astype(np.intp)
    out = np.full(index.size, -1, dtype=np.intp)
    inside = np.flatnonzero((index >= 0) & (index < old_times.size))
    if inside.size == 0 or n_new == 0:
        return out
    t = old_times[index[inside]]
    j = np.searchsorted(new_times, t, side="left")  # the first key at or after t (times increase)
    found = j < n_new
    found[found] = new_times[j[found]] == t[found]
    out[inside[found]] = j[found]
    return out


__all__ = ["renumbered_keys"]
