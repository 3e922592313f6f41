"""The Blender add-on, run in-process with ``bpy`` (``.venv-blender``, built by ``make test``):
installed from the zip ``make blender-addon`` builds, registered, run on armatures keyed
here, its F-curves compared with the engine's ``emphasize`` on the same keys (1e-6)."""

from __future__ import annotations

import math
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from app.blender.build import build  # noqa: E402

_DIR = Path(tempfile.mkdtemp(prefix="emphasis-addon-"))
zipfile.ZipFile(build(_DIR / "emphasis_studio_blender.zip")).extractall(_DIR / "addons")
sys.path.insert(0, str(_DIR / "addons"))
import emphasis_studio  # noqa: E402

from engine.capture.euler import matrices_from_euler  # noqa: E402
from engine.formats.gltf_import import quaternion_matrices  # noqa: E402
from engine.method.emphasis import emphasize, sample  # noqa: E402
from engine.method.volume import cross_section  # noqa: E402
from engine.model.curves import BEZIER, Channel  # noqa: E402
from engine.model.motion import Motion  # noqa: E402
from engine.model.presets import PRESET_NAMES, preset_settings  # noqa: E402
from engine.model.settings import EmphasisSettings  # noqa: E402
from engine.model.skeleton import Segment, Skeleton, SkeletonObject  # noqa: E402

KEYS = ((1, 0.0), (12, 70.0), (20, -25.0), (34, 10.0), (40, 10.0))


def _bezier(frames: Any, values: Any) -> Channel:
    """Blender's default keys: Bézier with auto-clamped handles."""
    return Channel.make(frames, values, np.full(len(frames), BEZIER, dtype=np.int8))


def test_the_engine_comes_from_the_zip() -> None:
    import engine

    assert Path(engine.__file__).is_relative_to(_DIR / "addons" / "emphasis_studio" / "vendor")


@pytest.fixture
def registered() -> Any:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    emphasis_studio.register()
    yield bpy.context.scene.emphasis
    emphasis_studio.unregister()


def rig(quaternion_lower: bool = False, thumb: bool = False, smoothing: str = "NONE") -> Any:
    """An armature upper -> lower -> hand, keyed in Euler XYZ (lower in quaternions if asked);
    with ``thumb``, an unkeyed bone on ``lower`` whose head is off lower's axis. The keys are
    Blender's default Bézier keys (auto-clamped handles); their F-curves' ``auto_smoothing``
    is ``smoothing`` ("NONE": the automatic handles are the engine's rule, so
    :func:`engine_result` builds the same curves)."""
    arm = bpy.data.armatures.new("Rig")
    obj = bpy.data.objects.new("Rig", arm)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.context.scene.render.fps = 24
    bpy.ops.object.mode_set(mode="EDIT")
    upper = arm.edit_bones.new("upper")
    upper.head, upper.tail = (0, 0, 0), (0, 0, 1)
    lower = arm.edit_bones.new("lower")
    lower.head, lower.tail, lower.parent = (0, 0, 1), (0, 0.3, 1.8), upper
    hand = arm.edit_bones.new("hand")
    hand.head, hand.tail, hand.parent = (0, 0.3, 1.8), (0, 0.4, 2.1), lower
    if thumb:
        bone = arm.edit_bones.new("thumb")
        bone.head, bone.tail, bone.parent = (0.1, 0.2, 1.5), (0.2, 0.3, 1.6), lower
    bpy.ops.object.mode_set(mode="OBJECT")
    pb = obj.pose.bones
    pb["upper"].rotation_mode = "XYZ"
    pb["lower"].rotation_mode = "QUATERNION" if quaternion_lower else "XYZ"
    pb["hand"].rotation_mode = "ZXY"
    for f, a in KEYS:
        r = math.radians(a)
        pb["upper"].rotation_euler = (r, 0.0, 0.4 * r)
        pb["upper"].keyframe_insert("rotation_euler", frame=f)
        pb["upper"].location = (0.0, 0.02 * a / 70.0, 0.0)
        pb["upper"].keyframe_insert("location", frame=f)
        if quaternion_lower:
            pb["lower"].rotation_quaternion = (math.cos(r), math.sin(r), 0.2 * math.sin(r), 0.0)
            pb["lower"].rotation_quaternion.normalize()
            pb["lower"].keyframe_insert("rotation_quaternion", frame=f)
        else:
            pb["lower"].rotation_euler = (-0.8 * r, 0.1, 0.0)
            pb["lower"].keyframe_insert("rotation_euler", frame=f)
    for f, a in ((1, 0.0), (15, 40.0), (40, -10.0)):
        pb["hand"].rotation_euler = (0.0, math.radians(a), 0.0)
        pb["hand"].keyframe_insert("rotation_euler", frame=f)
    for fc in _action_fcurves(obj):
        fc.auto_smoothing = smoothing
        fc.update()
    return obj


