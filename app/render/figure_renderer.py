"""Draw the unemphasised and the emphasised figure side by side (or overlaid) with moderngl.

One :class:`FigureRenderer` serves the studio's viewport (the default framebuffer
of its GL window) and the command line (a standalone EGL context), so both show
the same picture.

How a frame is drawn
--------------------
Two panels side by side: left unemphasised, right emphasised. Then the frame label is
drawn in the target's top-left corner from a Pillow text texture.

- Stills and videos (multisampled, or a target without a depth buffer): each panel into
  its own offscreen framebuffer at its lower-left corner, resolved to a texture and copied
  texel for texel into its half. Both are rasterised at the same position, so the halves
  are bit-identical wherever no emphasis acts.
- Into a target with its own depth buffer and no multisampling (the studio's window):
  straight into the target. One clear, the floor drawn in the left half and copied to the
  right one, then each figure drawn at its own half with that half's viewport and scissor
  (:meth:`FigureRenderer._use_rect`): no copy of a drawn figure, and nothing converted
  between pixel formats (a window is BGRX where offscreen buffers are RGBA; on a CPU
  rasteriser that conversion costs about as much as drawing a figure). Rasterised at
  different viewport offsets, the figures' halves differ by a level or two at a few
  edge pixels where no emphasis acts (docs/rendering.md, "The two halves"). A
  framebuffer object of even width gets its floor as copies of the left panel's cached
  background instead (:meth:`FigureRenderer._place_background`): the same pixels.

Per panel two draw calls: the floor grid (lines that fade out) with the panel
frame, and one instanced call for the figure's opaque planar shadow and its boxes.
Geometry (the unit cube, the grid) is uploaded once; per frame only the instance
matrices (64 bytes per object, twice: shadow and box) change.

The user's character (:meth:`FigureRenderer.set_character`, a glTF file's skinned mesh)
is drawn instead of the boxes while :attr:`FigureRenderer.show_mesh` is on: per figure its
vertices are skinned in the vertex stage of ``shaders/mesh.glsl`` (linear blend skinning), drawn
as a shadow pass (from a coarse copy) and a mesh pass per material;
per frame only the joint matrices change (48 bytes per joint and figure, the rows of its
affine matrix, one row of a float texture each).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

import moderngl
import numpy as np
import numpy.typing as npt

from app.render.camera import Camera
from app.render.character import Character, cache_order, detail_for, joint_matrices, skinned_points
from app.render.gl_blit import raw_blitter, raw_flusher
from app.render.half_cache import HalfCache
from app.render.shaders import load_program
from app.render.text import text_image
from engine.model.skeleton import Pose, Skeleton, forward_kinematics

FloatArray = npt.NDArray[np.float64]
Rgb = tuple[float, float, float]

#: Multisample count for stills and videos, and for the viewport on a real GPU (0 or 1
#: turns MSAA off).
DEFAULT_SAMPLES = 4
#: Renderer names (GL_RENDERER) of CPU rasterisers, where 4x MSAA multiplies the frame's
#: cost (docs/rendering.md has the figures): the viewport skips it there.
SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "lavapipe")


def auto_samples(ctx: moderngl.Context) -> int:
    """The viewport's MSAA samples for ``ctx``: none on a CPU rasteriser, else :data:`DEFAULT_SAMPLES`."""
    renderer = str(ctx.info.get("GL_RENDERER", "")).lower()
    return 0 if any(name in renderer for name in SOFTWARE_RENDERERS) else DEFAULT_SAMPLES
#: The panel frame: 4 lines.
_FRAME_VERTICES = 8
#: Segments at most this long are not drawn (objects with no geometry, e.g. BVH end sites).
MIN_SEGMENT_LENGTH = 1e-9
_LABEL_CACHE_SIZE = 128


@dataclass(frozen=True)
class Style:
    """Colours (linear 0..1 RGB) of a calm, light, textbook-like figure."""

    background: Rgb = (0.965, 0.957, 0.937)
    grid: Rgb = (0.55, 0.56, 0.58)
    grid_alpha: float = 0.45
    shadow: Rgb = (0.855, 0.848, 0.83)
    border: Rgb = (0.80, 0.80, 0.79)
    label: tuple[int, int, int] = (40, 42, 48)
    center: Rgb = (0.47, 0.60, 0.76)  # torso, head: muted blue
    left: Rgb = (0.86, 0.56, 0.42)  # the figure's left limbs: terracotta
    right: Rgb = (0.50, 0.70, 0.56)  # the figure's right limbs: sage
    #: The original drawn over the emphasised figure (O): a violet, translucent, so it never
    #: reads as the emphasised figure's own colours (``ghost_mix`` of the tint in its colour).
    ghost_tint: Rgb = (0.55, 0.25, 0.85)
    ghost_mix: float = 0.8
    ghost_alpha: float = 0.42
    #: Onion skin: the frames before the current one tinted warm, those after cool, faint.
    onion_before: Rgb = (0.85, 0.35, 0.25)
    onion_after: Rgb = (0.20, 0.55, 0.85)
    onion_mix: float = 0.7
    onion_alpha: float = 0.22
    #: Towards the key light (world space): above, in front, to the figure's left.
    light: Rgb = (0.45, 0.75, 0.85)
    fill: Rgb = (-0.8, 0.25, 0.35)
    #: Towards the light that casts the floor shadow: nearly overhead, so shadows stay short.
    shadow_light: Rgb = (0.22, 1.0, 0.3)


def _unit(v: Rgb) -> FloatArray:
    a = np.asarray(v, dtype=np.float64)
    return a / np.linalg.norm(a)


@dataclass(frozen=True, eq=False)
class BoxGeometry:
    """The drawable objects of a skeleton: their indices, box frames and colours.

    ``basis`` ``(K, 3, 3)`` has as columns the box's width, length and depth axes in
    the object's frame, scaled by the segment's width, length and depth; a unit cube
    (x, z in [-0.5, 0.5], y in [0, 1]) mapped by it is the object's box.
    """

    indices: npt.NDArray[np.intp]
    basis: FloatArray
    colors: npt.NDArray[np.float32]

    @property
    def count(self) -> int:
        return int(self.indices.size)


