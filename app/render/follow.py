"""A camera that follows the root, so a walking figure stays large in the viewport.

The follow camera keeps the orbit camera's yaw, pitch, distance and field of view and
moves its target with the root joint over the ground: the target at frame ``f`` is
``base.target + (x(f), 0, z(f))``, where ``(x, z)`` is the root's horizontal position,
smoothed by a centred moving average over :data:`SMOOTH_SECONDS` (so a walk's hip sway
does not shake the view) and ``base`` the camera relative to that path. Its height
does not follow (a jump is seen as a jump). Both panels share the camera, so both
figures are seen the same way.

The root's path comes from the engine (:func:`engine.method.sampling.sample_translations`:
the translations of :func:`engine.method.emphasis.sample`, which both figures share, without
its angles and planting), computed once per change of what it depends on (the skeleton,
the translations, the capture) and looked up per frame, so following costs a viewport
frame two interpolations.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import numpy.typing as npt

from app.render.camera import Camera
from app.render.poses import framing_frames, framing_poses
from app.render.result_memo import ResultMemo
from engine.method.emphasis import EmphasisResult
from engine.method.sampling import sample_translations
from engine.signal import uniform_filter1d

FloatArray = npt.NDArray[np.float64]
#: The moving average over which the followed root path is smoothed (seconds).
SMOOTH_SECONDS = 0.5
#: The path is sampled at most this many frames (every whole frame up to it).
MAX_PATH_SAMPLES = 20000


def root_positions(result: EmphasisResult, frames: npt.ArrayLike) -> FloatArray:
    """``(F, 3)`` world positions of the skeleton's first root joint at ``frames``: its
    offset plus its translation (no rotation or size moves a root joint)."""
    motion = result.motion
    root = motion.skeleton.objects[0]
    # The translations alone (sample's, bit for bit): no angles, sizes or planting.
    translation = sample_translations(result, frames)
    out: FloatArray = translation[:, 0, :] + np.asarray(root.offset, dtype=np.float64)
    return out


#: :func:`root_path` keeps the paths of this many results (as :func:`app.render.poses.framing_poses`).
ROOT_PATH_MEMO_SIZE = 2
_path_memo: ResultMemo[tuple[FloatArray, FloatArray]] = ResultMemo(ROOT_PATH_MEMO_SIZE)


def _smoothed_path(result: EmphasisResult) -> tuple[FloatArray, FloatArray]:
    motion = result.motion
    lo, hi = motion.frame_range()
    count = min(max(int(math.floor(hi) - math.ceil(lo)) + 1, 1), MAX_PATH_SAMPLES)
    frames = np.linspace(math.ceil(lo), max(math.floor(hi), math.ceil(lo)), count) if hi > lo \
        else np.array([lo])
    raw = root_positions(result, frames)
    step = (frames[-1] - frames[0]) / max(frames.size - 1, 1) if frames.size > 1 else 1.0
    window = max(1, round(SMOOTH_SECONDS * motion.fps / max(step, 1e-9)))
    path = np.zeros_like(raw)
    for axis in (0, 2):
        path[:, axis] = uniform_filter1d(raw[:, axis], window) if window > 1 \
            else raw[:, axis]
    frames.setflags(write=False)
    path.setflags(write=False)
    return frames, path


def root_path(result: EmphasisResult) -> tuple[FloatArray, FloatArray]:
    """``(frames, (F, 3) positions)``: the smoothed root path of ``result``'s motion (y is 0),
    kept per result (:class:`app.render.result_memo.ResultMemo`: a worker preparing a document
    computes it for the GUI thread); read-only arrays."""
    return _path_memo.get(result, _smoothed_path)


class RootFollower:
    """The smoothed root path of the document's motion and the camera shift along it."""

    def __init__(self) -> None:
        self._depends: tuple[object, ...] | None = None
        self._frames = np.zeros(0)
        self._path = np.zeros((0, 3))
        self._relative: tuple[object, FloatArray] | None = None

    def forget(self) -> None:
        """Drop everything computed (a new document)."""
        self._depends = None
        self._relative = None

    @staticmethod
    def _sources(result: EmphasisResult) -> tuple[object, ...]:
        motion = result.motion
        return (motion.skeleton, motion.interpolant, motion.capture, *motion.translations.keys(),
                *motion.translations.values())

    def path(self, result: EmphasisResult) -> tuple[FloatArray, FloatArray]:
        """``(frames, (F, 3) positions)`` of the smoothed root path (y is 0: height is not followed)."""
        depends = self._sources(result)
        if self._depends is not None and len(depends) == len(self._depends) and all(
                a is b or a == b for a, b in zip(depends, self._depends, strict=True)):
            return self._frames, self._path
        frames, path = root_path(result)
        self._depends, self._frames, self._path = depends, frames, path
        return frames, path

    def shift(self, result: EmphasisResult, frame: float) -> FloatArray:
        """The camera target's shift at ``frame``: the smoothed root over the ground."""
        frames, path = self.path(result)
        return np.array([np.interp(frame, frames, path[:, 0]), 0.0, np.interp(frame, frames, path[:, 2])])

    def shifts(self, result: EmphasisResult, frames: FloatArray) -> FloatArray:
        """``(F, 3)``: :meth:`shift` at each of ``frames`` (the same numbers, one call)."""
        at, path = self.path(result)
        out = np.zeros((frames.size, 3))
        out[:, 0] = np.interp(frames, at, path[:, 0])
        out[:, 2] = np.interp(frames, at, path[:, 2])
        return out

    def follow(self, base: Camera, result: EmphasisResult, frame: float) -> Camera:
        """``base`` (relative to the path) moved to ``frame``'s place on it."""
        t = np.asarray(base.target, dtype=np.float64) + self.shift(result, frame)
        return replace(base, target=(float(t[0]), float(t[1]), float(t[2])))

    def unfollow(self, camera: Camera, result: EmphasisResult, frame: float) -> Camera:
        """The base camera that :meth:`follow` turns into ``camera`` at ``frame``."""
        t = np.asarray(camera.target, dtype=np.float64) - self.shift(result, frame)
        return replace(camera, target=(float(t[0]), float(t[1]), float(t[2])))

    def framing(self, result: EmphasisResult, aspect: float) -> Camera:
        """The base camera that frames the figure over the motion as seen from its
        moving root: both figures' joints and segment ends, each frame's shifted back by
        its place on the path (so the view fits one figure, not the whole walk)."""
        if self._relative is None or self._relative[0] is not result.motion.skeleton:
            frames = framing_frames(result)
            left, right = framing_poses(result)
            shift = self.shifts(result, frames)[:, None, :]
            parts = (left.joint, left.far_end, right.joint, right.far_end)
            points = np.concatenate([p - shift for p in parts], axis=1)
            self._relative = (result.motion.skeleton, points.reshape(-1, 3))
        return Camera.framing(self._relative[1], aspect=aspect)


__all__ = ["MAX_PATH_SAMPLES", "RootFollower", "SMOOTH_SECONDS", "root_path", "root_positions"]
