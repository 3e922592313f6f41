"""engine.edits.snapping: keys to the current frame, the nearest frame or second and the cursor
value, flatten handles, the selection's mean (Ctrl+G) and a drag's value snap."""

from __future__ import annotations

import numpy as np
import pytest

from engine.edits.snapping import (
    flatten_handles,
    keys_to_frame,
    keys_to_nearest,
    keys_to_value,
    selection_mean,
    snapped_drag_value,
)
from engine.errors import EditError
from engine.model.bezier import ALIGNED, FREE, LEFT_DV, LEFT_TYPE, RIGHT_DT, RIGHT_DV, RIGHT_TYPE
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Motion

W, AX, AZ = ("waist", "x"), ("arm", "x"), ("arm", "z")


def test_selection_to_the_current_frame_one_key_per_channel(motion: Motion) -> None:
    done = keys_to_frame(motion, {(W, 1), (AZ, 0)}, 10.0)
    assert done.motion.rotations[W].times.tolist() == [0.0, 10.0, 32.0]
    assert done.motion.rotations[AZ].times.tolist() == [10.0, 16.0]
    assert done.count == 2 and done.note == ""
    blocked = keys_to_frame(motion, {(W, 1), (AX, 1), (AX, 2)}, 40.0)
    assert blocked.motion.rotations[W] is motion.rotations[W]  # past its neighbour at 32
    assert "waist.x" in blocked.note and "arm.x" in blocked.note and blocked.count == 0


def test_selection_to_the_nearest_frame_and_second(motion: Motion) -> None:
    moved = keys_to_frame(motion, {(W, 1)}, 16.4).motion
    done = keys_to_nearest(moved, {(W, 1)})
    assert done.motion.rotations[W].times.tolist() == [0.0, 16.0, 32.0] and done.count == 1
    second = keys_to_nearest(motion, {(W, 1)}, step=24.0)
    assert second.motion.rotations[W].times.tolist() == [0.0, 24.0, 32.0]
    clash = keys_to_nearest(motion, {(AX, 1)}, step=24.0)  # 8 -> 0: the first key's frame
    assert clash.motion is motion and "arm.x" in clash.note
    with pytest.raises(EditError, match="above 0"):
        keys_to_nearest(motion, {(W, 1)}, step=0.0)


def test_selection_to_the_cursor_value(motion: Motion) -> None:
    done = keys_to_value(motion, {(W, 1), (AX, 0)}, 5.0)
    assert done.motion.rotations[W].values.tolist() == [0.0, 5.0, 0.0]
    assert done.motion.rotations[AX].values[0] == 5.0 and done.count == 2
    mapped = keys_to_value(motion, {(W, 1)}, 0.5, values={W: -2.0})
    assert mapped.motion.rotations[W].values[1] == -2.0
    with pytest.raises(EditError):
        keys_to_value(motion, {(W, 1)}, float("inf"))


def test_flatten_handles_keeps_their_length_and_aligns_automatic_ones(motion: Motion) -> None:
    rows = np.zeros((3, 6))
    rows[2] = [-3.0, 2.0, 3.0, -2.0, FREE, FREE]
    bezier = motion.with_channel("waist", "x", Channel.make([0, 16, 32], [0, -10, 0], [BEZIER] * 3, rows))
    done = flatten_handles(bezier, {(W, 0), (W, 2)})
    handles = done.motion.rotations[W].handles
    assert handles is not None and done.count == 2
    assert handles[2].tolist() == [-3.0, 0.0, 3.0, 0.0, FREE, FREE]
    assert handles[0, LEFT_TYPE] == ALIGNED and handles[0, RIGHT_TYPE] == ALIGNED
    assert handles[0, LEFT_DV] == 0.0 and handles[0, RIGHT_DV] == 0.0 and handles[0, RIGHT_DT] > 0.0
    again = flatten_handles(done.motion, {(W, 2)})
    assert again.motion is done.motion and "flat already" in again.note


def test_the_selection_mean_and_a_drag_value_snap(motion: Motion) -> None:
    assert selection_mean(motion, {(W, 1), (AX, 1)}) == (12.0, 5.0)
    with pytest.raises(EditError, match="no keys"):
        selection_mean(motion, set())
    assert snapped_drag_value(-10.0, 2.4, 1.0) == 2.0
    assert snapped_drag_value(0.3, 1.0, 5.0) == -0.3
