"""The paper's emphasis method: angle emphasis (equations 1-6) and shape emphasis (7).

Angle emphasis, per channel (paper section 3.1, Fig. 3):

(a) classify every key from the angle differences around it
    (:func:`classify_keys`): start, stop, reversal, pass-through or hold;
(b) compute a control point for each start (anticipation, eqs. 1-2), stop
    (reaction, eqs. 3-4) and reversal (turn, eqs. 5-6);
(c) interpolate keys and control points with the same interpolant as the
    unemphasised curve.

Shape emphasis, per object (paper section 3.2): size keys by equation 7 at the
object's key times, the sign from whether the joint opens or closes.

Everything runs on :class:`~engine.model.curves.PackedCurves`, all channels at once.
Sampling the result (:func:`sample`) lives in :mod:`engine.method.sampling` and is
re-exported here, where callers have always found it.
Decisions on what the paper leaves open are documented in ``docs/method.md``
and restated where they are made below.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from engine.incremental.change import MotionChange, motion_change, same_channel_set
from engine.method.angle_emphasis import KEY_CLASSES as KEY_CLASSES
from engine.method.angle_emphasis import SHARED_GAP as SHARED_GAP
from engine.method.angle_emphasis import SITE_KINDS as SITE_KINDS
from engine.method.angle_emphasis import ZERO_TOLERANCE as ZERO_TOLERANCE
from engine.method.angle_emphasis import ChannelEmphasis as ChannelEmphasis
from engine.method.angle_emphasis import KeyClass as KeyClass
from engine.method.angle_emphasis import Site as Site
from engine.method.angle_emphasis import SiteArrays as SiteArrays
from engine.method.angle_emphasis import SiteKind as SiteKind
from engine.method.angle_emphasis import _PackedSites as _PackedSites
from engine.method.angle_emphasis import _site_records as _site_records
from engine.method.angle_emphasis import _spliced_curves as _spliced_curves
from engine.method.angle_emphasis import _spliced_sites as _spliced_sites
from engine.method.angle_emphasis import classify_keys as classify_keys
from engine.method.angle_emphasis import emphasize_channel as emphasize_channel
from engine.method.angle_emphasis import emphasize_packed as emphasize_packed
from engine.method.beat import emphasize_packed_beat
from engine.method.effective import effective_sites, site_bases
from engine.method.sampling import SampledMotion as SampledMotion
from engine.method.sampling import _plan_sampling, _SamplePlan, _spliced_plan
from engine.method.sampling import keys_near as keys_near
from engine.method.sampling import sample as sample
from engine.method.sampling import unemphasised_sizes as unemphasised_sizes
from engine.method.shape_emphasis import MIN_SIZE as MIN_SIZE
from engine.method.shape_emphasis import REFERENCE_FPS as REFERENCE_FPS
from engine.method.shape_emphasis import ObjectShape as ObjectShape
from engine.method.shape_emphasis import ShapeInputs as ShapeInputs
from engine.method.shape_emphasis import ShapeKey as ShapeKey
from engine.method.shape_emphasis import _all_shape_inputs as _all_shape_inputs
from engine.method.shape_emphasis import _object_shape_again as _object_shape_again
from engine.method.shape_emphasis import _prepared_shape as _prepared_shape
from engine.method.shape_emphasis import _PreparedShape as _PreparedShape
from engine.method.shape_emphasis import _same_sources as _same_sources
from engine.method.shape_emphasis import _shape_settings as _shape_settings
from engine.method.shape_emphasis import _shape_sources as _shape_sources
from engine.method.shape_emphasis import _shape_work as _shape_work
from engine.method.shape_emphasis import _shape_work_after as _shape_work_after
from engine.method.shape_emphasis import _ShapeWork as _ShapeWork
from engine.method.shape_emphasis import _Source as _Source
from engine.method.shape_emphasis import object_shape as object_shape
from engine.method.shape_emphasis import same_shape_inputs as same_shape_inputs
from engine.method.shape_emphasis import shape_emphasis as shape_emphasis
from engine.method.shape_emphasis import shape_inputs as shape_inputs
from engine.method.site_scaling import apply_site_controls, control_arrays
from engine.model.curves import (
    FloatArray,
    Interpolant,
    PackedCurves,
)
from engine.model.loops import loop_span, periodic_extension, within_span, wrapping
from engine.model.motion import ChannelKey, Motion
from engine.types import BoolArray as BoolArray
from engine.types import IntArray as IntArray

_ShapeSettings = tuple[float, bool, bool]
_KnownInputs = tuple[tuple[_Source, ...], ShapeInputs | None]
_KnownShape = tuple[_ShapeSettings, ShapeInputs, ObjectShape, _PreparedShape]


@dataclass(frozen=True, eq=False, kw_only=True)
class _Inherited:
    """What a result takes over from an earlier one (built by :func:`emphasize_after`, given
    to :class:`EmphasisResult` when it is made; nothing is assigned to a result afterwards).

    ``shapes``: the earlier result's computed shape emphasis when equation 7 reads nothing
    that changed (shared whole); ``known_inputs`` / ``known_shapes`` / ``known_work``: per
    object, equation 7's inputs with the motion parts they came from, its size keys with the
    shape settings and inputs they came from, and a key drag's intermediates (_ShapeWork);
    ``prior_work``: per object the edit changed, the earlier result's intermediates (None: it
    kept none); ``site_effective``: the effective flags, shared or spliced; ``base_hint``: an
    earlier result's original curves, sites and site bases, reused when this result has the
    same; ``plan_base``: an earlier result's sample plan and the channels whose emphasis
    differs from it (see :func:`_next_plan_base`). Never modified.
    """

    shapes: dict[str, ObjectShape] | None = None
    known_inputs: Mapping[str, _KnownInputs] = field(default_factory=dict)
    known_shapes: Mapping[str, _KnownShape] = field(default_factory=dict)
    known_work: Mapping[str, _ShapeWork] = field(default_factory=dict)
    prior_work: Mapping[str, _ShapeWork | None] = field(default_factory=dict)
    site_effective: BoolArray | None = None
    base_hint: tuple[PackedCurves, _PackedSites, FloatArray] | None = None
    plan_base: tuple[_SamplePlan, frozenset[int]] | None = None


_NOTHING_INHERITED = _Inherited()


class EmphasisResult:
    """Everything the filter computed for one motion.

    Per channel: the unemphasised and emphasised keys and the sites; per object:
    the size keys and size curve (computed on first use). Holds packed arrays so
    that :func:`sample` evaluates every channel in one pass (its combined curves
    and row indices are built on first use and kept, read-only). Immutable: the
    private fields below are the memos of its own derived values (computed on first
    use, from what it was made with), never assigned from outside.
    """

    def __init__(
        self,
        motion: Motion,
        keys: list[ChannelKey],
        original: PackedCurves,
        emphasised: PackedCurves,
        sites: _PackedSites,
        inherited: _Inherited = _NOTHING_INHERITED,
    ) -> None:
        self.motion = motion
        self.keys = keys
        self.original = original
        self.emphasised = emphasised
        self._sites = sites
        self._index = {key: i for i, key in enumerate(keys)}
        # Per object, equation 7's inputs with the motion parts they were computed from,
        # and the size keys with the shape settings and inputs they came from: filled by
        # :attr:`shapes`, starting from what an earlier result shared (see _Inherited).
        self._known_inputs: dict[str, _KnownInputs] = dict(inherited.known_inputs)
        self._known_shapes: dict[str, _KnownShape] = dict(inherited.known_shapes)
        # Per object the edit from an earlier result changed (a key drag), its intermediates
        # (_ShapeWork): kept so the next edit recomputes only what its channel feeds; and,
        # until the shapes are computed, the earlier result's (None: it kept none).
        self._known_work: dict[str, _ShapeWork] = dict(inherited.known_work)
        self._prior_work: dict[str, _ShapeWork | None] = dict(inherited.prior_work)
        # Computed on first use (or shared from an earlier result) and kept.
        self._shapes: dict[str, ObjectShape] | None = inherited.shapes
        self._plan: _SamplePlan | None = None
        self._site_effective: BoolArray | None = inherited.site_effective
        # The unemphasised angle at each site's time (what the effective flags compare the
        # control point with) and an earlier result's original curves, sites and those
        # angles, reused when this result has the same (a change of a_rate moves the control
        # points, not their times).
        self._site_bases: FloatArray | None = None
        self._base_hint: tuple[PackedCurves, _PackedSites, FloatArray] | None = inherited.base_hint
        # An earlier result's sample plan and the channels whose emphasis differs from it:
        # this result's plan is that one with those channels replaced. Dropped once the plan
        # is built; never a chain (see _next_plan_base).
        self._plan_base: tuple[_SamplePlan, frozenset[int]] | None = inherited.plan_base

    @cached_property
    def sites(self) -> tuple[Site, ...]:
        """Every control point, ordered by channel (skeleton order, x, y, z), then time."""
        return tuple(_site_records(self._sites, self.keys))

    def channel(self, obj: str, axis: str) -> ChannelEmphasis:
        """The result for channel ``(obj, axis)``; ``KeyError`` if it has no keys."""
        c = self._index[(obj, axis)]
        sel = np.flatnonzero(self._sites.channel == c)
        sub = _PackedSites(
            np.zeros(sel.size, np.intp), self._sites.kind[sel], self._sites.key[sel],
            self._sites.time[sel], self._sites.angle[sel],
        )
        return ChannelEmphasis(
            obj, axis, self.original.channel(c), self.emphasised.channel(c),
            tuple(_site_records(sub, [(obj, axis)])),
        )

    def site_arrays(self, obj: str, axis: str) -> SiteArrays:
        """The control points of channel ``(obj, axis)`` as arrays (see :class:`SiteArrays`);
        ``KeyError`` if it has no keys. Cheap: a slice of the packed sites, no records."""
        c = self._index[(obj, axis)]
        s = self._sites
        lo, hi = (int(i) for i in np.searchsorted(s.channel, [c, c + 1]))  # ordered by channel
        arrays = SiteArrays(obj, axis, s.kind[lo:hi], s.key[lo:hi], s.time[lo:hi], s.angle[lo:hi],
                            self.site_effective[lo:hi])
        assert arrays.effective is not None
        for view in (arrays.kind, arrays.key, arrays.time, arrays.angle, arrays.effective):
            view.flags.writeable = False  # views of this result's arrays: look, don't touch
        return arrays

    @property
    def site_effective(self) -> BoolArray:
        """Per packed site (channel, then time order), whether its control point lies more than
        :data:`ZERO_TOLERANCE` degrees off the unemphasised curve (``engine.method.effective``):
        at rates 0 no site is effective. Read-only; computed on first use."""
        if self._site_effective is None:
            self._site_effective = self._compute_site_effective()
        return self._site_effective

    def _compute_site_effective(self) -> BoolArray:
        s = self._sites
        hint, self._base_hint = self._base_hint, None
        bases = None
        if hint is not None:
            original, sites, known = hint
            if original is self.original and all(
                    np.array_equal(a, b) for a, b in ((s.time, sites.time), (s.channel, sites.channel),
                                                      (s.key, sites.key), (s.kind, sites.kind))):
                bases = known  # the same curves at the same times: the same angles
        if bases is None:
            bases = site_bases(self.original, s.channel, s.kind, s.key, s.time, self.motion.interpolant)
            bases.flags.writeable = False
        self._site_bases = bases
        # effective_sites' comparison, on the angles (the same operations, so the same flags).
        flags = np.asarray(np.abs(np.asarray(s.angle, dtype=np.float64) - bases) > ZERO_TOLERANCE)
        flags.flags.writeable = False
        return flags

    def site_kinds_by_object(self, effective_only: bool = False) -> dict[str, frozenset[SiteKind]]:
        """For every object that has control points, the kinds it has (vectorised over all
        sites; builds no :class:`Site` records); with ``effective_only``, only the sites that
        move the curve count (:attr:`site_effective`)."""
        objects = list(dict.fromkeys(obj for obj, _axis in self.keys))
        position = {obj: i for i, obj in enumerate(objects)}
        object_of_channel = np.array([position[obj] for obj, _axis in self.keys], dtype=np.intp)
        s = self._sites
        chosen = self.site_effective if effective_only else slice(None)
        # Sorted distinct pairs (np.unique's, without its first call importing numpy.ma at start-up).
        codes = object_of_channel[s.channel[chosen]] * len(SITE_KINDS) + s.kind[chosen]
        pairs = sorted(set(codes.tolist()))
        found: dict[str, set[SiteKind]] = {}
        for pair in pairs:
            found.setdefault(objects[pair // len(SITE_KINDS)], set()).add(SITE_KINDS[pair % len(SITE_KINDS)])
        return {obj: frozenset(kinds) for obj, kinds in found.items()}

    @property
    def _sample_plan(self) -> _SamplePlan:
        """What :func:`sample` needs that does not depend on the frames (built on first use)."""
        if self._plan is None:
            base, self._plan_base = self._plan_base, None
            plan = None if base is None else _spliced_plan(self, *base)
            self._plan = _plan_sampling(self) if plan is None else plan
        return self._plan

    @property
    def shapes(self) -> dict[str, ObjectShape]:
        """Shape emphasis per object that has it (equation 7); see :func:`shape_emphasis`.

        Equal in every value to :func:`shape_emphasis` of the motion. An object whose
        inputs (:class:`ShapeInputs`) were shared from an earlier result by
        :func:`emphasize_after` is not computed again; its size keys are shared too
        when its shape rate and switches are the same, else they are the arithmetic of
        :func:`object_shape` on the shared inputs.
        """
        if self._shapes is None:
            self._shapes = self._compute_shapes()
        return self._shapes

    def _compute_shapes(self) -> dict[str, ObjectShape]:
        motion = self.motion
        objects = list(dict.fromkeys(obj for obj, _axis in self.keys))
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
            done = None if earlier is None else _shape_work_after(motion, obj, earlier)
            inputs, work = _shape_work(motion, obj) if done is None else done
            if work is not None:
                self._known_work[obj] = work
            self._known_inputs[obj] = (_shape_sources(motion, obj), inputs)
        for obj, inputs in _all_shape_inputs(motion, batch).items():
            self._known_inputs[obj] = (_shape_sources(motion, obj), inputs)
        shapes: dict[str, ObjectShape] = {}
        for obj in objects:
            inputs = self._known_inputs[obj][1]
            if inputs is None:
                continue
            wanted = _shape_settings(motion.settings_for(obj))
            known = self._known_shapes.get(obj)
            if known is None or known[0] != wanted or known[1] is not inputs:
                settings = motion.settings_for(obj)
                # The same inputs: a shape-rate or switch change; else new inputs (an edit).
                same = known if known is not None and known[1] is inputs else None
                prepared = _prepared_shape(inputs) if same is None else same[3]
                shape = _object_shape_again(inputs, settings, None if same is None else same[2], prepared)
                if shape is None:
                    shape = object_shape(inputs, settings)
                known = (wanted, inputs, shape, prepared)
                self._known_shapes[obj] = known
            shapes[obj] = known[2]
        return shapes


def emphasize(motion: Motion) -> EmphasisResult:
    """Run angle emphasis on every rotation channel of ``motion`` with its settings.

    Parameters
    ----------
    motion
        The motion; its global settings and per-object overrides apply (not modified).

    Returns
    -------
    EmphasisResult
        Original and emphasised curves and the sites. Shape emphasis is computed on
        first access of :attr:`EmphasisResult.shapes`.
    """
    keys = motion.channel_keys()
    original = PackedCurves.from_channels([motion.rotations[k] for k in keys])
    return _emphasize_packed_original(motion, keys, original)


def _emphasize_packed_original(motion: Motion, keys: list[ChannelKey], original: PackedCurves,
                               inherited: _Inherited = _NOTHING_INHERITED) -> EmphasisResult:
    """:func:`emphasize` with the channels ``keys`` of ``motion`` already packed as ``original``
    (taking ``inherited`` from an earlier result)."""
    emph, sites = _emphasize_channels(motion, keys, original)
    return EmphasisResult(motion, keys, original, emph, sites, inherited)


def _emphasize_channels(motion: Motion, keys: Sequence[ChannelKey],
                        curves: PackedCurves) -> tuple[PackedCurves, _PackedSites]:
    """:func:`emphasize_packed` of the channels ``keys`` of ``motion``, packed as ``curves``,
    each with its object's settings."""
    per_object = {obj: motion.settings_for(obj) for obj in dict.fromkeys(obj for obj, _ in keys)}
    chosen = [per_object[obj] for obj, _ in keys]
    rates_and_switches = (
        np.array([s.t_rate for s in chosen], dtype=np.float64),
        np.array([s.a_rate for s in chosen], dtype=np.float64),
        np.array([s.anticipation for s in chosen], dtype=bool),
        np.array([s.turn for s in chosen], dtype=bool),
        np.array([s.reaction for s in chosen], dtype=bool),
    )
    beat = None
    if any(s.spacing == "beat" for s in per_object.values()):
        beat = np.array([s.spacing == "beat" for s in chosen], dtype=bool)
    span = loop_span(motion)
    if span is not None and wrapping(curves, span).any():
        emph, sites = _emphasize_wrapped(curves, span, rates_and_switches, beat, motion.interpolant)
    elif beat is not None:
        # Spacing-independent emphasis where an object asks for it (beyond the paper).
        emph, sites = emphasize_packed_beat(curves, *rates_and_switches, beat, motion.interpolant)
    else:
        emph, sites = emphasize_packed(curves, *rates_and_switches)
    if not motion.site_controls:
        return emph, sites
    # Single sites switched off or scaled: a separate step (engine.method.site_scaling).
    controls = control_arrays(motion.site_controls, keys)
    emph, keep, angle = apply_site_controls(curves, emph, sites.channel, sites.kind, sites.key,
                                            sites.time, sites.angle, controls)
    if angle is not sites.angle:
        sites = _PackedSites(sites.channel[keep], sites.kind[keep], sites.key[keep], sites.time[keep],
                             angle[keep])
    return emph, sites


