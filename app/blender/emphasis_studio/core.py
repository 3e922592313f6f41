"""The add-on's engine side, free of ``bpy``: Blender F-curve keys in, the engine's
emphasised curves out (importable and tested without Blender).

Mapping (see ``docs/blender.md``):

- every bone is one skeleton object, its offset the head's rest position in the
  parent bone's rest frame, its segment along the bone's +Y by its length;
- an Euler bone's ``rotation_euler`` F-curves are its channels as they are (Blender's
  ``"XYZ"`` mode is ``R = Rz Ry Rx``, the engine's ``"ZYX"``: the order letters reverse),
  in degrees; ``location`` F-curves are its translation channels; their keys keep their
  interpolation (Bézier with its handles, linear, constant; the easings follow the
  engine's PCHIP) (:func:`fcurve_keys`): the engine's curve is Blender's;
- a quaternion (or axis-angle) bone's keys (the union of its four curves' key frames)
  become Euler triples in the order farthest from gimbal lock, continuous from key to
  key (:func:`engine.capture.euler.continuous_euler_many`); the result goes back as
  quaternions, continuous in sign;
- the shape emphasis (a size per bone) becomes bone scale: Blender bones inherit their
  parent's scale, so a bone is keyed ``size / parent size`` and keeps its own size, as in
  the engine;
- with ``preserve_volume`` (:mod:`engine.method.volume`) a bone of size ``s`` is keyed per
  axis, ``(c, s, c)`` with ``c = 1 / sqrt(s)`` (Blender bones point along their local +Y),
  so its volume factor ``sx sy sz`` is 1. A per-axis parent scale would shear a child that
  inherits it in full, so the children of such bones inherit Blender's "Average" scale
  (the cube root of the parent's volume factor: 1) and are keyed their own ``(c, s, c)``
  (:attr:`Output.average_inherit`); their heads follow the parent's scaled end, and a head
  off the parent's axis gets ``location`` keys that put it where the uniform scale would.

Capture (:func:`is_dense`, :func:`capture_motion`, :func:`capture_output`): an action
with a key on most frames (Blender's BVH importer keys every channel on every frame) is
motion capture, and goes through the standalone tool's pipeline
(:func:`engine.capture.keying.key_capture`: clean angles, calibration frames, key poses,
contacts) and the planted feet of :func:`engine.method.emphasis.sample`. For that the
bones' rest orientations are baked into the engine's joint rotations: an engine object's
local rotation is ``rest @ pose`` (``rest`` the bone's rest orientation in its parent
bone's rest frame; for a root bone, in the world, the armature object's rotation
included) and its translation ``rest @ location``, so the engine's forward kinematics is
Blender's world space and the feet are planted on Blender's floor. The result goes back
as ``rest.T @ rotation`` in the bone's own rotation mode, each frame's Euler triple the
one nearest the action's own.

Keyframed (sparse) actions: the engine has no bone rest rotations there, so the forward
kinematics it uses for the shape emphasis' open/close sign sees the bones' offsets but not
their rest orientations; the per-channel emphasis (anticipation, turn, reaction) does not
depend on them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

from engine.capture.euler import (
    continuous_euler_many,
    euler_from_matrices,
    matrices_from_euler,
    matrices_from_euler_many,
    orders_farthest_from_lock,
)
from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, parse_keys_mode
from engine.capture.keying import key_capture
from engine.formats.gltf import continuous_quaternions, quaternions_from_matrices
from engine.formats.gltf_import import quaternion_matrices
from engine.method.emphasis import EmphasisResult, emphasize, emphasize_after, sample
from engine.method.volume import cross_section
from engine.model.bezier import (
    ALIGNED,
    AUTO,
    AUTO_CLAMPED,
    FREE,
    LEFT_DV,
    LEFT_TYPE,
    RIGHT_DV,
    RIGHT_TYPE,
    VECTOR,
    handle_rows,
)
from engine.model.curves import BEZIER, CONSTANT, INHERIT, LINEAR
from engine.model.curves import Channel as Channel  # the add-on writes its keys
from engine.model.extrapolation import CONSTANT_EXTRAPOLATION, CYCLE, CYCLE_OFFSET, LINEAR_EXTRAPOLATION
from engine.model.motion import ChannelKey, Motion
from engine.model.presets import PRESETS as ENGINE_PRESETS
from engine.model.settings import EmphasisSettings as EmphasisSettings  # the add-on builds it
from engine.model.skeleton import AXES, Segment, Skeleton, SkeletonObject

FloatArray = npt.NDArray[np.float64]

#: The paper's rates (the engine's defaults, :class:`EmphasisSettings`); the engine has no such preset.
PAPER = "paper"
#: name -> (t_rate, a_rate, shape_rate): "paper", then the engine's presets
#: (:data:`engine.model.presets.PRESETS`: subtle, cartoony, extreme), as the studio and the CLI have them.
PRESETS: dict[str, tuple[float, float, float]] = {
    PAPER: (EmphasisSettings().t_rate, EmphasisSettings().a_rate, EmphasisSettings().shape_rate),
    **ENGINE_PRESETS,
}
PRESET_LABELS = {PAPER: "Paper (default)", **{name: name.capitalize() for name in ENGINE_PRESETS}}
EFFECTS = ("anticipation", "turn", "reaction", "stretch", "squash")
#: Order a quaternion bone's Euler triples start from (Blender's "XYZ" Euler).
QUATERNION_ORDER = "ZYX"


def engine_order(blender_mode: str) -> str:
    """The engine's rotation order of a Blender Euler ``rotation_mode`` ("XYZ" -> "ZYX")."""
    return blender_mode[::-1]


