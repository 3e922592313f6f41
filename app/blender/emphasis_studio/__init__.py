"""Emphasis Studio for Blender: Kobayashi and Kondo's emphasised motion on the artist's own action.

A sidebar panel ("Emphasis" tab) in the Graph Editor and the Dope Sheet holds the rates,
the effect switches, preserve volume and the engine's presets; **Emphasize** runs the
project's engine (numpy only) on the active armature's action and writes the result as a
new action (assigned, the original kept with a fake user) or as an NLA track on top (the
original moved to a track below it). The original action is never modified; the operator undoes with Ctrl+Z.
See ``docs/blender.md``.
"""

# No ``from __future__ import annotations``: Blender reads the property annotations as values.
import dataclasses
import os
import sys
from collections.abc import Callable

bl_info = {
    "name": "Emphasis Studio",
    "author": "Emphasis Studio",
    "version": (0, 1, 0),
    "blender": (4, 4, 0),
    "location": "Graph Editor / Dope Sheet > Sidebar > Emphasis",
    "description": "Anticipation, follow-through and squash & stretch on an armature's action "
                   "(Kobayashi and Kondo, Generation of Emphasized Motions)",
    "category": "Animation",
}

# The zip carries a copy of the project's engine in vendor/ (app/blender/build.py).
_VENDOR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "vendor")
if os.path.isdir(_VENDOR) and _VENDOR not in sys.path:
    sys.path.insert(0, _VENDOR)

import importlib  # noqa: E402
from collections.abc import Iterable  # noqa: E402
from typing import TYPE_CHECKING  # noqa: E402

import bpy  # noqa: E402
import numpy as np  # noqa: E402
from bpy.props import BoolProperty, EnumProperty, FloatProperty, PointerProperty  # noqa: E402

if TYPE_CHECKING:
    from app.blender.emphasis_studio import core
else:  # the package is top-level once installed (no relative imports: ruff TID252)
    core = importlib.import_module(__name__ + ".core")

ROTATION_PATHS = ("rotation_euler", "rotation_quaternion", "location", "scale")


def _settings(props: "EmphasisProperties") -> core.EmphasisSettings:
    return core.EmphasisSettings(t_rate=props.t_rate, a_rate=props.a_rate, shape_rate=props.shape_rate,
                                 anticipation=bool(props.anticipation), turn=bool(props.turn),
                                 reaction=bool(props.reaction), stretch=bool(props.stretch),
                                 squash=bool(props.squash),
                                 preserve_volume=bool(props.preserve_volume),
                                 bound_heading=bool(props.bound_heading))


def _apply_preset(props: "EmphasisProperties", context: object) -> None:
    t, a, s = core.PRESETS[props.preset]
    props.t_rate, props.a_rate, props.shape_rate = t, a, s
    _live_changed(props, context)


def _live(props: "EmphasisProperties", context: object) -> None:
    _live_changed(props, context)


