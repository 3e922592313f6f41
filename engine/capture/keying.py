"""From dense capture to an editable motion: clean angles, calibration, contacts, keys.

The steps, in order (``docs/bvh.md`` explains each):

1. **Clean angles** (:mod:`engine.capture.euler`): per joint, frame by frame, the Euler
   triple of the same rotation nearest the previous frame, so flips and wraps in the
   file never look like motion.
2. **Calibration frames** (:mod:`engine.capture.calibration`): a leading rest or T-pose
   the capture leaves with a jump is kept out of the keys (and so out of the emphasis:
   before the first key the emphasised curve equals the capture) and out of the contacts.
3. **Contacts** (:mod:`engine.capture.contacts`): the frames where the feet are
   planted, as intervals per foot, so the emphasis can keep them there; found on the
   pose of the cleaned angles, from the first frame after the calibration on.
4. **Keys** per the keys mode: ``poses`` (the default for capture: whole-body key
   poses shared by every channel, :mod:`engine.capture.key_poses`, on the same pose,
   with the contacts' footfalls and lift-offs and the extremes of the limbs' end
   points relative to the root as beats), ``auto``, ``all`` or ``every:N``
   (:mod:`engine.capture.key_extraction`), from the first frame after the calibration
   on. Re-keying (:func:`rekey`) uses the capture's stored contacts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from engine.capture.calibration import leading_calibration_frames
from engine.capture.contacts import feet_and_contacts
from engine.capture.euler import continuous_euler_many
from engine.capture.key_extraction import (
    HOLD_SECONDS,
    REVERSAL_PROMINENCE,
    ROTATION_TOLERANCE,
    TRANSLATION_TOLERANCE_FRACTION,
    KeySpec,
    extract_keys,
)
from engine.capture.key_poses import key_pose_curves, key_pose_frames, limb_ends_relative_to_root
from engine.errors import EmphasisError
from engine.model.curves import Channel, IntArray, PackedCurves
from engine.model.loops import dense_loop_kind
from engine.model.motion import Capture, ChannelKey, Motion
from engine.model.planting import Interval, intervals_from_mask
from engine.model.skeleton import AXES, JointPositions, Pose, Skeleton, forward_kinematics, joint_positions
from engine.signal import sorted_unique
from engine.types import BoolArray, FloatArray

#: Where a channel's capture spans at most this many degrees over consecutive key
#: poses, those keys share one value (a hold the paper's test sees as stop and start).
POSE_HOLD_DEGREES = 0.5


@dataclass(frozen=True)
class CaptureKeys:
    """What :func:`key_capture` makes of dense data: the keys and the cleaned capture."""

    rotations: dict[ChannelKey, Channel]
    translations: dict[ChannelKey, Channel]
    capture: Capture
    #: Whether the clip loops (found by :func:`capture_loops`, or as the caller said).
    loop: bool = False


def clean_rotations(skeleton: Skeleton, rotations: Mapping[ChannelKey, npt.ArrayLike]
                    ) -> dict[ChannelKey, FloatArray]:
    """Each joint's dense rotations as the continuous Euler triples of the same rotations.

    Parameters
    ----------
    skeleton
        Gives each object's rotation order.
    rotations
        ``(object, axis)`` to ``(F,)`` degrees, all the same length (not modified).
        Axes a joint has no channel for are zero, and stay so only if the cleaned
        triple keeps them zero: a joint missing an axis is cleaned by unwrapping alone.

    Returns
    -------
    dict
        The same keys, new read-only arrays: per frame, the triple of the same
        rotation nearest the previous frame's (:func:`engine.capture.euler.continuous_euler_many`).
    """
    out: dict[ChannelKey, FloatArray] = {}
    by_object: dict[str, dict[str, FloatArray]] = {}
    for (obj, axis), series in rotations.items():
        by_object.setdefault(obj, {})[axis] = np.asarray(series, dtype=np.float64)
    full = [obj for obj, axes in by_object.items() if len(axes) == 3]
    if full:
        stacked = np.stack([[by_object[obj][a] for a in AXES] for obj in full], axis=-1)  # (3, F, J)
        angles = np.ascontiguousarray(stacked.transpose(1, 2, 0))  # (F, J, 3)
        orders = [skeleton.object(obj).rotation_order for obj in full]
        cleaned = continuous_euler_many(angles, orders)
        for j, obj in enumerate(full):
            for k, axis in enumerate(AXES):
                out[(obj, axis)] = np.ascontiguousarray(cleaned[:, j, k])
    for obj, axes in by_object.items():
        if len(axes) < 3:
            # Fewer than three channels: another triple of the same rotation would need
            # an axis the file cannot hold, so only whole turns are removed.
            for axis, series in axes.items():
                out[(obj, axis)] = np.unwrap(series, period=360.0) if series.size > 1 else series.copy()
    for series in out.values():
        series.setflags(write=False)
    return {key: out[key] for key in rotations}


def _angles(skeleton: Skeleton, rotations: Mapping[ChannelKey, FloatArray], frames: int) -> FloatArray:
    angles = np.zeros((frames, len(skeleton), 3))
    for (obj, axis), series in rotations.items():
        angles[:, skeleton.index(obj), AXES.index(axis)] = series
    return angles


def _translations(skeleton: Skeleton, translations: Mapping[ChannelKey, FloatArray], frames: int
                  ) -> FloatArray | None:
    if not translations:
        return None
    out = np.zeros((frames, len(skeleton), 3))
    for (obj, axis), series in translations.items():
        out[:, skeleton.index(obj), AXES.index(axis)] = series
    return out


def _extent(skeleton: Skeleton) -> float:
    rest = forward_kinematics(skeleton, np.zeros((1, len(skeleton), 3)))
    points = np.concatenate([rest.joint[0], rest.far_end[0]])
    return float(np.ptp(points, axis=0).max())


def capture_loop_kind(skeleton: Skeleton, rotations: Mapping[ChannelKey, FloatArray],
                      translations: Mapping[ChannelKey, FloatArray], frames: int,
                      calibration: int = 0) -> str | None:
    """How a dense capture of ``frames`` frames loops (:func:`engine.model.loops.dense_loop_kind`):
    ``"closed"``, ``"open"`` or None. A capture with calibration frames does not loop."""
    if calibration or frames < 2:
        return None
    return dense_loop_kind(skeleton, _angles(skeleton, rotations, frames),
                           _translations(skeleton, translations, frames))


def capture_loops(skeleton: Skeleton, rotations: Mapping[ChannelKey, FloatArray],
                  translations: Mapping[ChannelKey, FloatArray], frames: int, calibration: int = 0) -> bool:
    """Whether a dense capture of ``frames`` frames is a loop (:func:`capture_loop_kind` is not None)."""
    return capture_loop_kind(skeleton, rotations, translations, frames, calibration) is not None


def closed_loop(skeleton: Skeleton, frames: FloatArray, rotations: Mapping[ChannelKey, FloatArray],
                translations: Mapping[ChannelKey, FloatArray]
                ) -> tuple[FloatArray, dict[ChannelKey, FloatArray], dict[ChannelKey, FloatArray]]:
    """An open loop (its last frame one frame short of its first) closed: one frame added
    after the last, one frame step on, with the first pose again (each angle the first's
    plus the whole turns the channel made over the clip); a root's translation continues
    with the clip's travel per frame (``(last - first) / (F - 1)`` on from the last), any
    other translation is its first value. At least two frames (the caller's obligation).
    New read-only arrays."""
    f = frames.size
    step = float(frames[-1] - frames[-2])
    out_frames = np.append(frames, frames[-1] + step)
    out_frames.setflags(write=False)
    roots = {o.name for o in skeleton.objects if o.parent is None}

    def appended(series: FloatArray, value: float) -> FloatArray:
        out = np.append(series, value)
        out.setflags(write=False)
        return out

    rot = {key: appended(s, float(s[0] + 360.0 * np.round((s[-1] - s[0]) / 360.0)))
           for key, s in rotations.items()}
    trans = {key: appended(s, float(s[-1] + (s[-1] - s[0]) / (f - 1)) if key[0] in roots else float(s[0]))
             for key, s in translations.items()}
    return out_frames, rot, trans


def _wrapped_key_poses(joints: FloatArray, flat: FloatArray, fps: float, density: float,
                       contacts: BoolArray | None = None, limb_ends: FloatArray | None = None) -> IntArray:
    """:func:`key_pose_frames` of a looping clip (frame ``F - 1`` is frame 0 again): found on
    the clip with half a period of its own frames wrapped on each side, shifted by the
    clip's change over one period so the speed runs on across the seam, then brought back.
    The seam (frames 0 and ``F - 1``) is always a key, as the ends of any clip are: the
    curves need a key at each end, and the emphasis classifies them with their neighbours
    across the seam; but no other key is placed or kept out because the clip ends there."""
    f = joints.shape[0]
    cycle = f - 1
    half = cycle // 2
    if half < 1:
        return np.arange(f, dtype=np.intp)
    before = np.arange(cycle - half, cycle)
    after = np.arange(1, half + 1)
    joint_step = joints[-1] - joints[0]
    angle_step = flat[-1] - flat[0]
    wrapped_joints = np.concatenate([joints[before] - joint_step, joints, joints[after] + joint_step])
    wrapped_flat = np.concatenate([flat[before] - angle_step, flat, flat[after] + angle_step])
    # The contacts and the limbs' ends (relative to the root: no travel to shift) wrap as they are.
    def wrapped(a: npt.NDArray[np.generic] | None) -> npt.NDArray[np.generic] | None:
        return None if a is None else np.concatenate([a[before], a, a[after]])

    wrapped_contacts, wrapped_ends = wrapped(contacts), wrapped(limb_ends)
    found = key_pose_frames(wrapped_joints, wrapped_flat, fps, density, 0, contacts=wrapped_contacts,
                            limb_ends=wrapped_ends) - half
    inside = found[(found > 0) & (found < f - 1)]
    return sorted_unique(np.concatenate([[0, f - 1], inside])).astype(np.intp)


def _keys(skeleton: Skeleton, frames: FloatArray, rotations: Mapping[ChannelKey, FloatArray],
          translations: Mapping[ChannelKey, FloatArray], fps: float, spec: KeySpec, first: int,
          contacts: BoolArray, pose: Pose | JointPositions | None = None, loop: bool = False
          ) -> tuple[dict[ChannelKey, Channel], dict[ChannelKey, Channel]]:
    """Keys of every channel from frame ``first`` on (see the module notes, step 4).

    ``contacts`` is the capture's ``(F, E)`` contact mask (step 3) and ``pose`` its
    pose at every frame (computed here when None), both from the same cleaned angles;
    ``loop``: the clip loops (its key poses are found across the seam).
    """
    f = frames.size
    rot_keys, trans_keys = list(rotations), list(translations)
    all_keys = [*rot_keys, *trans_keys]
    if not all_keys:
        return {}, {}
    stacked = np.array([*(rotations[k] for k in rot_keys), *(translations[k] for k in trans_keys)]
                       ).reshape(len(all_keys), f)
    trans_tol = max(_extent(skeleton), 1.0) * TRANSLATION_TOLERANCE_FRACTION
    is_rotation = np.arange(len(all_keys)) < len(rot_keys)
    tolerance = np.where(is_rotation, ROTATION_TOLERANCE, trans_tol)
    packed: PackedCurves
    if spec.mode == "poses":
        if pose is None:
            pose = _pose(skeleton, rotations, translations, f)
        flat = stacked[: len(rot_keys)].T
        limb_ends = limb_ends_relative_to_root(skeleton, pose.joint)
        if loop and first == 0 and f >= 3:
            indices = _wrapped_key_poses(pose.joint, flat, fps, spec.density, contacts, limb_ends)
        else:
            indices = key_pose_frames(pose.joint, flat, fps, spec.density, first, contacts=contacts,
                                      limb_ends=limb_ends)
        hold = np.where(is_rotation, POSE_HOLD_DEGREES, trans_tol * POSE_HOLD_DEGREES / ROTATION_TOLERANCE)
        packed = key_pose_curves(frames, stacked, indices, hold)
    else:
        prominence = np.where(is_rotation, REVERSAL_PROMINENCE,
                              trans_tol * REVERSAL_PROMINENCE / ROTATION_TOLERANCE)
        packed = extract_keys(frames[first:], stacked[:, first:], spec, tolerance,
                              hold_frames=max(2, round(HOLD_SECONDS * fps)), reversal_prominence=prominence)
    out_rot: dict[ChannelKey, Channel] = {}
    out_trans: dict[ChannelKey, Channel] = {}
    for c, key in enumerate(all_keys):
        (out_rot if c < len(rot_keys) else out_trans)[key] = packed.channel(c)
    return out_rot, out_trans


def _pose(skeleton: Skeleton, rotations: Mapping[ChannelKey, FloatArray],
          translations: Mapping[ChannelKey, FloatArray], frames: int) -> JointPositions:
    """The capture's joints and far ends at every frame, from the cleaned angles (its
    analysis needs no rotations: :func:`~engine.model.skeleton.joint_positions`)."""
    return joint_positions(skeleton, _angles(skeleton, rotations, frames),
                           _translations(skeleton, translations, frames))


def _contact_mask(skeleton: Skeleton, pose: JointPositions, fps: float, first: int
                  ) -> tuple[tuple[str, ...], BoolArray]:
    """The feet and their ``(F, E)`` contacts on ``pose`` (step 3)."""
    # From the motion: the limbs that touch (foot_effectors) and when (detect_contacts), one analysis.
    return feet_and_contacts(skeleton, pose, fps, first)


def _contact_intervals(feet: Sequence[str], mask: BoolArray, frames: FloatArray
                       ) -> dict[str, tuple[Interval, ...]]:
    found = {name: intervals_from_mask(mask[:, e], frames) for e, name in enumerate(feet)}
    return {name: spans for name, spans in found.items() if spans}


def _mask_from_intervals(contacts: Mapping[str, Sequence[Interval]], frames: FloatArray) -> BoolArray:
    """``(F, E)`` booleans of a capture's stored contacts, one column per foot."""
    mask = np.zeros((frames.size, len(contacts)), dtype=bool)
    for e, spans in enumerate(contacts.values()):
        for start, stop in spans:
            mask[(frames >= start) & (frames <= stop), e] = True
    return mask


