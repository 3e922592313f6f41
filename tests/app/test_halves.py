"""The halves' tolerance (tests/app/halves.py) rejects what it should."""

from __future__ import annotations

import numpy as np

from tests.app.halves import BACKGROUND, MAX_LEVELS, halves_mismatch


def _half() -> np.ndarray:
    image = np.empty((100, 100, 3), dtype=np.uint8)
    image[:] = BACKGROUND.astype(np.uint8)
    image[20:80, 40:60] = (200, 40, 40)  # a figure
    return image


def test_a_level_or_two_at_a_few_pixels_is_the_same_picture() -> None:
    left, right = _half(), _half()
    right[30, 45, 0] += MAX_LEVELS
    right[50, 50, 1] -= 1
    assert halves_mismatch(left, right) is None


def test_more_levels_more_pixels_or_another_silhouette_are_not() -> None:
    left = _half()
    brighter = _half()
    brighter[30, 45, 0] += MAX_LEVELS + 1
    assert "levels" in str(halves_mismatch(left, brighter))
    noisy = _half()
    noisy[20:40, 40:41, 2] += 1  # 20 of 10,000 pixels: over 0.1%
    assert "pixels differ" in str(halves_mismatch(left, noisy))
    moved = _half()
    moved[:, 40:60] = moved[:, 41:61].copy()  # the figure one pixel to the left: its edges differ a lot
    assert halves_mismatch(left, moved) is not None
