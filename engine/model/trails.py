"""Motion trails: which joints leave a trail and the frames a trail covers.

A trail of joint ``j`` at frame ``t`` is the path of the far end of object ``j`` (an end
effector's tip: a hand, a foot, the head) over the last ``length`` frames, ``t - length``
to ``t``, drawn for the unemphasised and the emphasised figure alike so that the two
paths can be compared. Pure bookkeeping: the positions come from forward kinematics
(:func:`engine.model.skeleton.forward_kinematics`) of whichever figure is drawn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from engine.errors import SettingsError
from engine.model.skeleton import Skeleton
from engine.types import FloatArray

#: Default trail length, frames (half a second at 24 fps).
DEFAULT_LENGTH = 12.0
#: Longest trail accepted, frames.
MAX_LENGTH = 100_000.0
#: Samples per frame along a trail.
SAMPLES_PER_FRAME = 2


def end_effectors(skeleton: Skeleton) -> tuple[str, ...]:
    """The objects with no children and a segment (in skeleton order): the default trails."""
    parents = set(skeleton.parent_index)
    return tuple(o.name for i, o in enumerate(skeleton.objects)
                 if i not in parents and (o.segment.length > 0.0 or o.segment.width > 0.0))


def trail_joints(skeleton: Skeleton, names: Sequence[str] | None = None) -> npt.NDArray[np.intp]:
    """Indices of ``names`` (default: :func:`end_effectors`) in ``skeleton``.

    Raises
    ------
    SettingsError
        For a name the skeleton does not have.
    """
    chosen = end_effectors(skeleton) if names is None else tuple(names)
    known = set(skeleton.names)
    for name in chosen:
        if name not in known:
            raise SettingsError(f"no object {name!r} for a trail; objects: {', '.join(skeleton.names)}")
    return np.array([skeleton.index(name) for name in chosen], dtype=np.intp)


def check_length(length: float) -> float:
    """``length`` (frames) if it is a finite number in (0, :data:`MAX_LENGTH`]; else SettingsError."""
    if isinstance(length, bool) or not isinstance(length, (int, float)) or not math.isfinite(length) \
            or not 0.0 < length <= MAX_LENGTH:
        raise SettingsError(f"trail length must be a number of frames in (0, {MAX_LENGTH:g}], got {length!r}")
    return float(length)


def trail_frames(frame: float, length: float, first: float) -> FloatArray:
    """The frames a trail ending at ``frame`` samples: from ``max(first, frame - length)`` to
    ``frame``, :data:`SAMPLES_PER_FRAME` a frame, both ends included (one frame when the
    trail has not started yet)."""
    start = max(float(first), float(frame) - check_length(length))
    if start >= frame:
        return np.array([float(frame)])
    count = max(2, int(math.ceil((frame - start) * SAMPLES_PER_FRAME)) + 1)
    return np.linspace(start, float(frame), count)
