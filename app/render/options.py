"""What a video or a filmstrip shows, one record for ``emphasis render`` and the studio's export.

:class:`RenderOptions` holds the size, the frame rate, the frames (a range for a video, rows
or a range for a filmstrip), the camera (the whole motion, following the root, or fixed),
the trails and the labels. ``emphasis render`` reads it from its flags
(:func:`add_render_flags`, :func:`options_from_args`); the studio's Export dialog
(:mod:`app.studio.menus.exports`) fills it from the current view, and :func:`render_args`
writes it back as the flags of the same export, so a picture made in the studio can be
made again on the command line. :func:`export_with_options` renders it.

Cameras
-------
``motion``
    One camera that frames both figures over every frame shown (the paper's figures).
``follow``
    The camera's target moves with the root over the ground (smoothed over
    :data:`app.render.follow.SMOOTH_SECONDS`, height not followed), framed to fit the
    figure as seen from its moving root over the frames shown: a walk stays large and
    in the middle of the picture. The default for motion capture.
``fixed``
    One camera given by its distance and target (the studio's current view); without
    them, the one that frames the figure at the first frame shown.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal, cast

import numpy as np

from app.render.camera import DEFAULT_PITCH, DEFAULT_YAW, MAX_PITCH, Camera
from app.render.character import Character
from app.render.export import (
    DEFAULT_SIZE,
    FILMSTRIP_EXTENSIONS,
    FILMSTRIP_SAMPLES,
    VIDEO_SAMPLES,
    ExportError,
    Progress,
    check_filmstrip_rows,
    default_filmstrip_frames,
    export_filmstrip,
    export_video,
    frames_outside,
    parse_frames,
    parse_size,
    video_frames,
)
from app.render.follow import RootFollower
from app.render.headless import CameraPath, motion_bounds, motion_bounds_by_frame, thinned_frames
from app.render.methods import Figures
from app.render.trails import TrailSettings
from engine.errors import SettingsError
from engine.method.emphasis import EmphasisResult
from engine.model.motion import Motion
from engine.model.trails import DEFAULT_LENGTH

CameraMode = Literal["motion", "follow", "fixed"]
CAMERA_MODES: tuple[CameraMode, ...] = ("motion", "follow", "fixed")
#: What the studio's dialog calls each camera.
CAMERA_TITLES: dict[CameraMode, str] = {"motion": "Frame the whole motion", "follow": "Follow the root",
                                        "fixed": "Fixed (this view)"}
#: The follow camera's free margin (a fraction of the view on each side; the whole-motion
#: framing leaves 0.08): what the figure sways about its smoothed path and its jumps already
#: leave free, so the figure is drawn as large as it can be without touching an edge.
FOLLOW_MARGIN = 0.04
#: A frame range on the command line: FIRST..LAST.
RANGE_SEPARATOR = ".."


@dataclass(frozen=True)
class RenderOptions:
    """The options of one export (a video or a filmstrip); every field has the command
    line's default.

    ``frame_range`` ``(first, last)``: the frames a video plays, or the span a filmstrip's
    default rows are picked from (None: the whole motion). ``frames``: a filmstrip's rows
    (None: picked from the range). ``camera`` None: ``follow`` for motion capture,
    ``motion`` otherwise (:func:`camera_mode`). ``distance`` and ``target``: the ``fixed``
    camera (both or neither). ``labels``: the frame number and the panels' names.
    """

    size: tuple[int, int] = DEFAULT_SIZE
    fps: float | None = None
    frame_range: tuple[float, float] | None = None
    frames: tuple[float, ...] | None = None
    camera: CameraMode | None = None
    yaw: float = DEFAULT_YAW
    pitch: float = DEFAULT_PITCH
    distance: float | None = None
    target: tuple[float, float, float] | None = None
    trails: TrailSettings = field(default_factory=TrailSettings)
    labels: bool = True
    overlay: bool = False

    def __post_init__(self) -> None:
        if self.camera is not None and self.camera not in CAMERA_MODES:
            raise ExportError(f"camera {self.camera!r}: expected one of {', '.join(CAMERA_MODES)}")
        if (self.distance is None) != (self.target is None):
            raise ExportError("a fixed camera needs both its distance and its target")
        if self.distance is not None and self.camera != "fixed":
            raise ExportError("a camera distance and target apply to the fixed camera")
        if self.frame_range is not None:
            first, last = self.frame_range
            if not (math.isfinite(first) and math.isfinite(last) and first <= last):
                raise ExportError(f"frames {first:g}..{last:g}: expected FIRST..LAST, first at most last")
        if self.fps is not None and not (math.isfinite(self.fps) and self.fps > 0.0):
            raise ExportError(f"fps {self.fps:g}: expected a positive number")
        if not -MAX_PITCH <= self.pitch <= MAX_PITCH:
            raise ExportError(f"pitch {self.pitch:g}: expected -89 to 89 degrees")
        if not math.isfinite(self.yaw):
            raise ExportError(f"yaw {self.yaw:g}: expected a finite angle in degrees")

    def fixed_camera(self) -> Camera | None:
        """The fixed camera given by distance and target (None: framed on the first frame)."""
        if self.distance is None or self.target is None:
            return None
        return Camera(yaw=self.yaw, pitch=self.pitch, distance=self.distance, target=self.target)


def camera_mode(options: RenderOptions, motion: Motion) -> CameraMode:
    """The camera ``options`` ask for; by default ``follow`` for motion capture (a walk leaves
    the frame of any one camera that keeps it large), else ``motion``."""
    if options.camera is not None:
        return options.camera
    return "follow" if motion.capture is not None else "motion"


# -- the command line --------------------------------------------------------------------


def parse_frames_or_range(text: str) -> tuple[tuple[float, ...] | None, tuple[float, float] | None]:
    """``"0,4,8"`` -> rows; ``"100..400"`` (or ``"100:400"``, as ``capture_figure`` reads it) ->
    a range; raises :class:`ExportError`."""
    separator = RANGE_SEPARATOR if RANGE_SEPARATOR in text else ":" if ":" in text else None
    if separator is not None:
        parts = text.split(separator)
        try:
            first, last = (float(p) for p in parts)
        except ValueError:
            raise ExportError(f"frames {text!r}: expected FIRST..LAST (e.g. 100..400) or a list "
                              "(e.g. 0,4,8)") from None
        if not (math.isfinite(first) and math.isfinite(last) and first <= last):
            raise ExportError(f"frames {text!r}: expected FIRST..LAST with the first at most the last")
        return None, (first, last)
    return tuple(parse_frames(text)), None


def format_range(frame_range: tuple[float, float]) -> str:
    """``(100, 400)`` -> ``"100..400"`` (what :func:`parse_frames_or_range` reads back)."""
    return f"{frame_range[0]:g}{RANGE_SEPARATOR}{frame_range[1]:g}"


def add_render_flags(parser: argparse.ArgumentParser) -> None:
    """The flags of :class:`RenderOptions` but the trails' (:mod:`app.cli.trail_flags`)."""
    parser.add_argument("--frames", metavar="LIST|FIRST..LAST",
                        help="a video: the frames it plays, FIRST..LAST (default: all); a filmstrip: its "
                             "rows, e.g. 0,4,8, or a range its rows are picked from (default: every 4th "
                             "frame; for a long motion 12 frames a nice step apart)")
    parser.add_argument("--size", default=f"{DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}", metavar="WxH",
                        help="size of ONE picture, every panel: a filmstrip row or a video frame "
                             "(default %(default)s; a filmstrip of N frames is W x N*H)")
    parser.add_argument("--fps", type=float, metavar="N",
                        help="video frame rate (default: the motion's; other rates resample it)")
    parser.add_argument("--camera", choices=CAMERA_MODES,
                        help="motion: frame the whole motion; follow: follow the root, the figure large "
                             "(the default for motion capture: BVH, glTF); fixed: one camera, framed on "
                             "the first frame or given by --distance and --target")
    parser.add_argument("--yaw", type=float, default=DEFAULT_YAW, metavar="DEG",
                        help="camera turn about the vertical (default %(default)g; 0 faces the figure)")
    parser.add_argument("--pitch", type=float, default=DEFAULT_PITCH, metavar="DEG",
                        help="camera elevation (default %(default)g)")
    parser.add_argument("--distance", type=float, metavar="D",
                        help="the fixed camera's distance from its target (with --target)")
    parser.add_argument("--target", metavar="X,Y,Z",
                        help="the point the fixed camera looks at (with --distance)")
    parser.add_argument("--no-labels", dest="labels", action="store_false",
                        help="no frame numbers and no panel names on the pictures")
    parser.add_argument("--overlay", action="store_true",
                        help="one panel, the original drawn as a ghost over the emphasised figure")


