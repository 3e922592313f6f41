"""engine.edits.transform: grab, scale and rotate of selected keys, pivots, limits, snapping,
typed numbers and the normalised view's mapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.edits.drag import DragSession
from engine.edits.transform import (
    Normalization,
    TransformSession,
    constrained,
    grab_keys,
    normalization,
    normalized_drag,
    parse_typed,
    precise,
    rotate_about,
    rotation_angle,
    scale_about,
    scale_factor,
    snapped,
    typed_amount,
)
from engine.errors import EditError
from engine.model.bezier import ALIGNED, FREE, LEFT_DT, LEFT_DV, LEFT_TYPE, RIGHT_DT, RIGHT_DV, RIGHT_TYPE
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Motion

W, AX, AZ = ("waist", "x"), ("arm", "x"), ("arm", "z")


def test_grab_moves_exactly_and_stops_before_the_neighbours(motion: Motion) -> None:
    done = grab_keys(motion, {(W, 1)}, 10.0, 2.5)
    assert done.motion.rotations[W].times.tolist() == [0.0, 26.0, 32.0]
    assert done.motion.rotations[W].values.tolist() == [0.0, -7.5, 0.0]
    assert done.amount == (10.0, 2.5) and done.count == 1 and done.selection == {(W, 1)}
    far = grab_keys(motion, {(W, 1)}, 100.0, 0.0)
    assert far.motion.rotations[W].times[1] == pytest.approx(31.99)
    assert "stop before" in far.note
    session = TransformSession.start(motion, {(W, 1)})
    assert session.grab(100.0, 0.0, snap_time=True).motion.rotations[W].times[1] == 31.0
    assert motion.rotations[W].times.tolist() == [0.0, 16.0, 32.0]  # input untouched
    assert session.grab(0.0, 0.0).motion is motion


def test_scale_about_the_bounding_box_the_cursor_and_typed_factors(motion: Motion) -> None:
    keys = {(AX, 1), (AX, 2)}  # frames 8 and 16, values 20 and 20
    done = scale_about(motion, keys, 1.0, 1.5)  # S Y 1.5: values about their centre (20): no change
    assert done.motion.rotations[AX].values.tolist() == [0.0, 20.0, 20.0, 5.0]
    time = scale_about(motion, keys, 0.5, 1.0)  # about frame 12
    assert time.motion.rotations[AX].times.tolist() == [0.0, 10.0, 14.0, 24.0]
    cursor = scale_about(motion, {(W, 1)}, 1.0, 1.5, pivot="cursor", cursor=(0.0, 0.0))
    assert cursor.motion.rotations[W].values[1] == -15.0
    both = scale_about(motion, {(W, 1), (W, 2)}, 0.5, 2.0, pivot="cursor", cursor=(0.0, 0.0))
    assert both.motion.rotations[W].times.tolist() == [0.0, 8.0, 16.0]
    assert both.motion.rotations[W].values.tolist() == [0.0, -20.0, 0.0]


def test_a_scale_that_would_pass_a_neighbour_goes_as_far_as_it_can(motion: Motion) -> None:
    done = scale_about(motion, {(W, 1)}, 1.0, 1.0)
    assert done.motion is motion and done.count == 0
    far = scale_about(motion, {(W, 1)}, 3.0, 1.0, pivot="cursor", cursor=(0.0, 0.0))
    assert "stop before" in far.note
    times = far.motion.rotations[W].times
    assert 31.9 < times[1] < 32.0 and far.amount[0] == pytest.approx(times[1] / 16.0)
    free = scale_about(motion, {(W, 1), (W, 2)}, 3.0, 1.0, pivot="cursor", cursor=(0.0, 0.0))
    assert free.motion.rotations[W].times.tolist() == [0.0, 48.0, 96.0] and free.note == ""
    negative = scale_about(motion, {(AX, 1), (AX, 2)}, -1.0, 1.0)
    assert np.all(np.diff(negative.motion.rotations[AX].times) > 0.0) and "above 0" in negative.note


def test_rotation_turns_keys_counter_clockwise_about_the_pivot(motion: Motion) -> None:
    # waist key 1 at (16, -10), pivot the cursor at (16, 0): a quarter turn puts it at (26, 0).
    done = rotate_about(motion, {(W, 1)}, 90.0, pivot="cursor", cursor=(16.0, 0.0))
    assert done.motion.rotations[W].times[1] == pytest.approx(26.0)
    assert done.motion.rotations[W].values[1] == pytest.approx(0.0, abs=1e-12)
    # Aspect 2: two value units are as long as a frame; the same quarter turn: (21, 0).
    aspect = rotate_about(motion, {(W, 1)}, 90.0, aspect=2.0, pivot="cursor", cursor=(16.0, 0.0))
    assert aspect.motion.rotations[W].times[1] == pytest.approx(21.0)
    blocked = rotate_about(motion, {(W, 1)}, 90.0, pivot="cursor", cursor=(16.0, 20.0))
    assert "stop before" in blocked.note and blocked.motion.rotations[W].times[1] < 32.0


def _bezier(motion: Motion) -> Motion:
    rows = np.zeros((3, 6))
    rows[1] = [-4.0, 0.0, 4.0, 0.0, FREE, FREE]
    channel = Channel.make([0, 16, 32], [0, -10, 0], [BEZIER] * 3, rows)
    return motion.with_channel("waist", "x", channel)


def test_individual_centres_turn_and_scale_handles_only(motion: Motion) -> None:
    bezier = _bezier(motion)
    turned = rotate_about(bezier, {(W, 1)}, 90.0, pivot="individual")
    channel = turned.motion.rotations[W]
    assert channel.times.tolist() == [0.0, 16.0, 32.0] and channel.values.tolist() == [0.0, -10.0, 0.0]
    # The right handle (4, 0) turned a quarter is (0, 4): its time is clamped to the key's side.
    assert channel.handles is not None
    assert channel.handles[1, RIGHT_DV] == pytest.approx(4.0)
    assert channel.handles[1, RIGHT_DT] == pytest.approx(0.0, abs=1e-12)
    scaled = scale_about(bezier, {(W, 1)}, 2.0, 1.0, pivot="individual").motion.rotations[W]
    assert scaled.handles is not None
    assert scaled.handles[1, RIGHT_DT] == 8.0 and scaled.handles[1, LEFT_DT] == -8.0
    # An automatic handle becomes aligned at its shape when transformed individually.
    auto = Channel.make([0, 16, 32], [0, -10, 0], [BEZIER] * 3)
    made = scale_about(motion.with_channel("waist", "x", auto), {(W, 1)}, 1.0, 2.0, pivot="individual")
    rows = made.motion.rotations[W].handles
    assert rows is not None and rows[1, LEFT_TYPE] == ALIGNED and rows[1, RIGHT_TYPE] == ALIGNED
    assert rows[1, LEFT_DV] == 0.0 and rows[1, RIGHT_DT] > 0.0  # a flat auto-clamped extreme


def test_normalised_view_maps_each_channel_through_its_own_range(motion: Motion) -> None:
    norm = Normalization({W: (-5.0, 5.0), AX: (10.0, 10.0)})
    assert norm.to_shown(W, -10.0) == -1.0 and norm.to_real(AX, 0.5) == 15.0
    assert norm.to_real(AZ, 3.0) == 3.0  # no scale: as it is
    done = grab_keys(motion, {(W, 1), (AX, 1)}, 0.0, 0.1, normalization=norm)
    assert done.motion.rotations[W].values[1] == pytest.approx(-9.5)
    assert done.motion.rotations[AX].values[1] == pytest.approx(21.0)
    scaled = scale_about(motion, {(W, 1)}, 1.0, 0.5, pivot="cursor", cursor=(0.0, 0.0), normalization=norm)
    assert scaled.motion.rotations[W].values[1] == pytest.approx(-7.5)  # shown -1 -> -0.5
    session = DragSession.start(motion, {(W, 1), (AX, 1)}, (W, 1))
    dragged = normalized_drag(session, norm, 0.2, 0.2)
    assert dragged.rotations[W].values[1] == pytest.approx(-9.0) and dragged.rotations[AX].values[1] == 22.0
    assert dragged.rotations[W].times[1] == 16.0  # the grabbed key's time snaps to a whole frame
    assert normalization(np.full(3, 2.0), np.full(3, 2.0)) == (2.0, 1.0)
    assert normalization(np.array([0.0, 2.0]), np.array([-2.0, 1.0])) == (0.0, 2.0)


def test_mouse_amounts_constraints_snapping_and_typed_numbers() -> None:
    assert scale_factor((0.0, 0.0), (10.0, 0.0), (0.0, 20.0)) == 2.0
    assert scale_factor((0.0, 0.0), (0.0, 0.0), (5.0, 5.0)) == 1.0
    assert rotation_angle((0.0, 0.0), (10.0, 0.0), (0.0, -10.0)) == pytest.approx(90.0)  # up on screen
    assert rotation_angle((0.0, 0.0), (10.0, 0.0), (0.0, 10.0)) == pytest.approx(-90.0)
    assert precise((100.0, 100.0), (200.0, 200.0), (210.0, 180.0), slow=True) == (101.0, 98.0)
    assert precise((100.0, 100.0), (200.0, 200.0), (210.0, 180.0), slow=False) == (110.0, 80.0)
    assert constrained("grab", "time", (3.0, 4.0)) == (3.0, 0.0)
    assert constrained("scale", "value", (3.0, 4.0)) == (1.0, 4.0)
    assert snapped("grab", (2.4, -1.6)) == (2.0, -2.0)
    assert snapped("scale", (1.234, 0.96)) == (pytest.approx(1.2), pytest.approx(1.0))
    assert snapped("rotate", (47.0, 0.0)) == (45.0, 0.0)
    assert typed_amount("grab", "time", 10.0) == (10.0, 0.0)
    assert typed_amount("grab", "value", -2.5) == (0.0, -2.5)
    assert typed_amount("grab", "both", 3.0) == (3.0, 0.0)
    assert typed_amount("scale", "value", 1.5) == (1.0, 1.5)
    assert typed_amount("scale", "both", 2.0) == (2.0, 2.0)
    assert typed_amount("rotate", "both", 30.0) == (30.0, 0.0)
    assert parse_typed("-1.5") == -1.5 and parse_typed("10") == 10.0 and parse_typed("1.") == 1.0
    assert parse_typed("") is None and parse_typed("-") is None and parse_typed(".") is None
    assert parse_typed("inf") is None and math.isnan(float("nan"))


def test_bad_input_is_refused(motion: Motion) -> None:
    with pytest.raises(EditError, match="no keys"):
        TransformSession.start(motion, set())
    with pytest.raises(EditError, match="unknown pivot"):
        TransformSession.start(motion, {(W, 1)}, pivot="median")  # type: ignore[arg-type]
    session = TransformSession.start(motion, {(W, 1)})
    with pytest.raises(EditError, match="finite"):
        session.scale(float("nan"), 1.0)
    with pytest.raises(EditError, match="aspect"):
        session.rotate(10.0, aspect=0.0)
    with pytest.raises(EditError, match="unknown transform"):
        session.at("shear", (1.0, 1.0))  # type: ignore[arg-type]
    assert session.at("grab", (2.0, 0.0)).motion.rotations[W].times[1] == 18.0


# The fixture's motion is immutable: sharing it between drawn examples is safe.
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mode=st.sampled_from(["grab", "scale", "rotate"]),
       pivot=st.sampled_from(["bounding_box", "cursor", "individual"]),
       a=st.floats(-50.0, 50.0), b=st.floats(-50.0, 50.0),
       chosen=st.sets(st.sampled_from([(W, 0), (W, 1), (W, 2), (AX, 1), (AX, 2), (AZ, 0)]), min_size=1))
def test_any_transform_keeps_keys_in_order_and_leaves_the_rest(motion: Motion, mode, pivot, a, b,  # type: ignore[no-untyped-def]
                                                               chosen) -> None:
    session = TransformSession.start(_bezier(motion), chosen, pivot, cursor=(8.0, 3.0))
    done = session.at(mode, (a, b), aspect=0.7)
    for key, channel in done.motion.rotations.items():
        assert np.all(np.diff(channel.times) > 0.0)
        before = session.base.rotations[key]
        fixed = [i for i in range(len(before)) if (key, i) not in chosen]
        assert channel.times[fixed].tolist() == before.times[fixed].tolist()
        assert channel.values[fixed].tolist() == before.values[fixed].tolist()
    if pivot == "individual" and mode != "grab":
        for key, channel in done.motion.rotations.items():
            assert channel.times.tolist() == session.base.rotations[key].times.tolist()
