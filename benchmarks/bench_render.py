"""Headless rendering on the CPU renderer (Mesa llvmpipe through EGL), CMU-sized skeleton.

The motion is ``benchmarks.bench_engine.synthetic_motion`` (31 objects x 3 axes,
2,752 frames at 120 fps) with shape rate 0.02, so every box moves and scales.

- MP4 at 640x360: ``app.render.export.export_video`` end to end (poses, rendering,
  read-back, H.264 encoding by the bundled ffmpeg, file written and renamed), frames
  per second of output, median over repeats of a 600-frame range; with the default
  antialiasing (none on a CPU renderer, like the viewport) and with ``--msaa 4``.
- The same frames rendered and read back without encoding, for comparison.
- One viewport frame at 1280x720 with both figures, as the studio draws it
  (``FigureRenderer`` with the viewport's samples: none on llvmpipe), median of many:
  "read back" includes copying the picture to memory as an export does
  (``MotionFrames.frames_raw``: two targets in turn, each picture read back while the
  rasteriser draws the next one's panels); "read back at once" draws and then reads (a
  screenshot, a single still); "no read-back" waits for GL to finish (``glFinish``), what
  the studio pays per repaint. The same frame with 4x MSAA shows what antialiasing would cost.
- The same viewport frame with the user's character instead of the boxes: a synthetic
  10k-triangle skinned mesh (:func:`synthetic_character`: a tube round every bone, two
  influences per vertex near the joints, a 512x512 texture), both figures skinned in
  ``shaders/mesh.glsl``; and the real characters of ``../shared/data``
  (:data:`REAL_CHARACTERS`: CesiumMan, textured, and the fox, untextured and double-sided),
  each at its motion's middle frame, framed as the studio frames them.
- "studio viewport frame (in place)": the same frames into a target with its own depth buffer,
  as the studio's window is: the renderer then draws straight into it (the floor at the
  corner, copied to the right half, then each figure at its own half) instead of through its
  offscreen panels.
- "in a Qt window": the in-place frames drawn into a real window, a ``QOpenGLWindow`` with the
  studio's surface format (``app.studio.viewport.viewport.gl_format``: its colour buffer is the
  X server's, not an offscreen RGBA one) and swap interval 0, shown and exposed at 1280x720, in
  a child process under ``xvfb-run`` when there is no display: what the studio's users get per
  repaint. Each frame is drawn into the window's framebuffer, swapped (``swapBuffers``) and GL
  finished (``glFinish``); the median over 61 frames of its wall time (budgeted), of its CPU
  time (every thread) and of the main thread's CPU time alone.
- Every frame's CPU time (every thread of the process: llvmpipe's rasteriser threads run the
  shaders), the wall time's complement on a shared machine. The budget (< 8 ms) is stated on
  every row without MSAA; the boxes' rows, measured in the same run, are the baseline.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.common import Row, median_seconds
from engine.model.motion import Motion

TITLE = "Rendering: MP4 export and viewport frames (CMU-sized skeleton, llvmpipe)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_render"
MP4_BUDGET_FPS = 120.0
VIEWPORT_BUDGET_MS = 8.0
MP4_SIZE = (640, 360)
VIEWPORT_SIZE = (1280, 720)
MP4_FRAMES = (0.0, 599.0)
MP4_REPEATS = 5


def _motion() -> Motion:
    from benchmarks.bench_engine import synthetic_motion
    from engine.model.settings import EmphasisSettings

    return synthetic_motion(settings=EmphasisSettings(t_rate=0.5, a_rate=0.5, shape_rate=0.02))


#: Triangles of the synthetic character (the budget's "10k-triangle character").
CHARACTER_TRIANGLES = 10_000


def synthetic_character(motion: Motion, triangles: int = CHARACTER_TRIANGLES):  # type: ignore[no-untyped-def]
    """A skinned mesh of about ``triangles`` triangles bound to ``motion``'s skeleton: a textured
    tube round every bone (at the rest pose), rigid along the bone and blended with the
    parent's joint over the bone's first fifth."""
    import io

    import numpy as np
    from PIL import Image

    from app.render.character import build_character
    from engine.formats.gltf_mesh import MeshMaterial, MeshPrimitive, MeshTexture, SkinnedMesh, vertex_normals
    from engine.model.skeleton import forward_kinematics

    skeleton = motion.skeleton
    rest = forward_kinematics(skeleton, np.zeros((1, len(skeleton), 3)))
    bones = [i for i, o in enumerate(skeleton.objects) if o.segment.length > 1e-9]
    sides = 12
    rings = max(2, round(triangles / (2 * sides * len(bones))) + 1)
    positions, joints, weights, uvs, tris = [], [], [], [], []
    count = 0
    for i in bones:
        seg = skeleton.objects[i].segment
        axis = np.asarray(seg.bone_axis, dtype=float)
        axis /= np.linalg.norm(axis)
        side = np.cross(axis, [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0])
        side /= np.linalg.norm(side)
        other = np.cross(axis, side)
        parent = skeleton.parent_index[i]
        for r, t in enumerate(np.linspace(0.0, 1.0, rings)):
            centre = rest.joint[0, i] + axis * seg.length * t
            blend = 0.5 * max(0.0, 1.0 - t / 0.2) if parent >= 0 else 0.0
            for s in range(sides):
                a = 2 * np.pi * s / sides
                positions.append(centre + seg.width / 2 * (np.cos(a) * side + np.sin(a) * other))
                joints.append([i, max(parent, 0), 0, 0])
                weights.append([1.0 - blend, blend, 0.0, 0.0])
                uvs.append([s / sides, t])
                if r:
                    p, q = count - sides + s, count - sides + (s + 1) % sides
                    tris += [[p, q, q + sides], [p, q + sides, p + sides]]
            count += sides
    inverse_bind = np.repeat(np.eye(4)[None], len(skeleton), axis=0)
    inverse_bind[:, :3, 3] = -rest.joint[0]
    image = Image.fromarray(((np.indices((512, 512)).sum(axis=0) // 32 % 2) * 120 + 100).astype(np.uint8))
    png = io.BytesIO()
    image.convert("RGB").save(png, format="PNG")
    texture = MeshTexture(png.getvalue(), "image/png", "images[0]")
    material = MeshMaterial("checker", (0.9, 0.8, 0.7, 1.0), texture)
    pos = np.asarray(positions)
    triangles_array = np.asarray(tris, dtype=np.intp)
    prim = MeshPrimitive(pos, vertex_normals(pos, triangles_array), np.asarray(uvs),
                         np.asarray(joints, dtype=np.intp), np.asarray(weights), triangles_array, material)
    mesh = SkinnedMesh("synthetic", 0, 0, tuple(range(len(skeleton))), tuple(skeleton.names), inverse_bind,
                       np.ones((len(skeleton), 3)), np.eye(4), (prim,))
    return build_character((mesh,), motion, Path("synthetic"), [])


def _median_cpu_ms(fn, repeats: int = 61, warmup: int = 5) -> float:  # type: ignore[no-untyped-def]
    """Median CPU time of ``fn()`` in ms, every thread of the process (the rasteriser's too):
    what a frame costs the machine, less sensitive than wall time to other work on it."""
    return median_seconds(fn, repeats, warmup, clock=time.process_time) * 1e3


def _framed_renderer(ctx, result, samples: int, character, frame: float):  # type: ignore[no-untyped-def]
    """A renderer of ``result``'s skeleton (and ``character``) framed as the studio frames the
    motion, and both figures' poses at ``frame``: (renderer, camera, left pose, right pose)."""
    from app.render.camera import Camera
    from app.render.figure_renderer import FigureRenderer
    from app.render.headless import motion_bounds
    from app.render.poses import pose_frame, poses_at

    width, height = VIEWPORT_SIZE
    left, right = poses_at(result, [frame])
    renderer = FigureRenderer(ctx, samples=samples)
    renderer.set_skeleton(result.motion.skeleton)
    renderer.set_character(character)
    points = motion_bounds(result, character=character)
    renderer.set_motion_bounds(points)
    camera = Camera.framing(points, aspect=(width // 2) / height)
    return renderer, camera, pose_frame(left, 0), pose_frame(right, 0)


def _viewport_frame(ctx, result, samples: int, character=None,  # type: ignore[no-untyped-def]
                    in_place: bool = False, frame: float = 1000.0,
                    window=None) -> tuple[float, float, float, float]:
    """Median ms of one 1280x720 frame of both figures (boxes, or ``character``) at ``frame``:
    (read back as an export reads: each picture while the next one is drawn, GL finished only,
    CPU time of the latter, read back at once: drawn, then read). ``in_place``: into a target with its
    own depth buffer, as the studio's window is (the renderer then draws straight into it, see
    ``FigureRenderer.start``); else into an offscreen colour buffer through the renderer's
    panels (what a still or a video frame is drawn through). ``window``: that target is this
    framebuffer (a window's, at least 1280x720), in place."""
    from app.render.headless import Offscreen

    width, height = VIEWPORT_SIZE
    renderer, camera, one_l, one_r = _framed_renderer(ctx, result, samples, character, frame)
    target = Offscreen(ctx, width, height)
    framebuffer, owned = target.framebuffer, []
    if in_place:
        owned = [ctx.renderbuffer((width, height), 4), ctx.depth_renderbuffer((width, height))]
        framebuffer = ctx.framebuffer(color_attachments=[owned[0]], depth_attachment=owned[1])
        owned.insert(0, framebuffer)
    if window is not None:
        framebuffer, in_place = window, True
    label = f"{frame:g}"

    def draw() -> None:
        renderer.render(framebuffer, width, height, one_l, one_r, camera, label, target_depth=in_place)

    def draw_read() -> None:
        draw()
        framebuffer.read(components=4, alignment=1)

    # As an export reads (MotionFrames.frames_raw): two targets in turn, each picture read back
    # while the rasteriser draws the next one's panels.
    targets = [target, Offscreen(ctx, width, height)] if not in_place else []
    turn = [0]

    def draw_read_pipelined() -> None:
        drawn, previous = targets[turn[0] % 2], targets[(turn[0] + 1) % 2]
        turn[0] += 1
        row = renderer.start(drawn.framebuffer, width, height, lambda: (one_l, one_r), camera, label)
        previous.read_raw()
        renderer.finish(row)
        renderer.flush()

    def draw_finish() -> None:
        draw()
        ctx.finish()

    try:
        read_ms = median_seconds(draw_read, repeats=61, warmup=5) * 1e3
        pipelined_ms = median_seconds(draw_read_pipelined, repeats=61, warmup=5) * 1e3 if targets else read_ms
        return (pipelined_ms, median_seconds(draw_finish, repeats=61, warmup=5) * 1e3,
                _median_cpu_ms(draw_finish), read_ms)
    finally:
        for t in targets[1:]:
            t.release()
        for obj in owned:
            obj.release()
        target.release()
        renderer.release()


#: The real characters measured beside the synthetic one (``../shared/data``), each at its
#: motion's middle frame.
REAL_CHARACTERS = ("cesium-man.glb", "fox.glb")
DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data"


def _real_character(name: str):  # type: ignore[no-untyped-def]
    """(emphasised result, character, middle frame) of ``DATA / name`` with the file's own
    settings, or None when the file is absent."""
    from app.render.character import load_character
    from engine.formats.io import load_motion
    from engine.method.emphasis import emphasize

    path = DATA / name
    if not path.is_file():
        return None
    motion = load_motion(path)
    loaded = load_character(path, motion)
    if loaded.character is None:
        raise RuntimeError(f"{path}: no character drawn ({loaded.summary()})")
    from app.render.export import video_frames

    result = emphasize(motion)
    frames, _ = video_frames(result.motion)
    return result, loaded.character, float(frames[len(frames) // 2])


#: The X server's screen for the window rows, larger than the window.
XVFB_SCREEN = "-screen 0 2000x1200x24"
#: The start of the window rows' names.
WINDOW_ROW = "studio viewport frame 1280x720 in a Qt window (QOpenGLWindow, the studio's format)"


def _window_frame(ctx, window, result, samples: int, character, frame: float,  # type: ignore[no-untyped-def]
                  repeats: int = 61, warmup: int = 5) -> tuple[float, float, float]:
    """Median ms of one in-place frame drawn into ``window`` (a shown 1280x720 ``QOpenGLWindow``
    whose GL context is current), swapped to the screen and GL finished, as the studio's
    repaint ends: (wall time, CPU time of every thread, CPU time of the main thread alone),
    each the median over the same ``repeats`` frames."""
    width, height = VIEWPORT_SIZE
    renderer, camera, one_l, one_r = _framed_renderer(ctx, result, samples, character, frame)
    context = window.context()
    label = f"{frame:g}"
    walls, cpus, mains = [], [], []
    try:
        for k in range(warmup + repeats):
            wall, cpu, main = time.perf_counter(), time.process_time(), time.thread_time()
            fbo = ctx.detect_framebuffer(window.defaultFramebufferObject())
            renderer.render(fbo, width, height, one_l, one_r, camera, label, target_depth=True)
            context.swapBuffers(window)
            ctx.finish()
            if k >= warmup:
                walls.append(time.perf_counter() - wall)
                cpus.append(time.process_time() - cpu)
                mains.append(time.thread_time() - main)
    finally:
        renderer.release()
    return (statistics.median(walls) * 1e3, statistics.median(cpus) * 1e3, statistics.median(mains) * 1e3)


def _window_frames(ctx, window) -> list[tuple[str, float]]:  # type: ignore[no-untyped-def]
    """Wall and CPU ms of the in-place frames (boxes, the synthetic character, the real ones)
    drawn into ``window``, a real window with the studio's surface format, each swapped and
    GL finished."""
    from app.render.figure_renderer import auto_samples
    from engine.method.emphasis import emphasize

    samples = auto_samples(ctx)
    result = emphasize(_motion())
    character = synthetic_character(result.motion)
    what = f"{character.triangle_count / 1000:.0f}k-triangle character"
    subjects = [("boxes", result, None, 1000.0), (what, result, character, 1000.0)]
    for name in REAL_CHARACTERS:
        real = _real_character(name)
        if real is not None:
            real_result, real_character, frame = real
            subjects.append((f"{name} ({real_character.triangle_count:,} triangles, frame {frame:g})",
                             real_result, real_character, frame))
    rows = []
    for subject, subject_result, figure, frame in subjects:
        wall_ms, cpu_ms, main_ms = _window_frame(ctx, window, subject_result, samples, figure, frame)
        rows.append((f"{WINDOW_ROW}, {subject}, swapped, wall time", wall_ms))
        rows.append((f"{WINDOW_ROW}, {subject}, CPU time (all threads)", cpu_ms))
        rows.append((f"{WINDOW_ROW}, {subject}, CPU time of the main thread", main_ms))
    return rows


def _measure_in_window() -> dict[str, object]:
    """In a process with a display: show a 1280x720 ``QOpenGLWindow`` with the studio's surface
    format (swap interval 0: no wait for a vertical blank) and measure :func:`_window_frames` in
    it once the window is exposed (its first paint)."""
    from PySide6.QtCore import QTimer
    from PySide6.QtGui import QGuiApplication
    from PySide6.QtOpenGL import QOpenGLWindow

    from app.studio.viewport.viewport import attach_moderngl, gl_format

    app = QGuiApplication.instance() or QGuiApplication([sys.argv[0]])
    out: dict[str, object] = {}

    class Window(QOpenGLWindow):
        measured = False

        def paintGL(self) -> None:  # noqa: N802 (Qt's name)
            if self.measured:
                return
            self.measured = True
            try:
                ctx = attach_moderngl()
                out["renderer"] = ctx.info["GL_RENDERER"]
                out["size"] = [self.width(), self.height()]
                out["exposed"] = self.isExposed()
                out["rows"] = _window_frames(ctx, self)
            except Exception as exc:  # reported by the parent
                out["error"] = f"{type(exc).__name__}: {exc}"
            finally:
                QTimer.singleShot(0, app.quit)

    window = Window()
    fmt = gl_format()
    fmt.setSwapInterval(0)
    window.setFormat(fmt)
    window.resize(*VIEWPORT_SIZE)
    window.show()
    app.exec()
    return out


def _window_rows() -> list[tuple[str, float]]:
    """:func:`_measure_in_window` in a child process (under ``xvfb-run`` without a display)."""
    command = [sys.executable, "-m", "benchmarks.bench_render", "--window"]
    if not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            raise RuntimeError("no DISPLAY and no xvfb-run for the window rows (run `make system-deps`)")
        command = ["xvfb-run", "-a", "-s", XVFB_SCREEN, *command]
    env = dict(os.environ)
    env.pop("QT_QPA_PLATFORM", None)  # never the offscreen platform for GL
    done = subprocess.run(command, capture_output=True, text=True, cwd=Path(__file__).resolve().parent.parent,
                          env=env, timeout=600)
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
    if done.returncode != 0 or not lines:
        raise RuntimeError(f"window benchmark failed: {done.stderr.strip().splitlines()[-1:]}")
    measured = json.loads(lines[-1])
    if "error" in measured:
        raise RuntimeError(f"window benchmark failed: {measured['error']}")
    if not measured.get("exposed"):
        raise RuntimeError("window benchmark: the window was not exposed")
    if measured.get("size") != list(VIEWPORT_SIZE):
        raise RuntimeError(f"window benchmark: the window is {measured.get('size')}, not {VIEWPORT_SIZE}")
    return [(str(name), float(value)) for name, value in measured["rows"]]


def run() -> list[Row]:
    """Measure; raises RuntimeError (reported in docs/benchmarks.md) without OpenGL."""
    from app.render.export import VIDEO_SAMPLES, export_video, video_frames
    from app.render.figure_renderer import auto_samples
    from app.render.headless import HeadlessUnavailableError, MotionFrames, create_headless_context
    from engine.method.emphasis import emphasize

    try:
        probe = create_headless_context()
    except HeadlessUnavailableError as exc:
        raise RuntimeError(str(exc)) from None
    gl_renderer = probe.info["GL_RENDERER"]
    probe.release()
    result = emphasize(_motion())
    frames, _ = video_frames(result.motion, frame_range=MP4_FRAMES)
    n = len(frames)

    # MP4 end to end, with the default antialiasing (none on a CPU renderer) and with 4x.
    ctx = create_headless_context()
    default_samples = auto_samples(ctx) if VIDEO_SAMPLES is None else VIDEO_SAMPLES
    ctx.release()
    rates: dict[int, list[float]] = {default_samples: [], 4: []} if default_samples != 4 else {4: []}
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "bench.mp4"
        export_video(result, target, MP4_SIZE, frame_range=(0.0, 59.0))  # warm-up
        for _ in range(MP4_REPEATS):
            for samples, measured in rates.items():
                start = time.perf_counter()
                export_video(result, target, MP4_SIZE, frame_range=MP4_FRAMES, samples=samples)
                measured.append(n / (time.perf_counter() - start))
                if samples == default_samples:
                    size_kb = target.stat().st_size / 1024
    mp4_fps = statistics.median(rates[default_samples])
    mp4_msaa_fps = statistics.median(rates[4])

    # The same frames without the encoder.
    render_rates = []
    with MotionFrames(result, *MP4_SIZE, samples=default_samples) as source:
        for _ in range(3):
            start = time.perf_counter()
            for _raw in source.frames_raw(frames):
                pass
            render_rates.append(n / (time.perf_counter() - start))
    render_fps = statistics.median(render_rates)

    load = [os.getloadavg()[0]]
    # One viewport frame at 1280x720: boxes, the synthetic character and the real ones, through
    # the panels (a still's or a video frame's path) and in place (the studio window's), in one run.
    ctx = create_headless_context()
    try:
        viewport_samples = auto_samples(ctx)
        rows: list[tuple[str, float]] = []
        cpu_rows: list[tuple[str, float]] = []
        for label, samples in (("", viewport_samples), (" with 4x MSAA", 4)):
            read_ms, finish_ms, cpu_ms, _at_once = _viewport_frame(ctx, result, samples)
            rows.append((f"viewport frame 1280x720, read back{label}", read_ms))
            rows.append((f"viewport frame 1280x720, no read-back{label}", finish_ms))
            if not label:
                cpu_rows.append(("viewport frame 1280x720, no read-back, CPU time (all threads)", cpu_ms))
        character = synthetic_character(result.motion)
        what = f"{character.triangle_count / 1000:.0f}k-triangle character"
        read_ms, finish_ms, cpu_ms, at_once_ms = _viewport_frame(ctx, result, viewport_samples, character)
        rows.append((f"viewport frame 1280x720, {what}, read back", read_ms))
        rows.append((f"viewport frame 1280x720, {what}, read back at once (a screenshot)", at_once_ms))
        rows.append((f"viewport frame 1280x720, {what}, no read-back", finish_ms))
        cpu_rows.append((f"viewport frame 1280x720, {what}, no read-back, CPU time (all threads)", cpu_ms))
        for subject, figure in (("boxes", None), (what, character)):
            _read, finish_ms, cpu_ms, _at_once = _viewport_frame(ctx, result, viewport_samples, figure,
                                                                 in_place=True)
            rows.append((f"studio viewport frame 1280x720 (in place), {subject}", finish_ms))
            cpu_rows.append((f"studio viewport frame 1280x720 (in place), {subject}, CPU time (all threads)",
                             cpu_ms))
        for name in REAL_CHARACTERS:
            real = _real_character(name)
            if real is None:
                continue
            real_result, real_character, frame = real
            subject = f"{name} ({real_character.triangle_count:,} triangles, frame {frame:g})"
            for in_place, where in ((False, "viewport frame 1280x720"),
                                    (True, "studio viewport frame 1280x720 (in place)")):
                _read, finish_ms, cpu_ms, _at_once = _viewport_frame(
                    ctx, real_result, viewport_samples, real_character, in_place=in_place, frame=frame)
                rows.append((f"{where}, {subject}", finish_ms))
                cpu_rows.append((f"{where}, {subject}, CPU time (all threads)", cpu_ms))
    finally:
        ctx.release()
    window_rows = _window_rows()
    rows.extend((name, value) for name, value in window_rows if name.endswith("wall time"))
    cpu_rows.extend((name, value) for name, value in window_rows if name.endswith("(all threads)"))
    main_rows = [(name, value) for name, value in window_rows if name.endswith("main thread")]
    load.append(os.getloadavg()[0])

    note = (f"{n} frames of {len(result.motion.skeleton)} objects, {MP4_SIZE[0]}x{MP4_SIZE[1]}, "
            f"{default_samples}x MSAA (the default here), x264 veryfast/animation CRF 20 on one thread, "
            f"{size_kb:.0f} KB; {gl_renderer}")
    out = [
        Row("MP4 640x360 export, including encoding", mp4_fps, "frames/s", f">= {MP4_BUDGET_FPS:g} frames/s",
            mp4_fps >= MP4_BUDGET_FPS, note),
        Row("MP4 640x360 export with 4x MSAA (--msaa 4)", mp4_msaa_fps, "frames/s"),
        Row("MP4 frames rendered + read back, no encoding", render_fps, "frames/s"),
    ]
    for name, value in rows:
        budgeted = "MSAA" not in name
        out.append(Row(name, value, "ms", f"< {VIEWPORT_BUDGET_MS:g} ms" if budgeted else "",
                       (value < VIEWPORT_BUDGET_MS) if budgeted else None,
                       f"{viewport_samples}x MSAA (the viewport's choice on this renderer)"
                       if budgeted and name.endswith("read back") else ""))
    for k, (name, value) in enumerate(cpu_rows):
        out.append(Row(name, value, "ms", f"< {VIEWPORT_BUDGET_MS:g} ms", value < VIEWPORT_BUDGET_MS,
                       note="" if k else "this and the CPU-time rows below: process CPU time (the "
                       "rasteriser's threads included): on a machine others load, the wall times above "
                       f"rise with their work, this less; load average {load[0]:.1f} as the viewport "
                       f"frames began, {load[1]:.1f} as they ended (2 cores)"))
    for name, value in main_rows:
        out.append(Row(name, value, "ms", note="the GL calls' own work on the calling thread (vertex "
                       "stage, triangle setup, Python), beside the rasteriser's threads"))
    return out


if __name__ == "__main__":
    if sys.argv[1:] == ["--window"]:
        print(json.dumps(_measure_in_window()), flush=True)
        sys.exit(0)
    for row in run():
        print(f"{row.name}: {row.value:.3g} {row.unit} {row.budget} {row.note}")