def _parse_target(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(p) for p in text.split(","))
    except ValueError:
        raise ExportError(f"--target {text!r}: expected X,Y,Z") from None
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise ExportError(f"--target {text!r}: expected finite numbers")
    return x, y, z


def options_from_args(args: argparse.Namespace) -> RenderOptions:
    """The :class:`RenderOptions` the flags of :func:`add_render_flags` and the trail flags
    ask for (trail joints are checked against the motion later); raises :class:`ExportError`."""
    frames, frame_range = (None, None) if args.frames is None else parse_frames_or_range(args.frames)
    target = None if args.target is None else _parse_target(args.target)
    if (args.distance is None) != (target is None):
        raise ExportError("--distance and --target go together (the fixed camera)")
    if target is not None and args.camera != "fixed":
        raise ExportError("--distance and --target apply with --camera fixed")
    if args.distance is not None and not (math.isfinite(args.distance) and args.distance > 0.0):
        raise ExportError(f"--distance {args.distance:g}: expected a positive number")
    joints = getattr(args, "trail_joints", None)
    names = None if joints is None else tuple(n.strip() for n in joints.split(",") if n.strip())
    length = getattr(args, "trail_length", None)
    try:
        trails = TrailSettings(bool(getattr(args, "trails", False)), names,
                               DEFAULT_LENGTH if length is None else length)
    except SettingsError as exc:
        raise ExportError(f"--trail-length: {exc}") from None
    return RenderOptions(size=parse_size(args.size), fps=args.fps, frame_range=frame_range, frames=frames,
                         camera=cast(CameraMode | None, args.camera), yaw=args.yaw, pitch=args.pitch,
                         distance=args.distance, target=target, trails=trails, labels=args.labels,
                         overlay=args.overlay)


