"""Render ``docs/blender.png`` with bpy (``make blender-screenshot``): an arm keyed in Blender,
the original action (grey, top) above the add-on's emphasised action (orange, rates 0.8/0.8,
shape 0.03) at five frames, seen from the side.

Run with the Blender venv: ``.venv-blender/bin/python -m app.blender.screenshot docs/blender.png``.
"""

from __future__ import annotations

import importlib
import math
import sys
import tempfile
import zipfile
from pathlib import Path

import bpy

from app.blender.build import build

FRAMES = (1, 9, 14, 20, 30)
KEYS = ((1, 0.0), (14, 80.0), (30, 80.0))


def _material(name: str, rgb: tuple[float, float, float]) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = (*rgb, 1.0)
    return mat


def _figure(name: str, x: float, material: bpy.types.Material) -> bpy.types.Object:
    arm = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, arm)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.location = (x, 0.0, 0.0)
    bpy.ops.object.mode_set(mode="EDIT")
    chain = [("upper", (0, 0, 0), (0, 0, 1.0)), ("lower", (0, 0, 1.0), (0, 0, 1.8)),
             ("hand", (0, 0, 1.8), (0, 0, 2.2))]
    parent = None
    for bone, head, tail in chain:
        eb = arm.edit_bones.new(bone)
        eb.head, eb.tail, eb.parent = head, tail, parent
        parent = eb
    bpy.ops.object.mode_set(mode="OBJECT")
    for bone, head, tail in chain:
        length = tail[2] - head[2]
        bpy.ops.mesh.primitive_cube_add(size=1.0)
        box = bpy.context.active_object
        box.scale = (0.18, length, 0.18)
        box.data.materials.append(material)
        box.parent, box.parent_type, box.parent_bone = obj, "BONE", bone
        box.location = (0.0, -length / 2, 0.0)  # bone parenting sits at the tail
        obj.pose.bones[bone].rotation_mode = "XYZ"
    bpy.context.view_layer.objects.active = obj
    for f, a in KEYS:
        for bone, share in (("upper", 1.0), ("lower", 0.6)):
            obj.pose.bones[bone].rotation_euler = (math.radians(a * share), 0.0, 0.0)
            obj.pose.bones[bone].keyframe_insert("rotation_euler", frame=f)
    return obj


def render(target: Path) -> Path:
    """Render the picture to ``target`` (PNG)."""
    tmp = Path(tempfile.mkdtemp(prefix="emphasis-shot-"))
    zipfile.ZipFile(build(tmp / "addon.zip")).extractall(tmp / "addons")
    sys.path.insert(0, str(tmp / "addons"))
    # The add-on by its installed name, from the zip just extracted (not the checkout's package).
    emphasis_studio = importlib.import_module("emphasis_studio")

    bpy.ops.wm.read_factory_settings(use_empty=True)
    emphasis_studio.register()
    scene = bpy.context.scene
    scene.render.fps = 24
    grey, orange = _material("original", (0.55, 0.55, 0.58)), _material("emphasised", (0.95, 0.5, 0.15))
    from bpy_extras import anim_utils

    for n, frame in enumerate(FRAMES):
        for row, (label, material) in enumerate((("original", grey), ("emphasised", orange))):
            fig = _figure(f"{label} {frame}", 0.0, material)
            fig.location = (0.0, 3.2 * n, -2.8 * row)
            if label == "emphasised":
                # The rates of the picture in docs/blender.md (no preset has them).
                props = scene.emphasis
                props.t_rate, props.a_rate, props.shape_rate = 0.8, 0.8, 0.03
                assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
            # Each figure holds its own frame: the action's values there, then no animation.
            action = fig.animation_data.action
            bag = anim_utils.action_get_channelbag_for_slot(action, fig.animation_data.action_slot)
            values = [(fc.data_path, fc.array_index, fc.evaluate(float(frame))) for fc in bag.fcurves]
            fig.animation_data_clear()
            for path, index, value in values:
                fig.path_resolve(path)[index] = value
    cam_data = bpy.data.cameras.new("camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 16.0
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = (30.0, 6.4, -1.0)
    cam.rotation_euler = (math.radians(90.0), 0.0, math.radians(90.0))
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "MATERIAL"
    scene.render.resolution_x, scene.render.resolution_y = 1200, 600
    scene.render.film_transparent = False
    scene.render.filepath = str(target.resolve())
    bpy.ops.render.render(write_still=True)
    emphasis_studio.unregister()
    return target


if __name__ == "__main__":
    print(render(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/blender.png")))
