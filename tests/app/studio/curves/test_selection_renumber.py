"""The curve editor's selection across an edit that changes key counts on several channels:
each selected (and the active) key becomes the new key at its frame or leaves the selection,
on every channel of the edit at once (the selection grouped by channel once per refresh)."""

from __future__ import annotations

from PySide6.QtWidgets import QApplication

from engine.edits.channel_batch import with_rotations
from engine.model.curves import Channel

X, Y, Z = ("waist", "x"), ("waist", "y"), ("waist", "z")
TIMES = [0.0, 8.0, 16.0, 24.0, 32.0]


def _keyed(window):  # type: ignore[no-untyped-def]
    document = window.document
    motion = with_rotations(document.motion, {X: Channel.make(TIMES, [0.0, 5.0, -10.0, 4.0, 0.0]),
                                              Y: Channel.make(TIMES, [1.0, 2.0, 3.0, 2.0, 1.0]),
                                              Z: Channel.make([0.0, 32.0], [0.0, 3.0])})
    document.apply(motion, "test: five keys")
    document.set_selection(["waist"])
    QApplication.processEvents()
    return document, window.curve_editor


def _thinned(motion, keep_x, keep_y):  # type: ignore[no-untyped-def]
    x, y = motion.rotations[X], motion.rotations[Y]
    return with_rotations(motion, {X: Channel.make(x.times[keep_x], x.values[keep_x]),
                                   Y: Channel.make(y.times[keep_y], y.values[keep_y])})


def test_selected_keys_follow_their_frames_on_every_channel_of_an_edit(window) -> None:  # type: ignore[no-untyped-def]
    document, editor = _keyed(window)
    editor.set_key_selection({(X, 1), (X, 2), (X, 4), (Y, 0), (Y, 3), (Z, 0)})
    editor.active_key = (X, 2)
    # x keeps frames 0, 16, 32 (keys 0, 2, 4); y keeps 0, 8, 32 (keys 0, 1, 4)
    document.apply(_thinned(document.motion, [0, 2, 4], [0, 1, 4]), "test: thinned")
    QApplication.processEvents()
    assert editor.selected_keys == {(X, 1), (X, 2), (Y, 0), (Z, 0)}
    assert editor.active_key == (X, 1)  # frame 16 is key 1 now
    # Undo brings the keys back: the selection follows the frames again.
    document.undo_stack.undo()
    QApplication.processEvents()
    assert editor.selected_keys == {(X, 2), (X, 4), (Y, 0), (Z, 0)}
    assert editor.active_key == (X, 2)
    # Another selection, another edit: nothing of the earlier grouping is used.
    editor.set_key_selection({(Y, 1), (Y, 4)})
    editor.active_key = (Y, 4)
    document.apply(_thinned(document.motion, [0, 1, 2, 3, 4], [1, 2]), "test: y thinned")
    QApplication.processEvents()
    assert editor.selected_keys == {(Y, 0)}
    assert editor.active_key is None  # its key went
