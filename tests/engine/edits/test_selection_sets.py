"""Selection sets: save, recall, delete, JSON round trip and errors."""

from __future__ import annotations

import pytest

from engine.edits.selection_sets import (
    SelectionSet,
    capture,
    deleted,
    named,
    recalled,
    saved,
    sets_from_json,
    sets_to_json,
)
from engine.errors import EditError
from engine.model.motion import Motion


def test_save_replace_delete() -> None:
    a = capture("arms", ["arm", "arm"], [("arm", "x")])
    assert a.objects == ("arm",)
    sets = saved((), a)
    sets = saved(sets, capture("all", ["waist", "arm"], []))
    sets = saved(sets, capture("arms", ["waist"], []))  # replaces in place
    assert [s.name for s in sets] == ["arms", "all"] and named(sets, "arms").objects == ("waist",)
    assert [s.name for s in deleted(sets, "arms")] == ["all"]
    assert deleted(sets, "none") == sets
    with pytest.raises(EditError, match="no selection set"):
        named(sets, "legs")
    with pytest.raises(EditError, match="needs a name"):
        capture("  ", [], [])


def test_recall_keeps_what_the_motion_has(motion: Motion) -> None:
    s = SelectionSet("x", ("arm", "ghost", "waist"), (("arm", "z"), ("arm", "y"), ("ghost", "x")))
    assert recalled(s, motion) == (("waist", "arm"), (("arm", "z"),))


def test_json_round_trip_and_errors() -> None:
    sets = (capture("arms", ["arm"], [("arm", "x"), ("my.obj", "z")]), capture("b", [], []))
    assert sets_from_json(sets_to_json(sets)) == sets
    with pytest.raises(EditError, match=r"sets: line 1: not JSON"):
        sets_from_json("{", "sets")
    with pytest.raises(EditError, match=r"expected a list"):
        sets_from_json("{}")
    with pytest.raises(EditError, match=r"\[0\]: expected an object"):
        sets_from_json('[{"name": ""}]')
    with pytest.raises(EditError, match=r"\[0\]\.channels\[1\]: expected \"object.axis\""):
        sets_from_json('[{"name": "a", "channels": ["arm.x", "arm.w"]}]')
    with pytest.raises(EditError, match=r"\[0\]\.objects"):
        sets_from_json('[{"name": "a", "objects": [1]}]')
