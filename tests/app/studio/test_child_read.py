"""Reading a long file in a child process: the same motion as reading it here, every array
exact (and read-only where it was), the reader's errors back with the file's name."""

from __future__ import annotations

import io
import subprocess
from pathlib import Path

import numpy as np
import pytest

from app.studio import child_read
from engine.demos import demo_path
from engine.errors import EmphasisError
from engine.formats.io import load_motion
from engine.model.motion import Motion


def _arrays(motion: Motion) -> list[np.ndarray]:
    """The motion's data arrays: its channels' keys and its capture's dense arrays."""
    capture = motion.capture
    assert capture is not None
    channels = [*motion.rotations.values(), *capture.baseline.values()]
    return [capture.frames, *capture.rotations.values(), *capture.translations.values(),
            *(a for c in channels for a in (c.times, c.values))]


def test_dump_and_load_give_back_the_motion_bit_for_bit(cmu_bvh: Path) -> None:
    motion = load_motion(cmu_bvh)
    out = io.BytesIO()
    child_read.dump(("ok", motion), out)
    out.seek(0)
    status, back = child_read.load(out)
    assert status == "ok" and back == motion
    before, after = _arrays(motion), _arrays(back)
    assert len(before) == len(after) > 100
    for a, b in zip(before, after, strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert a.tobytes() == b.tobytes()
        assert a.flags.writeable == b.flags.writeable


def test_a_truncated_answer_is_an_error() -> None:
    out = io.BytesIO()
    child_read.dump(("ok", np.arange(10.0)), out)
    with pytest.raises(EOFError, match="ended after"):
        child_read.load(io.BytesIO(out.getvalue()[:-8]))


def test_read_in_child_equals_reading_here(cmu_bvh: Path) -> None:
    assert child_read.read_in_child(cmu_bvh, "every:20") == load_motion(cmu_bvh, keys="every:20")
    assert child_read.read_in_child(demo_path("punch")) == load_motion(demo_path("punch"))


def test_the_child_s_error_names_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n", encoding="utf-8")
    with pytest.raises(EmphasisError, match="bad.bvh"):
        child_read.read_in_child(bad)
    with pytest.raises(EmphasisError, match="missing.json"):
        child_read.read_in_child(tmp_path / "missing.json")


def test_an_error_that_does_not_pickle_keeps_its_kind_and_text() -> None:
    class OddError(EmphasisError):
        def __init__(self, a: str, b: str) -> None:
            super().__init__(f"{a}: {b}")

    portable = child_read.portable_error(OddError("take.bvh", "line 3: broken"))
    assert isinstance(portable, EmphasisError) and str(portable) == "take.bvh: line 3: broken"
    class LocalError(ValueError):
        """A class pickle cannot find by name."""

    other = child_read.portable_error(LocalError("x"))
    assert isinstance(other, RuntimeError) and str(other) == "LocalError: x"
    plain = ValueError("kept")
    assert child_read.portable_error(plain) is plain


def test_read_motion_uses_a_child_for_long_files_only(cmu_bvh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    started: list[list[str]] = []
    real = subprocess.Popen

    def popen(command: list[str], **kwargs: object) -> subprocess.Popen[bytes]:
        started.append(command)
        return real(command, **kwargs)  # type: ignore[call-overload, no-any-return]

    monkeypatch.setattr(child_read.subprocess, "Popen", popen)
    small = demo_path("punch")
    assert small.stat().st_size < child_read.CHILD_READ_BYTES <= cmu_bvh.stat().st_size
    assert child_read.read_motion(small) == load_motion(small)
    assert started == []
    assert child_read.read_motion(cmu_bvh, "every:20") == load_motion(cmu_bvh, keys="every:20")
    assert len(started) == 1 and started[0][-2:] == [str(cmu_bvh), "every:20"]