def _action_fcurves(obj: Any) -> list[Any]:
    from bpy_extras import anim_utils

    action = obj.animation_data.action
    return list(anim_utils.action_get_channelbag_for_slot(action, action.slots[0]).fcurves)


def curves(action: Any, obj: Any) -> dict[tuple[str, int], np.ndarray]:
    """(data path, index) -> (K, 2) keys (frame, value) of ``action``."""
    from bpy_extras import anim_utils

    bag = anim_utils.action_get_channelbag_for_slot(action, action.slots[0])
    out = {}
    for fc in bag.fcurves:
        co = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
        fc.keyframe_points.foreach_get("co", co)
        out[(fc.data_path, fc.array_index)] = co.reshape(-1, 2).astype(np.float64)
    return out


def engine_result(settings: EmphasisSettings, quaternion_lower: bool = False) -> tuple[Motion, Any]:
    """The engine's emphasis of :func:`rig`'s keys, built here independently of the add-on."""
    # Every keyed channel: Blender's default keys, Bézier with auto-clamped handles.
    frames = [f for f, _ in KEYS]
    deg = np.array([a for _, a in KEYS])
    rot = {("upper", "x"): _bezier(frames, deg), ("upper", "y"): _bezier(frames, 0.0 * deg),
           ("upper", "z"): _bezier(frames, np.degrees(0.4 * np.radians(deg)))}
    if not quaternion_lower:
        rot |= {("lower", "x"): _bezier(frames, -0.8 * deg),
                ("lower", "y"): _bezier(frames, np.full(deg.size, math.degrees(0.1))),
                ("lower", "z"): _bezier(frames, 0.0 * deg)}
    hand = [1, 15, 40]
    rot |= {("hand", "x"): _bezier(hand, [0.0, 0.0, 0.0]),
            ("hand", "y"): _bezier(hand, [0, 40, -10]),
            ("hand", "z"): _bezier(hand, [0.0, 0.0, 0.0])}
    trans = {("upper", "x"): _bezier(frames, 0.0 * deg),
             ("upper", "y"): _bezier(frames, 0.02 * deg / 70.0),
             ("upper", "z"): _bezier(frames, 0.0 * deg)}
    sk = Skeleton.build([
        SkeletonObject("upper", None, (0, 0, 0), Segment(1.0), "ZYX"),
        SkeletonObject("lower", "upper", (0, 1, 0), Segment(math.hypot(0.3, 0.8)), "ZYX"),
        SkeletonObject("hand", "lower", (0, math.hypot(0.3, 0.8), 0), Segment(math.hypot(0.1, 0.3)), "YXZ"),
    ])
    return Motion(sk, rot, 24.0, settings=settings, translations=trans), None


def test_register_and_unregister() -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    emphasis_studio.register()
    assert hasattr(bpy.types.Scene, "emphasis")
    assert "EMPHASIS_PT_graph" in dir(bpy.types) and "EMPHASIS_PT_dopesheet" in dir(bpy.types)
    assert bpy.types.EMPHASIS_PT_graph.bl_space_type == "GRAPH_EDITOR"
    assert bpy.types.EMPHASIS_PT_dopesheet.bl_space_type == "DOPESHEET_EDITOR"
    assert bpy.ops.emphasis.emphasize.idname() == "EMPHASIS_OT_emphasize"
    assert "UNDO" in emphasis_studio.EmphasizeOperator.bl_options
    emphasis_studio.unregister()
    assert not hasattr(bpy.types.Scene, "emphasis")
    assert "EMPHASIS_PT_graph" not in dir(bpy.types)
    emphasis_studio.register()  # and again: nothing left behind
    emphasis_studio.unregister()


