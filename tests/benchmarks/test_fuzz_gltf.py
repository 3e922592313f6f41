"""A slice of the glTF fuzz campaign (benchmarks/fuzz_gltf.py, ``make fuzz``) in ``make test``:
mutated glTF and GLB files and every file-reference trick through the reading commands."""

from __future__ import annotations

import json
from pathlib import Path

from benchmarks import fuzz_gltf
from benchmarks.fuzz_gltf import TRICKS, GltfCounts, fuzz, mutated_inputs, rows, seeds, stored, trick_folder

# Hangs are counted by wall time (30 s), which a loaded machine can exceed on the 16,000-node
# shape: the full campaign counts them (docs/benchmarks.md); the slice asserts the rest.
TARGETS = ("tracebacks", "silent_accepts", "bad_messages", "destroyed_outputs", "litter", "leaks",
           "memory_over_budget")


def test_mutated_inputs_are_seeded_and_of_every_kind() -> None:
    first = [(kind, files) for kind, files in mutated_inputs(60, 3)]
    assert first == list(mutated_inputs(60, 3))
    assert {kind for kind, _ in first} == {"shape", "json", "binary", "container", "reference"}


def test_a_slice_meets_the_targets(tmp_path: Path) -> None:
    c = GltfCounts()
    fuzz(c, 40, fuzz_gltf.SEED + 1, tmp_path / "inputs")  # one hostile shape, then mutations
    assert c.inputs == 40 and 0 < c.accepted < 40 and c.shapes == 1
    assert {k: getattr(c, k) for k in TARGETS} == dict.fromkeys(TARGETS, 0), c.examples
    assert len(rows(c)) > 10


def test_every_file_reference_trick_is_refused_in_one_line(tmp_path: Path) -> None:
    from benchmarks.fuzz_campaign import _run

    folder = tmp_path / "inputs"
    folder.mkdir()
    trick_folder(folder)
    seed = next(s for s in seeds() if s.how == "bin")
    c = GltfCounts()
    for trick in TRICKS:
        files = stored(seed, seed.doc, seed.binary, "bin")
        doc = json.loads(files["in.gltf"])
        doc["buffers"][0]["uri"] = str(tmp_path / "outside.bin") if trick == "{outside}" else trick
        (folder / "in.gltf").write_text(json.dumps(doc), encoding="utf-8")
        status = _run(c, ["keys", str(folder / "in.gltf")], [str(folder / "in.gltf")], None)
        assert status == 2, trick
    assert c.bad_messages == 0 and c.tracebacks == 0, c.examples
