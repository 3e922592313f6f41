"""Which method's figure a picture shows: the paper's, the Cartoon Animation Filter's, or both.

``paper``: original | paper (the default, :class:`app.render.headless.MotionFrames`);
``caf``: original | CAF; ``compare``: original | paper | CAF, three panels a third of the
width each. Thin adapters over :mod:`engine.method.caf`; no emphasis math here.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from app.render.camera import Camera
from app.render.character import Character
from app.render.figure_renderer import DEFAULT_SAMPLES
from app.render.headless import POSE_BATCH, CameraPath, MotionFrames, Offscreen, rgb_image
from app.render.poses import pose_frame, poses_at
from app.render.trails import TrailSettings
from engine.method.caf import CafResult, CafSettings, cartoon_filter_motion, sample_caf
from engine.method.emphasis import EmphasisResult, unemphasised_sizes
from engine.method.sampling import axis_scales
from engine.model.skeleton import Pose, forward_kinematics

Method = Literal["paper", "caf", "compare"]
METHODS: tuple[Method, ...] = ("paper", "caf", "compare")
#: The label drawn over the CAF figure's panel in the compared layout.
CAF_LABEL = "CAF"
#: The names of the panels, after the frame number in the first, in the layouts that show
#: another method's figure (the paper's own layout keeps its figures: the frame number only).
PANEL_NAMES: dict[str, tuple[str, ...]] = {"paper": (), "caf": ("original", CAF_LABEL),
                                           "compare": ("original", "paper", CAF_LABEL)}
ImageArray = npt.NDArray[np.uint8]


@dataclass(frozen=True)
class Figures:
    """What the pictures show: ``method``, the filter's settings (used for ``caf`` and ``compare``)
    and the motion trails (:mod:`app.render.trails`)."""

    method: Method = "paper"
    caf: CafSettings = field(default_factory=CafSettings)
    #: Motion trails over the figures (off by default; not in the compared layout).
    trails: TrailSettings = field(default_factory=TrailSettings)
    #: The user's character drawn instead of the boxes (:mod:`app.render.character`); None: boxes.
    character: Character | None = field(default=None, compare=False)
    #: Labels on the pictures: the frame number, and every panel's name (:data:`PANEL_NAMES`)
    #: in the layouts that show the filter's figure; False: none at all.
    labels: bool = True

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; expected one of {', '.join(METHODS)}")
        if self.method == "compare" and self.trails.enabled:
            raise ValueError("trails follow two figures; the compared layout shows three")


def caf_poses_at(caf: CafResult, frames: npt.ArrayLike) -> tuple[Pose, Pose]:
    """The (unemphasised, filtered) poses at ``frames``, both at the motion's base scales (a glTF
    file's animated scale; else size 1): the filter changes no size."""
    s = sample_caf(caf, frames)
    f = s.original.shape[0]
    base = unemphasised_sizes(caf.result, s.frames)
    axes = axis_scales(caf.result, s.frames)
    both = forward_kinematics(caf.motion.skeleton, np.concatenate([s.original, s.emphasised]),
                              np.concatenate([s.translation, s.translation]), np.concatenate([base, base]),
                              None if axes is None else np.concatenate([axes, axes]))
    left = Pose(both.rotation[:f], both.joint[:f], both.far_end[:f], both.size[:f])
    right = Pose(both.rotation[f:], both.joint[f:], both.far_end[f:], both.size[f:])
    return left, right


class CafFrames(MotionFrames):
    """:class:`MotionFrames` with the filtered figure on the right instead of the paper's."""

    def __init__(self, result: EmphasisResult, width: int, height: int, settings: CafSettings,
                 camera: Camera | CameraPath | None = None, overlay: bool = False,
                 samples: int | None = DEFAULT_SAMPLES,
                 framing: Sequence[float] | None = None, character: Character | None = None) -> None:
        self.caf = cartoon_filter_motion(result, settings)
        super().__init__(result, width, height, camera=camera, overlay=overlay, samples=samples,
                         framing=framing, character=character)

    def figure_poses(self, frames: npt.ArrayLike) -> tuple[Pose, Pose]:
        return caf_poses_at(self.caf, frames)


def compare_panel_width(width: int) -> int:
    """Each panel's width in a ``width``-wide compared picture (any spare columns stay background)."""
    return width // 3