class EmphasisProperties(bpy.types.PropertyGroup):
    """The panel's settings, stored on the scene."""

    preset: EnumProperty(  # type: ignore[valid-type]
        name="Preset", items=[(k, core.PRESET_LABELS[k], "") for k in core.PRESETS], default=core.PAPER,
        update=_apply_preset)
    t_rate: FloatProperty(name="Timing rate", min=0.0, max=1.0, default=0.5, update=_live,  # type: ignore[valid-type]
                          description="How far anticipation and reaction reach in time (paper's T rate)")
    a_rate: FloatProperty(name="Amplitude rate", min=0.0, max=1.0, default=0.5, update=_live,  # type: ignore[valid-type]
                          description="How large the anticipation and reaction swings are (paper's A rate)")
    shape_rate: FloatProperty(name="Shape rate", min=0.0, max=1.0, default=0.0, update=_live,  # type: ignore[valid-type]
                              description="Stretch and squash, written as bone scale keys")
    anticipation: BoolProperty(name="Anticipation", default=True, update=_live)  # type: ignore[valid-type]
    turn: BoolProperty(name="Turn", default=True, update=_live)  # type: ignore[valid-type]
    reaction: BoolProperty(name="Reaction", default=True, update=_live)  # type: ignore[valid-type]
    stretch: BoolProperty(name="Stretch", default=True, update=_live)  # type: ignore[valid-type]
    squash: BoolProperty(name="Squash", default=True, update=_live)  # type: ignore[valid-type]
    preserve_volume: BoolProperty(  # type: ignore[valid-type]
        name="Preserve volume", default=False, update=_live,
        description="Squash and stretch keep the bone's volume: scale s along the bone, 1/sqrt(s) across "
                    "(the children of scaled bones then inherit the Average parent scale)")
    output: EnumProperty(  # type: ignore[valid-type]
        name="Result", default="ACTION",
        items=[("ACTION", "New action", "Assign a new action; the original keeps a fake user"),
               ("NLA", "NLA track on top",
                "The original goes to an NLA track, the emphasis on a track above")])
    insert_keys: BoolProperty(  # type: ignore[valid-type]
        name="Control points as keyframes", default=False,
        description="Insert the emphasised control points as keyframes (Bezier) instead of a key per frame")
    key_density: FloatProperty(  # type: ignore[valid-type]
        name="Key density", min=0.0, max=1.0, default=0.5, update=_live,
        description="On motion capture (a key on most frames): how many key poses the emphasis works from "
                    "(0 few, 1 many; the standalone tool's poses:D)")
    bound_heading: BoolProperty(  # type: ignore[valid-type]
        name="Heading follows the path", default=True, update=_live,
        description="On motion capture, the root's turn about the up axis stays within 30 degrees of the "
                    "capture's (off: the paper's emphasis on the root's heading too)")
    selected_only: BoolProperty(  # type: ignore[valid-type]
        name="Selected bones only", default=False, update=_live,
        description="Emphasise the selected bones only; the others keep the action's motion")
    live: BoolProperty(  # type: ignore[valid-type]
        name="Live", default=False,
        description="Re-emphasise the emphasised action in place whenever a setting changes (one undo step "
                    "each); the original action is never touched")


def _channelbag(action: bpy.types.Action, obj: bpy.types.Object) -> "object | None":
    from bpy_extras import anim_utils

    ad = obj.animation_data
    slot = getattr(ad, "action_slot", None) if ad is not None else None
    if slot is None and len(action.slots):
        slot = action.slots[0]
    return anim_utils.action_get_channelbag_for_slot(action, slot) if slot is not None else None


def _fcurves(action: bpy.types.Action, obj: bpy.types.Object) -> list[bpy.types.FCurve]:
    legacy = getattr(action, "fcurves", None)
    if legacy is not None:
        return list(legacy)
    bag = _channelbag(action, obj)
    return list(bag.fcurves) if bag is not None else []  # type: ignore[attr-defined]


def _bone_path(path: str) -> tuple[str, str] | None:
    """``pose.bones["Arm"].rotation_euler`` -> ("Arm", "rotation_euler")."""
    if not path.startswith('pose.bones["'):
        return None
    end = path.find('"]', 12)
    if end < 0:
        return None
    return path[12:end].replace('\\"', '"'), path[end + 3:]


def _modifiers(fc: bpy.types.FCurve) -> list[core.Modifier]:
    """The F-curve's F-modifiers as the engine side reads them (:class:`core.Modifier`)."""
    out = []
    for m in fc.modifiers:
        cycles = m.type == "CYCLES"
        out.append(core.Modifier(
            m.type, m.mode_before if cycles else "NONE", m.mode_after if cycles else "NONE",
            int(m.cycles_before) if cycles else 0, int(m.cycles_after) if cycles else 0,
            bool(m.use_restricted_range), bool(m.use_influence), bool(m.mute)))
    return out


def _curve_name(fc: bpy.types.FCurve) -> str:
    return f"{fc.data_path}[{fc.array_index}]"


