"""Colours: background parsing, part-ID palette, highlight and ghost styles."""

from __future__ import annotations

import colorsys
from collections.abc import Sequence

import numpy as np

from adsl.errors import DslArgumentError

__all__ = [
    "parse_color",
    "id_palette",
    "srgb_to_linear",
    "HIGHLIGHT_RGB",
    "GHOST_RGB",
    "GHOST_ALPHA",
]

#: The part(s) picked by ``highlight=``: a vivid orange no ghost can reach.
HIGHLIGHT_RGB = (1.0, 0.32, 0.02)
#: Everything else under ``highlight=``: pale blue-grey, mostly see-through.
GHOST_RGB = (0.74, 0.78, 0.84)
GHOST_ALPHA = 0.22

# Golden-ratio hue steps spread any number of hues around the wheel; the
# (saturation, value) cycle separates neighbours that land on similar hues.
_GOLDEN = 0.618033988749895
_SV_LEVELS = ((0.85, 0.95), (0.65, 0.70), (0.95, 0.60), (0.45, 0.90))


def parse_color(value, *, argument: str = "background") -> tuple[int, int, int]:
    """An RGB uint8 triple from a colour name, ``#rrggbb``, or a 3-sequence.

    Sequences of floats in [0, 1] are scaled to 0..255; sequences with any
    value above 1 are taken as 0..255 already.
    """
    if isinstance(value, str):
        from PIL import ImageColor

        try:
            rgb = ImageColor.getrgb(value)
        except ValueError:
            raise DslArgumentError(
                f"{argument}: unknown colour {value!r}; use a name like 'white', '#rrggbb' or an (r, g, b) tuple"
            ) from None
        return tuple(int(c) for c in rgb[:3])
    try:
        seq = [float(c) for c in value]
    except TypeError:
        raise DslArgumentError(f"{argument}: expected a colour name or an (r, g, b) tuple, got {value!r}") from None
    if len(seq) not in (3, 4) or not all(np.isfinite(seq)) or min(seq) < 0 or max(seq) > 255:
        raise DslArgumentError(f"{argument}: expected 3 values in [0, 1] or [0, 255], got {value!r}")
    scale = 255.0 if max(seq[:3]) <= 1.0 else 1.0
    return tuple(int(round(c * scale)) for c in seq[:3])


def id_palette(n: int, avoid: Sequence[Sequence[int]] = ()) -> list[tuple[int, int, int]]:
    """``n`` distinct, saturated uint8 colours, the same for the same ``n``.

    Colours within 60 (RGB distance) of anything in ``avoid`` (the
    background, black) are skipped, so every colour in a parts image maps
    back to exactly one part.
    """
    avoid_arr = np.asarray(list(avoid) + [(0, 0, 0)], dtype=float).reshape(-1, 3)
    out: list[tuple[int, int, int]] = []
    seen: set[tuple[int, int, int]] = set()
    i = 0
    while len(out) < n:
        hue = (0.02 + i * _GOLDEN) % 1.0
        s, v = _SV_LEVELS[(i // 7) % len(_SV_LEVELS)]
        # Past a few hundred parts the cycle repeats; nudge value so colours stay unique.
        v = max(0.3, v - 0.03 * (i // (7 * len(_SV_LEVELS))))
        rgb = tuple(int(round(c * 255)) for c in colorsys.hsv_to_rgb(hue, s, v))
        i += 1
        if rgb in seen or np.sqrt(((avoid_arr - rgb) ** 2).sum(axis=1)).min() < 60:
            if i > 50 * n + 1000:  # cannot happen for sane n; never loop forever
                raise DslArgumentError(f"id_palette: cannot find {n} distinct colours")
            continue
        seen.add(rgb)
        out.append(rgb)
    return out


def srgb_to_linear(rgb: Sequence[float]) -> np.ndarray:
    """Display colour in [0, 1] to the linear value pyrender's shader wants.

    The shader lights in linear space and encodes its output with a 1/2.2
    gamma, so the inverse here makes a fully lit face show its authored colour.
    """
    return np.clip(np.asarray(rgb, dtype=np.float64), 0.0, 1.0) ** 2.2
