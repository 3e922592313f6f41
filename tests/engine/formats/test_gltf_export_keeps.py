"""The glTF export gives the user's file back (engine.formats.gltf_keep): everything in the input
kept (the JSON's other arrays, the original buffer bytes), the emphasised animation added on the
original nodes with readable samplers, or in the original's place with replace=True; .glb and
.gltf in and out; validator-clean. The files are read back with struct, json and numpy only."""

from __future__ import annotations

import base64
import dataclasses
import json
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from engine.errors import BakeError, MotionFileError
from engine.formats.gltf import continuous_quaternions, gltf_document, quaternions_from_matrices
from engine.formats.gltf_import import load_gltf
from engine.formats.gltf_keep import kept_frames, kept_gltf, write_kept_gltf
from engine.method.emphasis import EmphasisResult, emphasize, sample
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.skeleton import local_rotations
from tests.conftest import PROJECT_ROOT
from tests.engine.formats.gltf_skinned import FPS, character, write_character
from tests.engine.formats.test_gltf import validate

DATA = PROJECT_ROOT.parent / "shared" / "data"
KEPT_ARRAYS = ("nodes", "meshes", "skins", "materials", "textures", "samplers", "images", "cameras", "scenes")


def parse(path: Path) -> tuple[dict[str, Any], list[bytes]]:
    """The document and every buffer's bytes (GLB BIN chunk, data URIs, files beside)."""
    raw = path.read_bytes()
    binary = None
    if raw[:4] == b"glTF":
        n = struct.unpack_from("<I", raw, 12)[0]
        doc = json.loads(raw[20:20 + n])
        at = 20 + n
        if at < len(raw):
            m, kind = struct.unpack_from("<II", raw, at)
            assert kind == 0x004E4942
            binary = raw[at + 8:at + 8 + m]
            assert at + 8 + m == len(raw)
    else:
        doc = json.loads(raw)
    buffers = []
    for b in doc.get("buffers", []):
        uri = b.get("uri")
        if uri is None:
            assert binary is not None
            data = binary
        elif uri.startswith("data:"):
            data = base64.b64decode(uri.partition(",")[2])
        else:
            data = (path.parent / uri).read_bytes()
        assert len(data) >= b["byteLength"]
        buffers.append(data[:b["byteLength"]])
    return doc, buffers


def accessor(doc: dict[str, Any], buffers: list[bytes], index: int) -> np.ndarray:
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    assert acc["componentType"] == 5126
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc["type"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    assert start % 4 == 0
    assert start + 4 * width * acc["count"] <= view.get("byteOffset", 0) + view["byteLength"]
    data = np.frombuffer(buffers[view["buffer"]], dtype="<f4", count=acc["count"] * width, offset=start)
    return data.astype(np.float64).reshape(acc["count"], width)


def emphasised_motion(path: Path, animation: str | None = None, shape: float = 0.02) -> Motion:
    motion = load_gltf(path, keys="every:4", animation=animation)
    return motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5, shape_rate=shape))


def channels_of(doc: dict[str, Any], animation: dict[str, Any]) -> dict[tuple[int, str], dict[str, Any]]:
    return {(c["target"].get("node"), c["target"]["path"]): animation["samplers"][c["sampler"]]
            for c in animation["channels"]}