def read_extrapolation(fc: bpy.types.FCurve, notes: "list[str] | None" = None) -> tuple[int, int]:
    """The engine's ``(pre, post)`` infinity of ``fc`` (its extrapolation and Cycles modifier,
    :func:`core.engine_extrapolation`); what it cannot represent goes to ``notes``, each
    prefixed with the curve's path."""
    extrapolation, said = core.engine_extrapolation(fc.extrapolation, _modifiers(fc))
    if notes is not None:
        notes += [f"{_curve_name(fc)}: {n}" for n in said]
    return extrapolation


def write_extrapolation(fc: bpy.types.FCurve, extrapolation: tuple[int, int],
                        notes: "list[str] | None" = None) -> None:
    """Give ``fc`` the engine's ``(pre, post)`` infinity (:func:`core.blender_extrapolation`):
    its ``extrapolation`` and, for a cyclic side, a Cycles modifier first in its stack (what
    Blender's cycle-aware handles read); an existing Cycles modifier is replaced. Call before
    ``fc.update()`` (the handles are recomputed with it)."""
    extend, cycles, said = core.blender_extrapolation(extrapolation)
    if notes is not None:
        notes += [f"{_curve_name(fc)}: {n}" for n in said]
    fc.extrapolation = extend
    for m in [m for m in fc.modifiers if m.type == "CYCLES"]:
        fc.modifiers.remove(m)
    if cycles is not None:
        m = fc.modifiers.new("CYCLES")
        m.mode_before, m.mode_after = cycles
        if notes is not None and fc.modifiers[0] != m:
            notes.append(f"{_curve_name(fc)}: the Cycles modifier is not first in the stack: Blender "
                         "computes the end handles without it")


def _keys(fc: bpy.types.FCurve, notes: "list[str] | None" = None) -> core.Keys:
    """The F-curve's keys with their interpolation, handles and infinity
    (:func:`core.fcurve_keys`, :func:`read_extrapolation`)."""
    points = fc.keyframe_points
    n = len(points)
    arrays: dict[str, np.ndarray] = {}
    for name in ("co", "handle_left", "handle_right"):
        arrays[name] = np.empty(2 * n)
        points.foreach_get(name, arrays[name])
    for name in ("interpolation", "handle_left_type", "handle_right_type"):
        arrays[name] = np.empty(n, dtype=np.int32)
        points.foreach_get(name, arrays[name])
    keys = core.fcurve_keys(arrays["co"], arrays["interpolation"], arrays["handle_left"],
                            arrays["handle_right"], arrays["handle_left_type"], arrays["handle_right_type"],
                            fc.auto_smoothing == "NONE")
    extrapolation = read_extrapolation(fc, notes)
    return keys if extrapolation == (0, 0) else dataclasses.replace(keys, extrapolation=extrapolation)


#: Largest key value the add-on takes (radians or scene units): beyond it a key is damage
#: (1e30 rad), not motion, and the engine's arithmetic would overflow.
MAX_KEY_VALUE = 1e6


def _selected(obj: bpy.types.Object, name: str) -> bool:
    """Whether bone ``name`` is selected (Blender 5 keeps it on the pose bone, 4.x on the bone)."""
    pose_bone = obj.pose.bones[name]
    if hasattr(pose_bone, "select"):
        return bool(pose_bone.select)
    return bool(getattr(obj.data.bones[name], "select", True))


def _triple(vector: Iterable[float]) -> tuple[float, float, float]:
    """A Blender Vector of three as three floats."""
    x, y, z = (float(v) for v in vector)
    return x, y, z


def _rows(matrix: Iterable[Iterable[float]]) -> tuple[tuple[float, float, float], ...]:
    """A Blender 3x3 Matrix as its rows of three floats."""
    return tuple(_triple(row) for row in matrix)


def _flags(flags: Iterable[bool]) -> tuple[bool, bool, bool]:
    """Blender's per-axis flags (x, y, z) as three bools."""
    x, y, z = (bool(f) for f in flags)
    return x, y, z