def key_capture(skeleton: Skeleton, frames: npt.ArrayLike, rotations: Mapping[ChannelKey, npt.ArrayLike],
                translations: Mapping[ChannelKey, npt.ArrayLike], fps: float, spec: KeySpec,
                loop: bool | None = None) -> CaptureKeys:
    """Clean, analyse and key dense capture (the module's four steps).

    Parameters
    ----------
    skeleton
        The rig; every channel's object is in it (the caller's obligation).
    frames
        ``(F,)`` frame numbers, ``0 .. F-1`` for a BVH file.
    rotations, translations
        ``(object, axis)`` to ``(F,)`` dense degrees as read (wrapped or flipped as the
        file has them) and translations (added to the joint offsets). Not modified.
    fps
        Frames per second (> 0).
    spec
        The keys mode.
    loop
        Whether the clip loops: None (the default) finds out (:func:`capture_loops`); True
        or False says so. A looping clip's key poses are found across its seam.

    Returns
    -------
    CaptureKeys
        The keys of every channel, and the :class:`~engine.model.motion.Capture` with
        the cleaned rotations, the calibration frame count, the contacts and the keys
        as its baseline; whether it loops.

    Raises
    ------
    EmphasisError
        For no frames.
    """
    t = np.asarray(frames, dtype=np.float64).reshape(-1)
    if t.size == 0:
        raise EmphasisError("no frames to extract keys from")
    clean = clean_rotations(skeleton, rotations)
    trans = {k: np.asarray(v, dtype=np.float64) for k, v in translations.items()}
    for series in trans.values():
        series.setflags(write=False)
    orders = [o.rotation_order for o in skeleton.objects]
    calibration = leading_calibration_frames(_angles(skeleton, clean, t.size), orders, fps).frames
    kind = capture_loop_kind(skeleton, clean, trans, t.size, calibration)
    if loop is None:
        loop = kind is not None
    if loop and kind == "open":
        # The last frame is one short of the first: closed by the first pose again, so the
        # seam is a key at both ends like any loop's (docs/bvh.md, "Loops").
        t, clean, trans = closed_loop(skeleton, t, clean, trans)
    pose = _pose(skeleton, clean, trans, t.size)
    feet, mask = _contact_mask(skeleton, pose, fps, calibration)
    rot_keys, trans_keys = _keys(skeleton, t, clean, trans, fps, spec, calibration, mask, pose, loop)
    capture = Capture(t, clean, trans, baseline=dict(rot_keys), calibration_frames=calibration,
                      contacts=_contact_intervals(feet, mask, t))
    return CaptureKeys(rot_keys, trans_keys, capture, loop)


