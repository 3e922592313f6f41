"""Leading calibration frames: a T-pose or rest pose the capture leaves with a jump.

Many capture files start with a calibration pose (the performer's T-pose, or the
solver's rest pose) held for a frame or a few, then jump to the performance. That
jump is no motion: kept in the keys it would be emphasised as the biggest move of the
capture. :func:`leading_calibration_frames` finds such a lead so the caller can keep
it out of keys and emphasis.

The rule, on the geodesic rotation of every joint (so Euler flips and gimbal-lock
swings never count as motion; root translation is not used):

1. **A leading near-hold.** The lead is frames ``0 .. k-1``: every joint within
   :data:`HOLD_TOLERANCE` degrees of its frame-0 rotation; frame ``k`` is the first
   that is not. The lead must be short: at most :data:`MAX_LEAD_SECONDS` of capture
   and at most :data:`MAX_LEAD_FRACTION` of its frames (a capture that holds still
   for a while and then moves has no calibration, an all-hold capture neither).
2. **Left with a jump.** The largest per-joint rotation from frame ``k - 1`` to
   frame ``k`` is at least :data:`MIN_JUMP` degrees,
3. **far above anything else**: at least :data:`JUMP_RATIO` times the
   :data:`REST_PERCENTILE` th percentile of the per-frame largest steps of the rest
   of the capture (frames ``k`` onwards, which must hold at least
   :data:`MIN_REST_STEPS` steps),
4. **and isolated**: at least :data:`JUMP_RATIO` times every step in the
   :data:`ISOLATION_SECONDS` after it. Real motion is smooth: a performer who starts
   moving fast at frame 0 still moves fast at frames 1, 2..., while a calibration
   jump lands on motion of ordinary speed.

Anything else gives 0 frames, which is what most captures have. A jump spread over
several frames (a file that interpolates out of its T-pose) is not detected: steps
1 and 2 both then look like motion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from engine.capture.euler import EulerError, rotation_angles_between, rotation_steps
from engine.signal import percentile

#: Degrees a joint may move (geodesic, from frame 0) within the calibration hold.
HOLD_TOLERANCE = 3.0
#: The calibration lasts at most this long...
MAX_LEAD_SECONDS = 2.0
#: ...and at most this fraction of the capture's frames.
MAX_LEAD_FRACTION = 0.25
#: The jump out of the calibration is at least this large (degrees, one joint, one frame).
MIN_JUMP = 30.0
#: ...and this many times the rest of the capture's high steps and the steps right after it.
JUMP_RATIO = 5.0
#: Percentile of the rest of the capture's per-frame largest steps that the jump is compared with.
REST_PERCENTILE = 99.0
#: The steps in this long after the jump must all be small beside it.
ISOLATION_SECONDS = 0.05
#: Steps of capture needed after the jump to judge it "far above anything else".
MIN_REST_STEPS = 3


@dataclass(frozen=True)
class Calibration:
    """The leading calibration of a capture.

    ``frames`` leading frames (0 when there is none) are calibration; ``jump`` is the
    largest per-joint rotation (degrees) from the last of them into the performance
    and ``joint`` the index of that joint (0.0 and -1 when there is no calibration).
    """

    frames: int
    jump: float = 0.0
    joint: int = -1


NO_CALIBRATION = Calibration(0)


def leading_calibration_frames(angles: npt.ArrayLike, orders: Sequence[str], fps: float) -> Calibration:
    """How many leading frames of a capture are a calibration pose (the module's rule).

    Parameters
    ----------
    angles
        ``(F, J, 3)`` joint rotations, degrees about x, y, z (any Euler
        representation: only the rotations count).
    orders
        ``J`` rotation orders, one per joint.
    fps
        Frames per second of the capture (positive, finite).

    Returns
    -------
    Calibration
        ``frames`` is the count (0 for most captures, never more than
        :data:`MAX_LEAD_FRACTION` of ``F``).

    Raises
    ------
    EulerError
        For a shape other than ``(F, J, 3)``, orders not one per joint, non-finite
        angles or a frame rate that is not positive and finite.
    """
    if not (isinstance(fps, int | float) and math.isfinite(fps) and fps > 0):
        raise EulerError(f"frame rate must be positive and finite, got {fps!r}")
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim != 3 or a.shape[-1] != 3:
        raise EulerError(f"angles must be (frames, joints, 3), got shape {a.shape}")
    f, joints = a.shape[0], a.shape[1]
    longest = min(int(MAX_LEAD_SECONDS * fps), int(MAX_LEAD_FRACTION * f))
    steps = rotation_steps(a, orders)  # validates orders and values
    if longest < 1 or joints == 0:
        return NO_CALIBRATION
    # Frames 0..k-1 hold, frame k is the first to leave frame 0 (looked for within the lead).
    from_first = rotation_angles_between(a[:1], a[: longest + 1], orders)
    away = np.nonzero((from_first > HOLD_TOLERANCE).any(axis=1))[0]
    if away.size == 0:
        return NO_CALIBRATION
    k = int(away[0])
    largest = steps.max(axis=1)  # (F - 1,) per-frame largest step
    rest = largest[k:]
    jump = float(largest[k - 1])
    if rest.size < MIN_REST_STEPS or jump < MIN_JUMP:
        return NO_CALIBRATION
    after = rest[: max(1, round(ISOLATION_SECONDS * fps))]
    high = max(percentile(rest, REST_PERCENTILE), float(after.max()))
    if jump < JUMP_RATIO * high:
        return NO_CALIBRATION
    return Calibration(k, jump, int(steps[k - 1].argmax()))