@dataclass(frozen=True)
class Bone:
    """One bone as the add-on reads it from the armature."""

    name: str
    parent: str | None
    offset: tuple[float, float, float]  # head at rest in the parent bone's rest frame
    length: float
    rotation_mode: str  # "XYZ".."ZYX", "QUATERNION" or "AXIS_ANGLE"
    #: The rest orientation in the parent bone's rest frame (rows of the 3x3 matrix);
    #: Blender applies ``location`` in it.
    rest: tuple[tuple[float, float, float], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    #: Whether the bone is selected (the panel can emphasise the selected bones only).
    selected: bool = True
    #: Blender's per-axis rotation locks (x, y, z): a locked axis keeps the action's values.
    lock_rotation: tuple[bool, bool, bool] = (False, False, False)


@dataclass(frozen=True)
class Keys:
    """One F-curve's keys: frames and values (radians for rotations); per key the engine's
    interpolation code of the interval it starts and its handle rows
    (:mod:`engine.model.bezier`, values in the curve's units), None when the keys have
    none (:func:`fcurve_keys`)."""

    frames: FloatArray
    values: FloatArray
    modes: npt.NDArray[np.int8] | None = None
    handles: FloatArray | None = None
    #: The engine's ``(pre, post)`` infinity codes (:func:`engine_extrapolation`).
    extrapolation: tuple[int, int] = (0, 0)


#: The engine's infinity modes as a Cycles F-modifier side (``mode_before`` / ``mode_after``);
#: constant and linear are the F-curve's own ``extrapolation`` instead (the side "NONE").
CYCLES_MODES = {CYCLE: "REPEAT", CYCLE_OFFSET: "REPEAT_OFFSET"}
_FROM_CYCLES = {"REPEAT": CYCLE, "REPEAT_OFFSET": CYCLE_OFFSET}
_EXTENDS = {"CONSTANT": CONSTANT_EXTRAPOLATION, "LINEAR": LINEAR_EXTRAPOLATION}


@dataclass(frozen=True)
class Modifier:
    """What the add-on reads of one F-modifier (``fcurve.modifiers``), bpy-free."""

    type: str  # "CYCLES", "NOISE", "GENERATOR", ...
    mode_before: str = "NONE"  # Cycles: "NONE", "REPEAT", "REPEAT_OFFSET", "MIRROR"
    mode_after: str = "NONE"
    cycles_before: int = 0  # Cycles: 0 = forever
    cycles_after: int = 0
    restricted: bool = False  # use_restricted_range
    influence: bool = False  # use_influence
    muted: bool = False


def blender_extrapolation(extrapolation: tuple[int, int]) -> tuple[str, tuple[str, str] | None, list[str]]:
    """An engine channel's ``(pre, post)`` infinity as Blender's: the F-curve's
    ``extrapolation`` ("CONSTANT" or "LINEAR"), the Cycles modifier's ``(mode_before,
    mode_after)`` (None: no modifier; a side that does not repeat is "NONE" and follows the
    F-curve's extrapolation) and notes (Blender has one extrapolation per F-curve: a linear
    side beside a constant one is written linear on both, said in a note)."""
    pre, post = extrapolation
    cycles = None
    if pre in CYCLES_MODES or post in CYCLES_MODES:
        cycles = (CYCLES_MODES.get(pre, "NONE"), CYCLES_MODES.get(post, "NONE"))
    own = {side for side in extrapolation if side not in CYCLES_MODES}
    notes = []
    if own == {CONSTANT_EXTRAPOLATION, LINEAR_EXTRAPOLATION}:
        notes.append("one side linear and the other constant: Blender has one extrapolation per F-curve, "
                     "written linear on both")
    extend = "LINEAR" if LINEAR_EXTRAPOLATION in own else "CONSTANT"
    return extend, cycles, notes


def engine_extrapolation(extend: str, modifiers: Sequence[Modifier]) -> tuple[tuple[int, int], list[str]]:
    """An F-curve's extrapolation and F-modifiers as the engine's ``(pre, post)`` infinity, and
    a note for each thing the engine cannot represent (never silence): a Cycles modifier with
    a restricted frame range, an influence or a count of cycles (the engine repeats for ever:
    read as unlimited), a Mirror side (read as the F-curve's own extrapolation), a second
    Cycles modifier and any other modifier (left out: the engine's curve is the keys')."""
    own = _EXTENDS.get(extend, CONSTANT_EXTRAPOLATION)
    pre = post = own
    notes: list[str] = []
    cycles_seen = False
    for m in modifiers:
        if m.muted:
            notes.append(f"a muted {m.type.title()} modifier left out")
            continue
        if m.type != "CYCLES" or cycles_seen:
            notes.append(f"a {m.type.title()} modifier left out (the engine has no such modifier)"
                         if m.type != "CYCLES" else "a second Cycles modifier left out")
            continue
        cycles_seen = True
        if m.restricted:
            notes.append("a Cycles modifier's restricted frame range read as the whole curve")
        if m.influence:
            notes.append("a Cycles modifier's influence read as full")
        if m.cycles_before or m.cycles_after:
            notes.append(f"a Cycles modifier's count ({m.cycles_before} before, {m.cycles_after} after) "
                         "read as repeating for ever")
        for side, mode in ((0, m.mode_before), (1, m.mode_after)):
            if mode == "MIRROR":
                notes.append("a Cycles modifier's Repeat Mirrored read as the F-curve's extrapolation")
            elif mode in _FROM_CYCLES:
                if side == 0:
                    pre = _FROM_CYCLES[mode]
                else:
                    post = _FROM_CYCLES[mode]
    return (pre, post), notes


#: Blender's keyframe interpolation values (``BEZT_IPO_*``, as ``foreach_get`` gives them) with
#: an engine mode; the easings (sine, back, elastic...) have none: they follow the engine's PCHIP.
BLENDER_INTERPOLATIONS = {0: CONSTANT, 1: LINEAR, 2: BEZIER}
#: Blender's handle types (``HD_*``: free, auto, vector, aligned, auto-clamped) as the engine's.
BLENDER_HANDLE_TYPES = {0: FREE, 1: AUTO, 2: VECTOR, 3: ALIGNED, 4: AUTO_CLAMPED}
#: The engine's interpolation codes and handle types as Blender's enum names (writing back).
ENGINE_INTERPOLATIONS = {CONSTANT: "CONSTANT", LINEAR: "LINEAR", BEZIER: "BEZIER", INHERIT: "BEZIER"}
ENGINE_HANDLE_TYPES = {AUTO_CLAMPED: "AUTO_CLAMPED", AUTO: "AUTO", VECTOR: "VECTOR", ALIGNED: "ALIGNED",
                       FREE: "FREE"}


def fcurve_keys(co: npt.ArrayLike, interpolation: npt.ArrayLike, left: npt.ArrayLike, right: npt.ArrayLike,
                left_type: npt.ArrayLike, right_type: npt.ArrayLike, smoothing_none: bool) -> Keys:
    """An F-curve's keys as the engine takes them, from its keyframe points' arrays (``(n, 2)``
    ``co``, ``handle_left``, ``handle_right``; ``(n,)`` Blender enum values of ``interpolation``,
    ``handle_left_type``, ``handle_right_type``).

    The engine recomputes automatic handles as Blender does with ``auto_smoothing`` "NONE"
    (``smoothing_none``); under Blender's other smoothing ("Continuous Acceleration", the
    default for new curves) each key's handles are taken where Blender has them, as free
    handles, so the engine's curve is Blender's either way.
    """
    points = np.asarray(co, dtype=np.float64).reshape(-1, 2)
    frames, values = points[:, 0].copy(), points[:, 1].copy()
    codes = np.asarray(interpolation).reshape(-1)
    modes = np.array([BLENDER_INTERPOLATIONS.get(int(i), INHERIT) for i in codes], dtype=np.int8)
    if not modes.any():
        return Keys(frames, values)
    if not np.any(modes == BEZIER):
        return Keys(frames, values, modes)
    if smoothing_none:
        lt = [BLENDER_HANDLE_TYPES.get(int(t), AUTO_CLAMPED) for t in np.asarray(left_type).reshape(-1)]
        rt = [BLENDER_HANDLE_TYPES.get(int(t), AUTO_CLAMPED) for t in np.asarray(right_type).reshape(-1)]
    else:
        lt = rt = [FREE] * frames.size
    rows = handle_rows(np.asarray(left, dtype=np.float64).reshape(-1, 2),
                       np.asarray(right, dtype=np.float64).reshape(-1, 2), lt, rt, frames, values)
    return Keys(frames, values, modes, rows)


def _channel(keys: Keys, scale: float = 1.0) -> Channel:
    """The engine channel of ``keys``, its values (and handle values) times ``scale``."""
    handles = None
    if keys.handles is not None:
        handles = keys.handles.copy()
        handles[:, [LEFT_DV, RIGHT_DV]] *= scale
    return Channel.make(keys.frames, keys.values * scale, keys.modes, handles, keys.extrapolation)


def blender_keys(channel: Channel, scale: float = 1.0) -> dict[str, object]:
    """What :func:`fcurve_keys` reads, for ``channel`` (values times ``scale``): ``co``,
    ``handle_left``, ``handle_right`` (``(n, 2)``, the handles where the engine evaluates
    them) and the Blender enum names ``interpolation``, ``handle_left_type``,
    ``handle_right_type`` (lists), to write back; an inheriting key is Bézier with
    auto-clamped handles (the curve Blender draws through the engine's PCHIP keys' nearest)."""
    rows = channel.handle_rows()
    points = channel.handle_points()
    points[:, [1, 3]] *= scale
    return {
        "co": np.column_stack([channel.times, channel.values * scale]),
        "handle_left": points[:, 0:2], "handle_right": points[:, 2:4],
        "interpolation": [ENGINE_INTERPOLATIONS[int(m)] for m in channel.mode_codes()],
        "handle_left_type": [ENGINE_HANDLE_TYPES[int(t)] for t in rows[:, LEFT_TYPE]],
        "handle_right_type": [ENGINE_HANDLE_TYPES[int(t)] for t in rows[:, RIGHT_TYPE]],
        "extrapolation": channel.extrapolation,
    }


def output_extrapolation(out: Output, bone: str, prop: str, index: int) -> tuple[tuple[int, int], bool]:
    """The infinity of the engine channel behind ``out``'s curve ``(bone, prop, index)`` (an
    Euler rotation or a location; others: constant) and whether ``out``'s frames span exactly
    its keys (then its baked keys repeat with the channel's period: the modes can be written
    on them as they are)."""
    motion = out.result.motion
    key = (bone, AXES[index]) if index < 3 else None
    channel = None
    if key is not None and prop == "rotation_euler" and not out.capture:
        channel = motion.rotations.get(key)
    elif key is not None and prop == "location" and not out.capture:
        channel = motion.translations.get(key)
    if channel is None:
        return (0, 0), True
    frames = out.frames
    spans = bool(frames.size) and float(frames[0]) == float(channel.times[0]) \
        and float(frames[-1]) == float(channel.times[-1])
    return channel.extrapolation, spans


@dataclass
class Rig:
    """Bones, and per bone the key lists read from the action.

    ``euler`` and ``location`` map ``(bone, index)`` to keys; ``quaternion`` maps a bone
    to ``(frames, (K, 4) w, x, y, z)`` sampled at the union of its curves' key frames.
    """

    bones: list[Bone]
    fps: float
    euler: dict[tuple[str, int], Keys] = field(default_factory=dict)
    location: dict[tuple[str, int], Keys] = field(default_factory=dict)
    quaternion: dict[str, tuple[FloatArray, FloatArray]] = field(default_factory=dict)
    #: Per axis-angle bone, ``(frames, (K, 4) angle (radians), x, y, z)``.
    axis_angle: dict[str, tuple[FloatArray, FloatArray]] = field(default_factory=dict)
    #: The armature object's world rotation (rows); a root bone's rest is taken in the world.
    world: tuple[tuple[float, float, float], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    #: The armature object's world position (a root bone's head is offset by it).
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)


def skeleton_of(bones: Sequence[Bone], orders: Mapping[str, str]) -> Skeleton:
    """The engine skeleton of ``bones`` with each bone's engine rotation order."""
    objects = []
    for b in bones:
        width = max(0.15 * b.length, 1e-4)
        segment = Segment(b.length, width, width, (0.0, 1.0, 0.0))
        objects.append(SkeletonObject(b.name, b.parent, b.offset, segment, orders[b.name]))
    return Skeleton.build(objects)


def motion_of(rig: Rig, settings: EmphasisSettings) -> Motion:
    """The engine motion of ``rig``'s keys with ``settings`` (see the module docstring)."""
    orders: dict[str, str] = {}
    rotations: dict[ChannelKey, Channel] = {}
    translations: dict[ChannelKey, Channel] = {}
    for b in rig.bones:
        if b.rotation_mode in ("QUATERNION", "AXIS_ANGLE"):
            orders[b.name] = QUATERNION_ORDER
            source = quaternion_keys(rig, b)
            if source is not None:
                frames, wxyz = source
                order, angles = quaternion_euler(wxyz)
                orders[b.name] = order
                for k, axis in enumerate(AXES):
                    rotations[(b.name, axis)] = Channel.make(frames, angles[:, k])
        else:
            orders[b.name] = engine_order(b.rotation_mode)
            for k, axis in enumerate(AXES):
                keys = rig.euler.get((b.name, k))
                if keys is not None:
                    rotations[(b.name, axis)] = _channel(keys, math.degrees(1.0))
        for k, axis in enumerate(AXES):
            keys = rig.location.get((b.name, k))
            if keys is not None:
                translations[(b.name, axis)] = _channel(keys)
    if not rotations and not translations:
        raise ValueError("the action has no rotation or location keys on the armature's bones")
    return Motion(skeleton_of(rig.bones, orders), rotations, rig.fps, settings=settings,
                  translations=translations, source={"format": "blender"})


def quaternion_keys(rig: Rig, bone: Bone) -> tuple[FloatArray, FloatArray] | None:
    """A quaternion or axis-angle bone's keys as ``(frames, (K, 4) w, x, y, z)``, or None
    (an Euler bone, or no rotation keys)."""
    if bone.rotation_mode == "QUATERNION":
        return rig.quaternion.get(bone.name)
    if bone.rotation_mode == "AXIS_ANGLE" and bone.name in rig.axis_angle:
        frames, values = rig.axis_angle[bone.name]
        return frames, axis_angle_quaternions(values)
    return None


def _rotation_curves(bone: Bone, matrices: FloatArray, first_key: FloatArray,
                     curves: dict[tuple[str, str, int], FloatArray]) -> None:
    """Add a quaternion or axis-angle bone's curves for its rotations ``(F, 3, 3)``, continuous
    in sign and starting in the hemisphere of the action's first key ``first_key`` (w, x, y, z)."""
    xyzw = continuous_quaternions(quaternions_from_matrices(matrices))
    if float(np.dot(xyzw[0, [3, 0, 1, 2]], first_key)) < 0.0:
        xyzw = -xyzw
    wxyz = xyzw[:, [3, 0, 1, 2]]
    if bone.rotation_mode == "AXIS_ANGLE":
        values = quaternion_axis_angles(wxyz)
        for k in range(4):
            curves[(bone.name, "rotation_axis_angle", k)] = np.ascontiguousarray(values[:, k])
    else:
        for k in range(4):
            curves[(bone.name, "rotation_quaternion", k)] = np.ascontiguousarray(wxyz[:, k])


def axis_angle_quaternions(angle_xyz: FloatArray) -> FloatArray:
    """Blender axis-angle keys ``(K, 4)`` (angle in radians, axis x, y, z) as ``(K, 4)``
    quaternions (w, x, y, z); a zero axis is no rotation."""
    a = np.asarray(angle_xyz, dtype=np.float64)
    axis = a[:, 1:]
    norm = np.linalg.norm(axis, axis=1, keepdims=True)
    unit = np.divide(axis, norm, out=np.zeros_like(axis), where=norm > 1e-12)
    half = 0.5 * a[:, :1]
    out: FloatArray = np.concatenate([np.cos(half), np.sin(half) * unit], axis=1)
    out[norm[:, 0] <= 1e-12] = (1.0, 0.0, 0.0, 0.0)
    return out


def quaternion_euler(wxyz: FloatArray) -> tuple[str, FloatArray]:
    """A quaternion bone's keys ``(K, 4)`` (w, x, y, z) as continuous Euler degrees, and the order."""
    q = np.asarray(wxyz, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    m = quaternion_matrices(q[:, [1, 2, 3, 0]])
    angles = euler_from_matrices(m, QUATERNION_ORDER)
    order = orders_farthest_from_lock(angles[:, None], [QUATERNION_ORDER])[0]
    if order != QUATERNION_ORDER:
        angles = euler_from_matrices(m, order)
    return order, continuous_euler_many(angles[:, None], [order])[:, 0]


@dataclass(frozen=True)
class Output:
    """What the operator writes: per F-curve ``(data path, index)`` of a bone, values at ``frames``."""

    frames: FloatArray
    curves: dict[tuple[str, str, int], FloatArray]  # (bone, "rotation_euler"|..., index) -> values
    result: EmphasisResult
    #: Bones whose parent is keyed a per-axis (volume-preserving) scale: they must inherit
    #: Blender's "Average" parent scale (``Bone.inherit_scale``), not the full one.
    average_inherit: tuple[str, ...] = ()
    #: Whether this came from the capture pipeline (its engine channels are not the bones').
    capture: bool = False


def is_dense_output(out: Output) -> bool:
    """Whether ``out`` came from the capture pipeline (:func:`capture_output`)."""
    return out.capture


def emphasised(rig: Rig, settings: EmphasisSettings, frames: npt.ArrayLike | None = None,
               selected: bool = False) -> Output:
    """Run the engine on ``rig`` and sample its emphasised curves at ``frames`` (default:
    every whole frame of the keys) for every channel the action has, plus scale where the
    shape emphasis changes a bone's size; with ``selected``, only the selected bones'
    (:func:`selected_only`)."""
    motion = motion_of(rig, settings)
    if selected:
        motion = selected_only(motion, rig.bones)
    result = emphasize(motion)
    q = motion.baked_frames() if frames is None else np.asarray(frames, dtype=np.float64)
    s = sample(result, q)
    sk = motion.skeleton
    curves: dict[tuple[str, str, int], FloatArray] = {}
    for i, b in enumerate(rig.bones):
        j = sk.index(b.name)
        assert i >= 0
        if b.rotation_mode in ("QUATERNION", "AXIS_ANGLE"):
            keyed = quaternion_keys(rig, b)
            if keyed is not None:
                m = matrices_from_euler(s.emphasised[:, j], sk.objects[j].rotation_order)
                _rotation_curves(b, m, keyed[1][0], curves)
        else:
            for k in range(3):
                if (b.name, k) in rig.euler:
                    curves[(b.name, "rotation_euler", k)] = np.radians(s.emphasised[:, j, k])
        for k in range(3):
            if (b.name, k) in rig.location:
                curves[(b.name, "location", k)] = np.ascontiguousarray(s.translation[:, j, k])
    average = _scale_curves(motion, s.size, rig.bones, curves)
    return Output(q, curves, result, average)


def _keep_head(bone: Bone, size: FloatArray, across: FloatArray,
               curves: dict[tuple[str, str, int], FloatArray]) -> None:
    """Key ``bone``'s ``location`` so that its head sits where a uniform parent scale puts it.

    Blender places the head at the parent's pose applied to ``offset + rest @ location``: under
    the parent's per-axis scale ``(c, s, c)`` its part across the parent's +Y would scale by
    ``c``, not by the parent's size ``s`` as in the engine (and the uniform scale). So the part
    across is stretched by ``s / c`` beforehand. A child at the parent's tail (offset along +Y,
    no location) needs nothing (below 1e-6) and gets no curves.
    """
    n = size.shape[0]
    location = np.zeros((n, 3))
    for k in range(3):
        if (bone.name, "location", k) in curves:
            location[:, k] = curves[(bone.name, "location", k)]
    rest = np.asarray(bone.rest, dtype=np.float64)
    offset = np.asarray(bone.offset, dtype=np.float64)
    head = offset + location @ rest.T  # in the parent's rest frame
    stretch = size / across
    wanted = head * np.stack([stretch, np.ones(n), stretch], axis=1)
    keyed = (wanted - offset) @ rest  # rest is a rotation: its inverse is its transpose
    if np.abs(keyed - location).max() <= 1e-6:  # float32 rest matrices: a tail is at ~1e-8
        return
    for k in range(3):
        curves[(bone.name, "location", k)] = np.ascontiguousarray(keyed[:, k])


def control_points(result: EmphasisResult) -> dict[ChannelKey, Channel]:
    """The emphasised control points (keys) of every channel, for "insert as keyframes", each
    with its channel's infinity (the emphasised curve goes on by the same modes)."""
    rotations = result.motion.rotations
    return {key: result.emphasised.channel(i).with_extrapolation(rotations[key].extrapolation)
            if key in rotations else result.emphasised.channel(i) for i, key in enumerate(result.keys)}


def quaternion_axis_angles(wxyz: FloatArray) -> FloatArray:
    """Unit quaternions ``(K, 4)`` (w, x, y, z, one hemisphere from key to key) as Blender
    axis-angle ``(K, 4)``: angle in radians (0 .. 2 pi), then the unit axis."""
    q = np.asarray(wxyz, dtype=np.float64)
    s = np.linalg.norm(q[:, 1:], axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 0])
    axis = np.divide(q[:, 1:], s[:, None], out=np.tile([0.0, 1.0, 0.0], (q.shape[0], 1)),
                     where=s[:, None] > 1e-12)
    out: FloatArray = np.concatenate([angle[:, None], axis], axis=1)
    return out


#: An action is motion capture when the median of its curves' key counts is at least this
#: share of the whole frames their keys span (Blender's BVH importer: every frame, 1.0).
DENSE_SHARE = 0.6
#: ... and its curves carry at least this many keys (fewer is a blocking pass, not capture).
MIN_CAPTURE_KEYS = 8


def _all_keys(rig: Rig) -> list[Keys]:
    keys = [*rig.euler.values(), *rig.location.values()]
    keys += [Keys(frames, wxyz[:, 0]) for frames, wxyz in rig.quaternion.values()]
    keys += [Keys(frames, a[:, 0]) for frames, a in rig.axis_angle.values()]
    return keys


def is_dense(rig: Rig) -> bool:
    """Whether ``rig``'s action is motion capture (see :data:`DENSE_SHARE`)."""
    shares = []
    for k in _all_keys(rig):
        if k.frames.size < MIN_CAPTURE_KEYS:
            return False
        span = float(k.frames[-1] - k.frames[0]) + 1.0
        shares.append(k.frames.size / span)
    return bool(shares) and float(np.median(shares)) >= DENSE_SHARE


def _dense(keys: Keys, frames: FloatArray) -> FloatArray:
    """An F-curve at whole ``frames``: its keys' values where it has keys, linear between
    (a dense action has a key on almost every frame), held before the first and after the last."""
    return np.interp(frames, keys.frames, keys.values)


def _pose_matrices(rig: Rig, bone: Bone, frames: FloatArray) -> tuple[FloatArray, FloatArray | None]:
    """The bone's pose rotation ``(F, 3, 3)`` at ``frames`` and, for an Euler bone, its
    Euler degrees ``(F, 3)`` (x, y, z) as the action has them."""
    n = frames.size
    if bone.rotation_mode == "QUATERNION" or bone.rotation_mode == "AXIS_ANGLE":
        source = quaternion_keys(rig, bone)
        if source is None:
            return np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), None
        at, wxyz = source
        wxyz = continuous_quaternions(np.asarray(wxyz, dtype=np.float64)[:, [1, 2, 3, 0]])[:, [3, 0, 1, 2]]
        dense = np.stack([np.interp(frames, at, wxyz[:, k]) for k in range(4)], axis=1)
        dense /= np.maximum(np.linalg.norm(dense, axis=1, keepdims=True), 1e-12)
        return quaternion_matrices(dense[:, [1, 2, 3, 0]]), None
    euler = np.zeros((n, 3))
    for k in range(3):
        keys = rig.euler.get((bone.name, k))
        if keys is not None:
            euler[:, k] = np.degrees(_dense(keys, frames))
    return matrices_from_euler(euler, engine_order(bone.rotation_mode)), euler


