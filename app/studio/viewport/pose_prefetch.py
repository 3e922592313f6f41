"""Poses for playback, sampled many frames at a time.

:func:`app.render.poses.poses_at` costs mostly per call, not per frame (the figures are in
docs/benchmarks.md, bench_studio's playback row). While the transport
plays, the viewport asks for whole frames in increasing order, so :class:`PosePrefetch`
samples the next :data:`AHEAD` whole frames in one call and serves the frames that follow
from them. Paused, scrubbing or editing, every frame is sampled alone, as before.
"""

from __future__ import annotations

import numpy as np

from app.render.poses import pose_frame, poses_at
from engine.method.emphasis import EmphasisResult
from engine.model.skeleton import Pose

#: Whole frames sampled together while playing.
AHEAD = 48


class PosePrefetch:
    """The (unemphasised, emphasised) poses at a frame, from a batch while playing."""

    def __init__(self, ahead: int = AHEAD) -> None:
        self.ahead = ahead
        self._result: EmphasisResult | None = None
        self._frames = np.zeros(0)
        self._poses: tuple[Pose, Pose] | None = None
        self.batches = 0  # batches sampled (for tests)

    def poses(self, result: EmphasisResult, frame: float, playing: bool,
              last: float | None = None) -> tuple[Pose, Pose]:
        """The poses at ``frame`` of ``result``; ``playing``: the transport is playing; ``last``:
        the last frame playback reaches (the playhead's span: past the keys while channels
        extrapolate and Play on past the keys is on; None: the motion's last frame)."""
        if not playing or frame != round(frame):
            return poses_at(result, [frame])
        if result is not self._result or self._poses is None or not self._frames.size \
                or not self._frames[0] <= frame <= self._frames[-1]:
            end = result.motion.frame_range()[1] if last is None else last
            count = int(max(min(self.ahead, np.floor(end - frame) + 1), 1))
            self._frames = frame + np.arange(count, dtype=np.float64)
            self._poses = poses_at(result, self._frames)
            self._result = result
            self.batches += 1
        index = int(frame - self._frames[0])
        left, right = self._poses
        return pose_frame(left, index), pose_frame(right, index)

    def forget(self) -> None:
        """Drop the batch (a new motion, say)."""
        self._result, self._poses, self._frames = None, None, np.zeros(0)


__all__ = ["AHEAD", "PosePrefetch"]
