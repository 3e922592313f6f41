"""engine.edits.handle_group: several Bézier handles dragged by one offset, on hand-checked
cases (and one handle exactly as engine.edits.handles.HandleDrag)."""

from __future__ import annotations

import numpy as np
import pytest

from engine.edits.handle_group import HandlesDrag, handles_in_box, select_handles
from engine.edits.handles import HandleDrag, set_handle_type
from engine.errors import EditError
from engine.model.bezier import ALIGNED, FREE, LEFT_TYPE, RIGHT_TYPE, VECTOR
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Motion
from engine.model.skeleton import Segment, Skeleton, SkeletonObject

ARM = ("arm", "x")
LEG = ("leg", "x")


def _motion() -> Motion:
    sk = Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5)),
                         SkeletonObject("leg", None, (0.0, 1.0, 0.0), Segment(0.5))])
    arm = Channel.make([0.0, 10.0, 20.0, 30.0], [0.0, 30.0, 10.0, 20.0], [BEZIER] * 4)
    leg = Channel.make([0.0, 12.0, 24.0], [5.0, -5.0, 15.0], [BEZIER] * 3)
    return Motion(sk, {ARM: arm, LEG: leg})


def _offset(motion: Motion, key: tuple[str, str], index: int, side: str) -> np.ndarray:
    channel = motion.rotations[key]
    points = channel.handle_points()[index]
    at = 0 if side == "left" else 2
    return points[at:at + 2] - [channel.times[index], channel.values[index]]


def test_one_handle_is_exactly_a_single_handle_drag() -> None:
    motion = _motion()
    for side in ("left", "right"):
        one = HandlesDrag.start(motion, [((ARM, 1), side)])
        single = HandleDrag.start(motion, (ARM, 1), side)  # type: ignore[arg-type]
        assert one.start_point() == single.start_point()
        for dt, dv in ((0.0, 0.0), (1.5, -3.0), (-40.0, 7.0), (40.0, 2.0)):
            a = one.moved(dt, dv).rotations[ARM]
            b = single.moved(dt, dv).rotations[ARM]
            np.testing.assert_array_equal(a.handle_rows(), b.handle_rows())


def test_every_selected_handle_moves_by_the_same_offset_on_several_channels() -> None:
    motion = set_handle_type(_motion(), {(ARM, 1), (ARM, 2), (LEG, 1)}, "free").motion
    handles = [((ARM, 1), "right"), ((ARM, 2), "left"), ((LEG, 1), "right")]
    drag = HandlesDrag.start(motion, handles, ((ARM, 2), "left"))
    before = {h: _offset(motion, h[0][0], h[0][1], h[1]) for h in handles}
    moved = drag.moved(0.5, 4.0)
    for (key, index), side in handles:
        np.testing.assert_allclose(_offset(moved, key, index, side),
                                   before[((key, index), side)] + [0.5, 4.0], atol=1e-12)
    # The sides not dragged stay (free), the keys stay, the input is not modified.
    np.testing.assert_allclose(_offset(moved, ARM, 1, "left"), _offset(motion, ARM, 1, "left"))
    np.testing.assert_array_equal(moved.rotations[ARM].values, motion.rotations[ARM].values)
    assert drag.moved(0.0, 0.0) is motion
    assert drag.keys == {(ARM, 1), (ARM, 2), (LEG, 1)}
    assert drag.label() == "Move 3 handles"


def test_auto_clamped_handles_become_aligned_and_the_other_side_stays_colinear() -> None:
    motion = _motion()  # auto-clamped everywhere
    drag = HandlesDrag.start(motion, [((ARM, 1), "right"), ((LEG, 1), "left")])
    moved = drag.moved(0.0, 3.0)
    for key, i, own in ((ARM, 1, "right"), (LEG, 1, "left")):
        rows = moved.rotations[key].handle_rows()
        assert rows[i, LEFT_TYPE] == ALIGNED and rows[i, RIGHT_TYPE] == ALIGNED
        other = "left" if own == "right" else "right"
        a, b = _offset(moved, key, i, own), _offset(moved, key, i, other)
        assert a[0] * b[1] - a[1] * b[0] == pytest.approx(0.0, abs=1e-9)  # colinear
        assert np.dot(a, b) < 0  # on opposite sides
        # The other keeps its length (the drawn auto-clamped one).
        np.testing.assert_allclose(np.hypot(*b), np.hypot(*_offset(motion, key, i, other)))
        # The dragged one moved by the offset.
        np.testing.assert_allclose(a, _offset(motion, key, i, own) + [0.0, 3.0], atol=1e-12)


