"""Text images for the frame label, rendered with Pillow and drawn in GL as a texture.

The same font and pixel size on every machine that has it, so the studio and the
command line produce the same label: DejaVu Sans Bold from the system
(``fonts-dejavu-core``), else the copy matplotlib ships, else Pillow's built-in font.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

FONT_FILE = "DejaVuSans-Bold.ttf"
_SYSTEM_FONT_DIRS = (
    Path("/usr/share/fonts/truetype/dejavu"),
    Path("/usr/share/fonts/dejavu"),
    Path("/usr/share/fonts/TTF"),
)

FontLike = ImageFont.FreeTypeFont | ImageFont.ImageFont


def font_path() -> Path | None:
    """Where DejaVu Sans Bold is found, or None (then Pillow's default font is used)."""
    for folder in _SYSTEM_FONT_DIRS:
        if (folder / FONT_FILE).is_file():
            return folder / FONT_FILE
    try:
        import matplotlib

        bundled = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / FONT_FILE
    except ImportError:  # matplotlib is a dependency, but the renderer must not need it
        return None
    return bundled if bundled.is_file() else None


@functools.lru_cache(maxsize=16)
def label_font(pixel_size: int) -> FontLike:
    """The label font at ``pixel_size`` pixels (em height)."""
    path = font_path()
    if path is not None:
        return ImageFont.truetype(str(path), pixel_size)
    return ImageFont.load_default(pixel_size)


def text_image(
    text: str, pixel_size: int, color: tuple[int, int, int], padding: int = 2
) -> npt.NDArray[np.uint8]:
    """``(H, W, 4)`` RGBA image of ``text``, row 0 at the top: ``color`` everywhere, the
    glyph coverage in alpha, ``padding`` transparent pixels around the ink box.

    Each character is rendered once per size and kept (:func:`_glyph`); a text is
    composed from them, each at its pen position rounded to a whole pixel (advances
    and kerning from the font). A new frame number then costs a few array copies
    instead of a FreeType layout, which matters in a viewport that labels every frame.
    """
    coverage = _composed_coverage(text or " ", pixel_size)
    height, width = coverage.shape
    rgba = np.empty((height + 2 * padding, width + 2 * padding, 4), dtype=np.uint8)
    rgba[...] = (*color, 0)
    rgba[padding:padding + height, padding:padding + width, 3] = coverage
    return rgba


@functools.lru_cache(maxsize=256)
def _glyph(char: str, pixel_size: int) -> tuple[npt.NDArray[np.uint8], int, int]:
    """One character's coverage and the offset of its top-left pixel from the pen position
    on the baseline: ``(mask (h, w), dx, dy)`` (an empty mask for a blank character)."""
    font = label_font(pixel_size)
    x0, y0, x1, y1 = (int(v) for v in font.getbbox(char, anchor="ls"))
    if x1 <= x0 or y1 <= y0:
        return np.zeros((0, 0), dtype=np.uint8), 0, 0
    mask = Image.new("L", (x1 - x0, y1 - y0), 0)
    ImageDraw.Draw(mask).text((-x0, -y0), char, fill=255, font=font, anchor="ls")
    out = np.asarray(mask, dtype=np.uint8).copy()
    out.flags.writeable = False
    return out, x0, y0


def _composed_coverage(text: str, pixel_size: int) -> npt.NDArray[np.uint8]:
    """The ink box of ``text`` as glyph coverage ``(h, w)``, at least 1 x 1."""
    font = label_font(pixel_size)
    if not isinstance(font, ImageFont.FreeTypeFont):
        return _whole_coverage(text, font)  # a bitmap font has no anchors; it is small anyway
    placed = []
    for i, char in enumerate(text):
        mask, dx, dy = _glyph(char, pixel_size)
        if mask.size:
            placed.append((mask, _pen_position(text[:i], pixel_size) + dx, dy))
    if not placed:
        return np.zeros((1, 1), dtype=np.uint8)
    left = min(x for _m, x, _y in placed)
    top = min(y for _m, _x, y in placed)
    right = max(x + m.shape[1] for m, x, _y in placed)
    bottom = max(y + m.shape[0] for m, _x, y in placed)
    out = np.zeros((bottom - top, right - left), dtype=np.uint8)
    for mask, x, y in placed:
        region = out[y - top:y - top + mask.shape[0], x - left:x - left + mask.shape[1]]
        np.maximum(region, mask, out=region)
    return out


@functools.lru_cache(maxsize=4096)
def _pen_position(prefix: str, pixel_size: int) -> int:
    """Where the next character after ``prefix`` starts: its advance (with kerning), rounded
    (frame numbers share their prefixes, so most are remembered)."""
    return round(label_font(pixel_size).getlength(prefix))


def _whole_coverage(text: str, font: FontLike) -> npt.NDArray[np.uint8]:
    x0, y0, x1, y1 = font.getbbox(text)
    width, height = max(1, int(x1 - x0)), max(1, int(y1 - y0))
    mask = Image.new("L", (width, height), 0)
    ImageDraw.Draw(mask).text((-x0, -y0), text, fill=255, font=font)
    return np.asarray(mask, dtype=np.uint8)
