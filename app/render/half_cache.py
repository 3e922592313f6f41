"""The unemphasised half of the studio's in-place frame, kept while it does not change.

An edit that changes only the emphasis (a rate slider step, a key drag away from the shown
frame) leaves the left half of the studio's frame as it was: the same pose, camera, floor and
copy of the character. Drawing a skinned character costs a CPU rasteriser the skinning of every
vertex and the rasterising of its shadow and mesh (for CesiumMan in the studio under Xvfb and
llvmpipe, about 2.5 ms of CPU time of a 16 ms a_rate slider step, measured by thread), where
copying the finished half back costs about 0.5 ms. So
:class:`HalfCache` keeps a copy of that half in a framebuffer of its own once the same half
has been drawn twice in a row (so playback and camera moves, where it changes every frame,
never pay for the copy), and puts it back instead of drawing it while the half's key stays
the same. The copies are plain rectangle copies of 8-bit colour (``glBlitFramebuffer``), so
the pixels are the ones drawing would give.

Only the character's half is kept (the renderer asks only then): the boxes cost less to
draw than the copy. Only the studio's viewport turns it on
(:attr:`app.render.figure_renderer.FigureRenderer.keep_left_half`): stills, videos and the
frame benchmarks draw every frame in full.
"""

from __future__ import annotations

from collections.abc import Callable

import moderngl

#: ``blit(src_fbo, dst_fbo, width, height, x, y, depth)`` (:func:`app.render.gl_blit.raw_blitter`).
Blitter = Callable[[int, int, int, int, int, int, bool], None]


class HalfCache:
    """One panel's finished pixels, kept under the key of everything they were drawn from.

    The key is any value compared with ``==`` (the caller puts in it every input of the
    half's pixels: target, panel rectangle, camera, floor, pose, copy of the mesh). The
    context must be current in every call.
    """

    def __init__(self, ctx: moderngl.Context, blit: Blitter) -> None:
        self.ctx = ctx
        self._blit = blit
        self._fbo: moderngl.Framebuffer | None = None
        self._texture: moderngl.Texture | None = None
        #: The key of the kept pixels (None: nothing kept).
        self._key: object = None
        #: The key of the half drawn last (a second draw with it keeps the pixels).
        self._drawn: object = None
        #: Halves put back from the copy since the renderer was made (for tests and benchmarks).
        self.hits = 0

    def place(self, fbo: moderngl.Framebuffer, rect: tuple[int, int, int, int], key: object) -> bool:
        """Copy the kept pixels to ``rect`` of ``fbo`` if they were drawn for ``key``; whether they were.

        ``fbo`` is left bound (``fbo.use()``)."""
        if key is None or self._fbo is None or self._key != key:
            return False
        x, y, w, h = rect
        self._blit(self._fbo.glo, fbo.glo, w, h, x, y, False)
        fbo.use()
        self.hits += 1
        return True

    def drawn(self, fbo: moderngl.Framebuffer, rect: tuple[int, int, int, int], key: object) -> None:
        """``rect`` of ``fbo`` has just been drawn for ``key``: keep a copy when the half drawn
        before it had the same key (``rect`` must start at the target's origin)."""
        if key is None:
            self._drawn = None
            return
        if self._drawn != key:
            self._drawn = key
            return
        x, y, w, h = rect
        if x != 0 or y != 0:
            return
        if self._texture is None or self._texture.size != (w, h):
            self._release_buffers()
            self._texture = self.ctx.texture((w, h), 4)
            self._fbo = self.ctx.framebuffer(color_attachments=[self._texture])
        assert self._fbo is not None
        self._blit(fbo.glo, self._fbo.glo, w, h, 0, 0, False)
        fbo.use()
        self._key = key

    def forget(self) -> None:
        """Keep nothing (the character or the skeleton changed)."""
        self._key = None
        self._drawn = None

    def _release_buffers(self) -> None:
        for obj in (self._fbo, self._texture):
            if obj is not None:
                obj.release()
        self._fbo = self._texture = None
        self._key = None

    def release(self) -> None:
        """Free the GL objects (the context stays the caller's)."""
        self._release_buffers()
        self._drawn = None


__all__ = ["HalfCache"]
