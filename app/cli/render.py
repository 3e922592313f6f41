"""``emphasis render``, ``emphasis plot`` and ``emphasis figures``: pictures without a window.

- ``render FILE -o OUT.png``: a filmstrip in the paper's layout (Figs. 7 and 8).
- ``render FILE -o OUT.mp4|OUT.gif``: the whole motion side by side at its fps.
- ``plot FILE -o OUT.png|OUT.svg --object NAME``: the curve figure (Figs. 4 and 5).
- ``figures DIR``: regenerate the paper's figures (``make figures``).

Sizes, GIF rounding and the figures are documented in ``docs/rendering.md``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TextIO, cast

from app.cli.batch import add_batch_flags, batched
from app.cli.common import CliError, add_keys_flag, add_rate_flags, load_input, resolve_input
from app.cli.method_flags import add_method_flags, figures_from
from app.cli.trail_flags import add_trail_flags, with_trails
from app.render.caf_plot import export_caf_plot
from app.render.camera import DEFAULT_YAW
from app.render.character import has_character_file, load_character
from app.render.export import (
    EXPORT_EXTENSIONS,
    FILMSTRIP_EXTENSIONS,
    FILMSTRIP_STEP,
    MAX_FILMSTRIP_HEIGHT,
    ExportError,
    FilmstripTooTallError,
    check_filmstrip_rows,
    check_target,
    default_filmstrip_frames,
    export_filmstrip,
    filmstrip_frames,
    filmstrip_rows,
    frames_outside,
)
from app.render.figure_renderer import RenderTooLargeError
from app.render.headless import HeadlessUnavailableError, framing_camera
from app.render.methods import Figures, Method
from app.render.options import (
    RenderOptions,
    add_render_flags,
    export_with_options,
    filmstrip_rows_of,
    format_range,
    options_from_args,
)
from app.render.plot import PLOT_EXTENSIONS, export_plot
from engine.demos import load_demo
from engine.method.caf import cartoon_filter_motion
from engine.method.emphasis import emphasize
from engine.model.motion import Motion


class TerminalProgress:
    """A one-line progress bar on ``stream``, drawn only when it is a terminal (so pipes,
    logs and tests stay quiet)."""

    WIDTH = 30

    def __init__(self, title: str, stream: TextIO | None = None) -> None:
        self.title = title
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last = 0.0
        self._drawn = False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if done < total and now - self._last < 0.1:
            return  # redraw ten times a second at most
        self._last = now
        filled = self.WIDTH * done // max(total, 1)
        bar = "#" * filled + "-" * (self.WIDTH - filled)
        self.stream.write(f"\r{self.title} [{bar}] {done}/{total}")
        self.stream.flush()
        self._drawn = True

    def finish(self) -> None:
        """End the bar's line (call once, success or not)."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``render``, ``plot`` and ``figures``."""
    p = subparsers.add_parser(
        "render", help="filmstrip PNG or side-by-side MP4/GIF, headless",
        description="Render the unemphasised (left) and emphasised (right) figure. A .png is a "
                    "filmstrip, one row per frame (paper Figs. 7 and 8); .mp4 and .gif play the "
                    "whole motion or --frames FIRST..LAST. A capture's camera follows the root.",
    )
    p.add_argument("file", nargs="+",
                   help="motion files (.json, .bvh), globs or bundled demos' names; several need -o DIR/")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="output: " + ", ".join(EXPORT_EXTENSIONS) + "; or a folder DIR/ (one DIR/NAME.EXT "
                   "per input)")
    add_render_flags(p)
    p.add_argument("--msaa", type=int, choices=(0, 2, 4, 8), metavar="N",
                   help="multisample antialiasing samples, 0 for none (default: 4 for a PNG; for a "
                        "video 4 on a GPU, 0 on a CPU renderer, where 4 halves the speed)")
    p.add_argument("--boxes", action="store_true",
                   help="draw the skeleton's boxes even where a glTF input carries a skinned mesh "
                        "(default: the character's mesh, as the file has it)")
    add_keys_flag(p)
    add_rate_flags(p)
    add_method_flags(p)
    add_trail_flags(p)
    add_batch_flags(p, list(EXPORT_EXTENSIONS))
    p.set_defaults(func=batched("render", run_render, list(EXPORT_EXTENSIONS)))

    q = subparsers.add_parser(
        "plot", help="curve figure: unemphasised dotted, emphasised solid (paper Figs. 4, 5)",
        description="Plot one object's angle curves with keys and control points labelled, "
                    "and its size curve when it has shape emphasis.",
    )
    q.add_argument("file", help="motion file (.json, .bvh) or a bundled demo's name")
    q.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="output: " + ", ".join(PLOT_EXTENSIONS))
    q.add_argument("--object", required=True, metavar="NAME", help="the object to plot")
    q.add_argument("--axis", choices=("x", "y", "z"), help="only this axis (default: every keyed axis)")
    add_keys_flag(q)
    add_rate_flags(q)
    add_method_flags(q, compare=False)
    q.set_defaults(func=run_plot)

    f = subparsers.add_parser(
        "figures", help="regenerate the paper's figures (fig7.png, fig8.png, curve plots) and the "
                        "paper-vs-CAF and volume-preserving ones",
        description="Write DIR/fig7.png (arch-and-spread, frames 0..32 step 4, t_rate 0.5), "
                    "DIR/fig8.png (punch, frames 0..24 step 4, shape rate 0.02) and their curve plots; "
                    "DIR/compare_arch_and_spread.png and DIR/compare_punch.png (original | paper | "
                    "CAF) and DIR/fig8_volume.png (the punch with preserve_volume).",
    )
    f.add_argument("dir", help="output folder (created if missing)")
    f.set_defaults(func=run_figures)


