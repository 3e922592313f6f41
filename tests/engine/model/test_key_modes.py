"""Per-key interpolation (pchip, linear, constant, or the motion's interpolant): evaluation,
key edits, the emphasis's rule for inserted control points, and the motion file."""

from __future__ import annotations

import numpy as np
import pytest

from engine.errors import KeyListError
from engine.formats.motion_json import MotionFileError, motion_from_document, motion_to_document
from engine.method.effective import original_at
from engine.method.emphasis import emphasize, emphasize_packed, keys_near
from engine.model.curves import CONSTANT, INHERIT, LINEAR, PCHIP, Channel, PackedCurves, interpolate
from engine.model.motion import Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import Segment, Skeleton, SkeletonObject

TIMES = [0.0, 10.0, 20.0, 30.0, 45.0]
VALUES = [0.0, 10.0, 4.0, 20.0, 25.0]
Q = np.linspace(-3.0, 50.0, 107)


def _channel(modes: list[int] | None) -> Channel:
    return Channel.make(TIMES, VALUES, modes)


def test_each_interval_follows_its_start_keys_mode() -> None:
    modes = [LINEAR, CONSTANT, PCHIP, INHERIT, INHERIT]
    got = _channel(modes).evaluate(Q)
    pchip, linear = interpolate(TIMES, VALUES, Q, "pchip"), interpolate(TIMES, VALUES, Q, "linear")
    first, second, third, fourth = (Q >= 0) & (Q < 10), (Q >= 10) & (Q < 20), (Q >= 20) & (Q < 30), Q >= 30
    np.testing.assert_allclose(got[first], linear[first], atol=1e-12)
    np.testing.assert_array_equal(got[second], 10.0)
    # A pchip interval next to linear and constant ones is shaped as in an all-pchip curve.
    np.testing.assert_allclose(got[third], pchip[third], atol=1e-12)
    np.testing.assert_allclose(got[fourth], pchip[fourth], atol=1e-12)  # inherit: the method, pchip
    assert got[Q < 0].tolist() == [0.0] * int(np.sum(Q < 0))
    # Inherit follows the method it is evaluated with; an explicit pchip does not.
    lin = _channel([PCHIP, INHERIT, INHERIT, INHERIT, INHERIT]).evaluate(Q, "linear")
    np.testing.assert_allclose(lin[first], pchip[first], atol=1e-12)
    np.testing.assert_allclose(lin[Q >= 10], linear[Q >= 10], atol=1e-12)


def test_all_inherit_is_no_modes_and_evaluates_bit_for_bit_the_same() -> None:
    assert _channel([0, 0, 0, 0, 0]).modes is None
    assert _channel([0, 0, 0, 0, 0]) == _channel(None)
    assert _channel([0, LINEAR, 0, 0, 0]) != _channel(None)
    assert hash(_channel([0, LINEAR, 0, 0, 0])) != hash(_channel(None))
    np.testing.assert_array_equal(_channel([PCHIP] * 5).evaluate(Q), _channel(None).evaluate(Q))
    with pytest.raises(KeyListError):
        Channel.make(TIMES, VALUES, [0, 1])
    with pytest.raises(KeyListError):
        Channel.make(TIMES, VALUES, [0, 1, 2, 3, 5])


def test_packed_channels_with_and_without_modes_evaluate_as_each_alone() -> None:
    channels = [_channel([CONSTANT, LINEAR, 0, CONSTANT, 0]), _channel(None),
                Channel.make([5.0], [3.0], [CONSTANT]), Channel.make([0.0, 40.0], [1.0, -1.0], [LINEAR, 0])]
    packed = PackedCurves.from_channels(channels)
    assert packed.modes is not None
    shuffled = np.random.default_rng(0).permutation(Q)
    for method in ("pchip", "linear"):
        want = np.stack([c.evaluate(shuffled, method) for c in channels])
        np.testing.assert_array_equal(packed.evaluate(shuffled, method), want)
        np.testing.assert_array_equal(packed.evaluate(shuffled, method, frames_first=True), want.T)
        for frame in (-1.0, 10.0, 12.5, 29.999, 44.0, 60.0):
            np.testing.assert_array_equal(keys_near(packed, frame).evaluate([frame], method),
                                          packed.evaluate([frame], method))
    assert packed.channel(0) == channels[0] and packed.channel(1).modes is None


