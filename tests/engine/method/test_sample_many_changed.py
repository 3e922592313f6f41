"""A result spliced from an earlier one whose edit changed many curves (G on every key of
several channels) evaluates those curves' keys, packed once per plan, at each frame the earlier
result was sampled at (the shown frame and the ends of the plants whose blends it sizes):
every sample equals a fresh emphasize's bit for bit, whichever set of curves each edit changed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import engine.method.sampling as sampling_module
from engine.edits.channel_batch import with_rotations
from engine.formats.bvh import load_bvh
from engine.incremental.change import edit_change
from engine.incremental.session import EditSession
from engine.method.emphasis import emphasize, sample
from engine.model.curves import Channel

OBJECTS = ("LeftArm", "LeftForeArm", "RightUpLeg")


def test_every_key_of_many_channels_moved_samples_as_afresh(cmu_bvh: Path,
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    lo, hi = motion.frame_range()
    frames = [float(round(lo + f * (hi - lo))) for f in (0.3, 0.6, 0.61)]
    packs: list[int] = []
    real = sampling_module._packed_keys

    def counted(keys):  # type: ignore[no-untyped-def]
        packs.append(len(keys))
        return real(keys)

    monkeypatch.setattr(sampling_module, "_packed_keys", counted)
    session = EditSession()
    session.emphasize(motion)
    for frame in frames:
        session.sample([frame])
    previous = motion
    for step in range(5):
        # Alternating sets of channels: each step's changed curves differ from the last's.
        objects = OBJECTS[:2] if step % 2 == 0 else OBJECTS[1:]
        keys = [k for k in motion.rotations if k[0] in objects]
        edited = with_rotations(motion, {k: Channel.make(motion.rotations[k].times,
                                                         motion.rotations[k].values + 0.7 * (step + 1))
                                         for k in keys})
        session.emphasize(edited, edit_change(previous, edited))
        packs.clear()
        fresh = emphasize(edited)
        # Odd steps show one frame: at the next, the others are two edits old (another set
        # of changed curves than the shown frame's, in the same plan).
        shown = frames if step % 2 == 0 else frames[:1]
        for frame in shown:
            got = session.sample([frame])
            want = sample(fresh, [frame])
            for name in ("original", "emphasised", "size", "translation"):
                np.testing.assert_array_equal(getattr(got, name), getattr(want, name),
                                              err_msg=f"step {step} frame {frame} {name}")
        # The changed curves packed once per set (not once per frame).
        assert len(packs) <= (2 if step else 1)
        previous = edited


def test_the_packed_changed_curves_are_those_asked(cmu_bvh: Path) -> None:
    """Another set of curves asked of the same plan is packed anew, never the last set's."""
    motion = load_bvh(cmu_bvh, "every:8")
    plan, memo = emphasize(motion).sample_plan()
    for chosen in ([0, 3, 5], [0, 3, 5], [1, 2], [0, 3, 5]):
        got = memo._changed_packed(plan, chosen)
        want = sampling_module._packed_keys([plan.recipe.keys_of(c) for c in chosen])
        for a, b in ((got.times, want.times), (got.values, want.values), (got.offsets, want.offsets)):
            np.testing.assert_array_equal(a, b)
