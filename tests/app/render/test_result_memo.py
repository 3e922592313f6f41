"""ResultMemo (values kept per emphasis result, weakly) and the follow camera's root path
kept through it: never another result's values."""

from __future__ import annotations

import gc

import numpy as np

from app.render.follow import RootFollower, root_path
from app.render.result_memo import ResultMemo
from engine.demos import load_demo
from engine.method.emphasis import EmphasisResult, emphasize


def test_a_value_is_made_once_per_result_and_never_given_to_another() -> None:
    memo: ResultMemo[int] = ResultMemo(2)
    a, b = emphasize(load_demo("punch")), emphasize(load_demo("punch"))
    calls: list[EmphasisResult] = []

    def make(result: EmphasisResult) -> int:
        calls.append(result)
        return len(calls)

    assert memo.get(a, make) == 1 and memo.get(a, make) == 1
    assert memo.get(b, make) == 2  # an equal motion's result is another result
    assert calls == [a, b]
    c = emphasize(load_demo("punch"))
    memo.get(c, make)
    assert memo.held() == [c, b]  # the oldest goes
    assert memo.get(a, make) == 4


def test_a_result_that_is_gone_is_not_kept() -> None:
    memo: ResultMemo[int] = ResultMemo(2)
    result = emphasize(load_demo("punch"))
    memo.get(result, lambda _r: 1)
    del result
    gc.collect()
    assert memo.held() == [None]


def test_the_root_path_follows_the_edit() -> None:
    from dataclasses import replace

    from engine.model.curves import Channel

    motion = load_demo("jump")  # the waist's height is keyed: a root translation
    assert motion.translations
    first = emphasize(motion)
    moved = replace(motion, translations={
        key: Channel(channel.times, channel.values + 5.0) for key, channel in motion.translations.items()})
    second = emphasize(moved)
    frames, path = root_path(first)
    frames2, path2 = root_path(second)
    np.testing.assert_array_equal(frames, frames2)
    np.testing.assert_array_equal(path2, root_path(emphasize(moved))[1])
    follower = RootFollower()
    np.testing.assert_array_equal(follower.path(second)[1], path2)
    np.testing.assert_array_equal(follower.path(first)[1], path)
    assert root_path(first) is root_path(first)
