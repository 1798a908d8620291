"""Text as a 2D profile: ``text_profile("Moby Dick", size=0.02)``.

Glyph outlines come from a bundled subset of DejaVu Sans (Latin-1 and common
punctuation; licence in ``adsl/fonts/LICENSE-DejaVu.txt``) read with
fontTools. Quadratic and cubic curve segments are flattened into the
profile's polygons; TrueType draws outer contours clockwise and holes
counter-clockwise, so reversing every contour and filling by positive
winding gives letters with their holes (o, e, B, 8). Letters advance by the
font's widths (no kerning).
"""

from __future__ import annotations

import functools
from importlib import resources
from types import MappingProxyType

import numpy as np
from manifold3d import CrossSection

from adsl.axes import positive
from adsl.errors import DslArgumentError, DslTypeError
from adsl.profiles import Profile

__all__ = ["text_profile"]

_FONT = "DejaVuSans.ttf"
_MAX_CHARS = 500
_ALIGN = ("left", "center", "right")


@functools.cache
def _ttfont():
    from fontTools.ttLib import TTFont

    with resources.files("adsl").joinpath("fonts", _FONT).open("rb") as fh:
        return TTFont(fh, lazy=False)


@functools.cache
def _glyphs():
    return _ttfont().getGlyphSet()


@functools.cache
def _font():
    font = _ttfont()
    glyphs = font.getGlyphSet()
    cmap = font.getBestCmap()
    cap = _glyph_outline(cmap[ord("H")], 8)
    cap_height = max(float(c[:, 1].max()) for c in cap)
    return glyphs, cmap, cap_height


@functools.lru_cache(maxsize=1024)
def _glyph_outline(name: str, steps: int) -> tuple[np.ndarray, ...]:
    from fontTools.pens.basePen import BasePen

    glyphs = _glyphs()

    class Flattener(BasePen):
        def __init__(self):
            super().__init__(glyphs)
            self.contours: list[list[tuple[float, float]]] = []
            self.current: list[tuple[float, float]] = []

        def _moveTo(self, p):
            self.current = [p]

        def _lineTo(self, p):
            self.current.append(p)

        def _curveToOne(self, p1, p2, p3):
            p0 = np.array(self._getCurrentPoint())
            t = np.linspace(0, 1, steps + 1)[1:, None]
            pts = (
                (1 - t) ** 3 * p0
                + 3 * (1 - t) ** 2 * t * np.array(p1)
                + 3 * (1 - t) * t * t * np.array(p2)
                + t**3 * np.array(p3)
            )
            self.current.extend(map(tuple, pts))

        def _qCurveToOne(self, p1, p2):
            p0 = np.array(self._getCurrentPoint())
            t = np.linspace(0, 1, steps + 1)[1:, None]
            pts = (1 - t) ** 2 * p0 + 2 * (1 - t) * t * np.array(p1) + t * t * np.array(p2)
            self.current.extend(map(tuple, pts))

        def _closePath(self):
            if len(self.current) >= 3:
                self.contours.append(self.current)
            self.current = []

        _endPath = _closePath

    pen = Flattener()
    glyphs[name].draw(pen)
    return tuple(np.array(c[::-1], dtype=np.float64) for c in pen.contours)


def text_profile(text: str, size: float, *, align: str = "left", line_spacing: float = 1.4) -> Profile:
    """The letters of ``text`` as one Profile, for ``extrude`` (raised or, with
    ``boolean_difference``, engraved lettering) or ``revolve``.

    Parameters
    ----------
    text : str
        Up to 500 characters; ``\\n`` starts a new line. Latin-1 letters, digits
        and punctuation; other characters are refused by name.
    size : float, scene units
        Height of a capital letter (an ``H`` is exactly ``size`` tall).
    align : ``'left'``, ``'center'`` or ``'right'``
        Where the lines start: the first line's baseline is y = 0, and x = 0 is
        its left end, its middle or its right end.
    line_spacing : float
        Distance between baselines, in multiples of ``size``.
    """
    f = "text_profile"
    if not isinstance(text, str):
        raise DslTypeError(f"{f}: text must be a string, got {text!r:.80}")
    if not text.strip():
        raise DslArgumentError(f"{f}: text has no visible characters, got {text!r}")
    if len(text) > _MAX_CHARS:
        raise DslArgumentError(f"{f}: text is {len(text)} characters; at most {_MAX_CHARS}")
    s = positive(size, "size", f)
    if align not in _ALIGN:
        raise DslArgumentError(f"{f}: align must be one of {', '.join(map(repr, _ALIGN))}, got {align!r}")
    spacing = positive(line_spacing, "line_spacing", f)
    cmap = _font()[1]
    missing = sorted({ch for ch in text if ch != "\n" and ord(ch) not in cmap})
    if missing:
        raise DslArgumentError(
            f"{f}: the bundled font has no glyph for {', '.join(repr(c) for c in missing)}; it covers Latin-1 "
            f"letters, digits and common punctuation"
        )
    record = {"text": {"text": text, "size": s, "align": align, "line_spacing": spacing}}

    def draw(segments: int) -> CrossSection:
        return text_section(text, s, align, spacing, steps=max(3, segments // 8))

    # a letter's bowl is about half a capital's height across
    return Profile("drawn", (draw, MappingProxyType(record), s / 2))


def text_section(text: str, size: float, align: str, spacing: float, steps: int) -> CrossSection:
    """The letters as a CrossSection, each curve segment in ``steps`` pieces."""
    glyphs, cmap, cap = _font()
    scale = size / cap
    contours: list[np.ndarray] = []
    for row, line in enumerate(text.split("\n")):
        x, placed = 0.0, []
        for ch in line:
            name = cmap[ord(ch)]
            placed.extend(c + (x, 0.0) for c in _glyph_outline(name, steps))
            x += glyphs[name].width
        shift = {"left": 0.0, "center": -x / 2, "right": -x}[align]
        y = -row * spacing * cap
        contours.extend((c + (shift, y)) * scale for c in placed)
    return CrossSection(contours) if contours else CrossSection()
