"""Document: one undo step per edit or gesture, exact undo, clean state."""

from __future__ import annotations

import numpy as np

from app.studio.document import Document
from engine.demos import load_demo


def _moved(document: Document, dv: float):  # type: ignore[no-untyped-def]
    motion = document.motion
    channel = motion.rotations[("waist", "x")]
    return motion.with_channel("waist", "x", channel.with_key(1, 16.0, float(channel.values[1]) + dv))


def test_apply_undo_redo_restore_the_exact_arrays(qtbot) -> None:  # type: ignore[no-untyped-def]
    document = Document(load_demo("arch-and-spread"))
    before = document.motion
    changes: list[int] = []
    document.changed.connect(lambda: changes.append(1))
    after = _moved(document, -5.0)
    document.apply(after, "move")
    assert document.motion is after and document.is_modified()
    assert document.undo_stack.count() == 1
    document.undo_stack.undo()
    assert document.motion == before
    waist = ("waist", "x")
    assert np.array_equal(document.motion.rotations[waist].values, before.rotations[waist].values)
    assert not document.is_modified()
    document.undo_stack.redo()
    assert document.motion.rotations[("waist", "x")].values[1] == -15.0
    assert len(changes) == 3


def test_a_gesture_is_one_undo_step(qtbot) -> None:  # type: ignore[no-untyped-def]
    document = Document(load_demo("arch-and-spread"))
    before = document.motion
    document.begin_gesture()
    for dv in (1.0, 2.0, 3.0):
        document.preview(_moved(Document(before), dv))
        assert document.undo_stack.count() == 0
    document.end_gesture("drag")
    assert document.undo_stack.count() == 1
    assert document.motion.rotations[("waist", "x")].values[1] == -7.0
    document.undo_stack.undo()
    assert document.motion is before


def test_a_gesture_that_ends_where_it_started_leaves_no_step(qtbot) -> None:  # type: ignore[no-untyped-def]
    document = Document(load_demo("arch-and-spread"))
    before = document.motion
    document.begin_gesture()
    document.preview(_moved(document, 2.0))
    document.preview(_moved(Document(before), 0.0))
    document.end_gesture("drag")
    assert document.undo_stack.count() == 0
    assert document.motion == before


def test_result_is_cached_per_motion(qtbot) -> None:  # type: ignore[no-untyped-def]
    document = Document(load_demo("arch-and-spread"))
    first = document.result()
    assert document.result() is first
    document.apply(_moved(document, 1.0), "move")
    assert document.result() is not first
    assert document.result().motion is document.motion


def test_replace_clears_history_and_keeps_known_selection(qtbot) -> None:  # type: ignore[no-untyped-def]
    document = Document(load_demo("arch-and-spread"))
    document.set_selection(["head", "waist"])
    assert document.selected == ("waist", "head")  # skeleton order
    document.apply(_moved(document, 1.0), "move")
    document.replace(load_demo("punch"), None, "punch")
    assert document.undo_stack.count() == 0 and not document.is_modified()
    assert document.display_name() == "punch"
    assert document.selected == ("waist", "head")


def test_shape_emphasis_is_reused_only_when_it_cannot_change(qtbot) -> None:  # type: ignore[no-untyped-def]
    from engine.method.emphasis import emphasize

    document = Document(load_demo("punch"))
    first = document.result().shapes
    motion = document.motion
    document.apply(motion.with_settings(motion.settings.updated(a_rate=0.7, t_rate=0.3)), "angle rates")
    assert document.result().shapes is first  # eq. 7 does not read the angle rates
    fresh = emphasize(document.motion).shapes
    assert {n: s.curve for n, s in fresh.items()} == {n: s.curve for n, s in first.items()}
    motion = document.motion
    document.apply(motion.with_settings(motion.settings.updated(shape_rate=0.04)), "shape rate")
    assert document.result().shapes is not first
    sizes = {n: s.curve for n, s in document.result().shapes.items()}
    assert sizes == {n: s.curve for n, s in emphasize(document.motion).shapes.items()}
    assert sizes != {n: s.curve for n, s in first.items()}
    waist = document.motion.rotations[("waist", "y")]
    moved = document.motion.with_channel("waist", "y", waist.with_key(1, 8.0, 40.0))
    before = document.result().shapes
    document.apply(moved, "key")
    assert document.result().shapes is not before


def test_each_edit_publishes_its_change_and_the_engine_reads_the_same_record(qtbot) -> None:  # type: ignore[no-untyped-def]
    document = Document(load_demo("arch-and-spread"))
    before = document.motion
    document.result()
    seen: list[object] = []
    document.edited.connect(seen.append)
    after = _moved(document, -5.0)
    document.apply(after, "move")
    change = seen[-1]
    assert change is document.last_change and change is not None
    assert change.is_from(before) and change.edited_keys() == [("waist", "x")]
    assert document.result().change is change  # computed once, by the document
    assert document.change_from(before) is change and document.change_from(after) is None
    document.undo_stack.undo()
    assert seen[-1] is not None and seen[-1].is_from(after) and seen[-1].edited_keys() == [("waist", "x")]
    document.replace(load_demo("punch"), None)
    assert seen[-1] is None and document.last_change is None


def test_replace_takes_a_prepared_session_of_the_same_motion_only(qtbot) -> None:  # type: ignore[no-untyped-def]
    from app.studio.document import prepared_session
    from engine.method.emphasis import emphasize

    document = Document(load_demo("arch-and-spread"))
    punch = load_demo("punch")
    prepared = prepared_session(punch)
    assert prepared.result is not None and prepared.result.motion is punch
    document.replace(punch, None, "punch", prepared)
    assert document.session is prepared and document.result() is prepared.result
    fresh, kept = emphasize(punch), document.result()
    assert fresh.keys == kept.keys
    assert np.array_equal(fresh.emphasised.values, kept.emphasised.values)
    # Another motion's session is not taken: the document computes its own.
    other = Document(load_demo("arch-and-spread"))
    walk = load_demo("arch-and-spread")
    other.replace(walk, None, "walk", prepared_session(punch))
    assert other.session.result is None and other.result().motion is walk


def test_apply_takes_a_prepared_session_of_the_new_motion_only(qtbot) -> None:  # type: ignore[no-untyped-def]
    from app.studio.document import prepared_session

    document = Document(load_demo("arch-and-spread"))
    before = document.motion
    document.result()
    after = _moved(document, -5.0)
    prepared = prepared_session(after)
    document.apply(after, "re-key", prepared)
    assert document.session is prepared and document.result() is prepared.result
    document.undo_stack.undo()  # undo computes the motion before again, from the session's result
    assert document.motion is before and document.result().motion is before
    other = _moved(document, 3.0)
    document.apply(other, "edit", prepared_session(after))  # not the new motion's: not taken
    assert document.session is prepared and document.result().motion is other
