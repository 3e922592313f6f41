"""Sampling emphasised motion: original and emphasised angles, sizes and translations at
any frames, every curve at once, with the capture's offset layer and planted limbs.

:func:`sample` is what the viewport, bakes, renders and exports read; it evaluates the
packed curves of an :class:`~engine.method.emphasis.EmphasisResult` (built once per
result, :class:`SamplePlan`), puts a capture's dense data under them
(``capture + E - I``, see :func:`sample`), keeps a capture's heading
(:mod:`engine.method.heading`) and plants the limbs the motion plants
(:mod:`engine.method.planting`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Protocol, TypeAlias

import numpy as np
import numpy.typing as npt

from engine.incremental.change import past_half
from engine.method.heading import bound_root_heading
from engine.method.infinity import (
    CaptureCycle,
    InfinityPlan,
    capture_cycle,
    extrapolate_sampled,
    extrapolate_translations,
    infinity_plan,
)
from engine.method.planting import PlantMemo, plant_sampled
from engine.method.shape_emphasis import MIN_SIZE, ObjectShape
from engine.model.bezier import HANDLE_COLUMNS
from engine.model.curves import (
    BEZIER,
    Channel,
    FloatArray,
    Interpolant,
    ModeArray,
    PackedCurves,
    scalar_value_at,
    values_at_one_frame,
)
from engine.model.loops import loop_span, periodic_extension, wrapped_frames
from engine.model.motion import Capture, ChannelKey, Motion
from engine.model.skeleton import AXES
from engine.types import IntArray


class EmphasisResult(Protocol):
    """What sampling reads of an emphasis result (:class:`engine.method.emphasis.EmphasisResult`,
    which imports this module: sampling names the fields it reads instead of importing it)."""

    @property
    def motion(self) -> Motion: ...

    @property
    def keys(self) -> list[ChannelKey]: ...

    @property
    def original(self) -> PackedCurves: ...

    @property
    def emphasised(self) -> PackedCurves: ...

    @property
    def shapes(self) -> Mapping[str, ObjectShape]: ...

    def sample_plan(self) -> tuple[SamplePlan, PlanMemo]:
        """The result's sample plan, built or spliced once, and the memo of what sampling
        computed of it, both kept by the result's work record
        (:class:`engine.incremental.work.ResultWork`, owned by the caller: an
        :class:`~engine.incremental.session.EditSession`, or a one-off result's own): the
        sampler keeps nothing itself."""
        ...


def _flat_columns(motion: Motion, keys: Sequence[ChannelKey]) -> IntArray:
    """Column of each channel in an ``(F, N * 3)`` view of ``(F, N, 3)`` angles."""
    order = {name: i for i, name in enumerate(motion.skeleton.names)}
    return np.array([3 * order[o] + AXES.index(a) for o, a in keys], dtype=np.intp)


def _per_frame(rows: FloatArray, n_objects: int) -> FloatArray:
    """The ``(F, N, 3)`` view of ``(N * 3, F)`` channel rows (no copy)."""
    return rows.reshape(n_objects, 3, -1).transpose(2, 0, 1)


def keys_near(curves: PackedCurves, frame: float) -> PackedCurves:
    """The keys of every channel that its value at ``frame`` depends on.

    Parameters
    ----------
    curves
        Packed channels (not modified).
    frame
        One finite time (the caller's obligation).

    Returns
    -------
    PackedCurves
        Per channel at most four consecutive keys: the two around ``frame`` and one
        more on each side where the channel has them (PCHIP's derivative at a key
        reads its two neighbours; the end rule reads three keys). Evaluating it at
        ``frame``, with either interpolant, gives exactly (bit for bit) what
        evaluating ``curves`` there gives, for a fraction of the work on long curves:
        what a viewport drawing one frame needs.
    """
    off = curves.offsets
    count = curves.count
    if count == 0:
        return curves
    first = off[:-1]
    n_keys = np.diff(off)
    at_or_before = np.add.reduceat((curves.times <= frame).astype(np.intp), first)
    segment = np.clip(at_or_before - 1, 0, n_keys - 1)  # the key starting frame's piece
    lo = np.maximum(segment - 1, 0)
    hi = np.minimum(segment + 2, n_keys - 1)
    lengths = hi - lo + 1
    new_off = np.zeros(count + 1, dtype=np.intp)
    np.cumsum(lengths, out=new_off[1:])
    pick = np.repeat(first + lo - new_off[:-1], lengths) + np.arange(new_off[-1], dtype=np.intp)
    return PackedCurves(curves.times[pick], curves.values[pick], new_off,
                        None if curves.modes is None else curves.modes[pick],
                        None if curves.handles is None else curves.handles[pick])


def _one_frame(curves: PackedCurves, q: FloatArray, method: Interpolant) -> FloatArray:
    """Every channel of ``curves`` at the one frame ``q`` (shape ``(1,)``), ``(count, 1)``,
    exactly what ``curves.evaluate(q)`` gives: per channel only its piece at the frame
    (:func:`engine.model.curves.values_at_one_frame`), else (per-key modes, -0.0) the
    packed evaluation of the keys near it."""
    frame = float(q[0])
    values = values_at_one_frame(curves, frame, method)
    if values is None:
        return keys_near(curves, frame).evaluate(q, method)
    return values.reshape(-1, 1)


@dataclass(frozen=True, eq=False)
class SampledMotion:
    """A motion sampled at ``frames``: angles ``(F, N, 3)`` degrees, sizes ``(F, N)``,
    translations ``(F, N, 3)`` (zeros when the motion has none).

    The arrays are views into one buffer laid out channel by channel (each
    channel's frames contiguous, so ``original[:, i, j]`` is a contiguous curve);
    they are writable and do not overlap. Use ``np.ascontiguousarray`` where C
    order matters.
    """

    frames: FloatArray
    original: FloatArray
    emphasised: FloatArray
    size: FloatArray
    translation: FloatArray


def sample(result: EmphasisResult, frames: npt.ArrayLike) -> SampledMotion:
    """Sample unemphasised and emphasised angles, sizes and translations at ``frames``.

    Parameters
    ----------
    result
        From :func:`emphasize` (not modified).
    frames
        Frame times, any order, fractions allowed; times outside a channel's keys
        follow its extrapolation (:mod:`engine.method.infinity`; held end values by
        default).

    Returns
    -------
    SampledMotion
        Fresh arrays the caller may keep or modify.

    Notes
    -----
    Every keyed curve (original and emphasised angles, sizes, translations, capture
    baselines) is packed once per result, on the first call, with the rows each
    goes to. A single frame (a viewport's repaint) then costs one
    :func:`keys_near` and one evaluation of the few keys it depends on, for all
    curves at once; many frames evaluate each group straight into its rows. The
    curves' values are the same either way, bit for bit; the planted limbs of a single
    frame are solved in Python floats with the batched formulas
    (:func:`~engine.method.planting.plant_sampled`), within 1e-9 degrees of the batched
    solution (in practice about 1e-13), their sizes bit for bit. A result of
    :func:`~engine.method.emphasis.emphasize_after` (a key drag) shares the curves its
    edit left alone with the previous result: it evaluates only the changed ones at a
    frame the previous result was sampled at. For a
    motion with a dense capture the emphasis is an offset layer:
    ``out(t) = capture(t) + E(t) - I(t)``, with I the interpolated keys and E the
    emphasised curve through them; the unemphasised output is the capture itself.
    Once a channel's keys differ from those extracted from the capture (its
    ``Capture.baseline``, interpolated as B), the outputs are ``capture + I - B``
    and ``capture + E - B``: the edit shows on top of the capture.
    The original figure always has size 1; sizes are computed only when some
    object has a shape rate above 0. On a capture, the roots' heading is then kept within
    :data:`~engine.method.heading.HEADING_BOUND` of the capture's
    (:func:`~engine.method.heading.bound_root_heading`, frame by frame), before planting.
    A motion with :attr:`~engine.model.motion.Motion.base_scales`
    (a glTF file's animated scale) has them multiplied into the sizes, after planting (which
    solves the figure without them); its original figure's sizes are
    :meth:`~engine.model.motion.Motion.base_scale_at`.
    """
    asked = np.asarray(frames, dtype=np.float64).reshape(-1)
    # A loop plays on: a frame outside its period is the frame whole periods away inside it.
    plan, memo = result.sample_plan()
    q, periods, cycle = _frames_within(result, plan, memo, asked)
    original, emphasised, size, translation = _unplanted(result, plan, memo, q)
    if plan.sources.loop is None and result.motion.capture is None:
        # Pre and post infinity: each channel's curves extended by its extrapolation.
        extrapolate_sampled(memo.infinity(result), result.motion.interpolant, q, original, emphasised,
                            translation)
    # Planted limbs (feet in contact, the user's holds) stay where the unemphasised motion
    # has them; on capture each plant's blends are sized from the unplanted poses at its ends.
    plant_sampled(result.motion, q, original, emphasised, size, translation,
                  lambda ends: _unplanted_at_each(result, plan, memo, ends), memo.blends, memo.plants)
    if cycle is not None and periods is not None:
        # A cyclic capture beyond its frames: each offset channel's change per period added.
        o, e, _s, t = _unplanted(result, plan, memo, np.array(cycle.span))
        cycle.add_offsets(periods, (o, e, t), (original, emphasised), translation)
    base = result.motion.base_scale_at(q)
    if base is not None:
        # A glTF file's animated scale (Motion.base_scales), the shape emphasis on top; after
        # planting, which solves the figure without it (at rates 0 it leaves every frame alone).
        size *= base
    return SampledMotion(asked, original, emphasised, size, translation)


def axis_scales(result: EmphasisResult, frames: npt.ArrayLike) -> FloatArray | None:
    """``(F, N, 3)`` axis scales of both figures at ``frames`` (the motion's
    :attr:`~engine.model.motion.Motion.axis_scales`: a glTF file's animated scale where it differs
    between axes, carried through unchanged), for
    :func:`~engine.model.skeleton.forward_kinematics`; None for a motion without. A loop's
    frames are brought into its period as :func:`sample` brings them."""
    if not result.motion.axis_scales:
        return None
    asked = np.asarray(frames, dtype=np.float64).reshape(-1)
    plan, memo = result.sample_plan()
    q = _frames_within(result, plan, memo, asked)[0]
    return result.motion.axis_scale_at(q)


def sample_translations(result: EmphasisResult, frames: npt.ArrayLike) -> FloatArray:
    """``(F, N, 3)`` translations at ``frames``: exactly :func:`sample`'s ``translation``, bit for
    bit, without the angles, sizes and planting (which never move a translation).

    What a root path over many frames needs (the follow camera's): the translation curves
    and the capture's translation series alone. ``result`` is not modified; the array is fresh.
    """
    asked = np.asarray(frames, dtype=np.float64).reshape(-1)
    plan, memo = result.sample_plan()
    q, periods, cycle = _frames_within(result, plan, memo, asked)
    out = _translations_at(result, plan, memo, q)
    if cycle is not None and periods is not None:  # as sample(): a cyclic capture's travel per period
        ends = _translations_at(result, plan, memo, np.array(cycle.span))
        none = np.zeros((2, plan.n_objects, 3))
        cycle.add_offsets(periods, (none, none, ends), (np.zeros_like(out), np.zeros_like(out)), out)
    return out


def _frames_within(result: EmphasisResult, plan: SamplePlan, memo: PlanMemo,
                   asked: FloatArray) -> tuple[FloatArray, FloatArray | None, CaptureCycle | None]:
    """The frames the curves are evaluated at for the frames ``asked``: a loop's brought into its
    period; a cyclic capture's beyond its frames moved into them (with the periods each moved
    and the :class:`~engine.method.infinity.CaptureCycle`, None otherwise or when none moved)."""
    loop = plan.sources.loop
    if loop is not None:
        return wrapped_frames(asked, loop), None, None
    if result.motion.capture is None:
        return asked, None, None
    cycle = memo.capture_cycle(result)
    if cycle is None:
        return asked, None, None
    q, periods = cycle.frames(asked)
    if not periods.any():
        return asked, None, None
    return q, (periods if cycle.has_offsets() else None), cycle


def _translations_at(result: EmphasisResult, plan: SamplePlan, memo: PlanMemo, q: FloatArray) -> FloatArray:
    """:func:`sample_translations` at frames ``q`` already within the curves' reach."""
    loop = plan.sources.loop
    n, e = plan.n_objects, 6 * plan.n_objects
    block = np.zeros((3 * n, q.size))
    part = memo.parts(plan)[2]  # the translations (_plan_sampling's layout), in rows 6n to 9n
    if part.curves.count:
        if isinstance(part.rows, slice):
            part.curves.evaluate(q, result.motion.interpolant, out=block[_shifted(part.rows, -e)])
        else:
            block[part.rows - e] = part.curves.evaluate(q, result.motion.interpolant)
    rows, at = plan.capture_translation
    if plan.capture_frames is not None and _count(rows):
        series = (plan.capture_series[at] if isinstance(at, slice)
                  else tuple(plan.capture_series[i] for i in at.tolist()))
        block[_shifted(rows, -e)] = _interp_shared(q, plan.capture_frames, series)
    out: FloatArray = np.ascontiguousarray(_per_frame(block, n))
    if loop is None and result.motion.capture is None:
        extrapolate_translations(memo.infinity(result), result.motion.interpolant, q, out)  # as sample()
    return out


def unemphasised_sizes(result: EmphasisResult, frames: npt.ArrayLike) -> FloatArray:
    """``(F, N)`` sizes of the unemphasised figure at ``frames``, objects in skeleton order.

    The motion's :attr:`~engine.model.motion.Motion.base_scales` (a glTF file's animated
    scale), a loop's frames brought into its period as :func:`sample` brings them; 1 for a
    motion without. :func:`sample`'s sizes are these times the shape emphasis.
    """
    asked = np.asarray(frames, dtype=np.float64).reshape(-1)
    plan, memo = result.sample_plan()
    q = _frames_within(result, plan, memo, asked)[0]
    base = result.motion.base_scale_at(q)
    out: FloatArray = np.ones((asked.size, len(result.motion.skeleton))) if base is None else base
    return out


def unplanted(result: EmphasisResult,
              frames: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`sample`'s original, emphasised, size and translation arrays at ``frames`` before
    planting (the roots' heading bounded on a capture): what the end blends of a capture's
    plants are sized from (:func:`engine.method.planting.plant_blends`). ``frames`` lie inside
    a loop's period (the caller's obligation; :func:`sample` brings them there)."""
    plan, memo = result.sample_plan()
    return _unplanted(result, plan, memo, np.asarray(frames, dtype=np.float64).reshape(-1))


def _unplanted(result: EmphasisResult, plan: SamplePlan, memo: PlanMemo,
               q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`sample`'s original, emphasised, size and translation arrays before planting."""
    return _unplanted_views(result, plan, _unplanted_block(result, plan, memo, q))


def _unplanted_at_each(result: EmphasisResult, plan: SamplePlan, memo: PlanMemo,
                       ends: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`_unplanted` at ``ends`` (the plant ends whose blends are sized), each through the
    one-frame path: a result spliced from an earlier one (a key drag, a slider step) has the
    earlier values at those frames and evaluates only the curves its edit changed there. The
    values are those of the batched path, bit for bit (curves, capture layer and heading are
    evaluated frame by frame either way)."""
    if ends.size == 0:
        return _unplanted(result, plan, memo, ends)
    blocks = [_unplanted_block(result, plan, memo, ends[i: i + 1]) for i in range(ends.size)]
    return _unplanted_views(result, plan, blocks[0] if len(blocks) == 1 else np.concatenate(blocks, axis=1))


def _unplanted_views(result: EmphasisResult, plan: SamplePlan,
                     block: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The original, emphasised, size and translation views of a sampled ``block``, the roots'
    heading bounded on a capture."""
    n = plan.n_objects
    original = _per_frame(block[: 3 * n], n)
    emphasised = _per_frame(block[3 * n: 6 * n], n)
    translation = _per_frame(block[6 * n: 9 * n], n)
    size = block[9 * n:].T
    if result.motion.capture is not None:
        # The figure faces where the capture goes: the roots' heading bounded (engine.method.heading),
        # before planting (which then holds the feet under the bounded figure, and sizes its blends
        # from these unplanted poses).
        bound_root_heading(result.motion, original, emphasised)
    return original, emphasised, size, translation


def _unplanted_block(result: EmphasisResult, plan: SamplePlan, memo: PlanMemo, q: FloatArray) -> FloatArray:
    """The ``(10 * n_objects, F)`` block of :func:`_unplanted` before the heading bound."""
    motion = result.motion
    n, f = plan.n_objects, q.size
    # One allocation for every output, one row per channel (each channel's frames
    # contiguous, as the evaluator writes them): no transposing copies, and one
    # large block the allocator recycles instead of faulting in fresh pages per call.
    block = np.empty(((3 + 3 + 3 + 1) * n, f))
    rows = plan.rows
    if f == 1:
        # A viewport's frame: one pass over the keys that frame depends on, for
        # every curve at once (or for the curves an edit changed: SamplePlan.at),
        # then one scatter.
        block[:, 0] = plan.fill
        values = memo.at(plan, q, motion.interpolant)
        sizes = values[plan.sizes]
        np.maximum(sizes, MIN_SIZE, out=sizes)
        block[rows] = values[: rows.size]
        baselines = values[plan.baselines]
    else:
        # Many frames: each part straight into its rows where they are contiguous.
        for part in memo.parts(plan):
            if not (isinstance(part.rows, slice) and part.rows == part.region):
                block[part.region].fill(part.fill)
            if part.curves.count == 0:
                continue
            if isinstance(part.rows, slice):
                dest = block[part.rows]
                part.curves.evaluate(q, motion.interpolant, out=dest)
            else:
                dest = part.curves.evaluate(q, motion.interpolant)
            if part.floor:
                np.maximum(dest, MIN_SIZE, out=dest)
            if not isinstance(part.rows, slice):
                block[part.rows] = dest
        baselines = memo.baseline_curves(plan).evaluate(q, motion.interpolant)
    if plan.capture_frames is not None:
        _capture_layer(plan, memo, block, q, baselines)
    return block


Rows: TypeAlias = slice | IntArray


@dataclass(frozen=True, eq=False)
class _SamplePart:
    """One group of curves :func:`sample` evaluates over many frames.

    ``curves`` go to block rows ``rows`` (a slice when contiguous: evaluated in
    place) within ``region``, whose other rows hold ``fill``; ``floor`` clamps
    the values at :data:`MIN_SIZE` (sizes).
    """

    curves: PackedCurves
    rows: Rows
    region: slice
    fill: float
    floor: bool = False


#: A run of keys: times, values, per-key modes (None: all inherit) and handle rows (None:
#: auto-clamped).
_Keys: TypeAlias = tuple[FloatArray, FloatArray, ModeArray | None, FloatArray | None]
#: Frames a plan remembers its curves' values at (:meth:`PlanMemo.at`): a viewport's few, and the
#: plant ends whose blends a sample sizes (:func:`_unplanted_at_each`).
_FRAMES_KEPT = 16
#: Past this many changed curves of a recipe's section, :meth:`PlanMemo.at` evaluates the
#: section packed rather than curve by curve (a Python evaluation per curve).
_SCALAR_CURVES = 8


@dataclass(frozen=True, eq=False)
class _CurveRecipe:
    """A plan's curves as the curves ``root`` of an earlier plan with channels replaced:
    ``replaced`` maps a channel index below ``baselines_start`` to its keys, and
    ``baselines`` (when not None) replaces every channel from ``baselines_start`` on (the
    capture baselines, the last group). Building the packed arrays copies every key; a
    key drag needs only the replaced channels (:meth:`PlanMemo.at`)."""

    root: PackedCurves
    replaced: Mapping[int, _Keys]
    baselines: tuple[_Keys, ...] | None
    baselines_start: int
    #: ``(start, curves)``: channels ``start`` to ``start + curves.count - 1`` are those of
    #: ``curves`` (a rate change re-emphasises every channel: the emphasised rotations
    #: whole), but for any of them in ``replaced`` (a later edit's), which come first.
    section: tuple[int, PackedCurves] | None = None

    def keys_of(self, c: int) -> _Keys:
        """The keys of channel ``c``."""
        if self.baselines is not None and c >= self.baselines_start:
            return self.baselines[c - self.baselines_start]
        keys = self.replaced.get(c)
        if keys is not None:
            return keys
        root = self.root
        if self.section is not None and self.section[0] <= c < self.section[0] + self.section[1].count:
            root, c = self.section[1], c - self.section[0]
        lo, hi = int(root.offsets[c]), int(root.offsets[c + 1])
        return (root.times[lo:hi], root.values[lo:hi], None if root.modes is None else root.modes[lo:hi],
                None if root.handles is None else root.handles[lo:hi])

    def packed(self) -> PackedCurves:
        """Every channel, packed."""
        section = self.section
        spans: list[tuple[int, int, Sequence[_Keys]]] = [
            (c, c + 1, [keys]) for c, keys in sorted(self.replaced.items())
            if section is None or not section[0] <= c < section[0] + section[1].count]
        if section is not None:
            start, stop = section[0], section[0] + section[1].count
            spans.append((start, stop, [self.keys_of(c) for c in range(start, stop)]))
        if self.baselines is not None:
            spans.append((self.baselines_start, self.root.count, self.baselines))
        if not spans:
            return self.root
        curves = _replaced_channels(self.root, spans)
        for array in (curves.times, curves.values, curves.offsets):
            array.setflags(write=False)  # before any view of them is taken
        return curves


class PlanMemo:
    """What sampling computes of one :class:`SamplePlan` on first use, kept by the plan's owner
    (the result's work record, :class:`engine.incremental.work.ResultWork`; the plan and the
    sampler keep nothing): the plan's packed ``curves``, its ``parts`` and ``baseline_curves``,
    its curves' values at the last few single frames (``known``, see :meth:`at`), and the
    capture series at the last few single frames (``dense_at``, see :func:`_capture_layer`; one
    dict shared by the memos of the plans spliced from this one, which share its series) and
    the end blends of the result's plants (``blends``), and what planting remembers across
    samples (``plants``, :class:`~engine.method.planting.PlantMemo`, shared by the memos of an
    edit session's results).
    Derived values only, never data of the plan. Not thread-safe (one caller at a time)."""

    __slots__ = ("_baseline_curves", "_capture_cycle", "_changed_curves", "_curves", "_infinity", "_parts",
                 "blends", "dense_at", "known", "plants")

    def __init__(self, dense_at: dict[bytes, FloatArray] | None = None,
                 plants: PlantMemo | None = None) -> None:
        self._curves: PackedCurves | None = None
        self._parts: tuple[_SamplePart, ...] | None = None
        self._baseline_curves: PackedCurves | None = None
        # The keys of the curves an inherited frame evaluates (many changed curves), packed once
        # for every frame of this plan that needs the same ones (a shown frame, a plant's ends).
        self._changed_curves: tuple[tuple[int, ...], PackedCurves] | None = None
        self.known: dict[tuple[bytes, str], FloatArray] = {}
        self.dense_at: dict[bytes, FloatArray] = {} if dense_at is None else dense_at
        #: The end blends of a capture's plants solved for this plan's result (end frame ->
        #: blend per chain; :func:`engine.method.planting.plant_blends`).
        self.blends: dict[float, FloatArray] = {}
        #: What planting remembers across samples (shared along an edit session's results).
        self.plants = PlantMemo() if plants is None else plants
        # The result's pre and post infinity (engine.method.infinity): False until computed.
        self._infinity: InfinityPlan | None | bool = False
        # How the result's capture goes on beyond its frames (engine.method.infinity): False until computed.
        self._capture_cycle: CaptureCycle | None | bool = False

    def capture_cycle(self, result: EmphasisResult) -> CaptureCycle | None:
        """:func:`engine.method.infinity.capture_cycle` of ``result``'s motion, computed on first use."""
        if self._capture_cycle is False:
            self._capture_cycle = capture_cycle(result.motion)
        known = self._capture_cycle
        return None if isinstance(known, bool) else known

    def infinity(self, result: EmphasisResult) -> InfinityPlan | None:
        """:func:`engine.method.infinity.infinity_plan` of ``result`` (this memo's result),
        computed on first use."""
        if self._infinity is False:
            self._infinity = infinity_plan(result)
        known = self._infinity
        return None if isinstance(known, bool) else known

    def packed(self) -> PackedCurves | None:
        """The plan's packed curves if :meth:`curves` built them, else None."""
        return self._curves

    def curves(self, plan: SamplePlan) -> PackedCurves:
        """Every curve of ``plan`` (the plan this memo belongs to), packed (see :class:`SamplePlan`)."""
        curves = self._curves
        if curves is None:
            curves = self._curves = plan.recipe.packed()
        return curves

    def parts(self, plan: SamplePlan) -> tuple[_SamplePart, ...]:
        """The curves of ``plan`` grouped for many frames."""
        parts = self._parts
        if parts is None:
            curves = self.curves(plan)
            parts = self._parts = tuple(
                _SamplePart(_sub_curves(curves, span), rows, region, fill, floor)
                for span, rows, region, fill, floor in plan.layout)
        return parts

    def baseline_curves(self, plan: SamplePlan) -> PackedCurves:
        """The capture baselines of ``plan``'s edited channels alone."""
        curves = self._baseline_curves
        if curves is None:
            curves = self._baseline_curves = _sub_curves(self.curves(plan), plan.baselines)
        return curves

    def _changed_packed(self, plan: SamplePlan, chosen: list[int]) -> PackedCurves:
        """The keys of ``plan``'s curves ``chosen`` (sorted indices) packed, remembered for the
        last set asked (the plan is immutable: the same indices, the same curves)."""
        key = tuple(chosen)
        known = self._changed_curves
        if known is None or known[0] != key:
            known = self._changed_curves = (key, _packed_keys([plan.recipe.keys_of(c) for c in chosen]))
        return known[1]

    def frames_known(self) -> list[tuple[tuple[bytes, str], FloatArray]]:
        """The frames :meth:`at` has the values of, oldest first, with those values."""
        return list(self.known.items())

    def at(self, plan: SamplePlan, q: FloatArray, method: Interpolant) -> FloatArray:
        """Every curve's value of ``plan`` at the one frame ``q`` (shape ``(1,)``), ``(count, 1)``,
        a fresh array: exactly what evaluating :meth:`curves` there gives.

        Remembered for the last few frames; an inherited frame (an earlier plan's, see
        :func:`spliced_plan`) takes its values and evaluates only the changed curves
        (a curve's value at a frame reads its own keys alone).
        """
        key = (q.tobytes(), method)  # bytes: -0.0 is not 0.0 here
        known = self.known
        values = known.get(key)
        if values is None:
            old = plan.inherited.get(key)
            # At frame -0.0 a packed evaluation's u = q - t_g may be -0.0 or, clamped for a
            # curve starting later, +0.0: the sign of a zero value then depends on the other
            # curves. Evaluated whole there.
            frame = float(q[0])
            changed: set[int] | frozenset[int] = frozenset() if old is None else old[1]
            section = plan.recipe.section
            if section is not None and len(changed) > _SCALAR_CURVES:
                # A rate change: the emphasised section evaluated as its own packed curves
                # (one pass over the keys near the frame), the rest curve by curve.
                start, stop = section[0], section[0] + section[1].count
                replaced = plan.recipe.replaced
                # A later edit's channels inside it are its own keys, not the section's.
                changed = {c for c in changed if not start <= c < stop}.union(
                    c for c in replaced if start <= c < stop)
            else:
                section = None
            if old is None or past_half(len(changed), plan.count) or math.copysign(1.0, frame) < 0.0:
                values = _one_frame(self.curves(plan), q, method)
            else:
                values = np.empty((plan.count, 1))
                n = min(old[0].shape[0], plan.count)
                values[:n] = old[0][:n]
                if section is not None:
                    start, curves = section
                    values[start: start + curves.count] = _one_frame(curves, q, method)
                if changed:
                    chosen = sorted(changed)
                    if len(chosen) > _SCALAR_CURVES:
                        # Many curves (a shape-rate step changes every size curve): their
                        # keys packed and evaluated in one pass, the same bits.
                        values[chosen] = _one_frame(self._changed_packed(plan, chosen), q, method)
                    else:
                        values[chosen, 0] = [plan.value(c, frame, method) for c in chosen]
            values.setflags(write=False)
            known[key] = values
            while len(known) > _FRAMES_KEPT:
                del known[next(iter(known))]
        return values.copy()


#: An earlier plan's values at one frame (key: the frame's bytes and the interpolant) with the
#: curves that differ from it in this plan.
_InheritedFrames: TypeAlias = Mapping[tuple[bytes, str], tuple[FloatArray, frozenset[int]]]


@dataclass(frozen=True, eq=False, kw_only=True)
class SamplePlan:
    """A result's curves and index arrays for :func:`sample`, built once per result.

    The output block has ``10 * n_objects`` rows: original angles, emphasised
    angles, translations (3 per object each, in skeleton order, x, y, z), then sizes.
    Its curves (:meth:`PlanMemo.curves`) pack every keyed curve sampled: the original rotations, the
    emphasised ones, the size curves (when shape emphasis is on), the translations
    and the capture baselines of edited channels; curve ``c < rows.size`` goes to
    block row ``rows[c]``; ``sizes`` and ``baselines`` are their channel ranges.
    ``fill`` is the block column before any curve is written (0 for angles and
    translations, 1 for sizes); :meth:`PlanMemo.parts` the same curves grouped for many
    frames (``layout``: each group's channel range, rows, region, fill and floor),
    :meth:`PlanMemo.baseline_curves` the baselines alone. Every array is read-only.

    The capture layer (see :func:`sample`): dense series ``capture_series`` at
    ``capture_frames``; ``layer`` (rows of the original angles, indices into the
    series) are channels whose keys are their baseline, ``edited`` the same plus
    indices into the baselines, ``capture_translation`` (block rows, series).

    ``recipe`` makes the curves (packed on first use); ``inherited`` holds an earlier
    plan's values at some frames with the channels that differ here (see :meth:`at`;
    read-only). Plain data: every field is fixed when the plan is made; what sampling
    computes of it on first use is kept in a :class:`PlanMemo` its owner holds.
    """

    n_objects: int
    rows: IntArray
    sizes: slice
    baselines: slice
    fill: FloatArray
    layout: tuple[tuple[slice, Rows, slice, float, bool], ...]
    capture_frames: FloatArray | None
    capture_series: tuple[FloatArray, ...]
    layer: tuple[Rows, Rows]
    edited: tuple[Rows, Rows, Rows]
    capture_translation: tuple[Rows, Rows]
    sources: _PlanSources
    recipe: _CurveRecipe
    count: int
    inherited: _InheritedFrames = field(default_factory=lambda: MappingProxyType({}))

    def value(self, c: int, frame: float, method: Interpolant) -> float:
        """Curve ``c``'s value at ``frame``: the keys :func:`keys_near` picks, evaluated in
        Python floats (:func:`engine.model.curves.scalar_value_at`, the same bits as
        evaluating them packed: a few keys, where numpy's per-call cost would dominate)."""
        times, values, modes, handles = self.recipe.keys_of(c)
        n = times.size
        segment = min(max(int(times.searchsorted(frame, side="right")) - 1, 0), n - 1)
        lo, hi = max(segment - 1, 0), min(segment + 2, n - 1) + 1
        if modes is not None and bool(np.any(modes[lo:hi] == BEZIER)):
            # Bézier pieces read handles: the packed evaluation of the same keys (the same bits).
            window = PackedCurves(times[lo:hi], values[lo:hi], np.array([0, hi - lo], dtype=np.intp),
                                  modes[lo:hi], None if handles is None else handles[lo:hi])
            return float(window.evaluate(np.array([frame]), method)[0, 0])
        return scalar_value_at(times[lo:hi].tolist(), values[lo:hi].tolist(),
                             None if modes is None else modes[lo:hi].tolist(), frame, method)


@dataclass(frozen=True, eq=False)
class _PlanSources:
    """What a :class:`SamplePlan` was built from, for :func:`spliced_plan` to tell which of
    its curves a later result shares (compared by identity: the parts are immutable).

    ``rotations`` are the unemphasised channels of ``keys``; ``size_names`` the objects
    with a size curve (``size_curves``), ``sizes_on`` whether sizes are sampled at all;
    ``capture_keys`` the capture's rotation channels in row order (``capture_rows``) and
    ``capture_edited`` whether each is edited (its keys are not its baseline).
    """

    skeleton: object
    keys: tuple[ChannelKey, ...]
    rotations: tuple[Channel, ...]
    sizes_on: bool
    size_names: tuple[str, ...]
    size_curves: tuple[Channel, ...]
    translation_keys: tuple[ChannelKey, ...]
    translations: tuple[Channel, ...]
    capture: Capture | None
    capture_keys: tuple[ChannelKey, ...]
    capture_rows: tuple[int, ...]
    capture_edited: tuple[bool, ...]
    #: The loop's period (:func:`engine.model.loops.loop_span`): the curves are its periodic
    #: extension then; None for a clip that does not loop.
    loop: tuple[float, float] | None = None


def _as_rows(indices: Sequence[int] | IntArray) -> Rows:
    """``indices`` as a slice when they are consecutive and increasing (a view, not a
    gather), else as an index array."""
    rows = np.array(indices, dtype=np.intp).reshape(-1)
    if rows.size and np.array_equal(rows, np.arange(rows[0], rows[0] + rows.size)):
        return slice(int(rows[0]), int(rows[0]) + rows.size)
    rows.setflags(write=False)
    return rows


def _sub_curves(curves: PackedCurves, channels: slice) -> PackedCurves:
    """Channels ``channels.start`` to ``channels.stop - 1`` of ``curves`` (views, no copy)."""
    off = curves.offsets[channels.start: channels.stop + 1]
    lo, hi = int(off[0]), int(off[-1])
    offsets = off - lo
    offsets.setflags(write=False)
    return PackedCurves(curves.times[lo:hi], curves.values[lo:hi], offsets,
                        None if curves.modes is None else curves.modes[lo:hi],
                        None if curves.handles is None else curves.handles[lo:hi])


def _sizes_on(motion: Motion) -> bool:
    """Whether :func:`sample` evaluates size curves (some object has a shape rate above 0)."""
    return any(motion.settings_for(name).shape_rate > 0.0 for name in motion.skeleton.names)


def _is_edited(cap: Capture, key: ChannelKey, motion: Motion) -> bool:
    """Whether capture channel ``key``'s keys in ``motion`` differ from its baseline (see :func:`sample`)."""
    base = cap.baseline.get(key)
    current = motion.rotations.get(key)
    if current is not None and base is not None and current.extrapolation != base.extrapolation:
        current = current.with_extrapolation(base.extrapolation)  # the modes act beyond the frames only
    return not (base is None or base is current or (current is not None and base == current))


def _layer_rows(sources: _PlanSources) -> tuple[tuple[Rows, Rows], tuple[Rows, Rows, Rows],
                                                list[Channel]]:
    """The plan's ``layer`` and ``edited`` rows and the baselines of the edited channels, in
    row order (series ``i`` is the capture rotation channel ``sources.capture_keys[i]``)."""
    layer: tuple[list[int], list[int]] = ([], [])
    edited: tuple[list[int], list[int], list[int]] = ([], [], [])
    base_channels: list[Channel] = []
    cap = sources.capture
    for i, (key, row, is_edited) in enumerate(zip(sources.capture_keys, sources.capture_rows,
                                                  sources.capture_edited, strict=True)):
        if is_edited:
            assert cap is not None
            edited[0].append(row)
            edited[1].append(i)
            edited[2].append(len(base_channels))
            base_channels.append(cap.baseline[key])
        else:
            layer[0].append(row)
            layer[1].append(i)
    return ((_as_rows(layer[0]), _as_rows(layer[1])),
            (_as_rows(edited[0]), _as_rows(edited[1]), _as_rows(edited[2])), base_channels)


def plan_sampling(result: EmphasisResult) -> SamplePlan:
    """The sample plan of ``result`` built afresh (see :class:`SamplePlan`)."""
    motion = result.motion
    sk = motion.skeleton
    n = len(sk)
    index = {name: i for i, name in enumerate(sk.names)}
    n_rot = result.original.count
    rotation_rows = _flat_columns(motion, result.keys)
    sizes_on = _sizes_on(motion)
    size_names: list[str] = list(result.shapes) if sizes_on else []
    size_rows = np.array([9 * n + index[name] for name in size_names], dtype=np.intp)
    translation_keys = motion.translation_keys()
    translation_rows = 6 * n + _flat_columns(motion, translation_keys)
    cap = motion.capture
    series: list[FloatArray] = []
    capture_keys: list[ChannelKey] = []
    capture_rows: list[int] = []
    capture_translation: tuple[list[int], list[int]] = ([], [])
    if cap is not None:
        def row_of(key: ChannelKey) -> int:
            return 3 * index[key[0]] + AXES.index(key[1])

        # In row order (skeleton order, x, y, z), so that the rows are slices where they can be.
        for key in sorted(cap.rotations, key=row_of):
            capture_keys.append(key)
            capture_rows.append(row_of(key))
            series.append(np.asarray(cap.rotations[key], dtype=np.float64))
        for key in sorted(cap.translations, key=row_of):
            capture_translation[0].append(6 * n + row_of(key))
            capture_translation[1].append(len(series))
            series.append(np.asarray(cap.translations[key], dtype=np.float64))
    sources = _PlanSources(
        sk, tuple(result.keys), tuple(motion.rotations[k] for k in result.keys), sizes_on,
        tuple(size_names), tuple(result.shapes[name].curve for name in size_names),
        tuple(translation_keys), tuple(motion.translations[k] for k in translation_keys), cap,
        tuple(capture_keys), tuple(capture_rows),
        tuple(cap is not None and _is_edited(cap, key, motion) for key in capture_keys),
        loop_span(motion),
    )
    layer, edited, base_channels = _layer_rows(sources)
    packed = [result.original, result.emphasised]
    if size_names:
        packed.append(PackedCurves.from_channels(list(sources.size_curves)))
    packed.append(PackedCurves.from_channels(list(sources.translations)))
    packed.append(PackedCurves.from_channels(base_channels))
    curves = _concatenated(packed)
    span = loop_span(motion)
    if span is not None:
        curves = periodic_extension(curves, span, SAMPLE_WRAP_DEPTH)[0]
    rows = np.concatenate([rotation_rows, 3 * n + rotation_rows, size_rows, translation_rows])
    n_sizes, n_translations = size_rows.size, translation_rows.size
    sizes = slice(2 * n_rot, 2 * n_rot + n_sizes)
    translations = slice(sizes.stop, sizes.stop + n_translations)
    baselines = slice(translations.stop, translations.stop + len(base_channels))
    fill = np.zeros(10 * n)
    fill[9 * n:] = 1.0
    for array in (curves.times, curves.values, curves.offsets, rows, fill):
        array.setflags(write=False)  # before any view of them is taken
    layout = (
        (slice(0, 2 * n_rot), _as_rows(rows[: 2 * n_rot]), slice(0, 6 * n), 0.0, False),
        (sizes, _as_rows(size_rows), slice(9 * n, 10 * n), 1.0, True),
        (translations, _as_rows(translation_rows), slice(6 * n, 9 * n), 0.0, False),
    )
    return SamplePlan(
        n_objects=n, rows=rows, sizes=sizes, baselines=baselines, fill=fill, layout=layout,
        capture_frames=None if cap is None else np.asarray(cap.frames, dtype=np.float64),
        capture_series=tuple(series), layer=layer, edited=edited,
        capture_translation=(_as_rows(capture_translation[0]), _as_rows(capture_translation[1])),
        sources=sources, recipe=_CurveRecipe(curves, MappingProxyType({}), None, baselines.start),
        count=curves.count,
    )


def spliced_plan(result: EmphasisResult, plan: SamplePlan, memo: PlanMemo, changed: frozenset[int],
                 plants: PlantMemo | None = None) -> tuple[SamplePlan, PlanMemo] | None:
    """:func:`plan_sampling` of ``result``, equal in every value, with a fresh memo (sharing the
    capture series' values at single frames with ``memo``), from the ``plan`` (and its
    ``memo``) of an earlier result of the same skeleton, channels, translations and capture, whose
    emphasised rotations differ from ``result``'s at most in channels ``changed``
    (indices into ``result.keys``); None when ``result`` is not such a result.

    The new plan's curves are the earlier ones with the changed ones replaced (a
    :class:`_CurveRecipe`, packed only when something needs them all): the unemphasised
    and emphasised rotations of ``changed`` channels (compared by identity first), the
    size curves that are not the same objects, and the capture baselines when an edited
    channel leaves or joins its baseline. Everything else (rows, fills, series) is shared,
    and so are the earlier plan's values at the frames it was sampled at, but for the
    changed curves (:meth:`PlanMemo.at`). No reference to the earlier plan is kept.
    """
    motion = result.motion
    src = plan.sources
    cap = motion.capture
    span = loop_span(motion)
    if (motion.skeleton is not src.skeleton or cap is not src.capture or span != src.loop
            or len(result.keys) != len(src.keys) or len(motion.translations) != len(src.translations)):
        return None
    if any(motion.translations.get(k) is not ch for k, ch in zip(src.translation_keys, src.translations,
                                                                   strict=True)):
        return None
    sizes_on = _sizes_on(motion)
    if sizes_on != src.sizes_on:
        return None
    size_curves = src.size_curves
    if sizes_on:
        shapes = result.shapes
        if len(shapes) != len(src.size_names) or any(a != b for a, b in zip(shapes, src.size_names,
                                                                             strict=False)):
            return None
        size_curves = tuple(shapes[name].curve for name in src.size_names)
    keys = result.keys
    chosen = sorted(changed)
    if (tuple(keys) != src.keys if past_half(len(chosen), len(keys))
            else any(keys[c] != src.keys[c] for c in chosen)):
        return None
    rotations = list(src.rotations)
    capture_edited = src.capture_edited
    edited_now: dict[ChannelKey, bool] = {}
    edits = 0
    for c in chosen:
        channel = motion.rotations[keys[c]]
        if channel is not rotations[c]:
            edits += 1
            if past_half(edits, len(keys)):
                return None  # most keys edited (another motion): built afresh
            rotations[c] = channel
            if cap is not None and keys[c] in cap.rotations:
                edited_now[keys[c]] = _is_edited(cap, keys[c], motion)
    if edited_now:
        capture_edited = tuple(edited_now.get(key, was)
                               for key, was in zip(src.capture_keys, src.capture_edited, strict=True))
    sources = _PlanSources(
        src.skeleton, src.keys, tuple(rotations), sizes_on, src.size_names, size_curves,
        src.translation_keys, src.translations, cap, src.capture_keys, src.capture_rows, capture_edited, span,
    )
    n_rot = len(keys)
    # The plan's recipe, or one from its packed curves; then this result's changes.
    made = memo.packed()
    recipe = plan.recipe
    if made is not None:
        recipe = _CurveRecipe(made, MappingProxyType({}), None, plan.baselines.start)
    replaced = dict(recipe.replaced)
    section = recipe.section
    touched: set[int] = set()
    # The replaced curves' keys, extended by a loop's period together (_looped_all) below.
    pending: dict[int, _Keys] = {}
    for c in chosen:
        if rotations[c] is not src.rotations[c]:
            ch = rotations[c]
            pending[c] = (ch.times, ch.values, ch.modes, ch.handles)
            touched.add(c)
    emph = result.emphasised
    if past_half(len(chosen), n_rot):
        # A rate change re-emphasises (nearly) every channel: the emphasised rotations
        # whole, as this result packed them, in place of a replacement per channel.
        section = (n_rot, emph if span is None else periodic_extension(emph, span, SAMPLE_WRAP_DEPTH)[0])
        for c in [c for c in replaced if n_rot <= c < 2 * n_rot]:
            del replaced[c]
        touched.update(range(n_rot, 2 * n_rot))
    else:
        e_off = emph.offsets
        for c in chosen:
            lo, hi = int(e_off[c]), int(e_off[c + 1])
            pending[n_rot + c] = (emph.times[lo:hi], emph.values[lo:hi],
                                  None if emph.modes is None else emph.modes[lo:hi],
                                  None if emph.handles is None else emph.handles[lo:hi])
            touched.add(n_rot + c)
    for j, curve in enumerate(size_curves):
        if curve is not src.size_curves[j]:
            pending[plan.sizes.start + j] = (curve.times, curve.values, curve.modes, curve.handles)
            touched.add(plan.sizes.start + j)
    replaced.update(zip(pending, _looped_all(list(pending.values()), span), strict=True))
    layer, edited, baselines = plan.layer, plan.edited, plan.baselines
    base_keys = recipe.baselines
    count = plan.count
    if capture_edited != src.capture_edited:
        layer, edited, base_channels = _layer_rows(sources)
        base_keys = tuple(_looped_all([(b.times, b.values, b.modes, b.handles) for b in base_channels], span))
        baselines = slice(baselines.start, baselines.start + len(base_channels))
        count = baselines.stop
        touched.update(range(baselines.start, baselines.stop))
    # The earlier plan's values at its frames, with the curves that differ from it here. A
    # curve past ``count`` was an earlier plan's extra baseline (an edited channel back on the
    # layer): this plan has no such curve.
    inherited = {key: (values, frozenset(c for c in before | touched if c < count))
                 for key, (values, before) in plan.inherited.items()}
    inherited.update((key, (values, frozenset(touched))) for key, values in memo.frames_known())
    while len(inherited) > _FRAMES_KEPT:
        del inherited[next(iter(inherited))]
    layout = tuple((span, rows, region, fill, floor) for (_span, rows, region, fill, floor), span in zip(
        plan.layout, (slice(0, 2 * n_rot), plan.sizes, slice(plan.sizes.stop, baselines.start)), strict=True))
    spliced = SamplePlan(
        n_objects=plan.n_objects, rows=plan.rows, sizes=plan.sizes, baselines=baselines, fill=plan.fill,
        layout=layout, capture_frames=plan.capture_frames, capture_series=plan.capture_series, layer=layer,
        edited=edited, capture_translation=plan.capture_translation, sources=sources,
        recipe=_CurveRecipe(recipe.root, MappingProxyType(replaced), base_keys, plan.baselines.start,
                            section),
        count=count,
        inherited=MappingProxyType(inherited),
    )
    return spliced, PlanMemo(dense_at=memo.dense_at, plants=memo.plants if plants is None else plants)


#: Keys of the periodic extension a looping motion's curves are sampled with on each side
#: (PCHIP's derivative at a key reads its two neighbours: one key makes the ends interior).
SAMPLE_WRAP_DEPTH = 1


def _looped(keys: _Keys, span: tuple[float, float] | None) -> _Keys:
    """One curve's keys as a plan samples them: its periodic extension in a loop of period
    ``span`` (:func:`engine.model.loops.periodic_extension`), else as they are (the rule;
    :func:`_looped_all` extends many curves at once)."""
    if span is None:
        return keys
    times, values, modes, handles = keys
    one = PackedCurves(times, values, np.array([0, times.size], dtype=np.intp), modes, handles)
    extended, pad = periodic_extension(one, span, SAMPLE_WRAP_DEPTH)
    if not pad.any():
        return keys
    return extended.times, extended.values, extended.modes, extended.handles


def _looped_all(keys: Sequence[_Keys], span: tuple[float, float] | None) -> list[_Keys]:
    """:func:`_looped` of each of ``keys`` (the same arrays, bit for bit), the curves packed and
    extended in one :func:`~engine.model.loops.periodic_extension` (which works channel by
    channel): a key drag's few curves in a looping motion cost one extension, not one each.
    A curve without per-key modes or handles gets none; one that does not wrap, its own keys."""
    if span is None or not keys:
        return list(keys)
    extended, pad = periodic_extension(_packed_keys(keys), span, SAMPLE_WRAP_DEPTH)
    if not pad.any():
        return list(keys)
    off = extended.offsets.tolist()
    out: list[_Keys] = []
    for j, (keys_j, padded) in enumerate(zip(keys, pad.tolist(), strict=True)):
        if not padded:
            out.append(keys_j)
            continue
        lo, hi = off[j], off[j + 1]
        modes = None
        if keys_j[2] is not None:  # the packed curves drop all-inherit modes: zeros again
            modes = np.zeros(hi - lo, dtype=np.int8) if extended.modes is None else extended.modes[lo:hi]
        out.append((extended.times[lo:hi], extended.values[lo:hi], modes,
                    None if keys_j[3] is None or extended.handles is None else extended.handles[lo:hi]))
    return out


def _packed_keys(keys: Sequence[_Keys]) -> PackedCurves:
    """The curves ``keys`` as one :class:`PackedCurves` (per-key modes and handle rows where any
    has them)."""
    offsets = np.zeros(len(keys) + 1, dtype=np.intp)
    np.cumsum([t.size for t, _v, _m, _h in keys], out=offsets[1:])
    modes = None
    if any(m is not None for _t, _v, m, _h in keys):
        modes = np.concatenate([np.zeros(t.size, dtype=np.int8) if m is None else m
                                for t, _v, m, _h in keys]).astype(np.int8, copy=False)
        if not modes.any():
            modes = None  # every key inherits, as a plan built afresh may have it
    handles = None
    if any(h is not None for _t, _v, _m, h in keys):
        handles = np.concatenate([np.zeros((t.size, HANDLE_COLUMNS)) if h is None else h
                                  for t, _v, _m, h in keys])
    return PackedCurves(np.concatenate([t for t, _v, _m, _h in keys]),
                        np.concatenate([v for _t, v, _m, _h in keys]), offsets, modes, handles)


def _replaced_channels(curves: PackedCurves,
                       spans: Sequence[tuple[int, int, Sequence[_Keys]]]) -> PackedCurves:
    """``curves`` with each span ``(lo, hi, keys)`` of channels ``lo..hi-1`` replaced by the
    channels ``keys`` (any number; spans in increasing order, not overlapping)."""
    spans = sorted(spans, key=lambda span: span[0])
    off = curves.offsets
    with_modes = curves.modes is not None or any(
        m is not None for _lo, _hi, new in spans for _t, _v, m, _h in new)
    times: list[FloatArray] = []
    values: list[FloatArray] = []
    modes: list[npt.NDArray[np.int8]] = []
    lengths: list[IntArray] = []
    at = 0

    def keep(a: int, b: int) -> None:  # channels a..b-1 as they are
        lo, hi = int(off[a]), int(off[b])
        times.append(curves.times[lo:hi])
        values.append(curves.values[lo:hi])
        if with_modes:
            modes.append(np.zeros(hi - lo, dtype=np.int8) if curves.modes is None else curves.modes[lo:hi])
        lengths.append(off[a + 1: b + 1] - off[a:b])

    for lo, hi, new in spans:
        keep(at, lo)
        for t, v, m, _h in new:
            times.append(t)
            values.append(v)
            if with_modes:
                modes.append(np.zeros(t.size, dtype=np.int8) if m is None else m)
        lengths.append(np.array([t.size for t, _v, _m, _h in new], dtype=np.intp))
        at = hi
    keep(at, curves.count)
    offsets = np.zeros(sum(x.size for x in lengths) + 1, dtype=np.intp)
    np.cumsum(np.concatenate(lengths), out=offsets[1:])
    all_m = np.concatenate(modes).astype(np.int8, copy=False) if with_modes else None
    if all_m is not None and not all_m.any():
        all_m = None  # evaluated as if every key inherits, as a plan built afresh may have it
    return PackedCurves(np.concatenate(times), np.concatenate(values), offsets, all_m,
                        _replaced_handles(curves, spans))


def _replaced_handles(curves: PackedCurves,
                      spans: Sequence[tuple[int, int, Sequence[_Keys]]]) -> FloatArray | None:
    """The handle rows of :func:`_replaced_channels`'s result (None when no part has any)."""
    if curves.handles is None and all(h is None for _lo, _hi, new in spans for _t, _v, _m, h in new):
        return None
    off = curves.offsets
    old = curves.handle_rows()
    rows: list[FloatArray] = []
    at = 0
    for lo, hi, new in sorted(spans, key=lambda span: span[0]):
        rows.append(old[off[at]: off[lo]])
        rows += [np.zeros((t.size, HANDLE_COLUMNS)) if h is None else h for t, _v, _m, h in new]
        at = hi
    rows.append(old[off[at]:])
    return np.concatenate(rows)


def _concatenated(parts: Sequence[PackedCurves]) -> PackedCurves:
    """The channels of ``parts``, in order, as one :class:`PackedCurves`."""
    starts = np.cumsum([0] + [p.times.size for p in parts])
    offsets = np.concatenate([[0]] + [p.offsets[1:] + s for p, s in zip(parts, starts[:-1], strict=True)])
    modes = None
    if any(p.modes is not None for p in parts):
        modes = np.concatenate([p.mode_codes() for p in parts])
    handles = None
    if any(p.handles is not None for p in parts):
        handles = np.concatenate([p.handle_rows() for p in parts])
    return PackedCurves(
        np.concatenate([p.times for p in parts]), np.concatenate([p.values for p in parts]),
        offsets.astype(np.intp), modes, handles,
    )


def _interp_shared(q: FloatArray, xp: FloatArray, series: Sequence[FloatArray]) -> FloatArray:
    """``np.interp(q, xp, s)`` for every ``s`` in ``series`` (sampled at the same
    increasing ``xp``), as ``(len(series), q.size)``.

    When no query falls strictly between two samples (whole frames of a capture,
    or outside it) np.interp's value is a sample itself (the one hit, or an end
    value): one search for all series, then a gather. Otherwise np.interp per series.
    """
    m = xp.size
    if m:
        at = np.clip(np.searchsorted(xp, q, side="right") - 1, 0, m - 1)  # xp[at] <= q
        # Each query on a sample or outside xp (a NaN query is neither: np.interp's NaN).
        if bool(np.all((xp[at] == q) | (q < xp[0]) | (q > xp[-1]))):
            out = np.empty((len(series), q.size))
            if q.size == 1:
                out[:, 0] = [s[int(at[0])] for s in series]
            else:
                for row, s in zip(out, series, strict=True):
                    np.take(s, at, out=row)
            return out
    out = np.empty((len(series), q.size))
    for row, s in zip(out, series, strict=True):
        row[...] = np.interp(q, xp, s)
    return out


def capture_baseline(motion: Motion, key: ChannelKey) -> Channel | None:
    """The keys B the capture layer of channel ``key`` is measured from (see :func:`sample`): the
    channel's ``Capture.baseline``, else its current keys (None: the channel has neither)."""
    cap = motion.capture
    if cap is None or key not in cap.rotations:
        return None
    return cap.baseline.get(key, motion.rotations.get(key))


def capture_offset(motion: Motion, key: ChannelKey, frames: FloatArray) -> FloatArray | None:
    """``capture(t) - B(t)`` of rotation channel ``key`` at ``frames``: the offset layer
    :func:`sample` puts under the keyed curves (the figure's angles are ``I + offset``
    unemphasised and ``E + offset`` emphasised, I the interpolated keys and E the emphasised
    curve through them; B from :func:`capture_baseline`).

    Parameters
    ----------
    motion
        The motion (not modified).
    key
        A rotation channel.
    frames
        ``(F,)`` finite frame times.

    Returns
    -------
    ndarray or None
        A fresh ``(F,)`` array (degrees); None when the motion has no capture of ``key``.
        Where the channel's keys are its baseline the figure shows ``capture + E - I``,
        which :func:`sample` computes as ``capture + (E - I)``; a drawing of ``E + offset``
        agrees with it to rounding.
    """
    base = capture_baseline(motion, key)
    if base is None:
        return None
    cap = motion.capture
    assert cap is not None
    values: FloatArray = np.interp(frames, np.asarray(cap.frames, dtype=np.float64),
                                   np.asarray(cap.rotations[key], dtype=np.float64))
    values -= base.evaluate(frames, motion.interpolant)
    return values


#: Values per block of :func:`_capture_layer`'s arithmetic (temporaries stay in cache).
_LAYER_BLOCK = 1 << 15


def _capture_layer(plan: SamplePlan, memo: PlanMemo, block: FloatArray, q: FloatArray,
                   baselines: FloatArray) -> None:
    """Put the sampled keys of ``block`` on the capture (see :func:`sample`), in place.

    ``baselines`` holds the edited channels' baselines at ``q``, as ``plan.edited`` indexes them.
    """
    assert plan.capture_frames is not None
    if q.size == 1:  # a viewport's frame: the same series at the same frame, edit after edit
        known = memo.dense_at
        dense = known.get(q.tobytes())
        if dense is None:
            dense = known[q.tobytes()] = _interp_shared(q, plan.capture_frames, plan.capture_series)
            dense.setflags(write=False)
            while len(known) > _FRAMES_KEPT:
                del known[next(iter(known))]
    else:
        dense = _interp_shared(q, plan.capture_frames, plan.capture_series)
    e = 3 * plan.n_objects
    step = max(1, _LAYER_BLOCK // max(q.size, 1))  # channels per block
    rows, at = plan.layer
    for a in range(0, _count(rows), step):
        # capture + (E - I): E - I first, so where no emphasis acts the output is
        # the capture exactly (not capture rounded through E and back).
        r, d = _part(rows, a, step), dense[_part(at, a, step)]
        emphasised = block[_shifted(r, e)]  # in place where r is a slice
        emphasised -= block[r]
        emphasised += d
        block[_shifted(r, e)] = emphasised
        block[r] = d
    rows, at, base = plan.edited
    for a in range(0, _count(rows), step):
        # Edited keys: the edit is a layer on the capture, capture + (I - B), and the
        # emphasis rides on it, capture + (E - B).
        r, d, b = _part(rows, a, step), dense[_part(at, a, step)], baselines[_part(base, a, step)]
        emphasised = block[_shifted(r, e)]
        emphasised -= b
        emphasised += d
        block[_shifted(r, e)] = emphasised
        original = block[r]
        original -= b
        original += d
        block[r] = original
    rows, at = plan.capture_translation
    if _count(rows):
        block[rows] = dense[at]


def _count(rows: Rows) -> int:
    return int(rows.stop - rows.start) if isinstance(rows, slice) else int(rows.size)


def _part(rows: Rows, start: int, size: int) -> Rows:
    """Rows ``start`` to ``start + size - 1`` of ``rows`` (a slice stays a slice)."""
    if isinstance(rows, slice):
        return slice(rows.start + start, min(rows.start + start + size, rows.stop))
    return rows[start: start + size]


def _shifted(rows: Rows, by: int) -> Rows:
    return slice(rows.start + by, rows.stop + by) if isinstance(rows, slice) else rows + by
