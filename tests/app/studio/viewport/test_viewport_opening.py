"""A document opened from a file reaches the viewport over the event-loop turns after the
one that opened it (its scene, its camera, then its first frame): the window repaints in
between, the picture is the old document's until the new one is drawn whole, and input in
between finishes the opening first, then applies to the new document."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Qt

from app.render.camera import Camera
from app.render.poses import framing_frames, poses_at
from engine.demos import demo_path, load_demo
from engine.formats.motion_json import save_motion_json


def _opened(window, qtbot, path: Path) -> None:  # type: ignore[no-untyped-def]
    assert window.open_path(path, wait=True)
    assert window.viewport._opening  # the viewport's turns are still to come


def test_the_opened_document_is_framed_and_drawn_over_the_next_turns(  # type: ignore[no-untyped-def]
        window, qtbot, tmp_path: Path) -> None:
    viewport = window.viewport
    qtbot.waitUntil(lambda: viewport.paint_count > 0)
    old_skeleton = viewport.renderer.skeleton
    painted = viewport.paint_count
    _opened(window, qtbot, demo_path("punch"))
    assert viewport.renderer.skeleton is old_skeleton and viewport.paint_count == painted
    qtbot.waitUntil(lambda: not viewport._opening and viewport.paint_count > painted, timeout=10000)
    result = window.document.result()
    assert viewport.renderer.skeleton is result.motion.skeleton
    # The default camera frames the new motion, as a fresh framing of it does.
    points = viewport.renderer.bounds_points(*poses_at(result, framing_frames(result)))
    assert viewport.camera() == Camera.framing(points, aspect=viewport._panel_aspect())


def test_input_during_the_opening_applies_to_the_new_document(  # type: ignore[no-untyped-def]
        window, qtbot, tmp_path: Path) -> None:
    viewport = window.viewport
    viewport.setFocus()
    _opened(window, qtbot, demo_path("punch"))
    first = window.document.motion.frame_range()[0]
    assert window.playhead.frame == first
    qtbot.keyClick(viewport, Qt.Key.Key_Right)  # step one frame, before the viewport's turns
    assert window.playhead.frame == first + 1
    # The key finished the opening before it was delivered: the view it acted on is the new one.
    assert not viewport._opening
    assert viewport.renderer.skeleton is window.document.motion.skeleton
    painted = viewport.paint_count
    qtbot.waitUntil(lambda: not viewport._opening and viewport.paint_count > painted, timeout=10000)
    assert window.playhead.frame == first + 1  # the step was not lost
    assert viewport.renderer.skeleton is window.document.motion.skeleton
    # Undo and edits work on the new document.
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(a_rate=0.25)), "edit")
    window.document.undo_stack.undo()
    assert window.document.motion is motion


def test_two_opens_in_a_row_show_the_last(window, qtbot, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    viewport = window.viewport
    _opened(window, qtbot, demo_path("punch"))
    _opened(window, qtbot, demo_path("bow"))
    qtbot.waitUntil(lambda: not viewport._opening, timeout=10000)
    qtbot.waitUntil(lambda: viewport.renderer.skeleton is window.document.motion.skeleton, timeout=10000)
    assert window.document.motion == load_demo("bow")


def test_a_failed_open_leaves_the_viewport_as_it_was(window, qtbot, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    viewport = window.viewport
    qtbot.waitUntil(lambda: viewport.paint_count > 0)
    before, skeleton, camera = window.document.motion, viewport.renderer.skeleton, viewport.camera()
    broken = tmp_path / "broken.json"
    save_motion_json(load_demo("punch"), broken)
    broken.write_text(broken.read_text(encoding="utf-8")[:-40], encoding="utf-8")
    assert not window.open_path(broken, wait=True)
    assert window.errors and window.document.motion is before
    assert not viewport._opening
    assert viewport.renderer.skeleton is skeleton and viewport.camera() == camera


def test_a_click_elsewhere_finishes_the_opening_first(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    from tests.app.ui_events import mouse_press, mouse_release

    viewport = window.viewport
    _opened(window, qtbot, demo_path("punch"))
    plot = window.curve_editor.plot.viewport()
    centre = plot.rect().center()
    from PySide6.QtCore import QPointF

    mouse_press(plot, QPointF(centre))
    assert not viewport._opening  # finished before the click reached the curve editor
    mouse_release(plot, QPointF(centre))
    assert viewport.renderer.skeleton is window.document.motion.skeleton
