"""benchmarks.bench_curve_tools: the rows it writes from a child's figures (ratios against the
key drag measured in the same run)."""

from __future__ import annotations

from typing import Any

from benchmarks.bench_curve_tools import LABELS, rows_for


def _figures() -> dict[str, Any]:
    steps = {name: {"ms": 30.0, "cpu_ms": 20.0, "samples": 30} for name in LABELS}
    return {"key_drag": {"ms": 15.0, "cpu_ms": 10.0, "samples": 30}, **steps,
            "rule_ms": {**dict.fromkeys(LABELS, 1.5), "euler": 0.5},
            "rule_full_ms": dict.fromkeys(LABELS, 2.5),
            "counts": {"keys": 2976, "tween_keys": 135, "one_channel_keys": 15, "filter_keys": 288,
                       "channels": 9}}


def test_each_gesture_gets_a_row_with_its_ratio_to_the_key_drag() -> None:
    rows = rows_for("poses", _figures())
    assert len(rows) == len(LABELS) + 2
    assert rows[0].name.startswith("key drag step, the baseline") and rows[0].passed is True
    tween = rows[1]
    assert tween.value == 30.0 and tween.passed is False
    assert "2.00x the key drag's (wall 2.00x)" in tween.note and "135 keys selected" in tween.note
    assert "1.50 ms CPU (2.50 ms from scratch)" in tween.note
    assert "15 keys selected" in next(r.note for r in rows if "one channel" in r.name)
    assert "288 keys selected" in next(r.note for r in rows if "decimate" in r.name)
    assert rows[-1].name.startswith("Euler filter") and rows[-1].passed is None
