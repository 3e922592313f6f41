"""Curve figures in the style of the paper's Figs. 4 and 5, drawn with matplotlib (Agg).

For one object: each keyed rotation axis in its own panel, the unemphasised curve
dotted and the emphasised curve solid, the keys marked, and every control point
(anticipation, turn, reaction) marked with its own symbol and labelled with the
principle's name. When the object has shape emphasis, a last panel shows its size
curve (stretch above 1, squash below) against the unemphasised size 1.

Labels are drawn only where they can be read: a figure labels at most
:data:`MAX_LABELLED_SITES` control points (and stretch/squash keys), panels with the
fewest first. A long capture has hundreds per channel; their labels would only pile
into an unreadable band, and cost matplotlib a text layout and an arrow clip each,
measured again by every layout pass and legend search: minutes for one capture object.
An unlabelled panel draws its points as one marker series per principle and the
turns' moves as one line collection, and its legend sits at a fixed place above the
panel, titled with the count and "labels omitted". A labelled panel (every paper
figure) is drawn in full, its legend in the corner that covers least; that
legend stays out of the layout (inside the panel it cannot change it), so only
drawing looks for the corner.

matplotlib is used through ``Figure`` and the Agg canvas directly (no pyplot), so
plotting never touches a GUI backend or global state, even inside the studio.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from app.render.export import ExportError, check_target
from engine.formats.files import write_atomic
from engine.method.emphasis import SITE_KINDS, EmphasisResult, Site
from engine.model.skeleton import AXES

if TYPE_CHECKING:  # matplotlib (~0.5 s to import) loads only when a figure is drawn
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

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
#: A curve is sampled at most this many times (about four per pixel of the 7 in, 150 dpi
#: panel): a plot's work follows what it draws, not the key span (keys at frames 0 and
#: 1e7 are two keys, not 80 million samples). Spans up to 512 frames keep 8 per frame.
MAX_CURVE_SAMPLES = 4096
#: At most this many key (and control point) markers per series; more are thinned evenly
#: (they would overlap on the panel's ~1000 pixels anyway) and the legend says so.
MAX_MARKERS = 4096
PNG_DPI = 150
#: The most control points (and size keys) one figure labels; panels are labelled fewest
#: first while the total stays within it, the others show their points unlabelled.
MAX_LABELLED_SITES = 30
#: A faint vertical line marks each key only when a panel has at most this many keys
#: (more would grey the whole panel; the hollow circles still mark every key).
MAX_KEY_LINES = 120
#: progress(done, total) after each panel and once written; it may raise ExportCancelledError.
Progress = Callable[[int, int], None]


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


def curve_samples(lo: float, hi: float, key_times: np.ndarray) -> np.ndarray:
    """Where a panel evaluates its curves: :data:`SAMPLES_PER_FRAME` per frame from ``lo``
    to ``hi``, at most :data:`MAX_CURVE_SAMPLES` (then with the key times added, when
    there are at most as many keys, so no key's extreme falls between samples)."""
    wanted = (hi - lo) * SAMPLES_PER_FRAME
    count = int(min(max(wanted, 2.0), float(MAX_CURVE_SAMPLES)))
    q = np.linspace(lo, hi, count + 1)
    if wanted > MAX_CURVE_SAMPLES and key_times.size <= MAX_CURVE_SAMPLES:
        q = np.union1d(q, key_times)
    return q


def thinned(count: int) -> np.ndarray:
    """Indices of at most :data:`MAX_MARKERS` of ``count`` markers, evenly spread, first and last kept."""
    if count <= MAX_MARKERS:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, MAX_MARKERS).round().astype(np.int64))


def _has_shape(result: EmphasisResult, obj: str) -> bool:
    shape = result.shapes.get(obj)
    if shape is None or result.motion.settings_for(obj).shape_rate <= 0.0:
        return False
    return bool(np.any(np.abs(shape.curve.values - 1.0) > 1e-9))


