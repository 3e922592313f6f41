"""How alike the two halves of a side-by-side frame must be where no emphasis acts.

Drawn through offscreen panels (stills, videos) they are bit-identical. Drawn straight into the
studio's window each half is rasterised at its own viewport offset, which rounds the
interpolated colours at a few triangle edges differently (docs/rendering.md, "The two
halves"): there they must have the same silhouettes and differ by at most ``MAX_LEVELS``
levels in at most ``MAX_FRACTION`` of the pixels.
"""

from __future__ import annotations

import numpy as np

from app.render.figure_renderer import Style

#: The most a channel of one pixel may differ between the halves.
MAX_LEVELS = 2
#: The largest share of a half's pixels that may differ at all.
MAX_FRACTION = 0.001
#: A pixel belongs to a figure, its shadow or a grid line when it is this far from the background.
SILHOUETTE_LEVELS = 12
BACKGROUND = np.round(np.asarray(Style().background) * 255)


def silhouette(image: np.ndarray) -> np.ndarray:
    """The pixels of ``image`` (h x w x 3 or more channels) clearly off the background."""
    return np.any(np.abs(image[..., :3].astype(int) - BACKGROUND) > SILHOUETTE_LEVELS, axis=-1)


def halves_mismatch(left: np.ndarray, right: np.ndarray) -> str | None:
    """Why ``left`` and ``right`` (the same shape) are not the same picture within the
    tolerance above, or None when they are."""
    if left.shape != right.shape:
        return f"halves of different shapes {left.shape} and {right.shape}"
    diff = np.abs(left.astype(int) - right.astype(int))
    differing = int(np.any(diff > 0, axis=-1).sum())
    pixels = left.shape[0] * left.shape[1]
    if int(diff.max(initial=0)) > MAX_LEVELS:
        return f"a pixel differs by {int(diff.max())} levels (at most {MAX_LEVELS})"
    if differing > MAX_FRACTION * pixels:
        return f"{differing} of {pixels} pixels differ (at most {MAX_FRACTION:.1%})"
    outline = int((silhouette(left) != silhouette(right)).sum())
    if outline:
        return f"the silhouettes differ at {outline} pixels"
    return None


def assert_same_picture(left: np.ndarray, right: np.ndarray) -> None:
    """Fail with :func:`halves_mismatch`'s reason unless the halves are alike."""
    reason = halves_mismatch(left, right)
    assert reason is None, reason