class RigError(ValueError):
    """The armature or action cannot be emphasised (one line for the status bar)."""


def read_rig(obj: bpy.types.Object, action: bpy.types.Action, fps: float,
             notes: list[str] | None = None) -> core.Rig:
    """The bones of armature ``obj`` and the keys of ``action`` (neither modified).

    F-curves that are not a bone's rotation or location are left out, each kind named once
    in ``notes``, and so is every F-modifier or infinity setting the engine cannot represent
    (:func:`read_extrapolation`); a key beyond :data:`MAX_KEY_VALUE` or not finite raises
    :class:`RigError`.
    """
    bones = []
    for b in obj.data.bones:
        rel = b.parent.matrix_local.inverted() @ b.matrix_local if b.parent is not None else b.matrix_local
        pose_bone = obj.pose.bones[b.name]
        bones.append(core.Bone(b.name, b.parent.name if b.parent else None, _triple(rel.translation),
                               float(b.length), pose_bone.rotation_mode, _rows(rel.to_3x3()),
                               selected=_selected(obj, b.name),
                               lock_rotation=_flags(pose_bone.lock_rotation)))
    world = obj.matrix_world.to_3x3().normalized()
    rig = core.Rig(bones, fps, world=_rows(world), origin=_triple(obj.matrix_world.translation))
    quat: dict[str, dict[int, bpy.types.FCurve]] = {}
    axis_angle: dict[str, dict[int, bpy.types.FCurve]] = {}
    names = {b.name for b in bones}
    skipped: dict[str, int] = {}
    for fc in _fcurves(action, obj):
        parsed = _bone_path(fc.data_path)
        if len(fc.keyframe_points) == 0:
            continue
        if parsed is None or parsed[0] not in names:
            what = ("F-curves on other properties than bones" if parsed is None
                    else "F-curves of missing bones")
            skipped[what] = skipped.get(what, 0) + 1
            continue
        bone, prop = parsed
        keys = _keys(fc, notes if prop in ("rotation_euler", "location") else None)
        bad = ~np.isfinite(keys.values) | (np.abs(keys.values) > MAX_KEY_VALUE)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise RigError(f"{fc.data_path}[{fc.array_index}] has a key of {keys.values[k]:.6g} at frame "
                           f"{keys.frames[k]:g}: out of range (at most {MAX_KEY_VALUE:g})")
        if prop in ("rotation_euler", "location") and fc.array_index > 2:
            skipped[f"{prop} F-curves with index > 2"] = skipped.get(f"{prop} F-curves with index > 2", 0) + 1
        elif prop == "rotation_euler":
            rig.euler[(bone, fc.array_index)] = keys
        elif prop == "location":
            rig.location[(bone, fc.array_index)] = keys
        elif prop in ("rotation_quaternion", "rotation_axis_angle") and fc.array_index <= 3:
            (quat if prop == "rotation_quaternion" else axis_angle).setdefault(bone, {})[fc.array_index] = fc
            if notes is not None and (len(fc.modifiers) or fc.extrapolation != "CONSTANT"):
                # Such a bone is resampled into Euler keys (core.quaternion_euler): held ends only.
                notes.append(f"{_curve_name(fc)}: the extrapolation and F-modifiers of {prop} curves are "
                             "not carried (the bone is resampled into Euler keys, held at its ends)")
        elif prop != "scale":
            skipped[f"{prop} F-curves"] = skipped.get(f"{prop} F-curves", 0) + 1
    for target, curves_of, rest_value in ((rig.quaternion, quat, (1.0, 0.0, 0.0, 0.0)),
                                          (rig.axis_angle, axis_angle, (0.0, 0.0, 1.0, 0.0))):
        for bone, curves in curves_of.items():
            keyed = {k: _keys(fc) for k, fc in curves.items()}
            frames = np.unique(np.concatenate([k.frames for k in keyed.values()]))
            if len(keyed) == 4 and all(np.array_equal(k.frames, frames) for k in keyed.values()):
                values = np.stack([keyed[k].values for k in range(4)], axis=1)  # keys on the same frames
            else:
                values = np.array([[curves[k].evaluate(float(f)) if k in curves else rest_value[k]
                                    for k in range(4)] for f in frames])
            target[bone] = (frames, values)
    if notes is not None:
        notes += [f"{count} {what} left out" for what, count in skipped.items()]
    return rig


