"""The work record of one emphasis result: what is computed of it on first use, and what the
next edit's result takes over from it.

An :class:`~engine.method.emphasis.EmphasisResult` is plain immutable data (the motion, the
channels, the unemphasised and emphasised curves, the sites, the edit it came from). What
the filter derives from it only when asked (shape emphasis, equation 7; the effective-site
flags; the sample plan and what sampling computed of it) is kept in one :class:`ResultWork`
the result is made with: a fresh one for a one-off :func:`~engine.method.emphasis.emphasize`,
or, in an :class:`~engine.incremental.session.EditSession`, one built by :func:`next_work`
from the previous result's work and the edit's :class:`~engine.incremental.change.MotionChange`
(the shape work of the objects the edit left alone, the effective flags of the channels it
did not redo, the sample plan to splice from). Nothing is ever assigned to a result.

This module sits above the equations' modules and the sampler of :mod:`engine.method` (it
calls them) and below :mod:`engine.method.emphasis` (which makes results with it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from engine.incremental.change import MotionChange
from engine.method.angle_emphasis import ZERO_TOLERANCE, PackedSites, Site, site_records
from engine.method.effective import effective_sites, site_bases
from engine.method.planting import PlantMemo
from engine.method.sampling import PlanMemo, SamplePlan, plan_sampling, spliced_plan
from engine.method.shape_emphasis import (
    ObjectShape,
    PreparedShape,
    ShapeInputs,
    ShapeWork,
    all_shape_inputs,
    object_shape,
    object_shape_again,
    prepared_shape,
    same_shape_inputs,
    same_sources,
    shape_settings,
    shape_sources,
    shape_work,
    shape_work_after,
)
from engine.model.curves import FloatArray, PackedCurves
from engine.model.motion import ChannelKey, Motion
from engine.types import BoolArray

_ShapeSettings = tuple[float, bool, bool]
_KnownInputs = tuple[tuple[object, ...], ShapeInputs | None]
_KnownShape = tuple[_ShapeSettings, ShapeInputs, ObjectShape, PreparedShape]


class WorkedResult(Protocol):
    """What a :class:`ResultWork` reads of its result (:class:`engine.method.emphasis.EmphasisResult`,
    which imports this module: the fields named instead of an import back)."""

    @property
    def motion(self) -> Motion: ...

    @property
    def keys(self) -> list[ChannelKey]: ...

    @property
    def original(self) -> PackedCurves: ...

    @property
    def emphasised(self) -> PackedCurves: ...

    @property
    def packed_sites(self) -> PackedSites: ...

    @property
    def shapes(self) -> Mapping[str, ObjectShape]: ...

    @property
    def work(self) -> ResultWork: ...

    def sample_plan(self) -> tuple[SamplePlan, PlanMemo]: ...


@dataclass(frozen=True, eq=False, kw_only=True)
class Inherited:
    """What a result's work takes over from an earlier result's (built by :func:`next_work`,
    given to :class:`ResultWork` when it is made). Never modified.

    ``shapes``: the earlier result's computed shape emphasis when equation 7 reads nothing
    that changed (shared whole); ``known_inputs`` / ``known_shapes`` / ``known_work``: per
    object, equation 7's inputs with the motion parts they came from, its size keys with the
    shape settings and inputs they came from, and a key drag's intermediates (ShapeWork);
    ``prior_work``: per object the edit changed, the earlier result's intermediates (None: it
    kept none); ``site_effective``: the effective flags, shared or spliced; ``base_hint``: an
    earlier result's original curves, sites and site bases, reused when this result has the
    same; ``plan_base``: an earlier result's sample plan and memo and the channels whose
    emphasis differs from it (see :func:`next_plan_base`); ``plants``: what planting
    remembered across the earlier results' samples (shared along a session).
    """

    shapes: dict[str, ObjectShape] | None = None
    known_inputs: Mapping[str, _KnownInputs] = field(default_factory=dict)
    known_shapes: Mapping[str, _KnownShape] = field(default_factory=dict)
    known_work: Mapping[str, ShapeWork] = field(default_factory=dict)
    prior_work: Mapping[str, ShapeWork | None] = field(default_factory=dict)
    site_effective: BoolArray | None = None
    base_hint: tuple[PackedCurves, PackedSites, FloatArray] | None = None
    plan_base: tuple[SamplePlan, PlanMemo, frozenset[int]] | None = None
    plants: PlantMemo | None = None


NOTHING_INHERITED = Inherited()


class ResultWork:
    """What the filter computes of one result on first use, kept for it and for the next edit.

    Made with the result (one per result, never shared between two); its methods take that
    result. Not thread-safe: one caller at a time (the studio's GUI thread, a CLI command).
    Every value it hands out equals the one computed afresh from the result's data, bit for
    bit (the incremental property tests check it).
    """

    __slots__ = ("_base_hint", "_known_inputs", "_known_shapes", "_known_work", "_memo", "_plan",
                 "_plan_base", "_plants", "_prior_work", "_records", "_shapes", "_site_bases",
                 "_site_effective")

    def __init__(self, inherited: Inherited = NOTHING_INHERITED) -> None:
        # Per object, equation 7's inputs with the motion parts they were computed from,
        # and the size keys with the shape settings and inputs they came from: filled by
        # shapes(), starting from what an earlier result shared (see Inherited).
        self._known_inputs: dict[str, _KnownInputs] = dict(inherited.known_inputs)
        self._known_shapes: dict[str, _KnownShape] = dict(inherited.known_shapes)
        # Per object the edit from an earlier result changed (a key drag), its intermediates
        # (ShapeWork): kept so the next edit recomputes only what its channel feeds; and,
        # until the shapes are computed, the earlier result's (None: it kept none).
        self._known_work: dict[str, ShapeWork] = dict(inherited.known_work)
        self._prior_work: dict[str, ShapeWork | None] = dict(inherited.prior_work)
        self._shapes: dict[str, ObjectShape] | None = inherited.shapes
        self._site_effective: BoolArray | None = inherited.site_effective
        # The unemphasised angle at each site's time (what the effective flags compare the
        # control point with) and an earlier result's original curves, sites and those
        # angles, reused when this result has the same (a change of a_rate moves the control
        # points, not their times).
        self._site_bases: FloatArray | None = None
        self._base_hint: tuple[PackedCurves, PackedSites, FloatArray] | None = inherited.base_hint
        # The sample plan and what sampling computed of it; until it is built, an earlier
        # result's plan, memo and the channels whose emphasis differs from it (never a chain).
        self._plan: SamplePlan | None = None
        self._memo: PlanMemo | None = None
        self._plan_base: tuple[SamplePlan, PlanMemo, frozenset[int]] | None = inherited.plan_base
        self._records: tuple[Site, ...] | None = None
        # What planting remembers across samples: an earlier result's, along a session.
        self._plants = PlantMemo() if inherited.plants is None else inherited.plants

    # -- what a result derives ----------------------------------------------------------
    def site_records(self, result: WorkedResult) -> tuple[Site, ...]:
        """:attr:`EmphasisResult.sites <engine.method.emphasis.EmphasisResult.sites>` of ``result``."""
        if self._records is None:
            self._records = tuple(site_records(result.packed_sites, result.keys))
        return self._records

    def sampling(self, result: WorkedResult) -> tuple[SamplePlan, PlanMemo]:
        """What :func:`~engine.method.sampling.sample` needs of ``result`` that does not depend on
        the frames (built, or spliced from an earlier plan, on first use) and its memo."""
        if self._plan is None or self._memo is None:
            base, self._plan_base = self._plan_base, None
            made = None if base is None else spliced_plan(result, *base, plants=self._plants)
            if made is None:
                made = plan_sampling(result), PlanMemo(plants=self._plants)
            self._plan, self._memo = made
        return self._plan, self._memo

    def plan_base(self) -> SamplePlan | None:
        """The earlier result's plan :meth:`sampling` will splice its own from (None: none, or
        the plan is built)."""
        return None if self._plan_base is None else self._plan_base[0]

    def built_plan(self) -> tuple[SamplePlan, PlanMemo] | None:
        """The sample plan and memo if :meth:`sampling` built them, else None."""
        return None if self._plan is None or self._memo is None else (self._plan, self._memo)

    def site_effective(self, result: WorkedResult) -> BoolArray:
        """:attr:`EmphasisResult.site_effective <engine.method.emphasis.EmphasisResult.site_effective>`
        of ``result`` (computed on first use)."""
        if self._site_effective is None:
            self._site_effective = self._compute_site_effective(result)
        return self._site_effective

    def known_site_effective(self) -> BoolArray | None:
        """The effective flags if computed (or shared), else None."""
        return self._site_effective

    def _compute_site_effective(self, result: WorkedResult) -> BoolArray:
        s = result.packed_sites
        hint, self._base_hint = self._base_hint, None
        bases = None
        if hint is not None:
            original, sites, known = hint
            if original is result.original and all(
                    np.array_equal(a, b) for a, b in ((s.time, sites.time), (s.channel, sites.channel),
                                                      (s.key, sites.key), (s.kind, sites.kind))):
                bases = known  # the same curves at the same times: the same angles
        if bases is None:
            bases = site_bases(result.original, s.channel, s.kind, s.key, s.time, result.motion.interpolant)
            bases.flags.writeable = False
        self._site_bases = bases
        # effective_sites' comparison, on the angles (the same operations, so the same flags).
        flags = np.asarray(np.abs(np.asarray(s.angle, dtype=np.float64) - bases) > ZERO_TOLERANCE)
        flags.flags.writeable = False
        return flags

    def shapes(self, result: WorkedResult) -> dict[str, ObjectShape]:
        """:attr:`EmphasisResult.shapes <engine.method.emphasis.EmphasisResult.shapes>` of
        ``result`` (computed on first use, from the inherited shape work where it applies)."""
        if self._shapes is None:
            self._shapes = self._compute_shapes(result)
        return self._shapes

    def _compute_shapes(self, result: WorkedResult) -> dict[str, ObjectShape]:
        motion = result.motion
        objects = list(dict.fromkeys(obj for obj, _axis in result.keys))
        missing = [obj for obj in objects if obj not in self._known_inputs]
        prior, self._prior_work = self._prior_work, {}
        batch = []
        for obj in missing:
            if obj not in prior:
                batch.append(obj)
                continue
            # Edited since the earlier result: from its work when that applies, and keep
            # this one's for the next edit.
            earlier = prior[obj]
            done = None if earlier is None else shape_work_after(motion, obj, earlier)
            inputs, work = shape_work(motion, obj) if done is None else done
            if work is not None:
                self._known_work[obj] = work
            self._known_inputs[obj] = (shape_sources(motion, obj), inputs)
        for obj, inputs in all_shape_inputs(motion, batch).items():
            self._known_inputs[obj] = (shape_sources(motion, obj), inputs)
        shapes: dict[str, ObjectShape] = {}
        for obj in objects:
            inputs = self._known_inputs[obj][1]
            if inputs is None:
                continue
            wanted = shape_settings(motion.settings_for(obj))
            known = self._known_shapes.get(obj)
            if known is None or known[0] != wanted or known[1] is not inputs:
                settings = motion.settings_for(obj)
                # The same inputs: a shape-rate or switch change; else new inputs (an edit).
                same = known if known is not None and known[1] is inputs else None
                prepared = prepared_shape(inputs) if same is None else same[3]
                shape = object_shape_again(inputs, settings, None if same is None else same[2], prepared)
                if shape is None:
                    shape = object_shape(inputs, settings)
                known = (wanted, inputs, shape, prepared)
                self._known_shapes[obj] = known
            shapes[obj] = known[2]
        return shapes

    def kept_shape_work(self) -> frozenset[str]:
        """The objects whose key-drag intermediates (ShapeWork) this work keeps for the next edit."""
        return frozenset(self._known_work)


# -- the next edit's work -------------------------------------------------------------------
def next_work(motion: Motion, previous: WorkedResult, change: MotionChange | None,
              redo: Sequence[int] | None = None, sub: PackedCurves | None = None,
              sites: PackedSites | None = None) -> ResultWork:
    """The work of ``motion``'s result, taking over what applies of ``previous``'s.

    Parameters
    ----------
    motion
        The motion of the new result (not modified).
    previous
        The earlier result (not modified; its work is read, never changed but for what it
        computes on first use).
    change
        The edit from ``previous.motion`` to ``motion`` (None: another skeleton or channel
        set, or another loop: only the shape work of unchanged objects is shared).
    redo, sub, sites
        With ``change``: the channels whose angle emphasis was recomputed (``change.redo``),
        and, when fewer than all, their unemphasised curves ``sub`` and new sites ``sites``
        (channel ``j`` being ``redo[j]``), for the effective flags; ``sub`` None: every
        channel was redone (one pass), the flags are computed afresh (with the site bases
        of ``previous`` as a hint).
    """
    shared = replace(_shared_shape_work(motion, previous, change), plants=previous.work._plants)
    if change is None or redo is None:
        return ResultWork(shared)
    work = previous.work
    plan_base = next_plan_base(work, redo)
    if redo and sub is None:
        hint = None
        if work._site_bases is not None:
            hint = (previous.original, previous.packed_sites, work._site_bases)
        return ResultWork(replace(shared, plan_base=plan_base, base_hint=hint))
    effective = _inherited_effective(change, previous, redo, sub, sites)
    return ResultWork(replace(shared, site_effective=effective, plan_base=plan_base))


def _shared_shape_work(motion: Motion, previous: WorkedResult, change: MotionChange | None) -> Inherited:
    """What the shape emphasis of ``motion`` takes over from ``previous``: its computed shapes
    whole when equation 7 reads nothing that changed; else its equation-7 inputs of every
    object whose sources are ``motion``'s too, its size keys of those whose shape settings
    also agree, and the earlier work of the objects edited (see
    :func:`engine.method.emphasis.emphasize_after`). With the edit's ``change``, the objects
    equation 7 reads anew are those it names (:meth:`MotionChange.reshaped_objects`); without
    one, each object's sources are compared."""
    work = previous.work
    if work._shapes is not None and (same_shape_inputs(previous.motion, motion) if change is None
                                     else change.shapes_unchanged):
        return Inherited(shapes=work._shapes, known_inputs=work._known_inputs,
                         known_shapes=work._known_shapes, known_work=work._known_work)
    names = set(motion.skeleton.names)
    known_inputs: dict[str, _KnownInputs] = {}
    known_shapes: dict[str, _KnownShape] = {}
    prior_work: dict[str, ShapeWork | None] = {}
    resourced = None if change is None else change.resourced_objects()
    for obj, (sources, inputs) in work._known_inputs.items():
        if obj not in names:
            continue
        unchanged = (obj not in resourced if resourced is not None
                     else same_sources(sources, shape_sources(motion, obj)))
        if unchanged:
            known_inputs[obj] = (sources, inputs)
            known = work._known_shapes.get(obj)
            if known is not None:
                known_shapes[obj] = known
        else:
            # Edited: the earlier work, if any, for the shapes (only the objects of the
            # latest edit keep theirs, so at most a few records live).
            prior_work[obj] = work._known_work.get(obj)
    return Inherited(known_inputs=known_inputs, known_shapes=known_shapes, prior_work=prior_work)


