"""Rendering without a window: a standalone EGL context and offscreen frames as numpy arrays.

:class:`MotionFrames` is what the command line, the studio's exports, the tests
and the benchmarks use: one motion's emphasis result, one camera, one size, and
``frame(t) -> (H, W, 3) uint8`` for any frame time.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence

import moderngl
import numpy as np
import numpy.typing as npt

from app.render.camera import DEFAULT_PITCH, DEFAULT_YAW, Camera
from app.render.character import Character, joint_matrices, skinned_points
from app.render.figure_renderer import DEFAULT_SAMPLES, FigureRenderer, StartedRow, box_corners, box_geometry
from app.render.poses import MAX_FRAMING_SAMPLES, framing_frames, pose_frame, poses_at
from app.render.trails import TrailOverlay, TrailSettings, TrailTracks
from engine.method.emphasis import EmphasisResult
from engine.model.skeleton import Pose

ImageArray = npt.NDArray[np.uint8]
#: A camera that moves: the camera at a frame (the follow-the-root camera of an export).
CameraPath = Callable[[float], Camera]
#: :meth:`MotionFrames.frames` computes poses for this many frames per batch.
POSE_BATCH = 256


class HeadlessUnavailableError(RuntimeError):
    """No OpenGL 3.3 context can be created here (the message says why)."""


def create_headless_context() -> moderngl.Context:
    """A standalone OpenGL 3.3 core context through EGL (no display needed; llvmpipe works).

    Raises
    ------
    HeadlessUnavailableError
        If neither EGL nor the platform's default standalone backend gives a context.
    """
    errors = []
    for backend in ("egl", None):
        try:
            if backend is None:
                return moderngl.create_standalone_context(require=330)
            return moderngl.create_standalone_context(require=330, backend=backend)  # type: ignore[arg-type]
        except Exception as exc:  # moderngl/glcontext raise bare Exceptions
            errors.append(f"{backend or 'default'}: {exc}")
    raise HeadlessUnavailableError("cannot create an OpenGL 3.3 context (" + "; ".join(errors) + ")")


class Offscreen:
    """A ``width`` x ``height`` RGBA8 framebuffer in ``ctx`` to render rows into and read them
    back (no depth buffer: the renderer draws each panel offscreen with its own)."""

    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.width, self.height = width, height
        self._color = ctx.renderbuffer((width, height), 4)
        self.framebuffer = ctx.framebuffer(color_attachments=[self._color])

    def read_raw(self) -> bytes:
        """RGBA bytes, rows bottom to top (GL order). RGBA because llvmpipe reads it back
        about three times faster than RGB (no repacking)."""
        return self.framebuffer.read(components=4, alignment=1)

    def read(self) -> ImageArray:
        """``(H, W, 3)`` uint8 image, row 0 at the top."""
        return rgb_image(self.read_raw(), self.width, self.height)

    def release(self) -> None:
        self.framebuffer.release()
        self._color.release()


def rgb_image(raw: bytes, width: int, height: int) -> ImageArray:
    """``(H, W, 3)`` top-down RGB image from :meth:`Offscreen.read_raw` bytes."""
    rgba = np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 4)
    return np.ascontiguousarray(rgba[::-1, :, :3])


def render_image(
    renderer: FigureRenderer,
    target: Offscreen,
    left: Pose,
    right: Pose,
    camera: Camera,
    label: str | None,
    overlay: bool = False,
) -> ImageArray:
    """Render one row with ``renderer`` into ``target`` and read it back as ``(H, W, 3)`` uint8."""
    renderer.render(target.framebuffer, target.width, target.height, left, right, camera, label, overlay)
    return target.read()


def frame_label(frame: float) -> str:
    """The label of a frame: its number (``4``, or ``4.5`` between frames)."""
    return f"{frame:g}"


def motion_bounds(result: EmphasisResult, frames: Sequence[float] | None = None,
                  character: Character | None = None) -> npt.NDArray[np.float64]:
    """``(M, 3)`` box corners of both figures over ``frames`` (default: the whole motion,
    thinned), or the ``character``'s skinned vertices when it is drawn: what the camera
    framing and the floor are fitted to. Needs no GL."""
    q = thinned_frames(frames) if frames is not None else framing_frames(result)
    return motion_bounds_by_frame(result, q, character).reshape(-1, 3)


def motion_bounds_by_frame(result: EmphasisResult, frames: npt.ArrayLike,
                           character: Character | None = None) -> npt.NDArray[np.float64]:
    """``(F, M, 3)``: :func:`motion_bounds`' points of both figures, frame by frame, at every
    one of ``frames`` (not thinned): what a camera that moves with the figure is fitted to."""
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    left, right = poses_at(result, q)
    if character is not None:
        parts = [skinned_points(character, joint_matrices(character, pose)) for pose in (left, right)]
    else:
        geometry = box_geometry(result.motion.skeleton)
        if geometry.count == 0:
            parts = [left.joint.reshape(-1, 3), right.joint.reshape(-1, 3)]
        else:
            parts = [box_corners(geometry, left), box_corners(geometry, right)]
    return np.concatenate([p.reshape(q.size, -1, 3) for p in parts], axis=1)


def framing_camera(
    result: EmphasisResult,
    size: tuple[int, int],
    overlay: bool = False,
    frames: Sequence[float] | None = None,
    yaw: float = DEFAULT_YAW,
    pitch: float = DEFAULT_PITCH,
    character: Character | None = None,
) -> Camera:
    """The camera that frames every box of both figures (or the ``character``) over ``frames``
    (default: the whole motion) in one panel of a ``size`` picture, seen from ``yaw`` and ``pitch``."""
    width, height = size
    panel_w = width if overlay else width // 2
    points = motion_bounds(result, frames, character)
    return Camera.framing(points, aspect=panel_w / height, yaw=yaw, pitch=pitch)


def thinned_frames(frames: Sequence[float] | npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``frames`` as a flat float array, thinned evenly to at most ``MAX_FRAMING_SAMPLES`` (the first and
    last kept); ``frames`` is not modified."""
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    if q.size > MAX_FRAMING_SAMPLES:
        q = q[np.unique(np.linspace(0, q.size - 1, MAX_FRAMING_SAMPLES).round().astype(int))]
    return q


