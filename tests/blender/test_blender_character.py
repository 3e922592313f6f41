"""A skinned, animated character written by Blender's own glTF exporter (through bpy), read by
the project: the motion by engine.formats.gltf_import, the mesh by app.render.character, and the
mesh skinned by the project (the engine's poses, linear blend skinning as shaders/mesh.glsl
does it) where Blender's armature deformation puts it, resampled or keyframed."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from app.render.character import joint_matrices, load_character  # noqa: E402
from app.render.poses import poses_at  # noqa: E402
from engine.formats.gltf_import import load_gltf  # noqa: E402
from engine.method.emphasis import emphasize  # noqa: E402
from tests.blender.test_addon import KEYS, rig  # noqa: E402

#: Rings of the tube round the rig's chain, and vertices per ring.
RINGS, SIDES = 13, 8


def tube(obj: Any) -> Any:
    """A tube round the rig's bones (upper, lower, hand: their heads and tails), each ring
    weighted to the bone it lies on, blended with the next bone near the joints, bound to the
    armature by an Armature modifier (what Blender's skinning exports as the glTF skin)."""
    heads = [np.array(obj.data.bones[n].head_local) for n in ("upper", "lower", "hand")]
    tail = np.array(obj.data.bones["hand"].tail_local)
    path = [*heads, tail]
    verts: list[tuple[float, float, float]] = []
    weights: list[dict[str, float]] = []
    names = ("upper", "lower", "hand")
    for r in range(RINGS):
        u = 3.0 * r / (RINGS - 1)  # 0..3 along the three bones
        b = min(int(u), 2)
        centre = path[b] + (path[b + 1] - path[b]) * (u - b)
        axis = path[b + 1] - path[b]
        axis = axis / np.linalg.norm(axis)
        side = np.cross(axis, [1.0, 0.0, 0.0])
        side = side / np.linalg.norm(side)
        other = np.cross(axis, side)
        near = u - b  # 0 at the bone's head
        w = {names[b]: 1.0}
        if b > 0 and near < 0.25:  # blended with the bone before near its head
            w = {names[b]: 0.5 + 2.0 * near, names[b - 1]: 0.5 - 2.0 * near}
        for s in range(SIDES):
            a = 2.0 * math.pi * s / SIDES
            p = centre + 0.08 * (math.cos(a) * side + math.sin(a) * other)
            verts.append((float(p[0]), float(p[1]), float(p[2])))
            weights.append(w)
    faces = []
    for r in range(RINGS - 1):
        for s in range(SIDES):
            a, b2 = r * SIDES + s, r * SIDES + (s + 1) % SIDES
            faces.append((a, b2, b2 + SIDES, a + SIDES))
    mesh = bpy.data.meshes.new("Body")
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    body = bpy.data.objects.new("Body", mesh)
    bpy.context.scene.collection.objects.link(body)
    body.parent = obj
    groups = {n: body.vertex_groups.new(name=n) for n in names}
    for i, w in enumerate(weights):
        for n, value in w.items():
            groups[n].add([i], value, "REPLACE")
    body.modifiers.new("Armature", "ARMATURE").object = obj
    return body


def exported(tmp_path: Path, sampled: bool, scaled: bool = False) -> tuple[Any, Any, Path]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    obj = rig()
    obj.location = (0.5, -0.25, 0.1)
    if scaled:
        # The lower bone squashes and stretches differently on each axis (the hand below inherits it).
        lower = obj.pose.bones["lower"]
        for f, xyz in ((1, (1.0, 1.0, 1.0)), (20, (1.4, 0.7, 1.1)), (40, (0.8, 1.3, 0.9))):
            lower.scale = xyz
            lower.keyframe_insert("scale", frame=f)
    body = tube(obj)
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 40
    path = tmp_path / ("dense.glb" if sampled else "sparse.glb")
    bpy.ops.export_scene.gltf(filepath=str(path), export_format="GLB", export_animations=True,
                              export_force_sampling=sampled, export_yup=True, export_skins=True)
    return obj, body, path


def blender_vertices(body: Any, frame: int) -> np.ndarray:
    """The deformed mesh's vertices in world space at ``frame``, in glTF's Y-up axes (x, z, -y)."""
    bpy.context.scene.frame_set(frame)
    evaluated = body.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        out = np.array([tuple(evaluated.matrix_world @ v.co) for v in mesh.vertices])
    finally:
        evaluated.to_mesh_clear()
    return np.stack([out[:, 0], out[:, 2], -out[:, 1]], axis=1)


@pytest.mark.parametrize(("sampled", "scaled"), [(True, False), (False, False), (True, True), (False, True)])
def test_blender_character_skins_where_blender_deforms_it(sampled: bool, scaled: bool,
                                                          tmp_path: Path) -> None:
    _obj, body, path = exported(tmp_path, sampled, scaled)
    motion = load_gltf(path)
    assert bool(motion.axis_scales) == scaled  # a bone's scale that differs between axes is carried
    loaded = load_character(path, motion)
    character = loaded.character
    assert character is not None, loaded.summary()
    assert character.triangle_count == 2 * SIDES * (RINGS - 1)
    still = motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    result = emphasize(still)
    # Keyframed, the file holds Blender's keys (the hand's at 1, 15 and 40, the others' at KEYS,
    # the scale's at 1, 20, 40), not its Bézier curves between them: compared where every bone has
    # a key.
    frames = np.array([f for f, _ in KEYS] if sampled else [1, 40], dtype=float)
    left, _right = poses_at(result, frames)
    matrices = joint_matrices(character, left)  # (F, J, 4, 4)
    (part,) = character.parts
    positions = np.concatenate([part.vertices[:, :3], np.ones((part.vertices.shape[0], 1))], axis=1)
    joints = part.vertices[:, 8:12].astype(int)
    weights = part.vertices[:, 12:16].astype(float)
    for k, f in enumerate(frames):
        blended = np.einsum("vj,vjab->vab", weights, matrices[k][joints])
        ours = np.einsum("vab,vb->va", blended, positions)[:, :3]
        theirs = blender_vertices(body, int(f))
        # The exporter may split and reorder vertices: every vertex of each near one of the other's.
        gap = np.linalg.norm(ours[:, None] - theirs[None], axis=2)
        assert gap.min(axis=1).max() < 1e-4, f"frame {f:g}: a skinned vertex is off Blender's mesh"
        assert gap.min(axis=0).max() < 1e-4, f"frame {f:g}: a vertex of Blender's mesh is off ours"
