"""The viewport's third figure: original | paper | Cartoon Animation Filter, a third of the width each.

Drawn only while the third figure is shown (View > Show the CAF figure, or C): the paper's
row goes into an offscreen picture two panels wide, a second row (CAF | original, labelled
"CAF") into another, and its first panel is copied beside the first row's two before the
whole picture is copied into the window. The filter's result is kept per emphasis result
(recomputed only after an edit). The usual two-figure frame path is not touched.
"""

from __future__ import annotations

import moderngl
import numpy as np

from app.render.camera import Camera
from app.render.figure_renderer import FigureRenderer
from app.render.methods import CAF_LABEL, caf_poses_at, compare_panel_width
from app.render.poses import poses_at
from engine.method.caf import CafResult, CafSettings
from engine.method.caf_incremental import refilter_after
from engine.method.emphasis import EmphasisResult


class CafView:
    """Draws compared frames into a window's framebuffer with the viewport's renderer."""

    def __init__(self, settings: CafSettings | None = None) -> None:
        self.settings = settings if settings is not None else CafSettings()
        self._caf: CafResult | None = None
        self._targets: tuple[moderngl.Framebuffer, moderngl.Texture, moderngl.Framebuffer,
                             moderngl.Renderbuffer] | None = None
        self._size: tuple[int, int] | None = None

    def set_settings(self, settings: CafSettings) -> None:
        """Use ``settings`` from the next frame on."""
        if settings != self.settings:
            self.settings = settings  # the next result() refilters, reusing what it can

    def result(self, result: EmphasisResult) -> CafResult:
        """The filter's result for ``result`` (cached while ``result`` is the document's; after an
        edit only the channels whose unemphasised keys changed are refiltered, and a strength
        change rescales: :func:`engine.method.caf_incremental.refilter_after`)."""
        if self._caf is None or self._caf.result is not result or self._caf.settings != self.settings:
            self._caf = refilter_after(self._caf, result, self.settings)
        return self._caf

    def _offscreen(self, ctx: moderngl.Context, width: int, height: int) -> tuple[
            moderngl.Framebuffer, moderngl.Texture, moderngl.Framebuffer, moderngl.Renderbuffer]:
        if self._targets is None or self._size != (width, height):
            self.release()
            panel = compare_panel_width(width)
            texture = ctx.texture((width, height), 4)
            whole = ctx.framebuffer(color_attachments=[texture])
            color = ctx.renderbuffer((2 * panel, height), 4)
            second = ctx.framebuffer(color_attachments=[color])
            self._targets, self._size = (whole, texture, second, color), (width, height)
        return self._targets

    def paint(self, renderer: FigureRenderer, target: moderngl.Framebuffer, width: int, height: int,
              result: EmphasisResult, frame: float, camera: Camera, label: str | None) -> None:
        """Draw the three figures at ``frame`` into ``target`` (``width`` x ``height``; context current)."""
        ctx = renderer.ctx
        panel = compare_panel_width(width)
        if panel < 1:
            target.use()
            target.clear(*renderer.style.background, 1.0)
            return
        whole, texture, second, _ = self._offscreen(ctx, width, height)
        original, paper = poses_at(result, [frame])
        _, filtered = caf_poses_at(self.result(result), [frame])
        whole.use()
        whole.clear(*renderer.style.background, 1.0)
        renderer.render(whole, 2 * panel, height, original, paper, camera, label)
        renderer.render(second, 2 * panel, height, filtered, original, camera, CAF_LABEL)
        pixels = np.frombuffer(second.read(viewport=(0, 0, panel, height), components=4, alignment=1),
                               dtype=np.uint8)
        texture.write(pixels.tobytes(), viewport=(2 * panel, 0, panel, height), alignment=1)
        ctx.copy_framebuffer(target, whole)
        target.use()
        target.viewport = (0, 0, width, height)

    def release(self) -> None:
        """Free the offscreen pictures (the context must be current)."""
        if self._targets is not None:
            for obj in self._targets:
                obj.release()
        self._targets, self._size = None, None