def test_euler_action_matches_the_engine(registered: Any) -> None:
    obj = rig()
    original = obj.animation_data.action
    before = curves(original, obj)
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    new = obj.animation_data.action
    assert new is not original and original.use_fake_user
    assert curves(original, obj).keys() == before.keys()
    for key, keys in curves(original, obj).items():
        np.testing.assert_array_equal(keys, before[key])  # the original is untouched
    motion, _ = engine_result(EmphasisSettings())
    result = emphasize(motion)
    frames = motion.baked_frames()
    s = sample(result, frames)
    got = curves(new, obj)
    sk = motion.skeleton
    for bone in ("upper", "lower", "hand"):
        for k in range(3):
            keys = got[(f'pose.bones["{bone}"].rotation_euler', k)]
            np.testing.assert_array_equal(keys[:, 0], frames)
            np.testing.assert_allclose(keys[:, 1], np.radians(s.emphasised[:, sk.index(bone), k]), atol=1e-6)
    loc = got[('pose.bones["upper"].location', 1)]
    np.testing.assert_allclose(loc[:, 1], s.translation[:, sk.index("upper"), 1], atol=1e-6)
    assert not np.allclose(s.emphasised, s.original, atol=1e-3)  # the emphasis did something


def test_quaternion_bone_is_converted_with_continuity(registered: Any) -> None:
    obj = rig(quaternion_lower=True)
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    got = curves(obj.animation_data.action, obj)
    q = np.stack([got[('pose.bones["lower"].rotation_quaternion', k)][:, 1] for k in range(4)], axis=1)
    assert np.all(np.einsum("fi,fi->f", q[1:], q[:-1]) > 0.9)  # continuous in sign
    # The same rotations as the engine's emphasised Euler curves of the action's quaternion keys.
    from emphasis_studio import core

    frames = np.array([f for f, _ in KEYS], float)
    r = np.radians([a for _, a in KEYS])
    wxyz = np.stack([np.cos(r), np.sin(r), 0.2 * np.sin(r), 0.0 * r], axis=1)
    wxyz /= np.linalg.norm(wxyz, axis=1, keepdims=True)
    order, angles = core.quaternion_euler(wxyz)
    motion, _ = engine_result(EmphasisSettings(), quaternion_lower=True)
    rot = dict(motion.rotations)
    rot |= {("lower", a): Channel.make(frames, angles[:, k]) for k, a in enumerate("xyz")}
    sk = Skeleton.build([SkeletonObject(o.name, o.parent, o.offset, o.segment, order) if o.name == "lower"
                         else o for o in motion.skeleton.objects])
    motion = Motion(sk, rot, 24.0, translations=motion.translations)
    s = sample(emphasize(motion), motion.baked_frames())
    expected = matrices_from_euler(s.emphasised[:, sk.index("lower")], order)
    np.testing.assert_allclose(quaternion_matrices(q[:, [1, 2, 3, 0]]), expected, atol=1e-6)


def test_rates_zero_reproduce_the_keys(registered: Any) -> None:
    obj = rig()
    registered.t_rate = registered.a_rate = 0.0
    before = curves(obj.animation_data.action, obj)
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    got = curves(obj.animation_data.action, obj)
    for (path, k), keys in before.items():
        at = np.isin(got[(path, k)][:, 0], keys[:, 0])
        np.testing.assert_allclose(got[(path, k)][at, 1], keys[:, 1], atol=1e-6)


def test_nla_track_on_top(registered: Any) -> None:
    obj = rig()
    original = obj.animation_data.action
    registered.output = "NLA"
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    ad = obj.animation_data
    assert ad.action is None
    tracks = list(ad.nla_tracks)
    assert [t.strips[0].action for t in tracks][0] is original
    top = tracks[-1].strips[0]
    assert top.action.name == f"{original.name} emphasised" and top.blend_type == "REPLACE"


def test_control_points_as_keyframes(registered: Any) -> None:
    obj = rig()
    registered.insert_keys = True
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    got = curves(obj.animation_data.action, obj)
    motion, _ = engine_result(EmphasisSettings())
    result = emphasize(motion)
    channel = result.emphasised.channel(result.keys.index(("upper", "x")))
    keys = got[('pose.bones["upper"].rotation_euler', 0)]
    np.testing.assert_allclose(keys[:, 0], channel.times, atol=1e-4)
    np.testing.assert_allclose(keys[:, 1], np.radians(channel.values), atol=1e-6)
    # Written with their interpolation and handles: Blender draws the engine's curve.
    fc = next(f for f in _action_fcurves(obj) if f.data_path == 'pose.bones["upper"].rotation_euler'
              and f.array_index == 0)
    assert {k.interpolation for k in fc.keyframe_points} == {"BEZIER"} and fc.auto_smoothing == "NONE"
    q = np.linspace(1.3, 39.7, 97)
    np.testing.assert_allclose([fc.evaluate(float(x)) for x in q], np.radians(channel.evaluate(q)), atol=1e-5)