def next_plan_base(work: ResultWork,
                   redo: Sequence[int]) -> tuple[SamplePlan, PlanMemo, frozenset[int]] | None:
    """The sample plan (and its memo) a result re-emphasising channels ``redo`` of the result
    of ``work`` may splice its own from: that result's plan when it was built, else the one it
    would have spliced from, with the channels redone since (so a work holds at most one
    earlier plan, never a chain of results); None when there is none. Past half of the
    channels the splice replaces the emphasised rotations whole (a rate change)."""
    if work._plan is not None and work._memo is not None:
        return work._plan, work._memo, frozenset(redo)
    if work._plan_base is not None:
        plan, memo, before = work._plan_base
        return plan, memo, before.union(redo)
    return None


def _inherited_effective(change: MotionChange, previous: WorkedResult, redo: Sequence[int],
                         sub: PackedCurves | None, sites: PackedSites | None) -> BoolArray | None:
    """The effective flags of the new result from ``previous``'s, when those were computed (else
    None: computed in full when first asked for): a site's flag reads only its own channel's
    keys and the interpolant, so the flags of the channels not redone are shared and those of
    the ``redo`` channels (keys ``sub``, sites ``sites``, channel j being ``redo[j]``) computed
    alone and spliced in."""
    known = previous.work._site_effective
    if known is None or change.interpolant_changed:
        return None
    if not redo:
        return known
    assert sub is not None and sites is not None
    fresh = effective_sites(sub, sites.channel, sites.kind, sites.key, sites.time, sites.angle,
                            change.interpolant, ZERO_TOLERANCE)
    chosen = np.asarray(redo, dtype=np.intp)
    old, new = previous.packed_sites.channel, sites.channel
    bounds = np.searchsorted(old, np.stack([chosen, chosen + 1]).T.reshape(-1))
    new_bounds = np.searchsorted(new, np.arange(chosen.size + 1))
    parts, at = [], 0
    for j in range(chosen.size):
        parts += [known[at: int(bounds[2 * j])], fresh[int(new_bounds[j]): int(new_bounds[j + 1])]]
        at = int(bounds[2 * j + 1])
    parts.append(known[at:])
    flags = np.concatenate(parts)
    flags.flags.writeable = False
    return flags
