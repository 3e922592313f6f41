"""Issue 24, bounded glTF: names made unique in linear work, the document's counts checked
against stated limits before any per-node work, negative key times refused (glTF times are
at or after 0 s). Work is counted (name checks, executed lines), never timed."""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from engine.errors import MotionFileError
from engine.formats import gltf_import
from engine.formats.gltf_import import (
    MAX_ANIMATIONS,
    MAX_CHANNELS,
    MAX_JSON_OBJECTS,
    MAX_NODES,
    UniqueNames,
    load_gltf,
    read_gltf,
)
from tests.cli.test_bounded_work import executed_lines, growth


def nodes_document(count: int, name: str | None = "a") -> dict[str, Any]:
    nodes = [{} if name is None else {"name": name} for _ in range(count)]
    return {"asset": {"version": "2.0"}, "nodes": nodes}


def write_document(path: Path, doc: dict[str, Any]) -> Path:
    path.write_text(json.dumps(doc, separators=(",", ":")), encoding="utf-8")
    return path


def test_sixteen_thousand_nodes_of_one_name_are_renamed_with_a_counter_per_name() -> None:
    """The issue's 240 KB file: 16,000 nodes named "a" took 25 s in `keys` (each repeat walked
    every suffix given before: 128 million name checks). Now one check per name, and one more
    per taken name a suffix skips."""
    names = UniqueNames()
    given = [names.take("a") for _ in range(16_000)]
    assert given[:3] == ["a", "a.2", "a.3"] and given[-1] == "a.16000"
    assert names.checks < 2 * 16_000, names.checks


def test_renaming_skips_names_the_file_already_has_and_stays_linear() -> None:
    names = UniqueNames()
    literal = [names.take(f"a.{k}") for k in range(2, 1002)]  # the file names a.2 ... a.1001 itself
    assert literal[0] == "a.2"
    repeats = [names.take("a") for _ in range(2000)]
    assert repeats[:2] == ["a", "a.1002"] and len(set(repeats) | set(literal)) == 3000
    assert names.checks < 2 * 3000 + 1000, names.checks


def test_reading_repeated_node_names_is_linear_in_the_nodes() -> None:
    ratio = growth(lambda n: executed_lines(lambda: gltf_import.gltf_nodes(nodes_document(n))), 1500)
    assert ratio < 2.3, ratio  # it was quadratic (about 4 when the nodes double)


@pytest.mark.parametrize(("doc", "place", "problem"), [
    (nodes_document(MAX_NODES + 1, None), "nodes", f"{MAX_NODES + 1:,} nodes; at most {MAX_NODES:,}"),
    ({"asset": {"version": "2.0"}, "nodes": [{}], "animations": [{}] * (MAX_ANIMATIONS + 1)},
     "animations", "animations; at most"),
    ({"asset": {"version": "2.0"}, "nodes": [{}],
      "animations": [{"channels": [0] * (MAX_CHANNELS + 1), "samplers": []}]},
     "animations[0].channels", "channels; at most"),
    ({"asset": {"version": "2.0"}, "nodes": [{"children": [1, 2, 1, 2]}, {}, {}]},
     "nodes", "name 4 children but the file has 3 nodes"),
])
def test_counts_beyond_the_limits_are_refused_before_any_node_is_read(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, doc: dict[str, Any], place: str,
        problem: str) -> None:
    def no_node_work(*args: object) -> None:
        raise AssertionError("a node was read")

    monkeypatch.setattr(gltf_import, "gltf_nodes", no_node_work)
    with pytest.raises(MotionFileError) as info:
        load_gltf(write_document(tmp_path / "many.gltf", doc))
    assert info.value.place == place and problem in info.value.problem, str(info.value)
    assert "\n" not in str(info.value)


def test_a_document_of_millions_of_empty_objects_stops_parsing_at_the_object_limit(tmp_path: Path) -> None:
    """1 MiB of empty nodes took 33 s and 670 MB, 4 MiB 136 s and 2.5 GB; the parse now
    stops once past MAX_JSON_OBJECTS (its memory bounded whatever the file's size)."""
    path = tmp_path / "empty.gltf"
    count = MAX_JSON_OBJECTS + 10
    text = '{"asset":{"version":"2.0"},"nodes":[' + ",".join(["{}"] * count) + "]}"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MotionFileError, match=f"more than {MAX_JSON_OBJECTS:,} JSON objects"):
        read_gltf(path)


