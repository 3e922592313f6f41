"""framing_poses: the viewport's framing poses, kept per result (made on a worker thread for
an opened file, found by the GUI thread); never another result's."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from app.render import poses as poses_module
from app.render.poses import FRAMING_MEMO_SIZE, framing_frames, framing_poses, poses_at
from engine.method.emphasis import EmphasisResult, emphasize


def _same(a: tuple[object, object], b: tuple[object, object]) -> None:
    for mine, fresh in zip(a, b, strict=True):
        for name in ("rotation", "joint", "far_end", "size"):
            np.testing.assert_array_equal(getattr(mine, name), getattr(fresh, name))


def test_framing_poses_are_poses_at_the_framing_frames(punch: EmphasisResult) -> None:
    _same(framing_poses(punch), poses_at(punch, framing_frames(punch)))
    assert framing_poses(punch) is framing_poses(punch)  # kept


def test_an_edited_motion_gets_its_own_framing_poses(punch: EmphasisResult) -> None:
    before = framing_poses(punch)
    motion = punch.motion
    edited = emphasize(motion.with_settings(motion.settings.updated(a_rate=motion.settings.a_rate + 0.5)))
    after = framing_poses(edited)
    _same(after, poses_at(edited, framing_frames(edited)))
    assert not np.array_equal(after[1].joint, before[1].joint)  # a stale memo would fail here
    _same(framing_poses(punch), poses_at(punch, framing_frames(punch)))


def test_the_memo_holds_a_few_results_and_no_dead_one(punch: EmphasisResult) -> None:
    results = [emphasize(punch.motion) for _ in range(FRAMING_MEMO_SIZE + 2)]
    for result in results:
        framing_poses(result)
    assert len(poses_module._framing_memo.held()) == FRAMING_MEMO_SIZE
    del results, result
    import gc

    gc.collect()
    assert all(r is None for r in poses_module._framing_memo.held())  # held weakly
    fresh = emphasize(punch.motion)
    _same(framing_poses(fresh), poses_at(fresh, framing_frames(fresh)))


def test_framing_poses_are_read_only(punch: EmphasisResult) -> None:
    left, _right = framing_poses(punch)
    with pytest.raises(ValueError):
        left.joint[0, 0, 0] = 1.0


def test_a_worker_thread_prepares_them_for_the_gui_thread(punch: EmphasisResult) -> None:
    result = emphasize(punch.motion)
    made: list[object] = []
    worker = threading.Thread(target=lambda: made.append(framing_poses(result)))
    worker.start()
    worker.join()
    assert framing_poses(result) is made[0]
