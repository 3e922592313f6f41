"""The studio with motion capture: the capture line, the offset layer in the curve editor,
the follow camera, the contact bars, planting commands, re-keying and the import dialog."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF
from PySide6.QtWidgets import QApplication

from app.render.follow import root_positions
from app.render.poses import poses_at
from engine.method.emphasis import sample
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.skeleton import Segment, Skeleton, SkeletonObject
from tests.app.capture_motion import WALK_PER_FRAME, captured_jump

CHEST_X = ("chest", "x")


@pytest.fixture
def capture_window(window):  # type: ignore[no-untyped-def]
    """The studio on the captured jump, the chest's curves shown."""
    window.document.replace(captured_jump(), None, "captured-jump")
    window.document.set_selection(["chest"])
    window.curve_editor.frame_all()
    QApplication.processEvents()
    return window


def test_the_capture_is_a_thin_faint_line_in_the_channel_colour(capture_window) -> None:  # type: ignore[no-untyped-def]
    editor = capture_window.curve_editor
    motion = capture_window.document.motion
    lines = editor.capture_lines
    assert lines.channels() == list(editor.items) and CHEST_X in lines.channels()
    frames, values = lines.line_data(CHEST_X)
    np.testing.assert_array_equal(frames, motion.capture.frames)
    np.testing.assert_array_equal(values, motion.capture.rotations[CHEST_X])
    pen, curve_pen = lines.pen(CHEST_X), editor.emphasised_curves.pen(CHEST_X)
    assert pen.color().getRgb()[:3] == curve_pen.color().getRgb()[:3]
    assert pen.color().alpha() < 160 and pen.widthF() <= 1.0
    assert lines.zValue() < editor.original_curves.zValue() < editor.key_handles.zValue()


