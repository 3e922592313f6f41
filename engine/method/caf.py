"""The Cartoon Animation Filter (Wang, Drucker, Agrawala and Cohen, SIGGRAPH 2006), beside the paper's method.

Per channel, on the densely sampled unemphasised curve ``x(t)``:

    x*(t) = x(t) - A * (x conv LoG_sigma)(t),     LoG_sigma(t) = sigma**2 * d2/dt2 G_sigma(t)

with ``G_sigma`` the unit-area Gaussian of standard deviation ``sigma`` frames. The
sign convention: ``LoG_sigma`` is the second derivative of the Gaussian itself (negative
at its centre, the "Mexican hat" upside down), so ``x conv LoG_sigma`` is the second
derivative of the smoothed curve and ``x*`` subtracts it. Where a move speeds up
(``x'' > 0`` for a rise) the curve first dips the other way (anticipation); where it
slows down it overshoots (follow-through). Printed versions that write ``x + A ...``
use the inverted kernel; the result is the same filter.

The kernel is scale-normalised (the factor ``sigma**2``): ``A`` is dimensionless and
means the same at any frame rate and any ``sigma``. A sine of angular frequency
``omega`` (radians per frame) comes out scaled by ``1 + A (omega sigma)^2
exp(-(omega sigma)^2 / 2)``, most (``1 + 2 A / e``) at ``omega sigma = sqrt(2)``. The
filter's own unnormalised strength is ``A sigma**2`` (frames squared).

Automatic ``sigma`` (:func:`dominant_sigma`): the channel's dominant angular frequency
``omega_d`` is the peak of the power spectrum of the curve minus the straight line through
its end values (so that holds at both ends do not read as a frequency), at one cycle per
span or faster; ``sigma = sqrt(2) / omega_d``, the width whose gain peaks at that frequency,
limited to [:data:`MIN_SIGMA`, a quarter of the span] and to one second of frames
(:data:`MAX_SIGMA_SECONDS`).

There is no key classification: anticipation and follow-through emerge wherever the
curve accelerates, at keys or not. Translations and sizes are left as they are (the
paper's method never changes translations either); planted feet are not held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from engine.errors import SettingsError
from engine.method.emphasis import EmphasisResult, SampledMotion, sample
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES
from engine.signal import correlate1d, next_fast_len
from engine.types import FloatArray

#: The kernel reaches this many sigmas either side (the Gaussian there is e^-24.5 of its peak).
TRUNCATE = 7.0
#: Smallest automatic sigma, frames.
MIN_SIGMA = 1.0
#: Largest automatic sigma, seconds: slower swings than a few seconds are not what the filter
#: exaggerates, and the cost grows with the width (the curves are extended by 7 sigma).
MAX_SIGMA_SECONDS = 1.0
#: Largest strength accepted (beyond it every motion is noise).
MAX_STRENGTH = 100.0
#: Spectrum zero-padding factor for :func:`dominant_sigma` (finer frequency steps).
PAD = 2


@dataclass(frozen=True)
class CafSettings:
    """The Cartoon Animation Filter's parameters.

    ``strength`` is A (dimensionless, >= 0, at most :data:`MAX_STRENGTH`); ``sigma`` the
    Gaussian's width in frames (> 0), or None for the automatic per-channel width
    (:func:`dominant_sigma`).
    """

    strength: float = 1.0
    sigma: float | None = None

    def __post_init__(self) -> None:
        s = self.strength
        if isinstance(s, bool) or not isinstance(s, (int, float)) or not math.isfinite(s):
            raise SettingsError(f"CAF strength must be a finite number, got {s!r}")
        if not 0.0 <= s <= MAX_STRENGTH:
            raise SettingsError(f"CAF strength must lie in [0, {MAX_STRENGTH:g}], got {s:g}")
        if self.sigma is not None:
            g = self.sigma
            if isinstance(g, bool) or not isinstance(g, (int, float)) or not math.isfinite(g) or g <= 0:
                raise SettingsError(f"CAF sigma must be a positive number of frames, got {g!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (``sigma`` null when automatic)."""
        return {"strength": self.strength, "sigma": self.sigma}


def log_kernel(sigma: float, step: float = 1.0) -> FloatArray:
    """The sampled, scale-normalised LoG ``sigma^2 G''(t) * step`` at ``t = k step``,
    ``|t| <= TRUNCATE sigma``: a discrete convolution with it approximates the integral.

    Parameters
    ----------
    sigma
        Gaussian width, frames (> 0).
    step
        Sample spacing, frames (> 0).

    Returns
    -------
    FloatArray
        ``(2 R + 1,)`` taps, symmetric, summing to 0 (centre tap about ``-step / (sigma sqrt(2 pi))``).
    """
    if not (sigma > 0 and step > 0):
        raise ValueError(f"sigma and step must be positive, got {sigma!r}, {step!r}")
    radius = max(1, math.ceil(TRUNCATE * sigma / step))
    t = np.arange(-radius, radius + 1, dtype=np.float64) * step
    u = (t / sigma) ** 2
    gauss = np.exp(-0.5 * u) / (sigma * math.sqrt(2.0 * math.pi))
    taps = (u - 1.0) * gauss * step
    # The cut tails (and coarse sampling) leave a tiny sum; take it out in proportion to the
    # Gaussian so that constants pass exactly (lines too: the taps stay symmetric).
    taps -= taps.sum() * gauss / gauss.sum()
    return np.asarray(taps)


