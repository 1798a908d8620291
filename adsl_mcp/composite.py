"""The one labelled grid of a render's views that a model is shown."""

from __future__ import annotations

from pathlib import Path
from typing import Any

MAX_COMPOSITE = 2048  # px, longest side of a composite handed to a model


def composite_png(fresh: Any, folder: Path, count: int, legend: dict | None = None) -> bytes:
    """The views as a grid PNG (parts mode: with the parts' key), scaled to at
    most MAX_COMPOSITE pixels; from ``fresh`` (a RenderedViews) when in hand,
    else from ``folder/<i>.png`` and the stored ``legend``."""
    import numpy as np
    from PIL import Image as PILImage

    from adsl.render import compose_grid, to_png

    if fresh is not None:
        grid = compose_grid(fresh)
    else:
        grid = compose_grid([np.asarray(PILImage.open(folder / f"{i}.png").convert("RGB")) for i in range(count)],
                            legend=legend)
    scale = MAX_COMPOSITE / max(grid.shape[:2])
    if scale < 1:  # keep the image a model sees within sane pixel and byte budgets
        size = (round(grid.shape[1] * scale), round(grid.shape[0] * scale))
        grid = np.asarray(PILImage.fromarray(grid).resize(size, PILImage.LANCZOS))
    return to_png(grid)
