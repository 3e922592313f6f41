"""Lesson pictures: the paper's Fig. 3 procedure on one channel, in a presenter's layout.

Each :class:`engine.method.lesson.LessonStep` becomes one picture with large type (for a
projector at the back of a room): the step's title, the unemphasised curve dotted with
every key labelled by its class, the control points shown so far (numbered, the newest
ringed) with the new point's equations and numbers written out, in the last step the
emphasised curve; a footer names every effect and whether it is on. :func:`export_lesson`
writes the steps as a short GIF or MP4 (each step held :data:`STEP_SECONDS`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from PIL import Image

from app.render.export import ExportError, check_target
from engine.formats.files import write_atomic
from engine.method.explain import number
from engine.method.lesson import KEY_LABELS, SITE_MARKERS, Lesson, LessonStep, effects_line

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ImageArray = npt.NDArray[np.uint8]
LESSON_EXTENSIONS = (".gif", ".mp4")
#: One picture's size, pixels (16:9, a projector's shape; even, as H.264 wants).
LESSON_SIZE = (1280, 720)
#: How long each step is shown, seconds.
STEP_SECONDS = 2.5
#: The presenter's type sizes, points at :data:`DPI`.
TITLE_PT, TEXT_PT, LABEL_PT, EQUATION_PT = 22, 17, 15, 14
DPI = 80
KIND_COLORS = {"anticipation": "#2a7ab0", "turn": "#c0392b", "reaction": "#27884a"}
#: Matplotlib's marker for each control point kind: the studio's ▲ ◆ ■ (engine.method.lesson.SITE_MARKERS).
KIND_MARKERS = {"anticipation": "^", "turn": "D", "reaction": "s"}
ORIGINAL_COLOR = "#555555"
EMPHASISED_COLOR = "#c0392b"


def lesson_figure(lesson: Lesson, step: LessonStep, size: tuple[int, int] = LESSON_SIZE,
                  plot_only: bool = False, type_scale: float = 1.0) -> Figure:
    """The picture of ``step`` (a matplotlib figure, ``size`` pixels at :data:`DPI`).

    ``plot_only``: the plot alone, without the title, equations and effects (the studio's
    lesson panel writes those as text); ``type_scale`` multiplies every type size.
    """
    from matplotlib.figure import Figure

    label_pt, text_pt = LABEL_PT * type_scale, TEXT_PT * type_scale

    result = lesson.result
    ch = result.channel(lesson.object, lesson.axis)
    interp = result.motion.interpolant
    fig = Figure(figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI)
    # Room for the axis labels and ticks in pixels of the type (a small plot-only picture too).
    left = min(0.3, 4.2 * label_pt * DPI / 72 / size[0])
    bottom = min(0.3, 3.0 * label_pt * DPI / 72 / size[1])
    top = min(0.25, 2.2 * label_pt * DPI / 72 / size[1])
    box = (left, bottom, 0.97 - left, 1.0 - bottom - top) if plot_only else (0.08, 0.30, 0.89, 0.52)
    ax = fig.add_axes(box)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    times, values = np.asarray(ch.original.times), np.asarray(ch.original.values)
    lo, hi = float(times[0]), float(times[-1])
    q = np.linspace(lo, hi, 400) if hi > lo else np.array([lo])
    ax.plot(q, ch.original.evaluate(q, interp), linestyle=(0, (1.5, 2.0)), lw=2.5, color=ORIGINAL_COLOR,
            label="unemphasised")
    if step.kind == "curve":
        ax.plot(q, ch.emphasised.evaluate(q, interp), lw=3.5, color=EMPHASISED_COLOR, label="emphasised")
    ax.plot(times, values, "o", ms=11, mfc="white", mec=ORIGINAL_COLOR, mew=2.5, zorder=4, label="key")
    span = float(np.ptp(np.concatenate([values, [s.angle for s in lesson.sites] or [0.0]]))) or 1.0
    # A key's class label goes below it, or above when a control point sits below it (a turn).
    below_keys = {round(s.time, 6) for s in lesson.sites
                  if s.angle < float(ch.original.evaluate([s.time], interp)[0])}
    for t, v, c in zip(times.tolist(), values.tolist(), lesson.classes, strict=True):
        up = round(t, 6) in below_keys
        ax.annotate(KEY_LABELS[c], (t, v), xytext=(0, 14 if up else -30), textcoords="offset points",
                    ha="center", fontsize=label_pt, color="#222222", fontweight="bold")
    for i, site in enumerate(lesson.sites[: step.points], start=1):
        color = KIND_COLORS[site.kind]
        newest = step.kind == "point" and i == step.points
        ax.plot([site.time], [site.angle], KIND_MARKERS[site.kind], ms=14 if newest else 10, color=color,
                zorder=5, mec="black" if newest else color, mew=2.0 if newest else 0.0)
        low = site.angle < float(ch.original.evaluate([site.time], interp)[0])
        ax.annotate(f"{i} {SITE_MARKERS[site.kind]} {site.kind}\n({number(site.time)}, {number(site.angle)})",
                    (site.time, site.angle), xytext=(0, -3.2 * label_pt if low else 16),
                    textcoords="offset points", ha="center", fontsize=label_pt, color=color)
    # Room for the labels under and over the lowest and highest points (more in a small plot-only picture).
    pad = 0.35 * span * (max(1.0, type_scale * 0.9 * 720 / size[1]) if plot_only else 1.0)
    ax.set_ylim(min(values.min(), min((s.angle for s in lesson.sites), default=0.0)) - pad,
                max(values.max(), max((s.angle for s in lesson.sites), default=0.0)) + pad)
    ax.set_xlabel("frame", fontsize=text_pt)
    ax.set_ylabel(f"{lesson.axis} angle (deg)", fontsize=text_pt)
    ax.tick_params(labelsize=label_pt)
    ax.grid(axis="y", color="#eeeeee")
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=label_pt, frameon=False, ncol=3)
    if plot_only:
        return fig
    name = result.motion.source.get("name")
    head = f"{lesson.object}.{lesson.axis}" + (f" ({name})" if isinstance(name, str) else "")
    fig.text(0.02, 0.955, f"{head}: {step.title}", fontsize=TITLE_PT, fontweight="bold", va="top")
    for k, line in enumerate(step.equations):
        fig.text(0.02, 0.20 - 0.065 * k, line, fontsize=EQUATION_PT, family="monospace", va="top")
    fig.text(0.02, 0.03, "effects: " + effects_line(lesson.effects), fontsize=LABEL_PT, color="#333333")
    return fig


def lesson_image(lesson: Lesson, step: LessonStep, size: tuple[int, int] = LESSON_SIZE,
                 plot_only: bool = False, type_scale: float = 1.0) -> ImageArray:
    """:func:`lesson_figure` as ``(H, W, 3)`` pixels."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(lesson_figure(lesson, step, size, plot_only, type_scale))
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    return np.ascontiguousarray(rgba[: size[1], : size[0], :3])