def render_args(options: RenderOptions) -> list[str]:
    """The ``emphasis render`` flags that give ``options`` back (:func:`options_from_args`);
    defaults are left out."""
    out: list[str] = []
    if options.size != DEFAULT_SIZE:
        out += ["--size", f"{options.size[0]}x{options.size[1]}"]
    if options.fps is not None:
        out += ["--fps", f"{options.fps:g}"]
    if options.frames is not None:
        out += ["--frames", ",".join(f"{f:g}" for f in options.frames)]
    elif options.frame_range is not None:
        out += ["--frames", format_range(options.frame_range)]
    if options.camera is not None:
        out += ["--camera", options.camera]
    if options.yaw != DEFAULT_YAW:
        out += ["--yaw", repr(float(options.yaw))]
    if options.pitch != DEFAULT_PITCH:
        out += ["--pitch", repr(float(options.pitch))]
    if options.distance is not None and options.target is not None:
        out += ["--distance", repr(float(options.distance)),
                "--target", ",".join(repr(float(v)) for v in options.target)]
    if options.trails.enabled:
        out.append("--trails")
        if options.trails.length != DEFAULT_LENGTH:
            out += ["--trail-length", f"{options.trails.length:g}"]
        if options.trails.joints is not None:
            out += ["--trail-joints", ",".join(options.trails.joints)]
    if not options.labels:
        out.append("--no-labels")
    if options.overlay:
        out.append("--overlay")
    return out


# -- rendering ---------------------------------------------------------------------------


