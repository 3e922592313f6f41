"""The add-on on motion capture (issue 22), in bpy: dense actions go through the capture
pipeline with the bones' rest orientations, Live updates in place, selected bones only,
clear messages on bad input, and the zip is both a legacy add-on and an extension."""

from __future__ import annotations

import math
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path
from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from app.blender.build import build  # noqa: E402

_DIR = Path(tempfile.mkdtemp(prefix="emphasis-addon-capture-"))
_ZIP = build(_DIR / "emphasis_studio_blender.zip")
zipfile.ZipFile(_ZIP).extractall(_DIR / "addons")
sys.path.insert(0, str(_DIR / "addons"))
import emphasis_studio  # noqa: E402

CMU_BVH = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "cmu-01_01.bvh"
FRAMES = 96


@pytest.fixture
def registered() -> Any:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    emphasis_studio.register()
    yield bpy.context.scene.emphasis
    emphasis_studio.unregister()


def dense_arm(frames: int = FRAMES, axis_angle: bool = False) -> Any:
    """A three-bone arm whose bones point along world +X, +Z and +X (rest orientations that
    are not the identity), keyed on every frame: a swing, a stop, a swing back."""
    arm = bpy.data.armatures.new("Arm")
    obj = bpy.data.objects.new("Arm", arm)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.context.scene.render.fps = 24
    bpy.ops.object.mode_set(mode="EDIT")
    upper = arm.edit_bones.new("upper")
    upper.head, upper.tail = (0, 0, 1), (1, 0, 1)
    lower = arm.edit_bones.new("lower")
    lower.head, lower.tail, lower.parent = (1, 0, 1), (1, 0, 2), upper
    hand = arm.edit_bones.new("hand")
    hand.head, hand.tail, hand.parent = (1, 0, 2), (1.3, 0, 2), lower
    bpy.ops.object.mode_set(mode="OBJECT")
    pb = obj.pose.bones
    pb["upper"].rotation_mode = "XYZ"
    pb["lower"].rotation_mode = "AXIS_ANGLE" if axis_angle else "QUATERNION"
    pb["hand"].rotation_mode = "ZXY"
    t = np.arange(frames)
    swing = np.radians(60.0) * np.clip(np.sin(np.pi * t / (frames / 2)), 0.0, None)
    for f in range(frames):
        a = float(swing[f])
        pb["upper"].rotation_euler = (0.2 * a, 0.0, a)
        pb["upper"].keyframe_insert("rotation_euler", frame=f + 1)
        if axis_angle:
            pb["lower"].rotation_axis_angle = (0.8 * a, 1.0, 0.0, 0.0)
            pb["lower"].keyframe_insert("rotation_axis_angle", frame=f + 1)
        else:
            pb["lower"].rotation_quaternion = (math.cos(0.4 * a), math.sin(0.4 * a), 0.0, 0.0)
            pb["lower"].keyframe_insert("rotation_quaternion", frame=f + 1)
        pb["hand"].rotation_euler = (0.5 * a, 0.0, 0.0)  # about X: the tail moves (Y is the bone)
        pb["hand"].keyframe_insert("rotation_euler", frame=f + 1)
    return obj


def keys(action: Any, obj: Any) -> dict[tuple[str, int], np.ndarray]:
    from bpy_extras import anim_utils

    bag = anim_utils.action_get_channelbag_for_slot(action, action.slots[0])
    out = {}
    for fc in bag.fcurves:
        co = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
        fc.keyframe_points.foreach_get("co", co)
        out[(fc.data_path, fc.array_index)] = co.reshape(-1, 2).astype(np.float64)
    return out


def world_tails(obj: Any, action: Any, frames: range) -> np.ndarray:
    obj.animation_data.action = action
    obj.animation_data.action_slot = action.slots[0]
    out = []
    for f in frames:
        bpy.context.scene.frame_set(f)
        out.append([np.array(obj.matrix_world @ b.tail) for b in obj.pose.bones])
    return np.array(out)


