"""Curve figures in the style of the paper's Figs. 4 and 5, drawn with matplotlib (Agg).

For one object: each keyed rotation axis in its own panel, the unemphasised curve
dotted and the emphasised curve solid, the keys marked, and every control point
(anticipation, turn, reaction) marked with its own symbol and labelled with the
principle's name. When the object has shape emphasis, a last panel shows its size
curve (stretch above 1, squash below) against the unemphasised size 1.

matplotlib is used through ``Figure`` and the Agg canvas directly (no pyplot), so
plotting never touches a GUI backend or global state, even inside the studio.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from app.render.export import ExportError, check_target
from engine.emphasis import EmphasisResult, Site
from engine.motion_json import write_atomic
from engine.skeleton import AXES

PLOT_EXTENSIONS = (".png", ".svg")
#: Axis colours shared with the studio's curve editor convention: x red, y green, z blue.
AXIS_COLORS = {"x": "#c0392b", "y": "#2e8b57", "z": "#2c6fbb"}
ORIGINAL_COLOR = "#555555"
SIZE_COLOR = "#8e44ad"
SITE_STYLE = {
    "anticipation": ("^", "#d35400"),
    "turn": ("D", "#7d3c98"),
    "reaction": ("s", "#117a65"),
}
SAMPLES_PER_FRAME = 8
PNG_DPI = 150


def plotted_axes(result: EmphasisResult, obj: str, axis: str | None = None) -> list[str]:
    """The axes a plot of ``obj`` shows: ``axis`` alone, or every keyed axis of ``obj``.

    Raises
    ------
    ExportError
        For an unknown object or axis, or an axis without keys; the message lists what exists.
    """
    motion = result.motion
    if obj not in motion.skeleton.names:
        keyed = sorted({o for o, _ in result.keys}, key=motion.skeleton.index)
        raise ExportError(f"no object {obj!r}; objects with keys: {', '.join(keyed) or '(none)'}")
    have = [a for a in AXES if (obj, a) in motion.rotations]
    if axis is not None:
        if axis not in AXES:
            raise ExportError(f"axis {axis!r}: expected x, y or z")
        if axis not in have:
            raise ExportError(f"object {obj!r} has no keys on axis {axis}; keyed axes: "
                              f"{', '.join(have) or '(none)'}")
        return [axis]
    if not have and obj not in result.shapes:
        raise ExportError(f"object {obj!r} has no keys")
    return have


def _has_shape(result: EmphasisResult, obj: str) -> bool:
    shape = result.shapes.get(obj)
    if shape is None or result.motion.settings_for(obj).shape_rate <= 0.0:
        return False
    return bool(np.any(np.abs(shape.curve.values - 1.0) > 1e-9))


def _annotate(ax: Axes, x: float, y: float, text: str, color: str, above: bool) -> None:
    ax.annotate(text, (x, y), xytext=(0, 14 if above else -16), textcoords="offset points",
                ha="center", va="bottom" if above else "top", fontsize=8.5, color=color,
                arrowprops={"arrowstyle": "-", "color": color, "lw": 0.6, "shrinkA": 0, "shrinkB": 3})


def _angle_panel(ax: Axes, result: EmphasisResult, obj: str, axis: str) -> None:
    motion = result.motion
    ch = result.channel(obj, axis)
    lo, hi = float(ch.original.times[0]), float(ch.original.times[-1])
    q = np.linspace(lo, hi, max(int((hi - lo) * SAMPLES_PER_FRAME), 2) + 1)
    color = AXIS_COLORS[axis]
    ax.plot(q, ch.original.evaluate(q, motion.interpolant), linestyle=(0, (1.2, 2.0)), lw=1.6,
            color=ORIGINAL_COLOR, label="unemphasised", zorder=2)
    ax.plot(q, ch.emphasised.evaluate(q, motion.interpolant), lw=1.8, color=color,
            label="emphasised", zorder=3)
    ax.plot(ch.original.times, ch.original.values, "o", ms=6, mfc="white", mec=ORIGINAL_COLOR,
            mew=1.4, label="key", zorder=4)
    span = float(np.ptp(np.concatenate([ch.original.values, ch.emphasised.values]))) or 1.0
    seen: set[str] = set()
    for site in ch.sites:
        marker, site_color = SITE_STYLE[site.kind]
        label = site.kind if site.kind not in seen else None
        seen.add(site.kind)
        ax.plot([site.time], [site.angle], marker, ms=7, color=site_color, label=label, zorder=5)
        if site.kind == "turn":
            key_value = float(ch.original.values[site.key])
            ax.annotate("", (site.time, site.angle), xytext=(site.time, key_value),
                        arrowprops={"arrowstyle": "->", "color": site_color, "lw": 0.9}, zorder=4)
        above = _label_above(ch.original.values, site, span)
        _annotate(ax, site.time, site.angle, site.kind, site_color, above)
    ax.set_ylabel(f"{axis} angle (deg)")
    ax.margins(x=0.03, y=0.22)
    for t in ch.original.times:
        ax.axvline(float(t), color="#dddddd", lw=0.7, zorder=0)
    ax.grid(axis="y", color="#eeeeee", lw=0.7)
    ax.legend(loc="best", fontsize=8, frameon=False, ncol=2)


def _label_above(values: Sequence[float] | np.ndarray, site: Site, span: float) -> bool:
    """Labels go on the side of the point away from the curve's middle."""
    middle = (float(np.max(values)) + float(np.min(values))) / 2.0
    return site.angle >= middle - 1e-9 * span