@dataclass(frozen=True, eq=False)
class CapturedRig:
    """A dense action as the engine's capture (see the module docstring).

    ``motion`` is keyed from the capture (rest orientations baked in); ``frames`` the whole
    frames of the action's range; ``rest`` ``(N, 3, 3)`` each bone's rest orientation in its
    parent's rest frame (a root's in the world), bones in ``rig.bones`` order; ``euler``
    the Euler bones' action values ``(F, 3)`` degrees, which the result stays nearest to.
    """

    rig: Rig
    motion: Motion
    frames: FloatArray
    rest: FloatArray
    euler: Mapping[str, FloatArray]


def capture_motion(rig: Rig, settings: EmphasisSettings, keys: str = DEFAULT_CAPTURE_KEYS) -> CapturedRig:
    """The engine's capture pipeline on a dense action (:func:`is_dense`).

    Parameters
    ----------
    rig
        The armature and its action's keys (not modified).
    settings
        The emphasis settings the motion starts with.
    keys
        The keys mode (``"poses"``, ``"poses:D"``, ``"auto"``, ``"every:N"``).

    Raises
    ------
    ValueError
        For an action with no bone curves, fewer than two frames or an unknown keys mode
        (the engine's errors are ValueErrors).
    """
    spec = parse_keys_mode(keys)
    every = _all_keys(rig)
    if not every:
        raise ValueError("the action has no rotation or location keys on the armature's bones")
    first = math.floor(min(float(k.frames[0]) for k in every))
    last = math.ceil(max(float(k.frames[-1]) for k in every))
    if last - first < 1:
        raise ValueError("the action spans less than two frames: nothing to emphasise")
    frames = np.arange(first, last + 1, dtype=np.float64)
    world = np.asarray(rig.world, dtype=np.float64)
    names = {b.name for b in rig.bones}
    rests: list[FloatArray] = []
    poses: list[FloatArray] = []
    eulers: dict[str, FloatArray] = {}
    for b in rig.bones:
        rest = np.asarray(b.rest, dtype=np.float64)
        if b.parent is None or b.parent not in names:
            rest = world @ rest
        rests.append(rest)
        matrices, euler = _pose_matrices(rig, b, frames)
        poses.append(matrices)
        if euler is not None:
            eulers[b.name] = euler
    rest_all = np.stack(rests)
    engine_rotations = np.matmul(rest_all, np.stack(poses, axis=1))
    ordered = [QUATERNION_ORDER if b.rotation_mode in ("QUATERNION", "AXIS_ANGLE")
               else engine_order(b.rotation_mode) for b in rig.bones]
    start = np.stack([euler_from_matrices(engine_rotations[:, j], ordered[j]) for j in range(len(ordered))],
                     axis=1)
    orders = orders_farthest_from_lock(start, ordered)
    rotations: dict[ChannelKey, FloatArray] = {}
    translations: dict[ChannelKey, FloatArray] = {}
    origin = np.asarray(rig.origin, dtype=np.float64)
    offsets: dict[str, tuple[float, float, float]] = {}
    for j, b in enumerate(rig.bones):
        angles = euler_from_matrices(engine_rotations[:, j], orders[j])
        for k, axis in enumerate(AXES):
            rotations[(b.name, axis)] = np.ascontiguousarray(angles[:, k])
        root = b.parent is None or b.parent not in names
        offset = np.asarray(b.offset, dtype=np.float64)
        offsets[b.name] = tuple(float(v) for v in (world @ offset + origin if root else offset))  # type: ignore[assignment]
        if any((b.name, k) in rig.location for k in range(3)):
            location = np.zeros((frames.size, 3))
            for k in range(3):
                keys_k = rig.location.get((b.name, k))
                if keys_k is not None:
                    location[:, k] = _dense(keys_k, frames)
            moved = location @ rest_all[j].T
            for k, axis in enumerate(AXES):
                translations[(b.name, axis)] = np.ascontiguousarray(moved[:, k])
    bones = [replace(b, offset=offsets[b.name]) for b in rig.bones]
    skeleton = skeleton_of(bones, dict(zip((b.name for b in rig.bones), orders, strict=True)))
    keyed = key_capture(skeleton, frames, rotations, translations, rig.fps, spec)
    motion = Motion(skeleton, keyed.rotations, rig.fps, settings=settings, translations=keyed.translations,
                    capture=keyed.capture, source={"format": "blender"})
    return CapturedRig(rig, motion, frames, rest_all, eulers)


