"""The Cartoon Animation Filter's output in the shape of an emphasis result, for writers.

Bakes, BVH export and curve plots read an :class:`~engine.method.emphasis.EmphasisResult`
through :func:`~engine.method.emphasis.sample`. :func:`caf_as_result` gives them the
filter's figure instead of the paper's: the same unemphasised curves, and as the
"emphasised" curve of each keyed channel a key at every frame of the filter's grid
holding the unemphasised keys' curve there plus the filter's change. Sampled at grid
frames (every whole frame from the first key, with an automatic sigma), it equals
:func:`~engine.method.caf.sample_caf` to rounding; between grid frames the two
interpolate differently (the motion's interpolant here, linear there).

The filter has no shape emphasis and plants nothing: every shape rate is 0 and planting
is off in the result's motion (so sizes are 1 and no limb is pinned), and there are no
control points (the filter classifies no keys).
"""

from __future__ import annotations

import numpy as np

from engine.method.caf import CafResult
from engine.method.emphasis import EmphasisResult, PackedSites
from engine.model.curves import PackedCurves
from engine.model.motion import Motion
from engine.model.planting import Planting
from engine.model.skeleton import AXES


def without_shape_or_planting(motion: Motion) -> Motion:
    """``motion`` with every shape rate 0 (global and per object) and planting off."""
    out = motion.with_settings(motion.settings.updated(shape_rate=0.0))
    for obj, s in motion.overrides.items():
        out = out.with_override(obj, s.updated(shape_rate=0.0))
    return out.with_planting(Planting(enabled=False))


def caf_as_result(caf: CafResult) -> EmphasisResult:
    """The filtered figure as an :class:`EmphasisResult` (see the module's notes).

    Parameters
    ----------
    caf
        From :func:`engine.method.caf.cartoon_filter_motion` (not modified).

    Returns
    -------
    EmphasisResult
        Its ``motion`` is ``caf.motion`` without shape rates or planting; ``original`` is
        the emphasis result's; ``emphasised`` has a key at every grid frame; no sites.
    """
    result = caf.result
    motion = without_shape_or_planting(result.motion)
    names = {name: i for i, name in enumerate(motion.skeleton.names)}
    keys = list(result.keys)
    count = len(keys)
    grid = caf.frames
    if count:
        objs = np.array([names[obj] for obj, _ in keys], dtype=np.intp)
        axes = np.array([AXES.index(axis) for _, axis in keys], dtype=np.intp)
        # The keys' own curve (not the capture layer): sample() adds the capture on top of
        # ``emphasised - original``, so the filter's change rides on whatever is shown.
        through_keys = result.original.evaluate(grid, motion.interpolant)  # (C, S)
        values = through_keys + caf.offset[:, objs, axes].T
    else:
        values = np.zeros((0, grid.size))
    emphasised = PackedCurves(
        np.tile(grid, count), np.ascontiguousarray(values).reshape(-1),
        np.arange(count + 1, dtype=np.intp) * grid.size, None,
    )
    empty = np.zeros(0, dtype=np.intp)
    sites = PackedSites(empty, np.zeros(0, dtype=np.int8), empty.copy(), np.zeros(0), np.zeros(0))
    return EmphasisResult(motion, keys, result.original, emphasised, sites)
