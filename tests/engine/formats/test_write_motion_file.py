"""write_motion_file writes save_motion_json's bytes (the command line's import uses it), refuses
what save_motion_json refuses, and leaves nothing behind when it does."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from engine.demos import demo_names, load_demo
from engine.errors import EmphasisError
from engine.formats.bvh import motion_from_bvh, parse_bvh
from engine.formats.motion_json import save_motion_json
from engine.formats.motion_stream import write_motion_file
from engine.model.motion import Motion
from engine.model.skeleton import Skeleton
from tests.app.capture_motion import captured_jump
from tests.engine.bvh_samples import bvh_text, random_values, small_figure


def _motions() -> list[Motion]:
    roots = small_figure()
    imported = motion_from_bvh(parse_bvh(bvh_text(roots, random_values(roots, 90, seed=3))), name="take")
    return [imported, captured_jump(), *(load_demo(name) for name in demo_names()[:2])]


@pytest.mark.parametrize("index", range(4))
def test_the_same_bytes_as_save_motion_json(index: int, tmp_path: Path) -> None:
    motion = _motions()[index]
    save_motion_json(motion, tmp_path / "a.json", "a name", "some words")
    write_motion_file(motion, tmp_path / "b.json", "a name", "some words")
    assert (tmp_path / "b.json").read_bytes() == (tmp_path / "a.json").read_bytes()
    save_motion_json(motion, tmp_path / "c.json")
    write_motion_file(motion, tmp_path / "d.json")
    assert (tmp_path / "d.json").read_bytes() == (tmp_path / "c.json").read_bytes()


def test_a_number_the_reader_refuses_is_refused_before_writing(tmp_path: Path) -> None:
    motion = captured_jump()
    first, *rest = motion.skeleton.objects
    far = replace(first, offset=(1e12, 0.0, 0.0))
    huge = replace(motion, skeleton=Skeleton.build([far, *rest]))
    with pytest.raises(EmphasisError) as theirs:
        save_motion_json(huge, tmp_path / "a.json")
    with pytest.raises(EmphasisError) as mine:
        write_motion_file(huge, tmp_path / "b.json")
    assert str(mine.value) == str(theirs.value)
    assert list(tmp_path.iterdir()) == []
