"""The GLB container is read as glTF 2.0 lays it out: chunks 4-byte aligned, at most one BIN chunk
right after the JSON, chunks of unknown types skipped, nothing after the last chunk (issue 24)."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest

from engine.errors import MotionFileError
from engine.formats.gltf_import import read_gltf

BIN = 0x004E4942
JSON = 0x4E4F534A


def container(*chunks: tuple[int, bytes], tail: bytes = b"") -> bytes:
    body = b"".join(struct.pack("<II", len(payload), kind) + payload for kind, payload in chunks) + tail
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def text(pad: bool = True) -> bytes:
    raw = json.dumps({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4}]}).encode()
    return raw + b" " * (-len(raw) % 4) if pad else raw + b" " * ((1 - len(raw)) % 4)


def read(tmp_path: Path, data: bytes) -> bytes | None:
    path = tmp_path / "x.glb"
    path.write_bytes(data)
    return read_gltf(path).binary


def test_a_well_formed_container_is_read(tmp_path: Path) -> None:
    assert read(tmp_path, container((JSON, text()), (BIN, b"abcd"))) == b"abcd"
    assert read(tmp_path, container((JSON, text()))) is None
    # An unknown chunk after the BIN chunk is skipped.
    assert read(tmp_path, container((JSON, text()), (BIN, b"abcd"), (0x12345678, b"zzzz"))) == b"abcd"


@pytest.mark.parametrize(("data", "problem"), [
    (container((JSON, text()), (BIN, b"abcd"), (BIN, b"efgh")), "a second BIN chunk"),
    (container((JSON, text()), (BIN, b"abcd"), tail=b"\0\0\0"), "3 trailing bytes after the last chunk"),
    (container((JSON, text(pad=False)), (BIN, b"abcd")), "is not a multiple of 4"),
    (container((JSON, text()), (BIN, b"abcde")), "is not a multiple of 4"),
    (container((JSON, text()), (0x12345678, b"zzzz"), (BIN, b"abcd")), "right after the JSON chunk"),
    (container((JSON, text()), (JSON, text())), "a second JSON chunk"),
])
def test_malformed_containers_are_one_error(data: bytes, problem: str, tmp_path: Path) -> None:
    with pytest.raises(MotionFileError, match=problem) as info:
        read(tmp_path, data)
    assert "\n" not in str(info.value)