def test_a_dense_action_is_capture_and_rates_zero_give_it_back(registered: Any) -> None:
    obj = dense_arm()
    source = obj.animation_data.action
    before = keys(source, obj)
    registered.t_rate = registered.a_rate = 0.0
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    out = obj.animation_data.action
    assert out is not source and out[emphasis_studio.SOURCE_PROPERTY] == source.name
    assert emphasis_studio._SESSION.captured is not None  # the capture pipeline ran
    # The rest orientations are baked in and taken out again: the same world pose.
    np.testing.assert_allclose(world_tails(obj, out, range(1, FRAMES + 1)),
                               world_tails(obj, source, range(1, FRAMES + 1)), atol=1e-4)
    assert keys(source, obj).keys() == before.keys()
    assert all(np.array_equal(keys(source, obj)[k], v) for k, v in before.items())


def test_emphasis_on_capture_shows_and_keeps_each_bones_mode(registered: Any) -> None:
    obj = dense_arm()
    source = obj.animation_data.action
    registered.t_rate = registered.a_rate = 0.8
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    got = keys(obj.animation_data.action, obj)
    assert {path.rsplit(".", 1)[1] for path, _ in got} == {"rotation_euler", "rotation_quaternion"}
    moved = np.abs(world_tails(obj, obj.animation_data.action, range(1, FRAMES + 1))
                   - world_tails(obj, source, range(1, FRAMES + 1))).max()
    assert moved > 0.05  # the emphasis shows in the evaluated pose


def test_axis_angle_bones_are_read_and_written(registered: Any) -> None:
    obj = dense_arm(axis_angle=True)
    registered.t_rate = registered.a_rate = 0.0
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    got = keys(obj.animation_data.action, obj)
    assert ('pose.bones["lower"].rotation_axis_angle', 0) in got
    source = bpy.data.actions[obj.animation_data.action[emphasis_studio.SOURCE_PROPERTY]]
    np.testing.assert_allclose(world_tails(obj, obj.animation_data.action, range(1, FRAMES + 1, 5)),
                               world_tails(obj, source, range(1, FRAMES + 1, 5)), atol=1e-4)


def test_live_rewrites_the_emphasised_action_in_place(registered: Any) -> None:
    obj = dense_arm()
    source = obj.animation_data.action
    before = keys(source, obj)
    registered.a_rate = 0.3
    bpy.ops.emphasis.emphasize()
    out = obj.animation_data.action
    first = keys(out, obj)
    registered.live = True
    registered.a_rate = 0.9  # with Live on, the update is scheduled (debounced) ...
    assert bpy.app.timers.is_registered(emphasis_studio._live_tick)
    assert emphasis_studio.live_update(bpy.context) is None  # ... and here run at once
    assert obj.animation_data.action is out and len(bpy.data.actions) == 2  # in place, no new action
    second = keys(out, obj)
    assert second.keys() == first.keys()
    assert max(np.abs(second[k][:, 1] - first[k][:, 1]).max() for k in first) > 1e-3
    assert all(np.array_equal(keys(source, obj)[k], v) for k, v in before.items())  # original untouched
    # The same result as emphasising afresh at the new rate.
    registered.live = False
    obj.animation_data.action = source
    bpy.ops.emphasis.emphasize()
    fresh = keys(obj.animation_data.action, obj)
    for k in fresh:
        np.testing.assert_allclose(second[k], fresh[k], atol=1e-5)
    bpy.app.timers.unregister(emphasis_studio._live_tick)


def test_live_explains_when_it_cannot_run(registered: Any) -> None:
    obj = dense_arm()
    message = emphasis_studio.live_update(bpy.context)
    assert message is not None and "not an emphasised one" in message
    obj.animation_data.action = None
    assert "no action" in emphasis_studio.live_update(bpy.context)