def _checked(export: Callable[..., Path], *args: Any, **kwargs: Any) -> Path:
    """Run ``export(*args, **kwargs)``, turning its user errors into :class:`CliError`."""
    try:
        return export(*args, **kwargs)
    except ExportError as exc:
        raise CliError(str(exc)) from None
    except HeadlessUnavailableError as exc:
        raise CliError(f"no OpenGL here: {exc}") from None
    except RenderTooLargeError as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        raise CliError(f"{where}cannot write: {exc.strerror or exc}") from None


def run_render(args: argparse.Namespace) -> int:
    """``emphasis render``: the options of :mod:`app.render.options`, as the studio's export has them."""
    if not -89.0 <= args.pitch <= 89.0:
        raise CliError(f"--pitch {args.pitch:g}: expected -89 to 89 degrees")
    if not math.isfinite(args.yaw):
        raise CliError(f"--yaw {args.yaw:g}: expected a finite angle in degrees")
    try:
        options = options_from_args(args)
        target = check_target(args.output, EXPORT_EXTENSIONS, [args.file])
    except ExportError as exc:
        raise CliError(str(exc)) from None
    size = options.size
    is_still = target.suffix.lower() in FILMSTRIP_EXTENSIONS
    if options.frames is not None and not is_still:
        raise CliError("--frames LIST applies to a .png filmstrip; a video plays a range: "
                       "--frames FIRST..LAST")
    if options.frames is not None:
        try:
            check_filmstrip_rows(len(options.frames), size[1])
        except FilmstripTooTallError as exc:
            raise CliError(f"{exc} (--frames LIST, --size WxH)") from None
    if args.fps is not None and is_still:
        raise CliError("--fps applies to .mp4 and .gif output")
    figures = figures_from(args)
    if figures.method == "compare" and args.overlay:
        raise CliError("--overlay shows two figures; --method compare shows three side by side")
    motion = load_input(args.file, args)
    figures = with_trails(figures, args, motion)
    if not args.boxes:
        figures = with_character(figures, args.file, motion)
    _check_frames_in_range(args.frames, options, motion)
    options = replace(options, trails=figures.trails)
    result = emphasize(motion)
    rows = None
    if is_still:
        rows = list(options.frames) if options.frames is not None else (
            _default_frames(motion, size[1]) if options.frame_range is None else None)
    progress = TerminalProgress(f"render {target.name}")
    try:
        _checked(export_with_options, result, target, options, figures, progress, samples=args.msaa,
                 inputs=[args.file], rows=rows)
    finally:
        progress.finish()
    if is_still:
        count = len(rows) if rows is not None else len(filmstrip_rows_of(options, motion))
        what = f"filmstrip of {count} frames"
    else:
        span = options.frame_range
        what = "video" if span is None else f"video of frames {format_range(span)}"
    print(f"wrote {target} ({what}, {size[0]}x{size[1]} each)")
    return 0


def with_character(figures: Figures, path: str, motion: Motion) -> Figures:
    """``figures`` drawing the skinned mesh of ``path`` (a glTF file) over ``motion``; what the
    mesh reader noted goes to stderr, and a mesh that cannot be drawn leaves the boxes."""
    source = resolve_input(path)
    if not has_character_file(source):
        return figures
    found = load_character(source, motion)
    for note in found.notes:
        print(f"emphasis render: note: {source.name}: {note}", file=sys.stderr)
    if found.character is None:
        return figures
    return replace(figures, character=found.character)


def _default_frames(motion: Motion, height: int) -> list[float]:
    """Every 4th frame (the paper's layout); when those rows would be too tall a PNG (a long
    capture), :func:`default_filmstrip_frames`' capped list instead, said in a note on stderr."""
    rows = filmstrip_rows(motion)  # counted, not listed: a key at frame 1e9 is a long motion too
    if rows * height <= MAX_FILMSTRIP_HEIGHT:
        return filmstrip_frames(motion)
    capped = default_filmstrip_frames(motion, row_height=height)
    spacing = f" every {capped[1] - capped[0]:g}" if len(capped) > 1 else ""
    print(f"emphasis render: note: every {FILMSTRIP_STEP}th frame would be {rows:,} rows, too tall; "
          f"rendering {len(capped)} frames, {capped[0]:g} to {capped[-1]:g}{spacing} "
          "(choose others with --frames)", file=sys.stderr)
    return capped


