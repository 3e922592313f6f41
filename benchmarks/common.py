"""Shared benchmark helpers: robust timing and the rows ``docs/benchmarks.md`` shows.

Machines here are shared and noisy, so every figure is a median over repeats,
and budgets that compare against a baseline use a ratio measured in the same run.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Row:
    """One measured figure: what, the median, its unit, the budget and whether it is met."""

    name: str
    value: float
    unit: str
    budget: str = ""
    passed: bool | None = None
    note: str = ""


def median_seconds(fn: Callable[[], object], repeats: int = 25, warmup: int = 3,
                   clock: Callable[[], float] = time.perf_counter) -> float:
    """Median time of ``fn()`` over ``repeats`` calls after ``warmup`` calls, by ``clock``
    (wall time; ``time.process_time`` for the CPU time of every thread of the process)."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeats):
        start = clock()
        fn()
        samples.append(clock() - start)
    return statistics.median(samples)


def distinct_values(values: tuple[float, ...], count: int) -> list[float]:
    """``count`` parameter values a filter dialog steps through, each one not shown before:
    evenly spread over ``values``' range, in a zig-zag (low, high, next low, ...) so that each
    step differs from the last by much. A filter that keeps its results per value (decimate and
    clean) then pays its cold cost on every step, as a user spinning to new values does."""
    lo, hi = min(values), max(values)
    # Two decimals: what the filter dialogs' boxes hold.
    spread = [round(lo + (hi - lo) * i / max(count - 1, 1), 2) for i in range(count)]
    order = [spread[i // 2] if i % 2 == 0 else spread[count - 1 - i // 2] for i in range(count)]
    assert len(set(order)) == count
    return order
