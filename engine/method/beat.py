"""Spacing-independent angle emphasis (beyond the paper; an option, the paper's is the default).

The paper computes each control point from the neighbouring key interval (equations
1-6), so a key added in the middle of a smooth pass changes where and how much emphasis
appears. Here each control point's time offset and amplitude come from the motion's
*local beat* instead: the span between the surrounding starts, stops and reversals
(every key that is not a pass-through; holds included). Per channel with pass-through keys:

1. the *beat keys* (all but the pass-throughs) form a coarser curve ``B``; the paper's
   equations 1-6 on ``B`` give the control points (an anticipation at start key i uses
   the next beat key where the paper uses key i+1, and so on) and an emphasised beat
   curve ``E_B``;
2. the emphasis is the displacement ``D(t) = E_B(t) - B(t)``, and the emphasised curve is
   the unemphasised one plus it: ``x*(t) = x(t) + D(t)``, kept as keys at every whole
   frame of the channel, its own key times and its control points' times (evaluated with
   the motion's interpolant; between those it is interpolated like any curve).

Bézier keys: the beat keys keep their modes and handles in ``B`` (so ``B`` and ``E_B`` are
the curves shaped through them), and ``x`` is evaluated with every key's handles; the dense
keys of ``x*`` in a Bézier interval are Bézier keys with auto-clamped handles (a key every
frame: the handles' shape is in their values, not in their handles).

A key inserted on a smooth pass-through is not a beat key: ``B``, the control points and
``D`` stay exactly as they were, and the emphasised curve changes only as much as the
unemphasised curve itself does (``tests/engine/method/test_beat.py`` measures it). A
channel without pass-through keys is the paper's method exactly (the same keys).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from engine.method.angle_emphasis import (
    ZERO_TOLERANCE,
    PackedSites,
    emphasize_packed,
    packed_key_classes,
    spliced_curves,
    spliced_sites,
)
from engine.model.curves import Channel, FloatArray, Interpolant, ModeArray, PackedCurves
from engine.types import BoolArray

_PASS = 3  # index of "pass" in KEY_CLASSES


def emphasize_packed_beat(
    curves: PackedCurves,
    t_rate: FloatArray,
    a_rate: FloatArray,
    anticipation: BoolArray,
    turn: BoolArray,
    reaction: BoolArray,
    beat: BoolArray,
    method: Interpolant = "pchip",
    tolerance: float = ZERO_TOLERANCE,
) -> tuple[PackedCurves, PackedSites]:
    """Angle emphasis of every channel, from the local beat where ``beat`` is set.

    Parameters
    ----------
    curves
        The unemphasised keys (not modified).
    t_rate, a_rate, anticipation, turn, reaction
        Per-channel rates and switches, shape ``(curves.count,)``, as for
        :func:`~engine.method.emphasis.emphasize_packed`.
    beat
        Per channel: True for spacing-independent emphasis (module docstring), False for
        the paper's (:func:`~engine.method.emphasis.emphasize_packed`, whose result it is).
    method
        The motion's interpolant (the displacement is evaluated with it).
    tolerance
        Zero tolerance for the key tests.

    Returns
    -------
    PackedCurves, PackedSites
        As :func:`~engine.method.emphasis.emphasize_packed`: emphasised keys strictly
        increasing in time within each channel, sites ordered by channel, then time (a
        site's ``key`` is the index of its key among the channel's own keys). Each channel
        depends on its own keys and settings only.
    """
    emphasised, sites = emphasize_packed(curves, t_rate, a_rate, anticipation, turn, reaction, tolerance)
    off = curves.offsets
    codes = packed_key_classes(curves.values, off, tolerance)
    passes = np.add.reduceat((codes == _PASS).astype(np.intp), off[:-1]) if curves.times.size else \
        np.zeros(curves.count, dtype=np.intp)
    passes[np.diff(off) == 0] = 0
    redo = np.flatnonzero(np.asarray(beat, dtype=bool) & (passes > 0))
    if redo.size == 0:
        return emphasised, sites
    keep = codes != _PASS
    beat_times, beat_values, beat_index, lengths = [], [], [], []
    beat_keys: list[np.ndarray] = []
    for c in redo.tolist():
        lo, hi = int(off[c]), int(off[c + 1])
        chosen = np.flatnonzero(keep[lo:hi])
        beat_times.append(curves.times[lo:hi][chosen])
        beat_values.append(curves.values[lo:hi][chosen])
        beat_index.append(chosen)
        beat_keys.append(chosen + lo)
        lengths.append(chosen.size)
    beat_off = np.zeros(redo.size + 1, dtype=np.intp)
    np.cumsum(lengths, out=beat_off[1:])
    # The beat keys keep their modes and Bézier handles (stored relative to their key), so
    # B and E_B are the curves the user shaped through them (issue 26: they were dropped).
    kept = np.concatenate(beat_keys)
    coarse = PackedCurves(np.concatenate(beat_times), np.concatenate(beat_values), beat_off,
                          None if curves.modes is None else curves.modes[kept],
                          None if curves.handles is None else curves.handles[kept])
    e_coarse, s_coarse = emphasize_packed(coarse, t_rate[redo], a_rate[redo], anticipation[redo],
                                          turn[redo], reaction[redo], tolerance)
    # Sites: the coarse key index back to the channel's own key index.
    own_key = np.concatenate(beat_index)[beat_off[s_coarse.channel] + s_coarse.key] if s_coarse.key.size \
        else s_coarse.key
    s_coarse = PackedSites(s_coarse.channel, s_coarse.kind, own_key.astype(np.intp), s_coarse.time,
                            s_coarse.angle)
    dense = _displaced([curves.channel(c) for c in redo.tolist()], coarse, e_coarse, method)
    return spliced_curves(emphasised, redo.tolist(), dense), spliced_sites(sites, redo.tolist(), s_coarse)


def _displaced(originals: Sequence[Channel], coarse: PackedCurves, e_coarse: PackedCurves,
               method: Interpolant) -> PackedCurves:
    """Per channel j: ``x_j + E_j - B_j`` at its whole frames, key times and control-point times."""
    times: list[FloatArray] = []
    values: list[FloatArray] = []
    modes: list[ModeArray] = []
    for j, channel in enumerate(originals):
        t = np.asarray(channel.times, dtype=np.float64)
        b, e = coarse.channel(j), e_coarse.channel(j)
        frames = np.arange(math.ceil(t[0]), math.floor(t[-1]) + 1, dtype=np.float64)
        grid = np.unique(np.concatenate([frames, t, np.asarray(e.times, dtype=np.float64)]))
        grid = grid[(grid >= t[0]) & (grid <= t[-1])]
        times.append(grid)
        values.append(channel.evaluate(grid, method) + e.evaluate(grid, method)
                      - b.evaluate(grid, method))
        # Per-key interpolation: each grid point takes its original key interval's mode.
        modes.append(channel.mode_codes()[np.searchsorted(t, grid, side="right") - 1])
    offsets = np.zeros(len(times) + 1, dtype=np.intp)
    np.cumsum([g.size for g in times], out=offsets[1:])
    all_m = np.concatenate(modes) if any(c.modes is not None for c in originals) else None
    return PackedCurves(np.concatenate(times), np.concatenate(values), offsets, all_m)
