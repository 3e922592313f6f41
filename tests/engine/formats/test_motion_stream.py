"""The motion file in bounded steps (engine/formats/motion_stream.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from engine.demos import demo_names, load_demo
from engine.formats.capture_json import baseline_key_pairs, baseline_key_pieces
from engine.formats.motion_json import (
    PIECE_ITEMS,
    document_text,
    key_list_document,
    key_list_pieces,
    motion_from_document,
    motion_to_document,
)
from engine.formats.motion_stream import BINARY_STEP_BYTES, motion_file_chunks
from engine.model.curves import BEZIER, LINEAR, Channel
from engine.model.motion import Capture, Motion
from tests.app.capture_motion import captured_jump


def _long_capture(motion: Motion, repeats: int) -> Motion:
    """``motion``'s capture ``repeats`` times as long (its frames continued), keys kept."""
    capture = motion.capture
    assert capture is not None
    count = capture.frames.size
    frames = np.arange(count * repeats, dtype=np.float64) + capture.frames[0]
    tiled = {k: np.tile(v, repeats) for k, v in capture.rotations.items()}
    moved = {k: np.tile(v, repeats) for k, v in capture.translations.items()}
    return replace(motion, capture=Capture(frames, tiled, moved, capture.baseline, 0, capture.contacts))


def _every_kind() -> list[Motion]:
    motions = [load_demo(name) for name in demo_names()]
    jump = captured_jump()
    motions += [jump, _long_capture(jump, 40), replace(jump, loop=True)]
    # Bézier keys and per-key interpolation (versions 3 and 5), a channel with many keys.
    key = jump.channel_keys()[0]
    channel = jump.rotations[key]
    times = np.arange(3 * PIECE_ITEMS, dtype=np.float64)
    many = Channel.make(times, np.sin(times / 7.0))
    motions.append(jump.with_channel(*key, many))
    n = channel.times.size
    modes = [BEZIER if i % 2 else LINEAR for i in range(n)]
    motions.append(jump.with_channel(*key, Channel.make(channel.times, channel.values, modes)))
    motions.append(jump.with_channel(*key, _long_bezier()))  # its handles and modes piece by piece
    return motions


def _long_bezier() -> Channel:
    times = np.arange(3 * PIECE_ITEMS + 5, dtype=np.float64)
    modes = [BEZIER if i % 3 else LINEAR for i in range(times.size)]
    return Channel.make(times, np.cos(times / 5.0), modes)


@pytest.mark.parametrize("index", range(len(_every_kind())))
def test_the_chunks_join_to_the_motion_file_text(index: int) -> None:
    motion = _every_kind()[index]
    for capture in (True, False):
        expected = document_text(motion_to_document(motion, "a name", "some words", capture=capture))
        chunks = list(motion_file_chunks(motion, "a name", "some words", capture=capture))
        assert b"".join(chunks) == expected.encode("utf-8")
    assert motion_from_document(motion_to_document(motion)) == motion


def test_each_step_does_bounded_work_however_long_the_capture() -> None:
    jump = captured_jump()
    sizes = {}
    for repeats in (1, 100, 3000):
        motion = _long_capture(jump, repeats)
        chunks = list(motion_file_chunks(motion))
        sizes[repeats] = (len(chunks), max(len(c) for c in chunks))
    # More frames: more steps, never longer ones. A step encodes at most BINARY_STEP_BYTES of
    # an array (4/3 as many characters of base64) or PIECE_ITEMS keys.
    bound = BINARY_STEP_BYTES * 4 // 3
    assert all(longest <= bound for _count, longest in sizes.values())
    assert sizes[3000][0] > sizes[100][0] >= sizes[1][0]
    assert sizes[3000][1] == bound  # the long arrays are cut at the step size


def test_the_steps_run_lazily() -> None:
    """Nothing is made before it is drawn: the first chunk comes before any array is encoded."""
    motion = _long_capture(captured_jump(), 200)
    chunks = motion_file_chunks(motion)
    first = next(chunks)
    assert first == b"{"
    assert len(b"".join(next(chunks) for _ in range(3))) < 200


@pytest.mark.parametrize("size", [1, 7, PIECE_ITEMS, 10 * PIECE_ITEMS])
def test_a_channels_key_pieces_join_to_its_key_list(size: int) -> None:
    channel = _long_bezier()
    pieces = list(key_list_pieces(channel, size))
    assert all(len(p) <= size for p in pieces) and all(len(p) == size for p in pieces[:-1])
    assert [k for p in pieces for k in p] == key_list_document(channel)
    assert key_list_document(channel)[1][2] == "bezier" and "left" in key_list_document(channel)[1][3]
    baseline = list(baseline_key_pieces(channel, size))
    assert all(len(p) <= size for p in baseline)
    assert [k for p in baseline for k in p] == baseline_key_pairs(channel)
