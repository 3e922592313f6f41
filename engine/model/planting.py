"""Planted limbs: which end points the emphasis must not move, and when.

Emphasis rotates joints; every rotation above a planted foot slides it. A motion
therefore says which limbs stay where the unemphasised motion has them:

- the **contacts** detected in a capture (:attr:`engine.model.motion.Capture.contacts`),
  each limb switchable (:attr:`Planting.off`);
- **holds** the user marks on any limb (:class:`Hold`: a hand on a wall), on capture
  and on keyframed motions alike.

While planted, a limb's two long segments are re-aimed by analytic two-joint IK so
that its end joint stays on the unemphasised one, and its end keeps its
unemphasised orientation (``engine.capture.ik``); the weight blends in and out
outside each interval, over :attr:`Planting.blend_seconds` on keyframed motion and on
capture over at least that: each end of a plant blends as long as its correction needs
(:func:`blend_seconds_for`: the speed the blend adds stays below
:data:`BLEND_SPEED_FRACTION` of the capture's 99th-percentile speed of that limb's joints;
``engine.method.planting``). This module holds the records and the weights; the solving
is in ``engine.capture``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from engine.errors import SettingsError
from engine.types import FloatArray

#: Default time over which a plant's weight blends from 0 to 1 before it and back after.
BLEND_SECONDS = 0.1
#: A blend never spans fewer frames than this (a 24 fps motion would blend in 2.4 frames).
MIN_BLEND_FRAMES = 2.0
#: On capture, the blend at each end of a plant lasts long enough that the speed it adds
#: to the limb stays below this fraction of the capture's own speed of that limb's joints
#: (the 99th percentile, :func:`blend_seconds_for`).
BLEND_SPEED_FRACTION = 0.25
#: The percentile of the capture's joint speeds that bounds the blend's added speed.
BLEND_SPEED_PERCENTILE = 99.0
#: No blend lasts longer than this, seconds (a limb the capture hardly moves).
MAX_BLEND_SECONDS = 1.0
#: The steepest slope of the smoothstep weight, per unit of its argument: a correction of
#: angle A blended over T seconds moves the limb at most 1.5 A / T.
SMOOTHSTEP_SLOPE = 1.5
Interval = tuple[float, float]


@dataclass(frozen=True)
class Hold:
    """A user-marked plant: ``effector``'s far end stays where the unemphasised motion
    has it from frame ``start`` to frame ``end`` (inclusive, ``start <= end``)."""

    effector: str
    start: float
    end: float

    def __post_init__(self) -> None:
        if not isinstance(self.effector, str) or not self.effector:
            raise SettingsError(f"a hold needs an object name, got {self.effector!r}")
        for name in ("start", "end"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise SettingsError(f"hold on {self.effector}: {name} must be a finite number, got {value!r}")
        if self.start > self.end:
            raise SettingsError(f"hold on {self.effector}: start ({self.start:g}) is after "
                                f"end ({self.end:g})")


@dataclass(frozen=True)
class Planting:
    """Which limbs stay planted.

    ``enabled`` switches every plant (detected contacts and holds) at once; ``off``
    names effectors whose detected contacts are not planted (a per-limb switch);
    ``holds`` are the user's marked plants, kept in (effector, start) order;
    ``blend_seconds`` is the blend in and out, at least :data:`MIN_BLEND_FRAMES`.
    """

    enabled: bool = True
    off: frozenset[str] = field(default_factory=frozenset)
    holds: tuple[Hold, ...] = ()
    blend_seconds: float = BLEND_SECONDS

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise SettingsError(f"planting enabled must be true or false, got {self.enabled!r}")
        object.__setattr__(self, "off", frozenset(self.off))
        ordered = sorted(self.holds, key=lambda h: (h.effector, h.start, h.end))
        object.__setattr__(self, "holds", tuple(ordered))
        b = self.blend_seconds
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not math.isfinite(b) or not 0 <= b <= 10:
            raise SettingsError(f"planting blend_seconds must lie in [0, 10], got {b!r}")

    def with_limb(self, effector: str, planted: bool) -> Planting:
        """A copy with ``effector``'s detected contacts planted or not."""
        off = self.off - {effector} if planted else self.off | {effector}
        return Planting(self.enabled, off, self.holds, self.blend_seconds)

    def with_enabled(self, enabled: bool) -> Planting:
        """A copy with every plant switched on or off."""
        return Planting(enabled, self.off, self.holds, self.blend_seconds)

    def with_holds(self, holds: Iterable[Hold]) -> Planting:
        """A copy with these user holds (replacing the old ones)."""
        return Planting(self.enabled, self.off, tuple(holds), self.blend_seconds)

    def intervals(self, contacts: Mapping[str, Sequence[Interval]]) -> dict[str, tuple[Interval, ...]]:
        """The planted frame intervals per effector: ``contacts`` of limbs not switched
        off, plus the holds; empty when planting is disabled. Effectors in skeleton
        order are the caller's business; here they come in ``contacts`` order, then holds'."""
        if not self.enabled:
            return {}
        out: dict[str, list[Interval]] = {}
        for effector, spans in contacts.items():
            if effector not in self.off and spans:
                out.setdefault(effector, []).extend((float(a), float(b)) for a, b in spans)
        for hold in self.holds:
            out.setdefault(hold.effector, []).append((float(hold.start), float(hold.end)))
        return {e: tuple(sorted(spans)) for e, spans in out.items()}

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form (``docs/file-format.md``, ``planting``)."""
        return {
            "enabled": self.enabled,
            "off": sorted(self.off),
            "holds": [{"object": h.effector, "from": h.start, "to": h.end} for h in self.holds],
            "blend_seconds": self.blend_seconds,
        }


def blend_frames(planting: Planting, fps: float) -> float:
    """Frames over which a plant blends in (and out) at ``fps``: at least :data:`MIN_BLEND_FRAMES`."""
    return max(MIN_BLEND_FRAMES, planting.blend_seconds * fps)


def blend_seconds_for(correction: npt.ArrayLike, speed: npt.ArrayLike, minimum: float) -> FloatArray:
    """How long a plant blends in or out at one end, seconds.

    Parameters
    ----------
    correction
        Degrees: the largest angle, over the limb's three objects, between their planted
        and unplanted local rotations at the end (any shape).
    speed
        Degrees per second: the capture's :data:`BLEND_SPEED_PERCENTILE` joint speed of
        the limb (broadcast against ``correction``; 0 or less: the limb hardly moves).

    Returns
    -------
    FloatArray
        ``SMOOTHSTEP_SLOPE * correction / (BLEND_SPEED_FRACTION * speed)``: the speed the
        blend adds is then at most ``BLEND_SPEED_FRACTION * speed``; never below
        ``minimum`` (:attr:`Planting.blend_seconds`) nor above :data:`MAX_BLEND_SECONDS`
        (nor below ``minimum`` when that is larger).
    """
    a = np.asarray(correction, dtype=np.float64)
    v = np.asarray(speed, dtype=np.float64)
    bound = BLEND_SPEED_FRACTION * v
    moving = bound > 0.0
    needed = np.where(moving, SMOOTHSTEP_SLOPE * a / np.where(moving, bound, 1.0), MAX_BLEND_SECONDS)
    out: FloatArray = np.maximum(np.minimum(needed, MAX_BLEND_SECONDS), minimum)
    return out


def plant_weights(intervals: Sequence[Interval], frames: npt.ArrayLike,
                  blend: float | npt.ArrayLike) -> FloatArray:
    """Planting weight at ``frames`` for one effector's intervals.

    Parameters
    ----------
    intervals
        ``(start, end)`` frame intervals, inclusive, in any order; may overlap.
    frames
        Query frames, any shape, fractions allowed (finite: the caller's obligation).
    blend
        Frames over which the weight falls from 1 to 0 outside an interval (> 0): one
        number for every interval, or ``(len(intervals), 2)`` per interval, the blend
        in before it and the blend out after it.

    Returns
    -------
    FloatArray
        1 inside any interval; outside, the largest over the intervals of
        ``smoothstep(1 - d / blend)`` of the distance ``d`` to the interval (0 from
        ``blend`` frames away), so the limb is fully planted on every frame of its
        intervals and eases in and out around them; where blends of neighbouring
        intervals overlap, the weight is the larger of the two, so it never drops between them.
    """
    q = np.asarray(frames, dtype=np.float64)
    if not intervals:
        return np.zeros_like(q)
    spans = np.asarray(intervals, dtype=np.float64).reshape(-1, 2)
    before, after = spans[:, 0] - q[..., None], q[..., None] - spans[:, 1]
    if np.ndim(blend) == 0:
        distance = np.maximum(np.maximum(before, after), 0.0).min(axis=-1)
        x = np.clip(1.0 - distance / float(blend), 0.0, 1.0)  # type: ignore[arg-type]
    else:
        ends = np.asarray(blend, dtype=np.float64).reshape(spans.shape)
        # Each interval's own ease, in with its first blend and out with its second.
        reach = np.where(before > 0.0, ends[:, 0], ends[:, 1])
        x = np.clip(1.0 - np.maximum(np.maximum(before, after), 0.0) / reach, 0.0, 1.0).max(axis=-1)
    weights: FloatArray = x * x * (3.0 - 2.0 * x)
    return weights


def intervals_from_mask(mask: npt.ArrayLike, frames: npt.ArrayLike) -> tuple[Interval, ...]:
    """The runs of True in ``mask`` as ``(first frame, last frame)`` intervals of ``frames``.

    ``mask`` and ``frames`` are ``(F,)``, ``frames`` increasing (the caller's obligation).
    """
    m = np.asarray(mask, dtype=bool).reshape(-1)
    t = np.asarray(frames, dtype=np.float64).reshape(-1)
    edges = np.diff(np.concatenate([[0], m.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return tuple((float(t[a]), float(t[b])) for a, b in zip(starts, stops, strict=True))
