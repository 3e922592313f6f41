"""The 3D viewport: the shared renderer (app.render) in a GL window inside the studio.

Left half the unemphasised figure, right half the emphasised one, both seen by
the same orbit camera (or one panel with the original as a ghost, "overlay").
The picture is drawn by :class:`app.render.figure_renderer.FigureRenderer`, the
same code the command line uses headless, so the studio and ``emphasis render``
draw the same picture.

The GL surface is a QOpenGLWindow embedded with ``QWidget.createWindowContainer``
rather than a QOpenGLWidget: a QOpenGLWidget makes Qt compose the whole main
window through OpenGL on every repaint of any widget, which on a CPU rasteriser
makes every slider step and curve edit slow (docs/studio.md). The embedded
window is transparent for input, so the container widget gets the mouse and the
keyboard like any widget and the window's shortcuts keep working.

Mouse: left-drag orbits, middle-drag or Shift+left-drag pans, wheel or
right-drag zooms, double-click or R resets the camera. Keys: Home / End go to the
first / last frame, O toggles the overlay, B the boxes instead of the character. With
"follow the root" on (the default for motion capture) the camera's target moves with the
root over the ground (:mod:`app.render.follow`).

A document opened from a glTF file with a skinned mesh shows that character
(:mod:`app.render.character`, read when the document is replaced); a mesh that cannot be
read is a :attr:`Viewport.message` and the boxes. :meth:`Viewport.set_show_mesh` switches
between the character and the boxes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import moderngl
import numpy as np
import shiboken6
from PySide6.QtCore import QEvent, QObject, QPointF, Qt, QTimer, Signal
from PySide6.QtGui import (
    QExposeEvent,
    QImage,
    QKeyEvent,
    QMouseEvent,
    QResizeEvent,
    QSurfaceFormat,
    QWheelEvent,
)
from PySide6.QtOpenGL import QOpenGLWindow
from PySide6.QtWidgets import QApplication, QVBoxLayout, QWidget

from app.render.camera import Camera
from app.render.character import Character, CharacterLoad, has_character_file, load_character
from app.render.figure_renderer import FigureRenderer, StartedRow
from app.render.follow import RootFollower
from app.render.headless import frame_label
from app.render.poses import framing_poses, motion_points, poses_at
from app.render.trails import TrailOverlay, TrailSettings, TrailTracks
from app.studio.document import Document
from app.studio.panels.caf_view import CafView
from app.studio.panels.transport import Playhead
from app.studio.viewport.onion import OnionSettings, update_onion
from app.studio.viewport.pose_prefetch import PosePrefetch
from engine.errors import SettingsError
from engine.method.emphasis import EmphasisResult
from engine.model.skeleton import Pose

#: Degrees of orbit per pixel of mouse movement.
ORBIT_DEGREES_PER_PIXEL = 0.4
#: Zoom factor per wheel notch (120 units).
ZOOM_PER_NOTCH = 1.15


def gl_format() -> QSurfaceFormat:
    """The GL surface the renderer needs: OpenGL 3.3 core, 8 bits per colour, depth buffer.

    The colour sizes are asked for explicitly: left unset, Qt's EGL integration may
    pick a 16-bit (RGB565) configuration, which bands the shading and makes every
    copy from the renderer's RGBA8 buffers a conversion.
    """
    fmt = QSurfaceFormat()
    fmt.setVersion(3, 3)
    fmt.setProfile(QSurfaceFormat.OpenGLContextProfile.CoreProfile)
    fmt.setRedBufferSize(8)
    fmt.setGreenBufferSize(8)
    fmt.setBlueBufferSize(8)
    fmt.setDepthBufferSize(24)
    return fmt


def attach_moderngl() -> moderngl.Context:
    """A new moderngl context wrapping the GL context Qt made current (call inside initializeGL).

    ``moderngl.create_context()`` only builds a fresh wrapper the first time in a process
    (later calls return that first one, or probe for a GLX context, which Qt's EGL
    integration does not have); every viewport needs its own, so this initialises one
    with moderngl's default loader (EGL first, then GLX) each time.
    """
    moderngl.init_context()
    return moderngl.get_context()


def _same_key(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    """Frame keys are equal: the same result object, equal frame, camera, size and overlay."""
    return a[0] is b[0] and a[1:] == b[1:]


#: The pause before each turn of a new document's opening (:meth:`Viewport._on_replaced`), in
#: milliseconds: a timer, not a zero-time call, so the paints and input waiting run between.
OPENING_PAUSE_MS = 1


#: Input that finishes a document's opening before it is delivered (:meth:`Viewport.finish_opening`).
OPENING_INPUT = frozenset({
    QEvent.Type.MouseButtonPress, QEvent.Type.MouseButtonDblClick, QEvent.Type.Wheel,
    QEvent.Type.KeyPress, QEvent.Type.ShortcutOverride, QEvent.Type.ContextMenu,
    QEvent.Type.TabletPress, QEvent.Type.TouchBegin,
})


class _OpeningInput(QObject):
    """The application's event filter while a document opens in the viewport."""

    def __init__(self, owner: Viewport) -> None:
        super().__init__(owner)
        self.owner = owner

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        if event.type() in OPENING_INPUT:
            self.owner.finish_opening()
        return False


