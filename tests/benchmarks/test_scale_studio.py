"""bench_scale's studio rows (benchmarks/scale_studio.py): stalls beside the idle floor and
the slices' CPU, memory beyond the demo against the capture's arrays, at each length."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from benchmarks import scale_studio


def test_the_rows_compare_each_length_with_its_floor(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[tuple[str, ...]] = []

    def child(module: str, *args: str, env: Any = None) -> dict[str, Any]:
        calls.append((module, *args))
        if args[0] == "--stall":
            return {"idle_ms": 5.0, "idle_s": 1.0, "first_ms": 9.0, "later_ms": 20.0,
                    "per_write_ms": [9.0, 20.0], "first_write_s": 0.5, "later_write_s": 0.4,
                    "later_writes": 1, "median_gap_ms": 1.0,
                    "slice_cpu_ms": 2.5, "slices": 300}
        return {"rss_mb": 200.0, "peak_mb": 260.0} if not args[1] else {"rss_mb": 230.0, "peak_mb": 400.0}

    monkeypatch.setattr(scale_studio, "run_module_child", child)
    monkeypatch.setattr(scale_studio, "capture_megabytes", lambda path: 10.0)
    files = {1: Path("one.json"), 16: Path("sixteen.json")}
    stalls = {r.name: r for r in scale_studio.stall_rows(files)}
    assert stalls["longest event-loop stall during the first recovery write (16x)"].passed is True
    assert stalls["longest event-loop stall during the later recovery writes (16x)"].passed is False
    assert stalls["longest GUI-thread work of one autosave slice (1x)"].value == 2.5
    memory = {r.name: r for r in scale_studio.memory_rows(files)}
    open_row = memory["studio memory with the take open, beyond the demo (16x)"]
    assert open_row.value == pytest.approx(3.0) and open_row.passed is True  # (230 - 200) / 10
    peak = memory["studio peak memory while opening the take, beyond the demo (1x)"]
    assert peak.value == pytest.approx(14.0)  # (400 - 260) / 10
    assert ("benchmarks.scale_studio", "--memory", "") in calls  # the demo: the studio's fixed cost
