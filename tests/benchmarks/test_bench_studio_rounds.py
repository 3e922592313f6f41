"""bench_studio combines its rounds: every number the median of the rounds', a gesture
keeping each round's figure for its note, anything else the first round's."""

from __future__ import annotations

from benchmarks.bench_studio import _rounds_note, combine_rounds


def test_rounds_combine_to_medians_and_keep_each_gestures_rounds() -> None:
    def one(ms: float, handler: float, gl: str, fps: float) -> dict[str, object]:
        step = {"ms": ms, "handler_ms": handler, "samples": 45.0}
        return {"steps": {"key_drag": step}, "gl": gl, "fps": fps}

    rounds = [one(12.0, 6.0, "llvmpipe", 90.0), one(19.0, 9.0, "llvmpipe", 70.0),
              one(13.0, 5.0, "other", 95.0)]
    combined = combine_rounds(rounds)
    drag = combined["steps"]["key_drag"]
    assert drag["ms"] == 13.0 and drag["handler_ms"] == 6.0 and drag["samples"] == 45.0
    assert drag["round_ms"] == [12.0, 19.0, 13.0]
    assert combined["fps"] == 90.0 and combined["gl"] == "llvmpipe"
    assert "median of 3 rounds" in _rounds_note(drag) and "19.0" in _rounds_note(drag)
    assert _rounds_note(combine_rounds(rounds[:1])["steps"]["key_drag"]) == ""