#: Keys of the periodic extension added on each side of a wrapping channel before the
#: paper's emphasis runs on it: a key's class reads its two neighbours, its control point
#: the same keys, the shared-interval cap the next key's class (docs/method.md, "Loops").
WRAP_DEPTH = 2


def _emphasize_wrapped(curves: PackedCurves, span: tuple[float, float],
                       rates_and_switches: tuple[FloatArray, FloatArray, BoolArray, BoolArray, BoolArray],
                       beat: BoolArray | None, method: Interpolant) -> tuple[PackedCurves, _PackedSites]:
    """:func:`emphasize_packed` (or the beat spacing's, where ``beat`` says) of ``curves`` in a
    looping motion of period ``span``: each wrapping channel is emphasised on its periodic
    extension (:func:`engine.model.loops.periodic_extension`) and the result kept inside the
    span, so its first and last keys are classified from their neighbours across the seam
    and the control points near one end are those near the other (none is a start or a
    stop because the clip begins or ends there). Channels that do not wrap are emphasised
    as in a clip that does not loop."""
    n_keys = np.diff(curves.offsets)
    depth = np.full(curves.count, WRAP_DEPTH, dtype=np.intp)
    if beat is not None:
        # A beat key's neighbours may lie anywhere in the cycle: a whole period each side.
        depth = np.where(beat, np.maximum(n_keys, WRAP_DEPTH), depth)
    extended, pad = periodic_extension(curves, span, depth)
    wraps = pad > 0
    if beat is not None:
        emph, sites = emphasize_packed_beat(extended, *rates_and_switches, beat, method)
    else:
        emph, sites = emphasize_packed(extended, *rates_and_switches)
    emph, _kept = within_span(emph, span, wraps)
    # A channel's own keys are 0 .. n after the ``pad`` added before them; the sites of added
    # keys, and those of its own that fall outside the span (key 0's reaction before lo, key
    # n's anticipation after hi: the same points as key n's reaction and key 0's anticipation
    # one period away), are dropped.
    lo, hi = span
    own_key = sites.key - pad[sites.channel]
    keep = ((own_key >= 0) & (own_key < n_keys[sites.channel])
            & (~wraps[sites.channel] | ((sites.time >= lo) & (sites.time <= hi))))
    sites = _PackedSites(sites.channel[keep], sites.kind[keep], own_key[keep], sites.time[keep],
                         sites.angle[keep])
    return emph, sites


