"""``--loop`` / ``--no-loop`` on the commands that import: they override what is found."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli.helpers import run
from tests.engine.capture.test_keying_loops import looping_walk


def test_import_writes_the_loop_it_found_and_the_flags_override_it(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    source = looping_walk(tmp_path)
    found, off = tmp_path / "found.json", tmp_path / "off.json"
    assert run(capsys, "import", str(source), "-o", str(found))[0] == 0
    assert json.loads(found.read_text(encoding="utf-8"))["loop"] is True
    assert run(capsys, "import", str(source), "-o", str(off), "--no-loop")[0] == 0
    assert "loop" not in json.loads(off.read_text(encoding="utf-8"))
    forced = tmp_path / "forced.json"
    unlooped = looping_walk(tmp_path, 5.0, "off.bvh")
    assert run(capsys, "import", str(unlooped), "-o", str(forced), "--loop")[0] == 0
    assert json.loads(forced.read_text(encoding="utf-8"))["loop"] is True


def test_loop_on_a_motion_file_wraps_its_keys(capsys: pytest.CaptureFixture[str]) -> None:
    status, once, _err = run(capsys, "sites", "arch-and-spread")
    assert status == 0 and "anticipation" in once and "reaction" in once
    status, looped, _err = run(capsys, "sites", "arch-and-spread", "--loop")
    # Rest, extreme, rest, looping: the rests are the other extreme of a back and forth.
    assert status == 0 and "anticipation" not in looped and "reaction" not in looped and "turn" in looped