def _annotate(ax: Axes, x: float, y: float, text: str, color: str, above: bool) -> None:
    ax.annotate(text, (x, y), xytext=(0, 14 if above else -16), textcoords="offset points",
                ha="center", va="bottom" if above else "top", fontsize=8.5, color=color,
                arrowprops={"arrowstyle": "-", "color": color, "lw": 0.6, "shrinkA": 0, "shrinkB": 3})


def _angle_panel(ax: Axes, result: EmphasisResult, obj: str, axis: str, labelled: bool) -> None:
    motion = result.motion
    ch = result.channel(obj, axis)
    lo, hi = float(ch.original.times[0]), float(ch.original.times[-1])
    q = curve_samples(lo, hi, np.asarray(ch.original.times, dtype=float))
    color = AXIS_COLORS[axis]
    sites = result.site_arrays(obj, axis)
    dense = not labelled
    ax.plot(q, ch.original.evaluate(q, motion.interpolant), linestyle=(0, (1.2, 2.0)), lw=1.6,
            color=ORIGINAL_COLOR, label="unemphasised", zorder=2)
    ax.plot(q, ch.emphasised.evaluate(q, motion.interpolant), lw=1.8, color=color,
            label="emphasised", zorder=3)
    key_size = (4.0, 1.0) if dense else (6, 1.4)
    count = len(ch.original.times)
    shown = thinned(count)
    key_label = "key" if shown.size == count else f"key ({shown.size} of {count})"
    ax.plot(np.asarray(ch.original.times)[shown], np.asarray(ch.original.values)[shown], "o", ms=key_size[0],
            mfc="white", mec=ORIGINAL_COLOR, mew=key_size[1], label=key_label, zorder=4)
    # Only the sites that move the curve (none at rates 0) are drawn as emphasis.
    live = sites.effective if sites.effective is not None else np.ones(len(sites), dtype=bool)
    if dense:
        _site_markers(ax, ch.original.values, sites.kind[live], sites.key[live], sites.time[live],
                      sites.angle[live])
    else:
        _labelled_sites(ax, ch.original.values, ch.emphasised.values,
                        [site for site, on in zip(ch.sites, live.tolist(), strict=True) if on])
    ax.set_ylabel(f"{axis} angle (deg)")
    ax.margins(x=0.03, y=0.22)
    _key_lines(ax, ch.original.times)
    ax.grid(axis="y", color="#eeeeee", lw=0.7)
    if dense:
        _dense_legend(ax, len(sites), "control points")
    else:
        _corner_legend(ax, ncol=2)


def _labelled_sites(ax: Axes, key_values: np.ndarray, emphasised_values: np.ndarray,
                    sites: Sequence[Site]) -> None:
    """Few control points: each marked, labelled with its principle, turns with an arrow."""
    span = float(np.ptp(np.concatenate([key_values, emphasised_values]))) or 1.0
    seen: set[str] = set()
    for site in sites:
        marker, site_color = SITE_STYLE[site.kind]
        label = site.kind if site.kind not in seen else None
        seen.add(site.kind)
        ax.plot([site.time], [site.angle], marker, ms=7, color=site_color, label=label, zorder=5)
        if site.kind == "turn":
            key_value = float(key_values[site.key])
            ax.annotate("", (site.time, site.angle), xytext=(site.time, key_value),
                        arrowprops={"arrowstyle": "->", "color": site_color, "lw": 0.9}, zorder=4)
        above = _label_above(key_values, site, span)
        _annotate(ax, site.time, site.angle, site.kind, site_color, above)