def emphasize_after(motion: Motion, previous: EmphasisResult | None) -> EmphasisResult:
    """:func:`emphasize` ``motion``, recomputing only what changed since ``previous``.

    Parameters
    ----------
    motion
        The motion to emphasise (not modified).
    previous
        The result of an earlier motion (the one before an edit, or after it for an
        undo; any result, or None); not modified. Nothing of it is trusted but the
        identity of the motion parts it was computed from.

    Returns
    -------
    EmphasisResult
        Equal to ``emphasize(motion)`` in every value (curves, sites, shapes, samples).

    Notes
    -----
    For an editor that re-runs the filter on every change. With the same skeleton and
    rotation channel names:

    - angle emphasis runs again only for the channels whose key objects changed or
      whose object's angle settings (rates, anticipation / turn / reaction switches)
      changed, and is spliced into ``previous``'s packed arrays (the rest is shared;
      past half of the channels, one pass over all of them instead);
    - shape emphasis shares, per object, the equation-7 inputs (|dtheta/dt|, Check
      and the chosen axis at its keys; :class:`ShapeInputs`) of every object whose
      own channels, translations, capture and interpolant are the same objects, and
      its size keys when its shape rate and switches also agree. A shape-rate or
      stretch / squash change is then arithmetic on the shared inputs, and a key edit
      recomputes the inputs of the edited object alone: Check reads only the
      object's own channels (:func:`shape_inputs`). When nothing equation 7 reads
      changed (:func:`same_shape_inputs`) the computed shapes are shared whole.
    """
    if previous is None:
        return emphasize(motion)
    before = previous.motion
    shared = _shared_shape_work(motion, previous)
    if not same_channel_set(before, motion):
        # Another skeleton or channel set, or a loop switched on or off or its period
        # changed (every wrapping channel's neighbours across the seam may have changed).
        keys = motion.channel_keys()
        original = PackedCurves.from_channels([motion.rotations[k] for k in keys])
        return _emphasize_packed_original(motion, keys, original, shared)
    return _emphasize_changed(motion, previous, motion_change(before, motion, previous.keys), shared)