def box_geometry(skeleton: Skeleton, style: Style = Style()) -> BoxGeometry:
    """Box frames and colours of every object whose segment has a length.

    Colours follow the side of the body in the rest pose (torso, the figure's left
    (+x), its right), a little lighter and darker in turn down each chain so that
    neighbouring boxes stay apart.
    """
    idx = [i for i, o in enumerate(skeleton.objects) if o.segment.length > MIN_SEGMENT_LENGTH]
    indices = np.asarray(idx, dtype=np.intp)
    basis = np.zeros((indices.size, 3, 3))
    for k, i in enumerate(idx):
        seg = skeleton.objects[i].segment
        b = np.asarray(seg.bone_axis, dtype=np.float64)
        b = b / np.linalg.norm(b)
        # Width along the object's x axis made orthogonal to the bone (z if the bone is x).
        ref = np.array([1.0, 0.0, 0.0]) if abs(b[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
        w = ref - b * (ref @ b)
        w = w / np.linalg.norm(w)
        d = np.cross(w, b)  # (w, b, d) right-handed like (x, y, z)
        basis[k] = np.column_stack([w * seg.width, b * seg.length, d * seg.depth])
    rest = forward_kinematics(skeleton, np.zeros((1, len(skeleton), 3)))
    mid = (rest.joint[0] + rest.far_end[0]) / 2.0
    lo = np.minimum(rest.joint[0].min(axis=0), rest.far_end[0].min(axis=0))
    hi = np.maximum(rest.joint[0].max(axis=0), rest.far_end[0].max(axis=0))
    threshold = 0.02 * max(float(np.max(hi - lo)), 1e-9)
    root_x = float(rest.joint[0, 0, 0])
    depth = np.zeros(len(skeleton), dtype=int)
    for i, p in enumerate(skeleton.parent_index):
        depth[i] = 0 if p < 0 else depth[p] + 1
    colors = np.zeros((indices.size, 3), dtype=np.float32)
    for k, i in enumerate(idx):
        side = mid[i, 0] - root_x
        base = style.left if side > threshold else style.right if side < -threshold else style.center
        shade = 1.0 if depth[i] % 2 == 0 else 0.86
        colors[k] = np.clip(np.asarray(base) * shade, 0.0, 1.0)
    return BoxGeometry(indices, basis, colors)


def instance_matrices(geometry: BoxGeometry, pose: Pose) -> FloatArray:
    """``(F, K, 4, 4)`` world matrices of every drawable box at every frame of ``pose``:
    the box frame turned by the object's world rotation, scaled by its size about its joint
    (along the bone by ``pose.size``, across it by ``pose.cross`` when given)."""
    rot = pose.rotation[:, geometry.indices]
    size = pose.size[:, geometry.indices]
    out = np.zeros((*rot.shape[:2], 4, 4))
    if pose.cross is None:
        out[..., :3, :3] = rot @ geometry.basis * size[..., None, None]
    else:
        # The basis columns are the box's width, length and depth axes.
        cross = pose.cross[:, geometry.indices]
        scale = np.stack([cross, size, cross], axis=-1)[..., None, :]
        out[..., :3, :3] = rot @ (geometry.basis * scale)
    out[..., :3, 3] = pose.joint[:, geometry.indices]
    out[..., 3, 3] = 1.0
    return out


_CUBE_CORNERS = np.array(
    [[x, y, z, 1.0] for x in (-0.5, 0.5) for y in (0.0, 1.0) for z in (-0.5, 0.5)]
)


def box_corners(geometry: BoxGeometry, pose: Pose) -> FloatArray:
    """``(F * K * 8, 3)`` world corners of every box at every frame of ``pose``."""
    m = instance_matrices(geometry, pose)
    corners: FloatArray = np.einsum("fkij,cj->fkci", m, _CUBE_CORNERS)
    return corners[..., :3].reshape(-1, 3)


def _nice_step(value: float) -> float:
    """1, 2 or 5 times a power of ten, the nearest at or below ``value``."""
    if not value > 0.0:
        return 1.0
    power = 10.0 ** math.floor(math.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * power <= value:
            return m * power
    return power


def _cube() -> npt.NDArray[np.float32]:
    """36 vertices (position, normal) of the unit box, counter-clockwise from outside."""
    faces = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            v = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v[(axis + 2) % 3] = 1.0
            if sign < 0:
                u, v = v, u
            center = n * 0.5
            quad = [center - u / 2 - v / 2, center + u / 2 - v / 2, center + u / 2 + v / 2,
                    center - u / 2 + v / 2]
            for corner in (0, 1, 2, 0, 2, 3):
                p = quad[corner] + np.array([0.0, 0.5, 0.0])  # y in [0, 1]
                faces.append([*p, *n])
    return np.asarray(faces, dtype=np.float32)


def _uniform(program: moderngl.Program, name: str) -> moderngl.Uniform:
    member = program[name]
    if not isinstance(member, moderngl.Uniform):
        raise TypeError(f"{name!r} is not a uniform of the program")
    return member


def _written(program: moderngl.Program) -> dict[str, object]:
    """What :func:`_set` and :func:`_write` last gave each uniform of ``program`` (kept in the
    program's ``extra``, so it goes with the program)."""
    values = program.extra
    if not isinstance(values, dict):
        values = program.extra = {}
    return values


def _set(program: moderngl.Program, name: str, value: object) -> None:
    """Set uniform ``name`` of ``program``; nothing is sent when it already holds ``value``
    (a frame sets the same tints, rows and colours again and again, and each write costs
    Python and driver time). Every write to the renderer's programs goes through here or
    :func:`_write`, so the record is never stale."""
    values = _written(program)
    if name in values and values[name] == value:
        return
    _uniform(program, name).value = value
    values[name] = value


def _write(program: moderngl.Program, name: str, data: bytes) -> None:
    """Write raw bytes (a matrix, column-major float32) to uniform ``name`` (nothing is sent
    when it already holds ``data``, see :func:`_set`)."""
    values = _written(program)
    if values.get(name) == data:
        return
    _uniform(program, name).write(data)
    values[name] = data


def _single_frame(pose: Pose, which: str) -> None:
    if pose.joint.shape[0] != 1:
        raise ValueError(f"the {which} pose must hold exactly one frame, got {pose.joint.shape[0]}")


class RenderTooLargeError(RuntimeError):
    """A frame too large for the renderer's buffers (the message names the size and the limit)."""


#: The most memory one panel's OpenGL buffers may take (colour texture, multisampled colour
#: and depth for drawing and for the cached background).
MAX_PANEL_BYTES = 2 << 30
#: The largest side when the driver does not say.
MAX_PANEL_SIDE = 16384


def panel_bytes(width: int, height: int, samples: int) -> int:
    """Bytes of one panel's buffers at ``samples`` per pixel (see :class:`Panel`)."""
    s = max(samples, 1)
    draw = 4 * s + 4 * s if s > 1 else 4  # colour (the texture itself at 1 sample) and depth
    return width * height * (4 + draw + 8 * s)


class Panel:
    """The offscreen panel framebuffer (multisampled), its resolve texture, and the cached
    background (clear colour, floor grid, frame) it starts every frame from."""

    def __init__(self, ctx: moderngl.Context, width: int, height: int, samples: int) -> None:
        self.size = (width, height)
        limit = int(ctx.info.get("GL_MAX_RENDERBUFFER_SIZE", MAX_PANEL_SIDE) or MAX_PANEL_SIDE)
        limit = min(limit, int(ctx.info.get("GL_MAX_TEXTURE_SIZE", limit) or limit))
        if max(width, height) > limit:
            raise RenderTooLargeError(f"a {width}x{height} frame is larger than this OpenGL's "
                                      f"{limit}x{limit} pixels; choose a smaller --size")
        # Fewer samples before refusing: the multisampled buffers are most of the memory.
        while samples > 1 and panel_bytes(width, height, samples) > MAX_PANEL_BYTES:
            samples //= 2
        if panel_bytes(width, height, samples) > MAX_PANEL_BYTES:
            raise RenderTooLargeError(
                f"a {width}x{height} frame needs {panel_bytes(width, height, samples) / 2**30:.1f} GiB of "
                f"OpenGL buffers, more than the {MAX_PANEL_BYTES / 2**30:g} GiB the renderer takes; "
                "choose a smaller --size")
        self.samples = samples
        self._owned: list[moderngl.Renderbuffer | moderngl.Framebuffer] = []
        try:
            self.texture = ctx.texture((width, height), 4)
            self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self.resolved = ctx.framebuffer(color_attachments=[self.texture])
            self.draw = self._framebuffer(ctx, self.texture if samples <= 1 else None)
            self.background = self._framebuffer(ctx, None)
        except moderngl.Error as exc:
            raise RenderTooLargeError(f"OpenGL could not make a {width}x{height} frame buffer "
                                      f"({exc}); choose a smaller --size") from None
        #: What the background was drawn for (camera, floor...); None: not drawn yet.
        self.background_key: object = None

    def _framebuffer(self, ctx: moderngl.Context, texture: moderngl.Texture | None) -> moderngl.Framebuffer:
        color: moderngl.Texture | moderngl.Renderbuffer
        if texture is not None:
            color = texture
        else:
            color = ctx.renderbuffer(self.size, 4, samples=self.samples if self.samples > 1 else 0)
            self._owned.append(color)
        depth = ctx.depth_renderbuffer(self.size, samples=self.samples if self.samples > 1 else 0)
        fbo = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self._owned += [depth, fbo]
        return fbo

    def release(self) -> None:
        for obj in reversed(self._owned):
            obj.release()
        self.resolved.release()
        self.texture.release()


@dataclass(frozen=True, eq=False)
class StartedRow:
    """A row :meth:`FigureRenderer.start` began; pass it to :meth:`FigureRenderer.finish`."""

    fbo: moderngl.Framebuffer
    width: int
    height: int
    rects: list[tuple[int, int, int, int]]
    overlay: bool
    view_projection: FloatArray
    camera: Camera
    label: str | None
    in_place: bool


#: The texture unit the joint matrices are bound to (unit 0: the material's texture).
_JOINT_TEXTURE_UNIT = 1
#: Texels of the joint texture a joint takes: the first three rows of its affine matrix.
_JOINT_TEXELS = 3


@dataclass(frozen=True, eq=False)
class _MeshPart:
    """One material of the character on the GPU: its vertex arrays (the full mesh, then each
    coarser copy, all over the same vertices), every buffer it owns, texture, sidedness, base
    colour."""

    vaos: list[moderngl.VertexArray]
    buffers: list[moderngl.Buffer]
    texture: moderngl.Texture
    #: Whether its back faces are drawn too (double-sided and not closed: they may show).
    double_sided: bool
    color: tuple[float, float, float, float]
    #: The same vertex arrays for the shadow's program (none where a coarse copy draws the shadow).
    shadow_vaos: list[moderngl.VertexArray]


#: The character's vertex rows (:attr:`app.render.character.CharacterPart.vertices`): each
#: attribute's name and float count, in order.
_SKINNED_ATTRIBUTES = (("in_position", 3), ("in_normal", 3), ("in_uv", 2), ("in_joints", 4),
                       ("in_weights", 4))


def _skinned_vao(ctx: moderngl.Context, program: moderngl.Program, vbo: moderngl.Buffer,
                 ibo: moderngl.Buffer) -> moderngl.VertexArray:
    """A vertex array of ``vbo``'s character vertex rows for ``program``, skipping the attributes
    the program does not read (the shadow's reads no normal, an untextured one no uv)."""
    layout, names = [], []
    for name, count in _SKINNED_ATTRIBUTES:
        if name in program:
            layout.append(f"{count}f")
            names.append(name)
        else:
            layout.append(f"{count * 4}x")
    return ctx.vertex_array(program, [(vbo, " ".join(layout), *names)], index_buffer=ibo,
                            index_element_size=4)


class FigureRenderer:
    """Draws one row: the unemphasised figure (left half) and the emphasised one (right half).

    The caller owns ``ctx`` and keeps it current while calling any method; call
    :meth:`set_skeleton` (or :meth:`set_motion_bounds` after it, for a floor that fits
    the whole motion) before :meth:`render`. ``samples`` is the MSAA sample count
    wanted for the panels (capped by the context; 0 turns it off; None: :func:`auto_samples`,
    what the studio's viewport uses).
    """

    def __init__(self, ctx: moderngl.Context, samples: int | None = None, style: Style = Style()) -> None:
        self.ctx = ctx
        self.style = style
        wanted = auto_samples(ctx) if samples is None else samples
        self.samples = min(wanted, int(ctx.max_samples)) if wanted > 1 else 0
        self._box = load_program(ctx, "box")
        #: The character's programs (shaders/mesh.glsl): untextured, textured, and the shadow's.
        self._mesh = load_program(ctx, "mesh")
        self._mesh_textured = load_program(ctx, "mesh", defines=("TEXTURED",))
        self._mesh_shadow = load_program(ctx, "mesh", defines=("SHADOW",))
        self._grid = load_program(ctx, "grid")
        self._blit = load_program(ctx, "blit")
        self._cube = ctx.buffer(_cube().tobytes())
        self._unit_square = ctx.buffer(np.array([0, 0, 1, 0, 0, 1, 1, 1], dtype="f4").tobytes())
        self._blit_vao = ctx.vertex_array(self._blit, [(self._unit_square, "2f", "in_position")])
        # The floor: grid line vertices (x, z, 0), then the panel frame's 4 lines (NDC x, y, 1).
        self._floor_buffer: moderngl.Buffer | None = None
        self._floor_vao: moderngl.VertexArray | None = None
        self._grid_vertices = 0
        self._frame_size: tuple[int, int] | None = None
        self._set_floor_lines(np.zeros((0, 2), dtype=np.float32))
        self._instances: list[moderngl.Buffer] = []
        #: Onion skin (:meth:`set_onion`): per figure, draws of many frames' boxes and their tints.
        self._onion: list[list[tuple[moderngl.VertexArray, list[moderngl.Buffer], int, Rgb]]] = []
        #: The box matrices last written to each instance buffer, ``(K, 4, 4)`` (None: not yet).
        self._instance_matrices: list[FloatArray | None] = [None, None]
        self._colors: moderngl.Buffer | None = None
        self._box_vaos: list[moderngl.VertexArray] = []
        self._panels: list[Panel | None] = []
        self._labels: OrderedDict[tuple[str, int], tuple[moderngl.Texture, int, int]] = OrderedDict()
        self.geometry: BoxGeometry | None = None
        self.skeleton: Skeleton | None = None
        #: The character drawn instead of the boxes (:meth:`set_character`), and whether it is.
        self.character: Character | None = None
        self.show_mesh = True
        #: Per material, then the shadow's coarse copy (:class:`_MeshPart`).
        self._mesh_parts: list[_MeshPart] = []
        #: Which copy of the character this frame draws (0 the full mesh, k its detail level k - 1).
        self._detail = 0
        self._white = ctx.texture((1, 1), 4, b"\xff\xff\xff\xff")
        self._joint_texture: moderngl.Texture | None = None
        #: Whether the last of :attr:`_mesh_parts` is the shadow's coarse copy.
        self._shadow_from_proxy = False
        #: Per figure, the joint matrices last written to its row of the joint texture.
        self._joint_matrices: list[FloatArray | None] = [None, None]
        #: Onion skin of the character: per figure, (joint texture row, tint) of each frame.
        self._mesh_onion: list[list[tuple[int, Rgb]]] = []
        #: The faces the character's shadow pass culls: "back" seen from above the floor.
        self._shadow_cull = "back"
        self.floor = 0.0
        self.grid_spacing = 0.25
        self.grid_radius = 3.0
        self._grid_center_xz = (0.0, 0.0)
        light = _unit(style.light)
        _set(self._box, "light_direction", tuple(light))
        _set(self._box, "fill_direction", tuple(_unit(style.fill)))
        _set(self._box, "shadow_color", (*style.shadow, 1.0))
        for program in self._mesh_programs:
            _set(program, "joint_matrices", _JOINT_TEXTURE_UNIT)
        for program in self._mesh_programs[:2]:
            _set(program, "light_direction", tuple(light))
            _set(program, "fill_direction", tuple(_unit(style.fill)))
        _set(self._mesh_textured, "base_texture", 0)
        _set(self._mesh_shadow, "shadow_color", (*style.shadow, 1.0))
        _set(self._grid, "line_color", (*style.grid, style.grid_alpha))
        _set(self._grid, "frame_color", (*style.border, 1.0))
        _set(self._blit, "image", 0)
        self._raw_blit = raw_blitter()
        self._raw_flush = raw_flusher()
        #: The in-place frame's left (unemphasised) half, kept while it does not change (the character only).
        self._half_cache = HalfCache(ctx, self._raw_blit) if self._raw_blit is not None else None
        #: Put that half back instead of drawing it again (:mod:`app.render.half_cache`): the studio's
        #: viewport turns it on; off, every frame is drawn in full (what a frame costs: bench_render).
        self.keep_left_half = False

    # -- scene -------------------------------------------------------------------------

    def set_skeleton(self, skeleton: Skeleton) -> None:
        """Use ``skeleton``'s boxes from now on; the floor goes under its rest pose.

        Call :meth:`set_motion_bounds` afterwards when a motion moves the figure
        below its rest pose (BVH captures whose root height comes from translations).
        """
        self.skeleton = skeleton
        self._release_onion()  # its boxes were the old skeleton's
        if self._half_cache is not None:
            self._half_cache.forget()
        self.geometry = box_geometry(skeleton, self.style)
        for vao in self._box_vaos:
            vao.release()
        for buf in self._instances:
            buf.release()
        if self._colors is not None:
            self._colors.release()
        self._box_vaos, self._instances, self._colors = [], [], None
        if self.geometry.count:
            k = self.geometry.count
            # Every object twice: its shadow, then its box (one draw call, see shaders/box.glsl).
            self._colors = self.ctx.buffer(np.concatenate([self.geometry.colors] * 2).tobytes())
            self._instances = [self.ctx.buffer(reserve=2 * k * 64) for _ in range(2)]
            self._box_vaos = [
                self.ctx.vertex_array(self._box, [
                    (self._cube, "3f 3f", "in_position", "in_normal"),
                    (inst, "16f/i", "in_model"),
                    (self._colors, "3f/i", "in_color"),
                ])
                for inst in self._instances
            ]
        rest = forward_kinematics(skeleton, np.zeros((1, len(skeleton), 3)))
        self.set_motion_bounds(self._corners(rest))

    @property
    def _mesh_programs(self) -> tuple[moderngl.Program, moderngl.Program, moderngl.Program]:
        """The character's programs: untextured, textured, shadow."""
        return (self._mesh, self._mesh_textured, self._mesh_shadow)

    def _set_mesh(self, name: str, value: object) -> None:
        """Set uniform ``name`` of both of the character's shaded programs."""
        _set(self._mesh, name, value)
        _set(self._mesh_textured, name, value)

    @property
    def mesh_drawn(self) -> bool:
        """Whether figures are drawn as the character (set, shown, and of this skeleton)."""
        c = self.character
        return (self.show_mesh and c is not None and self.skeleton is not None
                and (c.skeleton is self.skeleton or c.skeleton.names == self.skeleton.names))

    def set_character(self, character: Character | None) -> None:
        """Draw ``character`` (bound to the skeleton :meth:`set_skeleton` gets) instead of the
        boxes while :attr:`show_mesh` is on; None: boxes only. Call :meth:`set_motion_bounds`
        afterwards: the mesh reaches farther than the boxes."""
        self._release_character()
        self.character = character
        if character is None:
            return
        ctx = self.ctx
        # The materials, then the coarse copy the floor shadow is drawn from (the last entry).
        parts = list(character.parts) + ([character.shadow] if character.shadow is not None else [])
        proxy = character.shadow is not None
        for index, part in enumerate(parts):
            # The full mesh, then its coarser copies (the same vertices, fewer triangles), in an
            # order that skins each vertex about once (cache_order: the same picture).
            coarser = [level.triangles[index] for level in character.levels
                       if index < len(character.parts)]
            perm, indices = cache_order(part.vertices.shape[0], [part.triangles, *coarser])
            vbo = ctx.buffer(np.ascontiguousarray(part.vertices[perm]).tobytes())
            ibos = [ctx.buffer(np.ascontiguousarray(t, dtype=np.uint32).tobytes()) for t in indices]
            is_proxy = proxy and index == len(character.parts)
            program = self._mesh_shadow if is_proxy else self._mesh_textured if part.texture is not None \
                else self._mesh
            vaos = [_skinned_vao(ctx, program, vbo, ibo) for ibo in ibos]
            # Without a coarse copy the shadow is drawn from the parts themselves.
            shadow_vaos = vaos if is_proxy else [] if proxy else [
                _skinned_vao(ctx, self._mesh_shadow, vbo, ibo) for ibo in ibos]
            if part.texture is not None:
                h, w = part.texture.shape[:2]
                texture = ctx.texture((w, h), 4, np.ascontiguousarray(part.texture).tobytes())
                texture.build_mipmaps()
                # The nearest mipmap level, not a blend of two: on a CPU rasteriser trilinear
                # filtering costs about a third of a small figure's frame.
                texture.filter = (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
            else:
                texture = self._white
            # A closed part's back faces are never seen (double-sided or not): culled, as cheap as
            # a single-sided one's (a CPU rasteriser pays for every face it rasterises).
            self._mesh_parts.append(_MeshPart(vaos, [vbo, *ibos], texture, not part.culled,
                                              part.base_color, shadow_vaos))
        self._shadow_from_proxy = character.shadow is not None
        self._joint_rows(2)

    def _joint_rows(self, rows: int) -> moderngl.Texture:
        """The joint texture with at least ``rows`` rows (0, 1: the two figures; then onion frames)."""
        assert self.character is not None
        tex = self._joint_texture
        if tex is None or tex.size[1] < rows:
            if tex is not None:
                tex.release()
            width = _JOINT_TEXELS * self.character.joint_count
            tex = self._joint_texture = self.ctx.texture((width, rows), 4, dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._joint_matrices = [None, None]
        return tex

    def _write_joints(self, row: int, matrices: FloatArray) -> None:
        """Joint matrices ``(J, 4, 4)`` (affine) into ``row`` of the joint texture: a texel per row
        of each, the last row (0 0 0 1) left out."""
        tex = self._joint_rows(row + 1)
        data = np.ascontiguousarray(matrices[:, :_JOINT_TEXELS, :], dtype=np.float32).tobytes()
        tex.write(data, viewport=(0, row, _JOINT_TEXELS * matrices.shape[0], 1))

    def _release_character(self) -> None:
        if self._half_cache is not None:
            self._half_cache.forget()
        for part in self._mesh_parts:
            for vao in {id(v): v for v in [*part.vaos, *part.shadow_vaos]}.values():
                vao.release()
            for buf in part.buffers:
                buf.release()
            if part.texture is not self._white:
                part.texture.release()
        self._mesh_parts = []
        self._detail = 0
        self._shadow_from_proxy = False
        if self._joint_texture is not None:
            self._joint_texture.release()
            self._joint_texture = None
        self._joint_matrices = [None, None]
        self._mesh_onion = []

    def _corners(self, pose: Pose) -> FloatArray:
        assert self.geometry is not None
        if self.mesh_drawn:
            assert self.character is not None
            return skinned_points(self.character, joint_matrices(self.character, pose))
        if self.geometry.count == 0:
            return np.concatenate([pose.joint.reshape(-1, 3), pose.far_end.reshape(-1, 3)])
        return box_corners(self.geometry, pose)

    def bounds_points(self, *poses: Pose) -> FloatArray:
        """Every box corner of ``poses`` (any number of frames each; the character's vertices
        when it is drawn), for
        :meth:`set_motion_bounds` and :meth:`Camera.framing`."""
        return np.concatenate([self._corners(p) for p in poses])

    def set_motion_bounds(self, points: npt.ArrayLike) -> None:
        """Put the floor under the lowest of ``points`` ``(M, 3)`` and size the grid to them."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if pts.size == 0:
            return
        extent = float(np.max(pts.max(axis=0) - pts.min(axis=0)))
        self.floor = float(pts[:, 1].min())
        self.grid_spacing = _nice_step(max(extent, 1e-6) / 6.0)
        self.grid_radius = max(extent, 1e-6) * 1.4
        n = int(math.ceil(self.grid_radius / self.grid_spacing))
        ticks = np.arange(-n, n + 1, dtype=np.float64) * self.grid_spacing
        lim = n * self.grid_spacing
        lines = []
        for t in ticks:
            lines += [[t, -lim], [t, lim], [-lim, t], [lim, t]]
        self._set_floor_lines(np.asarray(lines, dtype=np.float32))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self._grid_center_xz = (float(lo[0] + hi[0]) / 2.0, float(lo[2] + hi[2]) / 2.0)

    def _set_floor_lines(self, grid: npt.NDArray[np.float32]) -> None:
        """Upload the grid's line vertices ``(V, 2)`` with room for the panel frame after them."""
        data = np.zeros((grid.shape[0] + _FRAME_VERTICES, 3), dtype=np.float32)
        data[: grid.shape[0], :2] = grid
        data[grid.shape[0]:, 2] = 1.0
        for obj in (self._floor_vao, self._floor_buffer):
            if obj is not None:
                obj.release()
        self._floor_buffer = self.ctx.buffer(data.tobytes())
        self._floor_vao = self.ctx.vertex_array(
            self._grid, [(self._floor_buffer, "2f 1f", "in_position", "in_frame")])
        self._grid_vertices = grid.shape[0]
        self._frame_size = None

    # -- layout ------------------------------------------------------------------------

    @staticmethod
    def panel_rects(width: int, height: int, overlay: bool = False) -> list[tuple[int, int, int, int]]:
        """The panels' ``(x, y, w, h)`` in the target, y from the bottom (GL convention).

        Side by side each half is ``width // 2`` wide, the right one flush with the right
        edge (an odd width leaves the middle column as background)."""
        if overlay:
            return [(0, 0, width, height)]
        half = width // 2
        return [(0, 0, half, height), (width - half, 0, half, height)]

    @staticmethod
    def label_pixel_size(height: int) -> int:
        """The label's font size in pixels for a row ``height`` pixels tall."""
        return max(10, round(height * 0.075))

    @staticmethod
    def label_margin(height: int) -> int:
        """Distance in pixels of the label from the row's top and left edges."""
        return max(3, round(height * 0.03))

    def label_rect(self, width: int, height: int, label: str, panel_x: int = 0,
                   overlay: bool = False) -> tuple[int, int, int, int]:
        """Where :meth:`render` draws ``label`` (or :meth:`draw_label`, in the panel whose left
        edge is ``panel_x`` > 0): ``(x, y, w, h)`` in pixels, y from the TOP (image convention),
        so callers can mask it when comparing the halves."""
        if panel_x:
            _, w, h = self._label_texture(label, self.label_pixel_size(height))
        else:
            _, w, h = self._fitted_label(label, width, height, overlay)
        m = self.label_margin(height)
        return (panel_x + m, m, w, h)

    def draw_label(self, fbo: moderngl.Framebuffer, width: int, height: int, label: str,
                   panel_x: int) -> None:
        """Draw ``label`` in the top-left corner of the panel whose left edge is ``panel_x``
        (pixels) of a ``width`` x ``height`` row already drawn into ``fbo``, as :meth:`render`
        draws the frame number in the first panel (a panel's name: "paper", "CAF")."""
        tex, lw, lh = self._label_texture(label, self.label_pixel_size(height))
        m = self.label_margin(height)
        self._blend_label(fbo, tex, panel_x + m, height - m - lh, lw, lh, width, height)

    def _blend_label(self, fbo: moderngl.Framebuffer, tex: moderngl.Texture, x: int, y: int, lw: int, lh: int,
                     width: int, height: int) -> None:
        ctx = self.ctx
        fbo.use()
        fbo.viewport = (0, 0, width, height)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self._blit_texture(tex, x, y, lw, lh, width, height, flip=True)
        ctx.disable(moderngl.BLEND)

    def _fitted_label(self, label: str, width: int, height: int,
                      overlay: bool) -> tuple[moderngl.Texture, int, int]:
        """The label's texture at :meth:`label_pixel_size`, smaller when it would run past
        its panel (a long label in a narrow window: it never crosses the panels' divider)."""
        pixel_size = self.label_pixel_size(height)
        hit = self._label_texture(label, pixel_size)
        room = (width if overlay else width // 2) - 2 * self.label_margin(height)
        if hit[1] <= room or pixel_size <= 10:
            return hit
        return self._label_texture(label, max(10, int(pixel_size * room / hit[1])))

    def _label_texture(self, label: str, pixel_size: int) -> tuple[moderngl.Texture, int, int]:
        key = (label, pixel_size)
        hit = self._labels.get(key)
        if hit is not None:
            self._labels.move_to_end(key)
            return hit
        image = text_image(label, pixel_size, self.style.label)
        h, w = image.shape[:2]
        tex = self.ctx.texture((w, h), 4, np.ascontiguousarray(image).tobytes())
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._labels[key] = (tex, w, h)
        while len(self._labels) > _LABEL_CACHE_SIZE:
            _, (old, _, _) = self._labels.popitem(last=False)
            old.release()
        return tex, w, h

    # -- drawing -----------------------------------------------------------------------

    def render(
        self,
        fbo: moderngl.Framebuffer,
        width: int,
        height: int,
        left: Pose,
        right: Pose,
        camera: Camera,
        label: str | None,
        overlay: bool = False,
        target_depth: bool = False,
    ) -> None:
        """Draw one row into ``fbo`` (``width`` x ``height`` pixels).

        ``left`` is the unemphasised pose, ``right`` the emphasised one, one frame each.
        Side by side each half is its own panel seen by ``camera``; with ``overlay``
        one full-width panel shows the emphasised figure with the original as a
        translucent ghost. ``label`` (the frame number) goes in the top-left corner.
        ``target_depth``: ``fbo`` has a depth buffer the renderer may use (a window's
        default framebuffer); without multisampling the panels are then drawn straight
        into it instead of into offscreen panels first.

        The same as :meth:`start` followed at once by :meth:`finish`.
        """
        row = self.start(fbo, width, height, lambda: (left, right), camera, label, overlay, target_depth)
        self.finish(row)

    def start(
        self,
        fbo: moderngl.Framebuffer,
        width: int,
        height: int,
        poses: Callable[[], tuple[Pose, Pose]],
        camera: Camera,
        label: str | None,
        overlay: bool = False,
        target_depth: bool = False,
    ) -> StartedRow:
        """Begin :meth:`render` (same arguments, but ``poses()`` gives ``(left, right)``):
        queue the drawing that needs nothing back from the rasteriser and hand it over
        (``glFlush``), then return at once.

        Drawing straight into the target (see :meth:`render`), that is the right panel
        (or the whole overlay), which a CPU rasteriser then works on while the caller
        does other things; through the offscreen panels, both panels (``fbo`` is not
        touched before :meth:`finish`, so the caller may read back its previous picture
        meanwhile, as :meth:`app.render.headless.MotionFrames.frames_raw` does).
        ``poses`` is called once the floor is queued, so that
        computing them overlaps the clearing. Call :meth:`finish` with the result
        before anything else draws with this renderer, with the context current and
        ``fbo`` untouched.
        """
        if self.geometry is None:
            raise RuntimeError("FigureRenderer.render: call set_skeleton first")
        if width < 2 or height < 1:
            raise ValueError(f"render size must be at least 2x1 pixels, got {width}x{height}")
        rects = self.panel_rects(width, height, overlay)
        pw, ph = rects[0][2], rects[0][3]
        view_projection = camera.view_projection(pw / ph)
        vp_bytes = np.ascontiguousarray(view_projection.T, dtype=np.float32).tobytes()
        _write(self._box, "view_projection", vp_bytes)
        _write(self._grid, "view_projection", vp_bytes)
        shadow = np.ascontiguousarray(self._shadow_matrix().T, dtype=np.float32)
        _write(self._box, "shadow_matrix", shadow.tobytes())
        for program in self._mesh_programs:
            _write(program, "view_projection", vp_bytes)
        _write(self._mesh_shadow, "shadow_matrix", shadow.tobytes())
        in_place = (target_depth and self.samples <= 1 and fbo.samples <= 1 and not self.onion_shown
                    and self._raw_blit is not None and self._raw_flush is not None)
        copy_floor = False
        if in_place:
            assert self._raw_flush is not None
            if not overlay and width % 2 == 0 and fbo.glo != 0:
                self._place_background(fbo, rects, camera)
            else:
                fbo.use()
                fbo.viewport = (0, 0, width, height)
                fbo.clear(*self.style.background, 1.0, depth=1.0)
                fbo.viewport = (0, 0, pw, ph)
                self._draw_floor(pw, ph)
                copy_floor = not overlay
            self._raw_flush()
        self._shadow_cull = "back" if float(camera.eye()[1]) >= self.floor else "front"
        self._set_poses(*poses())
        self._detail = self._choose_detail(view_projection, ph)
        row = StartedRow(fbo, width, height, rects, overlay, view_projection, camera, label, in_place)
        if in_place:
            assert self._raw_flush is not None
            if copy_floor:
                # Drawn again at the right half's offset, the floor's lines can come out
                # differently (whole grid lines, by many levels), so that half gets a copy. The
                # copy waits for the floor to be rasterised: the poses above are computed meanwhile.
                assert self._raw_blit is not None
                x, y, _w, _h = rects[1]
                self._raw_blit(fbo.glo, fbo.glo, pw, ph, x, y, False)
            fbo.use()
            self._use_rect(fbo, rects[-1])
            self._draw_figures([1, 0] if overlay else [1], overlay)
            self._raw_flush()
            fbo.scissor = None  # type: ignore[assignment]  # nothing left behind until finish()
        else:
            # Through the panels: both are queued now and copied into ``fbo`` by finish(), so
            # the caller may read the previous picture back while the rasteriser draws these.
            self._draw_panels(rects, [[0], [1]] if not overlay else [[1, 0]], overlay, camera)
            if self._raw_flush is not None:
                self._raw_flush()
        if label:
            self._fitted_label(label, width, height, overlay)  # ready for finish()
        return row

    def flush(self) -> None:
        """Hand the drawing queued so far to the rasteriser (``glFlush``; a CPU rasteriser starts
        on it only then), without waiting for it."""
        if self._raw_flush is not None:
            self._raw_flush()

    def _set_poses(self, left: Pose, right: Pose) -> None:
        """Write both figures' box matrices into their instance buffers."""
        assert self.geometry is not None
        _single_frame(left, "left")
        _single_frame(right, "right")
        self._instance_matrices = [None, None]
        if self.mesh_drawn:
            assert self.character is not None
            for i, pose in enumerate((left, right)):
                m = joint_matrices(self.character, pose)[0]
                self._joint_matrices[i] = m
                self._write_joints(i, m)
        elif self.geometry.count:
            for i, (buf, pose) in enumerate(zip(self._instances, (left, right), strict=True)):
                m = instance_matrices(self.geometry, pose)[0]
                self._instance_matrices[i] = m
                column_major = np.ascontiguousarray(m.transpose(0, 2, 1), dtype=np.float32).tobytes()
                buf.write(column_major * 2)  # the shadow instances, then the boxes

    def _choose_detail(self, view_projection: FloatArray, panel_height: int) -> int:
        """One copy of the character for both figures (so that they match pixel for pixel where
        no emphasis acts): the finer of the two :func:`detail_for` picks."""
        if not self.mesh_drawn or self.character is None:
            return 0
        matrices = [m for m in self._joint_matrices if m is not None]
        if not matrices:
            return 0
        return detail_for(self.character, np.stack(matrices), view_projection, panel_height)

    def finish(self, row: StartedRow) -> None:
        """Complete the row :meth:`start` began (the last call that draws it)."""
        fbo, width, height, rects = row.fbo, row.width, row.height, row.rects
        if row.in_place:
            if not row.overlay:
                fbo.use()
                cache = self._half_cache if self.keep_left_half else None
                key = self._left_half_key(row) if cache is not None else None
                if cache is None or not cache.place(fbo, rects[0], key):
                    self._use_rect(fbo, rects[0])
                    self._draw_figures([0], False)
                    if cache is not None:
                        cache.drawn(fbo, rects[0], key)
            # moderngl's stub types scissor as a box only; None (documented) means the whole framebuffer.
            fbo.scissor = None  # type: ignore[assignment]
        else:
            if row.overlay or width % 2:
                # Only an odd width leaves target pixels no panel covers (the middle column).
                fbo.use()
                fbo.viewport = (0, 0, width, height)
                fbo.clear(*self.style.background, 1.0)
            self._place_panels(fbo, width, height, rects)
        if row.label:
            tex, lw, lh = self._fitted_label(row.label, width, height, row.overlay)
            m = self.label_margin(height)
            self._blend_label(fbo, tex, m, height - m - lh, lw, lh, width, height)
        fbo.viewport = (0, 0, width, height)

    def _left_half_key(self, row: StartedRow) -> tuple[object, ...] | None:
        """Everything the in-place frame's left half (floor, shadow and unemphasised character,
        not the label) is drawn from, for :class:`app.render.half_cache.HalfCache`; None where
        it is not kept (the boxes: drawing them costs less than the copy)."""
        left = self._joint_matrices[0]
        if not self.mesh_drawn or left is None:
            return None
        return (row.fbo.glo, row.width, row.height, row.rects[0], row.view_projection.tobytes(), self.floor,
                self.grid_spacing, self.grid_radius, self._grid_center_xz, self._shadow_cull, self._detail,
                id(self.character), np.ascontiguousarray(left).tobytes())

    @staticmethod
    def _use_rect(fbo: moderngl.Framebuffer, rect: tuple[int, int, int, int]) -> None:
        """Draw into ``rect`` ``(x, y, w, h)`` of the bound ``fbo`` only: its viewport and its scissor
        (a line or a triangle's edge at the panel's border writes no pixel of the other panel).

        The caller sets ``fbo.scissor = None`` once the panel's drawing is queued.

        Drawing side by side straight into ``fbo`` (single-sampled, with a depth buffer: the
        studio's window) puts each figure at its own place this way (the floor is drawn once
        at the corner and copied, before any figure), with no copy of a drawn figure and no
        second clear; the price is that the figures are rasterised at different pixel
        offsets, so where no emphasis acts the halves match to within a level or two at a few
        edge pixels instead of bit for bit (see docs/rendering.md).
        """
        fbo.viewport = rect
        fbo.scissor = rect

    def _draw_panels(self, rects: list[tuple[int, int, int, int]], sources: list[list[int]],
                     overlay: bool, camera: Camera) -> None:
        """Queue each panel's drawing into its own offscreen framebuffer (multisampled when
        asked); :meth:`_place_panels` copies them into the target."""
        pw, ph = rects[0][2], rects[0][3]
        panels = [self._panel_for(i, pw, ph) for i in range(len(rects))]
        key = (camera, self.floor, self.grid_spacing, self.grid_radius, self._grid_center_xz)
        # Each half has its own panel framebuffer, and both are queued before either is
        # resolved: the CPU rasteriser works on the left half while Python prepares the right.
        for panel, which in zip(panels, sources, strict=True):
            self._draw_panel(panel, which, overlay, key)

    def _place_panels(self, fbo: moderngl.Framebuffer, width: int, height: int,
                      rects: list[tuple[int, int, int, int]]) -> None:
        """Copy the panels :meth:`_draw_panels` drew (resolved) into ``fbo``."""
        pw, ph = rects[0][2], rects[0][3]
        for i, (x, y, _w, _h) in enumerate(rects):
            panel = self._panel_for(i, pw, ph)
            if panel.samples > 1:
                self.ctx.copy_framebuffer(panel.resolved, panel.draw)
            self._place_panel(panel, fbo, x, y, width, height)

    def _place_panel(self, panel: Panel, fbo: moderngl.Framebuffer, x: int, y: int, width: int,
                     height: int) -> None:
        """Copy the resolved panel to ``(x, y)`` in ``fbo``: a framebuffer blit where the target
        is single-sampled, else a texel-exact textured quad."""
        w, h = panel.size
        if self._raw_blit is not None and fbo.samples <= 1:
            self._raw_blit(panel.resolved.glo, fbo.glo, w, h, x, y, False)
            fbo.use()
            return
        fbo.use()
        fbo.viewport = (0, 0, width, height)
        self.ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST)
        self._blit_texture(panel.texture, x, y, w, h, width, height, flip=False)

    def _panel_for(self, index: int, width: int, height: int) -> Panel:
        while len(self._panels) <= index:
            self._panels.append(None)
        panel = self._panels[index]
        if panel is None or panel.size != (width, height):
            if panel is not None:
                panel.release()
            panel = self._panels[index] = Panel(self.ctx, width, height, self.samples)
        return panel

    def _place_background(self, fbo: moderngl.Framebuffer, rects: list[tuple[int, int, int, int]],
                          camera: Camera) -> None:
        """The in-place frame's background: both halves copied from the left panel's cached
        background (clear colour, floor grid, frame; drawn again only when the camera or the
        floor changes), then the depth buffer cleared.

        The same pixels as clearing the window, drawing the floor in the left half and copying
        it to the right one, without the floor's draw and without waiting for it to be
        rasterised before the copy (the copy from a finished framebuffer is a memory copy).
        Only for side by side with an even width (no middle column), into a framebuffer object
        (``fbo.glo != 0``: the renderer's own RGBA buffers, a Qt widget's): a window's own surface
        (framebuffer 0, the studio's QOpenGLWindow) has another pixel layout on llvmpipe (BGRX),
        where a copy from the cached RGBA background is converted (drawn, not copied) and costs
        more than the floor it replaces, so there the floor is drawn.
        """
        assert self._raw_blit is not None
        pw, ph = rects[0][2], rects[0][3]
        panel = self._panel_for(0, pw, ph)
        key = (camera, self.floor, self.grid_spacing, self.grid_radius, self._grid_center_xz)
        self._draw_background(panel, key)
        for x, y, _w, _h in rects:
            self._raw_blit(panel.background.glo, fbo.glo, pw, ph, x, y, False)
        fbo.use()
        fbo.viewport = (0, 0, rects[-1][0] + pw, ph)
        mask = fbo.color_mask
        fbo.color_mask = (False, False, False, False)
        fbo.clear(depth=1.0)
        fbo.color_mask = mask

    def _shadow_matrix(self) -> FloatArray:
        """The 4x4 matrix that slides every point along the shadow light onto the floor."""
        lx, ly, lz = _unit(self.style.shadow_light)
        f = self.floor
        m = np.eye(4)
        m[0, 1], m[0, 3] = -lx / ly, lx / ly * f
        m[1, 1], m[1, 3] = 0.0, f
        m[2, 1], m[2, 3] = -lz / ly, lz / ly * f
        return m

    def _draw_background(self, panel: Panel, key: object) -> None:
        """Clear, floor grid and frame: the same for both panels and every frame of a
        camera, so it is drawn once into the panel's background framebuffer and copied."""
        target = panel.background if self._raw_blit is not None else panel.draw
        if self._raw_blit is not None and panel.background_key == key:
            return
        w, h = panel.size
        target.use()
        target.viewport = (0, 0, w, h)
        target.clear(*self.style.background, 1.0, depth=1.0)
        self._draw_floor(w, h)
        panel.background_key = key

    def _draw_floor(self, w: int, h: int) -> None:
        """The floor grid and the panel frame into the bound framebuffer's viewport (``w`` x ``h``),
        in one draw call."""
        ctx = self.ctx
        assert self._floor_buffer is not None and self._floor_vao is not None
        if self._frame_size != (w, h):
            # A one-pixel frame through the centres of the outermost pixels.
            x0, x1 = -1.0 + 1.0 / w, 1.0 - 1.0 / w
            y0, y1 = -1.0 + 1.0 / h, 1.0 - 1.0 / h
            corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
            frame = [(*corners[i], 1.0) for j in range(4) for i in (j, (j + 1) % 4)]
            frame_bytes = np.asarray(frame, dtype=np.float32).tobytes()
            self._floor_buffer.write(frame_bytes, offset=self._grid_vertices * 12)
            self._frame_size = (w, h)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        cx, cz = self._grid_center_xz
        s = self.grid_spacing
        _set(self._grid, "center", (round(cx / s) * s, self.floor, round(cz / s) * s))
        _set(self._grid, "radius", self.grid_radius)
        self._floor_vao.render(moderngl.LINES, vertices=self._grid_vertices + _FRAME_VERTICES)
        ctx.disable(moderngl.BLEND)

    def _draw_panel(self, panel: Panel, which: list[int], ghost: bool, key: object) -> None:
        w, h = panel.size
        self._draw_background(panel, key)
        if self._raw_blit is not None:
            self._raw_blit(panel.background.glo, panel.draw.glo, w, h, 0, 0, True)
        panel.draw.use()
        panel.draw.viewport = (0, 0, w, h)
        self._draw_figures(which, ghost)

    def _draw_figures(self, which: list[int], ghost: bool) -> None:
        """The boxes of figure ``which[0]`` (with its shadow) into the bound framebuffer's
        viewport, and figure ``which[1]`` over it as a ghost when ``ghost``."""
        ctx = self.ctx
        if self.mesh_drawn:
            self._draw_characters(which, ghost)
            return
        if not self._box_vaos or self.geometry is None:
            return
        k = self.geometry.count
        box = self._box
        vaos = self._box_vaos
        # Boxes are closed and their frames right-handed: back faces never show.
        ctx.enable(moderngl.CULL_FACE)
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        # The solid figure's shadow (opaque, on the far plane, so overlapping boxes do not
        # darken it twice and it hides the grid lines under it), then its boxes.
        ctx.disable(moderngl.BLEND)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<="
        _set(box, "shadow_instances", k)
        _set(box, "shadows_shown", 1)
        _set(box, "tint", (0.0, 0.0, 0.0, 0.0))
        _set(box, "alpha", 1.0)
        if self._onion:
            # Onion skin: the solid figure's shadow, the onion frames (no depth writes), then the
            # solid boxes, which cover them: the onion stays behind the current pose.
            vaos[which[0]].render(moderngl.TRIANGLES, instances=k)  # the first k are the shadows
            self._draw_onion(which[0])
            _set(box, "shadows_shown", 0)
        vaos[which[0]].render(moderngl.TRIANGLES, instances=2 * k)
        if ghost and len(which) > 1:
            # Ghost: nearest surface only (depth pre-pass), then blended over the solid figure.
            ghost_vao = vaos[which[1]]
            _set(box, "shadows_shown", 0)
            ctx.color_mask = (False, False, False, False)  # type: ignore[attr-defined]
            ghost_vao.render(moderngl.TRIANGLES, instances=2 * k)
            ctx.color_mask = (True, True, True, True)  # type: ignore[attr-defined]
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            _set(box, "tint", (*self.style.ghost_tint, self.style.ghost_mix))
            _set(box, "alpha", self.style.ghost_alpha)
            ghost_vao.render(moderngl.TRIANGLES, instances=2 * k)
            ctx.disable(moderngl.BLEND)
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)

    def _parts(self, shadow: bool) -> list[_MeshPart]:
        """The parts a shadow pass (the coarse copy, when there is one) or a mesh pass draws."""
        if not self._shadow_from_proxy:
            return self._mesh_parts
        return self._mesh_parts[-1:] if shadow else self._mesh_parts[:-1]

    def _pose_character(self, row: int) -> None:
        """Skin the character by the joint matrices in joint texture ``row`` from the next draw on."""
        assert self._joint_texture is not None
        self._joint_texture.use(_JOINT_TEXTURE_UNIT)
        for program in self._mesh_programs:
            _set(program, "joint_row", row)

    def _draw_character(self, shadow: bool) -> None:
        """The character posed by :meth:`_pose_character`: its shadow or its mesh (the copy
        :attr:`_detail` picks)."""
        ctx = self.ctx
        for part in self._parts(shadow):
            if part.double_sided:
                ctx.disable(moderngl.CULL_FACE)
            else:
                # The shadow of a closed mesh is the shadow of its faces towards the light, which
                # the floor projection leaves facing up (wound counter-clockwise seen from above).
                ctx.enable(moderngl.CULL_FACE)
                ctx.cull_face = self._shadow_cull if shadow else "back"
            if shadow:
                part.shadow_vaos[min(self._detail, len(part.shadow_vaos) - 1)].render(moderngl.TRIANGLES)
                continue
            part.texture.use(0)
            _set(part.vaos[0].program, "base_color", part.color)
            part.vaos[min(self._detail, len(part.vaos) - 1)].render(moderngl.TRIANGLES)

    def _draw_characters(self, which: list[int], ghost: bool) -> None:
        """:meth:`_draw_figures` for the character: shadow, onion skin, mesh, ghost."""
        ctx, style = self.ctx, self.style
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        ctx.disable(moderngl.BLEND)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<="
        self._set_mesh("tint", (0.0, 0.0, 0.0, 0.0))
        self._set_mesh("alpha", 1.0)
        self._pose_character(which[0])
        # The shadow lies on the far plane, over a depth buffer still all 1 (cleared or copied
        # from the background, where nothing writes depth): it always passes "<=" and writes the
        # 1 already there. Without the depth test a CPU rasteriser neither reads nor writes depth
        # for it (the same pixels).
        ctx.disable(moderngl.DEPTH_TEST)
        self._draw_character(shadow=True)
        ctx.enable(moderngl.DEPTH_TEST)
        if self._mesh_onion and which[0] < len(self._mesh_onion):
            # As for the boxes: the onion frames blended without depth writes, then the figure.
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            target = ctx.fbo
            target.depth_mask = False
            self._set_mesh("alpha", style.onion_alpha)
            for row, tint in self._mesh_onion[which[0]]:
                self._set_mesh("tint", (*tint, style.onion_mix))
                self._pose_character(row)
                self._draw_character(shadow=False)
            target.depth_mask = True
            ctx.disable(moderngl.BLEND)
            self._set_mesh("tint", (0.0, 0.0, 0.0, 0.0))
            self._set_mesh("alpha", 1.0)
            self._pose_character(which[0])
        self._draw_character(shadow=False)
        if ghost and len(which) > 1:
            self._pose_character(which[1])
            ctx.color_mask = (False, False, False, False)  # type: ignore[attr-defined]
            self._draw_character(shadow=False)
            ctx.color_mask = (True, True, True, True)  # type: ignore[attr-defined]
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self._set_mesh("tint", (*style.ghost_tint, style.ghost_mix))
            self._set_mesh("alpha", style.ghost_alpha)
            self._draw_character(shadow=False)
            ctx.disable(moderngl.BLEND)
            self._set_mesh("tint", (0.0, 0.0, 0.0, 0.0))
            self._set_mesh("alpha", 1.0)
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)

    def set_onion(self, left: Pose | None, right: Pose | None, before: int = 0) -> None:
        """Onion skin: draw ``left`` and ``right`` (poses at several frames each, the first
        ``before`` of them before the current frame) faintly around each panel's figure
        from the next :meth:`start` on; None switches it off (the default: nothing extra
        is drawn, and the side-by-side frame keeps its fast path)."""
        self._release_onion()
        if left is None or right is None or self.geometry is None:
            return
        if self.mesh_drawn:
            assert self.character is not None
            row = 2
            self._joint_rows(row + left.rotation.shape[0] + right.rotation.shape[0])  # before any is written
            for pose in (left, right):
                rows: list[tuple[int, Rgb]] = []
                for f, m in enumerate(joint_matrices(self.character, pose)):
                    self._write_joints(row, m)
                    rows.append((row, self.style.onion_before if f < before else self.style.onion_after))
                    row += 1
                self._mesh_onion.append(rows)
            return
        if not self.geometry.count:
            return
        k = self.geometry.count
        for pose in (left, right):
            matrices = instance_matrices(self.geometry, pose)
            draws = []
            for part, tint in ((matrices[:before], self.style.onion_before),
                               (matrices[before:], self.style.onion_after)):
                n = part.shape[0] * k
                if n == 0:
                    continue
                inst = self.ctx.buffer(np.ascontiguousarray(part.reshape(-1, 4, 4).transpose(0, 2, 1),
                                                            dtype=np.float32).tobytes())
                colors = self.ctx.buffer(np.concatenate([self.geometry.colors] * part.shape[0]).tobytes())
                vao = self.ctx.vertex_array(self._box, [
                    (self._cube, "3f 3f", "in_position", "in_normal"),
                    (inst, "16f/i", "in_model"),
                    (colors, "3f/i", "in_color"),
                ])
                draws.append((vao, [inst, colors], n, tint))
            self._onion.append(draws)

    @property
    def onion_shown(self) -> bool:
        """Whether onion-skin frames are set (:meth:`set_onion`)."""
        return bool(self._onion) or bool(self._mesh_onion)

    def _release_onion(self) -> None:
        self._mesh_onion = []
        for draws in self._onion:
            for vao, buffers, _n, _tint in draws:
                vao.release()
                for buf in buffers:
                    buf.release()
        self._onion = []

    def _draw_onion(self, figure: int) -> None:
        """The onion-skin frames of ``figure`` (0 left, 1 right), blended into the bound
        framebuffer without writing depth (the solid figure drawn next covers them)."""
        ctx, box, style = self.ctx, self._box, self.style
        if figure >= len(self._onion):
            return
        _set(box, "shadow_instances", 0)
        _set(box, "shadows_shown", 0)
        _set(box, "alpha", style.onion_alpha)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        target = ctx.fbo
        target.depth_mask = False
        for vao, _buffers, n, tint in self._onion[figure]:
            _set(box, "tint", (*tint, style.onion_mix))
            vao.render(moderngl.TRIANGLES, instances=n)
        target.depth_mask = True
        ctx.disable(moderngl.BLEND)
        _set(box, "shadow_instances", self.geometry.count if self.geometry is not None else 0)
        _set(box, "tint", (0.0, 0.0, 0.0, 0.0))
        _set(box, "alpha", 1.0)

    def _blit_texture(
        self, texture: moderngl.Texture, x: int, y: int, w: int, h: int, width: int, height: int, flip: bool
    ) -> None:
        """Copy ``texture`` texel for texel to the target pixels ``(x, y, w, h)`` (y from the bottom)."""
        _set(self._blit, "rect_ndc", (
            2.0 * x / width - 1.0, 2.0 * y / height - 1.0,
            2.0 * (x + w) / width - 1.0, 2.0 * (y + h) / height - 1.0,
        ))
        _set(self._blit, "origin", (x, y))
        _set(self._blit, "flip_y", 1 if flip else 0)
        texture.use(0)
        self._blit_vao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    def release(self) -> None:
        """Free every GL object this renderer made (the context stays the caller's)."""
        for panel in self._panels:
            if panel is not None:
                panel.release()
        self._panels = []
        for tex, _, _ in self._labels.values():
            tex.release()
        self._labels.clear()
        self._release_onion()
        self._release_character()
        if self._half_cache is not None:
            self._half_cache.release()
        self._white.release()
        for program in self._mesh_programs:
            program.release()
        for obj in [*self._box_vaos, *self._instances, self._colors, self._floor_vao, self._floor_buffer,
                    self._blit_vao, self._unit_square, self._cube, self._box, self._grid, self._blit]:
            if obj is not None:
                obj.release()
        self._box_vaos, self._instances = [], []
        self._colors = self._floor_vao = self._floor_buffer = None