def lesson_images(lesson: Lesson, size: tuple[int, int] = LESSON_SIZE) -> list[ImageArray]:
    """One picture per step, in order."""
    return [lesson_image(lesson, step, size) for step in lesson.steps]


def export_lesson(lesson: Lesson, path: str | os.PathLike[str], size: tuple[int, int] = LESSON_SIZE,
                  seconds: float = STEP_SECONDS, inputs: Sequence[str | os.PathLike[str]] = ()) -> Path:
    """Write the lesson as a GIF or MP4 (by extension), each step ``seconds`` long, atomically."""
    target = check_target(path, LESSON_EXTENSIONS, inputs)
    if size[0] % 2 or size[1] % 2:
        raise ExportError(f"{target}: a lesson's size must be even, got {size[0]}x{size[1]}")
    images = lesson_images(lesson, size)
    if target.suffix.lower() == ".gif":
        def write(tmp: Path) -> None:
            frames = [Image.fromarray(im).convert("P", palette=Image.Palette.ADAPTIVE) for im in images]
            frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                           duration=int(round(seconds * 1000)), loop=0)
    else:
        def write(tmp: Path) -> None:
            import imageio_ffmpeg  # type: ignore[import-untyped]

            fps = 2.0
            writer = imageio_ffmpeg.write_frames(str(tmp), size, fps=fps, codec="libx264",
                                                 pix_fmt_out="yuv420p", macro_block_size=2,
                                                 ffmpeg_log_level="error", output_params=["-f", "mp4"])
            writer.send(None)
            for im in images:
                for _ in range(max(1, int(round(seconds * fps)))):
                    writer.send(np.ascontiguousarray(im))
            writer.close()

    write_atomic(target, write, inputs=inputs)
    return target
