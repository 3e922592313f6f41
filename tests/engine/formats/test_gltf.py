"""glTF export: the container, the accessors, the animation values read back with pygltflib,
and (when node is available) the Khronos glTF validator."""

from __future__ import annotations

import json
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from scipy.spatial.transform import Rotation

from engine.demos import load_demo
from engine.formats.bvh import load_bvh
from engine.formats.gltf import (
    continuous_quaternions,
    export_frames,
    glb_bytes,
    gltf_document,
    quaternions_from_matrices,
    write_glb,
)
from engine.method.emphasis import EmphasisResult, emphasize, sample
from engine.model.motion import Motion
from engine.model.skeleton import local_rotations
from tests.conftest import PROJECT_ROOT

COMPONENTS = {5126: ("<f4", 4), 5123: ("<u2", 2)}
WIDTH = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def accessor_data(gltf: pygltflib.GLTF2, blob: bytes, index: int) -> np.ndarray:
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    dtype, size = COMPONENTS[acc.componentType]
    width = WIDTH[acc.type]
    start = view.byteOffset + (acc.byteOffset or 0)
    data = np.frombuffer(blob, dtype=dtype, count=acc.count * width, offset=start)
    return data.reshape(acc.count, width) if width > 1 else data


def punch_result() -> EmphasisResult:
    motion = load_demo("punch")
    return emphasize(motion.with_settings(motion.settings.updated(shape_rate=0.02)))


def export(result: EmphasisResult, tmp_path: Path, frames: np.ndarray | None = None
           ) -> tuple[pygltflib.GLTF2, bytes, np.ndarray]:
    frames = export_frames(result) if frames is None else frames
    path = tmp_path / "out.glb"
    write_glb(result, frames, path)
    gltf = pygltflib.GLTF2().load(str(path))
    assert gltf is not None
    return gltf, gltf.binary_blob(), frames


def test_quaternions_match_scipy() -> None:
    rot = Rotation.random(500, random_state=4)
    q = quaternions_from_matrices(rot.as_matrix())
    ref = rot.as_quat()
    ref *= np.where(ref[:, 3:] < 0, -1.0, 1.0)
    np.testing.assert_allclose(q, ref, atol=1e-12)
    flipped = continuous_quaternions(np.array([[0, 0, 0, 1.0], [0, 0, 0.1, -0.99], [0, 0, -0.2, 0.98]]))
    assert np.all(np.einsum("fi,fi->f", flipped[1:], flipped[:-1]) > 0)


def test_glb_container_is_well_formed(tmp_path: Path) -> None:
    payload = glb_bytes(*gltf_document(punch_result(), np.arange(25.0)))
    magic, version, length = struct.unpack_from("<III", payload)
    assert (magic, version, length) == (0x46546C67, 2, len(payload))
    json_len, json_type = struct.unpack_from("<II", payload, 12)
    assert json_type == 0x4E4F534A and json_len % 4 == 0
    doc = json.loads(payload[20:20 + json_len])
    bin_len, bin_type = struct.unpack_from("<II", payload, 20 + json_len)
    assert bin_type == 0x004E4942 and bin_len % 4 == 0
    assert 20 + json_len + 8 + bin_len == len(payload)
    assert doc["asset"]["version"] == "2.0"
    assert doc["buffers"][0]["byteLength"] <= bin_len
    for view in doc["bufferViews"]:
        assert view["byteOffset"] % 4 == 0
        assert view["byteOffset"] + view["byteLength"] <= doc["buffers"][0]["byteLength"]


def test_animation_reads_back_as_the_baked_values(tmp_path: Path) -> None:
    result = punch_result()
    motion = result.motion
    gltf, blob, frames = export(result, tmp_path)
    s = sample(result, frames)
    sk = motion.skeleton
    names = {n.name: i for i, n in enumerate(gltf.nodes)}
    anim = {a.name: a for a in gltf.animations}
    assert [a.name for a in gltf.animations] == ["emphasised", "original"]
    emph = anim["emphasised"]
    want_rot = local_rotations(sk, s.emphasised)
    seen_scale = 0
    for ch in emph.channels:
        sampler = emph.samplers[ch.sampler]
        times = accessor_data(gltf, blob, sampler.input)
        acc = gltf.accessors[sampler.input]
        assert acc.min == [pytest.approx(float(times.min()))]
        assert acc.max == [pytest.approx(float(times.max()))]
        np.testing.assert_allclose(times, frames / motion.fps, rtol=1e-6)
        assert np.all(np.diff(times) > 0)
        values = accessor_data(gltf, blob, sampler.output)
        node = gltf.nodes[ch.target.node]
        if ch.target.path == "rotation":
            i = sk.index(node.name)
            np.testing.assert_allclose(np.linalg.norm(values, axis=1), 1.0, atol=1e-6)
            got = Rotation.from_quat(values.astype(float)).as_matrix()
            np.testing.assert_allclose(got, want_rot[:, i], atol=1e-5)
        elif ch.target.path == "scale":
            i = sk.index(node.name.removesuffix(" box"))
            np.testing.assert_allclose(values, np.repeat(s.size[:, i, None], 3, axis=1), rtol=1e-6)
            seen_scale += 1
        elif ch.target.path == "translation":
            i = sk.index(node.name)
            p = sk.parent_index[i]
            want = (np.asarray(sk.objects[i].offset) + s.translation[:, i]) * s.size[:, p, None]
            np.testing.assert_allclose(values, want, rtol=1e-5, atol=1e-6)
    assert seen_scale >= 2  # the punch stretches and squashes
    # Hierarchy: every object's node is a child of its parent's node.
    for o in sk.objects:
        if o.parent is not None:
            assert names[o.name] in gltf.nodes[names[o.parent]].children
    assert gltf.scenes[gltf.scene].nodes == [names[o.name] for o in sk.objects if o.parent is None]