def _given(poses: tuple[Pose, Pose]) -> Callable[[], tuple[Pose, Pose]]:
    """``poses`` as :meth:`FigureRenderer.start` asks for them."""
    return lambda: poses


class MotionFrames:
    """Renders frames of one motion's emphasis result at one size, headless.

    Parameters
    ----------
    result
        The emphasis result (``engine.method.emphasis.emphasize(motion)``).
    width, height
        The size of one picture (one filmstrip row, one video frame): both halves.
    camera
        The camera, or a :data:`CameraPath` giving the camera at each frame drawn (a camera
        that follows the root); ``None`` frames the whole motion (or ``framing``).
    overlay
        One full-width panel with the original as a ghost instead of two halves.
    samples
        MSAA samples; None: :func:`app.render.figure_renderer.auto_samples` (the viewport's rule).
    ctx
        A context to draw in; ``None`` makes a standalone one, released by :meth:`release`.
        Standalone contexts are made current around every use (see :meth:`current`).
    framing
        The frames the default camera and the floor are fitted to (thinned to at most
        :data:`app.render.poses.MAX_FRAMING_SAMPLES`); ``None``: the whole motion.
    character
        The user's character (:func:`app.render.character.load_character`) to draw instead of
        the boxes; ``None``: boxes.
    """

    def __init__(
        self,
        result: EmphasisResult,
        width: int,
        height: int,
        camera: Camera | CameraPath | None = None,
        overlay: bool = False,
        samples: int | None = DEFAULT_SAMPLES,
        ctx: moderngl.Context | None = None,
        framing: Sequence[float] | None = None,
        character: Character | None = None,
    ) -> None:
        self._owns_context = ctx is None
        self.character = character
        self.ctx = create_headless_context() if ctx is None else ctx
        # Standalone contexts have no default framebuffer (moderngl's ``screen`` is None).
        self._standalone = self._owns_context or self.ctx.screen is None
        with self.current():
            self._setup(result, width, height, camera, overlay, samples, framing)

    def _setup(self, result: EmphasisResult, width: int, height: int, camera: Camera | CameraPath | None,
               overlay: bool, samples: int | None, framing: Sequence[float] | None) -> None:
        self.result = result
        self.width, self.height = width, height
        self.overlay = overlay
        self.renderer = FigureRenderer(self.ctx, samples=samples)
        self.renderer.set_skeleton(result.motion.skeleton)
        self.renderer.set_character(self.character)
        points = motion_bounds(result, framing, self.character if self.renderer.mesh_drawn else None)
        self.renderer.set_motion_bounds(points)
        panel_w = width if overlay else width // 2
        self.camera_path: CameraPath | None = None
        if camera is None:
            self.camera = Camera.framing(points, aspect=panel_w / height)
        elif isinstance(camera, Camera):
            self.camera = camera
        else:
            self.camera_path = camera
            self.camera = camera(float(framing[0]) if framing is not None and len(framing)
                                 else result.motion.frame_range()[0])
        self.target = Offscreen(self.ctx, width, height)

    def current(self) -> contextlib.AbstractContextManager[object]:
        """Make a standalone context current for a block (and restore the previous one after
        it): inside the studio, Qt makes its own context current whenever it repaints between
        two exported frames, and other standalone contexts come and go. A context attached to
        a window (``moderngl.create_context()``) is kept current by its owner."""
        return self.ctx if self._standalone else contextlib.nullcontext()

    def draw(self, left: Pose, right: Pose, label: str | None) -> None:
        """Render one row into :attr:`target` (read it back with ``target.read()``); the
        context must be current (:meth:`current`)."""
        self.renderer.finish(self.begin_draw(self.target, left, right, label))

    def begin_draw(self, target: Offscreen, left: Pose, right: Pose, label: str | None) -> StartedRow:
        """Begin :meth:`draw` into ``target`` (:meth:`FigureRenderer.start`: the panels are queued,
        ``target`` untouched until ``self.renderer.finish`` of the row returned)."""
        return self.renderer.start(target.framebuffer, self.width, self.height, _given((left, right)),
                                   self.camera, label, self.overlay)

    #: Names drawn in the top-left corner of each panel, after the frame number in the first
    #: (:func:`app.render.methods.frames_source` names the panels of the compared layouts).
    panel_names: tuple[str, ...] = ()
    #: Whether pictures carry their labels (the frame number, the panel names) by default.
    show_labels: bool = True

    def move_camera(self, frame: float) -> None:
        """Put a moving camera (:data:`CameraPath`) where it is at ``frame``."""
        if self.camera_path is not None:
            self.camera = self.camera_path(frame)

    def labels_for(self, frame: float, labels: bool | None) -> str | None:
        """The first panel's label at ``frame``: its number and the panel's name (None: none)."""
        if not (self.show_labels if labels is None else labels):
            return None
        name = self.panel_names[0] if self.panel_names else ""
        return f"{frame_label(frame)}  {name}" if name else frame_label(frame)

    def draw_panel_names(self, fbo: moderngl.Framebuffer, width: int, height: int,
                         names: Sequence[str], labels: bool | None) -> None:
        """Names of the panels after the first (``names[1:]``) in their top-left corners."""
        if not (self.show_labels if labels is None else labels) or self.overlay:
            return
        rects = self.renderer.panel_rects(width, height, False)
        for (x, _y, _w, _h), name in zip(rects[1:], names[1:], strict=False):
            if name:
                self.renderer.draw_label(fbo, width, height, name, x)

    #: Motion trails drawn over every picture (:meth:`set_trails`); None: none.
    _trails: tuple[TrailTracks, TrailOverlay, float] | None = None
    #: The second target :meth:`frames_raw` draws into while the first is read back.
    _spare: Offscreen | None = None

    def figure_poses(self, frames: npt.ArrayLike) -> tuple[Pose, Pose]:
        """The (left, right) poses drawn at ``frames``: unemphasised and the paper's emphasis
        (a subclass draws another method's figure on the right by overriding this); the
        trails follow the same figures."""
        return poses_at(self.result, frames)

    def set_trails(self, settings: TrailSettings) -> None:
        """Draw motion trails over every picture from now on (``settings.enabled``), or stop."""
        with self.current():
            if self._trails is not None:
                self._trails[1].release()
            self._trails = None
            if settings.enabled:
                lo, hi = self.result.motion.frame_range()
                tracks = TrailTracks(self.result.motion.skeleton, self.figure_poses, lo, hi, settings.joints)
                self._trails = (tracks, TrailOverlay(self.ctx), settings.length)

    def draw_trails(self, frame: float, target: Offscreen | None = None) -> None:
        """Draw the trails ending at ``frame`` over ``target`` (default :attr:`target`; after
        :meth:`draw`)."""
        if self._trails is not None:
            tracks, overlay, length = self._trails
            rects = self.renderer.panel_rects(self.width, self.height, self.overlay)
            fbo = (self.target if target is None else target).framebuffer
            overlay.draw(fbo, rects, self.camera, tracks, frame, length, self.overlay)

    def frame(self, frame: float, label: str | None = "") -> ImageArray:
        """The picture at ``frame``; ``label`` defaults to the frame number and the panels'
        names (None: no label)."""
        left, right = self.figure_poses([frame])
        self.move_camera(frame)
        with self.current():
            self.draw(left, right, self.labels_for(frame, None) if label == "" else label)
            if label is not None:
                self.draw_panel_names(self.target.framebuffer, self.width, self.height, self.panel_names,
                                      None)
            self.draw_trails(frame)
            return self.target.read()

    def frames_raw(self, frames: Sequence[float] | npt.ArrayLike,
                   labels: bool | None = None) -> Iterator[bytes]:
        """Yield each frame's RGBA bytes, bottom row first (for encoders that flip themselves).
        ``labels``: draw the frame numbers and panel names (None: :attr:`show_labels`).

        Each picture is read back while the rasteriser draws the next one's panels (two
        targets in turn, :meth:`FigureRenderer.start` queueing the panels before the previous
        target is read): the copy to memory costs the caller's thread its time, not the frame's.
        """
        q = np.asarray(frames, dtype=np.float64).reshape(-1)
        if self._spare is None:
            with self.current():
                self._spare = Offscreen(self.ctx, self.width, self.height)
        targets = (self.target, self._spare)
        pending: Offscreen | None = None  # drawn, not read back yet
        drawn = 0
        for start in range(0, q.size, POSE_BATCH):
            chunk = q[start : start + POSE_BATCH]
            left, right = self.figure_poses(chunk)
            for i, t in enumerate(chunk.tolist()):
                self.move_camera(t)
                target = targets[drawn % 2]
                drawn += 1
                with self.current():
                    row = self.begin_draw(target, pose_frame(left, i), pose_frame(right, i),
                                          self.labels_for(t, labels))
                    raw = pending.read_raw() if pending is not None else None
                    self.renderer.finish(row)
                    self.draw_panel_names(target.framebuffer, self.width, self.height, self.panel_names,
                                          labels)
                    self.draw_trails(t, target)
                    self.renderer.flush()
                pending = target
                if raw is not None:
                    yield raw
        if pending is not None:
            with self.current():
                raw = pending.read_raw()
            yield raw

    def frames(self, frames: Sequence[float] | npt.ArrayLike,
               labels: bool | None = None) -> Iterator[ImageArray]:
        """Yield ``(H, W, 3)`` images of ``frames`` in order, poses computed in batches."""
        for raw in self.frames_raw(frames, labels):
            yield rgb_image(raw, self.width, self.height)

    def release(self) -> None:
        """Free the GL objects (and the context, if this object made it)."""
        with self.current():
            if self._trails is not None:
                self._trails[1].release()
                self._trails = None
            self.target.release()
            if self._spare is not None:
                self._spare.release()
                self._spare = None
            self.renderer.release()
        if self._owns_context:
            self.ctx.release()

    def __enter__(self) -> MotionFrames:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