@pytest.mark.parametrize("smoothing", ["NONE", "CONT_ACCEL"])
def test_bezier_keys_are_read_as_blender_evaluates_them(registered: Any, smoothing: str) -> None:
    obj = rig(smoothing=smoothing)
    fcurves = _action_fcurves(obj)
    free = fcurves[0].keyframe_points[2]  # a free handle, a linear and a constant interval
    free.handle_right_type = "FREE"
    free.handle_right = (free.co[0] + 3.0, free.co[1] + 0.4)
    fcurves[1].keyframe_points[1].interpolation = "LINEAR"
    fcurves[1].keyframe_points[3].interpolation = "CONSTANT"
    for fc in fcurves[:2]:
        fc.update()
    q = np.linspace(0.5, 41.0, 163)
    q = q[np.abs(q[:, None] - np.array([f for f, _ in KEYS])[None, :]).min(axis=1) > 1e-3]
    for fc in fcurves:
        channel = emphasis_studio.core._channel(emphasis_studio._keys(fc))
        expected = np.array([fc.evaluate(float(x)) for x in q])
        np.testing.assert_allclose(channel.evaluate(q), expected, atol=2e-6, err_msg=fc.data_path)


def test_shape_emphasis_becomes_bone_scale(registered: Any) -> None:
    obj = rig()
    registered.preset = "extreme"
    assert registered.shape_rate == pytest.approx(0.05)
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    assert all(b.inherit_scale == "FULL" for b in obj.data.bones)  # uniform scale: the armature as it was
    got = curves(obj.animation_data.action, obj)
    motion, _ = engine_result(preset_settings(EmphasisSettings(), "extreme"))
    s = sample(emphasize(motion), motion.baked_frames())
    sk = motion.skeleton
    assert any(p.endswith(".scale") for p, _ in got)
    for bone in ("upper", "lower", "hand"):
        key = (f'pose.bones["{bone}"].scale', 1)
        j = sk.index(bone)
        p = sk.parent_index[j]
        own = s.size[:, j] / (s.size[:, p] if p >= 0 else 1.0)
        if key in got:
            np.testing.assert_allclose(got[key][:, 1], own, atol=1e-6)
        else:
            np.testing.assert_allclose(own, 1.0, atol=1e-12)


def test_presets_are_the_engines(registered: Any) -> None:
    items = [item.identifier for item in registered.bl_rna.properties["preset"].enum_items]
    assert items == ["paper", *PRESET_NAMES]
    assert registered.preset == "paper"
    registered.anticipation, registered.preserve_volume = False, True
    for name in PRESET_NAMES:
        registered.preset = name
        want = preset_settings(EmphasisSettings(), name)
        got = (registered.t_rate, registered.a_rate, registered.shape_rate)
        np.testing.assert_allclose(got, (want.t_rate, want.a_rate, want.shape_rate), atol=1e-6)
    registered.preset = "paper"  # the paper's rates: the engine's defaults
    paper = EmphasisSettings()
    np.testing.assert_allclose((registered.t_rate, registered.a_rate, registered.shape_rate),
                               (paper.t_rate, paper.a_rate, paper.shape_rate), atol=1e-6)
    assert not registered.anticipation and registered.preserve_volume  # a preset sets the rates only


def volume_run(registered: Any) -> tuple[Any, dict[tuple[str, int], np.ndarray], np.ndarray, np.ndarray]:
    """:func:`rig` emphasised by the add-on with the extreme preset and preserve volume; its
    curves and the engine's sizes and cross-sections ``(F, N)`` of the same keys."""
    obj = rig()
    registered.preset = "extreme"
    registered.preserve_volume = True
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    motion, _ = engine_result(preset_settings(EmphasisSettings(preserve_volume=True), "extreme"))
    s = sample(emphasize(motion), motion.baked_frames())
    section = cross_section(motion, s.size)
    assert section is not None
    return obj, curves(obj.animation_data.action, obj), s.size, section