def _shared_shape_work(motion: Motion, previous: EmphasisResult) -> _Inherited:
    """What the shape emphasis of ``motion`` takes over from ``previous``: its computed shapes
    whole when equation 7 reads nothing that changed; else its equation-7 inputs of every
    object whose sources are ``motion``'s too, its size keys of those whose shape settings
    also agree, and the earlier work of the objects edited (see :func:`emphasize_after`)."""
    if previous._shapes is not None and same_shape_inputs(previous.motion, motion):
        return _Inherited(shapes=previous._shapes, known_inputs=previous._known_inputs,
                          known_shapes=previous._known_shapes, known_work=previous._known_work)
    names = set(motion.skeleton.names)
    known_inputs: dict[str, _KnownInputs] = {}
    known_shapes: dict[str, _KnownShape] = {}
    prior_work: dict[str, _ShapeWork | None] = {}
    for obj, (sources, inputs) in previous._known_inputs.items():
        if obj not in names:
            continue
        if _same_sources(sources, _shape_sources(motion, obj)):
            known_inputs[obj] = (sources, inputs)
            known = previous._known_shapes.get(obj)
            if known is not None:
                known_shapes[obj] = known
        else:
            # Edited: the earlier work, if any, for _compute_shapes (only the objects of the
            # latest edit keep theirs, so at most a few records live).
            prior_work[obj] = previous._known_work.get(obj)
    return _Inherited(known_inputs=known_inputs, known_shapes=known_shapes, prior_work=prior_work)