def panel_size(size: tuple[int, int], figures: Figures, overlay: bool) -> tuple[int, int]:
    """One panel's size in a ``size`` picture: all of it overlaid, a third compared, else a half."""
    width, height = size
    if overlay:
        return width, height
    return (width // 3 if figures.method == "compare" else width // 2), height


def follow_camera(result: EmphasisResult, frames: Sequence[float], aspect: float, yaw: float = DEFAULT_YAW,
                  pitch: float = DEFAULT_PITCH, character: Character | None = None,
                  follower: RootFollower | None = None) -> CameraPath:
    """The camera that follows the root (see the module docstring) over ``frames``, framed to
    fit both figures (or the ``character``) at each of them as seen from the root's path."""
    follower = follower if follower is not None else RootFollower()
    q = thinned_frames(frames)
    points = motion_bounds_by_frame(result, q, character)
    shift = np.stack([follower.shift(result, float(f)) for f in q])
    base = Camera.framing((points - shift[:, None, :]).reshape(-1, 3), aspect=aspect, yaw=yaw, pitch=pitch,
                          margin=FOLLOW_MARGIN)

    def at(frame: float) -> Camera:
        return follower.follow(base, result, frame)

    return at


def export_camera(result: EmphasisResult, options: RenderOptions, figures: Figures,
                  frames: Sequence[float]) -> Camera | CameraPath | None:
    """The camera of an export of ``frames`` (the rows or the video's frames) with ``options``;
    None where the renderer's own framing is the same (the whole motion, default angles)."""
    width, height = panel_size(options.size, figures, options.overlay)
    aspect = width / height
    mode = camera_mode(options, result.motion)
    if mode == "follow":
        return follow_camera(result, frames, aspect, options.yaw, options.pitch, figures.character)
    if mode == "fixed":
        fixed = options.fixed_camera()
        if fixed is not None:
            return fixed
        return Camera.framing(motion_bounds(result, list(frames[:1]), figures.character), aspect=aspect,
                              yaw=options.yaw, pitch=options.pitch)
    if (options.yaw, options.pitch) == (DEFAULT_YAW, DEFAULT_PITCH):
        return None
    return Camera.framing(motion_bounds(result, frames, figures.character), aspect=aspect, yaw=options.yaw,
                          pitch=options.pitch)


def check_frames(options: RenderOptions, motion: Motion, still: bool) -> None:
    """Raise :class:`ExportError` for frames outside ``motion``, rows listed for a video, a
    frame rate for a filmstrip or more rows than a picture may hold."""
    lo, hi = motion.frame_range()
    if options.frames is not None:
        if not still:
            raise ExportError("a video plays a range of frames: FIRST..LAST, not a list")
        outside = frames_outside(list(options.frames), (lo, hi))
        if outside:
            raise ExportError(f"frame {outside[0]:g} is outside the motion, which runs from frame {lo:g} "
                              f"to {hi:g}")
        check_filmstrip_rows(len(options.frames), options.size[1])
    if options.frame_range is not None:
        first, last = options.frame_range
        if first < lo - 1e-9 or last > hi + 1e-9:
            raise ExportError(f"frames {format_range(options.frame_range)} reach outside the motion, which "
                              f"runs from frame {lo:g} to {hi:g}")
    if still and options.fps is not None:
        raise ExportError("a frame rate applies to a video (.mp4, .gif), not a filmstrip")


def filmstrip_rows_of(options: RenderOptions, motion: Motion) -> list[float]:
    """A filmstrip's rows: the listed frames, or those :func:`default_filmstrip_frames` picks
    from the range."""
    if options.frames is not None:
        return list(options.frames)
    return default_filmstrip_frames(motion, options.frame_range, options.size[1])


def export_with_options(result: EmphasisResult, path: str | os.PathLike[str], options: RenderOptions,
                        figures: Figures | None = None, progress: Progress | None = None,
                        samples: int | None = None, inputs: Sequence[str | os.PathLike[str]] = (),
                        rows: Sequence[float] | None = None) -> Path:
    """Write the filmstrip (``.png``) or the video (``.mp4``, ``.gif``) ``options`` describe.

    ``figures``: the method and the character (its trails and labels come from ``options``);
    ``samples``: MSAA samples (None: the filmstrip's and the video's defaults); ``rows``: a
    filmstrip's rows when the caller picked them (else :func:`filmstrip_rows_of`).

    Raises
    ------
    ExportError
        For options the motion cannot give (:func:`check_frames`) and whatever the export refuses.
    """
    motion = result.motion
    still = Path(path).suffix.lower() in FILMSTRIP_EXTENSIONS
    check_frames(options, motion, still)
    base = figures if figures is not None else Figures()
    shown = replace(base, trails=options.trails, labels=options.labels)
    if still:
        chosen = list(rows) if rows is not None else filmstrip_rows_of(options, motion)
        camera = export_camera(result, options, shown, chosen)
        return export_filmstrip(result, path, chosen, options.size, camera, progress, options.overlay,
                                samples=FILMSTRIP_SAMPLES if samples is None else samples, inputs=inputs,
                                figures=shown)
    played, _ = video_frames(motion, options.fps, options.frame_range)
    camera = export_camera(result, options, shown, played)
    return export_video(result, path, options.size, options.fps, camera, progress, options.frame_range,
                        options.overlay, samples=VIDEO_SAMPLES if samples is None else samples, inputs=inputs,
                        figures=shown)