def test_key_edits_carry_the_modes() -> None:
    c = _channel([CONSTANT, LINEAR, 0, 0, 0])
    assert c.with_key(1, 12.0, 3.0).mode_codes().tolist() == [CONSTANT, LINEAR, 0, 0, 0]
    assert c.with_inserted(5.0, 0.0).mode_codes().tolist() == [CONSTANT, CONSTANT, LINEAR, 0, 0, 0]
    assert c.with_inserted(-5.0, 0.0).mode_codes().tolist() == [0, CONSTANT, LINEAR, 0, 0, 0]
    assert c.without([1]).mode_codes().tolist() == [CONSTANT, 0, 0, 0]
    assert c.with_modes(None).modes is None


def test_inserted_control_points_take_their_intervals_mode() -> None:
    # 0 -> 0 hold, a start at key 1 (anticipation in (10, 20)), a stop at key 3 (reaction in (20, 30)).
    channel = Channel.make([0.0, 10.0, 20.0, 30.0, 40.0], [0.0, 0.0, 20.0, 30.0, 30.0],
                           [0, CONSTANT, LINEAR, PCHIP, 0])
    packed = PackedCurves.from_channels([channel])
    ones = np.ones(1)
    emph, sites = emphasize_packed(packed, 0.5 * ones, 0.5 * ones, ones > 0, ones > 0, ones > 0)
    assert emph.modes is not None
    kinds = dict(zip(sites.kind.tolist(), sites.time.tolist(), strict=True))
    assert len(kinds) == 2  # an anticipation and a reaction
    by_time = dict(zip(emph.times.tolist(), emph.modes.tolist(), strict=True))
    for time in sites.time.tolist():
        interval = int(np.searchsorted(channel.times, time, side="right")) - 1
        assert by_time[time] == channel.mode_codes()[interval]
    for time, code in zip(channel.times.tolist(), channel.mode_codes().tolist(), strict=True):
        assert by_time[time] == code
    # The unemphasised curve at a site's time, as the effective test reads it, is the curve itself.
    g = np.searchsorted(channel.times, sites.time, side="right") - 1
    np.testing.assert_array_equal(original_at(packed, g, sites.time), channel.evaluate(sites.time))


def _motion(modes: list[int] | None) -> Motion:
    sk = Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5))])
    return Motion(sk, {("arm", "x"): Channel.make([0.0, 10.0, 20.0, 30.0], [0.0, 0.0, 40.0, 40.0], modes)},
                  settings=EmphasisSettings(t_rate=0.5, a_rate=0.5))


def test_the_emphasised_curve_holds_in_a_constant_interval() -> None:
    result = emphasize(_motion([0, CONSTANT, 0, 0]))
    emphasised = result.channel("arm", "x").emphasised
    anticipation, reaction = (next(s for s in result.sites if s.kind == kind) for kind in ("anticipation",
                                                                                         "reaction"))
    assert 10.0 < anticipation.time < reaction.time < 20.0  # both in the constant interval
    q = np.linspace(anticipation.time, reaction.time - 1e-6, 20)
    np.testing.assert_array_equal(emphasised.evaluate(q), anticipation.angle)
    q = np.linspace(reaction.time, 19.99, 20)
    np.testing.assert_array_equal(emphasised.evaluate(q), reaction.angle)


def test_the_file_round_trips_modes_and_old_files_read() -> None:
    motion = _motion([0, CONSTANT, LINEAR, PCHIP])
    doc = motion_to_document(motion)
    assert doc["version"] == 3
    assert doc["objects"][0]["keys"]["x"] == [[0.0, 0.0], [10.0, 0.0, "constant"], [20.0, 40.0, "linear"],
                                              [30.0, 40.0, "pchip"]]
    assert motion_from_document(doc) == motion
    plain = motion_to_document(_motion(None))
    assert plain["version"] == 1 and all(len(k) == 2 for k in plain["objects"][0]["keys"]["x"])
    assert motion_from_document(plain).rotations[("arm", "x")].modes is None
    for version, bad in ((1, "linear"), (3, "cubic")):
        broken = motion_to_document(motion)
        broken["version"] = version
        broken["objects"][0]["keys"]["x"][1][2] = bad
        with pytest.raises(MotionFileError, match=r"keys\.x\[1\]\[2\]"):
            motion_from_document(broken)