def _site_markers(ax: Axes, key_values: np.ndarray, kind: np.ndarray, key: np.ndarray,
                  time: np.ndarray, angle: np.ndarray) -> None:
    """Many control points: one marker series per principle (legend order: first seen), the
    turns' moves from their keys as one line collection; no labels, no per-point artists."""
    first_seen = sorted(np.unique(kind).tolist(), key=lambda k: int(np.argmax(kind == k)))
    for k in first_seen:
        name = SITE_KINDS[int(k)]
        marker, site_color = SITE_STYLE[name]
        chosen = np.flatnonzero(kind == k)
        total = chosen.size
        chosen = chosen[thinned(total)]
        if name == "turn":
            ax.vlines(time[chosen], key_values[key[chosen]], angle[chosen], colors=site_color, lw=0.7,
                      zorder=4)
        ax.plot(time[chosen], angle[chosen], marker, ms=4.5, color=site_color, linestyle="none",
                label=f"{name} ({total})", zorder=5)


def _key_lines(ax: Axes, times: Sequence[float] | np.ndarray) -> None:
    """A faint vertical line at each key time, when there are few enough to read."""
    times = np.asarray(times, dtype=float)
    if times.size > MAX_KEY_LINES:
        return
    for t in times:
        ax.axvline(float(t), color="#dddddd", lw=0.7, zorder=0)


def _corner_legend(ax: Axes, **kwargs: object) -> None:
    """A legend inside the panel, in the corner covering least. Out of the layout: inside the
    panel it cannot change it, and every measurement of it would search for the corner again."""
    legend = ax.legend(loc="best", fontsize=8, frameon=False, **kwargs)
    legend.set_in_layout(False)


def _dense_legend(ax: Axes, count: int, what: str) -> None:
    """The legend of a panel whose points are unlabelled: at a fixed place above the panel
    (no search for a free corner among thousands of points), titled with the count."""
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.2, fontsize=8, ncol=6,
              frameon=False, title=f"{count} {what}: labels omitted (a figure labels at most "
                                   f"{MAX_LABELLED_SITES})",
              title_fontsize=8, alignment="right", handletextpad=0.3, columnspacing=1.2)


def _label_above(values: Sequence[float] | np.ndarray, site: Site, span: float) -> bool:
    """Labels go on the side of the point away from the curve's middle."""
    middle = (float(np.max(values)) + float(np.min(values))) / 2.0
    return site.angle >= middle - 1e-9 * span


def _size_changes(result: EmphasisResult, obj: str) -> int:
    """How many size keys of ``obj`` stretch or squash (the size panel's labels)."""
    return sum(1 for key in result.shapes[obj].keys if abs(key.size - 1.0) > 1e-9)


def _size_panel(ax: Axes, result: EmphasisResult, obj: str, labelled: bool) -> None:
    motion = result.motion
    shape = result.shapes[obj]
    lo, hi = float(shape.curve.times[0]), float(shape.curve.times[-1])
    q = curve_samples(lo, hi, np.asarray(shape.curve.times, dtype=float))
    ax.plot(q, np.ones_like(q), linestyle=(0, (1.2, 2.0)), lw=1.6, color=ORIGINAL_COLOR,
            label="unemphasised (1)")
    ax.plot(q, np.maximum(shape.curve.evaluate(q, motion.interpolant), 0.0), lw=1.8, color=SIZE_COLOR,
            label="emphasised size")
    times = np.array([key.time for key in shape.keys], dtype=float)
    sizes = np.array([key.size for key in shape.keys], dtype=float)
    changed = np.abs(sizes - 1.0) > 1e-9
    dense = not labelled
    if dense:
        shown = thinned(times.size)
        ax.plot(times[shown], sizes[shown], "o", ms=4.0, color=SIZE_COLOR, mfc="white", mew=1.0, zorder=4,
                label="size key" if shown.size == times.size else f"size key ({shown.size} of {times.size})")
    else:
        for key in shape.keys:
            ax.plot([key.time], [key.size], "o", ms=6, color=SIZE_COLOR, mfc="white", mew=1.4, zorder=4)
            if abs(key.size - 1.0) > 1e-9:
                word = "stretch" if key.size > 1.0 else "squash"
                _annotate(ax, key.time, key.size, f"{word} {key.size:.2f}", SIZE_COLOR, key.size > 1.0)
    ax.axhline(1.0, color="#dddddd", lw=0.7, zorder=0)
    _key_lines(ax, times)
    ax.set_ylabel("size")
    ax.margins(x=0.03, y=0.3)
    if dense:
        _dense_legend(ax, int(np.count_nonzero(changed)), "stretch and squash keys")
    else:
        _corner_legend(ax)


