"""Engine speed on a skeleton the size of the CMU capture in ``../shared/data``.

The motion is synthetic so the figure does not depend on the data being there:
31 objects x 3 axes = 93 rotation channels, 2,752 frames, a key every 8 frames
(plus one on the last frame), angles from a few random low-frequency sinusoids
per channel with some held stretches, so every key class (start, stop,
reversal, pass-through, hold) occurs.

Measured: the median time of ``engine.method.emphasis.emphasize`` plus
``engine.method.emphasis.sample`` at every frame (original and emphasised curves of
every channel), against a straightforward baseline in the same run: a Python
loop over channels that computes the control points with numpy and evaluates a
``scipy.interpolate.PchipInterpolator`` per curve. The baseline's numbers are
checked against the engine's before anything is timed.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from scipy.interpolate import PchipInterpolator

from benchmarks.common import Row, median_seconds
from engine.method.caf import CafSettings, cartoon_filter_motion, sample_caf
from engine.method.caf_incremental import refilter_after
from engine.method.emphasis import SHARED_GAP, ZERO_TOLERANCE, emphasize, emphasize_after, sample
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import AXES, Segment, Skeleton, SkeletonObject

TITLE = "Engine: emphasise and sample a capture-sized motion"
COMMAND = ".venv/bin/python -m benchmarks.run bench_engine"
FloatArray = npt.NDArray[np.float64]

N_FRAMES = 2752
KEY_STEP = 8
BUDGET_MS = 10.0

#: (name, parent) of a 31-object tree shaped like the CMU rig.
_TREE = [
    ("hips", None), ("lhipjoint", "hips"), ("lfemur", "lhipjoint"), ("ltibia", "lfemur"),
    ("lfoot", "ltibia"), ("ltoes", "lfoot"), ("rhipjoint", "hips"), ("rfemur", "rhipjoint"),
    ("rtibia", "rfemur"), ("rfoot", "rtibia"), ("rtoes", "rfoot"), ("lowerback", "hips"),
    ("upperback", "lowerback"), ("thorax", "upperback"), ("lowerneck", "thorax"),
    ("upperneck", "lowerneck"), ("head", "upperneck"), ("lclavicle", "thorax"),
    ("lhumerus", "lclavicle"), ("lradius", "lhumerus"), ("lwrist", "lradius"), ("lhand", "lwrist"),
    ("lfingers", "lhand"), ("lthumb", "lwrist"), ("rclavicle", "thorax"), ("rhumerus", "rclavicle"),
    ("rradius", "rhumerus"), ("rwrist", "rradius"), ("rhand", "rwrist"), ("rfingers", "rhand"),
    ("rthumb", "rwrist"),
]


def synthetic_skeleton() -> Skeleton:
    """31 objects, each a 0.2-long segment along +y offset to its parent's far end."""
    objs = [SkeletonObject(name, parent, (0.0, 0.2 if parent else 1.0, 0.0), Segment(0.2),
                           "ZXY" if i % 2 else "XYZ")
            for i, (name, parent) in enumerate(_TREE)]
    return Skeleton.build(objs)


def synthetic_motion(seed: int = 0, n_frames: int = N_FRAMES, step: int = KEY_STEP,
                     settings: EmphasisSettings | None = None) -> Motion:
    """The benchmark motion: smooth random angles keyed every ``step`` frames."""
    rng = np.random.default_rng(seed)
    sk = synthetic_skeleton()
    times = np.arange(0.0, n_frames, step)
    if times[-1] != n_frames - 1:
        times = np.append(times, float(n_frames - 1))
    rotations = {}
    for name in sk.names:
        for axis in AXES:
            amp = rng.uniform(5.0, 40.0, 3)
            period = rng.uniform(40.0, 400.0, 3)
            phase = rng.uniform(0.0, 2 * np.pi, 3)
            values = (amp[:, None] * np.sin(2 * np.pi * times[None, :] / period[:, None]
                                            + phase[:, None])).sum(axis=0)
            # Held stretches: a key repeats the previous one, giving starts and stops.
            held = rng.random(times.size) < 0.15
            for i in np.flatnonzero(held[1:]) + 1:
                values[i] = values[i - 1]
            rotations[(name, axis)] = Channel.make(times, values)
    chosen = settings or EmphasisSettings(t_rate=0.5, a_rate=0.5, shape_rate=0.0)
    return Motion(sk, rotations, 120.0, chosen)


