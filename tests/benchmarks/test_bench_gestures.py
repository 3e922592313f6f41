"""benchmarks.bench_gestures: the rows it writes from a child's figures (each gesture's ratio
against its baseline measured in the same run)."""

from __future__ import annotations

from typing import Any

from benchmarks.bench_gestures import BASELINES, GESTURES, rows_for


def _figures() -> dict[str, Any]:
    step = {"ms": 30.0, "cpu_ms": 20.0, "samples": 30}
    return {**{name: {"ms": 15.0, "cpu_ms": 10.0, "samples": 30} for name in BASELINES},
            **{name: dict(step) for name, *_rest in GESTURES},
            "rule_ms": {"modal_tween_all_shown": 1.0, "modal_push_all_shown": 1.5,
                        "modal_tween_one_channel": 0.1, "modal_push_one_channel": 0.2},
            "engine_ms": {"key_drag": 1.5, "handle_one": 1.7, "handles_many": 20.0},
            "counts": {"all_shown": 135, "one_channel": 15, "channels": 9, "handles_one": 1,
                       "handles_many": 36, "handle_channels": 9}}


def test_every_gesture_gets_a_row_with_its_ratio_to_its_baseline() -> None:
    rows = rows_for(_figures())
    assert len(rows) == len(BASELINES) + len(GESTURES) + 3
    assert rows[0].name.startswith("key drag step: one key (baseline)") and rows[0].passed is True
    many = next(r for r in rows if r.name.startswith("handle drag step: 36"))
    assert many.passed is False and "36 handles" in many.note
    assert "2.00x its baseline's (key drag bezier 9 channels; wall 2.00x)" in many.note
    tween = next(r for r in rows if r.name.startswith("modal tween step: push / pull, one channel"))
    assert "15 keys selected" in tween.note and "the rule alone (engine.edits.tween) 0.20 ms" in tween.note
    engine = rows[-1]
    assert engine.name.startswith("engine share of a 36-handle drag") and engine.passed is False