@pytest.mark.parametrize("how", ["glb", "embedded", "external"])
def test_everything_in_the_input_is_kept(how: str, tmp_path: Path) -> None:
    source = write_character(tmp_path / "char", how)
    before, old_buffers = parse(source)
    result = emphasize(emphasised_motion(source))
    out = tmp_path / ("out" + source.suffix)
    made = write_kept_gltf(result, source, out)
    after, new_buffers = parse(out)
    for key in KEPT_ARRAYS + ("asset", "extras", "scene"):
        assert after.get(key) == before.get(key), key
    # Every old accessor, view and animation unchanged, in place; the new ones appended.
    for key in ("accessors", "bufferViews", "animations"):
        assert after[key][:len(before[key])] == before[key], key
    assert len(after["animations"]) == len(before["animations"]) + 1
    assert made.index == len(before["animations"]) and made.animation == "walk (emphasised)"
    assert after["animations"][-1]["name"] == "walk (emphasised)"
    # The original buffer bytes are there as they were (the BIN chunk: a prefix of it).
    if how == "glb":
        assert len(after["buffers"]) == 1 and "uri" not in after["buffers"][0]
        assert new_buffers[0][:len(old_buffers[0])] == old_buffers[0]
    else:
        assert after["buffers"][0] == before["buffers"][0]  # same folder: the .bin's URI is kept
        assert new_buffers[0] == old_buffers[0]
        assert after["buffers"][1]["uri"].startswith("data:application/octet-stream;base64,")
    for view in after["bufferViews"][len(before["bufferViews"]):]:
        assert view["byteOffset"] % 4 == 0