def _size_panel(ax: Axes, result: EmphasisResult, obj: str) -> None:
    motion = result.motion
    shape = result.shapes[obj]
    lo, hi = float(shape.curve.times[0]), float(shape.curve.times[-1])
    q = np.linspace(lo, hi, max(int((hi - lo) * SAMPLES_PER_FRAME), 2) + 1)
    ax.plot(q, np.ones_like(q), linestyle=(0, (1.2, 2.0)), lw=1.6, color=ORIGINAL_COLOR,
            label="unemphasised (1)")
    ax.plot(q, np.maximum(shape.curve.evaluate(q, motion.interpolant), 0.0), lw=1.8, color=SIZE_COLOR,
            label="emphasised size")
    for key in shape.keys:
        ax.plot([key.time], [key.size], "o", ms=6, color=SIZE_COLOR, mfc="white", mew=1.4, zorder=4)
        if abs(key.size - 1.0) > 1e-9:
            word = "stretch" if key.size > 1.0 else "squash"
            _annotate(ax, key.time, key.size, f"{word} {key.size:.2f}", SIZE_COLOR, key.size > 1.0)
    ax.axhline(1.0, color="#dddddd", lw=0.7, zorder=0)
    for key in shape.keys:
        ax.axvline(key.time, color="#dddddd", lw=0.7, zorder=0)
    ax.set_ylabel("size")
    ax.margins(x=0.03, y=0.3)
    ax.legend(loc="best", fontsize=8, frameon=False)


def curve_figure(result: EmphasisResult, obj: str, axis: str | None = None) -> Figure:
    """The figure for ``obj`` (see the module docstring); raises :class:`ExportError`."""
    axes = plotted_axes(result, obj, axis)
    shape = _has_shape(result, obj)
    panels = len(axes) + (1 if shape else 0)
    if panels == 0:
        raise ExportError(f"object {obj!r} has no keys and no shape emphasis to plot")
    heights = [3.0] * len(axes) + ([2.0] if shape else [])
    fig = Figure(figsize=(7.0, 0.6 + sum(heights)), layout="constrained")
    grid = fig.add_gridspec(panels, 1, height_ratios=heights)
    first: Axes | None = None
    all_axes: list[Axes] = []
    for i in range(panels):
        ax = fig.add_subplot(grid[i], sharex=first)
        first = first or ax
        all_axes.append(ax)
        for side in ("top", "right"):
            ax.spines[side].set_visible(False)
    for ax, a in zip(all_axes, axes, strict=False):
        _angle_panel(ax, result, obj, a)
    if shape:
        _size_panel(all_axes[-1], result, obj)
    all_axes[-1].set_xlabel("frame")
    s = result.motion.settings_for(obj)
    name = result.motion.source.get("name")
    title = f"{obj}" + (f" ({name})" if isinstance(name, str) else "")
    fig.suptitle(f"{title}: t_rate {s.t_rate:g}, a_rate {s.a_rate:g}, shape rate {s.shape_rate:g}",
                 fontsize=10)
    return fig


def export_plot(result: EmphasisResult, path: str | os.PathLike[str], obj: str,
                axis: str | None = None) -> Path:
    """Write :func:`curve_figure` to ``path`` (PNG or SVG, by extension), atomically."""
    target = check_target(path, PLOT_EXTENSIONS)
    fig = curve_figure(result, obj, axis)
    fmt = target.suffix.lower().lstrip(".")
    canvas = FigureCanvasAgg(fig)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as handle:
            canvas.print_figure(handle, format=fmt, dpi=PNG_DPI)

    write_atomic(target, write)
    return target
