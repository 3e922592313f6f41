"""benchmarks.bench_handles: its helpers (the timed work itself runs in `benchmarks.run`)."""

from __future__ import annotations

from benchmarks.bench_handles import _paired, all_bezier
from engine.demos import load_demo
from engine.model.curves import BEZIER


def test_all_bezier_and_paired_timing() -> None:
    motion = all_bezier(load_demo("punch"))
    assert all(int(m) == BEZIER for c in motion.rotations.values() for m in c.mode_codes())
    calls: list[str] = []
    a, b = _paired(lambda: calls.append("a"), lambda: calls.append("b"), repeats=3, warmup=1)
    assert calls == ["a", "b"] * 4 and a >= 0.0 and b >= 0.0