def curve_figure(result: EmphasisResult, obj: str, axis: str | None = None,
                 progress: Progress | None = None) -> Figure:
    """The figure for ``obj`` (see the module docstring); raises :class:`ExportError`.
    ``progress(done, total)`` is called after each panel (total: panels + 1 for the drawing)."""
    axes = plotted_axes(result, obj, axis)
    shape = _has_shape(result, obj)
    panels = len(axes) + (1 if shape else 0)
    if panels == 0:
        raise ExportError(f"object {obj!r} has no keys and no shape emphasis to plot")
    heights = [3.0] * len(axes) + ([2.0] if shape else [])
    from matplotlib.figure import Figure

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
    labels = [len(result.site_arrays(obj, a)) for a in axes] + ([_size_changes(result, obj)] if shape else [])
    labelled = labelled_panels(labels)
    for i, (ax, a) in enumerate(zip(all_axes, axes, strict=False)):
        _angle_panel(ax, result, obj, a, labelled[i])
        if progress is not None:
            progress(i + 1, panels + 1)
    if shape:
        _size_panel(all_axes[-1], result, obj, labelled[-1])
        if progress is not None:
            progress(panels, panels + 1)
    all_axes[-1].set_xlabel("frame")
    s = result.motion.settings_for(obj)
    name = result.motion.source.get("name")
    title = f"{obj}" + (f" ({name})" if isinstance(name, str) else "")
    fig.suptitle(f"{title}: t_rate {s.t_rate:g}, a_rate {s.a_rate:g}, shape rate {s.shape_rate:g}",
                 fontsize=10)
    return fig


def labelled_panels(counts: Sequence[int]) -> list[bool]:
    """Which panels label their points, given each panel's count: fewest first while the
    figure's total stays within :data:`MAX_LABELLED_SITES`."""
    left = MAX_LABELLED_SITES
    chosen = [False] * len(counts)
    for i in sorted(range(len(counts)), key=lambda i: (counts[i], i)):
        if counts[i] > left:
            break
        chosen[i] = True
        left -= counts[i]
    return chosen


def export_plot(result: EmphasisResult, path: str | os.PathLike[str], obj: str,
                axis: str | None = None, progress: Progress | None = None,
                inputs: Sequence[str | os.PathLike[str]] = ()) -> Path:
    """Write :func:`curve_figure` to ``path`` (PNG or SVG, by extension), atomically.
    ``progress`` as in :func:`curve_figure`, and once more when the file is written;
    ``inputs``: the files the motion came from, which ``path`` must not be."""
    target = check_target(path, PLOT_EXTENSIONS, inputs)
    fig = curve_figure(result, obj, axis, progress)
    return write_figure(fig, target, inputs, progress)


def write_figure(fig: Figure, target: Path, inputs: Sequence[str | os.PathLike[str]] = (),
                 progress: Progress | None = None) -> Path:
    """Write a drawn figure to ``target`` (checked by :func:`check_target`; PNG or SVG by its
    extension) atomically, then report the last step to ``progress``; returns ``target``."""
    fmt = target.suffix.lower().lstrip(".")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as handle:
            canvas.print_figure(handle, format=fmt, dpi=PNG_DPI)

    write_atomic(target, write, inputs=inputs)
    if progress is not None:
        total = len(fig.axes) + 1
        progress(total, total)
    return target
