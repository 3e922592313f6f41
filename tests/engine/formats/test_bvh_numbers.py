"""The BVH reader's numpy number parse (engine.formats.bvh_numbers) gives the general parse's
values bit for bit, falls back to it for every other form, and bad input keeps its errors."""

from __future__ import annotations

import numpy as np
import pytest

import engine.formats.bvh as bvh
from engine.errors import MotionFileError
from engine.formats.bvh import MAX_MAGNITUDE, parse_bvh
from engine.formats.bvh_numbers import fast_frame_values

HEAD = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Leg
  {
    OFFSET 0 -1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -1 0
    }
  }
}
MOTION
Frames: {frames}
Frame Time: 0.0083333
"""
COLUMNS = 9


def bvh_text(lines: list[str], frames: int | None = None) -> str:
    count = len([ln for ln in lines if ln.strip()]) if frames is None else frames
    return HEAD.replace("{frames}", str(count)) + "\n".join(lines)


def reference(text: str, monkeypatch: pytest.MonkeyPatch) -> np.ndarray | str:
    """The general parse (the fast one switched off): values or the error's text."""
    with monkeypatch.context() as m:
        m.setattr(bvh, "fast_frame_values", lambda *args: None)
        return outcome(text)


def outcome(text: str) -> np.ndarray | str:
    try:
        return parse_bvh(text, "take.bvh").values
    except MotionFileError as exc:
        return str(exc)


def same(a: np.ndarray | str, b: np.ndarray | str) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return a.shape == b.shape and a.dtype == b.dtype and bool((a.view(np.int64) == b.view(np.int64)).all())


def block_of(text: str) -> str:
    head = text.index("Frame Time")
    return text[text.index("\n", head) + 1:]


ROW = "1.5 -2.25 0.000000 -0.000000 +3. .5 -.5 007.125 123456789.012345"
COMMON = {
    "plain": [ROW] * 3,
    "final newline": [ROW] * 3 + [""],
    "tabs": [ROW.replace(" ", "\t")] * 2,
    "trailing and leading blanks": ["  " + ROW + "   ", "\t" + ROW + " \t"],
    "blank lines": ["", ROW, "   ", ROW, "", ""],
    "fifteen digits": ["0.12345678901234 -99999.9999999999 1 2 3 4 5 6 7"] * 2,
    "integers": ["1 2 3 -4 5 6 7 8 9"],
    "at the limit": [f"{MAX_MAGNITUDE:.1f} -{MAX_MAGNITUDE:.0f} 0 0 0 0 0 0 0"],
}
OTHER = {
    "exponents": ["1e-3 2.5E+2 -3e0 1 2 3 4 5 6"] * 2,
    "sixteen digits": ["0.1234567890123456 1 2 3 4 5 6 7 8"],
    "crlf": [ROW + "\r", ROW + "\r", ""],
    "vertical tab": [ROW.replace(" ", "\v", 1)],
    "nan": ["nan 1 2 3 4 5 6 7 8"],
}
BAD = {
    "too few numbers": [ROW, "1 2 3"],
    "too many numbers": [ROW, ROW + " 4"],
    "two points": [ROW, "1.2.3 1 2 3 4 5 6 7 8"],
    "two points, as many points as numbers": [ROW, "1.2.3 4 5.0 6.0 7.0 8.0 9.0 1.0 2.0"],
    "inner sign": [ROW, "1-2 1 2 3 4 5 6 7 8"],
    "double sign": [ROW, "--1 1 2 3 4 5 6 7 8"],
    "lone point": [ROW, ". 1 2 3 4 5 6 7 8"],
    "lone sign": [ROW, "- 1 2 3 4 5 6 7 8"],
    "a word": [ROW, "abc 1 2 3 4 5 6 7 8"],
    "comma": [ROW, "1,5 1 2 3 4 5 6 7 8"],
    "too large": [ROW, f"{2 * MAX_MAGNITUDE:.1f} 1 2 3 4 5 6 7 8"],
}


@pytest.mark.parametrize("name", sorted(COMMON))
def test_common_forms_are_read_fast_with_the_general_parses_bits(name: str, monkeypatch: pytest.MonkeyPatch
                                                                  ) -> None:
    text = bvh_text(COMMON[name])
    frames = len([ln for ln in COMMON[name] if ln.strip()])
    assert fast_frame_values(block_of(text), frames, COLUMNS, MAX_MAGNITUDE) is not None  # the fast path ran
    got, want = outcome(text), reference(text, monkeypatch)
    assert not isinstance(want, str)
    assert same(got, want)


def test_without_a_final_newline() -> None:
    text = bvh_text([ROW, ROW])
    assert not text.endswith("\n")
    values = fast_frame_values(block_of(text), 2, COLUMNS, MAX_MAGNITUDE)
    assert values is not None and values.shape == (2, COLUMNS)
    assert np.signbit(values[0, 3]) and values[0, 3] == 0.0  # -0.000000 keeps its sign


@pytest.mark.parametrize("name", sorted(OTHER))
def test_other_forms_fall_back_to_the_general_parse(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    text = bvh_text(OTHER[name]).replace("\r", "") if name != "crlf" else bvh_text(OTHER[name])
    if name != "crlf":
        frames = len([ln for ln in OTHER[name] if ln.strip()])
        assert fast_frame_values(block_of(text), frames, COLUMNS, MAX_MAGNITUDE) is None
    assert same(outcome(text), reference(text, monkeypatch))


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_blocks_keep_their_errors(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    text = bvh_text(BAD[name])
    assert fast_frame_values(block_of(text), 2, COLUMNS, MAX_MAGNITUDE) is None
    got = outcome(text)
    assert isinstance(got, str) and got == reference(text, monkeypatch)
    assert got.startswith("take.bvh: line 20: ")  # the file, the line of the bad (second) frame, the problem


@pytest.mark.parametrize("frames", [1, 3, 4])
def test_a_wrong_frame_count_keeps_its_error(frames: int, monkeypatch: pytest.MonkeyPatch) -> None:
    text = bvh_text([ROW, ROW, ""], frames=frames)
    got = outcome(text)
    assert isinstance(got, str) and "Frames: " in got and got == reference(text, monkeypatch)


def test_a_huge_frame_count_is_refused_before_allocating() -> None:
    text = bvh_text([ROW], frames=10**9)
    assert fast_frame_values(block_of(text), 10**9, COLUMNS, MAX_MAGNITUDE) is None


@pytest.mark.parametrize("seed", range(6))
def test_random_numbers_in_many_formats(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(seed)
    values = rng.normal(size=(40, COLUMNS)) * 10.0 ** rng.integers(-6, 7, size=(40, COLUMNS))
    formats = ["{:.6f}", "{:.4f}", "{:.10f}", "{!r}", "{:.0f}", "{:.2f}"]
    lines = [" ".join(formats[(seed + i + j) % len(formats)].format(float(v)) for j, v in enumerate(row))
             for i, row in enumerate(values)]
    text = bvh_text(lines + [""])
    got, want = outcome(text), reference(text, monkeypatch)
    assert same(got, want)


def test_a_long_block_is_read_in_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("engine.formats.bvh_numbers.CHUNK_BYTES", 200)
    rng = np.random.default_rng(7)
    lines = [" ".join(f"{v:.5f}" for v in row) for row in rng.normal(size=(300, COLUMNS)) * 100]
    text = bvh_text(lines)
    fast = fast_frame_values(block_of(text), 300, COLUMNS, MAX_MAGNITUDE)
    assert fast is not None
    assert same(fast, reference(text, monkeypatch))
