"""Spacing-independent emphasis (engine.method.beat): the paper's where there are no pass-through
keys; a key inserted on a smooth pass-through changes the emphasis by < 5% of it everywhere (the
paper's method changes by far more); the incremental path equals the full one; settings and file."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from engine.demos import load_demo
from engine.errors import SettingsError
from engine.formats.motion_json import motion_from_document, motion_to_document
from engine.method.emphasis import emphasize, emphasize_after
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.settings import EmphasisSettings

CHEST = ("chest", "x")  # keys 0/0, 16/-30, 32/0: a start, a reversal, a stop


def _beat(motion: Motion, **rates: float) -> Motion:
    return motion.with_settings(motion.settings.updated(spacing="beat", **rates))


def _curves(motion: Motion, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ch = emphasize(motion).channel(*CHEST)
    return ch.original.evaluate(q, motion.interpolant), ch.emphasised.evaluate(q, motion.interpolant)


def test_without_pass_through_keys_it_is_the_papers_method() -> None:
    for name in ("arch-and-spread", "punch", "bow", "wave"):
        motion = load_demo(name).with_settings(load_demo(name).settings.updated(t_rate=0.5, a_rate=0.7))
        paper, beat = emphasize(motion), emphasize(_beat(motion))
        assert np.array_equal(paper.emphasised.times, beat.emphasised.times)
        assert np.array_equal(paper.emphasised.values, beat.emphasised.values)
        assert paper.sites == beat.sites


@pytest.mark.parametrize("interpolant", ["pchip", "linear"])
def test_a_key_on_a_smooth_pass_through_changes_the_emphasis_by_under_5_percent(interpolant: str) -> None:
    base = load_demo("arch-and-spread")
    base = dataclasses.replace(base, interpolant=interpolant)
    q = np.linspace(0.0, 32.0, 3201)
    channel = base.rotations[CHEST]
    for at in (2.0, 4.0, 7.0, 8.0, 12.0, 20.0, 25.0, 30.0):
        value = float(channel.evaluate([at], interpolant)[0])  # on the curve: a smooth pass-through
        inserted = base.with_channel(*CHEST, channel.with_inserted(at, value))
        changes = {}
        for spacing in ("keys", "beat"):
            settings = base.settings.updated(t_rate=0.5, a_rate=0.5, spacing=spacing)
            o1, e1 = _curves(base.with_settings(settings), q)
            o2, e2 = _curves(inserted.with_settings(settings), q)
            emphasis = float(np.abs(e1 - o1).max())
            changes[spacing] = float(np.abs((e2 - o2) - (e1 - o1)).max()) / emphasis
            if spacing == "beat":
                # The emphasised curve changes only as much as the unemphasised one does.
                assert np.abs(e2 - e1).max() <= np.abs(o2 - o1).max() + 0.05 * emphasis
        assert changes["beat"] < 0.05, (at, changes)
        assert changes["keys"] > 0.25, (at, changes)  # the paper's method: the test can fail


def test_beat_emphasis_of_pass_through_keys_keeps_the_sites_of_the_beat() -> None:
    base = _beat(load_demo("arch-and-spread"))
    channel = base.rotations[CHEST]
    dense = base.with_channel(*CHEST, Channel.make(np.arange(33.0), channel.evaluate(np.arange(33.0))))
    sites = [(s.kind, s.time, s.angle) for s in emphasize(base).sites if (s.object, s.axis) == CHEST]
    dense_sites = emphasize(dense).channel(*CHEST).sites
    assert [(s.kind, s.time, s.angle) for s in dense_sites] == sites
    assert [s.key for s in dense_sites] == [0, 16, 32]  # the channel's own key indices


def test_incremental_equals_full_with_beat_spacing() -> None:
    rng = np.random.default_rng(7)
    motion = load_demo("jump")
    previous = emphasize(motion)
    keys = list(motion.rotations)
    for step in range(30):
        choice = rng.integers(4)
        if choice == 0:
            obj = str(rng.choice(motion.skeleton.names))
            own = motion.settings_for(obj)
            flipped = "beat" if own.spacing == "keys" else "keys"
            motion = motion.with_override(obj, own.updated(spacing=flipped))
        elif choice == 1:
            motion = motion.with_settings(motion.settings.updated(spacing=str(rng.choice(["keys", "beat"])),
                                                                  a_rate=float(rng.uniform(0, 1))))
        else:
            obj, axis = keys[int(rng.integers(len(keys)))]
            ch = motion.rotations[(obj, axis)]
            at = float(rng.uniform(ch.times[0], ch.times[-1]))
            if np.min(np.abs(ch.times - at)) > 0.1:
                motion = motion.with_channel(obj, axis, ch.with_inserted(at, float(ch.evaluate([at])[0])))
        result = emphasize_after(motion, previous)
        full = emphasize(motion)
        assert np.array_equal(result.emphasised.times, full.emphasised.times), step
        assert np.array_equal(result.emphasised.values, full.emphasised.values), step
        assert result.sites == full.sites, step
        previous = result


def test_spacing_setting_and_motion_file() -> None:
    assert EmphasisSettings().spacing == "keys"
    with pytest.raises(SettingsError, match="spacing"):
        EmphasisSettings(spacing="beats")
    motion = load_demo("arch-and-spread")
    assert "spacing" not in motion_to_document(motion)["settings"]  # the default is not written
    beat = motion.with_override("chest", motion.settings.updated(spacing="beat"))
    doc = motion_to_document(beat)
    again = motion_from_document(doc)
    assert again.settings_for("chest").spacing == "beat" and again.settings.spacing == "keys"
    doc = motion_to_document(_beat(motion))
    assert doc["settings"]["spacing"] == "beat"
    assert motion_from_document(doc).settings.spacing == "beat"


def test_bezier_beat_keys_keep_their_handles() -> None:
    """The beat curve B is the Bézier curve through the beat keys with their own handles
    (issue 26: beat spacing dropped them and shaped B as pchip)."""
    from engine.method.beat import emphasize_packed_beat
    from engine.model.bezier import FREE, handle_rows
    from engine.model.curves import BEZIER, PackedCurves

    t = np.array([0.0, 8.0, 16.0, 32.0])
    v = np.array([0.0, -5.0, -30.0, 0.0])  # key 1 a pass-through
    types = np.full(4, FREE)
    left = np.column_stack([t - 3.0, v + np.array([0.0, 2.0, 0.0, 0.0])])
    right = np.column_stack([t + 3.0, v + np.array([-9.0, -2.0, 0.0, 0.0])])
    channel = Channel.make(t, v, [BEZIER] * 4, handle_rows(left, right, types, types, t, v))
    curves = PackedCurves.from_channels([channel])
    one = np.ones(1, dtype=bool)
    rates = np.full(1, 0.5)
    emphasised, _sites = emphasize_packed_beat(curves, rates, rates, one, one, one, one)
    beat_keys = [0, 2, 3]
    coarse = Channel.make(t[beat_keys], v[beat_keys], [BEZIER] * 3, channel.handles[beat_keys])
    paper, _ = emphasize_packed_beat(PackedCurves.from_channels([coarse]), rates, rates, one, one, one,
                                     np.zeros(1, dtype=bool))
    e_b = paper.channel(0)
    out = emphasised.channel(0)
    frames = np.arange(0.0, 33.0)
    expected = channel.evaluate(frames) + e_b.evaluate(frames) - coarse.evaluate(frames)
    np.testing.assert_allclose(out.evaluate(frames), expected, atol=1e-9)
    assert out.mode_codes()[:-1].tolist() == [BEZIER] * (out.times.size - 1)
