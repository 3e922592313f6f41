"""Several Bézier handles dragged at once (engine.edits.handle_group) against Blender's own
handle recalculation (``bpy``, in ``.venv-blender``).

For random Bézier keys with random handle types, a random set of handles (one or both sides of
a few keys, the keys themselves not selected) is moved by one offset. The engine's
:class:`~engine.edits.handle_group.HandlesDrag` gives the moved channel; Blender gets the same
drag as its transform leaves it before recalculating: each dragged key's types converted by
Blender's rule for a partly selected key (``BKE_nurb_bezt_handle_test``: its automatic sides
become aligned; a vector side whose handle is selected while its key is not becomes free),
the selected handles moved by the offset, the selection flags set (left handle, right handle,
not the key), then ``fcurve.update()`` (``BKE_fcurve_handles_recalc``: automatic and vector
handles recomputed, aligned pairs made colinear in Blender's order, the unselected side
following the selected one, the right one following when both are). Every key's handles then
agree to 1e-6 of the magnitudes float32 rounds (``tests.blender.test_bezier.tolerances``).
"""

from __future__ import annotations

from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from engine.edits.handle_group import HandlesDrag  # noqa: E402
from engine.model.bezier import HANDLE_TYPES  # noqa: E402
from engine.model.curves import BEZIER, Channel  # noqa: E402
from engine.model.motion import Motion  # noqa: E402
from engine.model.skeleton import Segment, Skeleton, SkeletonObject  # noqa: E402
from tests.blender.test_bezier import (  # noqa: E402
    _BLENDER_TYPES,
    _points,
    blender_curve,
    engine_channel,
    random_keys,
    tolerances,
)

KEY = ("waist", "x")


def _motion(channel: Channel) -> Motion:
    skeleton = Skeleton.build([SkeletonObject("waist", None, (0, 0, 0), Segment(1.0))])
    return Motion(skeleton, {KEY: channel})


def _partly_selected_types(left: str, right: str, left_selected: bool,
                           right_selected: bool) -> tuple[str, str]:
    """Blender's ``BKE_nurb_bezt_handle_test`` for a key not selected, with these handles selected
    (at least one): automatic sides become aligned; a vector side becomes free when its handle's
    selection differs from the key's (not selected)."""
    def converted(kind: str, selected: bool) -> str:
        if kind in ("AUTO", "AUTO_CLAMPED"):
            return "ALIGNED"
        if kind == "VECTOR" and selected:
            return "FREE"
        return kind

    return converted(left, left_selected), converted(right, right_selected)


def _dragged_in_blender(fc: Any, sides: dict[int, set[str]], dt: float, dv: float) -> Any:
    points = _points(fc)
    for i, kp in enumerate(fc.keyframe_points):
        kp.select_control_point = False
        kp.select_left_handle = kp.select_right_handle = False
        if i not in sides:
            continue
        on = sides[i]
        kp.handle_left_type, kp.handle_right_type = _partly_selected_types(
            kp.handle_left_type, kp.handle_right_type, "left" in on, "right" in on)
        if "left" in on:
            kp.handle_left = (points[i, 0] + dt, points[i, 1] + dv)
        if "right" in on:
            kp.handle_right = (points[i, 2] + dt, points[i, 3] + dv)
        kp.select_left_handle, kp.select_right_handle = "left" in on, "right" in on
    fc.update()
    return _points(fc)


@pytest.mark.parametrize("seed", range(150))
def test_a_multi_handle_drag_matches_blenders_recalculation(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    n = int(rng.integers(3, 9))
    scale = float(rng.choice([10.0, 90.0]))
    times, values, _modes, types, left, right = random_keys(rng, n, scale)
    modes = np.full(n, BEZIER)
    fc = blender_curve(times, values, modes, types, left, right)
    channel = engine_channel(times, values, modes, types, left, right)
    # The same curve before the drag (what test_bezier checks), so the drag starts alike.
    before = _points(fc)
    per_key, _ = tolerances(times, values, modes, before, np.array([float(times[0])]))
    np.testing.assert_allclose(channel.handle_points(), before, rtol=0, atol=float(per_key.max()) * 4)
    # A few keys, one side or both; an offset that keeps every handle's time on its own side.
    chosen = rng.choice(n, size=int(rng.integers(1, min(n, 4) + 1)), replace=False)
    sides: dict[int, set[str]] = {}
    for i in chosen.tolist():
        pick = int(rng.integers(0, 3))
        sides[i] = {"left"} if pick == 0 else {"right"} if pick == 1 else {"left", "right"}
    gaps = np.diff(times)
    dt = float(rng.uniform(-0.1, 0.1) * gaps.min())
    dv = float(rng.uniform(-0.3, 0.3) * scale)
    motion = _motion(channel)
    handles = [((KEY, i), side) for i, on in sides.items() for side in sorted(on)]
    drag = HandlesDrag.start(motion, handles)
    ours = drag.moved(dt, dv).rotations[KEY].handle_points()
    theirs = _dragged_in_blender(fc, sides, dt, dv)
    per_key, _ = tolerances(times, values, modes, theirs, np.array([float(times[0])]))
    kinds = [(HANDLE_TYPES[int(a)], HANDLE_TYPES[int(b)]) for a, b in types]
    for i in range(n):
        np.testing.assert_allclose(ours[i], theirs[i], rtol=0, atol=float(per_key[i]) * 4,
                                   err_msg=f"key {i} types {kinds[i]} dragged {sorted(sides.get(i, ()))}")
    assert set(_BLENDER_TYPES) == set(HANDLE_TYPES)