def test_selected_bones_only(registered: Any) -> None:
    obj = dense_arm()
    source = obj.animation_data.action
    for bone in obj.pose.bones:
        bone.select = bone.name == "hand"
    registered.selected_only = True
    registered.a_rate = registered.t_rate = 0.9
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    out = obj.animation_data.action
    frames = range(1, FRAMES + 1, 3)
    got, want = world_tails(obj, out, frames), world_tails(obj, source, frames)
    np.testing.assert_allclose(got[:, :2], want[:, :2], atol=1e-4)  # upper and lower as captured
    assert np.abs(got[:, 2] - want[:, 2]).max() > 1e-3  # the hand emphasised
    for bone in obj.pose.bones:
        bone.select = False
    obj.animation_data.action = source
    # Nothing selected: one message (in the status bar; bpy.ops raises it for a script).
    with pytest.raises(RuntimeError, match="Emphasize: Selected bones only is on and no bone is selected$"):
        bpy.ops.emphasis.emphasize()


def test_the_heading_switch_reaches_the_engine(registered: Any) -> None:
    dense_arm()
    assert registered.bound_heading  # on by default, as in the standalone tool
    assert emphasis_studio._settings(registered).bound_heading
    registered.bound_heading = False
    assert not emphasis_studio._settings(registered).bound_heading


def test_no_armature_has_a_reason(registered: Any) -> None:
    assert not bpy.ops.emphasis.emphasize.poll()
    problem = emphasis_studio._context_problem(bpy.context)
    assert problem is not None and "armature" in problem


def test_bad_actions_give_one_message_and_keep_the_original(registered: Any) -> None:
    obj = dense_arm(frames=12)
    source = obj.animation_data.action
    fc = source.layers[0].strips[0].channelbags[0].fcurves.new("location", index=0)  # not a bone: left out
    fc.keyframe_points.insert(1, 0.0)
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    obj.animation_data.action = source
    bag = source.layers[0].strips[0].channelbags[0]
    bone_curve = bag.fcurves.find('pose.bones["hand"].rotation_euler', index=1)
    bone_curve.keyframe_points[3].co = (4.0, 1e30)
    before = keys(source, obj)
    with pytest.raises(RuntimeError, match=r'hand"\]\.rotation_euler\[1\] has a key of 1e\+30 at frame 4'):
        bpy.ops.emphasis.emphasize()
    assert obj.animation_data.action is source
    assert all(np.array_equal(keys(source, obj)[k], v) for k, v in before.items())


def test_an_action_with_one_key_says_so(registered: Any) -> None:
    obj = dense_arm(frames=1)
    source = obj.animation_data.action
    # One key on each curve is a keyframed action (not capture): emphasised as one, nothing to move.
    assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
    assert obj.animation_data.action is not source and source.users >= 1


def test_the_zip_is_a_legacy_add_on_and_an_extension() -> None:
    with zipfile.ZipFile(_ZIP) as z:
        names = set(z.namelist())
        manifest = tomllib.loads(z.read("emphasis_studio/blender_manifest.toml").decode())
    # One folder in the zip: Blender's extension installer accepts it, and so does the legacy one.
    assert {n.split("/")[0] for n in names} == {"emphasis_studio"}
    assert "emphasis_studio/__init__.py" in names
    assert manifest["id"] == "emphasis_studio" and manifest["type"] == "add-on"
    assert manifest["schema_version"] == "1.0.0"
    assert manifest["version"] == ".".join(str(v) for v in emphasis_studio.bl_info["version"])
    minimum = tuple(int(v) for v in manifest["blender_version_min"].split("."))
    assert minimum == emphasis_studio.bl_info["blender"]
    assert manifest["license"] and manifest["license"][0].startswith("SPDX:")
    assert set(manifest) >= {"name", "tagline", "maintainer"}


@pytest.mark.skipif(not CMU_BVH.is_file(), reason=f"motion capture not found at {CMU_BVH}")
def test_the_cmu_capture_imported_by_blender_meets_every_figure() -> None:
    from benchmarks.blender_capture import measure

    figures = measure(str(CMU_BVH))
    assert figures["p95"] >= 4.0, figures
    assert figures["speed_ratio"] <= 1.3, figures
    assert figures["slide"] <= 0.01 < figures["slide_unplanted"], figures
    assert figures["original_unchanged"], figures
    assert len(figures["feet"]) == 2 and figures["contact_frames"] > 0
