"""Volume-preserving squash and stretch (beyond the paper).

The paper scales an object uniformly by its size ``s`` (equation 7), so a stretched
limb also grows fatter and its volume changes by ``s^3``. With ``preserve_volume`` on
(per figure or per object, :class:`~engine.model.settings.EmphasisSettings`), the bone
still scales by ``s`` and its cross-section (width and depth) by ``1 / sqrt(s)``: the
box's volume ``(w / sqrt(s)) (s l) (d / sqrt(s)) = w l d`` stays what it was. Sizes and
angles are unchanged; only the box's shape follows.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from engine.model.motion import Motion
from engine.types import FloatArray


def volume_objects(motion: Motion) -> npt.NDArray[np.bool_]:
    """``(N,)``: which objects preserve their volume (their own or the global setting)."""
    return np.array([motion.settings_for(name).preserve_volume for name in motion.skeleton.names],
                    dtype=bool)


def cross_section(motion: Motion, size: npt.ArrayLike) -> FloatArray | None:
    """The cross-section scale ``(F, N)`` for sizes ``(F, N)``: ``1 / sqrt(size)`` for the
    objects that preserve volume, ``size`` for the others; None when no object does (the
    cross-section is then the size itself).

    Parameters
    ----------
    motion
        Gives the settings per object.
    size
        Along-bone scales, positive (``engine.method.emphasis.sample`` floors them at
        ``MIN_SIZE``); not modified.
    """
    flags = volume_objects(motion)
    if not flags.any():
        return None
    s = np.asarray(size, dtype=np.float64)
    out = np.array(s, copy=True)
    out[..., flags] = 1.0 / np.sqrt(s[..., flags])
    return out
