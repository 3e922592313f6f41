"""engine.edits.renumber: selected key indices carried to the new keys at their frames."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.edits.renumber import renumbered_keys


def _loop(old, new, indices):
    """The curve editor's former per-key rule, one index at a time."""
    out = []
    for index in indices:
        if old is None:
            out.append(index if index < len(new) else -1)
        elif index >= len(old):
            out.append(-1)
        else:
            hit = np.flatnonzero(new == old[index])
            out.append(int(hit[0]) if hit.size else -1)
    return out


def test_keys_follow_their_frames_and_leave_when_removed():
    old = np.array([0.0, 4.0, 8.0, 12.0, 16.0])
    new = np.array([0.0, 8.0, 16.0])  # a decimate kept every other key
    assert renumbered_keys(old, new, [0, 1, 2, 3, 4, 9]).tolist() == [0, -1, 1, -1, 2, -1]


def test_unknown_old_keys_keep_their_indices_within_the_new_count():
    assert renumbered_keys(None, np.array([0.0, 1.0]), [0, 1, 2]).tolist() == [0, 1, -1]


def test_nothing_selected_and_no_new_keys():
    assert renumbered_keys(np.array([0.0]), np.array([1.0]), []).tolist() == []
    assert renumbered_keys(np.array([0.0, 1.0]), np.zeros(0), [0, 1]).tolist() == [-1, -1]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(-20, 20), min_size=1, max_size=12, unique=True),
       st.lists(st.integers(-20, 20), min_size=0, max_size=12, unique=True),
       st.lists(st.integers(0, 14), max_size=10), st.booleans())
def test_equals_the_per_key_rule(old, new, indices, known):
    old_t = np.array(sorted(old), dtype=np.float64) / 2.0
    new_t = np.array(sorted(new), dtype=np.float64) / 2.0
    o = old_t if known else None
    assert renumbered_keys(o, new_t, indices).tolist() == _loop(o, new_t, indices)