def test_the_new_animation_targets_the_original_nodes_with_the_engine_values(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char")
    motion = emphasised_motion(source)
    result = emphasize(motion)
    out = tmp_path / "out.glb"
    write_kept_gltf(result, source, out)
    doc, buffers = parse(out)
    new = doc["animations"][-1]
    channels = channels_of(doc, new)
    frames = kept_frames(result)
    s = sample(result, frames)
    sk = motion.skeleton
    quats = continuous_quaternions(quaternions_from_matrices(local_rotations(sk, s.emphasised)))
    nodes = {name: j for name, j in motion.source["gltf"]["nodes"].items()}  # type: ignore[union-attr]
    for name in ("hip", "knee"):
        i, j = sk.index(name), nodes[name]
        sampler = channels[(j, "rotation")]
        assert sampler["interpolation"] == "LINEAR"
        times = accessor(doc, buffers, sampler["input"])[:, 0]
        np.testing.assert_allclose(times, frames / FPS, atol=1e-6)
        np.testing.assert_allclose(accessor(doc, buffers, sampler["output"]), quats[:, i], atol=1e-6)
        # Shape emphasis: the node's own scale times its size over its parent's size.
        parent = sk.parent_index[i]
        want = s.size[:, i] / s.size[:, parent]
        got = accessor(doc, buffers, channels[(j, "scale")]["output"])
        np.testing.assert_allclose(got, np.repeat(want[:, None], 3, axis=1), rtol=1e-6)
    assert np.ptp(s.size) > 0.1  # the shape emphasis is really there
    # The hip's translation is the engine's offset plus translation; the prop (outside the skeleton)
    # keeps the original animation's sampler, sharing its accessors.
    hip = accessor(doc, buffers, channels[(nodes["hip"], "translation")]["output"])
    np.testing.assert_allclose(hip, sk.offsets()[sk.index("hip")] + s.translation[:, sk.index("hip")],
                               atol=1e-6)
    walk = doc["animations"][0]
    assert channels[(6, "translation")] == channels_of(doc, walk)[(6, "translation")]
    # Nothing targets a node outside the skeleton but what the original animated.
    assert {j for j, _ in channels} <= set(nodes.values()) | {6}


def test_at_rates_zero_the_new_animation_is_the_original(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char")
    motion = load_gltf(source, keys="all")
    motion = motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    out = tmp_path / "out.glb"
    write_kept_gltf(emphasize(motion), source, out)
    doc, buffers = parse(out)
    old, new = channels_of(doc, doc["animations"][0]), channels_of(doc, doc["animations"][-1])
    assert {k for k in new} == {k for k in old}  # nothing moves that did not: no scale channels
    for key, sampler in old.items():
        a = accessor(doc, buffers, sampler["output"])
        b = accessor(doc, buffers, new[key]["output"])
        np.testing.assert_allclose(accessor(doc, buffers, new[key]["input"]),
                                   accessor(doc, buffers, sampler["input"]), atol=1e-6)
        if key[1] == "rotation":
            np.testing.assert_allclose(np.abs(np.einsum("ki,ki->k", a, b)), 1.0, atol=1e-6)
        else:
            np.testing.assert_allclose(a, b, atol=1e-6)


def test_a_scaled_armature_is_divided_out_of_the_translations(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char", node_scale=2.0)
    motion = load_gltf(source, keys="all")
    motion = motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    out = tmp_path / "out.glb"
    write_kept_gltf(emphasize(motion), source, out)
    doc, buffers = parse(out)
    old, new = channels_of(doc, doc["animations"][0]), channels_of(doc, doc["animations"][-1])
    np.testing.assert_allclose(accessor(doc, buffers, new[(1, "translation")]["output"]),
                               accessor(doc, buffers, old[(1, "translation")]["output"]), atol=1e-6)


def test_replace_puts_the_animation_in_the_original_place(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char")
    before, _ = parse(source)
    result = emphasize(emphasised_motion(source, animation="wave"))
    out = tmp_path / "out.glb"
    made = write_kept_gltf(result, source, out, replace=True)
    after, buffers = parse(out)
    assert made.replaced and made.index == 1 and made.animation == "wave"
    assert len(after["animations"]) == 2
    assert after["animations"][0] == before["animations"][0]
    assert after["animations"][1]["name"] == "wave"
    assert after["animations"][1] != before["animations"][1]
    sampler = channels_of(after, after["animations"][1])[(3, "rotation")]
    assert accessor(after, buffers, sampler["output"]).shape[1] == 4


def test_an_output_in_another_folder_embeds_the_files_beside_the_input(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char", "external")
    before, old_buffers = parse(source)
    (tmp_path / "elsewhere").mkdir()
    out = tmp_path / "elsewhere" / "out.gltf"
    write_kept_gltf(emphasize(emphasised_motion(source)), source, out)
    after, new_buffers = parse(out)
    assert after["buffers"][0]["uri"].startswith("data:")
    assert new_buffers[0] == old_buffers[0]
    image = after["images"][0]["uri"]
    assert image.startswith("data:image/png;base64,")
    assert base64.b64decode(image.partition(",")[2]) == (tmp_path / "char.png").read_bytes()


def test_glb_to_gltf_carries_the_bin_chunk_as_a_data_uri(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char")
    _, old_buffers = parse(source)
    out = tmp_path / "out.gltf"
    write_kept_gltf(emphasize(emphasised_motion(source)), source, out)
    after, new_buffers = parse(out)
    assert len(after["buffers"]) == 1 and after["buffers"][0]["uri"].startswith("data:")
    assert new_buffers[0][:len(old_buffers[0])] == old_buffers[0]


def test_a_file_that_no_longer_matches_the_motion_is_refused(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char")
    result = emphasize(emphasised_motion(source))
    doc, binary = character()
    doc["nodes"][2]["translation"] = [0.0, -0.9, 0.0]  # the knee moved since the import
    from tests.engine.formats.gltf_skinned import glb

    source.write_bytes(glb(doc, binary))
    with pytest.raises(BakeError, match="no longer matches"):
        kept_gltf(result, source, tmp_path / "out.glb")


def test_a_motion_from_elsewhere_is_refused(tmp_path: Path) -> None:
    from engine.demos import load_demo

    source = write_character(tmp_path / "char")
    with pytest.raises(BakeError, match="not read from a glTF file"):
        kept_gltf(emphasize(load_demo("punch")), source, tmp_path / "out.glb")


# ---------------------------------------------------------------------------
# Writer refusals: what the reader would refuse is never written


def _result(tmp_path: Path) -> tuple[EmphasisResult, Path]:
    source = write_character(tmp_path / "char")
    return emphasize(emphasised_motion(source)), source


def test_negative_times_are_refused(tmp_path: Path) -> None:
    result, source = _result(tmp_path)
    with pytest.raises(BakeError, match="before frame 0"):
        kept_gltf(result, source, tmp_path / "out.glb", frames=[-2.0, 0.0, 4.0])


def test_times_that_coincide_in_float32_are_refused(tmp_path: Path) -> None:
    result, source = _result(tmp_path)
    with pytest.raises(BakeError, match="same float32 time"):
        kept_gltf(result, source, tmp_path / "out.glb", frames=[1e9, 1e9 + 1.0])


def test_translations_beyond_float32_are_refused_and_the_old_file_kept(tmp_path: Path) -> None:
    source = write_character(tmp_path / "char")
    motion = emphasised_motion(source, animation="wave")
    # A translation key the engine holds (float64) but a glTF float cannot.
    moved = {**motion.translations, ("foot", "x"): Channel.make([0.0, 6.0, 12.0], [0.0, 1e39, 0.0])}
    motion = dataclasses.replace(motion, translations=moved)
    out = tmp_path / "out.glb"
    out.write_bytes(b"old")
    with pytest.raises(BakeError, match=r"foot translation: .* beyond float32"):
        write_kept_gltf(emphasize(motion), source, out)
    assert out.read_bytes() == b"old"


def test_box_export_refuses_a_translation_scaled_beyond_float32(tmp_path: Path) -> None:
    """A parent of scale 2 with a translation key of 3.4e38: the box export's composed value is
    6.8e38, which float32 stores as infinity (it was written, and the reader then refused it)."""
    from tests.engine.formats.gltf_skinned import glb

    doc, binary = big_hip_character()
    source = tmp_path / "big.glb"
    source.write_bytes(glb(doc, binary))
    result = emphasize(load_gltf(source, keys="all"))
    with pytest.raises(BakeError, match=r"hip translation: 6\.8e\+38 is beyond float32"):
        gltf_document(result, kept_frames(result))
    # The kept export writes the node's own value (the reader's factor divided out), 3.4e38, but a
    # viewer composes it with the armature's scale into infinity: refused after composition too.
    with pytest.raises(BakeError, match=r"hip translation times the parents' scale: 6\.8e\+38 is beyond"):
        kept_gltf(result, source, tmp_path / "out.glb")
    assert not (tmp_path / "out.glb").exists()


def big_hip_character() -> tuple[dict[str, Any], bytes]:
    """The character with its armature scaled by 2 and the hip's x translation keys at 3.4e38."""
    doc, binary = character(node_scale=2.0)
    out = doc["animations"][0]["samplers"][2]["output"]
    view = doc["bufferViews"][doc["accessors"][out]["bufferView"]]
    values = np.frombuffer(binary, "<f4", count=view["byteLength"] // 4, offset=view["byteOffset"]).copy()
    values[0::3] = 3.4e38
    binary = binary[:view["byteOffset"]] + values.tobytes() + binary[view["byteOffset"] + view["byteLength"]:]
    return doc, binary


def test_box_export_shifts_negative_frames_to_time_zero() -> None:
    from engine.demos import load_demo

    motion = load_demo("punch")
    moved = {k: Channel.make(np.asarray(c.times) - 10.0, c.values) for k, c in motion.rotations.items()}
    result = emphasize(dataclasses.replace(motion, rotations=moved))
    frames = kept_frames(result)
    assert frames[0] < 0.0
    doc, blob = gltf_document(result, frames)
    times = doc["accessors"][doc["animations"][0]["samplers"][0]["input"]]
    assert times["min"] == [0.0]
    assert doc["extras"]["first_frame"] == frames[0]


# ---------------------------------------------------------------------------
# Real exporters' files


@pytest.mark.parametrize("name", ["cesium-man.glb", "fox.glb"])
def test_real_files_come_back_whole_and_validator_clean(name: str, tmp_path: Path) -> None:
    source = DATA / name
    if not source.is_file():
        pytest.skip(f"{source} is absent")
    try:
        motion = load_gltf(source)
    except MotionFileError as exc:
        pytest.skip(f"the reader does not read {name} yet: {exc}")
    motion = motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5, shape_rate=0.02))
    out = tmp_path / name
    write_kept_gltf(emphasize(motion), source, out)
    before, old_buffers = parse(source)
    after, new_buffers = parse(out)
    for key in KEPT_ARRAYS:
        assert after.get(key) == before.get(key), key
    assert new_buffers[0][:len(old_buffers[0])] == old_buffers[0]
    issues = validate(out)
    assert issues["numErrors"] == 0, issues["messages"]
    own = {m["code"] for m in validate(source)["messages"]}
    assert {m["code"] for m in issues["messages"]} <= own


@pytest.mark.parametrize("how", ["glb", "external", "replace", "elsewhere", "glb-to-gltf", "embedded-to-glb"])
def test_khronos_validator_reports_no_errors_on_kept_exports(how: str, tmp_path: Path) -> None:
    kind = {"external": "external", "elsewhere": "external", "embedded-to-glb": "embedded"}.get(how, "glb")
    source = write_character(tmp_path / "char", kind)
    assert validate(source)["numWarnings"] == 0
    out = tmp_path / ("out.gltf" if how in ("external", "glb-to-gltf") else "out.glb")
    if how == "elsewhere":
        (tmp_path / "other").mkdir()
        out = tmp_path / "other" / "out.gltf"
    write_kept_gltf(emphasize(emphasised_motion(source)), source, out, replace=how == "replace")
    issues = validate(out)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]


@pytest.mark.parametrize("shape", [0.0, 0.02])
def test_the_new_channels_pose_the_skinned_joints_as_the_engine(shape: float, tmp_path: Path) -> None:
    """World positions of the joints from the new animation (scipy, not the project's code), with the
    shape emphasis: a joint is attached at its parent's scaled far end (engine), as glTF composes it."""
    source = write_character(tmp_path / "char", node_scale=1.5)
    motion = emphasised_motion(source, shape=shape)
    result = emphasize(motion)
    out = tmp_path / "out.glb"
    write_kept_gltf(result, source, out)
    doc, buffers = parse(out)
    channels = channels_of(doc, doc["animations"][-1])
    frames = kept_frames(result)
    from engine.model.skeleton import forward_kinematics

    s = sample(result, frames)
    assert (np.ptp(s.size) > 0.1) == (shape > 0.0)
    pose = forward_kinematics(motion.skeleton, s.emphasised, s.translation, s.size)
    nodes = doc["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}

    def value(j: int, path: str, f: int, rest: list[float]) -> np.ndarray:
        key = (j, path)
        return accessor(doc, buffers, channels[key]["output"])[f] if key in channels else np.asarray(
            nodes[j].get(path, rest), dtype=float)

    def local(j: int, f: int) -> np.ndarray:
        m = np.eye(4)
        rotation = Rotation.from_quat(value(j, "rotation", f, [0, 0, 0, 1])).as_matrix()
        m[:3, :3] = rotation * value(j, "scale", f, [1, 1, 1])
        m[:3, 3] = value(j, "translation", f, [0, 0, 0])
        return m

    for f in range(frames.size):
        for name, j in motion.source["gltf"]["nodes"].items():  # type: ignore[union-attr]
            m, k = np.eye(4), j
            while k is not None:
                m = local(k, f) @ m
                k = parent.get(k)
            i = motion.skeleton.index(name)
            np.testing.assert_allclose(m[:3, 3], pose.joint[f, i], atol=1e-5)
            # The joint's own world scale is the armature's times its size (its own geometry).
            np.testing.assert_allclose(np.linalg.norm(m[:3, :3], axis=0), 1.5 * s.size[f, i], rtol=1e-5)
