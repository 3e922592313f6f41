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

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from engine.incremental.change import MotionChange, motion_change, same_channel_set
from engine.incremental.work import ResultWork, next_work
from engine.method.angle_emphasis import KEY_CLASSES as KEY_CLASSES
from engine.method.angle_emphasis import SHARED_GAP as SHARED_GAP
from engine.method.angle_emphasis import SITE_KINDS as SITE_KINDS
from engine.method.angle_emphasis import ZERO_TOLERANCE as ZERO_TOLERANCE
from engine.method.angle_emphasis import ChannelEmphasis as ChannelEmphasis
from engine.method.angle_emphasis import KeyClass as KeyClass
from engine.method.angle_emphasis import PackedSites as PackedSites
from engine.method.angle_emphasis import Site as Site
from engine.method.angle_emphasis import SiteArrays as SiteArrays
from engine.method.angle_emphasis import SiteKind as SiteKind
from engine.method.angle_emphasis import classify_keys as classify_keys
from engine.method.angle_emphasis import emphasize_channel as emphasize_channel
from engine.method.angle_emphasis import emphasize_packed as emphasize_packed
from engine.method.angle_emphasis import site_records, spliced_curves, spliced_sites
from engine.method.beat import emphasize_packed_beat
from engine.method.sampling import PlanMemo, SamplePlan
from engine.method.sampling import SampledMotion as SampledMotion
from engine.method.sampling import keys_near as keys_near
from engine.method.sampling import sample as sample
from engine.method.sampling import unemphasised_sizes as unemphasised_sizes
from engine.method.shape_emphasis import MIN_SIZE as MIN_SIZE
from engine.method.shape_emphasis import REFERENCE_FPS as REFERENCE_FPS
from engine.method.shape_emphasis import ObjectShape as ObjectShape
from engine.method.shape_emphasis import ShapeInputs as ShapeInputs
from engine.method.shape_emphasis import ShapeKey as ShapeKey
from engine.method.shape_emphasis import object_shape as object_shape
from engine.method.shape_emphasis import same_shape_inputs as same_shape_inputs
from engine.method.shape_emphasis import shape_emphasis as shape_emphasis
from engine.method.shape_emphasis import shape_inputs as shape_inputs
from engine.method.site_scaling import apply_site_controls, control_arrays
from engine.model.curves import (
    Channel,
    FloatArray,
    Interpolant,
    PackedCurves,
)
from engine.model.loops import loop_span, periodic_extension, within_span, wrapping
from engine.model.motion import ChannelKey, Motion
from engine.types import BoolArray as BoolArray
from engine.types import IntArray as IntArray