def _emphasize_changed(motion: Motion, previous: EmphasisResult, change: MotionChange,
                       shared: _Inherited) -> EmphasisResult:
    """:func:`emphasize_after` when ``motion`` has ``previous.motion``'s skeleton and channel
    names, ``change`` being the edit between the two and ``shared`` the shape work it keeps."""
    keys = list(previous.keys)
    edited, redo = list(change.edited), list(change.redo)
    original = previous.original
    if edited:
        original = _spliced_curves(original, edited,
                                   PackedCurves.from_channels([motion.rotations[keys[c]] for c in edited]))
    plan_base = _next_plan_base(previous, redo)
    if not redo:
        effective = _inherited_effective(motion, previous, redo, original, previous._sites)
        return EmphasisResult(motion, keys, original, previous.emphasised, previous._sites,
                              replace(shared, site_effective=effective, plan_base=plan_base))
    if change.everything:
        # A rate change: one pass over every channel; the plan still splices (rows, fills,
        # series and the capture layer are the same; the emphasised rotations go whole).
        hint = None
        if previous._site_bases is not None:
            hint = (previous.original, previous._sites, previous._site_bases)
        return _emphasize_packed_original(motion, keys, original,
                                          replace(shared, plan_base=plan_base, base_hint=hint))
    sub = PackedCurves.from_channels([motion.rotations[keys[c]] for c in redo])
    emph, sites = _emphasize_channels(motion, [keys[c] for c in redo], sub)
    effective = _inherited_effective(motion, previous, redo, sub, sites)
    return EmphasisResult(motion, keys, original, _spliced_curves(previous.emphasised, redo, emph),
                          _spliced_sites(previous._sites, redo, sites),
                          replace(shared, site_effective=effective, plan_base=plan_base))


