"""One edit's change: which rotation channels, which objects' settings, which site controls.

Every incremental path (``engine.method.emphasis.emphasize_after``, the spliced sample
plans of ``engine.method.sampling``, the effective flags, the CAF refilter) reads the same
:class:`MotionChange` instead of each diffing the two motions again, and decides with the
one :func:`past_half` whether to splice or to redo everything.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from engine.model.loops import loop_span
from engine.model.motion import ChannelKey, Motion
from engine.model.settings import EmphasisSettings

#: Past this fraction of the channels an incremental step redoes everything in one
#: packed pass instead of splicing channel by channel (both give the same values; the
#: packed pass is cheaper once most channels change, as a rate slider changes them all).
REDO_ALL_FRACTION = 0.5


def past_half(changed: int, total: int) -> bool:
    """Whether ``changed`` of ``total`` items is more than :data:`REDO_ALL_FRACTION` of them:
    the one test for "redo everything" of every incremental path."""
    return changed > REDO_ALL_FRACTION * total


def angle_settings(settings: EmphasisSettings) -> tuple[float, float, bool, bool, bool, str]:
    """What angle emphasis reads of ``settings`` (rates, effect switches, spacing)."""
    return (settings.t_rate, settings.a_rate, settings.anticipation, settings.turn, settings.reaction,
            settings.spacing)


@dataclass(frozen=True)
class MotionChange:
    """What an edit changed between two motions of one skeleton and channel set.

    ``edited``: the rotation channels (indices into ``keys``, increasing) whose channel
    objects differ; ``retuned``: the objects whose angle settings differ
    (:func:`angle_settings`); ``recontrolled``: the channels whose site controls differ;
    ``redo``: their union, the channels whose angle emphasis is recomputed.
    """

    keys: tuple[ChannelKey, ...]
    edited: tuple[int, ...]
    retuned: frozenset[str]
    recontrolled: tuple[int, ...]
    redo: tuple[int, ...]

    @property
    def everything(self) -> bool:
        """Past half of the channels redone (:func:`past_half`): one pass over all of them."""
        return past_half(len(self.redo), len(self.keys))

    def edited_keys(self) -> list[ChannelKey]:
        """The keys of the :attr:`edited` channels."""
        return [self.keys[c] for c in self.edited]


def same_channel_set(before: Motion, after: Motion) -> bool:
    """Whether a :class:`MotionChange` describes the edit: the same skeleton object, the same
    rotation channel names and the same loop (a loop switched on or off, or a new period,
    changes every wrapping channel's neighbours across the seam)."""
    return (before.skeleton is after.skeleton and before.rotations.keys() == after.rotations.keys()
            and loop_span(before) == loop_span(after))


def motion_change(before: Motion, after: Motion, keys: Sequence[ChannelKey]) -> MotionChange:
    """The change from ``before`` to ``after`` over the rotation channels ``keys``.

    Parameters
    ----------
    before, after
        Two motions with the same skeleton and rotation channel names (the caller's
        obligation, :func:`same_channel_set`); not modified.
    keys
        The channels, in the order the indices of the record refer to.

    Returns
    -------
    MotionChange
        Channel objects compared by identity (motions are immutable: an edit replaces the
        channels it changes), settings and site controls by value.
    """
    edited = tuple(c for c, key in enumerate(keys) if after.rotations[key] is not before.rotations[key])
    retuned: frozenset[str] = frozenset()
    if before.settings is not after.settings or before.overrides is not after.overrides:
        # (The same settings objects, as after a key edit, retune nothing.)
        retuned = frozenset(name for name in after.skeleton.names if angle_settings(after.settings_for(name))
                            != angle_settings(before.settings_for(name)))
    recontrolled = tuple(sorted(_recontrolled(after, before, keys)))
    redo = tuple(sorted(set(edited).union(c for c, (obj, _axis) in enumerate(keys) if obj in retuned)
                        .union(recontrolled)))
    return MotionChange(tuple(keys), edited, retuned, recontrolled, redo)


def _recontrolled(motion: Motion, before: Motion, keys: Sequence[ChannelKey]) -> set[int]:
    """The channels (indices into ``keys``) whose site controls differ between the motions."""
    if not motion.site_controls and not before.site_controls:
        return set()
    changed = {obj for obj in {*motion.site_controls, *before.site_controls}
               if motion.site_controls.get(obj, ()) != before.site_controls.get(obj, ())}
    if not changed:
        return set()
    return {c for c, (obj, axis) in enumerate(keys) if obj in changed
            and [x for x in motion.site_controls.get(obj, ()) if x.axis == axis]
            != [x for x in before.site_controls.get(obj, ()) if x.axis == axis]}