def test_both_sides_of_one_key_move_and_the_right_follows_the_left_when_aligned() -> None:
    motion = _motion()
    drag = HandlesDrag.start(motion, [((ARM, 1), "left"), ((ARM, 1), "right")])
    moved = drag.moved(1.0, 2.0)
    rows = moved.rotations[ARM].handle_rows()
    assert rows[1, LEFT_TYPE] == ALIGNED and rows[1, RIGHT_TYPE] == ALIGNED
    left0, right0 = _offset(motion, ARM, 1, "left"), _offset(motion, ARM, 1, "right")
    left = _offset(moved, ARM, 1, "left")
    np.testing.assert_allclose(left, left0 + [1.0, 2.0], atol=1e-12)
    right = _offset(moved, ARM, 1, "right")
    # The right one: its moved length, turned to line up with the left one.
    length = np.hypot(*(right0 + [1.0, 2.0]))
    np.testing.assert_allclose(right, -length * left / np.hypot(*left), atol=1e-9)
    # Free on both sides: each simply moves.
    free = set_handle_type(motion, {(ARM, 1)}, "free").motion
    moved = HandlesDrag.start(free, [((ARM, 1), "left"), ((ARM, 1), "right")]).moved(1.0, 2.0)
    np.testing.assert_allclose(_offset(moved, ARM, 1, "right"), right0 + [1.0, 2.0], atol=1e-12)


def test_vector_sides_dragged_become_free_and_times_stay_on_their_side() -> None:
    motion = set_handle_type(_motion(), {(ARM, 1)}, "vector").motion
    drag = HandlesDrag.start(motion, [((ARM, 1), "left"), ((ARM, 1), "right")])
    rows = drag.rows[ARM]
    assert rows[1, LEFT_TYPE] == FREE and rows[1, RIGHT_TYPE] == FREE
    moved = drag.moved(-50.0, 0.0)  # the right handle cannot pass its key
    assert _offset(moved, ARM, 1, "right")[0] == 0.0
    assert _offset(moved, ARM, 1, "left")[0] < 0.0
    one = HandlesDrag.start(motion, [((ARM, 1), "left")]).rows[ARM]
    assert one[1, LEFT_TYPE] == FREE and one[1, RIGHT_TYPE] == VECTOR


def test_bad_starts_are_refused() -> None:
    motion = _motion()
    with pytest.raises(EditError, match="no handles"):
        HandlesDrag.start(motion, [])
    with pytest.raises(EditError, match="'left' or 'right'"):
        HandlesDrag.start(motion, [((ARM, 1), "middle")])  # type: ignore[list-item]
    with pytest.raises(EditError, match="not among"):
        HandlesDrag.start(motion, [((ARM, 1), "left")], ((ARM, 2), "left"))


def test_handles_in_a_box_and_the_selection_modes() -> None:
    shown = [((ARM, 1), "left"), ((ARM, 1), "right"), ((LEG, 1), "left")]
    points = [[6.0, 30.0], [14.0, 30.0], [8.0, -5.0]]
    assert handles_in_box(shown, points, (15.0, 5.0), (25.0, 31.0)) == {shown[0], shown[1]}
    assert handles_in_box(shown, points, (8.0, 8.0), (-5.0, -5.0)) == {shown[2]}  # edges included
    assert handles_in_box([], np.zeros((0, 2)), (0.0, 1.0), (0.0, 1.0)) == frozenset()
    with pytest.raises(EditError, match="3 handles but 2"):
        handles_in_box(shown, points[:2], (0.0, 1.0), (0.0, 1.0))
    a, b, c = shown
    assert select_handles({a}, {b}, "replace") == {b}
    assert select_handles({a}, {b}, "add") == {a, b}
    assert select_handles({a, b}, {b, c}, "remove") == {a}
    assert select_handles({a, b}, {b, c}, "toggle") == {a, c}
    with pytest.raises(EditError, match="unknown selection mode"):
        select_handles({a}, {b}, "xor")


@pytest.mark.parametrize("controls", [False, True])
def test_several_channels_are_replaced_as_one_channel_at_a_time_would(controls: bool) -> None:
    # The changed channels go into one motion copy (engine.edits.channel_batch.with_rotations):
    # the same motion as replacing them one by one with Motion.with_channel (the rule before).
    from engine.model.site_controls import SiteControl

    motion = set_handle_type(_motion(), {(ARM, 1), (LEG, 1)}, "free").motion
    if controls:  # a site control follows its channel's keys through with_channel
        motion = motion.with_site_controls("arm", (SiteControl("x", "anticipation", 10.0, scale=1.5),))
    handles = [((ARM, 1), "right"), ((ARM, 2), "left"), ((LEG, 1), "left"), ((LEG, 2), "right")]
    drag = HandlesDrag.start(motion, handles)
    for dt, dv in ((0.5, 4.0), (-2.0, -1.0)):
        moved = drag.moved(dt, dv)
        expected = motion
        for key in (ARM, LEG):
            expected = expected.with_channel(key[0], key[1], moved.rotations[key])
        assert moved.rotations.keys() == expected.rotations.keys()
        for key, channel in expected.rotations.items():
            assert moved.rotations[key] == channel
            assert moved.rotations[key].handle_rows().tobytes() == channel.handle_rows().tobytes()
        assert dict(moved.site_controls) == dict(expected.site_controls)
        assert moved.settings == expected.settings and moved.skeleton is expected.skeleton
