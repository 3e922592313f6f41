"""Engine poses for the renderer: the unemphasised and emphasised figure at given frames.

Thin adapters over :func:`engine.method.emphasis.sample` and
:func:`engine.model.skeleton.forward_kinematics`; no emphasis math here.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from app.render.result_memo import ResultMemo
from engine.method.emphasis import EmphasisResult, sample, unemphasised_sizes
from engine.method.sampling import axis_scales
from engine.method.volume import cross_section
from engine.model.skeleton import Pose, forward_kinematics

FloatArray = npt.NDArray[np.float64]

#: :func:`motion_points` samples at most this many frames: enough to bound a motion.
MAX_FRAMING_SAMPLES = 240


def poses_at(result: EmphasisResult, frames: npt.ArrayLike) -> tuple[Pose, Pose]:
    """The (unemphasised, emphasised) poses at ``frames`` (F frames each, fractions allowed).

    The left pose has the motion's base scales (:func:`~engine.method.sampling.unemphasised_sizes`:
    a glTF file's animated scales; 1 for other motions); the right one carries the angle
    emphasis and the shape emphasis on top of them (sizes). Both share the motion's translations
    and its axis scales (:func:`~engine.method.sampling.axis_scales`).
    """
    s = sample(result, frames)
    f = s.original.shape[0]
    # One forward-kinematics call for both figures (the left ones first): its cost is
    # mostly per call (a product per level of the tree), not per frame.
    angles = np.concatenate([s.original, s.emphasised])
    translation = np.concatenate([s.translation, s.translation])
    size = np.concatenate([unemphasised_sizes(result, s.frames), s.size])
    axes = axis_scales(result, s.frames)  # a glTF file's per-axis animated scale, on both figures
    both = forward_kinematics(result.motion.skeleton, angles, translation, size,
                              None if axes is None else np.concatenate([axes, axes]))
    left = Pose(both.rotation[:f], both.joint[:f], both.far_end[:f], both.size[:f])
    # Volume-preserving objects: the cross-section by 1/sqrt(size) (engine.method.volume).
    cross = cross_section(result.motion, s.size)
    right = Pose(both.rotation[f:], both.joint[f:], both.far_end[f:], both.size[f:], cross)
    return left, right


def pose_frame(pose: Pose, index: int) -> Pose:
    """Frame ``index`` of a many-frame pose as a one-frame pose (views, no copies)."""
    sl = slice(index, index + 1)
    cross = None if pose.cross is None else pose.cross[sl]
    return Pose(pose.rotation[sl], pose.joint[sl], pose.far_end[sl], pose.size[sl], cross)


def framing_frames(result: EmphasisResult) -> FloatArray:
    """The frames :func:`motion_points` samples: every whole frame, thinned to at most
    :data:`MAX_FRAMING_SAMPLES` (first and last always included)."""
    motion = result.motion
    lo = motion.frame_range()[0]
    count = motion.whole_frame_count()
    if count == 0:
        return np.array([lo])
    # Picked by arithmetic, not from a list of every frame: a valid motion may span
    # a billion frames (more than a bake may list).
    rounded: FloatArray = np.linspace(0, count - 1, min(count, MAX_FRAMING_SAMPLES)).round()
    # Non-decreasing: np.unique's values are those that differ from the one before (np.unique
    # itself would import numpy.ma on its first call, on the way to the first paint).
    pick: FloatArray = rounded[np.concatenate([[True], rounded[1:] != rounded[:-1]])]
    out: FloatArray = float(np.ceil(lo)) + pick
    return out


#: :func:`framing_poses` keeps the poses of this many results (the open document's, and the one
#: a worker prepared for the document about to be opened).
FRAMING_MEMO_SIZE = 2
_framing_memo: ResultMemo[tuple[Pose, Pose]] = ResultMemo(FRAMING_MEMO_SIZE)


def _read_only(pose: Pose) -> Pose:
    for array in (pose.rotation, pose.joint, pose.far_end, pose.size, pose.cross):
        if array is not None:
            array.setflags(write=False)
    return pose


def framing_poses(result: EmphasisResult) -> tuple[Pose, Pose]:
    """``poses_at(result, framing_frames(result))``: the poses the viewport frames a motion
    with (its camera and floor), kept for the last :data:`FRAMING_MEMO_SIZE` results (by
    identity; a result is immutable, and one that is gone is never matched). A worker that
    prepares a document (:func:`app.studio.document.prepared_session`) computes them, so
    the GUI thread finds them when the document opens. Any thread may call it; the arrays
    are read-only (shared by every caller)."""
    def make(result: EmphasisResult) -> tuple[Pose, Pose]:
        left, right = poses_at(result, framing_frames(result))
        return _read_only(left), _read_only(right)

    return _framing_memo.get(result, make)


def motion_points(result: EmphasisResult, frames: npt.ArrayLike | None = None) -> FloatArray:
    """``(M, 3)`` joints and segment ends of both figures over the motion (or ``frames``):
    what :meth:`app.render.camera.Camera.framing` and the floor height need."""
    q = framing_frames(result) if frames is None else np.asarray(frames, dtype=np.float64)
    left, right = poses_at(result, q)
    return np.concatenate(
        [p.reshape(-1, 3) for p in (left.joint, left.far_end, right.joint, right.far_end)]
    )