def all_bezier(motion: Motion) -> Motion:
    """``motion`` with every rotation key Bézier (auto-clamped handles, Blender's default)."""
    for (obj, axis), channel in motion.rotations.items():
        motion = motion.with_channel(obj, axis, channel.with_modes(np.full(len(channel), BEZIER)))
    return motion


def engine_run(motion: Motion, frames: FloatArray) -> tuple[FloatArray, FloatArray]:
    """What the studio and the CLI do: emphasise every channel, sample at ``frames``."""
    s = sample(emphasize(motion), frames)
    return s.original, s.emphasised


def _baseline_keys(t: FloatArray, v: FloatArray, t_rate: float, a_rate: float
                   ) -> tuple[FloatArray, FloatArray]:
    """Emphasised keys of one channel, written plainly (loop over keys)."""
    n = t.size
    d_in = np.zeros(n)
    d_out = np.zeros(n)
    d_in[1:] = np.diff(v)
    d_out[:-1] = np.diff(v)
    zin = np.abs(d_in) <= ZERO_TOLERANCE
    zout = np.abs(d_out) <= ZERO_TOLERANCE
    start = zin & ~zout
    stop = ~zin & zout
    new_v = v.copy()
    extra_t: list[float] = []
    extra_v: list[float] = []
    for i in range(n):
        if start[i] and t_rate > 0:
            shared = i + 1 < n and stop[i + 1]
            f = min(t_rate, 1 - SHARED_GAP) if shared else t_rate
            extra_t.append(t[i] + (t[i + 1] - t[i]) / 2 * f)
            extra_v.append(v[i] - (v[i + 1] - v[i]) / 2 * a_rate)
        elif stop[i] and t_rate > 0:
            shared = i >= 1 and start[i - 1]
            f = min(t_rate, 1 - SHARED_GAP) if shared else t_rate
            extra_t.append(t[i] - (t[i] - t[i - 1]) / 2 * f)
            extra_v.append(v[i] + (v[i] - v[i - 1]) / 2 * a_rate)
        elif not zin[i] and not zout[i] and (d_in[i] > 0) != (d_out[i] > 0):
            new_v[i] = v[i] + (v[i] - (v[i - 1] + v[i + 1]) / 2) / 2 * a_rate
    all_t = np.concatenate([t, extra_t])
    order = np.argsort(all_t)
    return all_t[order], np.concatenate([new_v, extra_v])[order]


