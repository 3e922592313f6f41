"""The viewport's one-frame planting remembers its targets and planted rows (issue 10):
the values equal planting computed afresh, bit for bit, across rate changes and key
edits on and off the planted limbs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.formats.bvh import load_bvh
from engine.method import planting
from engine.method.emphasis import emphasize, emphasize_after, sample
from engine.model.curves import Channel
from engine.model.motion import Motion


def _sampled(result, frame: float) -> list[np.ndarray]:  # type: ignore[no-untyped-def]
    s = sample(result, [frame])
    return [s.original, s.emphasised, s.size, s.translation]


def _edits(motion: Motion) -> list[Motion]:
    """A rate change, a key edit on an arm, one on a planted leg, and back."""
    arm = next(k for k in motion.rotations if k[0] == "LeftArm")
    leg = next(k for k in motion.rotations if k[0] == "RightUpLeg")
    out = [motion, motion.with_settings(motion.settings.updated(a_rate=0.8, shape_rate=0.02))]
    for key in (arm, leg):
        channel = out[-1].rotations[key]
        out.append(out[-1].with_channel(key[0], key[1], Channel.make(channel.times, channel.values + 3.0)))
    out.append(motion)
    return out


def test_remembered_planting_equals_planting_afresh(cmu_bvh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    assert motion.plant_intervals()
    frames = [float(f) for f in np.linspace(0.0, 2751.0, 10)] + [990.0, 990.5]
    assert len(frames) <= planting.MEMO_SIZE
    calls: list[int] = []
    plant_limbs = planting.plant_limbs
    monkeypatch.setattr(planting, "plant_limbs", lambda *a: (calls.append(1), plant_limbs(*a))[1])
    remembered = []
    previous = None
    for i, edited in enumerate(_edits(motion)):
        result = emphasize(edited) if previous is None else emphasize_after(edited, previous)
        previous = result
        before = len(calls)
        remembered.append([_sampled(result, f) for f in frames])
        if i == 2:  # the arm edit leaves every limb's inputs as the rate change had them
            assert len(calls) == before, "no IK for a key edit off the planted limbs"
        elif i in (1, 3):
            assert len(calls) > before
        again = len(calls)
        assert all(np.array_equal(a, b) for f, row in zip(frames, remembered[-1], strict=True)
                   for a, b in zip(_sampled(result, f), row, strict=True))
        assert len(calls) == again, "the same frame of the same result plants from memory"
    monkeypatch.setattr(planting, "MEMO_FRAMES", 0)  # planting afresh
    for edited, rows in zip(_edits(motion), remembered, strict=True):
        result = emphasize(edited)
        for f, row in zip(frames, rows, strict=True):
            for a, b in zip(_sampled(result, f), row, strict=True):
                assert np.array_equal(a, b)


def test_the_memo_does_not_keep_a_capture_alive(cmu_bvh: Path) -> None:
    import gc
    import weakref

    motion = load_bvh(cmu_bvh, "every:8")
    sample(emphasize(motion.with_settings(motion.settings.updated(a_rate=0.9))), [990.0])
    assert motion.capture is not None
    gone = weakref.ref(motion.capture)
    del motion
    gc.collect()
    assert gone() is None