def selected_only(motion: Motion, bones: Sequence[Bone]) -> Motion:
    """``motion`` with every bone that is not selected held at rates 0 (an override)."""
    still = EmphasisSettings(t_rate=0.0, a_rate=0.0, shape_rate=0.0)
    overrides = {b.name: still for b in bones if not b.selected}
    return replace(motion, overrides={**motion.overrides, **overrides})


def capture_output(captured: CapturedRig, motion: Motion, previous: EmphasisResult | None = None) -> Output:
    """Emphasise ``motion`` (``captured.motion`` with the panel's settings) and give every
    curve of the action back at ``captured.frames``, in each bone's own rotation mode.

    ``previous`` (an earlier result on the same capture, or None) makes a live update
    cheap: only what the change touches is recomputed (:func:`emphasize_after`).
    """
    rig = captured.rig
    result = emphasize_after(motion, previous)
    frames = captured.frames
    s = sample(result, frames)
    sk = motion.skeleton
    engine_rotations = matrices_from_euler_many(s.emphasised, [o.rotation_order for o in sk.objects])
    curves: dict[tuple[str, str, int], FloatArray] = {}
    for j, b in enumerate(rig.bones):
        i = sk.index(b.name)
        pose = np.matmul(captured.rest[j].T, engine_rotations[:, i])
        if b.rotation_mode in ("QUATERNION", "AXIS_ANGLE"):
            source = quaternion_keys(rig, b)
            if source is None:
                continue
            _rotation_curves(b, pose, source[1][0], curves)
        else:
            original = captured.euler[b.name]
            euler = euler_from_matrices(pose, engine_order(b.rotation_mode), reference=original)
            for k in range(3):
                if (b.name, k) in rig.euler:
                    values = original[:, k] if b.lock_rotation[k] else euler[:, k]
                    curves[(b.name, "rotation_euler", k)] = np.radians(values)
        if any((b.name, k) in rig.location for k in range(3)):
            location = s.translation[:, i] @ captured.rest[j]  # rest.T @ t, row by row
            for k in range(3):
                if (b.name, k) in rig.location:
                    curves[(b.name, "location", k)] = np.ascontiguousarray(location[:, k])
    average = _scale_curves(motion, s.size, rig.bones, curves)
    return Output(frames, curves, result, average, capture=True)