def _next_plan_base(previous: EmphasisResult,
                    redo: Sequence[int]) -> tuple[_SamplePlan, frozenset[int]] | None:
    """The sample plan a result re-emphasising channels ``redo`` of ``previous`` may splice
    its own from: ``previous``'s plan when it was built, else the one ``previous`` would
    have spliced from, with the channels redone since (so a result holds at most one
    earlier plan, never a chain of results); None when there is none. Past half of the
    channels the splice replaces the emphasised rotations whole (a rate change)."""
    if previous._plan is not None:
        return previous._plan, frozenset(redo)
    if previous._plan_base is not None:
        plan, before = previous._plan_base
        return plan, before.union(redo)
    return None


def _inherited_effective(motion: Motion, previous: EmphasisResult, redo: Sequence[int],
                         sub: PackedCurves, sites: _PackedSites) -> BoolArray | None:
    """The :attr:`EmphasisResult.site_effective` of ``motion``'s result from ``previous``'s, when
    that was computed (else None: computed in full when first asked for): a site's flag reads
    only its own channel's keys and the interpolant, so the flags of the channels not redone
    are shared and those of the ``redo`` channels (keys ``sub``, sites ``sites``, channel j
    being ``redo[j]``) computed alone and spliced in."""
    known = previous._site_effective
    if known is None or motion.interpolant != previous.motion.interpolant:
        return None
    if not redo:
        flags = known
    else:
        fresh = effective_sites(sub, sites.channel, sites.kind, sites.key, sites.time, sites.angle,
                                motion.interpolant, ZERO_TOLERANCE)
        chosen = np.asarray(redo, dtype=np.intp)
        old, new = previous._sites.channel, sites.channel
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