def _new_action(name: str, obj: bpy.types.Object) -> tuple[bpy.types.Action, object, object]:
    from bpy_extras import anim_utils

    action = bpy.data.actions.new(name)
    slot = action.slots.new(id_type="OBJECT", name=obj.name)
    bag = anim_utils.action_ensure_channelbag_for_slot(action, slot)
    return action, slot, bag


def _set_keys(fc: bpy.types.FCurve, frames: np.ndarray, values: np.ndarray, interpolation: str) -> None:
    points = fc.keyframe_points
    co = np.column_stack([frames, values]).reshape(-1).astype(np.float32)
    if len(points) == len(frames) and interpolation == "LINEAR":
        # A live update of the same frames: the keys' times, order and interpolation are
        # already these (LINEAR keys have no handles to recompute), only the values move.
        old = np.empty(co.size, dtype=np.float32)
        points.foreach_get("co", old)
        if np.array_equal(old[0::2], co[0::2]):
            points.foreach_set("co", co)
            return
    if len(points) != len(frames):
        points.clear()
        points.add(len(frames))
    points.foreach_set("co", co)
    points.foreach_set("interpolation", [_INTERPOLATION[interpolation]] * len(frames))
    fc.update()


def _set_control_keys(fc: bpy.types.FCurve, channel: core.Channel, notes: "list[str] | None" = None) -> None:
    """``fc`` keyed with an emphasised rotation channel's keys (degrees), each with its
    interpolation and handles (:func:`core.blender_keys`); automatic handles recomputed by
    Blender with the rule the engine evaluates ("NONE" smoothing), so the curves agree; its
    infinity as the F-curve's extrapolation and Cycles modifier (:func:`write_extrapolation`)."""
    keys = core.blender_keys(channel, np.pi / 180.0)
    points = fc.keyframe_points
    points.clear()
    points.add(len(channel))
    for name in ("co", "handle_left", "handle_right"):
        points.foreach_set(name, np.asarray(keys[name], dtype=np.float32).reshape(-1))
    for i, kp in enumerate(points):
        kp.interpolation = keys["interpolation"][i]  # type: ignore[index]
        kp.handle_left_type = keys["handle_left_type"][i]  # type: ignore[index]
        kp.handle_right_type = keys["handle_right_type"][i]  # type: ignore[index]
        # Blender turns an aligned handle after the selected side: the left, as the engine does.
        kp.select_control_point, kp.select_left_handle, kp.select_right_handle = True, True, False
    fc.auto_smoothing = "NONE"  # only now: on keys all at frame 0 it would merge them
    write_extrapolation(fc, channel.extrapolation, notes)  # before the update: cycle-aware handles
    fc.update()


def _fill(bag: object, out: core.Output, insert_keys: bool, notes: "list[str] | None" = None) -> None:
    """Give ``bag``'s F-curves ``out``'s keys: existing curves are rewritten in place, missing
    ones made, and curves ``out`` no longer has (a scale at shape rate 0) removed; each keyed
    channel's infinity goes with its curve (:func:`write_extrapolation`; what cannot, to ``notes``)."""
    points = core.control_points(out.result) if insert_keys else {}
    axes = {"x": 0, "y": 1, "z": 2}
    by_curve: dict[tuple[str, str, int], core.Channel] = {}
    for (obj_name, axis), channel in points.items():
        by_curve[(obj_name, "rotation_euler", axes[axis])] = channel
    fcurves = bag.fcurves  # type: ignore[attr-defined]
    wanted = {(f'pose.bones["{bone}"].{prop}', index) for bone, prop, index in out.curves}
    for fc in [fc for fc in fcurves if (fc.data_path, fc.array_index) not in wanted]:
        fcurves.remove(fc)
    for (bone, prop, index), values in out.curves.items():
        path = f'pose.bones["{bone}"].{prop}'
        fc = fcurves.find(path, index=index)
        if fc is None:
            fc = fcurves.new(path, index=index, group_name=bone)
        control = by_curve.get((bone, prop, index))
        if control is not None:
            _set_control_keys(fc, control, notes)
            continue
        _set_keys(fc, out.frames, values, "LINEAR")
        # The baked keys go on as the channel does when they span its keys (the same period).
        extrapolation, spans = core.output_extrapolation(out, bone, prop, index)
        if spans:
            write_extrapolation(fc, extrapolation, notes)
        elif notes is not None:
            write_extrapolation(fc, (0, 0))
            notes.append(f"{_curve_name(fc)}: its keys span other frames than the baked ones: "
                         "the baked curve holds its ends")