class CompareFrames(MotionFrames):
    """Three panels, original | paper | CAF, each ``width // 3`` wide, one camera.

    Drawn as two rows of two panels (original | paper, then CAF | original with the
    label "CAF" over the CAF panel) whose panels are copied side by side; each panel is
    named in its top-left corner (:data:`PANEL_NAMES`) unless labels are off.
    """

    panel_names = PANEL_NAMES["compare"]

    def __init__(self, result: EmphasisResult, width: int, height: int, settings: CafSettings,
                 camera: Camera | CameraPath | None = None, samples: int | None = DEFAULT_SAMPLES,
                 framing: Sequence[float] | None = None, character: Character | None = None) -> None:
        if compare_panel_width(width) < 1:
            raise ValueError(f"a compared picture needs at least 3 pixels across, got {width}")
        self.caf = cartoon_filter_motion(result, settings)
        self.full_width = width
        panel = compare_panel_width(width)
        # The parent draws rows two panels wide; its camera frames one panel.
        super().__init__(result, 2 * panel, height, camera=camera, overlay=False, samples=samples,
                         framing=framing, character=character)
        with self.current():
            self.second = Offscreen(self.ctx, 2 * panel, height)
        self.background = np.array([round(c * 255) for c in self.renderer.style.background] + [255],
                                   dtype=np.uint8)

    def _poses(self, frames: npt.ArrayLike) -> tuple[Pose, Pose, Pose]:
        original, paper = poses_at(self.result, frames)
        _, filtered = caf_poses_at(self.caf, frames)
        return original, paper, filtered

    def _draw_three(self, original: Pose, paper: Pose, filtered: Pose, label: str | None,
                    names: bool) -> bytes:
        """One compared picture's RGBA bytes, bottom row first; the context must be current.
        ``names``: the second and third panels' names too."""
        w, h = self.width, self.height
        panel = w // 2
        self.renderer.render(self.target.framebuffer, w, h, original, paper, self.camera, label)
        if names:
            self.renderer.draw_label(self.target.framebuffer, w, h, self.panel_names[1], w - panel)
        first = np.frombuffer(self.target.read_raw(), dtype=np.uint8).reshape(h, w, 4)
        self.renderer.render(self.second.framebuffer, w, h, filtered, original, self.camera,
                             self.panel_names[2] if names else None)
        second = np.frombuffer(self.second.read_raw(), dtype=np.uint8).reshape(h, w, 4)
        out = np.empty((h, self.full_width, 4), dtype=np.uint8)
        out[:, : 2 * panel] = first[:, : 2 * panel]
        out[:, 2 * panel: 3 * panel] = second[:, :panel]
        out[:, 3 * panel:] = self.background
        return out.tobytes()

    def frame(self, frame: float, label: str | None = "") -> ImageArray:
        original, paper, filtered = self._poses([frame])
        self.move_camera(frame)
        with self.current():
            first = self.labels_for(frame, None) if label == "" else label
            raw = self._draw_three(original, paper, filtered, first, label is not None and self.show_labels)
        return rgb_image(raw, self.full_width, self.height)

    def frames_raw(self, frames: Sequence[float] | npt.ArrayLike,
                   labels: bool | None = None) -> Iterator[bytes]:
        q = np.asarray(frames, dtype=np.float64).reshape(-1)
        names = self.show_labels if labels is None else labels
        for start in range(0, q.size, POSE_BATCH):
            chunk = q[start: start + POSE_BATCH]
            original, paper, filtered = self._poses(chunk)
            for i, t in enumerate(chunk.tolist()):
                self.move_camera(t)
                with self.current():
                    raw = self._draw_three(pose_frame(original, i), pose_frame(paper, i),
                                           pose_frame(filtered, i), self.labels_for(t, labels), names)
                yield raw

    def frames(self, frames: Sequence[float] | npt.ArrayLike,
               labels: bool | None = None) -> Iterator[ImageArray]:
        for raw in self.frames_raw(frames, labels):
            yield rgb_image(raw, self.full_width, self.height)

    def release(self) -> None:
        with self.current():
            self.second.release()
        super().release()


def frames_source(result: EmphasisResult, width: int, height: int, figures: Figures | None = None,
                  camera: Camera | CameraPath | None = None, overlay: bool = False,
                  samples: int | None = DEFAULT_SAMPLES,
                  framing: Sequence[float] | None = None) -> MotionFrames:
    """The headless source of ``width`` x ``height`` pictures showing ``figures`` (seen by
    ``camera``, a :data:`~app.render.headless.CameraPath` for one that moves).

    Raises
    ------
    ValueError
        For ``overlay`` with the compared layout (three figures do not overlay).
    """
    figures = figures if figures is not None else Figures()
    source: MotionFrames
    if figures.method == "compare":
        if overlay:
            raise ValueError("the compared layout (original | paper | CAF) has no overlay")
        source = CompareFrames(result, width, height, figures.caf, camera=camera, samples=samples,
                               framing=framing, character=figures.character)
    else:
        if figures.method == "paper":
            source = MotionFrames(result, width, height, camera=camera, overlay=overlay, samples=samples,
                                  framing=framing, character=figures.character)
        else:
            source = CafFrames(result, width, height, figures.caf, camera=camera, overlay=overlay,
                               samples=samples, framing=framing, character=figures.character)
        source.panel_names = () if overlay else PANEL_NAMES[figures.method]
        if figures.trails.enabled:
            source.set_trails(figures.trails)
    source.show_labels = figures.labels
    return source