class _GLWindow(QOpenGLWindow):
    """The GL surface; drawing and input belong to the :class:`Viewport` around it."""

    def __init__(self, owner: Viewport) -> None:
        super().__init__()
        self.owner = owner
        self.setFormat(gl_format())
        # Input passes through to the container widget (see the module docstring).
        self.setFlag(Qt.WindowType.WindowTransparentForInput, True)

    def initializeGL(self) -> None:  # noqa: N802 (Qt override)
        self.owner.initialize_gl()

    def paintGL(self) -> None:  # noqa: N802 (Qt override)
        self.owner.paintGL()

    def exposeEvent(self, event: QExposeEvent) -> None:  # noqa: N802 (Qt override)
        self.owner.forget_started_frame()  # the window's buffers may be new
        super().exposeEvent(event)

    def resizeGL(self, w: int, h: int) -> None:  # noqa: N802 (Qt override)
        self.owner.forget_started_frame()
        # Shrinking exposes nothing new, so no expose event repaints the window: ask for it
        # (the picture's framing depends on the size).
        self.update()


class Viewport(QWidget):
    """Both figures at the playhead's frame; see the module docstring for the controls.

    ``gl_window`` is the embedded GL window; :meth:`grab_pixels` / :meth:`grabFramebuffer`
    render a frame and read it back.
    """

    #: Emitted after every repaint, with the time paintGL took (seconds), for the status bar/bench.
    painted = Signal(float)
    #: A GL problem the user should see (the widget then stays blank).
    gl_error = Signal(str)
    #: The overlay option changed (from the O key or the View menu).
    overlay_changed = Signal(bool)
    #: The onion skin was switched on or off (app.studio.viewport.onion; View > Onion skin).
    onion_changed = Signal(bool)
    #: Motion trails were switched on or off.
    trails_changed = Signal(bool)
    #: The follow-the-root option changed (View menu, or a new document).
    follow_changed = Signal(bool)
    #: The third figure (Cartoon Animation Filter) was shown or hidden (C or the View menu).
    caf_changed = Signal(bool)
    #: The character is drawn (True) or the boxes (False): B, or the View menu.
    mesh_changed = Signal(bool)
    #: Whether the open document has a character to draw (a new document was opened).
    character_changed = Signal(bool)
    #: A line for the status bar (what reading the character found).
    message = Signal(str)

    def __init__(self, document: Document, playhead: Playhead, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setFocusPolicy(Qt.FocusPolicy.StrongFocus)
        self.setMinimumSize(200, 120)
        self.gl_window = _GLWindow(self)
        self.container = QWidget.createWindowContainer(self.gl_window, self)
        self.container.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.container.setAttribute(Qt.WidgetAttribute.WA_TransparentForMouseEvents, True)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.container)
        self.document = document
        self.playhead = playhead
        self.overlay = False
        #: Onion skin: frames before and after drawn faintly (0: off; app.studio.viewport.onion).
        self.onion = 0
        #: How many onion-skin figures when it is on, and how far apart (View > Onion skin settings).
        self.onion_settings = OnionSettings()
        #: Show original | paper | CAF (app.studio.panels.caf_view) instead of the two figures.
        self.caf_shown = False
        self.caf_view = CafView()
        #: Motion trails over the two figures (app.render.trails; View > Motion trails).
        self.trails = TrailSettings()
        self._trail_overlay: TrailOverlay | None = None
        #: Text after the frame number on the viewport (lesson mode names the effects there).
        self.label_suffix = ""
        #: The camera follows the root (on by default for motion capture); while it does,
        #: ``_camera`` is relative to the root's path (see app.render.follow).
        self.follow_root = document.motion.capture is not None
        self.follower = RootFollower()
        #: The open document's character (glTF with a skinned mesh) and what reading it noted.
        self.character_load = CharacterLoad(None, ())
        #: Draw the character where there is one (else, and when off, the boxes).
        self.show_mesh = True
        self._bounds_dirty = True
        #: A document just opened: its first frame is made over the next event-loop turns
        #: (:meth:`_on_replaced`), the picture the old one's until then.
        self._opening = False
        self._opening_id = 0
        self._opening_steps: list[Callable[[], None]] = []
        self._opening_input = _OpeningInput(self)
        #: What the kept motion points were computed for (:meth:`_points_key`), when an
        #: opening's turn computed them ahead of the bounds.
        self._points_for: tuple[tuple[object, ...], np.ndarray] | None = None
        if has_character_file(document.path):
            self.character_load = load_character(document.path, document.motion)
        self.ctx: moderngl.Context | None = None
        self.renderer: FigureRenderer | None = None
        self._camera: Camera | None = None
        self._camera_is_default = True
        self._skeleton_dirty = True
        self._bounds_points: np.ndarray | None = None
        self._last_mouse: QPointF | None = None
        self.paint_count = 0
        self._has_depth = False
        #: A frame begun by update() and not yet finished by paintGL: (its key, the row).
        self._started: tuple[tuple[object, ...], StartedRow] | None = None
        #: Poses while playing come from batches of frames (app.studio.viewport.pose_prefetch).
        self.prefetch = PosePrefetch()
        self.error: str | None = None
        from app.studio.viewport.picking import BonePicker

        self.picker = BonePicker(self)  # a click on a figure selects its object
        self._press_at: QPointF | None = None
        document.changed.connect(self.update)
        document.replaced.connect(self._on_replaced)
        playhead.frame_changed.connect(self._on_frame)

    def _on_frame(self, _frame: float) -> None:
        self.update()

    def update(self) -> None:  # type: ignore[override]
        """Schedule a repaint of the GL window (coalesced by Qt) and start drawing it now.

        The drawing that needs nothing back from the GL is queued at once
        (:meth:`FigureRenderer.start`), so a CPU rasteriser works on it while the rest of
        the studio repaints; the repaint then finishes it. When a started frame is still
        waiting for its repaint, nothing more is started (the repaint draws the latest
        state in full if that one is stale).
        """
        if self._opening:
            return  # the opening's last turn asks for the repaint (_end_opening)
        if self._started is None and not self.caf_shown:
            self._start_frame()
        self.gl_window.update()

    def forget_started_frame(self) -> None:
        """Drop a frame begun by :meth:`update` (the next paint draws in full)."""
        self._started = None

    def _frame_key(self, result: EmphasisResult) -> tuple[object, ...]:
        """What the picture depends on (beside the renderer's scene)."""
        return (result, self.playhead.frame, self.camera(), self._pixel_size(), self.overlay, self.onion,
                self.onion_settings, self.show_mesh)

    def _start_frame(self) -> None:
        if self.renderer is None or self.ctx is None or not self.gl_window.isExposed():
            return
        self.makeCurrent()
        try:
            self._started = self._start(self.document.result())
        finally:
            self.doneCurrent()

    @property
    def character(self) -> Character | None:
        """The open document's character (None: boxes only)."""
        return self.character_load.character

    def mesh_shown(self) -> bool:
        """Whether the character is drawn now (there is one and the boxes are not asked for)."""
        return self.show_mesh and self.character is not None

    def set_show_mesh(self, shown: bool) -> None:
        """Draw the character (True, where the document has one) or the boxes (False)."""
        if shown != self.show_mesh:
            self.show_mesh = shown
            self._bounds_dirty = True
            self._started = None
            if self._camera_is_default:
                self._camera = None  # the mesh is framed, not the boxes
            self.mesh_changed.emit(shown)
            self.update()

    def _sync_skeleton(self, result: EmphasisResult, bounds: bool = True) -> None:
        """Give the renderer ``result``'s skeleton, the character and (``bounds``) the motion
        bounds when they changed."""
        renderer = self.renderer
        assert renderer is not None
        if self._skeleton_dirty or renderer.skeleton is not result.motion.skeleton:
            renderer.set_skeleton(result.motion.skeleton)
            self._skeleton_dirty = False
            self._bounds_dirty = True
        if renderer.character is not self.character:
            renderer.set_character(self.character)
            self._bounds_dirty = True
        if renderer.show_mesh != self.show_mesh:
            renderer.show_mesh = self.show_mesh
            self._bounds_dirty = True
        if self._bounds_dirty and bounds:
            kept, self._points_for = self._points_for, None
            key = self._points_key(result)
            same = kept is not None and all(a is b for a, b in zip(kept[0], key, strict=True))
            self._bounds_points = kept[1] if same and kept is not None else None
            renderer.set_motion_bounds(self._motion_points())
            self._bounds_dirty = False

    def _points_key(self, result: EmphasisResult) -> tuple[object, ...]:
        """What :meth:`_motion_points` depends on (compared by identity)."""
        renderer = self.renderer
        assert renderer is not None
        return (result, renderer.skeleton, renderer.character, renderer.show_mesh)

    def _open_points(self) -> None:
        """The opening's box corners over the motion (the floor's and the camera's points),
        for the scene the renderer has now."""
        result = self.document.result()
        self._bounds_points = None
        self._motion_points()
        points = self._bounds_points
        self._points_for = None if points is None else (self._points_key(result), points)

    def _start(self, result: EmphasisResult) -> tuple[tuple[object, ...], StartedRow]:
        """Begin the frame for ``result`` into the window (context current); its key and row."""
        assert self.renderer is not None and self.ctx is not None
        self._sync_skeleton(result)
        key = self._frame_key(result)  # after the scene: the default camera frames its boxes
        width, height = self._pixel_size()
        frame = self.playhead.frame
        fbo = self.ctx.detect_framebuffer(self.defaultFramebufferObject())
        # The poses are computed while the rasteriser clears the window and draws the floor.
        playing = self.playhead.is_playing()

        def poses() -> tuple[Pose, Pose]:
            return self.prefetch.poses(result, frame, playing, self.playhead.span()[1])

        if self.onion or self.renderer.onion_shown:
            step = self.onion_settings.step(result.motion.fps)
            update_onion(self.renderer, result, frame, self.onion, step)
        label = frame_label(frame) + self.label_suffix
        row = self.renderer.start(fbo, width, height, poses, self.camera(), label, self.overlay,
                                  target_depth=self._has_depth)
        return key, row

    # -- camera -------------------------------------------------------------------------
    def camera(self) -> Camera:
        """The current camera (the framing of the whole motion until the user moves it)."""
        if self._camera is None:
            self._camera = self.default_camera()
            self._camera_is_default = True
        if self.follow_root:
            return self.follower.follow(self._camera, self.document.result(), self.playhead.frame)
        return self._camera

    def camera_is_default(self) -> bool:
        """Whether the camera is still the default framing (nobody moved it since the last reset)."""
        return self._camera_is_default

    def set_camera(self, camera: Camera) -> None:
        """Use ``camera`` (the user moved it: it stays until reset or a new document;
        while following the root, it keeps following from there)."""
        if self.follow_root:
            camera = self.follower.unfollow(camera, self.document.result(), self.playhead.frame)
        self._camera = camera
        self._camera_is_default = False
        self.update()

    def default_camera(self) -> Camera:
        """The camera that frames both figures over the whole motion at this widget's aspect
        (following the root: that frames the figure as seen from its moving root)."""
        if self.follow_root:
            return self.follower.framing(self.document.result(), self._panel_aspect())
        points = self._motion_points()
        return Camera.framing(points, aspect=self._panel_aspect())

    def set_follow_root(self, follow: bool) -> None:
        """Let the camera's target follow the root (True) or stay (False). A camera the
        user moved keeps its view at the current frame; the default one re-frames."""
        if follow == self.follow_root:
            return
        current = None if self._camera_is_default or self._camera is None else self.camera()
        self.follow_root = follow
        if current is None:
            self._camera = None
        else:
            self._camera = current
            if follow:
                self._camera = self.follower.unfollow(current, self.document.result(), self.playhead.frame)
        self.follow_changed.emit(follow)
        self.update()

    def reset_camera(self) -> None:
        """Back to the framing of the whole motion."""
        self._camera = None
        self._camera_is_default = True
        self.update()

    def resizeEvent(self, event: QResizeEvent) -> None:  # noqa: N802 (Qt override)
        if self._camera_is_default:
            self._camera = None  # the framing depends on the panel's aspect
        super().resizeEvent(event)

    def set_onion_settings(self, onion: OnionSettings) -> None:
        """Show ``onion.count`` figures each side, ``onion.spacing`` apart, while the onion skin is on."""
        if onion != self.onion_settings:
            self.onion_settings = onion
            self._started = None
            if self.onion:
                self.onion = onion.count
            self.update()

    def set_onion(self, on: bool) -> None:
        """Onion skin on (:attr:`onion_settings`' figures each side) or off."""
        count = self.onion_settings.count if on else 0
        if count != self.onion:
            self.onion = count
            self._started = None
            self.onion_changed.emit(bool(count))
            self.update()

    def set_overlay(self, overlay: bool) -> None:
        """Draw one panel with the original as a ghost (True) or the two halves (False)."""
        if overlay != self.overlay:
            self.overlay = overlay
            if self._camera_is_default:
                self._camera = None  # re-frame for the new panel shape
            self.overlay_changed.emit(overlay)
            self.update()

    def set_caf_shown(self, shown: bool) -> None:
        """Show the Cartoon Animation Filter's figure as a third panel (True) or not."""
        if shown != self.caf_shown:
            self.caf_shown = shown
            self._started = None
            if self._camera_is_default:
                self._camera = None  # re-frame for the new panel shape
            self.caf_changed.emit(shown)
            self.update()

    def _panel_aspect(self) -> float:
        w, h = max(self.width(), 2), max(self.height(), 1)
        if self.caf_shown:
            return w / 3.0 / h
        return (w if self.overlay else w / 2.0) / h

    def _motion_points(self) -> np.ndarray:
        """Every box corner of both figures over the motion (joints and segment ends
        before the renderer knows the skeleton): what the camera frames."""
        if self._bounds_points is not None:
            return self._bounds_points
        result = self.document.result()
        renderer = self.renderer
        if (renderer is None or renderer.skeleton is not result.motion.skeleton
                or renderer.character is not self.character or renderer.show_mesh != self.show_mesh):
            return motion_points(result)
        left, right = framing_poses(result)  # a worker prepared them for an opened file
        self._bounds_points = renderer.bounds_points(left, right)
        return self._bounds_points

    def _load_character(self) -> None:
        """Read the character of a document opened from a glTF file (never fails: a mesh
        that cannot be read is a message, and the boxes)."""
        had = self.character is not None
        path = self.document.path
        motion = self.document.motion
        self.character_load = (load_character(path, motion) if has_character_file(path)
                               else CharacterLoad(None, ()))
        if has_character_file(path):
            self.message.emit(self.character_load.summary())
        if had or self.character is not None:
            self.character_changed.emit(self.character is not None)

    def _on_replaced(self) -> None:
        self._load_character()
        self._skeleton_dirty = True
        self._bounds_points = None
        self._camera = None
        self._camera_is_default = True
        self.follower.forget()
        follow = self.document.motion.capture is not None
        if follow != self.follow_root:
            self.follow_root = follow
            self.follow_changed.emit(follow)
        # The new document's scene (skeleton), the box corners over its motion, its floor,
        # its camera and its first frame each in an event-loop turn of its own, after the
        # other views' (each a few to tens of ms on a six-minute take): the window repaints
        # between them. A paint that comes first draws it all (paintGL); until then the
        # picture is the old document's, whole. Input that comes first (a click, a key, the
        # wheel, anywhere in the application) finishes the opening before it is delivered,
        # so it acts on the new document's view.
        self._opening_id += 1
        self._opening = True
        self._opening_steps = [
            lambda: self._sync_skeleton(self.document.result(), bounds=False),
            self._open_points,
            lambda: self._sync_skeleton(self.document.result()),
        ]
        app = QApplication.instance()
        if app is not None:
            app.installEventFilter(self._opening_input)
        self._next_opening_turn(self._opening_id)

    def _next_opening_turn(self, opening: int) -> None:
        QTimer.singleShot(OPENING_PAUSE_MS, self, lambda: self._opening_turn(opening))

    def _opening_turn(self, opening: int) -> None:
        """One turn of the opening ``opening`` (a later opening's turns are its own)."""
        if not self._opening or opening != self._opening_id:
            return
        if self._opening_steps:
            step = self._opening_steps.pop(0)
            if self._gl_ready():
                self.makeCurrent()
                try:
                    step()
                finally:
                    self.doneCurrent()
            self._next_opening_turn(opening)
            return
        self._end_opening()

    def _gl_ready(self) -> bool:
        return self.renderer is not None and self.ctx is not None and self.gl_window.isExposed()

    def opening(self) -> bool:
        """Whether a document's opening is under way (its first frame not yet drawn whole)."""
        return self._opening

    def finish_opening(self) -> None:
        """Make the rest of a document's opening now (input arrived, or a caller needs the
        new document's view at once); nothing when none is under way."""
        if not self._opening:
            return
        steps, self._opening_steps = self._opening_steps, []
        if steps and self._gl_ready():
            self.makeCurrent()
            try:
                for step in steps:
                    step()
            finally:
                self.doneCurrent()
        self._end_opening()

    def _end_opening(self) -> None:
        if self.renderer is not None:
            self.camera()  # the default framing, kept
        self._stop_opening()
        self.update()

    def _stop_opening(self) -> None:
        self._opening = False
        self._opening_steps = []
        app = QApplication.instance()
        if app is not None:
            app.removeEventFilter(self._opening_input)

    # -- GL -----------------------------------------------------------------------------
    def makeCurrent(self) -> None:  # noqa: N802 (QOpenGLWidget's name, kept for callers)
        self.gl_window.makeCurrent()

    def doneCurrent(self) -> None:  # noqa: N802
        self.gl_window.doneCurrent()

    def defaultFramebufferObject(self) -> int:  # noqa: N802
        return int(self.gl_window.defaultFramebufferObject())

    def grab_pixels(self) -> np.ndarray:
        """Render the current frame and read it back: ``(H, W, 3)`` uint8, top row first.

        Empty ``(0, 0, 3)`` when the GL window is not shown or has no GL.
        """
        if not self.gl_window.isExposed() or not self.gl_window.isValid():
            return np.zeros((0, 0, 3), dtype=np.uint8)
        self.makeCurrent()
        try:
            self.paintGL()
            if self.ctx is None:
                return np.zeros((0, 0, 3), dtype=np.uint8)
            width, height = self._pixel_size()
            fbo = self.ctx.detect_framebuffer(self.defaultFramebufferObject())
            raw = fbo.read(viewport=(0, 0, width, height), components=3, alignment=1)
        finally:
            self.doneCurrent()
        return np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()

    def grabFramebuffer(self) -> QImage:  # noqa: N802 (QOpenGLWidget's name)
        """The current frame as an RGB888 QImage (see :meth:`grab_pixels`)."""
        pixels = np.ascontiguousarray(self.grab_pixels())
        height, width = pixels.shape[:2]
        return QImage(pixels.tobytes(), width, height, 3 * width, QImage.Format.Format_RGB888).copy()

    def _pixel_size(self) -> tuple[int, int]:
        ratio = self.gl_window.devicePixelRatio()
        return (max(2, round(self.gl_window.width() * ratio)), max(1, round(self.gl_window.height() * ratio)))

    def initialize_gl(self) -> None:
        try:
            self.ctx = attach_moderngl()
            self.renderer = FigureRenderer(self.ctx)
            self.renderer.keep_left_half = True  # an edit of the emphasis only does not redraw the original
        except Exception as exc:  # GL drivers fail in many ways; show it instead of crashing
            self.error = f"OpenGL is not available for the viewport: {exc}"
            self.ctx = None
            self.renderer = None
            self.gl_error.emit(self.error)
            return
        self._skeleton_dirty = True
        # The renderer draws straight into the window when its surface has a depth buffer.
        self._has_depth = self.gl_window.format().depthBufferSize() > 0
        context = self.gl_window.context()
        if context is not None:
            context.aboutToBeDestroyed.connect(self._release_gl)

    def _release_gl(self) -> None:
        """Free the renderer's GL objects while its context still exists."""
        renderer, self.renderer, self.ctx = self.renderer, None, None
        self._started = None
        if renderer is None or not shiboken6.isValid(self.gl_window):
            return  # the window is already gone; its context takes the objects with it
        self.gl_window.makeCurrent()
        self.caf_view.release()
        if self._trail_overlay is not None:
            self._trail_overlay.release()
            self._trail_overlay = None
        renderer.release()
        self.gl_window.doneCurrent()

    def paintGL(self) -> None:  # noqa: N802 (Qt override)
        start = time.perf_counter()
        if self._opening:
            self._stop_opening()  # drawn in full below
        started, self._started = self._started, None
        if self.renderer is None or self.ctx is None:
            return
        result = self.document.result()
        if self.caf_shown:
            self._paint_compared(result)
            started = None
        elif (started is None or self._skeleton_dirty or self.renderer.skeleton is not result.motion.skeleton
                or not _same_key(started[0], self._frame_key(result))):
            started = self._start(result)
        if started is not None:
            self.renderer.finish(started[1])
            if self.trails.enabled:
                self._paint_trails(result, started[1])
        self.paint_count += 1
        self.playhead.frame_shown(self.playhead.frame)  # the frame drawn (its key matched it)
        self.painted.emit(time.perf_counter() - start)

    def set_label_suffix(self, text: str) -> None:
        """Show ``text`` after the frame number in the viewport's corner ("" for none)."""
        if text != self.label_suffix:
            self.label_suffix = text
            self._started = None
            self.update()

    def set_trails(self, settings: TrailSettings) -> None:
        """Draw motion trails (``settings.enabled``) of ``settings.joints`` (None: the end effectors)."""
        if settings != self.trails:
            self.trails = settings
            self._started = None
            self.trails_changed.emit(settings.enabled)
            self.update()

    def _paint_trails(self, result: EmphasisResult, row: StartedRow) -> None:
        """The trails over the finished row (context current): only the trail's own frames are
        posed, so their cost does not grow with the motion."""
        assert self.ctx is not None
        lo, _ = result.motion.frame_range()
        frame = self.playhead.frame
        try:
            tracks = TrailTracks(result.motion.skeleton, lambda f: poses_at(result, f),
                                 max(lo, frame - self.trails.length), frame, self.trails.joints)
        except SettingsError:  # a chosen object the motion no longer has: the end effectors
            tracks = TrailTracks(result.motion.skeleton, lambda f: poses_at(result, f),
                                 max(lo, frame - self.trails.length), frame)
        if self._trail_overlay is None:
            self._trail_overlay = TrailOverlay(self.ctx)
        self._trail_overlay.draw(row.fbo, row.rects, row.camera, tracks, frame, self.trails.length,
                                 row.overlay)

    def _paint_compared(self, result: EmphasisResult) -> None:
        """The three-figure frame (app.studio.panels.caf_view); the context is current."""
        assert self.renderer is not None and self.ctx is not None
        self._sync_skeleton(result)
        width, height = self._pixel_size()
        fbo = self.ctx.detect_framebuffer(self.defaultFramebufferObject())
        frame = self.playhead.frame
        self.caf_view.paint(self.renderer, fbo, width, height, result, frame, self.camera(),
                            frame_label(frame))

    # -- input --------------------------------------------------------------------------
    def mousePressEvent(self, event: QMouseEvent) -> None:  # noqa: N802 (Qt override)
        self._last_mouse = event.position()
        self._press_at = event.position() if event.button() == Qt.MouseButton.LeftButton else None
        self.setFocus()
        event.accept()

    def mouseMoveEvent(self, event: QMouseEvent) -> None:  # noqa: N802 (Qt override)
        if self._last_mouse is None:
            return
        pos = event.position()
        dx, dy = pos.x() - self._last_mouse.x(), pos.y() - self._last_mouse.y()
        self._last_mouse = pos
        buttons = event.buttons()
        shift = bool(event.modifiers() & Qt.KeyboardModifier.ShiftModifier)
        camera = self.camera()
        if buttons & Qt.MouseButton.MiddleButton or (buttons & Qt.MouseButton.LeftButton and shift):
            height = max(self.height(), 1)
            camera = camera.panned(-dx / height, dy / height)
        elif buttons & Qt.MouseButton.LeftButton:
            camera = camera.orbited(-dx * ORBIT_DEGREES_PER_PIXEL, dy * ORBIT_DEGREES_PER_PIXEL)
        elif buttons & Qt.MouseButton.RightButton:
            camera = camera.zoomed(math.exp(-dy * 0.01))
        else:
            return
        self.set_camera(camera)
        event.accept()

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:  # noqa: N802 (Qt override)
        self._last_mouse = None
        press, self._press_at = self._press_at, None
        if press is not None and event.button() == Qt.MouseButton.LeftButton:
            from app.studio.viewport.picking import CLICK_PIXELS

            if (event.position() - press).manhattanLength() <= CLICK_PIXELS:  # a click, not an orbit
                shift = bool(event.modifiers() & Qt.KeyboardModifier.ShiftModifier)
                self.picker.click(event.position(), shift)
        event.accept()

    def mouseDoubleClickEvent(self, event: QMouseEvent) -> None:  # noqa: N802 (Qt override)
        self.reset_camera()
        event.accept()

    def wheelEvent(self, event: QWheelEvent) -> None:  # noqa: N802 (Qt override)
        notches = event.angleDelta().y() / 120.0
        if notches:
            self.set_camera(self.camera().zoomed(ZOOM_PER_NOTCH ** notches))
        event.accept()

    def keyPressEvent(self, event: QKeyEvent) -> None:  # noqa: N802 (Qt override)
        key = event.key()
        if key == Qt.Key.Key_Home:
            self.playhead.go_to(self.playhead.first)
        elif key == Qt.Key.Key_End:
            self.playhead.go_to(self.playhead.last)
        elif key == Qt.Key.Key_R:
            self.reset_camera()
        elif key == Qt.Key.Key_O:
            self.set_overlay(not self.overlay)
        elif key == Qt.Key.Key_C:
            self.set_caf_shown(not self.caf_shown)
        elif key == Qt.Key.Key_B and self.character is not None:
            self.set_show_mesh(not self.show_mesh)
        else:
            super().keyPressEvent(event)
            return
        event.accept()