def test_preserve_volume_keys_the_scale_per_axis(registered: Any) -> None:
    obj, got, size, section = volume_run(registered)
    sk_names = ["upper", "lower", "hand"]
    keyed = 0
    for j, bone in enumerate(sk_names):
        path = f'pose.bones["{bone}"].scale'
        if (path, 1) not in got:
            np.testing.assert_allclose(size[:, j], 1.0, atol=1e-12)
            continue
        keyed += 1
        sx, sy, sz = (got[(path, k)][:, 1] for k in range(3))
        np.testing.assert_allclose(sy, size[:, j], atol=1e-6)  # along the bone (local +Y)
        np.testing.assert_allclose(sx, section[:, j], atol=1e-6)  # across: 1/sqrt(s)
        np.testing.assert_allclose(sz, section[:, j], atol=1e-6)
        np.testing.assert_allclose(sx * sy * sz, 1.0, atol=1e-6)  # the box volume factor
    assert keyed and np.abs(size - 1.0).max() > 0.05  # the shape emphasis did something
    # The children of scaled bones inherit the Average parent scale (1), not the full per-axis one.
    for bone in sk_names:
        parent = obj.data.bones[bone].parent
        scaled_parent = parent is not None and (f'pose.bones["{parent.name}"].scale', 1) in got
        assert obj.data.bones[bone].inherit_scale == ("AVERAGE" if scaled_parent else "FULL")


def test_preserve_volume_keeps_children_right(registered: Any) -> None:
    obj, got, size, _ = volume_run(registered)
    frames = got[('pose.bones["upper"].rotation_euler', 0)][:, 0]
    scene, pb = bpy.context.scene, obj.pose.bones
    names = ["upper", "lower", "hand"]

    def shear() -> float:
        worst = 0.0
        for f in frames[::3]:
            scene.frame_set(int(f))
            for j, bone in enumerate(names):
                m = np.array(pb[bone].matrix.to_3x3(), dtype=np.float64)
                s = size[int(f - frames[0]), j]
                # Each bone's own scale, s along it and 1/sqrt(s) across, and no shear.
                gram = m.T @ m
                worst = max(worst, float(np.abs(gram - np.diag(np.diag(gram))).max()))
                np.testing.assert_allclose(np.sqrt(np.diag(gram)), [1 / math.sqrt(s), s, 1 / math.sqrt(s)],
                                           atol=1e-5)
                np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-5)
                if pb[bone].parent is not None:  # the head stays at the parent's scaled end
                    np.testing.assert_allclose(pb[bone].head, pb[bone].parent.tail, atol=1e-5)
        return worst

    assert shear() < 1e-5
    for bone in ("lower", "hand"):  # with the full inheritance the children would shear
        obj.data.bones[bone].inherit_scale = "FULL"
    with pytest.raises(AssertionError):
        shear()


def test_preserve_volume_keeps_the_heads_where_the_uniform_scale_puts_them(registered: Any) -> None:
    heads = []
    for volume in (False, True):
        obj = rig(thumb=True)
        registered.preset, registered.preserve_volume = "extreme", volume
        assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
        got = curves(obj.animation_data.action, obj)
        frames = got[('pose.bones["upper"].rotation_euler', 0)][:, 0]
        at = []
        for f in frames:
            bpy.context.scene.frame_set(int(f))
            at.append([list(obj.pose.bones[b].head) for b in ("lower", "hand", "thumb")])
        heads.append(np.array(at))
        obj.hide_set(True)
    assert ('pose.bones["thumb"].location', 0) in got  # off the parent's axis: compensated
    assert ('pose.bones["hand"].location', 0) not in got  # at the parent's tail: nothing to do
    assert obj.data.bones["thumb"].inherit_scale == "AVERAGE"
    np.testing.assert_allclose(heads[1], heads[0], atol=1e-5)


def test_effect_switches_reach_the_engine(registered: Any) -> None:
    obj = rig()
    for effect in ("anticipation", "turn", "reaction"):
        setattr(registered, effect, False)
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    got = curves(obj.animation_data.action, obj)
    motion, _ = engine_result(EmphasisSettings(anticipation=False, turn=False, reaction=False))
    s = sample(emphasize(motion), motion.baked_frames())
    np.testing.assert_allclose(got[('pose.bones["upper"].rotation_euler', 0)][:, 1],
                               np.radians(s.emphasised[:, 0, 0]), atol=1e-6)


def test_no_armature_no_operator(registered: Any) -> None:
    assert not bpy.ops.emphasis.emphasize.poll()