def test_a_node_listing_one_child_twice_is_named_by_its_json_path(tmp_path: Path) -> None:
    doc = {"asset": {"version": "2.0"}, "nodes": [{"name": "root", "children": [1, 1]}, {"name": "b"}]}
    with pytest.raises(MotionFileError) as info:
        load_gltf(write_document(tmp_path / "twice.gltf", doc))
    assert info.value.place == "nodes[0].children[1]", str(info.value)


def _translation_file(times: list[float]) -> dict[str, Any]:
    t = np.asarray(times, dtype="<f4")
    v = np.zeros((t.size, 3), dtype="<f4")
    v[:, 0] = np.arange(t.size)
    blob = t.tobytes() + v.tobytes()
    return {"asset": {"version": "2.0"}, "nodes": [{"name": "root", "children": [1]}, {"name": "a"}],
            "buffers": [{"byteLength": len(blob),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
            "bufferViews": [{"buffer": 0, "byteLength": t.nbytes},
                            {"buffer": 0, "byteOffset": t.nbytes, "byteLength": v.nbytes}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": int(t.size), "type": "SCALAR"},
                          {"bufferView": 1, "componentType": 5126, "count": int(t.size), "type": "VEC3"}],
            "animations": [{"samplers": [{"input": 0, "output": 1}],
                            "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]}]}


def test_negative_key_times_are_refused_as_the_writer_refuses_them(tmp_path: Path) -> None:
    """glTF key times are at or after 0 s; the reader took -1 s and `export` wrote it back."""
    with pytest.raises(MotionFileError) as info:
        load_gltf(write_document(tmp_path / "negative.gltf", _translation_file([-1.0, 0.5])))
    assert info.value.place == "animations[0].samplers[0].input", str(info.value)
    assert "-1 s is before 0 s" in info.value.problem
    assert load_gltf(write_document(tmp_path / "zero.gltf", _translation_file([0.0, 0.5]))).fps > 0


def test_a_signalling_nan_in_a_buffer_is_one_error_without_a_warning(tmp_path: Path) -> None:
    """A float32 signalling NaN warned 'invalid value encountered in cast' (two lines on stderr)
    as it was widened, before the one-line error; warnings from engine code fail this test."""
    doc = _translation_file([0.0, 0.5])
    blob = bytearray(base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1]))
    blob[8:12] = bytes.fromhex("0100807f")  # the first translation's x: 0x7f800001
    encoded = base64.b64encode(bytes(blob)).decode()
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + encoded
    with pytest.raises(MotionFileError, match=r"accessors\[1\]: element 0 is not a finite number"):
        load_gltf(write_document(tmp_path / "snan.gltf", doc))


def test_a_rest_position_beyond_float32_is_one_error_without_warnings(tmp_path: Path) -> None:
    """Two nodes at 1e308 summed to infinity: `keys` exited 0 with 'overflow encountered' warnings
    (four lines on stderr); a viewer composing the rest pose in float32 gets infinity there."""
    doc = {"asset": {"version": "2.0"}, "nodes": [
        {"name": "root", "children": [1], "translation": [1e308, 0, 0]},
        {"name": "a", "translation": [1e308, 1e308, 0]}]}
    with pytest.raises(MotionFileError) as info:
        load_gltf(write_document(tmp_path / "far.gltf", doc))
    assert info.value.place == "nodes[0].translation" and "beyond float32" in info.value.problem
    doc["nodes"][0]["translation"] = [3e38, 0, 0]
    doc["nodes"][1]["translation"] = [1e38, 0, 0]  # each within float32, their sum beyond
    with pytest.raises(MotionFileError, match=r"nodes\[1\]\.translation: node 'a': its rest position"):
        load_gltf(write_document(tmp_path / "sum.gltf", doc))
