"""Headless exports: paper-style filmstrips (PNG) and side-by-side videos (MP4, GIF).

Shared by ``emphasis render`` and the studio's File > Export. Every export writes
a temporary file in the target's folder and renames it over the target at the
end, so an interrupted, cancelled or failed export leaves no partial file.

Sizes
-----
``size`` is always the size of ONE side-by-side picture (both halves): one row
of a filmstrip, one frame of a video. A filmstrip of ``n`` frames at ``W x H``
is a ``W x (n * H)`` PNG.

GIF timing
----------
GIF stores frame delays in hundredths of a second. Delays are rounded so that
the total stays right: frame ``i`` lasts ``round(100 (i + 1) / fps) - round(100 i / fps)``
hundredths (at 24 fps: 40, 40, 50, 40, 40, 40, 50, ... ms, 24 frames in 1.00 s).
Many viewers slow delays under 20 ms down to 100 ms, so a GIF is never faster
than :data:`GIF_MAX_FPS`: faster motions are resampled to it.
"""

from __future__ import annotations

import math
import os
import queue
import re
import subprocess
import sys
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from fractions import Fraction
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image

from app.render.camera import Camera
from app.render.headless import CameraPath, rgb_image
from app.render.methods import Figures, frames_source
from engine.formats.files import OutputError, check_output, escaped, probe_folder, write_atomic
from engine.method.emphasis import EmphasisResult
from engine.model.motion import MAX_BAKED_FRAMES, Motion

ImageArray = npt.NDArray[np.uint8]
#: progress(done, total) after each rendered frame; it may raise ExportCancelledError.
Progress = Callable[[int, int], None]

FILMSTRIP_EXTENSIONS = (".png",)
VIDEO_EXTENSIONS = (".mp4", ".gif")
EXPORT_EXTENSIONS = FILMSTRIP_EXTENSIONS + VIDEO_EXTENSIONS
#: One filmstrip row / video frame when no size is given: two square 400 px panels.
DEFAULT_SIZE = (800, 400)
#: Default filmstrip spacing: every 4th frame, as in the paper's Figs. 7 and 8.
FILMSTRIP_STEP = 4
#: Multisampling: filmstrips are stills, quality first (4x always). Videos render every frame,
#: so they follow the viewport's rule (:func:`app.render.figure_renderer.auto_samples`): 4x on a
#: GPU, none on a CPU rasteriser, where 4x MSAA costs about as much as the rest of the frame
#: and an MP4 at 640x360 would fall from ~170 to ~110-150 frames/s (docs/benchmarks.md).
FILMSTRIP_SAMPLES = 4
VIDEO_SAMPLES: int | None = None
GIF_MAX_FPS = 50.0
#: A GIF holds every frame in memory until it is written (one byte a pixel): at most this
#: many bytes of frames (1 GiB, e.g. 3,355 frames at 800x400); longer videos are MP4s,
#: which stream.
MAX_GIF_BYTES = 2**30
#: x264 settings: a fast preset tuned for flat-shaded pictures, at a quality where the
#: figure shows no blocking. One encoder thread: the CPU renderer (llvmpipe) uses the
#: other cores, and more x264 threads only fight it for them (measured: 104 fps with
#: two threads against 150 with one at 640x360, docs/benchmarks.md).
MP4_OUTPUT_PARAMS = ["-preset", "veryfast", "-tune", "animation", "-crf", "20", "-threads", "1",
                     "-movflags", "+faststart"]
MAX_PIXELS = 16384
#: A filmstrip taller than this is refused (a long capture at every 4th frame would need
#: hundreds of rows and gigabytes): choose the rows with ``frames``.
MAX_FILMSTRIP_HEIGHT = 32768
#: Rows of :func:`default_filmstrip_frames` for a motion too long for every 4th frame.
DEFAULT_MAX_ROWS = 12
#: Mantissas of the "nice" frame steps of :func:`default_filmstrip_frames`: whole numbers
#: 1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80, 100, 120, 150, ...
NICE_STEP_MANTISSAS = (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)


