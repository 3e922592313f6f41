"""The Cartoon Animation Filter after an edit: refilter only what the edit changed.

:func:`engine.method.caf.cartoon_filter_motion` samples every channel at every frame,
finds every channel's automatic width and filters them all: too slow to run per gesture
step on a capture-sized motion (``docs/benchmarks.md``). :func:`refilter_after` reuses an
earlier :class:`~engine.method.caf.CafResult`:

- the filter's change is ``-A (x conv LoG_sigma)``, linear in the strength ``A``: a
  strength change rescales the earlier change (no filtering);
- the filter reads only the unemphasised curves, which no rate, switch or preset
  changes: such edits reuse the earlier change as it is;
- a channel whose unemphasised keys changed (a key moved, inserted, deleted) is
  sampled, given its automatic width and filtered alone; the other channels keep theirs
  (their widths are cached in the result).

It falls back to the full pass when the grid or the channel set differ, when the
user's width changed, when the earlier strength was 0 (nothing to rescale) and for
motions that carry a capture (whose unemphasised curve is the capture layer). The
result equals :func:`~engine.method.caf.cartoon_filter_motion`'s to rounding (the FFT length
follows the widest width filtered; tests check 1e-9 degrees on the demos, the benchmark 1e-6 on its
capture-sized motion).
"""

from __future__ import annotations

import numpy as np

from engine.incremental.change import motion_change
from engine.method.caf import (
    MAX_SIGMA_SECONDS,
    CafResult,
    CafSettings,
    cartoon_filter_many,
    cartoon_filter_motion,
    dominant_sigmas,
    grid_step,
)
from engine.method.emphasis import EmphasisResult
from engine.model.curves import PackedCurves
from engine.model.motion import ChannelKey
from engine.model.skeleton import AXES


def changed_channels(before: EmphasisResult, after: EmphasisResult) -> list[ChannelKey] | None:
    """The channels whose unemphasised keys differ between the two results.

    None when the two cannot be compared channel by channel (a different channel set, a
    capture on either motion, a different interpolant or skeleton).
    """
    a, b = before.motion, after.motion
    if (a.capture is not None or b.capture is not None or a.skeleton is not b.skeleton
            and a.skeleton != b.skeleton or a.interpolant != b.interpolant or before.keys != after.keys):
        return None
    # Only the channels the edit replaced can differ (MotionChange.edited: the record the
    # result was computed with when it is of this edit); of those, the ones whose keys differ
    # in value (an undo may bring back equal keys).
    change = after.change
    if change is None or not change.is_from(a):
        change = motion_change(a, b, after.keys)
    return [after.keys[c] for c in change.edited if before.original.channel(c) != after.original.channel(c)]


def refilter_after(previous: CafResult | None, result: EmphasisResult,
                   settings: CafSettings | None = None) -> CafResult:
    """The filter on ``result`` with ``settings`` (default: ``previous``'s), reusing ``previous``.

    Parameters
    ----------
    previous
        An earlier result of the filter (of :func:`cartoon_filter_motion` or of this
        function), or None for the full pass.
    result
        The emphasis result after the edit (its unemphasised curves are filtered).
    settings
        The filter's settings; None keeps ``previous``'s.

    Returns
    -------
    CafResult
        Equal, to rounding, to ``cartoon_filter_motion(result, settings)``.
    """
    if settings is None:
        settings = previous.settings if previous is not None else CafSettings()
    if previous is None or settings.sigma != previous.settings.sigma or previous.settings.strength == 0.0:
        return cartoon_filter_motion(result, settings)
    motion = result.motion
    if (motion.frame_range() != previous.motion.frame_range() or grid_step(settings) != previous.step
            or motion.fps != previous.motion.fps):
        return cartoon_filter_motion(result, settings)
    changed = changed_channels(previous.result, result)
    if changed is None:
        return cartoon_filter_motion(result, settings)
    scale = settings.strength / previous.settings.strength
    offset = previous.offset * scale if scale != 1.0 else previous.offset
    sigmas = dict(previous.sigmas)
    if changed:
        offset = np.array(offset, copy=True)
        index = {key: c for c, key in enumerate(result.keys)}
        names = {name: i for i, name in enumerate(motion.skeleton.names)}
        picked = PackedCurves.from_channels([result.original.channel(index[k]) for k in changed])
        rows = picked.evaluate(previous.frames, motion.interpolant)  # (C, S)
        objs = np.array([names[obj] for obj, _ in changed], dtype=np.intp)
        axes = np.array([AXES.index(axis) for _, axis in changed], dtype=np.intp)
        if settings.sigma is None:
            widths = dominant_sigmas(rows, previous.step, max_sigma=motion.fps * MAX_SIGMA_SECONDS)
        else:
            still = np.ptp(rows, axis=1) == 0.0
            widths = [None if flat else settings.sigma for flat in still.tolist()]
        offset[:, objs, axes] = 0.0
        moving = [k for k, w in enumerate(widths) if w is not None]
        if moving and settings.strength > 0.0:
            chosen = rows[moving]
            change = cartoon_filter_many(chosen, [w for w in widths if w is not None], settings.strength,
                                         previous.step) - chosen
            offset[:, objs[moving], axes[moving]] = change.T
        sigmas.update(zip(changed, widths, strict=True))
    return CafResult(result, settings, previous.frames, previous.step, offset, sigmas)