def cartoon_filter(values: npt.ArrayLike, sigma: float, strength: float, step: float = 1.0) -> FloatArray:
    """``x - A (x conv LoG_sigma)`` along the last axis of ``values`` (samples ``step`` frames apart).

    Beyond the ends the curve holds its end values (as a motion does outside its keys).

    Parameters
    ----------
    values
        ``(..., S)`` samples of one or more curves (not modified).
    sigma
        Gaussian width, frames.
    strength
        A, dimensionless.
    step
        Sample spacing, frames.

    Returns
    -------
    FloatArray
        A new array of the same shape.
    """
    x = np.asarray(values, dtype=np.float64)
    if strength == 0.0 or x.shape[-1] == 0:
        return np.array(x, copy=True)
    kernel = log_kernel(sigma, step)
    smoothed = correlate1d(x, kernel)
    return np.asarray(x - strength * smoothed)


def cartoon_filter_many(values: npt.ArrayLike, sigmas: npt.ArrayLike, strength: float,
                        step: float = 1.0) -> FloatArray:
    """:func:`cartoon_filter` of many curves at once, each with its own width, through the FFT.

    Each row of ``values`` ``(C, S)`` is extended by its end values :data:`TRUNCATE` times
    its largest width either side and multiplied in the frequency domain by the filter's
    transfer function ``1 + A (omega sigma)^2 exp(-(omega sigma)^2 / 2)``: the same filter
    as the sampled kernel (they differ by that kernel's aliasing, about ``e^(-2 pi^2 sigma^2)``),
    at a cost that does not grow with ``sigma``.

    Parameters
    ----------
    values
        ``(C, S)`` curves (not modified).
    sigmas
        ``(C,)`` widths, frames (> 0).
    strength
        A.
    step
        Sample spacing, frames.

    Returns
    -------
    FloatArray
        ``(C, S)``, new.
    """
    x = np.asarray(values, dtype=np.float64)
    widths = np.asarray(sigmas, dtype=np.float64).reshape(-1)
    if x.ndim != 2 or widths.size != x.shape[0]:
        raise ValueError(f"values must be (C, S) with one sigma per row, got {x.shape} and {widths.shape}")
    if x.size == 0 or strength == 0.0:
        return np.array(x, copy=True)
    pad = math.ceil(TRUNCATE * float(widths.max()) / step) + 1
    n = x.shape[1]
    length = next_fast_len(n + 2 * pad)
    extended = np.empty((x.shape[0], length))
    extended[:, :pad] = x[:, :1]
    extended[:, pad: pad + n] = x
    extended[:, pad + n:] = x[:, -1:]
    omega = 2.0 * math.pi * np.fft.rfftfreq(length, d=step)  # radians per frame
    u = (omega[None, :] * widths[:, None]) ** 2
    gain = 1.0 + strength * u * np.exp(-0.5 * u)
    out = np.fft.irfft(np.fft.rfft(extended, axis=1) * gain, n=length, axis=1)
    return np.asarray(out[:, pad: pad + n])


def dominant_sigma(values: npt.ArrayLike, step: float = 1.0, max_sigma: float = math.inf) -> float | None:
    """The automatic width for one curve ``(S,)`` sampled ``step`` frames apart.

    ``sqrt(2) / omega_d``, with ``omega_d`` (radians per frame) the peak of the power
    spectrum of the curve minus the line through its end values, zero-padded
    :data:`PAD` times, searched at one cycle per span and above; limited to
    [:data:`MIN_SIGMA`, min(span / 4, ``max_sigma``)]. None for a curve that does not move.
    """
    x = np.asarray(values, dtype=np.float64).reshape(1, -1)
    return dominant_sigmas(x, step, max_sigma)[0]


