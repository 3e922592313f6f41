"""glTF files written by Blender's own exporter (through bpy) read by engine.formats.gltf_import:
resampled (dense, capture) and keyframed (sparse, keys kept); joint positions as Blender poses them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from engine.formats.gltf_import import load_gltf  # noqa: E402
from engine.method.emphasis import emphasize, sample  # noqa: E402
from engine.model.skeleton import forward_kinematics  # noqa: E402
from tests.blender.test_addon import KEYS, rig  # noqa: E402


def blender_heads(obj: Any, frames: np.ndarray) -> dict[str, np.ndarray]:
    """Each bone's head in world space at ``frames``, in glTF's Y-up axes (x, z, -y)."""
    out: dict[str, list[np.ndarray]] = {b.name: [] for b in obj.pose.bones}
    for f in frames:
        bpy.context.scene.frame_set(int(f))
        for pb in obj.pose.bones:
            x, y, z = obj.matrix_world @ pb.head
            out[pb.name].append(np.array([x, z, -y]))
    return {k: np.array(v) for k, v in out.items()}


def exported(tmp_path: Path, sampled: bool) -> tuple[Any, Path]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    obj = rig()
    obj.location = (0.5, -0.25, 0.1)
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 40
    path = tmp_path / ("dense.glb" if sampled else "sparse.glb")
    bpy.ops.export_scene.gltf(filepath=str(path), export_format="GLB", export_animations=True,
                              export_force_sampling=sampled, export_yup=True)
    return obj, path


def still(motion: Any) -> Any:
    return motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0))


@pytest.mark.parametrize("sampled", [True, False])
def test_blender_export_reads_back_as_blender_poses_it(sampled: bool, tmp_path: Path) -> None:
    obj, path = exported(tmp_path, sampled)
    motion = load_gltf(path)
    assert {"upper", "lower", "hand"} <= set(motion.skeleton.names)
    if sampled:
        assert motion.capture is not None
        frames = np.asarray(motion.capture.frames)
    else:
        assert motion.capture is None
        frames = np.array([f for f, _ in KEYS], float)  # Blender writes frame f at f / fps
        assert set(frames) <= set(motion.rotations[("upper", "x")].times)
    s = sample(emphasize(still(motion)), frames)
    pose = forward_kinematics(motion.skeleton, s.emphasised, s.translation)
    heads = blender_heads(obj, frames)
    for name in ("upper", "lower", "hand"):
        got = pose.joint[:, motion.skeleton.index(name)]
        np.testing.assert_allclose(got, heads[name], atol=1e-5, err_msg=name)


def test_blender_opens_the_kept_export_with_the_mesh_skinned(tmp_path: Path) -> None:
    """``emphasis export IN.glb -o OUT.glb`` (engine.formats.gltf_keep) read by Blender's own glTF
    importer: the character's mesh bound to its armature, the emphasised animation an action."""
    from engine.formats.gltf_keep import write_kept_gltf
    from tests.engine.formats.gltf_skinned import write_character

    source = write_character(tmp_path / "char")
    motion = load_gltf(source, keys="every:4")
    motion = motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5, shape_rate=0.02))
    out = tmp_path / "out.glb"
    write_kept_gltf(emphasize(motion), source, out)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert bpy.ops.import_scene.gltf(filepath=str(out)) == {"FINISHED"}
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH" and o.name.startswith("Body")]
    assert len(meshes) == 1
    body = meshes[0]
    modifiers = [m for m in body.modifiers if m.type == "ARMATURE"]
    assert modifiers and modifiers[0].object is not None and modifiers[0].object.type == "ARMATURE"
    assert {"hip", "knee", "foot"} <= {g.name for g in body.vertex_groups}
    assert {"hip", "knee", "foot"} <= {b.name for b in modifiers[0].object.data.bones}
    assert any(a.name.startswith("walk (emphasised)") for a in bpy.data.actions)
