"""Emphasis on Bézier channels (docs/method.md §13): the control points are the paper's, inserted
as auto-clamped keys; the keys keep their handles (moving with a turned key)."""

from __future__ import annotations

import numpy as np

from engine.method.emphasis import emphasize, emphasize_packed, sample
from engine.model.bezier import ALIGNED, FREE, handle_rows
from engine.model.curves import BEZIER, Channel, PackedCurves
from engine.model.motion import Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import Segment, Skeleton, SkeletonObject

TIMES = [0.0, 10.0, 20.0, 30.0, 40.0]
VALUES = [0.0, 0.0, 30.0, 10.0, 10.0]  # a start at 1, a turn at 2, a stop at 3


def _channel() -> Channel:
    left = [(-2.0, 0.0), (7.0, -1.0), (17.0, 34.0), (27.0, 12.0), (37.0, 10.0)]
    right = [(2.0, 0.0), (13.0, 1.0), (23.0, 26.0), (33.0, 8.0), (43.0, 10.0)]
    types = [(0, 0), (FREE, FREE), (ALIGNED, FREE), (FREE, FREE), (0, 0)]
    lt, rt = zip(*types, strict=True)
    return Channel.make(TIMES, VALUES, [BEZIER] * 5, handle_rows(left, right, lt, rt, TIMES, VALUES))


def test_control_points_are_the_papers_and_become_auto_clamped_keys() -> None:
    channel = _channel()
    plain = Channel.make(TIMES, VALUES)
    ones = np.ones(1)
    emph, sites = emphasize_packed(PackedCurves.from_channels([channel]), 0.5 * ones, 0.6 * ones,
                                   ones > 0, ones > 0, ones > 0)
    emph_plain, sites_plain = emphasize_packed(PackedCurves.from_channels([plain]), 0.5 * ones, 0.6 * ones,
                                               ones > 0, ones > 0, ones > 0)
    # Equations 1-6 do not read the interpolation: the same sites and the same key lists.
    np.testing.assert_array_equal(sites.time, sites_plain.time)
    np.testing.assert_array_equal(sites.angle, sites_plain.angle)
    np.testing.assert_array_equal(emph.times, emph_plain.times)
    np.testing.assert_array_equal(emph.values, emph_plain.values)
    assert emph.modes is not None and emph.handles is not None
    assert np.all(emph.modes == BEZIER)  # a point takes its interval's mode
    own = np.isin(emph.times, TIMES)
    np.testing.assert_array_equal(emph.handles[own], channel.handles)  # relative: a turned key's move along
    assert not emph.handles[~own].any()  # the control points: auto-clamped
    assert (~own).sum() == 2
    # The emphasised curve runs through every key and control point.
    result = emphasize(Motion(_skeleton(), {("arm", "x"): channel},
                              settings=EmphasisSettings(t_rate=0.5, a_rate=0.6)))
    emphasised = result.channel("arm", "x").emphasised
    np.testing.assert_array_equal(emphasised.evaluate(emph.times), emph.values)
    turned = emphasised.handle_points()[np.searchsorted(emphasised.times, 20.0)]
    turn = next(s for s in result.sites if s.kind == "turn")
    np.testing.assert_allclose(turned[3] - turn.angle, 26.0 - 30.0)  # the free right handle moved with it


def _skeleton() -> Skeleton:
    return Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5))])


def test_sampling_a_bezier_motion_one_frame_equals_the_batch() -> None:
    motion = Motion(_skeleton(), {("arm", "x"): _channel()},
                    settings=EmphasisSettings(t_rate=0.5, a_rate=0.6))
    result = emphasize(motion)
    frames = np.arange(-2.0, 44.0, 0.5)
    batch = sample(result, frames)
    for j in (0, 9, 27, 41, 60, 88):
        one = sample(result, frames[j:j + 1])
        np.testing.assert_array_equal(one.emphasised[0], batch.emphasised[j])
        np.testing.assert_array_equal(one.original[0], batch.original[j])
    np.testing.assert_allclose(batch.original[:, 0, 0], _channel().evaluate(frames), rtol=0, atol=1e-12)


def test_rates_zero_leave_a_bezier_curve_as_it_is() -> None:
    motion = Motion(_skeleton(), {("arm", "x"): _channel()},
                    settings=EmphasisSettings(t_rate=0.0, a_rate=0.0))
    result = emphasize(motion)
    q = np.linspace(-1.0, 41.0, 211)
    np.testing.assert_array_equal(result.channel("arm", "x").emphasised.evaluate(q), _channel().evaluate(q))
