"""key_poses' key selection (step 5), which keeps every candidate's qualifying density up to
date instead of computing all of them per key, keeps the keys the one-pass-per-key form
kept (that form is the reference here), bit for bit, on many random candidate sets."""

from __future__ import annotations

import numpy as np
import pytest

from engine.capture.key_poses import BEAT_RATE_FACTOR, MAX_RATE, MIN_RATE, select_candidates


def reference_select(candidates: np.ndarray, admitted_at: np.ndarray, ranks: np.ndarray,
                     rate_factors: np.ndarray, forced: np.ndarray, fps: float, density: float) -> np.ndarray:
    """The selection as written before: every pending candidate's density computed afresh per key."""
    kept = np.unique(forced)
    pending = np.ones(candidates.size, dtype=bool)
    log_span = np.log(MAX_RATE / MIN_RATE)
    while pending.any():
        rows = np.flatnonzero(pending)
        frames = candidates[rows]
        at = np.searchsorted(kept, frames)
        left = kept[np.clip(at - 1, 0, kept.size - 1)]
        right = kept[np.clip(at, 0, kept.size - 1)]
        gap = np.minimum(np.abs(frames - left), np.abs(right - frames)).astype(np.float64)
        with np.errstate(divide="ignore"):
            rate = np.where(gap > 0, fps / np.maximum(gap, 1e-300), np.inf)
        needed = rate / rate_factors[rows]
        spacing_density = np.log(np.maximum(needed, MIN_RATE) / MIN_RATE) / log_span
        spaced_at = np.where((rate <= MAX_RATE * (1 + 1e-12)) & (needed <= MAX_RATE * (1 + 1e-12)),
                             spacing_density, np.inf)
        when = np.maximum(admitted_at[rows], spaced_at)
        best = int(np.lexsort((frames, -ranks[rows], when))[0])
        if not when[best] <= density:
            break
        kept = np.insert(kept, at[best], frames[best])
        pending[rows[best]] = False
    return kept


@pytest.mark.parametrize("seed", range(40))
def test_the_same_keys_as_the_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(10, 3000))
    count = int(rng.integers(0, 300))
    candidates = rng.integers(0, n, count).astype(np.intp)  # duplicates and forced frames included
    admitted = np.where(rng.random(count) < 0.3, 0.0, rng.random(count))
    admitted[rng.random(count) < 0.05] = np.inf
    # Ties on purpose: few distinct ranks and densities.
    ranks = rng.integers(0, 4, count).astype(np.float64) + (rng.random(count) < 0.2) * 0.5
    if seed % 3 == 0:
        admitted = np.round(admitted, 1)
    factors = np.where(rng.random(count) < 0.3, BEAT_RATE_FACTOR, 1.0)
    forced = np.array([0, n - 1], dtype=np.intp)
    fps = float(rng.choice([24.0, 30.0, 60.0, 120.0]))
    for density in (0.0, 0.3, 0.5, 1.0):
        got = select_candidates(candidates, admitted, ranks, factors, forced, fps, density)
        want = reference_select(candidates, admitted, ranks, factors, forced, fps, density)
        assert got.dtype == want.dtype
        assert np.array_equal(got, want)


def test_a_finer_density_keeps_the_coarser_keys() -> None:
    rng = np.random.default_rng(1)
    candidates = rng.integers(0, 2000, 200).astype(np.intp)
    args = (candidates, rng.random(200), rng.random(200), np.ones(200), np.array([0, 1999]), 120.0)
    coarse, fine = select_candidates(*args, 0.2), select_candidates(*args, 0.8)
    assert set(coarse.tolist()) <= set(fine.tolist())
