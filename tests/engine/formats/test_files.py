"""engine.formats.files: inputs refused before reading, outputs that cannot destroy data."""

from __future__ import annotations

import errno
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from engine.errors import MotionFileError
from engine.formats import motion_json
from engine.formats.files import (
    MAX_BVH_BYTES,
    MAX_JSON_BYTES,
    OutputError,
    check_input,
    check_output,
    escaped,
    read_input_bytes,
    stale_temporaries,
    write_atomic,
)
from engine.formats.io import load_motion


def _new(tmp: Path) -> None:
    tmp.write_text("new", encoding="utf-8")


def test_write_atomic_is_the_one_motion_json_exports() -> None:
    assert motion_json.write_atomic is write_atomic


def test_a_fifo_is_refused_before_it_is_opened(tmp_path: Path) -> None:
    fifo = tmp_path / "x.json"
    os.mkfifo(fifo)
    with pytest.raises(MotionFileError, match=r"x\.json: cannot read a FIFO"):
        load_motion(fifo)  # would block forever if opened
    bvh = tmp_path / "x.bvh"
    os.mkfifo(bvh)
    with pytest.raises(MotionFileError, match="FIFO"):
        load_motion(bvh)


@pytest.mark.parametrize("name", ["z.bvh", "z.json"])
def test_a_link_to_a_device_is_refused(tmp_path: Path, name: str) -> None:
    link = tmp_path / name
    link.symlink_to("/dev/zero")
    with pytest.raises(MotionFileError, match="character device"):
        load_motion(link)


def test_a_folder_is_refused(tmp_path: Path) -> None:
    folder = tmp_path / "d.json"
    folder.mkdir()
    with pytest.raises(MotionFileError, match="a folder"):
        load_motion(folder)


def test_a_file_over_the_limit_is_refused_without_reading_it(tmp_path: Path) -> None:
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate(MAX_JSON_BYTES + 1)  # sparse: no disk used
    with pytest.raises(MotionFileError, match=rf"big\.json: the file is {MAX_JSON_BYTES + 1:,} bytes; .* "
                       rf"at most {MAX_JSON_BYTES:,} \(128 MiB\)"):
        load_motion(big)
    big_bvh = tmp_path / "big.bvh"
    with open(big_bvh, "wb") as f:
        f.truncate(MAX_BVH_BYTES + 1)
    with pytest.raises(MotionFileError, match=r"\(64 MiB\)"):
        load_motion(big_bvh)
    assert check_input(big, MAX_JSON_BYTES + 1).st_size == MAX_JSON_BYTES + 1


def test_read_input_bytes_reads_a_small_file(tmp_path: Path) -> None:
    f = tmp_path / "a.json"
    f.write_bytes(b"{}")
    assert read_input_bytes(f, 2) == b"{}"
    with pytest.raises(MotionFileError, match="at most 1 "):
        read_input_bytes(f, 1)


def test_escaped_keeps_plain_text_and_escapes_newlines_and_surrogates() -> None:
    assert escaped("punch é.json") == "punch é.json"
    assert escaped("a\nb") == "a\\nb"
    assert escaped("\ud800x") == "\\ud800x"
    assert escaped("a\tb\x00") == "a\\tb\\x00"
    assert "\n" not in escaped("a\r\nb")


def test_an_output_that_is_the_input_is_refused(tmp_path: Path) -> None:
    source = tmp_path / "c.bvh"
    source.write_text("capture", encoding="utf-8")
    hard = tmp_path / "hard.bvh"
    os.link(source, hard)
    link = tmp_path / "link.bvh"
    link.symlink_to(source)
    for out in (source, hard, link):
        with pytest.raises(OutputError, match="is the input file"):
            write_atomic(out, _new, inputs=[source])
    assert source.read_text(encoding="utf-8") == "capture"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.bvh", "hard.bvh", "link.bvh"]


def test_a_link_to_a_device_is_never_replaced(tmp_path: Path) -> None:
    link = tmp_path / "out.json"
    link.symlink_to("/dev/null")
    with pytest.raises(OutputError, match=r"out\.json: the output is a character device"):
        write_atomic(link, _new)
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert link.is_symlink()


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_a_non_regular_target_is_refused(tmp_path: Path, kind: str) -> None:
    target = tmp_path / "out.json"
    target.mkdir() if kind == "folder" else os.mkfifo(target)
    with pytest.raises(OutputError, match="refusing to replace it"):
        check_output(target)
    with pytest.raises(OutputError):
        write_atomic(target, _new)
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_an_os_error_names_the_output_not_the_temporary(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    target.write_text("old", encoding="utf-8")

    def full(tmp: Path) -> None:
        tmp.write_text("half", encoding="utf-8")
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp))

    with pytest.raises(OSError) as caught:
        write_atomic(target, full)
    assert caught.value.filename == str(target)
    assert caught.value.strerror == "No space left on device"
    assert target.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_a_failed_verification_keeps_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "out.mp4"
    target.write_text("old", encoding="utf-8")

    def refuse(tmp: Path) -> None:
        assert tmp.read_text(encoding="utf-8") == "new"
        raise ValueError("does not decode")

    with pytest.raises(ValueError, match="does not decode"):
        write_atomic(target, _new, verify=refuse)
    assert target.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.mp4"]


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_stale_temporaries_of_dead_writers_go_on_the_next_write(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    dead = _dead_pid()
    stale = tmp_path / f".out.json.{dead}-0123abcd.part"
    stale.write_text("half", encoding="utf-8")
    live = tmp_path / f".out.json.{os.getpid()}-89abcdef.part"  # a writer still at work
    live.write_text("half", encoding="utf-8")
    other = tmp_path / f".other.json.{dead}-0123abcd.part"  # another target's: not ours to touch
    other.write_text("half", encoding="utf-8")
    assert stale_temporaries(target) == [stale]
    write_atomic(target, _new)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, other.name, "out.json"])


def test_the_temporary_name_carries_the_writer_pid(tmp_path: Path) -> None:
    seen: list[str] = []
    write_atomic(tmp_path / "o.json", lambda tmp: (seen.append(tmp.name), _new(tmp)) and None)
    assert seen[0].startswith(f".o.json.{os.getpid()}-") and seen[0].endswith(".part")
