"""The orbit camera both halves of the viewport share.

Angles in degrees. The figure's world is y up; ``yaw`` turns the camera about the
vertical axis through ``target`` (yaw 0 looks from +z, the way the demo figures
face; positive yaw moves the camera toward +x, the figure's left), ``pitch``
raises it above the target's horizontal plane. Every method returns a new
camera: cameras are values, so the studio can store and restore them freely.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Pitch stays inside (-MAX_PITCH, MAX_PITCH) so the view never flips over the pole.
MAX_PITCH = 89.0
#: The default view: three-quarters from the front-left, a little from above, which
#: shows both sideways (arms spreading) and forward-backward (arching, punching) motion.
DEFAULT_YAW = 40.0
DEFAULT_PITCH = 12.0
DEFAULT_FOV = 30.0


@dataclass(frozen=True)
class Camera:
    """An orbit camera: it looks at ``target`` from ``distance`` away, ``fov`` the vertical
    field of view."""

    yaw: float = DEFAULT_YAW
    pitch: float = DEFAULT_PITCH
    distance: float = 4.0
    target: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = DEFAULT_FOV

    def __post_init__(self) -> None:
        if not (math.isfinite(self.distance) and self.distance > 0.0):
            raise ValueError(f"camera distance must be positive, got {self.distance!r}")
        if not 0.0 < self.fov < 180.0:
            raise ValueError(f"camera fov must lie in (0, 180) degrees, got {self.fov!r}")

    # -- the basis -------------------------------------------------------------------

    def forward(self) -> FloatArray:
        """Unit vector from the eye toward the target."""
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        return -np.array([math.cos(pitch) * math.sin(yaw), math.sin(pitch), math.cos(pitch) * math.cos(yaw)])

    def eye(self) -> FloatArray:
        """The camera position in world space."""
        return np.asarray(self.target, dtype=np.float64) - self.forward() * self.distance

    def basis(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(right, up, forward) unit vectors of the view."""
        f = self.forward()
        yaw = math.radians(self.yaw)
        right = np.array([math.cos(yaw), 0.0, -math.sin(yaw)])
        up = np.cross(right, f)
        return right, up, f

    # -- matrices (row-major numpy; transpose before handing them to GL) ------------

    def view_matrix(self) -> FloatArray:
        """The 4x4 world-to-camera matrix (right-handed, looking down -z)."""
        right, up, f = self.basis()
        eye = self.eye()
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = right, up, -f
        m[:3, 3] = -m[:3, :3] @ eye
        return m

    def clip_range(self) -> tuple[float, float]:
        """Near and far plane distances: a wide range around the orbit distance."""
        return self.distance * 0.02, self.distance * 20.0

    def projection_matrix(self, aspect: float) -> FloatArray:
        """The 4x4 perspective projection for a viewport of ``aspect`` = width / height."""
        if not aspect > 0.0:
            raise ValueError(f"aspect must be positive, got {aspect!r}")
        near, far = self.clip_range()
        f = 1.0 / math.tan(math.radians(self.fov) / 2.0)
        m = np.zeros((4, 4))
        m[0, 0] = f / aspect
        m[1, 1] = f
        m[2, 2] = (far + near) / (near - far)
        m[2, 3] = 2.0 * far * near / (near - far)
        m[3, 2] = -1.0
        return m

    def view_projection(self, aspect: float) -> FloatArray:
        """``projection_matrix(aspect) @ view_matrix()``."""
        return self.projection_matrix(aspect) @ self.view_matrix()

    # -- interaction -----------------------------------------------------------------

    def orbited(self, dyaw: float, dpitch: float) -> Camera:
        """Turned by ``dyaw`` and raised by ``dpitch`` degrees about the target (pitch clamped)."""
        pitch = min(max(self.pitch + dpitch, -MAX_PITCH), MAX_PITCH)
        return replace(self, yaw=(self.yaw + dyaw) % 360.0, pitch=pitch)

    def panned(self, dx: float, dy: float) -> Camera:
        """Target moved in the view plane; ``dx``, ``dy`` are fractions of the visible height
        at the target (so a mouse drag of ``pixels / viewport_height`` follows the cursor),
        +x to the right and +y up on screen."""
        right, up, _ = self.basis()
        visible = 2.0 * self.distance * math.tan(math.radians(self.fov) / 2.0)
        t = np.asarray(self.target) + (right * dx + up * dy) * visible
        return replace(self, target=(float(t[0]), float(t[1]), float(t[2])))

    def zoomed(self, factor: float) -> Camera:
        """Closer by ``factor`` (> 1 zooms in: the distance is divided by it)."""
        if not (math.isfinite(factor) and factor > 0.0):
            raise ValueError(f"zoom factor must be positive, got {factor!r}")
        return replace(self, distance=self.distance / factor)

    @staticmethod
    def framing(
        points: npt.ArrayLike,
        aspect: float = 1.0,
        yaw: float = DEFAULT_YAW,
        pitch: float = DEFAULT_PITCH,
        fov: float = DEFAULT_FOV,
        margin: float = 0.08,
    ) -> Camera:
        """A camera that shows every point of ``points`` ``(M, 3)`` (a whole motion's joints
        and segment ends) inside a viewport of ``aspect`` = width / height, with ``margin``
        (a fraction of the view) left free on each side. Used as the default view and for
        "reset". With no points it returns the default camera.
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if pts.size == 0:
            return Camera(yaw=yaw, pitch=pitch, fov=fov)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        center = (lo + hi) / 2.0
        probe = Camera(yaw=yaw, pitch=pitch, distance=1.0, target=tuple(center), fov=fov)
        right, up, forward = probe.basis()
        rel = pts - center
        x, y, z = rel @ right, rel @ up, rel @ forward  # z: depth toward the far side
        # Re-centre on screen: the middle of the points' extent across and up the view.
        shift_x = (x.max() + x.min()) / 2.0
        shift_y = (y.max() + y.min()) / 2.0
        center = center + right * shift_x + up * shift_y
        x, y = x - shift_x, y - shift_y
        tan_v = math.tan(math.radians(fov) / 2.0) * (1.0 - 2.0 * margin)
        tan_h = tan_v * aspect
        # A point at depth z (relative to the target) projects inside the view when
        # |y| <= (distance + z) * tan_v; take the smallest distance that fits them all.
        need = np.maximum(np.abs(y) / tan_v, np.abs(x) / tan_h) - z
        extent = float(np.linalg.norm(hi - lo))
        distance = max(float(need.max()), 1e-3 * max(extent, 1e-3), 1e-6)
        return Camera(yaw=yaw, pitch=pitch, distance=distance,
                      target=(float(center[0]), float(center[1]), float(center[2])), fov=fov)
