"""One edit's change: which rotation and translation channels, which objects' settings, which
site controls, and whether the capture, the interpolant or the frame rate changed.

Every incremental path (``engine.method.emphasis.emphasize_after``, the spliced sample
plans of ``engine.method.sampling``, the effective flags, the CAF refilter) reads the same
:class:`MotionChange` instead of each diffing the two motions again, and decides with the
one :func:`past_half` whether to splice or to redo everything.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from engine.model.curves import Interpolant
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

    What equation 7 and the sampler read besides: ``translated``, the translation channels
    whose objects differ (or that one motion has and the other not), in skeleton order;
    ``reshaped``, the objects whose shape settings differ (:func:`shape_settings`);
    ``capture_changed`` (another capture object), ``interpolant_changed`` and
    ``fps_changed``; ``interpolant``, the interpolant after the edit; ``names``, the
    skeleton's objects; ``before``, the motion edited.
    """

    keys: tuple[ChannelKey, ...]
    edited: tuple[int, ...]
    retuned: frozenset[str]
    recontrolled: tuple[int, ...]
    redo: tuple[int, ...]
    translated: tuple[ChannelKey, ...] = ()
    reshaped: frozenset[str] = frozenset()
    capture_changed: bool = False
    interpolant_changed: bool = False
    fps_changed: bool = False
    interpolant: Interpolant = "pchip"
    names: tuple[str, ...] = ()
    #: The motion before the edit (identity only: which edit this record describes).
    before: Motion | None = field(default=None, compare=False, repr=False)

    def is_from(self, motion: Motion) -> bool:
        """Whether this is the change of an edit of ``motion`` (the very object)."""
        return self.before is motion

    @property
    def everything(self) -> bool:
        """Past half of the channels redone (:func:`past_half`): one pass over all of them."""
        return past_half(len(self.redo), len(self.keys))

    def edited_keys(self) -> list[ChannelKey]:
        """The keys of the :attr:`edited` channels."""
        return [self.keys[c] for c in self.edited]

    def resourced_objects(self) -> frozenset[str]:
        """The objects whose equation-7 inputs may differ (shape emphasis reads an object's own
        rotation and translation channels, the capture, the interpolant and the frame rate):
        every object when the capture, interpolant or frame rate changed."""
        if self.capture_changed or self.interpolant_changed or self.fps_changed:
            return frozenset(self.names)
        return frozenset(self.keys[c][0] for c in self.edited).union(obj for obj, _axis in self.translated)

    @property
    def shapes_unchanged(self) -> bool:
        """Whether shape emphasis must come out the same (equation 7 reads nothing that changed:
        :func:`engine.method.shape_emphasis.same_shape_inputs` of the two motions)."""
        return not (self.edited or self.translated or self.reshaped or self.capture_changed
                    or self.interpolant_changed or self.fps_changed)

    @property
    def touched_objects(self) -> frozenset[str]:
        """The objects whose curves or emphasis the edit may have changed (an edited, retuned or
        recontrolled channel's object, a translated object, a reshaped object); every object
        when the capture, interpolant or frame rate changed. What a view redraws."""
        return (self.resourced_objects().union(self.keys[c][0] for c in self.redo)
                .union(self.retuned).union(self.reshaped))


    def untouched_channels(self) -> frozenset[ChannelKey]:
        """The rotation channels whose keys, angle emphasis, sites and settings the edit left
        alone (not redone, their object neither retuned nor reshaped; none when the capture,
        the interpolant or the frame rate changed): what a view of the curves need not
        compare again."""
        if self.capture_changed or self.interpolant_changed or self.fps_changed:
            return frozenset()
        redo = set(self.redo)
        objects = self.retuned | self.reshaped
        return frozenset(key for c, key in enumerate(self.keys) if c not in redo and key[0] not in objects)


    def unangled_channels(self) -> frozenset[ChannelKey]:
        """The rotation channels whose keys, angle emphasis and sites the edit left alone, though
        their object's shape settings may differ (:meth:`untouched_channels` and the channels of
        objects only reshaped, as by a shape-rate slider; none when the capture, the
        interpolant or the frame rate changed): a view of the curves need not compare them
        again, only take their settings."""
        if self.capture_changed or self.interpolant_changed or self.fps_changed:
            return frozenset()
        redo = set(self.redo)
        return frozenset(key for c, key in enumerate(self.keys)
                         if c not in redo and key[0] not in self.retuned)

    def unshaped_objects(self) -> frozenset[str]:
        """The objects whose shape emphasis (size keys) the edit cannot have changed: neither
        their equation-7 inputs (:meth:`resourced_objects`) nor their shape settings."""
        return frozenset(self.names) - self.resourced_objects() - self.reshaped


def shape_settings(settings: EmphasisSettings) -> tuple[float, bool, bool]:
    """What shape emphasis (equation 7) reads of ``settings`` (shape rate, stretch, squash)."""
    return (settings.shape_rate, settings.stretch, settings.squash)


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
    reshaped: frozenset[str] = frozenset()
    names = after.skeleton.names
    if before.settings is not after.settings or before.overrides is not after.overrides:
        # (The same settings objects, as after a key edit, retune nothing; with equal global
        # settings only the objects with their own settings in either motion can differ.)
        candidates = names if before.settings != after.settings else [
            name for name in names if name in before.overrides or name in after.overrides]
        pairs = [(name, after.settings_for(name), before.settings_for(name)) for name in candidates]
        retuned = frozenset(name for name, a, b in pairs if angle_settings(a) != angle_settings(b))
        reshaped = frozenset(name for name, a, b in pairs if shape_settings(a) != shape_settings(b))
    recontrolled = tuple(sorted(_recontrolled(after, before, keys)))
    redo = tuple(sorted(set(edited).union(c for c, (obj, _axis) in enumerate(keys) if obj in retuned)
                        .union(recontrolled)))
    translated: tuple[ChannelKey, ...] = ()
    if before.translations is not after.translations:
        moved = {k for k in {*before.translations, *after.translations}
                 if before.translations.get(k) is not after.translations.get(k)}
        if moved:
            translated = tuple(k for k in after.translation_keys() if k in moved) + tuple(
                k for k in before.translation_keys() if k in moved and k not in after.translations)
    return MotionChange(tuple(keys), edited, retuned, recontrolled, redo, translated, reshaped,
                        before.capture is not after.capture, before.interpolant != after.interpolant,
                        before.fps != after.fps, after.interpolant, tuple(names), before)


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


def edit_change(before: Motion, after: Motion) -> MotionChange | None:
    """The :class:`MotionChange` of the edit from ``before`` to ``after`` over ``before``'s
    rotation channels, or None when no record describes it (:func:`same_channel_set` fails:
    another skeleton, channel set or loop: everything is new)."""
    if not same_channel_set(before, after):
        return None
    return motion_change(before, after, before.channel_keys())