def write_action(obj: bpy.types.Object, source: bpy.types.Action, out: core.Output,
                 insert_keys: bool, notes: "list[str] | None" = None) -> bpy.types.Action:
    """A new action with ``out``'s curves (LINEAR keys per frame, or the control points),
    marked with the name of the action it emphasises (the live update's source)."""
    action, _slot, bag = _new_action(f"{source.name} emphasised", obj)
    action[SOURCE_PROPERTY] = source.name
    _fill(bag, out, insert_keys, notes)
    return action


#: The custom property of an emphasised action that names its original.
SOURCE_PROPERTY = "emphasis_source"


class _Session:
    """The last capture read and result computed, per original action: a live update on the
    same capture starts from them (no re-keying, only what the change touches is recomputed)."""

    def __init__(self) -> None:
        self.key: tuple[object, ...] | None = None
        self.captured: core.CapturedRig | None = None
        self.result: object = None

    def captured_for(self, key: tuple[object, ...], read: "Callable[[], core.Rig]",
                     props: "EmphasisProperties") -> core.CapturedRig:
        """The capture of the action ``key`` fingerprints; ``read`` gives its rig when it is new."""
        if self.key != key or self.captured is None:
            self.captured = core.capture_motion(read(), _settings(props), _keys_mode(props))
            self.key, self.result = key, None
        return self.captured


_SESSION = _Session()


def _keys_mode(props: "EmphasisProperties") -> str:
    return f"poses:{props.key_density:.3f}"


def _fingerprint(action: bpy.types.Action, obj: bpy.types.Object,
                 props: "EmphasisProperties") -> tuple[object, ...]:
    # What identifies the capture a live update may reuse: the datablocks, every curve's path
    # and key count, and the keys mode. Emphasize itself always reads the action afresh.
    curves = tuple((fc.data_path, fc.array_index, len(fc.keyframe_points)) for fc in _fcurves(action, obj))
    return (action.session_uid, obj.session_uid, action.name, curves, tuple(action.frame_range),
            _keys_mode(props), tuple(b.name for b in obj.data.bones))


def emphasised_output(obj: bpy.types.Object, source: bpy.types.Action, props: "EmphasisProperties",
                      fps: float, notes: list[str]) -> core.Output:
    """The engine's output for ``source`` on ``obj`` with the panel's settings: the capture
    pipeline on a dense action, the per-key emphasis on a sparse one."""
    settings = _settings(props)
    key = _fingerprint(source, obj, props)
    if _SESSION.key == key and _SESSION.captured is not None:
        rig = _SESSION.captured.rig  # the same action as the last update's: no need to read it again
        rig = core.Rig([dataclasses.replace(b, selected=_selected(obj, b.name))
                        for b in rig.bones], rig.fps, rig.euler, rig.location, rig.quaternion,
                       rig.axis_angle, rig.world, rig.origin)
    else:
        rig = read_rig(obj, source, fps, notes)
    if props.selected_only and not any(b.selected for b in rig.bones):
        raise RigError("Selected bones only is on and no bone is selected")
    if not core.is_dense(rig):
        return core.emphasised(rig, settings, selected=bool(props.selected_only))
    if props.insert_keys:
        notes.append("control points as keyframes apply to keyframed actions: a capture gets a key per frame")
    captured = _SESSION.captured_for(key, lambda: rig, props)
    motion = captured.motion.with_settings(settings)
    if props.selected_only:
        motion = core.selected_only(motion, rig.bones)
    out = core.capture_output(captured, motion, _SESSION.result)  # type: ignore[arg-type]
    _SESSION.result = out.result
    feet = len(captured.motion.capture.contacts) if captured.motion.capture else 0
    poses = len({float(t) for c in motion.rotations.values() for t in c.times})
    notes.append(f"motion capture: {poses} key poses, {feet} feet planted")
    return out


