"""engine.edits.handles: handle types set on the selected keys (V) and a handle drag, on
hand-checked cases."""

from __future__ import annotations

import numpy as np
import pytest

from engine.edits.handles import HandleDrag, handle_types_of, set_handle_type, shows_handles
from engine.errors import EditError
from engine.model.bezier import (
    ALIGNED,
    AUTO,
    AUTO_CLAMPED,
    FREE,
    LEFT_TYPE,
    RIGHT_TYPE,
    VECTOR,
)
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Motion
from engine.model.skeleton import Segment, Skeleton, SkeletonObject

ARM = ("arm", "x")


def _motion(handles: np.ndarray | None = None) -> Motion:
    sk = Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5))])
    channel = Channel.make([0.0, 10.0, 20.0], [0.0, 30.0, 10.0], [BEZIER] * 3, handles)
    return Motion(sk, {ARM: channel})


def test_setting_free_keeps_the_drawn_handles_and_vector_recomputes() -> None:
    motion = _motion()
    channel = motion.rotations[ARM]
    drawn = channel.handle_points()
    result = set_handle_type(motion, {(ARM, 1)}, "free")
    assert result.count == 1 and "handles free" in result.note
    new = result.motion.rotations[ARM]
    assert new.handle_rows()[1, LEFT_TYPE] == FREE and new.handle_rows()[1, RIGHT_TYPE] == FREE
    np.testing.assert_allclose(new.handle_points(), drawn, atol=1e-12)  # nothing jumps
    q = np.linspace(0.0, 20.0, 41)
    np.testing.assert_allclose(new.evaluate(q), channel.evaluate(q), atol=1e-9)
    assert handle_types_of(result.motion, {(ARM, 1)}) == {"free"}
    # Vector: a third of the way to each neighbour.
    vector = set_handle_type(motion, {(ARM, 1)}, "vector").motion.rotations[ARM].handle_points()
    np.testing.assert_allclose(vector[1], [10 - 10 / 3, 30 - 10, 10 + 10 / 3, 30 - 20 / 3])
    again = set_handle_type(result.motion, {(ARM, 1)}, "free")
    assert again.motion is result.motion and again.count == 0
    assert motion.rotations[ARM].handles is None  # the input is not modified
    with pytest.raises(EditError):
        set_handle_type(motion, set(), "free")
    with pytest.raises(EditError):
        set_handle_type(motion, {(ARM, 1)}, "smooth")  # type: ignore[arg-type]


def test_a_type_on_a_pchip_key_is_stored_and_the_note_says_so() -> None:
    sk = Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5))])
    motion = Motion(sk, {ARM: Channel.make([0.0, 10.0], [0.0, 5.0])})
    result = set_handle_type(motion, {(ARM, 0)}, "vector")
    assert result.count == 1 and "Bézier keys only" in result.note
    assert not shows_handles(result.motion.rotations[ARM], 0)
    assert shows_handles(_motion().rotations[ARM], 2)  # the interval before it is Bézier


def test_dragging_an_auto_clamped_handle_makes_both_sides_aligned() -> None:
    motion = _motion()
    drag = HandleDrag.start(motion, (ARM, 1), "right")
    start = drag.start_point()
    # Key 1 (10, 30) is a maximum: auto-clamped handles are flat, 10 / 2.5614 long in time.
    assert start == pytest.approx((10 + 10 / 2.5614, 30.0))
    moved = drag.moved(0.0, 2.0)
    rows = moved.rotations[ARM].handle_rows()
    assert rows[1, LEFT_TYPE] == ALIGNED and rows[1, RIGHT_TYPE] == ALIGNED
    points = moved.rotations[ARM].handle_points()
    right = points[1, 2:] - [10.0, 30.0]
    left = points[1, :2] - [10.0, 30.0]
    np.testing.assert_allclose(right, [10 / 2.5614, 2.0])
    # The left handle turned to stay colinear, keeping its length.
    assert left[0] * right[1] - left[1] * right[0] == pytest.approx(0.0, abs=1e-12)
    assert np.hypot(*left) == pytest.approx(10 / 2.5614)
    assert motion.rotations[ARM].handles is None  # the start motion is never modified
    assert drag.moved(0.0, 0.0).rotations[ARM].handle_rows()[1, RIGHT_TYPE] == ALIGNED


def test_a_free_handle_moves_alone_and_keeps_its_side() -> None:
    motion = set_handle_type(_motion(), {(ARM, 1)}, "free").motion
    before = motion.rotations[ARM].handle_points()
    drag = HandleDrag.start(motion, (ARM, 1), "left")
    moved = drag.moved(3.0, -4.0).rotations[ARM].handle_points()
    np.testing.assert_allclose(moved[1, 2:], before[1, 2:])  # the right one stays
    np.testing.assert_allclose(moved[1, :2], before[1, :2] + [3.0, -4.0])
    # The time never crosses the key (weighted: the length is free otherwise).
    far = drag.moved(50.0, 0.0).rotations[ARM].handle_points()
    assert far[1, 0] == 10.0
    long = drag.moved(-30.0, 0.0).rotations[ARM]
    assert long.handle_points()[1, 0] == pytest.approx(before[1, 0] - 30.0)


def test_a_vector_handle_dragged_becomes_free_the_other_side_stays_vector() -> None:
    motion = set_handle_type(_motion(), {(ARM, 1)}, "vector").motion
    moved = HandleDrag.start(motion, (ARM, 1), "left").moved(0.0, 5.0)
    rows = moved.rotations[ARM].handle_rows()
    assert rows[1, LEFT_TYPE] == FREE and rows[1, RIGHT_TYPE] == VECTOR


def test_an_aligned_pair_keeps_the_opposite_colinear_either_side() -> None:
    motion = set_handle_type(_motion(), {(ARM, 1)}, "aligned").motion
    for side in ("left", "right"):
        moved = HandleDrag.start(motion, (ARM, 1), side).moved(-1.0 if side == "left" else 1.0, 3.0)
        p = moved.rotations[ARM].handle_points()[1]
        left, right = p[:2] - [10.0, 30.0], p[2:] - [10.0, 30.0]
        assert left[0] * right[1] - left[1] * right[0] == pytest.approx(0.0, abs=1e-9)
        assert left[0] < 0.0 < right[0]
    with pytest.raises(EditError):
        HandleDrag.start(motion, (ARM, 1), "up")  # type: ignore[arg-type]


def test_auto_types_set_back_recompute() -> None:
    free = set_handle_type(_motion(), {(ARM, 0), (ARM, 1)}, "free").motion
    moved = HandleDrag.start(free, (ARM, 1), "right").moved(0.0, 9.0)
    back = set_handle_type(moved, {(ARM, 0), (ARM, 1)}, "auto_clamped").motion
    assert back.rotations[ARM] == _motion().rotations[ARM]
    auto = set_handle_type(moved, {(ARM, 1)}, "auto").motion.rotations[ARM]
    assert auto.handle_rows()[1, LEFT_TYPE] == AUTO
    assert AUTO_CLAMPED == 0
