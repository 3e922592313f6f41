"""Readable equations for emphasis sites and size keys, with the numbers filled in.

The studio shows these as hover tooltips so a class can read the paper's
equations off the screen, e.g. for the anticipation of arch-and-spread's waist::

    T_p = t_i + (t_{i+1} - t_i)/2 * t_rate = 0 + 16/2 * 0.5 = 4

Everything is recomputed from the unemphasised keys and the settings with the
same formulas as :mod:`engine.method.emphasis`, so the last number of each line equals
the site's value (a test checks this on every bundled demo).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from engine.method.emphasis import MIN_SIZE, REFERENCE_FPS, SHARED_GAP, EmphasisResult, ShapeKey, Site
from engine.model.curves import Channel, FloatArray, PackedCurves, values_at_own_keys
from engine.model.loops import loop_span, wrapped_keys
from engine.model.settings import EmphasisSettings

#: What each site kind is called in the paper (English, then the paper's term).
PRINCIPLE_NAMES: dict[str, str] = {
    "anticipation": "anticipation (yobi-dousa)",
    "turn": "turn / follow-through (orikaeshi)",
    "reaction": "reaction (riakushon)",
}


def number(value: float) -> str:
    """A compact number for display: up to 4 significant digits, no trailing zeros, no "-0"."""
    text = f"{value:.4g}"
    return "0" if text == "-0" else text


def _signed(value: float) -> str:
    """A number as an operand: negative ones in parentheses, so ``a - (-b)`` reads right."""
    text = number(value)
    return f"({text})" if text.startswith("-") else text


def _time_factor(expected_at_rate: float, actual: float, t_rate: float) -> tuple[float, str]:
    """The time factor the engine used, with a note when the shared-interval cap applied."""
    if abs(expected_at_rate - actual) <= 1e-9 * max(1.0, abs(actual)):
        return t_rate, "t_rate"
    capped = min(t_rate, 1.0 - SHARED_GAP)
    return capped, f"min(t_rate, {number(1.0 - SHARED_GAP)})"


def site_equations(channel: Channel, site: Site, settings: EmphasisSettings,
                   wrap: bool = False) -> tuple[str, str]:
    """The time and angle equations of one control point, with its numbers.

    Parameters
    ----------
    channel
        The site's unemphasised channel (``result.channel(obj, axis).original``).
    site
        A site of that channel, from :attr:`engine.method.emphasis.EmphasisResult.sites`.
    settings
        The settings that applied to the site's object (``motion.settings_for(obj)``).
    wrap
        The channel wraps around a loop (:func:`engine.model.loops.channel_wraps`): the
        neighbours of its first and last keys are those across the seam.

    Returns
    -------
    tuple of str
        ``(time_line, angle_line)``, each ``symbol = formula = numbers = result``.
        When the anticipation and reaction of one interval share it, the time line
        shows the capped factor (see :data:`engine.method.emphasis.SHARED_GAP`).
    """
    i = site.key
    if wrap and len(channel) > 1:
        channel, pad = wrapped_keys(channel)
        i += pad
    t, v = channel.times, channel.values
    ti, vi = float(t[i]), float(v[i])
    if site.kind == "anticipation":
        tn, vn = float(t[i + 1]), float(v[i + 1])
        factor, word = _time_factor(ti + (tn - ti) / 2.0 * settings.t_rate, site.time, settings.t_rate)
        time_value = ti + (tn - ti) / 2.0 * factor
        angle_value = vi - (vn - vi) / 2.0 * settings.a_rate
        time_line = (
            f"T_p = t_i + (t_{{i+1}} - t_i)/2 * {word} = "
            f"{number(ti)} + {_signed(tn - ti)}/2 * {number(factor)} = {number(time_value)}"
        )
        angle_line = (
            "Theta_p = theta_i - (theta_{i+1} - theta_i)/2 * a_rate = "
            f"{number(vi)} - {_signed(vn - vi)}/2 * {number(settings.a_rate)} = {number(angle_value)}"
        )
    elif site.kind == "reaction":
        tp, vp = float(t[i - 1]), float(v[i - 1])
        factor, word = _time_factor(ti - (ti - tp) / 2.0 * settings.t_rate, site.time, settings.t_rate)
        time_value = ti - (ti - tp) / 2.0 * factor
        angle_value = vi + (vi - vp) / 2.0 * settings.a_rate
        time_line = (
            f"T_r = t_i - (t_i - t_{{i-1}})/2 * {word} = "
            f"{number(ti)} - {_signed(ti - tp)}/2 * {number(factor)} = {number(time_value)}"
        )
        angle_line = (
            "Theta_r = theta_i + (theta_i - theta_{i-1})/2 * a_rate = "
            f"{number(vi)} + {_signed(vi - vp)}/2 * {number(settings.a_rate)} = {number(angle_value)}"
        )
    elif site.kind == "turn":
        vp, vn = float(v[i - 1]), float(v[i + 1])
        angle_value = vi + (vi - (vp + vn) / 2.0) / 2.0 * settings.a_rate
        time_line = f"T_t = t_i = {number(ti)}"
        angle_line = (
            "Theta_t = theta_i + (theta_i - (theta_{i-1} + theta_{i+1})/2)/2 * a_rate = "
            f"{number(vi)} + ({number(vi)} - ({number(vp)} + {_signed(vn)})/2)/2 * "
            f"{number(settings.a_rate)} = {number(angle_value)}"
        )
    else:
        raise ValueError(f"unknown site kind {site.kind!r}")
    return time_line, angle_line


def site_explanation(channel: Channel, site: Site, settings: EmphasisSettings, wrap: bool = False,
                     scale: float = 1.0) -> str:
    """A multi-line tooltip: the principle, where it acts, and both equations.

    Same parameters as :func:`site_equations`; ``scale`` the site's control scale
    (:class:`engine.model.site_controls.SiteControl`, above 0), by which ``site.angle``
    was scaled: a scale other than 1 adds the line that scales the equation's angle to
    ``site.angle`` (the value the curve goes through).
    """
    time_line, angle_line = site_equations(channel, site, settings, wrap)
    where = f"{site.object}.{site.axis}, key i = {site.key} at frame {number(float(channel.times[site.key]))}"
    lines = [PRINCIPLE_NAMES[site.kind], where, time_line, angle_line]
    if scale != 1.0 and scale > 0.0:
        key = float(channel.values[site.key])
        unscaled = key + (site.angle - key) / scale
        lines.append(f"scaled x{number(scale)}: theta_i + {number(scale)} * (Theta - theta_i) = "
                     f"{number(key)} + {number(scale)} * ({number(unscaled)} - {_signed(key)}) = "
                     f"{number(site.angle)}")
    return "\n".join(lines)


def shape_key_explanation(result: EmphasisResult, key: ShapeKey) -> str:
    """Equation 7 at one size key, with its numbers.

    Parameters
    ----------
    result
        The emphasis result the key comes from (its ``shapes``).
    key
        One of ``result.shapes[obj].keys``.

    Returns
    -------
    str
        ``size_i = 1 + |theta_i - theta_{i-1}|/(t_i - t_{i-1}) * Check * rate = ...``
        with the chosen axis and whether the joint opens or closes; the first and
        last keys say that their size is 1 by definition.
    """
    motion = result.motion
    shape = result.shapes[key.object]
    head = f"{key.object}, size key i = {key.key} at frame {number(key.time)}"
    last = len(shape.keys) - 1
    span = loop_span(motion)
    ends = (float(shape.curve.times[0]), float(shape.curve.times[-1]))
    seam = span is not None and last > 0 and ends == span
    if seam and key.key == 0:
        return "\n".join([head, f"size_0 = size_{last} (the loop's seam: its first and last keys are one)"])
    if not seam and (key.key == 0 or key.key == last):
        return "\n".join([head, f"size_{key.key} = 1 (first and last keys keep their size)"])
    prev = shape.keys[key.key - 1]
    try:
        channel = motion.rotations[(key.object, key.axis)]
        theta_prev, theta_now = (float(x) for x in channel.evaluate(
            np.array([prev.time, key.time]), motion.interpolant))
    except KeyError:
        theta_prev = theta_now = 0.0
    settings = motion.settings_for(key.object)
    dt = key.time - prev.time
    # The speed is per reference frame of 1/24 s (REFERENCE_FPS): a factor fps/24 off 24 fps.
    per_reference = motion.fps / REFERENCE_FPS
    raw = 1.0 + abs(theta_now - theta_prev) / dt * per_reference * key.check * settings.shape_rate
    opening = "opens: stretch" if key.check > 0 else "closes: squash"
    if motion.fps == REFERENCE_FPS:
        formula = "size_i = 1 + |theta_i - theta_{i-1}|/(t_i - t_{i-1}) * Check * rate = "
        factor = ""
    else:
        formula = ("size_i = 1 + |theta_i - theta_{i-1}|/(t_i - t_{i-1}) * fps/24 * Check * rate "
                   "(the speed per 1/24 s) = ")
        factor = f" * {number(motion.fps)}/24"
    lines = [
        head,
        f"axis {key.axis} moves most; the joint {opening} (Check = {key.check:+d})",
        formula + f"1 + |{number(theta_now)} - {_signed(theta_prev)}|/{_signed(dt)}{factor} * "
        f"({key.check:+d}) * {number(settings.shape_rate)} = {number(raw)}",
    ]
    if abs(raw - key.size) > 1e-9:
        switched = settings.stretch if key.check > 0 else settings.squash
        reason = "switched off" if not switched else "clamped to the minimum size"
        lines.append(f"used: {number(key.size)} ({reason})")
    return "\n".join(lines)


def size_samples(result: EmphasisResult, obj: str, frames: npt.ArrayLike) -> FloatArray:
    """The size of object ``obj`` at ``frames`` as the viewport draws it (for plotting).

    Interpolates the object's size keys (equation 7) like :func:`engine.method.emphasis.sample`
    does, floored at :data:`engine.method.emphasis.MIN_SIZE`; 1 everywhere for an object with
    no shape emphasis. Cheaper than ``sample`` when only one object's size is needed.

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize` (not modified).
    obj
        An object of the skeleton.
    frames
        Frame times, any order.

    Returns
    -------
    ndarray
        ``(F,)`` sizes, a fresh array.
    """
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    motion = result.motion
    shape = result.shapes.get(obj)
    if shape is None or motion.settings_for(obj).shape_rate <= 0.0:
        return np.ones(q.size)
    return np.maximum(shape.curve.evaluate(q, motion.interpolant), MIN_SIZE)


def key_sizes(result: EmphasisResult, objects: list[str]) -> list[FloatArray]:
    """The sizes of each of ``objects`` at its size keys' times: what :func:`size_samples` gives
    at ``result.shapes[obj].curve.times``, bit for bit, without interpolating where the key
    values are those sizes (:func:`~engine.model.curves.values_at_own_keys`).

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize` (not modified).
    objects
        Objects of ``result.shapes`` (the caller's obligation).

    Returns
    -------
    list of numpy.ndarray
        Per object, ``(K,)`` sizes at its ``K`` size keys, fresh arrays.
    """
    curves = [result.shapes[obj].curve for obj in objects]
    if not curves:
        return []
    exact = values_at_own_keys(PackedCurves.from_channels(curves))
    out: list[FloatArray] = []
    for obj, curve, direct in zip(objects, curves, exact.tolist(), strict=True):
        if result.motion.settings_for(obj).shape_rate <= 0.0:
            out.append(np.ones(curve.times.size))
        elif direct:
            out.append(np.maximum(curve.values, MIN_SIZE))
        else:
            out.append(size_samples(result, obj, curve.times))
    return out
