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
    glyph coverage in alpha, ``padding`` transparent pixels around the ink box."""
    font = label_font(pixel_size)
    x0, y0, x1, y1 = font.getbbox(text or " ")
    width = max(1, int(x1 - x0) + 2 * padding)
    height = max(1, int(y1 - y0) + 2 * padding)
    mask = Image.new("L", (width, height), 0)
    ImageDraw.Draw(mask).text((padding - x0, padding - y0), text, fill=255, font=font)
    rgba = np.empty((height, width, 4), dtype=np.uint8)
    rgba[..., :3] = color
    rgba[..., 3] = np.asarray(mask, dtype=np.uint8)
    return rgba