def dominant_sigmas(values: npt.ArrayLike, step: float = 1.0,
                    max_sigma: float = math.inf) -> list[float | None]:
    """:func:`dominant_sigma` of every row of ``values`` ``(C, S)``, in one transform."""
    x = np.asarray(values, dtype=np.float64)
    c, n = x.shape
    if n < 3:
        return [None] * c
    line = x[:, :1] + (x[:, -1:] - x[:, :1]) * np.linspace(0.0, 1.0, n)[None, :]
    detrended = x - line
    moves = np.any(np.abs(detrended) > 1e-12, axis=1) | (np.abs(x[:, -1] - x[:, 0]) > 1e-12)
    span = (n - 1) * step
    padded = PAD * n
    spectrum = np.fft.rfft(detrended, padded, axis=1)
    power = spectrum.real ** 2 + spectrum.imag ** 2
    first = PAD  # one cycle per n samples
    out: list[float | None] = []
    peaks = first + np.argmax(power[:, first:], axis=1) if power.shape[1] > first else None
    for row in range(c):
        if not moves[row]:
            out.append(None)
            continue
        if peaks is None or not np.any(power[row, first:] > 0):
            omega = 2.0 * math.pi / span  # a straight ramp: the slowest frequency there is
        else:
            omega = 2.0 * math.pi * int(peaks[row]) / (padded * step)
        sigma = math.sqrt(2.0) / omega
        out.append(float(min(max(sigma, MIN_SIGMA), max(MIN_SIGMA, min(span / 4.0, max_sigma)))))
    return out


@dataclass(frozen=True, eq=False)
class CafResult:
    """The filter applied to a motion's unemphasised angles.

    ``frames`` ``(S,)`` the grid it ran on (``step`` frames apart, the keys' span);
    ``offset`` ``(S, N, 3)`` the filter's change to the angles there (degrees, zero for
    unkeyed channels); ``sigmas`` the width used per keyed channel (None: the channel
    does not move).
    """

    result: EmphasisResult
    settings: CafSettings
    frames: FloatArray
    step: float
    offset: FloatArray
    sigmas: dict[ChannelKey, float | None]

    @property
    def motion(self) -> Motion:
        """The motion filtered."""
        return self.result.motion


def grid_step(settings: CafSettings) -> float:
    """Sample spacing of the filter's grid, frames: 1, or a user sigma if smaller."""
    return 1.0 if settings.sigma is None else min(1.0, settings.sigma)


def cartoon_filter_motion(result: EmphasisResult, settings: CafSettings = CafSettings()) -> CafResult:
    """Run the filter on every keyed rotation channel of ``result.motion``.

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize`; its unemphasised curves (the
        capture, for motions that carry one) are what is filtered.
    settings
        Strength and width.

    Returns
    -------
    CafResult
        For :func:`sample_caf`.
    """
    motion = result.motion
    lo, hi = motion.frame_range()
    step = grid_step(settings)
    count = int(math.floor((hi - lo) / step + 1e-9)) + 1
    frames = lo + step * np.arange(count, dtype=np.float64)
    original = sample(result, frames).original
    offset = np.zeros_like(original)
    names = {name: i for i, name in enumerate(motion.skeleton.names)}
    keys = motion.channel_keys()
    objs = np.array([names[obj] for obj, _ in keys], dtype=np.intp)
    axes = np.array([AXES.index(axis) for _, axis in keys], dtype=np.intp)
    rows = np.ascontiguousarray(original[:, objs, axes].T)  # (C, S)
    if settings.sigma is None:
        widths = dominant_sigmas(rows, step, max_sigma=motion.fps * MAX_SIGMA_SECONDS)
    else:
        still = np.ptp(rows, axis=1) == 0.0 if rows.size else np.zeros(0, dtype=bool)
        widths = [None if flat else settings.sigma for flat in still.tolist()]
    sigmas: dict[ChannelKey, float | None] = dict(zip(keys, widths, strict=True))
    moving = [k for k, w in enumerate(widths) if w is not None]
    if moving and settings.strength > 0.0:
        chosen = rows[moving]
        moving_widths = [w for w in widths if w is not None]
        change = cartoon_filter_many(chosen, moving_widths, settings.strength, step) - chosen
        offset[:, objs[moving], axes[moving]] = change.T
    return CafResult(result, settings, frames, step, offset, sigmas)


def sample_caf(caf: CafResult, frames: npt.ArrayLike) -> SampledMotion:
    """The motion at ``frames`` with the filtered angles as the emphasised ones.

    ``original`` and ``translation`` are :func:`engine.method.emphasis.sample`'s;
    ``emphasised`` adds the filter's change, interpolated linearly between grid
    samples (exact on them); ``size`` is 1 (the filter has no shape emphasis).
    """
    s = sample(caf.result, frames)
    q = s.frames
    g = caf.frames
    if g.size == 1:
        change = np.broadcast_to(caf.offset[0], s.original.shape)
    else:
        pos = np.clip((q - g[0]) / caf.step, 0.0, g.size - 1.0)
        i0 = np.minimum(np.floor(pos).astype(np.intp), g.size - 2)
        w = (pos - i0)[:, None, None]
        change = caf.offset[i0] * (1.0 - w) + caf.offset[i0 + 1] * w
    emphasised = s.original + change
    return SampledMotion(q, s.original, emphasised, np.ones_like(s.size), s.translation)
