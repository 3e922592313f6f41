"""Picking the bone nearest a click, given the camera's matrix."""

from __future__ import annotations

import numpy as np

from engine.edits.picking import Panel, pick_object, pick_segment, project, segment_distances


def _ortho(scale: float = 1.0) -> np.ndarray:
    """A camera at z = +5 looking down -z; x, y in [-scale, scale] fill the panel (w = 5 - z... kept 1)."""
    m = np.eye(4) / scale
    m[3, 3] = 1.0
    m[2, 2] = 0.0
    return m


def _perspective() -> np.ndarray:
    # Eye at z = 5 looking down -z, 90 degrees field of view: clip w = 5 - z.
    view = np.eye(4)
    view[2, 3] = -5.0
    proj = np.zeros((4, 4))
    proj[0, 0] = proj[1, 1] = 1.0
    proj[2, 2], proj[2, 3], proj[3, 2] = -1.0, -0.2, -1.0
    return proj @ view


def test_project_and_distances() -> None:
    panel = Panel(100, 0, 200, 100, _ortho())
    xy, w, front = project(panel, np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-1.0, -1.0, 0.0]]))
    np.testing.assert_allclose(xy, [[200, 50], [300, 0], [100, 100]])
    assert front.all()
    d, t = segment_distances((5.0, 3.0), np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]]))
    np.testing.assert_allclose((d[0], t[0]), (3.0, 0.5))


def test_nearest_segment_within_the_radius() -> None:
    panel = Panel(0, 0, 200, 200, _ortho())
    starts = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.5, 0.5, 0.0]])
    ends = np.array([[0.0, 0.8, 0.0], [0.8, 0.0, 0.0], [0.5, 0.5, 0.0]])  # the last has no length
    assert pick_segment(panel, starts, ends, (102.0, 60.0)) == 0  # 2 px right of the vertical bone
    assert pick_segment(panel, starts, ends, (150.0, 103.0)) == 1
    assert pick_segment(panel, starts, ends, (150.0, 50.0)) is None  # on the point-like one only
    assert pick_segment(panel, starts, ends, (160.0, 160.0)) is None  # too far from both
    assert pick_segment(panel, starts, ends, (250.0, 100.0)) is None  # outside the panel


def test_crossing_segments_go_to_the_nearer_and_behind_is_skipped() -> None:
    panel = Panel(0, 0, 200, 200, _perspective())
    # Two bones crossing on screen at the centre: one at z = 1 (nearer the eye), one at z = -1.
    starts = np.array([[-0.5, 0.0, -1.0], [0.0, -0.5, 1.0]])
    ends = np.array([[0.5, 0.0, -1.0], [0.0, 0.5, 1.0]])
    assert pick_segment(panel, starts, ends, (100.0, 100.0)) == 1
    behind = np.array([[0.0, -0.5, 9.0]]), np.array([[0.0, 0.5, 9.0]])
    assert pick_segment(panel, *behind, (100.0, 100.0)) is None


def test_pick_object_chooses_the_panel() -> None:
    left, right = Panel(0, 0, 100, 100, _ortho()), Panel(100, 0, 100, 100, _ortho())
    bones_left = (np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]), np.array([[0.0, 0.5, 0.0], [0.5, 0.5, 0.0]]))
    bones_right = (np.array([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]]), np.array([[0.5, 0.5, 0.0], [0.0, 0.5, 0.0]]))
    names = ["spine", "arm"]
    assert pick_object([left, right], [bones_left, bones_right], names, (50.0, 40.0)) == "spine"
    assert pick_object([left, right], [bones_left, bones_right], names, (150.0, 40.0)) == "arm"
    assert pick_object([left, right], [bones_left, bones_right], names, (150.0, 90.0)) is None
    assert pick_object([left], [bones_left], names, (150.0, 40.0)) is None


def test_picked_selection() -> None:
    from engine.edits.picking import picked_selection

    assert picked_selection(("a", "b"), "c", False) == ("c",)
    assert picked_selection(("a", "b"), "c", True) == ("a", "b", "c")
    assert picked_selection(("a", "b"), "a", True) == ("b",)
