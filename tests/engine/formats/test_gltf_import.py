"""glTF 2.0 import: skeletons, samplers, sparse and dense files, round trips through the
export (world transforms, Khronos validator), and bad files."""

from __future__ import annotations

import json
import struct
import subprocess
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from engine.errors import MotionFileError
from engine.formats.gltf import export_frames, write_glb
from engine.formats.gltf_import import animation_names, load_gltf
from engine.formats.io import READABLE, load_motion
from engine.method.emphasis import emphasize
from engine.model.motion import Motion
from tests.engine.formats.gltf_helpers import (
    Scene,
    Track,
    animation_index,
    chain,
    quat_about,
    unscaled,
    world_transforms,
    write,
)
from tests.engine.formats.test_gltf import VALIDATE_JS, _validator

FPS = 30.0


def dense_scene(frames: int = 40, interpolation: str = "LINEAR") -> Scene:
    """The chain resampled at every frame: rest rotations on spine and hand (hand not animated)."""
    nodes = chain({1: quat_about([0, 0, 1], np.array([20.0]))[0],
                   3: quat_about([1, 0, 0], np.array([35.0]))[0]})
    t = np.arange(frames) / FPS
    s = np.linspace(0.0, 1.0, frames)
    hips_t = np.stack([0.5 * s, 1.0 + 0.1 * np.sin(6 * s), np.zeros(frames)], axis=1)
    tracks = [
        Track(0, "translation", t, hips_t),
        Track(0, "rotation", t, quat_about([0, 1, 0], 200.0 * s)),  # turns past 180: continuity
        Track(1, "rotation", t, quat_about([0, 0, 1], 20.0 + 60.0 * np.sin(4 * s))),
        Track(2, "rotation", t, quat_about([0.6, 0.0, 0.8], -90.0 * np.sin(5 * s))),
    ]
    return Scene(chain_nodes(nodes), {"walk": tracks, "other": tracks[:2]})


def chain_nodes(nodes: list[dict[str, object]]) -> list[dict[str, object]]:
    return nodes


def sparse_scene(interpolation: str = "LINEAR") -> Scene:
    times = np.array([0.0, 10.0, 17.0, 30.0]) / FPS
    angles = np.array([0.0, 70.0, -20.0, 45.0])
    if interpolation == "CUBICSPLINE":
        q = quat_about([1, 0, 0], angles)
        tangent = np.zeros_like(q)
        values = np.stack([tangent, q, tangent], axis=1).reshape(-1, 4)
        tvals = np.stack([np.zeros((4, 3)), np.array([[0, 1, 0], [0.2, 1, 0], [0.1, 1.1, 0], [0, 1, 0.3]]),
                          np.zeros((4, 3))], axis=1).reshape(-1, 3)
    else:
        values = quat_about([1, 0, 0], angles)
        tvals = np.array([[0, 1, 0], [0.2, 1, 0], [0.1, 1.1, 0], [0, 1, 0.3]], float)
    tracks = [Track(2, "rotation", times, values, interpolation),
              Track(0, "translation", times, tvals, interpolation)]
    return Scene(chain({1: quat_about([0, 0, 1], np.array([20.0]))[0]}), {"keys": tracks})


def round_trip(source: Path, motion: Motion, tmp_path: Path, seconds: np.ndarray | None = None,
               animation: int = 0) -> float:
    """Export ``motion`` with rates 0 and return the largest world-transform difference
    (positions and rotation matrices) of its joints against ``source``, at the export's
    sampled times (or ``seconds``)."""
    still = motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    result = emphasize(still)
    frames = export_frames(result)
    out = tmp_path / "round.glb"
    write_glb(result, frames, out)
    t = frames / motion.fps if seconds is None else seconds
    t = t.astype(np.float32).astype(np.float64)  # the times as both files store them (STEP keys)
    a = world_transforms(source, animation, t)
    b = world_transforms(out, animation_index(out, "emphasised"), t)
    return max(float(np.abs(unscaled(a[name]) - unscaled(b[name])).max()) for name in motion.skeleton.names)


