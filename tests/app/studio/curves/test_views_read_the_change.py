"""The curve editor and the size plot read the document's record of each edit (Document.edited,
MotionChange) instead of comparing every shown channel or object again."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtWidgets import QApplication

from engine.method.emphasis import EmphasisResult
from engine.method.explain import size_samples


def _calls(monkeypatch: pytest.MonkeyPatch, name: str) -> list[tuple[str, str]]:
    seen: list[tuple[str, str]] = []
    real = getattr(EmphasisResult, name)

    def spy(self, obj, axis):  # type: ignore[no-untyped-def]
        seen.append((obj, axis))
        return real(self, obj, axis)

    monkeypatch.setattr(EmphasisResult, name, spy)
    return seen


def test_a_key_edit_refreshes_the_edited_channel_alone(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    document, editor = window.document, window.curve_editor
    names = list(document.motion.skeleton.names[:4])
    document.set_selection(names)
    QApplication.processEvents()
    shown = set(editor.items)
    assert len(shown) > 3
    key = sorted(shown)[0]
    seen = _calls(monkeypatch, "site_arrays")
    channel = document.motion.rotations[key]
    document.apply(document.motion.with_channel(*key, channel.with_key(1, float(channel.times[1]),
                                                                        float(channel.values[1]) + 7.0)),
                   "move")
    QApplication.processEvents()
    assert key in seen and not (set(seen) & (shown - {key}))  # the others: untouched by the record
    x, y = editor.drawn_emphasised(key)
    result = document.result()
    emphasised = result.emphasised.channel(result.keys.index(key))
    want = emphasised.evaluate(np.asarray(x), document.motion.interpolant)
    np.testing.assert_allclose(y, want, atol=1e-9)
    seen.clear()
    document.undo_stack.undo()  # undo is an edit too: the same record, the same one channel
    QApplication.processEvents()
    assert key in seen and not (set(seen) & (shown - {key}))


def test_a_key_edit_redraws_the_sizes_of_its_object_alone(window) -> None:  # type: ignore[no-untyped-def]
    document, sizes = window.document, window.size_plot
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.03)), "rate")
    names = [n for n in document.motion.skeleton.names if n in document.result().shapes][:3]
    document.set_selection(names)
    QApplication.processEvents()
    drawn = {name: sizes.curves[name].getData()[1].copy() for name in names}
    obj = names[0]
    axis = next(a for o, a in document.motion.channel_keys() if o == obj)
    channel = document.motion.rotations[(obj, axis)]
    document.apply(document.motion.with_channel(obj, axis, channel.with_key(
        1, float(channel.times[1]), float(channel.values[1]) + 9.0)), "move")
    QApplication.processEvents()
    result = document.result()
    for name in names:
        x, y = sizes.curves[name].getData()
        np.testing.assert_array_equal(y, size_samples(result, name, x))
    assert document.last_change is not None and document.last_change.unshaped_objects() >= set(names[1:])
    assert all(np.array_equal(sizes.curves[n].getData()[1], drawn[n]) for n in names[1:])
