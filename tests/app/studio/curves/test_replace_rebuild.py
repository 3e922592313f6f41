"""The curve editor on a new document (app.studio.curves.curve_editor ``_on_replaced``): the
view framed before the curves are sampled, so each curve is sampled once, for the new view;
what it draws is the new document's, as a fresh editor on it would draw it."""

from __future__ import annotations

import numpy as np
from PySide6.QtWidgets import QApplication

from tests.app.capture_motion import captured_jump


def _drawn(editor) -> dict:  # type: ignore[no-untyped-def]
    out = {}
    for key in editor.items:
        x, y = editor.original_curves.curve_data(key)
        ex, ey = editor.emphasised_curves.curve_data(key)
        out[key] = (np.array(x), np.array(y), np.array(ex), np.array(ey))
    return out


def test_a_new_document_is_framed_then_sampled_once(window) -> None:  # type: ignore[no-untyped-def]
    document, editor = window.document, window.curve_editor
    document.set_selection([])
    QApplication.processEvents()
    sampled: list[int] = []  # how many curves each packed evaluation sampled in full
    real = editor._sampled

    def counting(motion, requests):  # type: ignore[no-untyped-def]
        sampled.append(sum(1 for r in requests if r[1] is None))
        return real(motion, requests)

    editor._sampled = counting
    captured = captured_jump(contacts=False)
    document.replace(captured, None, "captured")
    for _ in range(5):
        QApplication.processEvents()
    shown = len(editor.items)
    assert shown and set(editor.items) == set(captured.rotations)
    assert sum(sampled) == 2 * shown  # each original and emphasised curve once, not again for a new view
    # The view is frame_all's for the new document, and the curves drawn are the ones a
    # resample for that view draws (not the old document's, nor the old view's samples).
    view = editor.view_box.viewRange()
    drawn = _drawn(editor)
    editor.frame_all()
    assert editor.view_box.viewRange() == view
    editor._grid_range = None  # every curve sampled again for the same view
    editor.refresh()
    again = _drawn(editor)
    assert drawn.keys() == again.keys()
    for key in drawn:
        for a, b in zip(drawn[key], again[key], strict=True):
            np.testing.assert_array_equal(a, b)
    x = drawn[next(iter(drawn))][0]
    lo, hi = captured.frame_range()
    assert x[0] >= lo - 1e-9 and x[-1] <= hi + 1e-9 and x.size > 100
    # The key handles are the new document's keys, in the editor's channel order.
    times = np.concatenate([captured.rotations[k].times for k in editor.items])
    np.testing.assert_array_equal(editor.key_handles.data["x"], times)
    assert editor.key_handles.data["data"][0] == (next(iter(editor.items)), 0)