_INTERPOLATION = {"CONSTANT": 0, "LINEAR": 1, "BEZIER": 2}
#: Inherit Scale modes that take none of a parent's per-axis scale into the bone's own frame
#: (its head still follows the parent's scaled end): "Average" of a volume-preserving parent is 1.
_NO_SHEAR_INHERIT = ("AVERAGE", "NONE", "NONE_LEGACY")


class EmphasizeOperator(bpy.types.Operator):
    """Run the emphasis on the active armature's action; the result is a new action or NLA track"""

    bl_idname = "emphasis.emphasize"
    bl_label = "Emphasize"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        problem = _context_problem(context)
        if problem is not None:
            cls.poll_message_set(problem)  # shown on the greyed-out button
        return problem is None

    def execute(self, context: bpy.types.Context) -> set[str]:
        obj = context.active_object
        props = context.scene.emphasis
        source = obj.animation_data.action
        if source.get(SOURCE_PROPERTY) and source[SOURCE_PROPERTY] in bpy.data.actions:
            source = bpy.data.actions[source[SOURCE_PROPERTY]]  # emphasise the original again, not the result
        notes: list[str] = []
        _SESSION.key = None  # read the action afresh: its keys may have been edited since
        try:
            out = emphasised_output(obj, source, props, _fps(context), notes)
        except (ValueError, KeyError) as exc:  # EmphasisError is a ValueError
            self.report({"ERROR"}, f"Emphasize: {exc}")
            return {"CANCELLED"}
        action = write_action(obj, source, out, props.insert_keys and not core.is_dense_output(out), notes)
        # A per-axis parent scale inherited in full would shear the children (core.Output).
        changed = _average_inherit(obj, out)
        ad = obj.animation_data
        if props.output == "NLA":
            below = ad.nla_tracks.new()
            below.name = f"{source.name} (original)"
            below.strips.new(source.name, int(source.frame_range[0]), source)
            above = ad.nla_tracks.new(prev=below)
            above.name = action.name
            strip = above.strips.new(action.name, int(out.frames[0]), action)
            strip.blend_type = "REPLACE"
            ad.action = None
        else:
            source.use_fake_user = True
            ad.action = action
            if hasattr(ad, "action_slot") and len(action.slots):
                ad.action_slot = action.slots[0]
        note = f"; Inherit Scale set to Average on {', '.join(changed)}" if changed else ""
        extra = "".join(f"; {n}" for n in notes)
        self.report({"INFO"}, f"Emphasize: {len(out.curves)} curves in {action.name!r}{note}{extra}")
        return {"FINISHED"}


def _fps(context: bpy.types.Context) -> float:
    return float(context.scene.render.fps / context.scene.render.fps_base)


def _context_problem(context: bpy.types.Context) -> str | None:
    """Why Emphasize cannot run here, in one line, or None."""
    obj = context.active_object
    if obj is None or obj.type != "ARMATURE":
        return "Select an armature (the active object is not one)"
    if obj.animation_data is None or obj.animation_data.action is None:
        return f"The armature {obj.name!r} has no action to emphasise"
    return None


def _average_inherit(obj: bpy.types.Object, out: core.Output) -> list[str]:
    changed = [name for name in out.average_inherit
               if obj.data.bones[name].inherit_scale not in _NO_SHEAR_INHERIT]
    for name in changed:
        obj.data.bones[name].inherit_scale = "AVERAGE"
    return changed


