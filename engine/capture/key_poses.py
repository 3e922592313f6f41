"""Key poses: the whole-body keys an animator would block a captured motion with.

Dense capture keyed every few frames gives the paper's key tests a "turn" at almost
every key and control points a fraction of a degree from the capture: the emphasis
is invisible. An animator blocks a motion with a few key poses instead, on its
beats: the steps (a foot lands, a foot lifts), the extremes (where the body or a
limb reverses or comes to rest) and the ends of its holds; every joint shares them,
so the anticipation, turn and reaction of all joints line up with the body's beats.
:func:`key_pose_frames` finds those frames; :func:`key_pose_curves` keys every
channel at them.

Algorithm (:func:`key_pose_frames`; frames before ``first`` are ignored entirely):

1. **Whole-body speed.** Joint velocities (central differences, per second) in
   body heights per second, ``sqrt`` of their mean square over joints, plus
   :data:`ANGULAR_WEIGHT` times the root mean square of the rotation channels'
   angular speeds in radians per second (so twists about a bone, which move no
   joint, count too). The body height is the median over frames of the pose's
   largest extent along a world axis, so the measure does not depend on the rig's
   units or its up axis; time is in seconds, so it does not depend on the frame
   rate. The speed is smoothed with a Gaussian of :data:`SMOOTHING_SECONDS`
   standard deviation (capture noise makes spurious minima otherwise). It includes
   the travel: a walking body never slows much between its steps, which is why the
   steps come from steps 3 and 4.
2. **Holds.** A hold is a run of at least :data:`HOLD_SECONDS` during which the
   smoothed speed stays below :data:`HOLD_SPEED` body heights per second, widened
   while the unsmoothed speed is below it too (smoothing spreads an abrupt stop over
   a few frames; this puts the hold's ends where the body stops and starts). Its
   first and last frames are candidates ranked above every other, longer holds
   first; no other key (of steps 3 and 4 either) falls strictly inside a hold.
3. **Beats** (with ``contacts``, the frames each foot touches the ground: the
   caller detects them on the same pose, before the keys). Every *footfall* (a
   contact's first frame) and every *lift-off* (the frame after a contact's last) of
   every foot is a candidate admitted at density 0; a contact already on at the
   first frame has no footfall, one still on at the last frame no lift-off (the
   capture starts or stops there, not the foot). Footfalls rank above lift-offs,
   both above the extremes. A beat may be :data:`BEAT_RATE_FACTOR` (2) times closer
   to the other keys than the density's spacing (never closer than ``1 /
   MAX_RATE``): a walk's steps, two a second, come faster than a body's other
   beats, and each step is a pose.
4. **Extremes.** Every local minimum outside holds, of the smoothed whole-body
   speed and of each limb's speed (with ``limb_ends``: the speed of the limb's end
   point relative to the root, in body heights per second, smoothed the same way:
   the travel removed, a hand or a foot stops where it reverses), whose prominence
   (how far the speed rises on both sides before it comes as low again, as
   :func:`engine.signal.find_peaks` measures it, scipy's rule) is at least :data:`MIN_DIP` body
   heights per second. Its *relative dip* is that prominence over the lower of its
   two neighbouring speed peaks (1 for a full stop, small for a slight slowing); it
   must be at least ``MIN_RELATIVE_DIP_COARSE`` at density 0 (only clear stops,
   such as the rests between a capture's actions) down to ``MIN_RELATIVE_DIP_FINE``
   at density 1 (also slowings, such as a jump's apex), linearly in between. Deeper
   relative dips rank higher, the whole body's above the limbs'.
5. **Selection.** ``first`` and the last frame are always keys. The density is
   then raised from 0 to the requested one, and candidates are added as they
   qualify: a candidate qualifies at the least density at which it is admitted (0
   for hold ends and beats) and every key kept so far is at least its spacing
   away, ``1 / max_rate`` seconds (:func:`max_rate`), ``1 / min(MAX_RATE,
   BEAT_RATE_FACTOR * max_rate)`` for a beat; the earliest qualifying candidate is
   added first (ties: the higher rank, then the earlier frame). So the keys are at
   least ``1 / MAX_RATE`` seconds apart, never more than :data:`MAX_RATE` = 3 per
   second; where the cap leaves room for only some beats, the strongest win (a hold
   before a step, a step before a pause of the whole body, that before a limb's
   reversal); a hold shorter than the spacing keeps one end.

Density ``d`` in [0, 1] (0 coarse, 1 fine) sets the rate cap geometrically,
``max_rate(d) = MIN_RATE * (MAX_RATE / MIN_RATE) ** d``: 0.75 per second at 0, 1.5
at 0.5 and 3 at 1 (beats: 1.5 at 0, 3 from 0.5 on); and the least relative dip,
from ``MIN_RELATIVE_DIP_COARSE`` to ``MIN_RELATIVE_DIP_FINE``. Keys much denser
than a few per second give tiny, noisy turns; much sparser and the curve through
the keys is far from the capture (the emphasis, an offset ``E - I`` on the capture,
then swings wide). The map is monotone by construction: the selection process does
not depend on the requested density, which only says where it stops (a candidate's
qualifying density only rises as keys are added), so a finer density keeps every
key a coarser one keeps and adds others.

Measured with the default import (``python -m app.cli.main keys FILE --keys
poses:D``; contacts from :mod:`engine.capture.contacts`, limb ends from
:func:`limb_ends_relative_to_root`), at densities 0, 0.5 and 1: the CMU capture
01_01 (120 fps, 23 s of jumps) gets 16, 32 and 43 key poses (0.70, 1.40 and 1.88
per second: the take-offs and landings, the rests between jumps, then the apexes);
``pymo-walk.bvh`` (8.9 s, 17 footfalls) 10, 19 and 19, a key within 5 frames of
every footfall from density 0.5 on (the whole-body speed alone: 2, 3 and 18);
``xia-neutral-walk.bvh`` (2.7 s, 3 footfalls) 4, 5 and 5, one on every footfall.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.model.curves import PackedCurves
from engine.model.skeleton import Skeleton
from engine.signal import find_peaks, gaussian_filter1d, median, sorted_unique
from engine.types import FloatArray, IntArray

#: The cap on key poses per second at density 0.
MIN_RATE = 0.75
#: The cap at density 1, the most at any density.
MAX_RATE = 3.0
#: Weight of the angular speed (radians per second) against joint speed (body heights
#: per second). Small: the root mean square over channels is dominated by the many
#: light, noisy joints (hands, fingers, toes), and joint speed sees most motion already.
ANGULAR_WEIGHT = 0.1
#: Standard deviation (seconds) of the Gaussian that smooths the whole-body speed.
SMOOTHING_SECONDS = 0.05
#: Below this smoothed whole-body speed (body heights per second) the body holds: a
#: captured actor standing between two actions sways at about 0.07 to 0.13.
HOLD_SPEED = 0.15
#: The body must be still at least this long (seconds) for a hold.
HOLD_SECONDS = 0.25
#: Least prominence (body heights per second) of a speed minimum that makes it an extreme.
MIN_DIP = 0.03
#: Least prominence of an extreme as a fraction of the lower neighbouring speed peak,
#: at density 0 (only the body's clear stops) and at density 1 (also its slowings, such
#: as a jump's apex); linear in between.
MIN_RELATIVE_DIP_COARSE = 0.4
MIN_RELATIVE_DIP_FINE = 0.05
#: A beat (a footfall or a lift-off) may come this many times closer to the other keys
#: than :func:`max_rate` allows (never closer than ``1 / MAX_RATE``): a walk's steps come
#: faster than the body's other beats, and each step is a pose an animator keys.
BEAT_RATE_FACTOR = 2.0
#: Ranks of the candidates that qualify at the same density (higher first): a hold's
#: ends (plus their length over the capture's), then footfalls, lift-offs, whole-body
#: extremes (``WHOLE_BODY_RANK`` plus their relative dip) and the limbs' extremes (their
#: relative dip, at most 1).
HOLD_RANK = 3.0
FOOTFALL_RANK = 2.5
LIFT_OFF_RANK = 2.0
WHOLE_BODY_RANK = 1.0

def _check_density(density: float) -> float:
    d = float(density)
    if not 0.0 <= d <= 1.0:
        raise EmphasisError(f"key pose density {density!r}: expected a number in [0, 1] (0 coarse, 1 fine)")
    return d


def max_rate(density: float = 0.5) -> float:
    """Most key poses per second at ``density``.

    ``MIN_RATE * (MAX_RATE / MIN_RATE) ** density``: 0.75 at 0, 1.5 at 0.5, 3 at 1.

    Raises
    ------
    EmphasisError
        If ``density`` is not in [0, 1].
    """
    d = _check_density(density)
    return float(MIN_RATE * (MAX_RATE / MIN_RATE) ** d)


def whole_body_speed(positions: npt.ArrayLike, angles: npt.ArrayLike, fps: float) -> FloatArray:
    """The smoothed whole-body speed of step 1 of the module's algorithm.

    Parameters
    ----------
    positions
        ``(F, J, 3)`` world joint positions (any units, any up axis), ``F >= 2``.
    angles
        ``(F, C)`` rotation channels in degrees, continuous (unwrapped, free of Euler
        flips: the caller's obligation, a flip reads as a burst of speed). ``C`` may be 0.
    fps
        Frames per second, > 0.

    Returns
    -------
    ndarray
        ``(F,)`` speed in body heights per second (0 everywhere for a body of no extent).
    """
    return _smoothed(_raw_speed(np.asarray(positions, dtype=np.float64),
                                np.asarray(angles, dtype=np.float64), fps), fps)


def _smoothed(speed: FloatArray, fps: float) -> FloatArray:
    return gaussian_filter1d(speed, SMOOTHING_SECONDS * fps, axis=0)


def _raw_speed(p: FloatArray, angles: FloatArray, fps: float, height: float | None = None) -> FloatArray:
    """``height``: :func:`body_height` of ``p`` when the caller has it (None: computed here)."""
    a = angles.reshape(p.shape[0], -1)
    height = body_height(p) if height is None else height
    velocity = np.gradient(p, axis=0) * fps
    speed = np.sqrt((velocity**2).sum(axis=2).mean(axis=1)) / height if height > 0 else np.zeros(p.shape[0])
    if a.shape[1]:
        angular = np.gradient(np.radians(a), axis=0) * fps
        speed = speed + ANGULAR_WEIGHT * np.sqrt((angular**2).mean(axis=1))
    return np.asarray(speed, dtype=np.float64)


def _runs(flags: npt.NDArray[np.bool_]) -> tuple[IntArray, IntArray]:
    """First and last index of every run of True."""
    padded = np.zeros(flags.size + 2, dtype=np.int8)
    padded[1:-1] = flags
    edges = np.diff(padded)
    return np.flatnonzero(edges == 1).astype(np.intp), (np.flatnonzero(edges == -1) - 1).astype(np.intp)


def _holds(raw: FloatArray, speed: FloatArray, fps: float) -> tuple[IntArray, IntArray]:
    """First and last frames of the holds (step 2 of the module's algorithm)."""
    starts, ends = _runs(speed < HOLD_SPEED)
    raw_still = raw < HOLD_SPEED
    # Smoothing spreads an abrupt stop or start over a few frames; the unsmoothed speed
    # puts the hold's ends back where the body stops and starts.
    for k in range(starts.size):
        while starts[k] > 0 and raw_still[starts[k] - 1]:
            starts[k] -= 1
        while ends[k] < raw.size - 1 and raw_still[ends[k] + 1]:
            ends[k] += 1
    long_enough = ends - starts + 1 >= max(2, round(HOLD_SECONDS * fps))
    starts, ends = starts[long_enough], ends[long_enough]
    # Extension can make neighbouring holds meet; merge them.
    if starts.size > 1:
        new_run = np.concatenate([[True], starts[1:] > ends[:-1] + 1])
        starts = starts[new_run]
        ends = np.maximum.reduceat(ends, np.flatnonzero(new_run))
    return starts, ends


def select_candidates(candidates: IntArray, admitted_at: FloatArray, ranks: FloatArray,
                      rate_factors: FloatArray, forced: IntArray, fps: float, density: float) -> IntArray:
    """Step 5: raise the density from 0 to ``density``, adding candidates as they qualify.

    ``candidates`` are frames (``(C,)`` integers, any order, repeats allowed) with their
    ``admitted_at`` densities, ``ranks`` and ``rate_factors`` (``(C,)`` each); ``forced``
    the frames always kept (at least one); none is modified. Returns the sorted kept frames.

    A candidate qualifies at the least density at which it is admitted
    (``admitted_at``) and is at least ``1 / min(MAX_RATE, factor * max_rate)`` seconds
    from every key kept so far (``factor`` its ``rate_factors`` entry, 1 or
    :data:`BEAT_RATE_FACTOR`); the earliest qualifying candidate is kept first (ties:
    higher rank, then earlier frame). The process does not depend on ``density``, which
    only says where it stops: the keys of a finer density include those of a coarser one.
    """
    kept = sorted_unique(forced)
    log_span = np.log(MAX_RATE / MIN_RATE)

    def qualifying(rows: IntArray) -> FloatArray:
        """The density at which each candidate of ``rows`` qualifies, given ``kept``."""
        frames = candidates[rows]
        at = np.searchsorted(kept, frames)
        left = kept[np.clip(at - 1, 0, kept.size - 1)]
        right = kept[np.clip(at, 0, kept.size - 1)]
        gap = np.minimum(np.abs(frames - left), np.abs(right - frames)).astype(np.float64)
        with np.errstate(divide="ignore"):
            rate = np.where(gap > 0, fps / np.maximum(gap, 1e-300), np.inf)
        # The density whose rate cap (times the candidate's factor) first allows this gap
        # (never, past MAX_RATE).
        needed = rate / rate_factors[rows]
        spacing_density = np.log(np.maximum(needed, MIN_RATE) / MIN_RATE) / log_span
        spaced_at = np.where((rate <= MAX_RATE * (1 + 1e-12)) & (needed <= MAX_RATE * (1 + 1e-12)),
                             spacing_density, np.inf)
        out: FloatArray = np.maximum(admitted_at[rows], spaced_at)
        return out

    # Each candidate's density, kept up to date: a key added changes only the gaps of the
    # candidates between its neighbours, so only theirs are computed again (the same
    # arithmetic, element by element); one NaN or a candidate taken is +inf (never first).
    when = qualifying(np.arange(candidates.size))
    when[np.isnan(when)] = np.inf
    while True:
        first = when.min() if when.size else np.inf
        if not first <= density:
            break
        # The earliest (ties: higher rank, then earlier frame, then the first listed).
        tied = np.flatnonzero(when == first)
        if tied.size > 1:
            tied = tied[ranks[tied] == ranks[tied].max()]
        if tied.size > 1:
            tied = tied[candidates[tied] == candidates[tied].min()]
        best = int(tied[0])
        frame = candidates[best]
        at = int(np.searchsorted(kept, frame))
        low = kept[at - 1] if at > 0 else candidates.min()
        high = kept[at] if at < kept.size else candidates.max()
        kept = np.insert(kept, at, frame)
        when[best] = np.inf
        near = np.flatnonzero((candidates >= low) & (candidates <= high) & (when != np.inf))
        if near.size:
            update = qualifying(near)
            update[np.isnan(update)] = np.inf
            when[near] = update
    return kept


def contact_events(contacts: npt.ArrayLike) -> tuple[IntArray, IntArray]:
    """Footfalls (a contact's first frame) and lift-offs (the frame after its last), step 3.

    A contact already on at the first frame has no footfall, one still on at the last
    frame no lift-off: the capture starts or stops there, the foot does not. The
    footfalls are the steps of a locomotion.

    Parameters
    ----------
    contacts
        ``(F, E)`` booleans, one column per contact (foot).

    Returns
    -------
    tuple of ndarray
        The sorted unique frames of the footfalls and of the lift-offs, over all contacts.
    """
    contacts = np.asarray(contacts, dtype=bool).reshape(np.shape(contacts)[0], -1)
    n = contacts.shape[0]
    footfalls: list[IntArray] = []
    lift_offs: list[IntArray] = []
    for e in range(contacts.shape[1]):
        starts, ends = _runs(contacts[:, e])
        footfalls.append(starts[starts > 0])
        lift_offs.append(ends[ends < n - 1] + 1)
    empty = np.zeros(0, dtype=np.intp)
    return (sorted_unique(np.concatenate([empty, *footfalls])).astype(np.intp),
            sorted_unique(np.concatenate([empty, *lift_offs])).astype(np.intp))


def limb_speeds(limb_ends: npt.ArrayLike, height: float, fps: float) -> FloatArray:
    """The smoothed speeds of the limbs' end points relative to the root, step 4.

    Parameters
    ----------
    limb_ends
        ``(F, L, 3)`` end points relative to the root (world axes, the units of the
        positions), ``F >= 2``.
    height
        The body height in those units (> 0; :func:`body_height` of the positions).
    fps
        Frames per second, > 0.

    Returns
    -------
    ndarray
        ``(F, L)`` speeds in body heights per second.
    """
    q = np.asarray(limb_ends, dtype=np.float64)
    speed = np.linalg.norm(np.gradient(q, axis=0), axis=2) * fps / height
    return _smoothed(speed, fps)


def body_height(positions: npt.ArrayLike) -> float:
    """The body height of step 1: the median over frames of the largest extent along an axis.

    ``positions`` is ``(F, J, 3)``; 0 for no joints or a body of no extent.
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.shape[1] == 0:
        return 0.0
    # np.ptp(p, axis=1), joint-major: numpy reduces a leading axis several times faster.
    joint_major = np.ascontiguousarray(p.transpose(1, 0, 2))
    extent = joint_major.max(axis=0) - joint_major.min(axis=0)
    return median(extent.max(axis=1))


def key_pose_frames(
    positions: npt.ArrayLike,
    angles: npt.ArrayLike,
    fps: float,
    density: float = 0.5,
    first: int = 0,
    *,
    contacts: npt.ArrayLike | None = None,
    limb_ends: npt.ArrayLike | None = None,
) -> IntArray:
    """Frames of the key poses of a captured motion (the module's algorithm).

    Parameters
    ----------
    positions
        ``(F, J, 3)`` world joint positions, ``F >= 1`` (any units, any up axis).
    angles
        ``(F, C)`` degrees of every rotation channel, continuous: unwrapped and free
        of Euler flips (the caller's obligation). ``C`` may be 0.
    fps
        Frames per second, > 0.
    density
        0 (coarse, at most :data:`MIN_RATE` keys per second, beats twice as many) to 1
        (fine, at most :data:`MAX_RATE`); see :func:`max_rate`. A finer density keeps
        every key a coarser one keeps.
    first
        The first frame of the motion proper (after any calibration frames); frames
        before it are ignored.
    contacts
        Optional ``(F, E)`` booleans: the frames on which each of ``E`` contacts (the
        feet) touches the ground, e.g. from :func:`engine.capture.contacts.detect_contacts`
        on the same pose. Their footfalls and lift-offs are beats (step 3). None: none.
    limb_ends
        Optional ``(F, L, 3)`` positions of the limbs' end points relative to the root
        (world axes, the units of ``positions``; :func:`limb_ends_relative_to_root`), so
        the travel is removed. Their extremes are candidates (step 4). None: none.

    Returns
    -------
    ndarray
        Sorted unique frame indices into the ``F`` frames, always including ``first``
        and ``F - 1``; the other keys are at least ``1 / max_rate(density)`` seconds
        from each other and from those two, except that a beat (a footfall or a
        lift-off) may be as close as ``1 / min(MAX_RATE, BEAT_RATE_FACTOR *
        max_rate(density))`` to any key: never closer than ``1 / MAX_RATE``.

    Raises
    ------
    EmphasisError
        If the shapes disagree, ``fps`` is not positive, ``density`` is not in
        [0, 1] or ``first`` is not a frame index; or for non-finite data.
    """
    d = _check_density(density)
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3 or p.shape[0] == 0:
        raise EmphasisError(f"key poses: positions must be (F, J, 3) with F >= 1, got {p.shape}")
    f = p.shape[0]
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != f:
        raise EmphasisError(f"key poses: angles must be (F, C) with F = {f} frames, got {a.shape}")
    if not (np.isfinite(fps) and fps > 0):
        raise EmphasisError(f"key poses: fps must be a positive number, got {fps!r}")
    if not 0 <= first < f:
        raise EmphasisError(f"key poses: first frame {first} is not one of the {f} frames")
    if not (np.isfinite(p).all() and np.isfinite(a).all()):
        raise EmphasisError("key poses: positions and angles must be finite numbers")
    touching = np.zeros((f, 0), dtype=bool)
    if contacts is not None:
        touching = np.asarray(contacts)
        if touching.ndim != 2 or touching.shape[0] != f or touching.dtype != np.bool_:
            raise EmphasisError(f"key poses: contacts must be (F, E) booleans with F = {f} frames, "
                                f"got {touching.dtype} {touching.shape}")
    ends = np.zeros((f, 0, 3))
    if limb_ends is not None:
        ends = np.asarray(limb_ends, dtype=np.float64)
        if ends.ndim != 3 or ends.shape[0] != f or ends.shape[2] != 3:
            raise EmphasisError(f"key poses: limb ends must be (F, L, 3) with F = {f} frames, "
                                f"got {ends.shape}")
        if not np.isfinite(ends).all():
            raise EmphasisError("key poses: limb ends must be finite numbers")
    if first == f - 1:
        return np.array([first], dtype=np.intp)
    height = body_height(p[first:])
    raw = _raw_speed(p[first:], a[first:], fps, height)
    speed = _smoothed(raw, fps)
    n = speed.size
    starts, stops = _holds(raw, speed, fps)
    in_hold = np.zeros(n + 1, dtype=np.intp)
    np.add.at(in_hold, starts + 1, 1)
    np.add.at(in_hold, stops, -1)
    inside = np.cumsum(in_hold)[:n] > 0  # strictly between a hold's first and last frames
    extremes, relative = _extremes(speed)
    ranks = [np.full(extremes.size, WHOLE_BODY_RANK) + relative]
    frames = [extremes]
    dips = [relative]
    if ends.shape[1] and height > 0:
        limb = limb_speeds(ends[first:], height, fps)
        for k in range(limb.shape[1]):
            minima, limb_relative = _extremes(limb[:, k])
            frames.append(minima)
            dips.append(limb_relative)
            ranks.append(limb_relative)
    footfalls, lift_offs = contact_events(touching[first:])
    frames += [footfalls, lift_offs]
    dips += [np.ones(footfalls.size), np.ones(lift_offs.size)]  # beats: admitted at density 0
    ranks += [np.full(footfalls.size, FOOTFALL_RANK), np.full(lift_offs.size, LIFT_OFF_RANK)]
    found, relative, rank = np.concatenate(frames), np.concatenate(dips), np.concatenate(ranks)
    is_beat = np.arange(found.size) >= found.size - footfalls.size - lift_offs.size
    outside = ~inside[found]
    found, relative, rank, is_beat = found[outside], relative[outside], rank[outside], is_beat[outside]
    # Density at which an extreme's relative dip reaches the (falling) threshold.
    span = MIN_RELATIVE_DIP_COARSE - MIN_RELATIVE_DIP_FINE
    admitted = np.clip((MIN_RELATIVE_DIP_COARSE - relative) / span, 0.0, None)
    hold_ends = np.concatenate([starts, stops])
    hold_rank = HOLD_RANK + np.concatenate([stops - starts, stops - starts]) / n  # longer first
    candidates = np.concatenate([hold_ends, found]).astype(np.intp)
    factors = np.concatenate([np.ones(hold_ends.size), np.where(is_beat, BEAT_RATE_FACTOR, 1.0)])
    kept = select_candidates(candidates, np.concatenate([np.zeros(hold_ends.size), admitted]),
                   np.concatenate([hold_rank, rank]), factors, np.array([0, n - 1], dtype=np.intp), fps, d)
    return (kept + first).astype(np.intp)


def limb_ends_relative_to_root(skeleton: Skeleton, joints: npt.ArrayLike) -> FloatArray:
    """The limbs' end points relative to the root, for :func:`key_pose_frames`.

    Parameters
    ----------
    skeleton
        The rig.
    joints
        ``(F, N, 3)`` world joint positions of its ``N`` objects (``Pose.joint``).

    Returns
    -------
    ndarray
        ``(F, L, 3)``: every leaf object's joint (a toe, a finger tip, the head) minus
        its root object's joint (the travel), in skeleton order.
    """
    q = np.asarray(joints, dtype=np.float64)
    parents = skeleton.parent_index
    has_child = np.zeros(len(parents), dtype=bool)
    has_child[[parent for parent in parents if parent >= 0]] = True
    leaves, roots = [], []
    for leaf in np.flatnonzero(~has_child):
        root = int(leaf)
        while parents[root] >= 0:
            root = parents[root]
        if root != leaf:  # a lone root is no limb
            leaves.append(int(leaf))
            roots.append(root)
    return np.asarray(q[:, leaves] - q[:, roots], dtype=np.float64).reshape(q.shape[0], len(leaves), 3)


def _extremes(speed: FloatArray) -> tuple[IntArray, FloatArray]:
    """Local minima of ``speed`` admitted at some density, and their relative dips."""
    minima, dip = find_peaks(-speed, MIN_DIP)
    relative = dip / (speed[minima] + dip)
    deep = relative >= MIN_RELATIVE_DIP_FINE
    return np.asarray(minima[deep], dtype=np.intp), relative[deep]


def key_pose_curves(frames: npt.ArrayLike, values: npt.ArrayLike, indices: npt.ArrayLike,
                    hold_tolerance: npt.ArrayLike = 0.0) -> PackedCurves:
    """Key every channel at the shared key pose frames.

    Parameters
    ----------
    frames
        ``(F,)`` strictly increasing frame numbers of the capture.
    values
        ``(C, F)`` dense values, one channel per row.
    indices
        Sorted unique indices into ``frames`` (from :func:`key_pose_frames`).
    hold_tolerance
        Scalar or ``(C,)``. Where a channel's capture spans at most this much over a
        run of consecutive key intervals, the keys of the run all take the run's
        mid-range value, so the curve is flat there and the paper's key test sees a
        stop and a start (reaction and anticipation) instead of a drift. 0 (the
        default) keeps every key at its capture value.

    Returns
    -------
    PackedCurves
        ``C`` channels, each keyed at ``frames[indices]``.

    Raises
    ------
    EmphasisError
        If the shapes disagree or ``indices`` are not sorted unique frame indices.
    """
    t = np.asarray(frames, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64)
    idx = np.asarray(indices).reshape(-1)
    if v.ndim != 2 or v.shape[1] != t.size:
        raise EmphasisError(f"key pose curves: values must be (C, {t.size}), got {v.shape}")
    if idx.size == 0 or not np.issubdtype(idx.dtype, np.integer) or idx[0] < 0 or idx[-1] >= t.size \
            or np.any(np.diff(idx) <= 0):
        raise EmphasisError(f"key pose curves: indices must be sorted unique frame indices in [0, {t.size})")
    idx = idx.astype(np.intp)
    c = v.shape[0]
    tol = np.broadcast_to(np.asarray(hold_tolerance, dtype=np.float64), (c,))
    key_values = v[:, idx].copy()
    if idx.size >= 2 and np.any(tol > 0):
        # Range of every channel over every key interval [idx[k], idx[k + 1]].
        bounds = np.empty(2 * (idx.size - 1), dtype=np.intp)
        bounds[0::2] = idx[:-1]
        bounds[1::2] = idx[1:] + 1
        top = np.maximum.reduceat(v, bounds[bounds < t.size], axis=1)[:, 0::2][:, : idx.size - 1]
        low = np.minimum.reduceat(v, bounds[bounds < t.size], axis=1)[:, 0::2][:, : idx.size - 1]
        for ch in range(c):
            _flatten_holds(v[ch], idx, top[ch], low[ch], float(tol[ch]), key_values[ch])
    # pack_keys of a (C, F) mask set at ``idx`` in every channel, without the dense arrays
    # (tens of megabytes for a long take, filled and scanned with the interpreter lock held):
    # the same keys channel by channel, the same bytes.
    offsets = np.arange(c + 1, dtype=np.intp) * idx.size
    return PackedCurves(np.tile(t[idx], c), key_values.reshape(-1), offsets)


def _flatten_holds(series: FloatArray, idx: IntArray, top: FloatArray, low: FloatArray,
                   tolerance: float, out: FloatArray) -> None:
    """Set the keys of every run of still intervals to the run's mid-range (in ``out``)."""
    k = 0
    m = idx.size - 1
    while k < m:
        if top[k] - low[k] > tolerance:
            k += 1
            continue
        hi, lo, j = top[k], low[k], k + 1
        while j < m and max(hi, top[j]) - min(lo, low[j]) <= tolerance:
            hi, lo, j = max(hi, top[j]), min(lo, low[j]), j + 1
        out[k: j + 1] = (hi + lo) / 2.0
        # Key j ends this run; a still interval right after it would move it again.
        k = j + 1