def _scale_curves(motion: Motion, size: FloatArray, bones: Sequence[Bone],
                  curves: dict[tuple[str, str, int], FloatArray]) -> tuple[str, ...]:
    """Add the bones' ``scale`` curves for the sizes ``(F, N)`` (see the module docstring)
    and return the bones that must inherit the Average parent scale."""
    sk = motion.skeleton
    parent = sk.parent_index
    changes = ~np.all(np.abs(size - 1.0) < 1e-12, axis=0)
    section = cross_section(motion, size) if motion.settings.preserve_volume else None
    if section is None:
        for j, o in enumerate(sk.objects):
            p = parent[j]
            if changes[j] or (p >= 0 and changes[p]):
                own = size[:, j] / (size[:, p] if p >= 0 else 1.0)
                for k in range(3):
                    curves[(o.name, "scale", k)] = np.ascontiguousarray(own)
        return ()
    for j, o in enumerate(sk.objects):
        if changes[j]:
            for k in range(3):
                curves[(o.name, "scale", k)] = np.ascontiguousarray(size[:, j] if k == 1 else section[:, j])
    average = tuple(o.name for j, o in enumerate(sk.objects) if parent[j] >= 0 and changes[parent[j]])
    by_name = {b.name: b for b in bones}
    for name in average:
        j = sk.index(name)
        _keep_head(by_name[name], size[:, parent[j]], section[:, parent[j]], curves)
    return average