#: Seconds a live update waits after the last change (a slider drag sends many).
LIVE_DEBOUNCE = 0.15


def _live_changed(props: "EmphasisProperties", context: object) -> None:
    """A setting changed: with Live on, re-emphasise once the changes pause."""
    if not getattr(props, "live", False):
        return
    if bpy.app.timers.is_registered(_live_tick):
        bpy.app.timers.unregister(_live_tick)
    bpy.app.timers.register(_live_tick, first_interval=LIVE_DEBOUNCE)


def _live_tick() -> None:
    message = live_update(bpy.context)
    if message is not None:
        print(f"Emphasis live update: {message}")
    return None


def live_update(context: bpy.types.Context) -> str | None:
    """Re-emphasise the active armature's emphasised action in place from its original, with
    the panel's settings, as one undo step; returns why nothing was done, or None.

    The original action is never touched; an action that is not an emphasised one (no
    :data:`SOURCE_PROPERTY`) is left alone.
    """
    problem = _context_problem(context)
    if problem is not None:
        return problem
    obj = context.active_object
    target = obj.animation_data.action
    name = target.get(SOURCE_PROPERTY)
    if not name:
        return f"the action {target.name!r} is not an emphasised one: press Emphasize first"
    source = bpy.data.actions.get(name)
    if source is None:
        return f"the original action {name!r} of {target.name!r} is gone"
    notes: list[str] = []
    try:
        out = emphasised_output(obj, source, context.scene.emphasis, _fps(context), notes)
    except (ValueError, KeyError) as exc:
        return str(exc)
    bag = _channelbag(target, obj)
    if bag is None:
        return f"the action {target.name!r} has no channels for {obj.name!r}"
    _fill(bag, out, bool(context.scene.emphasis.insert_keys) and not core.is_dense_output(out), notes)
    target.update_tag()  # the keys changed under the depsgraph: re-evaluate the pose
    _average_inherit(obj, out)
    try:
        bpy.ops.ed.undo_push(message="Emphasis: live update")
    except RuntimeError:  # no window (Blender as a module, background mode): no undo stack
        pass
    return None


class _Panel:
    bl_region_type = "UI"
    bl_category = "Emphasis"
    bl_label = "Emphasis"

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout  # type: ignore[attr-defined]
        props = context.scene.emphasis
        layout.prop(props, "preset")
        col = layout.column(align=True)
        col.prop(props, "t_rate")
        col.prop(props, "a_rate")
        col.prop(props, "shape_rate")
        layout.prop(props, "preserve_volume")
        box = layout.column(heading="Effects", align=True)
        for effect in core.EFFECTS:
            box.prop(props, effect)
        capture = layout.column(heading="Motion capture", align=True)
        capture.prop(props, "key_density")
        capture.prop(props, "bound_heading")
        layout.prop(props, "selected_only")
        layout.prop(props, "output")
        layout.prop(props, "insert_keys")
        row = layout.row(align=True)
        row.operator(EmphasizeOperator.bl_idname, icon="ACTION")
        row.prop(props, "live", toggle=True, icon="REC")


class GraphEditorPanel(_Panel, bpy.types.Panel):
    bl_space_type = "GRAPH_EDITOR"
    bl_idname = "EMPHASIS_PT_graph"


class DopeSheetPanel(_Panel, bpy.types.Panel):
    bl_space_type = "DOPESHEET_EDITOR"
    bl_idname = "EMPHASIS_PT_dopesheet"


CLASSES = (EmphasisProperties, EmphasizeOperator, GraphEditorPanel, DopeSheetPanel)


def register() -> None:
    """Register the classes and ``Scene.emphasis``."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.emphasis = PointerProperty(type=EmphasisProperties)


def unregister() -> None:
    """Remove ``Scene.emphasis`` and the classes."""
    del bpy.types.Scene.emphasis
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