def baseline_run(motion: Motion, frames: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The straightforward way: per channel, control points, then two scipy PCHIPs."""
    sk = motion.skeleton
    original = np.zeros((frames.size, len(sk), 3))
    emphasised = np.zeros_like(original)
    for (obj, axis), ch in motion.rotations.items():
        s = motion.settings_for(obj)
        et, ev = _baseline_keys(ch.times, ch.values, s.t_rate, s.a_rate)
        i, j = sk.index(obj), AXES.index(axis)
        original[:, i, j] = PchipInterpolator(ch.times, ch.values)(np.clip(frames, ch.times[0], ch.times[-1]))
        emphasised[:, i, j] = PchipInterpolator(et, ev)(np.clip(frames, et[0], et[-1]))
    return original, emphasised


def max_difference(motion: Motion, frames: FloatArray) -> float:
    """Largest |engine - baseline| over both curves of every channel, degrees."""
    ours = engine_run(motion, frames)
    theirs = baseline_run(motion, frames)
    return float(max(np.abs(a - b).max() for a, b in zip(ours, theirs, strict=True)))


#: Width of the Cartoon Animation Filter's Laplacian of Gaussian, frames: 1/12 s at the
#: capture's 120 fps. The CAF pass costs in proportion to it (its kernel has 8 sigma + 1 taps),
#: so the ratio row's note gives the pass at 8 and 12 frames too.
CAF_SIGMA = 10.0
CAF_SIGMAS_SHOWN = (8.0, 12.0)
#: Budget of emphasise + sample against one CAF pass on the same data, same run.
CAF_RATIO_BUDGET = 1.0
#: Budgets of the product's CAF path on this motion: one re-filter per edit while the CAF
#: figure is shown (the live-editing issue's 16 ms per gesture step), one frame's sample.
CAF_EDIT_BUDGET_MS = 16.0
CAF_FRAME_BUDGET_MS = 1.0


def caf_pass(values: FloatArray, sigma: float = CAF_SIGMA) -> FloatArray:
    """One Cartoon Animation Filter pass (Wang et al. 2006) over ``(channels, frames)`` angles:
    ``x - x * LoG``, the second derivative of a Gaussian of width ``sigma`` frames
    (``scipy.ndimage.gaussian_filter1d``, order 2, along the frames), strength 1."""
    from scipy.ndimage import gaussian_filter1d  # type: ignore[import-untyped]

    return np.asarray(values - gaussian_filter1d(values, sigma, axis=1, order=2, mode="nearest"))


def run() -> list[Row]:
    motion = synthetic_motion()
    frames = np.arange(float(N_FRAMES))
    difference = max_difference(motion, frames)
    if difference > 1e-9:  # a wrong result is a failure, not "not measured here"
        raise ValueError(f"engine and baseline disagree by {difference:g} degrees")
    result = emphasize(motion)
    n_sites = len(result.sites)
    ours = median_seconds(lambda: engine_run(motion, frames), repeats=41, warmup=5)
    theirs = median_seconds(lambda: baseline_run(motion, frames), repeats=9, warmup=1)
    shaped = motion.with_settings(motion.settings.updated(shape_rate=0.02))
    with_shape = median_seconds(lambda: sample(emphasize(shaped), frames), repeats=21, warmup=3)
    sample_only = median_seconds(lambda: sample(result, frames), repeats=41, warmup=5)
    bezier = all_bezier(motion)
    with_bezier = median_seconds(lambda: engine_run(bezier, frames), repeats=11, warmup=2)
    size = f"{len(motion.rotations)} channels x {N_FRAMES:,} frames, {n_sites:,} control points"
    # The same data for the CAF: the unemphasised angles of every channel at every frame.
    original = engine_run(motion, frames)[0]
    data = np.ascontiguousarray(original.reshape(N_FRAMES, -1)[:, _flat_rows(motion)].T)
    # Interleaved, call for call, so that both see the same moments of this shared machine.
    engine_times, caf_times = _interleaved(lambda: engine_run(motion, frames), lambda: caf_pass(data))
    engine_median, caf = statistics.median(engine_times), statistics.median(caf_times)
    ratio = engine_median / caf
    others = {s: median_seconds(lambda s=s: caf_pass(data, s), repeats=21, warmup=3)
              for s in CAF_SIGMAS_SHOWN}
    # The product's CAF path (engine.method.caf): what an edit costs with the CAF figure shown.
    caf_auto = median_seconds(lambda: cartoon_filter_motion(result), repeats=21, warmup=3)
    caf_fixed = median_seconds(lambda: cartoon_filter_motion(result, CafSettings(sigma=CAF_SIGMA)),
                               repeats=21, warmup=3)
    filtered = cartoon_filter_motion(result)
    caf_frame = median_seconds(lambda: sample_caf(filtered, [N_FRAMES / 2 + 0.5]), repeats=41, warmup=5)
    # Per edit with the CAF figure shown (engine.method.caf_incremental.refilter_after): a key
    # moved on one channel, a rate changed, the strength changed; checked against the full pass.
    obj, axis = motion.channel_keys()[len(motion.channel_keys()) // 2]
    ch = motion.rotations[(obj, axis)]
    k = len(ch) // 2
    moved = motion.with_channel(obj, axis, ch.with_key(k, float(ch.times[k]), float(ch.values[k]) + 5.0))
    moved_result = emphasize_after(moved, result)
    refiltered = refilter_after(filtered, moved_result)
    caf_error = float(np.abs(refiltered.offset - cartoon_filter_motion(moved_result).offset).max())
    if caf_error > 1e-6:  # rounding only: the FFT length follows the widest sigma filtered
        raise ValueError(f"refilter_after and the full CAF pass disagree by {caf_error:g} degrees")
    caf_key = median_seconds(lambda: refilter_after(filtered, moved_result), repeats=41, warmup=5)
    caf_key_all = median_seconds(lambda: refilter_after(filtered, emphasize_after(moved, result)),
                                 repeats=21, warmup=3)
    retuned = emphasize_after(motion.with_settings(motion.settings.updated(t_rate=0.9)), result)
    caf_rate = median_seconds(lambda: refilter_after(filtered, retuned), repeats=41, warmup=5)
    caf_strength = median_seconds(lambda: refilter_after(filtered, result, CafSettings(strength=2.0)),
                                  repeats=41, warmup=5)
    return [
        Row("emphasize + sample (engine)", ours * 1e3, "ms", f"< {BUDGET_MS:g} ms",
            ours * 1e3 < BUDGET_MS, size),
        Row("baseline: per-channel loop + scipy PchipInterpolator", theirs * 1e3, "ms"),
        Row("speed-up over the baseline", theirs / ours, "x",
            note=f"engine and baseline agree to {difference:.1e} degrees"),
        Row("sample only (result reused, as the studio does per edit)", sample_only * 1e3, "ms"),
        Row("emphasize + sample, every key Bézier (auto-clamped handles)", with_bezier * 1e3, "ms",
            note="the same keys; Blender's F-curve segments, solved per value"),
        Row("emphasize + sample with shape emphasis (shape_rate 0.02)", with_shape * 1e3, "ms",
            note="adds equation 7 at every key time (Check from the interior angle in the parent's frame)"),
        Row(f"one Cartoon Animation Filter pass, same data (sigma {CAF_SIGMA:g} frames)", caf * 1e3, "ms",
            note=f"{data.shape[0]} x {data.shape[1]:,} angles, scipy gaussian_filter1d order 2 "
                 "(x - x * LoG); at sigma "
                 + ", ".join(f"{s:g}: {t * 1e3:.2f} ms" for s, t in others.items())),
        Row("emphasize + sample / one CAF pass", ratio, "x", f"<= {CAF_RATIO_BUDGET:g}x",
            ratio <= CAF_RATIO_BUDGET,
            f"medians of {len(engine_times)} calls each, the two interleaved: engine "
            f"{engine_median * 1e3:.2f} ms, "
            f"CAF {caf * 1e3:.2f} ms; against the CAF at sigma "
            + ", ".join(f"{s:g}: {engine_median / t:.2f}x" for s, t in others.items())),
        Row("CAF path, full pass: cartoon_filter_motion, automatic sigma",
            caf_auto * 1e3, "ms",
            note="once, when the CAF figure is shown or its sigma set: samples every frame, one sigma per "
                 "channel from its spectrum, all channels in one FFT; edits use refilter_after (below)"),
        Row(f"CAF path, full pass: cartoon_filter_motion, sigma {CAF_SIGMA:g} frames", caf_fixed * 1e3, "ms"),
        Row("CAF path per edit: a key moved on one channel (refilter_after)", caf_key * 1e3, "ms",
            f"< {CAF_EDIT_BUDGET_MS:g} ms", caf_key * 1e3 < CAF_EDIT_BUDGET_MS,
            f"compares the unemphasised keys of every channel, samples and filters the one changed; "
            f"equals the full pass to {caf_error:.1e} degrees"),
        Row("CAF path per edit: emphasize_after + refilter_after, the same key", caf_key_all * 1e3, "ms",
            f"< {CAF_EDIT_BUDGET_MS:g} ms", caf_key_all * 1e3 < CAF_EDIT_BUDGET_MS,
            "the engine's whole share of a key drag step with the CAF figure shown"),
        Row("CAF path per edit: a rate changed (refilter_after)", caf_rate * 1e3, "ms",
            f"< {CAF_EDIT_BUDGET_MS:g} ms", caf_rate * 1e3 < CAF_EDIT_BUDGET_MS,
            "no unemphasised curve changed: the filter's change is reused"),
        Row("CAF path per edit: the strength changed (refilter_after)", caf_strength * 1e3, "ms",
            f"< {CAF_EDIT_BUDGET_MS:g} ms", caf_strength * 1e3 < CAF_EDIT_BUDGET_MS,
            "the change is linear in A: rescaled, not refiltered"),
        Row("CAF path: sample_caf at one frame (a viewport repaint)", caf_frame * 1e3, "ms",
            f"< {CAF_FRAME_BUDGET_MS:g} ms", caf_frame * 1e3 < CAF_FRAME_BUDGET_MS),
    ]


def _interleaved(a: Callable[[], object], b: Callable[[], object], repeats: int = 61,
                 warmup: int = 5) -> tuple[list[float], list[float]]:
    """Wall times of ``a()`` and ``b()`` called alternately ``repeats`` times (after ``warmup``)."""
    times: tuple[list[float], list[float]] = ([], [])
    for i in range(warmup + repeats):
        for fn, out in ((a, times[0]), (b, times[1])):
            start = time.perf_counter()
            fn()
            if i >= warmup:
                out.append(time.perf_counter() - start)
    return times


def _flat_rows(motion: Motion) -> list[int]:
    """Columns of the ``(F, N * 3)`` angles that hold a keyed channel, in channel order."""
    index = {name: i for i, name in enumerate(motion.skeleton.names)}
    return [3 * index[obj] + AXES.index(axis) for obj, axis in motion.channel_keys()]