def test_no_capture_line_on_a_keyframed_demo(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    window.document.set_selection(["chest"])
    QApplication.processEvents()
    assert editor.items and editor.capture_lines.channels() == []
    assert editor.capture_lines.boundingRect().isNull()


def test_the_curves_are_the_figures_angles_on_the_capture(capture_window) -> None:  # type: ignore[no-untyped-def]
    # Dashed: capture + I - B (the capture itself while the keys are unedited); solid:
    # capture + E - B, what sample() gives the figures; the site markers sit on it.
    editor = capture_window.curve_editor
    document = capture_window.document
    result = document.result()
    obj = document.motion.skeleton.index("chest")
    x, shown_original = editor.original_curves.curve_data(CHEST_X)
    _x, shown_emphasised = editor.emphasised_curves.curve_data(CHEST_X)
    s = sample(result, x)
    np.testing.assert_allclose(shown_original, s.original[:, obj, 0], atol=1e-9)
    np.testing.assert_allclose(shown_emphasised, s.emphasised[:, obj, 0], atol=1e-9)
    capture = np.interp(x, document.motion.capture.frames, document.motion.capture.rotations[CHEST_X])
    np.testing.assert_allclose(shown_original, capture, atol=1e-9)
    assert np.abs(shown_emphasised - capture).max() > 0.5, "the emphasis shows"
    markers = [p for p in editor.site_markers.points() if p.data()[0] == CHEST_X]
    assert markers
    for point in markers:
        on_curve = np.interp(point.pos().x(), x, shown_emphasised)
        assert point.pos().y() == pytest.approx(on_curve, abs=0.3)


def test_a_rate_step_does_not_redraw_the_capture_line(capture_window) -> None:  # type: ignore[no-untyped-def]
    editor = capture_window.curve_editor
    document = capture_window.document
    invalidated = []
    reset = editor.plot.resetCachedContent
    editor.plot.resetCachedContent = lambda: (invalidated.append(1), reset())  # type: ignore[method-assign]
    before = editor.emphasised_curves.curve_data(CHEST_X)[1].copy()
    document.begin_gesture()
    for rate in (0.6, 0.7, 0.9):
        document.preview(document.motion.with_settings(document.motion.settings.updated(a_rate=rate)))
        QApplication.processEvents()
    document.end_gesture("rate")
    QApplication.processEvents()
    assert not invalidated, "the static layer (capture line included) stays"
    assert not editor.capture_lines.show(document.motion.capture, list(editor.items))
    assert not np.array_equal(editor.emphasised_curves.curve_data(CHEST_X)[1], before)


def _target(window, frame: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    window.playhead.set_frame(frame)
    QApplication.processEvents()
    return np.array(window.viewport.camera().target)


def test_the_camera_follows_the_root_when_on_and_stays_when_off(capture_window) -> None:  # type: ignore[no-untyped-def]
    viewport = capture_window.viewport
    assert viewport.follow_root and capture_window.follow_action.isChecked(), "on for capture"
    # The root walks 0.05 a frame along +x; its moving average is the walk itself away from the ends.
    moved = _target(capture_window, 30.0) - _target(capture_window, 10.0)
    np.testing.assert_allclose(moved, [20 * WALK_PER_FRAME, 0.0, 0.0], atol=1e-9)
    # A camera the user orbits keeps following.
    viewport.set_camera(viewport.camera().orbited(25.0, 5.0))
    moved = _target(capture_window, 20.0) - _target(capture_window, 15.0)
    np.testing.assert_allclose(moved, [5 * WALK_PER_FRAME, 0.0, 0.0], atol=1e-9)
    capture_window.follow_action.trigger()  # View > Follow the root, off
    assert not viewport.follow_root
    here = _target(capture_window, 15.0)
    np.testing.assert_array_equal(_target(capture_window, 40.0), here)
    np.testing.assert_allclose(here, _target(capture_window, 15.0))


def test_following_frames_the_figure_not_the_whole_walk(capture_window) -> None:  # type: ignore[no-untyped-def]
    viewport = capture_window.viewport
    following = viewport.camera().distance
    viewport.set_follow_root(False)
    assert viewport.camera().distance > following, "a fixed camera must see the whole walk"
    assert viewport.grab_pixels().size


def test_the_follow_camera_is_off_for_keyframed_demos(window) -> None:  # type: ignore[no-untyped-def]
    assert not window.viewport.follow_root and not window.follow_action.isChecked()
    window.document.replace(captured_jump(), None, "captured-jump")
    assert window.viewport.follow_root and window.follow_action.isChecked()


def test_the_followed_root_is_the_figures_root_joint(capture_window) -> None:  # type: ignore[no-untyped-def]
    result = capture_window.document.result()
    frames = np.array([0.0, 7.0, 21.5, 44.0])
    left, right = poses_at(result, frames)
    np.testing.assert_allclose(root_positions(result, frames), left.joint[:, 0], atol=1e-12)
    np.testing.assert_allclose(root_positions(result, frames), right.joint[:, 0], atol=1e-12)


def test_contacts_are_drawn_per_effector_under_the_size_plot(capture_window) -> None:  # type: ignore[no-untyped-def]
    strip = capture_window.contact_strip
    assert strip.isVisible()
    assert strip.rows == {"foot_l": [(0.0, 10.0, "contact"), (30.0, 44.0, "contact")],
                          "foot_r": [(0.0, 12.0, "contact")]}
    bars = strip.bars["contact"].opts
    assert sorted(zip(bars["x0"], bars["x1"], strict=True)) == [(0.0, 10.0), (0.0, 12.0), (30.0, 44.0)]
    ticks = strip.plot.getAxis("left")._tickLevels[0]
    assert [name for _y, name in ticks] == ["foot_l", "foot_r"]
    # The strip shares the curve editor's time axis: a frame is at the same place on screen.
    for frame in (10.0, 30.0):
        xs = [view.mapToGlobal(view.mapFromScene(box.mapViewToScene(QPointF(frame, 0.0)))).x()
              for view, box in ((strip.plot, strip.plot.getViewBox()),
                                (capture_window.curve_editor.plot, capture_window.curve_editor.view_box))]
        assert xs[0] == pytest.approx(xs[1], abs=1.5)
    capture_window.capture_menu.set_limb_planted("foot_r", False)
    assert strip.rows["foot_r"] == [(0.0, 12.0, "off")]
    assert list(strip.bars["off"].opts["x0"]) == [0.0]


def test_no_contact_strip_without_contacts_or_holds(window) -> None:  # type: ignore[no-untyped-def]
    assert not window.contact_strip.isVisible() and window.contact_strip.rows == {}
    window.document.replace(captured_jump(contacts=False), None, "no-contacts")
    assert not window.contact_strip.isVisible()


def _one_step(window, command) -> None:  # type: ignore[no-untyped-def]
    """Run ``command``; check it made exactly one undo step, and that undo and redo work."""
    stack = window.document.undo_stack
    before, index = window.document.motion, stack.index()
    command()
    after = window.document.motion
    assert stack.index() == stack.count() == index + 1 and after is not before
    stack.undo()
    assert window.document.motion is before
    stack.redo()
    assert window.document.motion is after


def test_each_planting_command_is_one_undo_step(capture_window, monkeypatch: pytest.MonkeyPatch) -> None:  # type: ignore[no-untyped-def]
    from app.studio.menus import capture_menu
    from engine.model.planting import Hold

    window = capture_window
    commands = window.capture_menu
    document = window.document
    assert commands.plant_action.isChecked() and document.motion.plant_intervals()
    _one_step(window, commands.plant_action.trigger)  # Capture > Plant contacts, off
    assert not document.motion.planting.enabled and document.motion.plant_intervals() == {}
    assert not commands.plant_action.isChecked()
    assert set(window.contact_strip.rows) == {"foot_l", "foot_r"}
    assert all(kind == "off" for bars in window.contact_strip.rows.values() for _a, _b, kind in bars)
    document.undo_stack.undo()
    assert commands.plant_action.isChecked(), "the menu follows undo"

    commands.fill_limbs()
    limb_actions = {a.text(): a for a in commands.limbs_menu.actions()}
    assert set(limb_actions) == {"foot_l", "foot_r"} and limb_actions["foot_l"].isChecked()
    _one_step(window, limb_actions["foot_l"].trigger)
    assert document.motion.planting.off == {"foot_l"}
    assert set(document.motion.plant_intervals()) == {"foot_r"}

    document.set_selection(["hand_l"])
    monkeypatch.setattr(capture_menu, "ask_hold", lambda parent, objects, first, last, start, end:
                        Hold(objects[0], 5.0, 15.0))
    _one_step(window, commands.hold_action.trigger)  # Capture > Hold selected limb
    assert document.motion.planting.holds == (Hold("hand_l", 5.0, 15.0),)
    assert document.motion.plant_intervals()["hand_l"] == ((5.0, 15.0),)
    assert window.contact_strip.rows["hand_l"] == [(5.0, 15.0, "hold")]
    _one_step(window, lambda: commands.add_hold(Hold("foot_r", 20.0, 25.0)))
    assert len(document.motion.planting.holds) == 2

    commands.fill_holds()
    removes = [a for a in commands.remove_menu.actions() if a.text()]
    assert [a.text() for a in removes] == ["foot_r, frames 20 to 25", "hand_l, frames 5 to 15", "All holds"]
    _one_step(window, removes[0].trigger)
    assert document.motion.planting.holds == (Hold("hand_l", 5.0, 15.0),)
    _one_step(window, commands.remove_holds)
    assert document.motion.planting.holds == ()


def test_holding_an_object_without_a_limb_is_refused(capture_window) -> None:  # type: ignore[no-untyped-def]
    from engine.model.planting import Hold

    index = capture_window.document.undo_stack.index()
    assert not capture_window.capture_menu.add_hold(Hold("waist", 0.0, 4.0))
    assert capture_window.errors and capture_window.document.undo_stack.index() == index


def test_rekeying_is_one_undo_step_and_undo_restores_the_keys(  # type: ignore[no-untyped-def]
        capture_window, monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio.menus import capture_menu
    from engine.capture.key_extraction import KeySpec

    window = capture_window
    document = window.document
    old = dict(document.motion.rotations)
    asked = []

    def answer(parent, initial, frames):  # type: ignore[no-untyped-def]
        asked.append((initial, frames))
        return KeySpec("every", 4)

    monkeypatch.setattr(capture_menu, "ask_rekey_mode", answer)
    def rekey_through_the_menu() -> None:
        window.capture_menu.rekey_action.trigger()
        window.io.wait()  # re-keyed on a worker thread

    _one_step(window, rekey_through_the_menu)
    assert asked == [(KeySpec("poses"), 45)]
    new = document.motion.rotations
    assert new[CHEST_X].times.tolist() == [float(f) for f in range(0, 45, 4)]  # 0, 4, .. 44
    assert window.capture_menu.last_spec == KeySpec("every", 4)
    document.undo_stack.undo()
    assert all(document.motion.rotations[key] is channel for key, channel in old.items())
    # The editor shows the restored keys.
    assert window.curve_editor.items[CHEST_X].original is old[CHEST_X]


def test_rekey_is_offered_only_for_capture(window) -> None:  # type: ignore[no-untyped-def]
    assert not window.capture_menu.rekey_action.isEnabled()
    assert not window.capture_menu.run_rekey(wait=True) and window.errors
    window.document.replace(captured_jump(), None, "captured")
    assert window.capture_menu.rekey_action.isEnabled()


def _long_named_rig() -> Motion:
    """A capture-style rig: a chain of eleven objects with namespaced names."""
    names = ["mixamorig:Hips", "mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2",
             "mixamorig:RightShoulder", "mixamorig:RightArm", "mixamorig:RightForeArm",
             "mixamorig:RightHand", "mixamorig:RightHandIndex1", "mixamorig:RightHandIndex2",
             "mixamorig:RightHandIndex3"]
    objects = [SkeletonObject(name, names[i - 1] if i else None, (0.0, 0.1, 0.0), Segment(0.1))
               for i, name in enumerate(names)]
    keys = Channel.make([0.0, 10.0], [0.0, 20.0])
    return Motion(Skeleton.build(objects), {(name, "x"): keys for name in names})


def test_the_skeleton_dock_is_wide_enough_for_capture_names(window) -> None:  # type: ignore[no-untyped-def]
    window.document.replace(_long_named_rig(), None, "mixamo-like")
    QApplication.processEvents()
    tree = window.tree
    deepest = tree.items["mixamorig:RightHandIndex3"]
    text_right = tree.visualItemRect(deepest).left() + tree.fontMetrics().horizontalAdvance(deepest.text(0))
    assert text_right <= tree.columnWidth(0), "the name is not cut off"
    assert tree.wanted_width() > tree.columnWidth(0)
    assert window.tree_dock.width() >= min(tree.wanted_width(), window.width() // 3)
    assert tree.columnWidth(0) <= tree.viewport().width(), "the names are in view"


def test_double_click_inserts_on_the_drawn_capture_curve(capture_window) -> None:  # type: ignore[no-untyped-def]
    editor = capture_window.curve_editor
    document = capture_window.document
    capture_window.document.set_selection(["chest"])
    QApplication.processEvents()
    x, drawn = editor.original_curves.curve_data(CHEST_X)
    channel = document.motion.rotations[CHEST_X]
    # The whole frame where the capture lies farthest from the keys' own curve.
    frames = np.arange(1.0, 44.0)
    apart = np.abs(np.interp(frames, x, drawn) - channel.evaluate(frames))
    frame = float(frames[np.argmax(apart)])
    on_capture = float(np.interp(frame, x, drawn))
    on_key_curve = float(channel.evaluate(np.array([frame]))[0])
    # Zoomed in on the two curves there, whatever room the editor's rows leave the plot.
    low, high = min(on_capture, on_key_curve), max(on_capture, on_key_curve)
    editor.view_box.setRange(xRange=(0.0, 44.0), yRange=(low - (high - low), high + (high - low)), padding=0)
    QApplication.processEvents()
    scene = editor.view_box.mapViewToScene(QPointF(frame, on_capture))
    on_keys = editor.view_box.mapViewToScene(QPointF(frame, float(channel.evaluate(np.array([frame]))[0])))
    assert abs(scene.y() - on_keys.y()) > 12.0, "a click on the drawn curve is off the keys' curve"
    assert editor.insert_key_near(QPointF(frame, on_capture), scene)
    inserted = document.motion.rotations[CHEST_X]
    assert len(inserted) == len(channel) + 1 and frame in inserted.times.tolist()


def test_the_cmu_capture_imports_as_key_poses_and_rekeys_finer(  # type: ignore[no-untyped-def]
        make_window, cmu_bvh, monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio.menus import capture_menu, mocap_actions
    from engine.capture.key_extraction import KeySpec

    window = make_window()
    actions = mocap_actions.install(window)
    monkeypatch.setattr(mocap_actions, "ask_open_path", lambda *a: cmu_bvh)
    monkeypatch.setattr(mocap_actions, "ask_keys_mode", lambda *a, **k: KeySpec("poses", density=0.2))
    assert actions.run_import(wait=True)
    document = window.document
    coarse = dict(document.motion.rotations)
    assert window.viewport.follow_root and window.contact_strip.isVisible()
    assert {"LeftToeBase", "RightToeBase"} <= set(window.contact_strip.rows)
    monkeypatch.setattr(capture_menu, "ask_rekey_mode", lambda *a: KeySpec("poses", density=0.8))
    _one_step(window, lambda: window.capture_menu.run_rekey(wait=True))
    assert sum(map(len, document.motion.rotations.values())) > sum(map(len, coarse.values()))
    document.undo_stack.undo()
    assert all(document.motion.rotations[key] is channel for key, channel in coarse.items())


def test_clip_loops_is_a_checkable_action_of_one_undo_step(capture_window) -> None:  # type: ignore[no-untyped-def]
    window = capture_window
    commands = window.capture_menu
    document = window.document
    assert not document.motion.loop and not commands.loop_action.isChecked()
    _one_step(window, commands.loop_action.trigger)  # Capture > Clip loops, on
    assert document.motion.loop and commands.loop_action.isChecked()
    document.undo_stack.undo()
    assert not document.motion.loop and not commands.loop_action.isChecked(), "the menu follows undo"


def test_after_rekeying_the_inspector_names_the_highlighted_key(  # type: ignore[no-untyped-def]
        capture_window, monkeypatch: pytest.MonkeyPatch) -> None:
    from app.studio.menus import capture_menu
    from engine.capture.key_extraction import KeySpec
    from tests.app.ui_events import key_pixel, mouse_press, mouse_release

    window = capture_window
    editor = window.curve_editor
    assert window.document.motion.rotations[CHEST_X].times.tolist() == [0.0, 10.0, 18.0, 26.0, 34.0, 44.0]
    for index in (3, 5):  # frame 26 (no key there after re-keying every 4 frames), then frame 44
        pixel = key_pixel(window, index, CHEST_X)
        mouse_press(editor.plot.viewport(), pixel)
        mouse_release(editor.plot.viewport(), pixel)
        assert editor.active_key == (CHEST_X, index)
        monkeypatch.setattr(capture_menu, "ask_rekey_mode", lambda *a: KeySpec("every", 4))
        window.capture_menu.rekey_action.trigger()
        window.io.wait()  # the re-key runs on a worker thread
        times = window.document.motion.rotations[CHEST_X].times
        if index == 3:  # its frame has no key now: nothing is selected or named
            assert editor.selected_keys == set() and editor.active_key is None
            assert editor.inspector.name.text().startswith("no active key")
        else:  # the key at frame 44 is key 11 now, highlighted and named
            assert editor.selected_keys == {(CHEST_X, 11)} and editor.active_key == (CHEST_X, 11)
            assert editor.inspector.name.text() == "chest.x key 11"
            assert editor.inspector.frame_box.value() == times[11] == 44.0
        window.document.undo_stack.undo()


def test_a_one_frame_bvh_has_plain_axis_labels_and_its_contacts_stay_inside(  # type: ignore[no-untyped-def]
        window, cmu_bvh, tmp_path) -> None:
    lines = cmu_bvh.read_text(encoding="utf-8").splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("Frames:"))
    one = tmp_path / "one-frame.bvh"
    text = "\n".join([*lines[:at], "Frames: 1", lines[at + 1], lines[at + 2]]) + "\n"
    one.write_text(text, encoding="utf-8")
    assert window.open_path(one, wait=True)
    window.document.set_selection(["LeftUpLeg"])
    editor = window.curve_editor
    editor.frame_all()
    QApplication.processEvents()
    assert editor.plot.getAxis("bottom").labelString().find("x0.") == -1
    assert "frame" in editor.plot.getAxis("bottom").labelString()
    left = editor.plot.getAxis("left").labelString()
    assert "°" in left and "m°" not in left
    (x0, x1), (y0, y1) = editor.view_box.viewRange()
    assert x1 - x0 >= 2.0 and y1 - y0 >= 2.0
    strip = window.contact_strip
    assert strip.isVisible()
    pairs = [pair for item in strip.bars.values()
             for pair in zip(item.opts["x0"], item.opts["x1"], strict=True)]
    assert pairs  # both feet are planted on the one frame
    assert all(x0 <= a and b <= x1 for a, b in pairs)  # inside the framed view
    assert all(b - a >= 0.5 - 1e-9 and a >= -0.25 and b <= 0.25 for a, b in pairs)