def rekey(motion: Motion, spec: KeySpec) -> Motion:
    """``motion`` keyed afresh from its capture with keys mode ``spec``.

    The new keys replace every channel's keys (edits to them are dropped) and become
    the capture's baseline; the cleaned capture, its calibration frames and contacts,
    the settings and the planting are kept.

    Parameters
    ----------
    motion
        A motion with a capture (not modified).
    spec
        The keys mode.

    Raises
    ------
    EmphasisError
        When ``motion`` has no capture.
    """
    cap = motion.capture
    if cap is None:
        raise EmphasisError("only motion capture can be re-keyed: this motion has no capture")
    t = np.asarray(cap.frames, dtype=np.float64)
    rot_keys, trans_keys = _keys(motion.skeleton, t, cap.rotations, cap.translations, motion.fps, spec,
                                 cap.calibration_frames, _mask_from_intervals(cap.contacts, t),
                                 loop=motion.loop)
    kept_rot = {k: v for k, v in motion.rotations.items() if k not in rot_keys}
    kept_trans = {k: v for k, v in motion.translations.items() if k not in trans_keys}
    return replace(motion, rotations={**kept_rot, **rot_keys}, translations={**kept_trans, **trans_keys},
                   capture=replace(cap, baseline=dict(rot_keys)))


def per_joint(skeleton: Skeleton, rotations: Mapping[ChannelKey, FloatArray], frames: int) -> FloatArray:
    """``(F, N, 3)`` angles from per-channel series (axes without a series are 0)."""
    return _angles(skeleton, rotations, frames)


__all__: Sequence[str] = ("CaptureKeys", "capture_loop_kind", "capture_loops", "clean_rotations",
                          "closed_loop", "key_capture", "per_joint", "rekey")
