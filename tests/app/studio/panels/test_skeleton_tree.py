"""Skeleton tree: its emphasis marks follow committed edits, computed again only when an edit
touched some object's emphasis (the document's record of each edit)."""

from __future__ import annotations

import pytest

from app.studio.document import Document
from app.studio.panels.skeleton_tree import SkeletonTree
from engine.demos import load_demo
from engine.method.emphasis import EmphasisResult


@pytest.fixture
def tree(qtbot):  # type: ignore[no-untyped-def]
    document = Document(load_demo("punch"))
    widget = SkeletonTree(document)
    qtbot.addWidget(widget)
    return widget


def _counted(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    calls: list[int] = []
    real = EmphasisResult.site_kinds_by_object

    def spy(self, effective_only: bool = False):  # type: ignore[no-untyped-def]
        calls.append(1)
        return real(self, effective_only)

    monkeypatch.setattr(EmphasisResult, "site_kinds_by_object", spy)
    return calls


def test_marks_follow_a_key_edit_and_its_undo(tree, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    document = tree.document
    calls = _counted(monkeypatch)
    obj, axis = document.motion.channel_keys()[0]
    channel = document.motion.rotations[(obj, axis)]
    flat = channel.with_key(1, float(channel.times[1]), float(channel.values[0]))
    document.apply(document.motion.with_channel(obj, axis, flat), "move")
    assert calls == [1]
    document.undo_stack.undo()
    assert calls == [1, 1]
    marks = tree.marks()
    assert {name: item.text(1) for name, item in tree.items.items() if item.text(1)} == marks


def test_an_edit_that_touches_no_emphasis_keeps_the_marks(tree, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    document = tree.document
    before = {name: item.text(1) for name, item in tree.items.items()}
    calls = _counted(monkeypatch)
    document.apply(document.motion.with_settings(document.motion.settings.updated(preserve_volume=True)),
                   "volume")
    assert calls == []  # neither rates, switches, keys nor shapes changed
    assert {name: item.text(1) for name, item in tree.items.items()} == before
    document.apply(document.motion.with_settings(document.motion.settings.updated(a_rate=0.7, t_rate=0.6)),
                   "rates")
    assert calls == [1]