@dataclass(frozen=True, eq=False)
class EmphasisResult:
    """Everything the filter computed for one motion: plain immutable data.

    Per channel (``keys``, skeleton order, x, y, z): the unemphasised (``original``) and
    emphasised keys, packed so that :func:`sample` evaluates every channel in one pass, and
    the sites (``packed_sites``: channel, kind, key, time and angle arrays, ordered by
    channel then time); ``change``: the edit from the earlier result it was computed from
    (:func:`emphasize_after`; None for a fresh :func:`emphasize` or another channel set).
    What is derived from these only when asked (:attr:`shapes`, :attr:`site_effective`,
    :attr:`sites`, the sample plan) is computed by ``work``
    (:class:`~engine.incremental.work.ResultWork`, made with the result, never assigned
    afterwards). Callers must not modify the arrays.
    """

    motion: Motion
    keys: list[ChannelKey]
    original: PackedCurves
    emphasised: PackedCurves
    packed_sites: PackedSites
    work: ResultWork = field(default_factory=ResultWork, repr=False)
    change: MotionChange | None = None
    _index: dict[ChannelKey, int] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # The channel index: data derived at construction (a frozen field, never reassigned).
        object.__setattr__(self, "_index", {key: i for i, key in enumerate(self.keys)})

    @property
    def sites(self) -> tuple[Site, ...]:
        """Every control point, ordered by channel (skeleton order, x, y, z), then time."""
        return self.work.site_records(self)

    def channel(self, obj: str, axis: str) -> ChannelEmphasis:
        """The result for channel ``(obj, axis)``; ``KeyError`` if it has no keys."""
        c = self._index[(obj, axis)]
        s = self.packed_sites
        sel = np.flatnonzero(s.channel == c)
        sub = PackedSites(np.zeros(sel.size, np.intp), s.kind[sel], s.key[sel], s.time[sel], s.angle[sel])
        return ChannelEmphasis(
            obj, axis, self.original.channel(c), self.emphasised.channel(c),
            tuple(site_records(sub, [(obj, axis)])),
        )

    def site_arrays(self, obj: str, axis: str) -> SiteArrays:
        """The control points of channel ``(obj, axis)`` as arrays (see :class:`SiteArrays`);
        ``KeyError`` if it has no keys. Cheap: a slice of the packed sites, no records."""
        c = self._index[(obj, axis)]
        s = self.packed_sites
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
        at rates 0 no site is effective. Read-only; computed on first use (by :attr:`work`)."""
        return self.work.site_effective(self)

    def site_kinds_by_object(self, effective_only: bool = False) -> dict[str, frozenset[SiteKind]]:
        """For every object that has control points, the kinds it has (vectorised over all
        sites; builds no :class:`Site` records); with ``effective_only``, only the sites that
        move the curve count (:attr:`site_effective`)."""
        objects = list(dict.fromkeys(obj for obj, _axis in self.keys))
        position = {obj: i for i, obj in enumerate(objects)}
        object_of_channel = np.array([position[obj] for obj, _axis in self.keys], dtype=np.intp)
        s = self.packed_sites
        chosen = self.site_effective if effective_only else slice(None)
        # Sorted distinct pairs (np.unique's, without its first call importing numpy.ma at start-up).
        codes = object_of_channel[s.channel[chosen]] * len(SITE_KINDS) + s.kind[chosen]
        pairs = sorted(set(codes.tolist()))
        found: dict[str, set[SiteKind]] = {}
        for pair in pairs:
            found.setdefault(objects[pair // len(SITE_KINDS)], set()).add(SITE_KINDS[pair % len(SITE_KINDS)])
        return {obj: frozenset(kinds) for obj, kinds in found.items()}

    def sample_plan(self) -> tuple[SamplePlan, PlanMemo]:
        """What :func:`sample` needs of this result that does not depend on the frames, and the
        memo of what it computed of it (kept by :attr:`work`)."""
        return self.work.sampling(self)

    @property
    def shapes(self) -> dict[str, ObjectShape]:
        """Shape emphasis per object that has it (equation 7); see :func:`shape_emphasis`.

        Equal in every value to :func:`shape_emphasis` of the motion; computed on first use
        (by :attr:`work`). An object whose inputs (:class:`ShapeInputs`) were shared from an
        earlier result by :func:`emphasize_after` is not computed again; its size keys are
        shared too when its shape rate and switches are the same, else they are the
        arithmetic of :func:`object_shape` on the shared inputs.
        """
        return self.work.shapes(self)


def _keyed_range(channels: Sequence[Channel]) -> PackedCurves:
    """The channels packed as the filter reads them: their keys, without their pre and post
    infinity (the emphasis works on the keyed range, docs/method.md §15; the sampled output
    is extended afterwards, :mod:`engine.method.infinity`), so a fresh and an incremental
    result read the same curves."""
    packed = PackedCurves.from_channels(channels)
    return packed if packed.extrapolation is None else replace(packed, extrapolation=None)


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
    original = _keyed_range([motion.rotations[k] for k in keys])
    return _emphasize_packed_original(motion, keys, original)


def _emphasize_packed_original(motion: Motion, keys: list[ChannelKey], original: PackedCurves,
                               previous: EmphasisResult | None = None,
                               change: MotionChange | None = None) -> EmphasisResult:
    """:func:`emphasize` with the channels ``keys`` of ``motion`` already packed as ``original``
    (its work taking over what applies of ``previous``'s, ``change`` the edit from it)."""
    emph, sites = _emphasize_channels(motion, keys, original)
    work = ResultWork() if previous is None else next_work(motion, previous, change,
                                                           None if change is None else change.redo)
    return EmphasisResult(motion, keys, original, emph, sites, work, change)


def _emphasize_channels(motion: Motion, keys: Sequence[ChannelKey],
                        curves: PackedCurves) -> tuple[PackedCurves, PackedSites]:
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
        sites = PackedSites(sites.channel[keep], sites.kind[keep], sites.key[keep], sites.time[keep],
                             angle[keep])
    return emph, sites


#: Keys of the periodic extension added on each side of a wrapping channel before the
#: paper's emphasis runs on it: a key's class reads its two neighbours, its control point
#: the same keys, the shared-interval cap the next key's class (docs/method.md, "Loops").
WRAP_DEPTH = 2


def _emphasize_wrapped(curves: PackedCurves, span: tuple[float, float],
                       rates_and_switches: tuple[FloatArray, FloatArray, BoolArray, BoolArray, BoolArray],
                       beat: BoolArray | None, method: Interpolant) -> tuple[PackedCurves, PackedSites]:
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
    sites = PackedSites(sites.channel[keep], sites.kind[keep], own_key[keep], sites.time[keep],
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
    if not same_channel_set(before, motion):
        # Another skeleton or channel set, or a loop switched on or off or its period
        # changed (every wrapping channel's neighbours across the seam may have changed).
        keys = motion.channel_keys()
        original = _keyed_range([motion.rotations[k] for k in keys])
        return _emphasize_packed_original(motion, keys, original, previous)
    return emphasize_changed(motion, previous, motion_change(before, motion, previous.keys))


def emphasize_changed(motion: Motion, previous: EmphasisResult, change: MotionChange) -> EmphasisResult:
    """:func:`emphasize_after` when ``motion`` has ``previous.motion``'s skeleton, channel names
    and loop (:func:`~engine.incremental.change.same_channel_set`), ``change`` being the edit
    between the two (:func:`~engine.incremental.change.motion_change`, computed once by the
    caller, over ``previous.keys``): angle emphasis of ``change.redo`` spliced into
    ``previous``'s, the rest of the work taken over (:func:`engine.incremental.work.next_work`)."""
    keys = list(previous.keys)
    edited, redo = list(change.edited), list(change.redo)
    original = previous.original
    if edited:
        original = spliced_curves(original, edited,
                                  _keyed_range([motion.rotations[keys[c]] for c in edited]))
    if not redo:
        work = next_work(motion, previous, change, redo, original, previous.packed_sites)
        return EmphasisResult(motion, keys, original, previous.emphasised, previous.packed_sites, work,
                              change)
    if change.everything:
        # A rate change: one pass over every channel; the plan still splices (rows, fills,
        # series and the capture layer are the same; the emphasised rotations go whole).
        return _emphasize_packed_original(motion, keys, original, previous, change)
    sub = _keyed_range([motion.rotations[keys[c]] for c in redo])
    emph, sites = _emphasize_channels(motion, [keys[c] for c in redo], sub)
    work = next_work(motion, previous, change, redo, sub, sites)
    return EmphasisResult(motion, keys, original, spliced_curves(previous.emphasised, redo, emph),
                          spliced_sites(previous.packed_sites, redo, sites), work, change)