def test_mesh_positions_have_exact_bounds(tmp_path: Path) -> None:
    gltf, blob, _ = export(punch_result(), tmp_path)
    assert gltf.meshes
    for mesh in gltf.meshes:
        prim = mesh.primitives[0]
        index = prim.attributes.POSITION
        data = accessor_data(gltf, blob, index)
        acc = gltf.accessors[index]
        np.testing.assert_array_equal(acc.min, data.min(axis=0))
        np.testing.assert_array_equal(acc.max, data.max(axis=0))
        indices = accessor_data(gltf, blob, prim.indices)
        assert indices.max() < acc.count


def test_cmu_exports_rotations_from_zyx_euler_angles(cmu_bvh: Path, tmp_path: Path) -> None:
    motion: Motion = load_bvh(cmu_bvh)
    result = emphasize(motion)
    frames = np.arange(0.0, 2752.0, 50.0)
    gltf, blob, _ = export(result, tmp_path, frames)
    s = sample(result, frames)
    emph = gltf.animations[0]
    for ch in emph.channels:
        if ch.target.path != "rotation":
            continue
        name = gltf.nodes[ch.target.node].name
        values = accessor_data(gltf, blob, emph.samplers[ch.sampler].output).astype(float)
        i = motion.skeleton.index(name)
        order = motion.skeleton.objects[i].rotation_order  # ZYX, or another away from gimbal lock
        angles = s.emphasised[:, i, ["xyz".index(a) for a in order.lower()]]
        ref = Rotation.from_euler(order, angles, degrees=True)
        np.testing.assert_allclose(Rotation.from_quat(values).as_matrix(), ref.as_matrix(), atol=1e-5)
        if name == "Hips":
            trans = [c for c in emph.channels if c.target.node == ch.target.node
                     and c.target.path == "translation"]
            assert len(trans) == 1


#: Where the Khronos validator (npm gltf-validator) is installed: a git-ignored folder of the
#: project (``make test`` installs it there when npm exists; the tests do too).
VALIDATOR_PREFIX = PROJECT_ROOT / "build" / "node"


def _validator() -> tuple[str, Path]:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the Khronos glTF validator (npm gltf-validator) needs it")
    prefix = VALIDATOR_PREFIX
    module = prefix / "node_modules" / "gltf-validator"
    if not module.is_dir():
        npm = shutil.which("npm")
        if npm is None:
            pytest.skip("npm is not installed, so the gltf-validator package cannot be installed")
        prefix.mkdir(parents=True, exist_ok=True)
        done = subprocess.run([npm, "install", "--silent", "--prefix", str(prefix), "gltf-validator"],
                              capture_output=True, text=True, timeout=300)
        if done.returncode != 0 or not module.is_dir():
            pytest.skip(f"could not install npm gltf-validator: {done.stderr.strip()[:200]}")
    return node, module


# External resources (a .gltf's .bin and images) are read beside the file.
VALIDATE_JS = """
const validator = require(process.argv[1]);
const fs = require('fs');
const path = require('path');
const file = process.argv[2];
const data = new Uint8Array(fs.readFileSync(file));
const external = (uri) => new Promise((resolve, reject) => {
  try { resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))); }
  catch (e) { reject(String(e)); }
});
validator.validateBytes(data, {maxIssues: 100, externalResourceFunction: external})
  .then(r => console.log(JSON.stringify(r.issues)))
  .catch(e => { console.error(String(e)); process.exit(3); });
"""


def validate(path: Path) -> dict:
    """The Khronos validator's issues for ``path`` (skips when the validator cannot run)."""
    node, module = _validator()
    done = subprocess.run([node, "-e", VALIDATE_JS, str(module), str(path)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    issues: dict = json.loads(done.stdout)
    return issues


@pytest.mark.parametrize("which", ["punch", "cmu"])
def test_khronos_validator_reports_no_errors(which: str, tmp_path: Path, request: pytest.FixtureRequest
                                             ) -> None:
    node, module = _validator()
    if which == "cmu":
        result = emphasize(load_bvh(request.getfixturevalue("cmu_bvh")))
        frames = np.arange(0.0, 600.0)
    else:
        result = punch_result()
        frames = export_frames(result)
    path = tmp_path / f"{which}.glb"
    write_glb(result, frames, path)
    done = subprocess.run([node, "-e", VALIDATE_JS, str(module), str(path)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    issues = json.loads(done.stdout)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