def _check_frames_in_range(text: str | None, options: RenderOptions, motion: Motion) -> None:
    """Refuse filmstrip rows or a range outside the motion's keys (they would only repeat an end pose)."""
    lo, hi = motion.frame_range()
    if options.frames is not None:
        outside = frames_outside(list(options.frames), (lo, hi))
        if outside:
            raise CliError(f"--frames {text}: frame {outside[0]:g} is outside the motion, "
                           f"which runs from frame {lo:g} to {hi:g}")
    if options.frame_range is not None:
        first, last = options.frame_range
        if first < lo - 1e-9 or last > hi + 1e-9:
            raise CliError(f"--frames {text}: the range reaches outside the motion, which runs from frame "
                           f"{lo:g} to {hi:g}")


def run_plot(args: argparse.Namespace) -> int:
    """``emphasis plot``."""
    try:
        target = check_target(args.output, PLOT_EXTENSIONS, [args.file])
    except ExportError as exc:
        raise CliError(str(exc)) from None
    figures = figures_from(args)
    motion = load_input(args.file, args)
    result = emphasize(motion)
    progress = TerminalProgress(f"plot {target.name}")
    try:
        if figures.method == "caf":
            _checked(export_caf_plot, cartoon_filter_motion(result, figures.caf), target, args.object,
                     args.axis, progress, inputs=[args.file])
        else:
            _checked(export_plot, result, target, args.object, args.axis, progress, inputs=[args.file])
    except CliError as exc:
        text = str(exc)
        # What the motion lacks (an object, an axis, keys) is said of the input file.
        raise CliError(text if text.startswith(str(target)) else f"{args.file}: {text}") from None
    finally:
        progress.finish()
    print(f"wrote {target} ({args.object}{'.' + args.axis if args.axis else ''} curves)")
    return 0


@dataclass(frozen=True)
class PaperFigure:
    """One figure ``emphasis figures`` writes: a filmstrip and its curve plots."""

    file: str
    demo: str
    settings: dict[str, float | bool]
    frames: list[float]
    size: tuple[int, int]
    yaw: float
    #: (file name, object, axis) of each curve plot.
    plots: list[tuple[str, str, str | None]]
    #: Which figures the filmstrip shows (:mod:`app.render.methods`): the paper's by default.
    method: str = "paper"


FIGURES = (
    # Arms spread sideways and the back arches backwards: a three-quarter view shows both.
    PaperFigure("fig7.png", "arch-and-spread", {"t_rate": 0.5}, [float(f) for f in range(0, 33, 4)],
                (800, 400), DEFAULT_YAW,
                [("fig7_chest_x.png", "chest", "x"), ("fig7_upper_arm_l_z.png", "upper_arm_l", "z")]),
    # The punch goes forward: seen more from the side, the arm's stretch and squash read as length.
    PaperFigure("fig8.png", "punch", {"shape_rate": 0.02}, [float(f) for f in range(0, 25, 4)],
                (640, 400), 65.0, [("fig8_forearm_l.png", "forearm_l", "x")]),
    # Beyond the paper (issue 14): original | paper | Cartoon Animation Filter (strength 1,
    # automatic sigma), both demos; and the punch with volume-preserving squash and stretch.
    PaperFigure("compare_arch_and_spread.png", "arch-and-spread", {"t_rate": 0.5},
                [float(f) for f in range(0, 33, 4)], (960, 300), DEFAULT_YAW, [], method="compare"),
    PaperFigure("compare_punch.png", "punch", {"shape_rate": 0.02}, [float(f) for f in range(0, 25, 4)],
                (960, 300), 65.0, [], method="compare"),
    PaperFigure("fig8_volume.png", "punch", {"shape_rate": 0.02, "preserve_volume": True},
                [float(f) for f in range(0, 25, 4)], (640, 400), 65.0, []),
)


def figure_motion(demo: str, settings: dict[str, float | bool]) -> Motion:
    """Bundled demo ``demo`` with ``settings`` applied globally and to every override."""
    motion = load_demo(demo)
    motion = motion.with_settings(motion.settings.updated(**settings))
    for obj, s in motion.overrides.items():
        motion = motion.with_override(obj, s.updated(**settings))
    return motion


def run_figures(args: argparse.Namespace) -> int:
    """``emphasis figures DIR``."""
    folder = Path(args.dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(f"{folder}: cannot create the folder: {exc.strerror or exc}") from None
    for fig in FIGURES:
        result = emphasize(figure_motion(fig.demo, fig.settings))
        figures = Figures(cast(Method, fig.method))
        # Framed for one panel: a half of the picture, a third when compared.
        framed = (2 * (fig.size[0] // 3), fig.size[1]) if fig.method == "compare" else fig.size
        camera = framing_camera(result, framed, frames=fig.frames, yaw=fig.yaw)
        progress = TerminalProgress(f"figures {fig.file}")
        try:
            _checked(export_filmstrip, result, folder / fig.file, fig.frames, fig.size, camera, progress,
                     figures=figures)
        finally:
            progress.finish()
        print(f"wrote {folder / fig.file}")
        for plot_name, obj, axis in fig.plots:
            _checked(export_plot, result, folder / plot_name, obj, axis)
            print(f"wrote {folder / plot_name}")
    return 0
