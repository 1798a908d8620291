"""The one labelled grid of a render's views that a model is shown."""

from __future__ import annotations

from pathlib import Path
from typing import Any

MAX_COMPOSITE = 2048  # px, longest side of a composite handed to a model


def composite_png(fresh: Any, folder: Path, count: int, legend: dict | None = None, compress_level: int = 3) -> bytes:
    """The views as a grid PNG (parts mode: with the parts' key), scaled to at
    most MAX_COMPOSITE pixels; from ``fresh`` (a RenderedViews) when in hand,
    else from ``folder/<i>.png`` and the stored ``legend``.

    Large views are first shrunk by a whole factor (a box filter, cheap)
    while the grid stays at least MAX_COMPOSITE wide, so the final smooth
    resize works on a quarter of the pixels; the captions scale with the
    tiles, so they look the same. Parts-mode views keep every pixel (their
    key finds each part by its exact colour)."""
    import dataclasses

    import numpy as np
    from PIL import Image as PILImage

    from adsl.render.grid import compose_grid, grid_width, to_png

    if fresh is not None:
        images, legend = list(fresh.images), getattr(fresh, "legend", None)
    else:
        images = [np.asarray(PILImage.open(folder / f"{i}.png").convert("RGB")) for i in range(count)]
    tile = images[0].shape[1]
    factor = 1
    while not legend and grid_width(len(images), tile // (factor + 1)) >= MAX_COMPOSITE:
        factor += 1
    if factor > 1:
        images = [np.asarray(PILImage.fromarray(im).reduce(factor)) for im in images]
    if fresh is not None:
        grid = compose_grid(dataclasses.replace(fresh, images=images, size=images[0].shape[1]))
    else:
        grid = compose_grid(images, legend=legend)
    scale = MAX_COMPOSITE / max(grid.shape[:2])
    if scale < 1:  # keep the image a model sees within sane pixel and byte budgets
        size = (round(grid.shape[1] * scale), round(grid.shape[0] * scale))
        grid = np.asarray(PILImage.fromarray(grid).resize(size, PILImage.LANCZOS))
    return to_png(grid, compress_level=compress_level)