class ExportError(Exception):
    """A user error in an export request (bad path, extension, size...): one line."""


class FilmstripTooTallError(ExportError):
    """More filmstrip rows than :data:`MAX_FILMSTRIP_HEIGHT` allows at the row height."""


class ExportCancelledError(Exception):
    """Raised by a progress callback to stop an export; no file is left behind."""


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` -> (W, H); raises :class:`ExportError` on anything else."""
    parts = text.lower().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise ExportError(f"size {text!r}: expected WIDTHxHEIGHT in pixels, e.g. 800x400") from None
    check_size((width, height))
    return width, height


def check_size(size: tuple[int, int]) -> None:
    """Raise :class:`ExportError` unless both sides lie in 16..16384 pixels."""
    width, height = size
    for what, value in (("width", width), ("height", height)):
        if not 16 <= value <= MAX_PIXELS:
            raise ExportError(f"{what} {value} is out of range: 16 to {MAX_PIXELS} pixels")


def check_target(path: str | os.PathLike[str], extensions: Sequence[str],
                 inputs: Sequence[str | os.PathLike[str]] = ()) -> Path:
    """The output path, validated before any rendering starts.

    Raises
    ------
    ExportError
        For an unknown extension (the message lists the known ones), a folder that
        does not exist or cannot be written, a target that is a folder, a device node or
        anything but a regular file, or one of ``inputs`` (the same file).
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in extensions:
        raise ExportError(f"{target}: unknown output type {suffix or '(none)'!r}; "
                          f"expected one of {', '.join(extensions)}")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ExportError(f"{target}: folder {folder} does not exist")
    try:
        check_output(target, inputs)
    except OutputError as exc:
        raise ExportError(str(exc)) from None
    if target.exists() and not os.access(target, os.W_OK):
        raise ExportError(f"{target}: not writable")
    try:
        # The export renames a temporary file in this folder over the target: try one now,
        # so an unwritable folder fails before any rendering.
        probe_folder(target)
    except OSError as exc:
        raise ExportError(f"{target}: folder {folder} is not writable ({exc.strerror or exc})") from None
    return target


def filmstrip_frames(motion: Motion, step: int = FILMSTRIP_STEP) -> list[float]:
    """Every ``step``-th whole frame from the first key to the last (paper layout)."""
    frames = motion.whole_frames()
    if frames.size == 0:
        return [motion.frame_range()[0]]
    return [float(f) for f in frames[::step]]


def _nice_step(minimum: float) -> int:
    """The smallest whole "nice" step (:data:`NICE_STEP_MANTISSAS` x 10^k) of at least ``minimum``."""
    exponent = 0
    while True:
        for mantissa in NICE_STEP_MANTISSAS:
            step = mantissa * 10**exponent
            if step >= minimum and step == int(step):
                return int(step)
        exponent += 1


def default_filmstrip_frames(motion: Motion, frame_range: tuple[float, float] | None = None,
                             row_height: int | None = None) -> list[float]:
    """The rows a filmstrip shows when nobody chose them: every 4th whole frame of
    ``frame_range`` (default: first key to last) when that is at most
    :data:`DEFAULT_MAX_ROWS` rows (the paper's layout, e.g. every short demo); otherwise at
    most that many whole frames from the first, a nice step apart (the 2,752-frame CMU
    capture: 0, 250, ..., 2750). With ``row_height`` (pixels) no more rows than fit in
    :data:`MAX_FILMSTRIP_HEIGHT`."""
    max_rows = DEFAULT_MAX_ROWS if row_height is None else min(DEFAULT_MAX_ROWS,
                                                               MAX_FILMSTRIP_HEIGHT // row_height)
    lo, hi = frame_range if frame_range is not None else motion.frame_range()
    first, last = math.ceil(lo - 1e-9), math.floor(hi + 1e-9)
    if last < first:
        return [float(lo)]
    # Whole numbers only: a key at frame 1e9 must not list a billion frames to pick 12.
    span = last - first
    rows = max(int(max_rows), 1)
    step = FILMSTRIP_STEP
    if span // step + 1 > rows:
        step = _nice_step(span // rows + 1)  # the smallest nice step with span // step + 1 <= rows
    return [float(first + i * step) for i in range(span // step + 1)]


def filmstrip_rows(motion: Motion, step: int = FILMSTRIP_STEP) -> int:
    """How many rows :func:`filmstrip_frames` gives, counted without listing them."""
    return max((motion.whole_frame_count() - 1) // step + 1, 1)


def check_filmstrip_rows(count: int, height: int) -> None:
    """Raise :class:`FilmstripTooTallError` when ``count`` rows of ``height`` pixels are too tall."""
    if count * height > MAX_FILMSTRIP_HEIGHT:
        raise FilmstripTooTallError(
            f"a filmstrip of {count} rows of {height} pixels would be {count * height} pixels tall "
            f"(at most {MAX_FILMSTRIP_HEIGHT}); choose at most {MAX_FILMSTRIP_HEIGHT // height} "
            "frames or a smaller size")


def frames_outside(frames: Sequence[float], frame_range: tuple[float, float]) -> list[float]:
    """The frames of ``frames`` outside ``frame_range`` (first, last)."""
    lo, hi = frame_range
    return [f for f in frames if not lo <= f <= hi]


def parse_frames(text: str) -> list[float]:
    """``"0,4,8"`` -> [0, 4, 8]; fractions allowed; raises :class:`ExportError`."""
    try:
        frames = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise ExportError(f"frames {text!r}: expected numbers separated by commas, e.g. 0,4,8") from None
    if not frames or not all(math.isfinite(f) for f in frames):
        raise ExportError(f"frames {text!r}: expected at least one finite frame number")
    return frames


def video_frames(motion: Motion, fps: float | None = None,
                 frame_range: tuple[float, float] | None = None) -> tuple[list[float], float]:
    """The frame times a video samples and its playback rate.

    At the motion's own rate (``fps`` None or equal) every whole frame of ``frame_range``
    (default: first key to last); at another rate the motion is resampled so that it
    lasts as long in seconds (a 120 fps capture at 30 fps shows every 4th frame).
    """
    lo, hi = frame_range if frame_range is not None else motion.frame_range()
    rate = motion.fps if fps is None else float(fps)
    if not (math.isfinite(rate) and rate > 0.0):
        raise ExportError(f"fps must be a positive number, got {fps!r}")
    step = motion.fps / rate
    frames: npt.NDArray[np.float64]
    same_rate = abs(step - 1.0) < 1e-9
    first = math.ceil(lo - 1e-9)
    # Counted before anything is allocated: a key at frame 1e9 must be an error, not 8 GB.
    count = (math.floor(hi + 1e-9) - first + 1) if same_rate else math.floor((hi - lo) / step + 1e-9) + 1
    if count > MAX_BAKED_FRAMES:
        # A rate of 1e308 gives a 300-digit count: past 15 digits it is shown as 1e+308.
        shown = f"{count:,}" if count < 10**15 else f"{float(count):.3g}"
        raise ExportError(f"the video would have {shown} frames (frame {lo:g} to {hi:g} at {rate:g} fps); "
                          f"an export samples at most {MAX_BAKED_FRAMES:,}")
    if same_rate:
        frames = np.arange(first, first + max(count, 0), dtype=np.float64)
    else:
        frames = lo + np.arange(max(count, 0), dtype=np.float64) * step
    if frames.size == 0:
        frames = np.array([lo])
    return [float(f) for f in frames], rate


def gif_delays(count: int, fps: float) -> list[int]:
    """Per-frame GIF delays in milliseconds, multiples of 10, summing to the right total
    (see the module docstring)."""
    ticks = np.round(np.arange(count + 1) * 100.0 / fps).astype(int)
    return [int(d) * 10 for d in np.maximum(np.diff(ticks), 1)]


def _report(progress: Progress | None, done: int, total: int) -> None:
    if progress is not None:
        progress(done, total)


def render_filmstrip(
    result: EmphasisResult,
    frames: Sequence[float],
    size: tuple[int, int] = DEFAULT_SIZE,
    camera: Camera | CameraPath | None = None,
    progress: Progress | None = None,
    overlay: bool = False,
    samples: int = FILMSTRIP_SAMPLES,
    figures: Figures | None = None,
) -> ImageArray:
    """The paper-layout filmstrip as a ``(len(frames) * H, W, 3)`` image: one row per
    frame, unemphasised left, emphasised right, the frame number top-left of each row.
    ``figures``: which method's figure (:class:`app.render.methods.Figures`; default the paper's)."""
    check_size(size)
    width, height = size
    if not frames:
        raise ExportError("a filmstrip needs at least one frame")
    check_filmstrip_rows(len(frames), height)
    out = np.empty((len(frames) * height, width, 3), dtype=np.uint8)
    with frames_source(result, width, height, figures, camera=camera, overlay=overlay,
                       samples=samples, framing=frames) as source:
        for i, image in enumerate(source.frames(frames)):
            out[i * height : (i + 1) * height] = image
            _report(progress, i + 1, len(frames))
    return out


def export_filmstrip(
    result: EmphasisResult,
    path: str | os.PathLike[str],
    frames: Sequence[float] | None = None,
    size: tuple[int, int] = DEFAULT_SIZE,
    camera: Camera | CameraPath | None = None,
    progress: Progress | None = None,
    overlay: bool = False,
    samples: int = FILMSTRIP_SAMPLES,
    inputs: Sequence[str | os.PathLike[str]] = (),
    figures: Figures | None = None,
) -> Path:
    """Write :func:`render_filmstrip` to ``path`` (PNG), atomically; returns the path.
    ``inputs``: the files the motion was read from, which ``path`` must not be."""
    target = check_target(path, FILMSTRIP_EXTENSIONS, inputs)
    chosen = list(frames) if frames is not None else filmstrip_frames(result.motion)
    image = render_filmstrip(result, chosen, size, camera, progress, overlay, samples, figures)

    def write(tmp: Path) -> None:
        Image.fromarray(image).save(tmp, format="PNG", optimize=False, compress_level=6)

    write_atomic(target, write, inputs=inputs)
    return target


def export_video(
    result: EmphasisResult,
    path: str | os.PathLike[str],
    size: tuple[int, int] = DEFAULT_SIZE,
    fps: float | None = None,
    camera: Camera | CameraPath | None = None,
    progress: Progress | None = None,
    frame_range: tuple[float, float] | None = None,
    overlay: bool = False,
    samples: int | None = VIDEO_SAMPLES,
    inputs: Sequence[str | os.PathLike[str]] = (),
    figures: Figures | None = None,
) -> Path:
    """Write the whole motion (or ``frame_range``) side by side as MP4 or GIF; returns the path.

    MP4: H.264 (yuv420p, so width and height must be even) through imageio-ffmpeg's
    bundled ffmpeg, raw frames piped in; ffmpeg's exit status and error output are checked
    and the file is decoded back (its frame count) before it replaces ``path``, and ffmpeg
    dies with this process. GIF: Pillow, one shared palette. ``samples``: MSAA samples,
    None for :data:`VIDEO_SAMPLES`' rule. ``inputs``: files ``path`` must not be.

    Raises
    ------
    ExportError
        For a bad target or size, or a video ffmpeg could not write (one line naming
        ``path`` and ffmpeg's last error line); ``path`` is then as it was.
    """
    target = check_target(path, VIDEO_EXTENSIONS, inputs)
    check_size(size)
    try:
        frames, rate = video_frames(result.motion, fps, frame_range)
    except ExportError as exc:  # what the motion cannot give, said of the file being written
        raise ExportError(f"{target}: {exc}") from None
    if target.suffix.lower() == ".mp4":
        if size[0] % 2 or size[1] % 2:
            raise ExportError(f"{target}: MP4 (H.264, yuv420p) needs an even width and height, got "
                              f"{size[0]}x{size[1]}")
        _write_mp4(result, target, size, frames, rate, camera, progress, overlay, samples, inputs, figures)
    else:
        if rate > GIF_MAX_FPS:
            frames, rate = video_frames(result.motion, GIF_MAX_FPS, frame_range)
        if len(frames) * size[0] * size[1] > MAX_GIF_BYTES:
            raise ExportError(f"{target}: a GIF of {len(frames):,} frames at {size[0]}x{size[1]} would hold "
                              f"{len(frames) * size[0] * size[1] / 2**30:.1f} GiB of frames in memory, more "
                              f"than {MAX_GIF_BYTES // 2**30} GiB; write an .mp4 (it streams), or choose a "
                              "smaller --size or a lower --fps")
        _write_gif(result, target, size, frames, rate, camera, progress, overlay, samples, inputs, figures)
    return target


def _die_with(parent: int) -> Callable[[], None]:
    """A ``preexec_fn`` for Linux: have the kernel send SIGKILL to ffmpeg when the exporting
    process ``parent`` dies, so a killed ``render`` never leaves ffmpeg finishing a hidden file.

    The parent may die between the fork and the ``prctl`` (the signal is then never sent):
    the child checks that its parent is still ``parent`` after asking, and exits if not.
    """

    def die_with_parent() -> None:  # pragma: no cover - runs in the child between fork and exec
        import ctypes
        import signal

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            return
        if os.getppid() != parent:
            os._exit(1)

    return die_with_parent


def ffmpeg_command(size: tuple[int, int], rate: float, output: Path) -> list[str]:
    """The ffmpeg command line of an MP4 export: raw RGBA frames (rows bottom-up, as GL
    reads them) on stdin, H.264 ``yuv420p`` in an MP4 container at ``output`` (its name
    need not end in ``.mp4``)."""
    import imageio_ffmpeg  # type: ignore[import-untyped]

    fps = str(Fraction(rate).limit_denominator())
    return [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-nostdin", "-hide_banner", "-loglevel", "error",
            "-f", "rawvideo", "-vcodec", "rawvideo", "-s", f"{size[0]}x{size[1]}", "-pix_fmt", "rgba",
            "-r", fps, "-i", "-", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
            "-vf", "vflip", *MP4_OUTPUT_PARAMS, "-f", "mp4", str(output)]


def _ffmpeg_problem(log: bytes, status: int | None) -> str:
    """One line from ffmpeg's error output (its last non-empty line) or its exit status."""
    lines = [line.strip() for line in log.decode("utf-8", "replace").splitlines() if line.strip()]
    if lines:
        return escaped(re.sub(r"\A(\[[^\]]*\]\s*)+", "", lines[-1]))
    return f"ffmpeg exited with status {status}"


def _write_mp4_file(tmp: Path, target: Path, size: tuple[int, int], rate: float,
                    raw_frames: Iterator[bytes], total: int, progress: Progress | None) -> None:
    """Pipe ``raw_frames`` through ffmpeg into ``tmp``; raise :class:`ExportError` naming
    ``target`` if ffmpeg fails (its exit status, its error output, a broken pipe)."""
    with tempfile.TemporaryFile() as log:
        try:
            process = subprocess.Popen(ffmpeg_command(size, rate, tmp), stdin=subprocess.PIPE,
                                       stdout=subprocess.DEVNULL, stderr=log,
                                       preexec_fn=_die_with(os.getpid()) if sys.platform == "linux" else None)
        except OSError as exc:
            raise ExportError(f"{target}: cannot start ffmpeg: {exc.strerror or exc}") from None
        assert process.stdin is not None
        stdin = process.stdin
        broken = False
        try:
            with _BackgroundSender(stdin.write) as send:
                for i, raw in enumerate(raw_frames):
                    send(raw)
                    _report(progress, i + 1, total)
        except (BrokenPipeError, ConnectionResetError):
            broken = True
        except BaseException:
            process.kill()
            process.wait()
            raise
        finally:
            try:
                stdin.close()
            except OSError:
                broken = True
        status = process.wait()
        log.seek(0)
        text = log.read()
    if status != 0 or broken or b"error" in text.lower():
        problem = _ffmpeg_problem(text, status)
        raise ExportError(f"{target}: the video could not be written: {problem}")


def _verify_mp4(tmp: Path, target: Path, expected: int) -> None:
    """Raise :class:`ExportError` unless ``tmp`` decodes as a video of ``expected`` frames."""
    import imageio_ffmpeg

    try:
        frames, _ = imageio_ffmpeg.count_frames_and_secs(str(tmp))
    except (OSError, RuntimeError, ValueError) as exc:
        detail = escaped(str(exc).strip().splitlines()[-1]) if str(exc).strip() else type(exc).__name__
        raise ExportError(f"{target}: the video written does not play back ({detail})") from None
    if frames != expected:
        raise ExportError(f"{target}: the video written holds {frames} frames, expected {expected}")


def _write_mp4(result: EmphasisResult, target: Path, size: tuple[int, int], frames: list[float],
               rate: float, camera: Camera | CameraPath | None, progress: Progress | None, overlay: bool,
               samples: int | None, inputs: Sequence[str | os.PathLike[str]] = (),
               figures: Figures | None = None) -> None:
    width, height = size
    with frames_source(result, width, height, figures, camera=camera, overlay=overlay,
                       samples=samples, framing=frames) as source:
        # GL rows run bottom-up: ffmpeg flips them while converting to yuv420p,
        # so no frame is copied in Python.
        write_atomic(target,
                     lambda tmp: _write_mp4_file(tmp, target, size, rate, source.frames_raw(frames),
                                                 len(frames), progress),
                     inputs=inputs, verify=lambda tmp: _verify_mp4(tmp, target, len(frames)))


class _BackgroundSender:
    """Hands frames to ``send`` on a worker thread, at most :data:`QUEUE_DEPTH` ahead, so the
    next frame renders while ffmpeg takes the previous one from the pipe. An error in the
    worker is raised again in the caller (on the next frame, or on leaving the block)."""

    QUEUE_DEPTH = 3

    def __init__(self, send: Callable[[bytes], object]) -> None:
        self._send = send
        self._queue: queue.Queue[bytes | None] = queue.Queue(self.QUEUE_DEPTH)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._work, name="mp4-writer", daemon=True)

    def _work(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                try:
                    self._send(item)
                except BaseException as exc:  # re-raised in the caller's thread
                    self._error = exc

    def __call__(self, frame: bytes) -> None:
        if self._error is not None:
            raise self._error
        self._queue.put(frame)

    def __enter__(self) -> _BackgroundSender:
        self._thread.start()
        return self

    def __exit__(self, exc_type: object, *rest: object) -> None:
        self._queue.put(None)
        self._thread.join()
        if exc_type is None and self._error is not None:
            raise self._error


def _write_gif(result: EmphasisResult, target: Path, size: tuple[int, int], frames: list[float],
               rate: float, camera: Camera | CameraPath | None, progress: Progress | None, overlay: bool,
               samples: int | None, inputs: Sequence[str | os.PathLike[str]] = (),
               figures: Figures | None = None) -> None:
    width, height = size
    images: list[Image.Image] = []
    palette: Image.Image | None = None
    with frames_source(result, width, height, figures, camera=camera, overlay=overlay,
                       samples=samples, framing=frames) as source:
        for i, raw in enumerate(source.frames_raw(frames)):
            frame = Image.fromarray(rgb_image(raw, width, height))
            if palette is None:
                # One palette for the whole GIF, from the first frame: the scene's colours do
                # not change over a motion, and a shared palette keeps colours from flickering.
                palette = frame.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
            images.append(frame.quantize(palette=palette, dither=Image.Dither.NONE))
            _report(progress, i + 1, len(frames))
    delays = gif_delays(len(images), rate)

    def write(tmp: Path) -> None:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=delays,
                       loop=0, optimize=False, disposal=1)

    write_atomic(target, write, inputs=inputs)


def iter_rows(image: ImageArray, height: int) -> Iterator[ImageArray]:
    """The rows of a filmstrip image, each ``(height, W, 3)``."""
    for top in range(0, image.shape[0], height):
        yield image[top : top + height]
