"""``emphasis export`` of glTF input gives the file back (--replace, .gltf out, --boxes); BVH and motion
files export the box skeleton as before; every refusal is one line, exit 2, the old file kept."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest

from tests.cli.helpers import run
from tests.engine.formats.gltf_skinned import character, glb, write_character
from tests.engine.formats.test_gltf_export_keeps import big_hip_character, parse


def test_export_of_a_glb_keeps_the_file_and_adds_the_animation(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    source = write_character(tmp_path / "char")
    out = tmp_path / "out.glb"
    status, stdout, err = run(capsys, "export", str(source), "-o", str(out), "--shape-rate", "0.02")
    assert status == 0, err
    assert "animation 'walk (emphasised)' beside the original" in stdout
    before, _ = parse(source)
    after, _ = parse(out)
    assert after["meshes"] == before["meshes"] and after["skins"] == before["skins"]
    assert [a["name"] for a in after["animations"]] == ["walk", "wave", "walk (emphasised)"]


def test_replace_and_animation_flags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = write_character(tmp_path / "char")
    out = tmp_path / "out.gltf"
    status, stdout, err = run(capsys, "export", str(source), "-o", str(out), "--animation", "wave",
                              "--replace")
    assert status == 0, err
    assert "in place of the original" in stdout
    after, _ = parse(out)
    assert [a["name"] for a in after["animations"]] == ["walk", "wave"]
    assert after["buffers"][0]["uri"].startswith("data:")


def test_boxes_writes_the_box_skeleton(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = write_character(tmp_path / "char")
    out = tmp_path / "out.glb"
    status, _, err = run(capsys, "export", str(source), "-o", str(out), "--boxes")
    assert status == 0, err
    after, _ = parse(out)
    assert [a["name"] for a in after["animations"]] == ["emphasised", "original"]
    assert "skins" not in after


def test_bvh_and_motion_files_export_as_before(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "punch.glb"
    status, _, err = run(capsys, "export", "punch", "-o", str(out))
    assert status == 0, err
    assert [a["name"] for a in parse(out)[0]["animations"]] == ["emphasised", "original"]
    for argv, message in ((["-o", str(tmp_path / "p.gltf")], "the output must end in .glb (a box skeleton"),
                          (["-o", str(tmp_path / "p.glb"), "--replace"], "--replace applies to glTF input")):
        status, _, err = run(capsys, "export", "punch", *argv)
        assert status == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_the_input_is_never_overwritten(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = write_character(tmp_path / "char")
    before = source.read_bytes()
    status, _, err = run(capsys, "export", str(source), "-o", str(source))
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert source.read_bytes() == before


def test_a_value_beyond_float32_is_one_line_and_the_old_file_is_kept(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 24: a parent of scale 2 with a translation key of 3.4e38 gave a .glb holding inf."""
    doc, binary = big_hip_character()
    source = tmp_path / "big.glb"
    source.write_bytes(glb(doc, binary))
    out = tmp_path / "out.glb"
    out.write_bytes(b"old")
    status, _, err = run(capsys, "export", str(source), "-o", str(out), "--boxes", "--keys", "all")
    assert status == 2, err
    assert "hip translation: 6.8e+38 is beyond float32" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert out.read_bytes() == b"old"


def test_the_kept_export_refuses_a_translation_its_parents_scale_takes_beyond_float32(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 24: the kept export wrote the hip's 3.4e38 under an armature of scale 2 (exit 0), which
    composes to 6.8e38, infinity in float32; refused now after composition, the old file kept."""
    doc, binary = big_hip_character()
    source = tmp_path / "big.glb"
    source.write_bytes(glb(doc, binary))
    for out in (tmp_path / "out.glb", tmp_path / "out.gltf"):
        out.write_bytes(b"old")
        status, _, err = run(capsys, "export", str(source), "-o", str(out), "--keys", "all")
        assert status == 2, err
        assert "hip translation times the parents' scale: 6.8e+38 is beyond float32" in err, err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert out.read_bytes() == b"old"


def test_a_deeply_nested_document_is_one_line_not_a_recursion_error(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Found by the glTF fuzz campaign: extras nested 900 deep read (the C parser allows it), and
    the kept export's copy of the document raised RecursionError with a traceback."""
    doc, binary = character()
    deep: list[object] = []
    for _ in range(900):
        deep = [deep]
    doc["extras"] = {"deep": deep}
    source = tmp_path / "deep.glb"
    source.write_bytes(glb(doc, binary))
    out = tmp_path / "out.glb"
    out.write_bytes(b"old")
    status, _, err = run(capsys, "export", str(source), "-o", str(out))
    assert status == 2, err
    assert "nests too deeply to be written back" in err and len(err.strip().splitlines()) == 1, err
    assert out.read_bytes() == b"old"


def test_a_node_at_1e308_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 24: ``export`` of a node at translation 1e308 printed 'Out of range float values are not
    JSON compliant' with a traceback."""
    doc, binary = character()
    doc["nodes"][0]["translation"] = [1e308, 0.0, 0.0]  # the armature
    source = tmp_path / "far.glb"
    source.write_bytes(glb(doc, binary))
    out = tmp_path / "out.glb"
    status, _, err = run(capsys, "export", str(source), "-o", str(out), "--boxes", "--keys", "all")
    assert status == 2, err
    assert "beyond float32" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_a_glb_with_two_bin_chunks_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = write_character(tmp_path / "char")
    data = source.read_bytes()
    extra = struct.pack("<II", 4, 0x004E4942) + b"\0\0\0\0"
    doubled = data[:8] + struct.pack("<I", len(data) + len(extra)) + data[12:] + extra
    bad = tmp_path / "two.glb"
    bad.write_bytes(doubled)
    status, _, err = run(capsys, "export", str(bad), "-o", str(tmp_path / "out.glb"))
    assert status == 2 and "a second BIN chunk" in err, err
    assert json.loads(data[20:20 + struct.unpack_from("<I", data, 12)[0]])  # the input itself is fine


def test_key_times_before_zero_are_refused_and_the_old_file_kept(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 24: negative key times were read and exported (glTF requires times >= 0): the reader
    refuses them now, as the kept export does (it cannot shift the emphasised animation without
    moving it off the original)."""
    import numpy as np

    doc, binary = character()
    times = doc["animations"][1]["samplers"][0]["input"]  # "wave": 0, 0.5, 1 s
    view = doc["bufferViews"][doc["accessors"][times]["bufferView"]]
    shifted = np.array([-0.5, 0.0, 0.5], "<f4").tobytes()
    binary = binary[:view["byteOffset"]] + shifted + binary[view["byteOffset"] + 12:]
    doc["accessors"][times].update({"min": [-0.5], "max": [0.5]})
    source = tmp_path / "early.glb"
    source.write_bytes(glb(doc, binary))
    out = tmp_path / "out.glb"
    out.write_bytes(b"old")
    status, _, err = run(capsys, "export", str(source), "-o", str(out), "--animation", "wave")
    # The reader refuses them (glTF times are at or after 0 s), naming the sampler; the box
    # export's shift of a motion keyed before frame 0 is tested in test_gltf_export_keeps.
    assert status == 2, err
    assert "early.glb: animations[1].samplers[0].input: key time -0.5 s is before 0 s" in err, err
    assert len(err.strip().splitlines()) == 1
    assert out.read_bytes() == b"old"