def validate(path: Path) -> dict[str, object]:
    node, module = _validator()
    done = subprocess.run([node, "-e", VALIDATE_JS, str(module), str(path)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    issues: dict[str, object] = json.loads(done.stdout)
    return issues


# ---------------------------------------------------------------------------
# Reading


@pytest.mark.parametrize("how", ["glb", "external", "embedded"])
def test_every_container_reads_the_same_motion(how: str, tmp_path: Path) -> None:
    path = write(dense_scene(), tmp_path / "walk", how)
    motion = load_motion(path)
    assert motion.skeleton.names == ("hips", "spine", "arm", "hand")
    assert motion.capture is not None and motion.fps == FPS
    reference = load_gltf(write(dense_scene(), tmp_path / "ref", "glb"))
    for key, series in reference.capture.rotations.items():  # type: ignore[union-attr]
        np.testing.assert_allclose(motion.capture.rotations[key], series, atol=1e-9)
    assert {".gltf", ".glb"} <= set(READABLE)


def test_dense_file_round_trips_world_transforms(tmp_path: Path) -> None:
    path = write(dense_scene(), tmp_path / "walk")
    motion = load_gltf(path)
    assert motion.capture is not None
    assert round_trip(path, motion, tmp_path) < 1e-6


def test_dense_rotation_through_180_degrees_is_continuous(tmp_path: Path) -> None:
    motion = load_gltf(write(dense_scene(), tmp_path / "walk"))
    assert motion.capture is not None
    for axis in "xyz":
        steps = np.abs(np.diff(motion.capture.rotations[("hips", axis)]))
        assert steps.max() < 10.0, axis  # 200 degrees over 40 frames: ~5 per frame, no wraps


def test_rest_rotation_of_an_unanimated_joint_is_kept(tmp_path: Path) -> None:
    motion = load_gltf(write(dense_scene(), tmp_path / "walk"))
    assert motion.capture is not None
    np.testing.assert_allclose(motion.capture.rotations[("hand", "x")], 35.0, atol=1e-9)
    np.testing.assert_allclose(motion.capture.rotations[("hand", "y")], 0.0, atol=1e-9)


def test_translations_are_relative_to_the_rest_offset(tmp_path: Path) -> None:
    motion = load_gltf(write(dense_scene(), tmp_path / "walk"))
    assert motion.capture is not None
    assert motion.skeleton.object("hips").offset == (0.0, 1.0, 0.0)
    np.testing.assert_allclose(motion.capture.translations[("hips", "x")][-1], 0.5, atol=1e-6)
    assert ("spine", "x") not in motion.capture.translations


@pytest.mark.parametrize("interpolation", ["LINEAR", "STEP"])
def test_sparse_file_keeps_its_keys(interpolation: str, tmp_path: Path) -> None:
    path = write(sparse_scene(interpolation), tmp_path / "keys")
    motion = load_gltf(path)
    assert motion.capture is None
    for axis in "xyz":
        np.testing.assert_allclose(motion.rotations[("arm", axis)].times, [0, 10, 17, 30])
        np.testing.assert_allclose(motion.translations[("hips", axis)].times, [0, 10, 17, 30])
    np.testing.assert_allclose(motion.rotations[("arm", "x")].values, [0, 70, -20, 45], atol=1e-4)
    assert len(motion.rotations[("spine", "z")]) == 1  # its rest rotation, one key
    # At the keys the export is the file (between them the engine's curves interpolate).
    assert round_trip(path, motion, tmp_path, seconds=np.array([0.0, 10.0, 17.0, 30.0]) / FPS) < 1e-6
    if interpolation == "STEP":  # the holds are kept: constant until the next key
        assert motion.rotations[("arm", "x")].mode_codes().tolist() == [3, 3, 3, 3]
        assert motion.translations[("hips", "y")].mode_codes().tolist() == [3, 3, 3, 3]
        inside = np.array([5.0, 12.0, 25.0]) / FPS
        assert round_trip(path, motion, tmp_path, seconds=inside) < 1e-6
    else:
        assert motion.rotations[("arm", "x")].modes is None


def test_sparse_cubicspline_keys_stay_keys(tmp_path: Path) -> None:
    path = write(sparse_scene("CUBICSPLINE"), tmp_path / "keys")
    motion = load_gltf(path)
    # An animator's keyframes (Blender's Bezier keys): kept as keys for the emphasis, with a
    # note that their tangents are not (between keys the engine's curves interpolate).
    assert motion.capture is None
    assert any("CUBICSPLINE keys read as keys" in n for n in motion.source["notes"])  # type: ignore[union-attr]
    keyed = np.unique(np.concatenate([c.times for c in motion.rotations.values()]))
    assert round_trip(path, motion, tmp_path, seconds=keyed / motion.fps) < 1e-6  # exact at the keys


def test_cubicspline_dense_file_follows_the_hermite_curve(tmp_path: Path) -> None:
    frames = 12
    t = np.arange(frames) / FPS
    q = quat_about([0, 0, 1], np.linspace(0, 90, frames))
    tangents = np.tile([0.0, 0.0, 0.3, 0.0], (frames, 1))
    values = np.stack([tangents, q, tangents], axis=1).reshape(-1, 4)
    scene = Scene(chain(), {"spin": [Track(1, "rotation", t, values, "CUBICSPLINE")]})
    path = write(scene, tmp_path / "spin")
    motion = load_gltf(path, keys="all")
    assert motion.capture is not None
    assert round_trip(path, motion, tmp_path) < 1e-6


def test_frame_rate_from_the_key_times_or_extras(tmp_path: Path) -> None:
    scene = sparse_scene()
    assert load_gltf(write(scene, tmp_path / "a")).fps == 30.0
    scene.extras = {"fps": 50}
    assert load_gltf(write(scene, tmp_path / "b")).fps == 50.0


def test_skin_joints_and_their_ancestors_make_the_skeleton(tmp_path: Path) -> None:
    nodes = [{"name": "Armature", "rotation": list(quat_about([1, 0, 0], np.array([90.0]))[0]),
              "children": [1, 5]}, *[{**n, "children": [c + 1 for c in n.get("children", [])]}
                                     for n in chain()], {"name": "body"}]
    nodes[0]["children"] = [1, 5]
    t = np.array([0.0, 0.5])
    scene = Scene(nodes, {"wave": [Track(3, "rotation", t, quat_about([0, 0, 1], np.array([0.0, 60.0])))]},
                  skin=[1, 2, 3, 4], mesh_nodes=[5])
    path = write(scene, tmp_path / "rig")
    motion = load_gltf(path)
    assert motion.skeleton.names == ("Armature", "hips", "spine", "arm", "hand")
    assert round_trip(path, motion, tmp_path, seconds=t) < 1e-6


def test_node_tree_without_skin_leaves_out_mesh_leaves(tmp_path: Path) -> None:
    nodes = chain()
    nodes[3]["children"] = [4]
    nodes.append({"name": "hand box"})
    turn = quat_about([0, 0, 1], np.array([10.0]))
    scene = Scene(nodes, {"a": [Track(2, "rotation", np.array([0.0]), turn)]}, mesh_nodes=[4])
    assert load_gltf(write(scene, tmp_path / "boxes")).skeleton.names == ("hips", "spine", "arm", "hand")


def test_uniform_scale_is_folded_into_offsets(tmp_path: Path) -> None:
    nodes = chain()
    nodes[0]["scale"] = [0.01, 0.01, 0.01]
    t = np.array([0.0, 1.0])
    scene = Scene(nodes, {"a": [Track(1, "rotation", t, quat_about([1, 0, 0], np.array([0.0, 40.0]))),
                                Track(2, "translation", t, np.array([[0.2, 0.25, 0.0], [0.4, 0.25, 0.0]]))]})
    path = write(scene, tmp_path / "scaled")
    motion = load_gltf(path)
    np.testing.assert_allclose(motion.skeleton.object("spine").offset, (0.0, 0.003, 0.0), atol=1e-12)
    assert round_trip(path, motion, tmp_path, seconds=t) < 1e-6


def test_choose_an_animation_by_name_or_index(tmp_path: Path) -> None:
    path = write(dense_scene(), tmp_path / "walk")
    assert animation_names(path) == ["walk", "other"]
    other = load_gltf(path, animation="other")
    assert other.source["gltf"]["animation"] == "other"  # type: ignore[index]
    assert load_motion(path, animation="1").source["gltf"]["animation"] == "other"  # type: ignore[index]
    assert ("arm", "x") not in other.capture.rotations  # type: ignore[union-attr]
    with pytest.raises(MotionFileError, match=r"walk\.glb: animations: no animation called 'run'.*'walk'"):
        load_gltf(path, animation="run")
    with pytest.raises(MotionFileError, match="no animation 5"):
        load_gltf(path, animation=5)


def test_rotation_order_chosen_or_auto(tmp_path: Path) -> None:
    path = write(dense_scene(), tmp_path / "walk")
    fixed = load_gltf(path, rotation_order="XYZ")
    assert {o.rotation_order for o in fixed.skeleton.objects} == {"XYZ"}
    auto = load_gltf(path)
    # The hips turn about y by 200 degrees: fine in ZYX (Blender's XYZ); all joints stay there.
    assert auto.skeleton.object("spine").rotation_order == "ZYX"
    assert round_trip(path, fixed, tmp_path) < 1e-6


def test_export_of_an_import_passes_the_khronos_validator(tmp_path: Path) -> None:
    for name, scene in (("dense", dense_scene()), ("sparse", sparse_scene("CUBICSPLINE"))):
        motion = load_gltf(write(scene, tmp_path / name))
        out = tmp_path / f"{name}-out.glb"
        result = emphasize(motion)
        write_glb(result, export_frames(result), out)
        issues = validate(out)
        assert issues["numErrors"] == 0, issues["messages"]


def test_own_export_reimports(tmp_path: Path) -> None:
    path = write(dense_scene(), tmp_path / "walk")
    first = load_gltf(path)
    result = emphasize(first)
    out = tmp_path / "out.glb"
    write_glb(result, export_frames(result), out)
    again = load_gltf(out, animation="original")
    assert again.skeleton.names == first.skeleton.names  # the box nodes are not joints
    assert again.fps == first.fps
    assert round_trip(out, again, tmp_path, animation=animation_index(out, "original")) < 1e-6


# ---------------------------------------------------------------------------
# Bad files: one clear error naming the file and the JSON path


def _glb(doc: dict[str, object], blob: bytes) -> bytes:
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(text) + 8 + len(blob)
    return (struct.pack("<III", 0x46546C67, 2, total) + struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(blob), 0x004E4942) + blob)


def _doc_and_blob(tmp_path: Path) -> tuple[dict[str, object], bytes]:
    path = write(sparse_scene(), tmp_path / "good")
    data = path.read_bytes()
    (n,) = struct.unpack_from("<I", data, 12)
    doc = json.loads(data[20:20 + n])
    (m,) = struct.unpack_from("<I", data, 20 + n)
    return doc, data[28 + n:28 + n + m]


def _rotation_output(doc: dict[str, object]) -> int:
    anim = doc["animations"][0]  # type: ignore[index]
    return int(anim["samplers"][anim["channels"][0]["sampler"]]["output"])


def _breaks(kind: str, doc: dict[str, object], blob: bytes, tmp_path: Path) -> tuple[bytes, str, str]:
    """A broken file's bytes, the JSON path and the problem its error must name."""
    out = _rotation_output(doc)
    accessors = doc["accessors"]  # type: ignore[index]
    if kind == "missing buffer file":
        gl = dict(doc)
        gl["buffers"] = [{"byteLength": len(blob), "uri": "gone.bin"}]
        return json.dumps(gl).encode(), "buffers[0].uri", "gone.bin"
    if kind == "wrong accessor type":
        accessors[out]["type"] = "VEC3"  # type: ignore[index]
        return _glb(doc, blob), f"accessors[{out}].type", "VEC4"
    if kind == "wrong accessor count":
        accessors[out]["count"] = 3  # type: ignore[index]
        return _glb(doc, blob), f"accessors[{out}].count", "needs 4 elements"
    if kind == "accessor past its view":
        accessors[out]["count"] = 4000  # type: ignore[index]
        return _glb(doc, blob), f"accessors[{out}].count", "need"
    if kind in ("non-unit quaternion", "NaN"):
        view = doc["bufferViews"][accessors[out]["bufferView"]]  # type: ignore[index]
        raw = bytearray(blob)
        value = 2.0 if kind == "non-unit quaternion" else float("nan")
        struct.pack_into("<f", raw, view["byteOffset"] + 12, value)
        problem = "norm 2" if kind == "non-unit quaternion" else "not a finite number"
        place = "animations[0].samplers[0].output" if kind != "NaN" else f"accessors[{out}]"
        return _glb(doc, bytes(raw)), place, problem
    if kind == "cyclic node graph":
        doc["nodes"][0].pop("children")  # type: ignore[index]
        doc["nodes"][3]["children"] = [1]  # type: ignore[index]  # spine -> arm -> hand -> spine
        return _glb(doc, blob), "nodes[1].children", "cycle in the node graph: node 1 -> node 2 -> node 3"
    if kind == "2 GB declared buffer":
        doc["buffers"][0]["byteLength"] = 2**31  # type: ignore[index]
        return _glb(doc, blob), "buffers[0].byteLength", "2,147,483,648 bytes"
    if kind == "huge view in a small file":
        doc["bufferViews"][0]["byteLength"] = 2**31  # type: ignore[index]
        accessors[0]["count"] = 2**29  # type: ignore[index]
        return _glb(doc, blob), "bufferViews[0].byteLength", "past the"
    if kind == "not JSON":
        return b"{nodes: [", "", "not valid JSON"
    if kind == "NaN in JSON":
        gl = dict(doc)
        gl["buffers"] = [{"byteLength": len(blob), "uri": "good.bin"}]
        (tmp_path / "good.bin").write_bytes(blob)
        return json.dumps(gl).replace('"translation": [0.0, 1.0, 0.0]', '"translation": [NaN, 1.0, 0.0]',
                                      1).encode(), "", "NaN is not a JSON number"
    if kind == "truncated GLB":
        return _glb(doc, blob)[:100], "(GLB header)", "declares"
    if kind == "bad interpolation":
        doc["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH"  # type: ignore[index]
        return _glb(doc, blob), "animations[0].samplers[0].interpolation", "SMOOTH"
    if kind == "node index out of range":
        doc["animations"][0]["channels"][0]["target"]["node"] = 99  # type: ignore[index]
        return _glb(doc, blob), "animations[0].channels[0].target.node", "no node 99"
    raise AssertionError(kind)


BAD = ["missing buffer file", "wrong accessor type", "wrong accessor count", "accessor past its view",
       "non-unit quaternion", "NaN", "cyclic node graph", "2 GB declared buffer", "huge view in a small file",
       "not JSON", "NaN in JSON", "truncated GLB", "bad interpolation", "node index out of range"]


@pytest.mark.parametrize("kind", BAD)
def test_bad_file_gets_one_clear_error(kind: str, tmp_path: Path) -> None:
    doc, blob = _doc_and_blob(tmp_path)
    data, place, problem = _breaks(kind, doc, blob, tmp_path)
    suffix = ".glb" if data[:4] == b"glTF" else ".gltf"
    path = tmp_path / f"broken{suffix}"
    path.write_bytes(data)
    assert path.stat().st_size < 4096
    tracemalloc.start()
    try:
        with pytest.raises(MotionFileError) as caught:
            load_motion(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    message = str(caught.value)
    assert message.startswith(f"{path}: "), message
    assert place in message and problem in message, message
    assert "\n" not in message
    assert peak < 8 * 2**20, f"{kind}: {peak:,} bytes allocated"
