"""One edited motion's incremental emphasis: the latest result and the way to the next.

An editor (the studio's document, the Blender add-on) holds one :class:`EditSession` per
motion it edits and hands it every new version of the motion (:meth:`EditSession.emphasize`);
the session re-runs the filter on what the edit changed only
(:func:`engine.method.emphasis.emphasize_after`: the splices of the angle emphasis, the
shape work, the effective-site flags and the sample plan) and keeps the result for the next
edit. The result's :class:`~engine.incremental.work.ResultWork` (shape work, effective
flags, the sample plan and what sampling computed of it) is the record the next edit's
work is built from; the session holds it through the latest result. Every value it
returns equals a fresh :func:`~engine.method.emphasis.emphasize` of the
same motion (the incremental property tests in ``tests/engine/method`` check it bit for bit).

This module sits above :mod:`engine.method` (it drives the filter); :mod:`engine.incremental.change`
sits below it (the filter reads the :class:`~engine.incremental.change.MotionChange` of an edit),
:mod:`engine.incremental.work` between the equations and :mod:`engine.method.emphasis`.
"""

from __future__ import annotations

import numpy.typing as npt

from engine.incremental.change import MotionChange
from engine.method.emphasis import EmphasisResult, emphasize_after, emphasize_changed
from engine.method.sampling import SampledMotion, sample
from engine.model.motion import Motion


class EditSession:
    """The emphasis of the motion being edited, kept from one edit to the next.

    Not thread-safe: one caller at a time (the studio's GUI thread). The results it hands
    out are never modified by later edits.
    """

    def __init__(self) -> None:
        self._result: EmphasisResult | None = None

    @property
    def result(self) -> EmphasisResult | None:
        """The latest result (None before the first :meth:`emphasize`)."""
        return self._result

    def emphasize(self, motion: Motion, change: MotionChange | None = None) -> EmphasisResult:
        """The emphasis of ``motion`` (not modified), computed from the latest result's work.

        Parameters
        ----------
        motion
            The motion to emphasise.
        change
            The edit that made ``motion``, when the caller computed it
            (:func:`~engine.incremental.change.edit_change`): used when it is the edit of the
            latest result's motion, so the record is computed once per edit; else (None, or
            another edit's) the session computes its own.

        Returns
        -------
        EmphasisResult
            Equal in every value to ``emphasize(motion)``; the latest result itself when it
            was computed for this very motion object. It becomes the latest result.
        """
        previous = self._result
        if previous is None or previous.motion is not motion:
            if (previous is not None and change is not None and change.is_from(previous.motion)
                    and change.keys == tuple(previous.keys)):
                previous = self._result = emphasize_changed(motion, previous, change)
            else:
                previous = self._result = emphasize_after(motion, previous)
        return previous

    def sample(self, frames: npt.ArrayLike) -> SampledMotion:
        """:func:`engine.method.sampling.sample` of the latest result at ``frames`` (one frame
        goes through the one-frame path). The caller guarantees :meth:`emphasize` was called."""
        if self._result is None:
            raise ValueError("EditSession.sample before any emphasize")
        return sample(self._result, frames)

    def forget(self) -> None:
        """Drop the latest result (a different motion was opened: nothing of it is reusable)."""
        self._result = None
