"""Contact sheets and PNG files of rendered views."""

from __future__ import annotations

import io
import math
import os
from collections.abc import Mapping, Sequence

import numpy as np

from adsl.errors import DslArgumentError
from adsl.render.legend import _font, legend_panel, mark_parts, numbered

__all__ = ["compose_grid", "grid_width", "to_png", "save_views"]

_GAP = 4  # pixels between tiles
_GAP_RGB = (200, 200, 200)


def grid_columns(n: int) -> int:
    """Columns of the default grid of ``n`` views (2 x 4 for 8)."""
    return min(n, 4) if n <= 8 else math.ceil(math.sqrt(n))


def grid_width(n: int, tile: int, columns: int | None = None) -> int:
    """Pixel width of a grid of ``n`` square tiles of side ``tile`` (no legend)."""
    columns = min(columns or grid_columns(n), n)
    return columns * tile + (columns - 1) * _GAP


def _images_and_labels(views) -> tuple[list[np.ndarray], list[str]]:
    images = [np.asarray(im) for im in views]
    labels = views.labels() if hasattr(views, "labels") else None
    if labels is None:
        from adsl.render.views import view_caption

        n = len(images)
        labels = [view_caption(k, 360.0 * k / n) for k in range(n)]
    return images, labels


def _label_tile(tile: np.ndarray, text: str) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = Image.fromarray(tile)
    draw = ImageDraw.Draw(image, "RGBA")
    font = _font(max(10, tile.shape[0] // 26))
    pad = max(2, tile.shape[0] // 128)
    left, top, right, bottom = draw.textbbox((2 * pad, 2 * pad), text, font=font)
    # A pale box keeps the caption readable over any part colour.
    draw.rectangle((left - pad, top - pad, right + pad, bottom + pad), fill=(255, 255, 255, 215))
    draw.text((2 * pad, 2 * pad), text, fill=(20, 20, 20, 255), font=font)
    return np.asarray(image)


def compose_grid(
    views_or_images, labels: bool = True, columns: int | None = None, legend: Mapping[str, Sequence[int]] | None = None
) -> np.ndarray:
    """Tile views into one image (2 x 4 for 8 views), each tile captioned
    with its view index and azimuth when ``labels``.

    ``views_or_images`` is a :class:`RenderedViews` or a list of HxWx3 uint8
    images (then azimuths are assumed evenly spaced from 0). A parts-mode
    ``legend`` (path -> ID colour; a RenderedViews brings its own) numbers
    the parts on every tile and adds a panel of swatches and names on the right.
    """
    images, captions = _images_and_labels(views_or_images)
    if legend is None:
        legend = getattr(views_or_images, "legend", None)
    if not images:
        raise DslArgumentError("compose_grid: no images to tile")
    shape = images[0].shape
    if len(shape) != 3 or shape[2] != 3 or any(im.shape != shape for im in images):
        raise DslArgumentError(
            f"compose_grid: images must all be HxWx3 with the same shape, got {sorted({im.shape for im in images})}"
        )
    n = len(images)
    if columns is None:
        columns = grid_columns(n)
    if isinstance(columns, bool) or not isinstance(columns, int) or columns < 1:
        raise DslArgumentError(f"compose_grid: columns must be a positive integer, got {columns!r}")
    columns = min(columns, n)
    rows = math.ceil(n / columns)
    h, w = shape[:2]
    sheet = np.full((rows * h + (rows - 1) * _GAP, columns * w + (columns - 1) * _GAP, 3), _GAP_RGB, dtype=np.uint8)
    numbers = numbered(legend) if legend else {}
    for k, image in enumerate(images):
        tile = image.astype(np.uint8, copy=False)
        if numbers:
            tile = mark_parts(tile, legend, numbers)
        if labels:
            tile = _label_tile(tile, captions[k])
        r, c = divmod(k, columns)
        y, x = r * (h + _GAP), c * (w + _GAP)
        sheet[y : y + h, x : x + w] = tile
    if rows * columns > n:  # empty trailing cells take the first tile's corner colour
        for k in range(n, rows * columns):
            r, c = divmod(k, columns)
            y, x = r * (h + _GAP), c * (w + _GAP)
            sheet[y : y + h, x : x + w] = images[0][0, 0]
    if numbers:
        sheet = _beside(sheet, legend_panel(legend, numbers, sheet.shape[0]))
    return sheet


def _beside(sheet: np.ndarray, panel: np.ndarray) -> np.ndarray:
    """``panel`` to the right of ``sheet`` after a gap, the shorter one padded below."""
    height = max(sheet.shape[0], panel.shape[0])
    out = np.full((height, sheet.shape[1] + _GAP + panel.shape[1], 3), _GAP_RGB, dtype=np.uint8)
    out[: sheet.shape[0], : sheet.shape[1]] = sheet
    out[: panel.shape[0], sheet.shape[1] + _GAP :] = panel
    return out


def to_png(image: np.ndarray, compress_level: int = 6) -> bytes:
    """Encode an HxWx3 (or HxW) uint8 image as PNG bytes."""
    from PIL import Image

    array = np.asarray(image)
    channels_ok = array.ndim == 2 or (array.ndim == 3 and array.shape[2] in (3, 4))
    if array.dtype != np.uint8 or not channels_ok:
        raise DslArgumentError(f"to_png: expected an HxWx3 uint8 image, got shape {array.shape} dtype {array.dtype}")
    buf = io.BytesIO()
    Image.fromarray(array).save(buf, format="PNG", compress_level=compress_level)
    return buf.getvalue()


def save_views(views: Sequence[np.ndarray], out_dir) -> list[str]:
    """Write ``out_dir/views/view_<k>.png`` for each view and
    ``out_dir/views.png`` (the labelled grid); return the paths written,
    views first, grid last."""
    out_dir = os.fspath(out_dir)
    view_dir = os.path.join(out_dir, "views")
    os.makedirs(view_dir, exist_ok=True)
    paths = []
    for k, image in enumerate(views):
        path = os.path.join(view_dir, f"view_{k}.png")
        with open(path, "wb") as fh:
            fh.write(to_png(image))
        paths.append(path)
    grid_path = os.path.join(out_dir, "views.png")
    with open(grid_path, "wb") as fh:
        fh.write(to_png(compose_grid(views)))
    paths.append(grid_path)
    return paths
