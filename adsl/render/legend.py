"""The key of a parts-mode image: a number on each visible part and a legend of swatches and names.

ID colours of neighbouring parts can be close (two greens); the numbers
drawn on the parts tell them apart where the colours alone would not. The
per-view images stay pure ID images (every pixel one part's colour); only
the contact sheet carries the key.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["MAX_KEYED", "keyed_views", "legend_panel", "mark_parts", "numbered"]

MAX_KEYED = 40  # parts numbered and listed; the rest are counted on the panel
MIN_MARK_PIXELS = 30  # a part showing fewer pixels than this in a view gets no number there
MAX_NAME = 34  # characters of a path shown; longer ones keep their end
_PANEL_RGB = (250, 250, 250)
_INK = (20, 20, 20)

RGB = Sequence[int]


def numbered(legend: Mapping[str, RGB]) -> dict[str, int]:
    """Part path -> its number (1-based, in legend order) for the first ``MAX_KEYED`` parts."""
    return {path: k for k, path in enumerate(list(legend)[:MAX_KEYED], 1)}


def _font(size_px: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size_px)
    except TypeError:  # Pillow < 10.1 or no FreeType: the fixed bitmap font
        return ImageFont.load_default()


def mark_parts(tile: np.ndarray, legend: Mapping[str, RGB], numbers: Mapping[str, int]) -> np.ndarray:
    """``tile`` with each numbered part's number drawn at its most interior visible pixel."""
    from PIL import Image, ImageDraw
    from scipy.ndimage import distance_transform_edt

    codes = (tile[..., 0].astype(np.int64) << 16) | (tile[..., 1].astype(np.int64) << 8) | tile[..., 2]
    present, counts = np.unique(codes, return_counts=True)
    visible = dict(zip(present.tolist(), counts.tolist(), strict=True))
    image = Image.fromarray(tile)
    draw = ImageDraw.Draw(image, "RGBA")
    font = _font(max(9, tile.shape[0] // 36))
    taken: list[tuple[float, float, float, float]] = []  # tags already drawn: later ones do not cover them
    for path, number in numbers.items():
        r, g, b = (int(c) for c in legend[path])
        code = (r << 16) | (g << 8) | b
        if visible.get(code, 0) < MIN_MARK_PIXELS:
            continue
        ys, xs = np.nonzero(codes == code)
        y0, x0 = ys.min(), xs.min()
        crop = np.zeros((ys.max() - y0 + 3, xs.max() - x0 + 3), dtype=bool)
        crop[ys - y0 + 1, xs - x0 + 1] = True
        inner = distance_transform_edt(crop)
        cy, cx = np.unravel_index(int(np.argmax(inner)), inner.shape)
        _tag(draw, (x0 + cx - 1, y0 + cy - 1), str(number), font, taken)
    return np.asarray(image)


def _tag(draw, at: tuple[int, int], text: str, font, taken: list) -> None:
    """A small white label with dark text centred on ``at``, unless it would cover one in ``taken``."""
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    w, h = right - left, bottom - top
    x, y = at[0] - w / 2, at[1] - h / 2
    pad = max(1, h // 4)
    box = (x - pad, y - pad, x + w + pad, y + h + pad)
    if any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in taken):
        return
    taken.append(box)
    draw.rectangle(box, fill=(255, 255, 255, 225), outline=(*_INK, 255))
    draw.text((x - left, y - top), text, fill=(*_INK, 255), font=font)


def legend_panel(legend: Mapping[str, RGB], numbers: Mapping[str, int], height: int) -> np.ndarray:
    """A panel at least ``height`` pixels tall: one row per numbered part (number, swatch, path),
    in as many columns as fit that height (at most two: a short sheet gets a taller panel), and a
    count of the parts not listed."""
    from PIL import Image, ImageDraw

    font_px = max(11, min(18, height // 34))
    font = _font(font_px)
    row = int(font_px * 1.5)
    pad = font_px
    lines = [(numbers[p], p if len(p) <= MAX_NAME else "..." + p[-(MAX_NAME - 3) :], legend[p]) for p in numbers]
    rest = len(legend) - len(lines)
    per_column = max(1, (height - 2 * pad - (row if rest else 0)) // row, -(-len(lines) // 2))
    columns = max(1, -(-len(lines) // per_column))
    height = max(height, 2 * pad + per_column * row + (row if rest else 0))
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    text_w = max((probe.textlength(f"{n:>2}  {name}", font=font) for n, name, _ in lines), default=0.0)
    column_w = int(text_w + 2.2 * font_px + pad)
    width = columns * column_w + pad
    if rest:
        width = max(width, int(probe.textlength(f"+ {rest} more parts (see the legend data)", font=font)) + 2 * pad)
    panel = Image.new("RGB", (width, height), _PANEL_RGB)
    draw = ImageDraw.Draw(panel)
    for k, (number, name, rgb) in enumerate(lines):
        c, r = divmod(k, per_column)
        x, y = pad + c * column_w, pad + r * row
        swatch = (x, y + 2, x + int(1.4 * font_px), y + font_px + 2)
        draw.rectangle(swatch, fill=tuple(int(v) for v in rgb), outline=_INK)
        draw.text((swatch[2] + font_px // 2, y), f"{number:>2}  {name}", fill=_INK, font=font)
    if rest:
        draw.text((pad, height - pad - font_px), f"+ {rest} more parts (see the legend data)", fill=_INK, font=font)
    return np.asarray(panel)


def keyed_views(images: Sequence[np.ndarray], legend: Mapping[str, RGB]) -> list[np.ndarray]:
    """Views sent one by one: each with its parts numbered, then the key panel as one more image."""
    numbers = numbered(legend)
    marked = [mark_parts(np.asarray(im), legend, numbers) for im in images]
    return [*marked, legend_panel(legend, numbers, marked[0].shape[0])]
