"""glTF export of volume-preserving objects: per-axis node scale (s, 1/sqrt(s), 1/sqrt(s)) along
the bone, so that the exported box is the one the renderer draws; validator-clean."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pygltflib
from scipy.spatial.transform import Rotation

from engine.demos import load_demo
from engine.formats.gltf import export_frames, segment_box, write_glb
from engine.method.emphasis import EmphasisResult, emphasize, sample
from tests.engine.formats.test_gltf import VALIDATE_JS, _validator, accessor_data


def volume_punch(per_object: bool = False) -> EmphasisResult:
    motion = load_demo("punch")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.02))
    if per_object:
        return emphasize(motion.with_override("forearm_l", motion.settings.updated(preserve_volume=True)))
    return emphasize(motion.with_settings(motion.settings.updated(preserve_volume=True)))


def _load(result: EmphasisResult, tmp_path: Path) -> tuple[pygltflib.GLTF2, bytes, np.ndarray]:
    frames = export_frames(result)
    path = tmp_path / "v.glb"
    write_glb(result, frames, path)
    gltf = pygltflib.GLTF2().load(str(path))
    assert gltf is not None
    return gltf, gltf.binary_blob(), frames


def _box_corners(gltf: pygltflib.GLTF2, blob: bytes, name: str, scale: np.ndarray) -> np.ndarray:
    """The box node's mesh positions under its rotation and ``scale`` (node space of the object)."""
    node = next(nd for nd in gltf.nodes if nd.name == f"{name} box")
    mesh = gltf.meshes[node.mesh]
    pos = accessor_data(gltf, blob, mesh.primitives[0].attributes.POSITION).astype(np.float64)
    rot = Rotation.from_quat(node.rotation if node.rotation is not None else [0, 0, 0, 1])
    return np.asarray(rot.apply(pos * scale))


def _scale_track(gltf: pygltflib.GLTF2, blob: bytes, name: str) -> np.ndarray:
    box = next(i for i, nd in enumerate(gltf.nodes) if nd.name == f"{name} box")
    anim = next(a for a in gltf.animations if a.name == "emphasised")
    ch = next(c for c in anim.channels if c.target.node == box and c.target.path == "scale")
    return np.asarray(accessor_data(gltf, blob, anim.samplers[ch.sampler].output), dtype=np.float64)


def test_volume_objects_scale_the_bone_by_s_and_the_cross_section_by_one_over_root_s(tmp_path: Path) -> None:
    result = volume_punch()
    gltf, blob, frames = _load(result, tmp_path)
    s = sample(result, frames).size
    sk = result.motion.skeleton
    i = sk.index("forearm_l")
    track = _scale_track(gltf, blob, "forearm_l")
    np.testing.assert_allclose(track[:, 0], s[:, i], rtol=1e-6)
    np.testing.assert_allclose(track[:, 1:], (1.0 / np.sqrt(s[:, i]))[:, None].repeat(2, 1), rtol=1e-6)
    # The box volume (product of the scales) is constant; the stretch is really there.
    np.testing.assert_allclose(track.prod(axis=1), 1.0, rtol=1e-6)
    assert s[:, i].max() > 1.2 and s[:, i].min() < 0.7
    # The exported box at the most stretched frame is the engine's box with length s*l and
    # cross-section w/sqrt(s), d/sqrt(s) along the bone (the renderer's picture).
    f = int(np.argmax(s[:, i]))
    seg = sk.objects[i].segment
    got = _box_corners(gltf, blob, "forearm_l", track[f])
    c = 1.0 / np.sqrt(s[f, i])
    want, _ = segment_box(seg.length * s[f, i], seg.width * c, seg.depth * c,
                          np.asarray(seg.bone_axis, float))
    np.testing.assert_allclose(np.unique(np.round(got, 5), axis=0), np.unique(np.round(want, 5), axis=0),
                               atol=2e-5)


def test_only_volume_objects_change_and_at_rest_the_box_is_unchanged(tmp_path: Path) -> None:
    plain_dir, vol_dir = tmp_path / "plain", tmp_path / "vol"
    plain_dir.mkdir()
    vol_dir.mkdir()
    motion = load_demo("punch")
    plain = emphasize(motion.with_settings(motion.settings.updated(shape_rate=0.02)))
    gp, bp, _ = _load(plain, plain_dir)
    gv, bv, _ = _load(volume_punch(per_object=True), vol_dir)
    # forearm_l preserves volume: per-axis scale; upper_arm_l does not: uniform, as before.
    assert not np.allclose(_scale_track(gv, bv, "forearm_l"), _scale_track(gp, bp, "forearm_l"))
    np.testing.assert_array_equal(_scale_track(gv, bv, "upper_arm_l"), _scale_track(gp, bp, "upper_arm_l"))
    # At scale 1 the turned, x-aligned box is the same box as before.
    one = np.ones(3)
    np.testing.assert_allclose(np.unique(np.round(_box_corners(gv, bv, "forearm_l", one), 5), axis=0),
                               np.unique(np.round(_box_corners(gp, bp, "forearm_l", one), 5), axis=0),
                               atol=2e-5)


def test_khronos_validator_accepts_the_volume_export(tmp_path: Path) -> None:
    node, module = _validator()
    path = tmp_path / "volume.glb"
    result = volume_punch()
    write_glb(result, export_frames(result), path)
    done = subprocess.run([node, "-e", VALIDATE_JS, str(module), str(path)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    issues = json.loads(done.stdout)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
