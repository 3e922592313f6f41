"""Frame labels composed from cached glyphs look like Pillow's own rendering of the text."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, ImageDraw, ImageFont

from app.render.text import label_font, text_image


def _pillow_coverage(text: str, pixel_size: int) -> np.ndarray:
    font = label_font(pixel_size)
    x0, y0, x1, y1 = font.getbbox(text)
    mask = Image.new("L", (int(x1 - x0), int(y1 - y0)), 0)
    ImageDraw.Draw(mask).text((-x0, -y0), text, fill=255, font=font)
    return np.asarray(mask, dtype=np.int64)


@pytest.mark.parametrize("pixel_size", [12, 35, 54])
@pytest.mark.parametrize("text", ["0", "4", "16", "28", "2751", "4.5", "-12"])
def test_composed_labels_match_pillow_to_a_pixel(text: str, pixel_size: int) -> None:
    if not isinstance(label_font(pixel_size), ImageFont.FreeTypeFont):
        pytest.skip("no FreeType font here: labels are drawn whole")
    image = text_image(text, pixel_size, (10, 20, 30), padding=2)
    assert image.dtype == np.uint8 and image.shape[2] == 4
    assert np.all(image[..., :3] == (10, 20, 30))
    assert image[:2, :, 3].max() == 0 and image[-2:, :, 3].max() == 0, "transparent padding"
    composed = image[2:-2, 2:-2, 3].astype(np.int64)
    whole = _pillow_coverage(text, pixel_size)
    # Glyph pen positions are rounded to whole pixels: at most a column apart.
    assert composed.shape[0] == whole.shape[0]
    assert abs(composed.shape[1] - whole.shape[1]) <= 1
    assert abs(int(composed.sum()) - int(whole.sum())) <= 0.02 * whole.sum()
    if composed.shape == whole.shape:
        assert np.mean(composed != whole) < 0.05


def test_different_texts_give_different_labels() -> None:
    four, twenty_eight = text_image("4", 35, (0, 0, 0)), text_image("28", 35, (0, 0, 0))
    assert four.shape[1] < twenty_eight.shape[1]
    assert text_image("", 35, (0, 0, 0)).shape[2] == 4
