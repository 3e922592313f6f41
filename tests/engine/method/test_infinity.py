"""Pre and post infinity in the sampled motion (engine.method.infinity): a cyclic channel's
emphasised curve repeats (control points included), one frame equals the batch, a root's
translation with offset walks on, constant channels sample as before, exports follow."""

from __future__ import annotations

import numpy as np

from engine.demos import load_demo
from engine.formats.bvh import baked_bvh_text
from engine.method.emphasis import emphasize, sample
from engine.model.curves import Channel
from engine.model.skeleton import AXES

WAIST = ("waist", "x")  # keys 0/0, 16/-10, 32/0


def _column(motion, key):  # type: ignore[no-untyped-def]
    return motion.skeleton.names.index(key[0]), AXES.index(key[1])


def test_a_cyclic_channel_repeats_its_emphasised_cycle() -> None:
    base = load_demo("arch-and-spread")
    base = base.with_settings(base.settings.updated(t_rate=0.5, a_rate=0.5))
    motion = base.with_channel(*WAIST, base.rotations[WAIST].with_extrapolation(("cycle", "cycle")))
    result = emphasize(motion)
    frames = np.arange(-64.0, 97.0)
    s = sample(result, frames)
    i, a = _column(motion, WAIST)
    inside = (frames >= 0) & (frames <= 32)
    e = s.emphasised[:, i, a]
    # Every frame is the frame whole periods (32) away inside the keys.
    mapped = frames - 32.0 * np.floor(frames / 32.0)
    expected = sample(result, mapped).emphasised[:, i, a]
    np.testing.assert_allclose(e, expected, atol=1e-12)
    # Inside the keys it is the emphasis as without extrapolation; its anticipation shows again.
    plain = sample(emphasize(base), frames)
    np.testing.assert_array_equal(e[inside], plain.emphasised[inside, i, a])
    assert e[frames == 36.0][0] == e[frames == 4.0][0] != plain.emphasised[frames == 36.0, i, a][0]
    original = result.channel(*WAIST).original.with_extrapolation(("cycle", "cycle"))
    np.testing.assert_allclose(s.original[:, i, a], original.evaluate(frames), atol=1e-12)
    # One frame (a viewport repaint) equals the batch.
    for f in (-20.0, 40.0, 90.5):
        one = sample(result, [f])
        batch = sample(result, frames if f == round(f) else [f])
        if f == round(f):
            np.testing.assert_array_equal(one.emphasised[0], batch.emphasised[frames == f][0])
    # Other channels are as they were.
    other = _column(motion, motion.channel_keys()[1])
    np.testing.assert_array_equal(s.emphasised[:, other[0], other[1]],
                                  plain.emphasised[:, other[0], other[1]])


def test_a_root_translation_with_offset_walks_on() -> None:
    motion = load_demo("arch-and-spread")
    root = motion.skeleton.objects[0].name
    walk = Channel.make([0.0, 32.0], [0.0, 2.0], extrapolation=("cycle_offset", "cycle_offset"))
    moved = type(motion)(motion.skeleton, dict(motion.rotations), motion.fps, motion.settings,
                         translations={(root, "z"): walk})
    s = sample(emphasize(moved), [16.0, 48.0, 80.0, -16.0])
    np.testing.assert_allclose(s.translation[:, 0, 2], [1.0, 3.0, 5.0, -1.0])


def test_constant_channels_sample_as_before_and_exports_follow() -> None:
    base = load_demo("arch-and-spread")
    key = base.channel_keys()[0]
    short = Channel.make([0.0, 8.0], [0.0, 20.0], extrapolation=("constant", "cycle"))
    motion = base.with_channel(*key, short)
    result = emphasize(motion)
    frames = np.arange(0.0, 33.0)
    i, a = _column(motion, key)
    s = sample(result, frames)
    # After the keys whole periods down into (0, 8]: frame 16 is the last key (Blender's rule).
    mapped = np.where(frames > 8.0, frames - 8.0 * np.ceil((frames - 8.0) / 8.0), frames)
    np.testing.assert_allclose(s.original[:, i, a], short.evaluate(mapped), atol=1e-12)
    np.testing.assert_allclose(s.original[:, i, a], short.evaluate(frames), atol=1e-12)
    # The BVH export samples the motion's frames (0..32): the short channel is cycled there.
    text = baked_bvh_text(result, frames, emphasised=False)
    assert text == baked_bvh_text(emphasize(motion), frames, emphasised=False)
    held = baked_bvh_text(emphasize(base.with_channel(*key, short.with_extrapolation(None))), frames,
                          emphasised=False)
    assert text != held


def test_an_incremental_result_samples_as_a_fresh_one() -> None:
    """Bézier keys with linear and cyclic sides: an edit's incremental result (emphasize_after)
    samples as emphasize does, inside and beyond the keys."""
    from engine.edits.interpolation import set_interpolation
    from engine.method.emphasis import emphasize_after

    base = load_demo("arch-and-spread")
    keys = {(k, i) for k, c in base.rotations.items() for i in range(len(c))}
    motion = set_interpolation(base, keys, "bezier").motion
    for key, ext in zip(motion.channel_keys(), [("linear", "cycle"), ("cycle_offset", "linear")] * 9,
                        strict=False):
        motion = motion.with_channel(*key, motion.rotations[key].with_extrapolation(ext))
    first = emphasize(motion)
    key = motion.channel_keys()[0]
    c = motion.rotations[key]
    edited = motion.with_channel(*key, c.with_key(1, float(c.times[1]), float(c.values[1]) + 7.0))
    frames = np.arange(-40.0, 80.0, 0.5)
    incremental, fresh = sample(emphasize_after(edited, first), frames), sample(emphasize(edited), frames)
    np.testing.assert_allclose(incremental.emphasised, fresh.emphasised, rtol=0, atol=1e-9)
    np.testing.assert_allclose(incremental.original, fresh.original, rtol=0, atol=1e-9)
