"""Pictures for textures and decals: checked RGBA arrays, built-in patterns, PNG.

A picture is an ``(h, w, 4)`` ``uint8`` array (sRGB colour and alpha). It
comes from three places, and all three end up the same checked array:

* ``picture("wood")``: a built-in pattern drawn here with numpy
  (``checker``, ``wood``, ``fabric``, ``brushed_metal``, ``screen``, and
  ``label`` with a ``text=``);
* a numpy array the program made: ``(h, w, 3)`` or ``(h, w, 4)``, ``uint8``
  (0..255) or float (0..1);
* an image the host passed in (``adsl-mcp``'s ``pictures`` argument, ``adsl run
  --picture name=file.png``): ``picture("painting")`` returns it.

Every picture is at most :data:`MAX_SIDE` pixels a side; a scene holds at most
:data:`MAX_PICTURES` distinct pictures and :data:`MAX_PICTURE_BYTES` of them.
The scene decoder checks these bounds again on the trusted side.
"""

from __future__ import annotations

import functools
import struct
import zlib
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from adsl.axes import color3, suggest
from adsl.errors import DslArgumentError, DslTypeError

__all__ = [
    "MAX_SIDE",
    "MAX_PICTURES",
    "MAX_PICTURE_BYTES",
    "PATTERNS",
    "as_picture",
    "picture",
    "picture_names",
    "provide_pictures",
    "check_pictures",
    "decode_image",
    "png_bytes",
]

MAX_SIDE = 1024  # pixels on a side of one picture
MAX_PICTURES = 64  # distinct pictures in one scene
MAX_PICTURE_BYTES = 32 * 1024 * 1024  # all of a scene's pictures, as RGBA: eight 1024² pictures
PATTERNS = ("checker", "wood", "fabric", "brushed_metal", "screen", "label")

_host: Mapping[str, np.ndarray] = MappingProxyType({})


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def as_picture(value: Any, name: str = "picture", func: str = "picture") -> np.ndarray:
    """``value`` as a read-only ``(h, w, 4)`` uint8 RGBA array; a clear error otherwise."""
    where = f"{func}: {name}"
    if not isinstance(value, np.ndarray):
        raise DslTypeError(
            f"{where} must be a numpy array of shape (h, w, 3) or (h, w, 4), or a picture name "
            f"({', '.join(PATTERNS)}{_host_listing()}), got {type(value).__name__} {value!r:.60}"
        )
    if value.ndim != 3 or value.shape[2] not in (3, 4):
        raise DslArgumentError(f"{where} has shape {value.shape}; it must be (h, w, 3) RGB or (h, w, 4) RGBA")
    h, w = value.shape[:2]
    if not (1 <= h <= MAX_SIDE and 1 <= w <= MAX_SIDE):
        raise DslArgumentError(
            f"{where} is {w} x {h} pixels; each side must be 1 to {MAX_SIDE} (shrink it, e.g. picture[::2, ::2])"
        )
    if value.dtype == np.uint8:
        rgba = value
    elif value.dtype.kind == "f":
        if not np.isfinite(value).all():
            raise DslArgumentError(f"{where} holds NaN or infinite values; a float picture needs values in 0..1")
        lo, hi = float(value.min()), float(value.max())
        if lo < 0.0 or hi > 1.0:
            raise DslArgumentError(
                f"{where} has float values from {lo:g} to {hi:g}; float pictures are 0..1 "
                "(divide 0..255 values by 255, or pass a uint8 array)"
            )
        rgba = np.round(value * 255.0).astype(np.uint8)
    else:
        raise DslArgumentError(f"{where} has dtype {value.dtype}; use uint8 (0..255) or float (0..1)")
    if rgba.shape[2] == 3:
        rgba = np.concatenate([rgba, np.full((h, w, 1), 255, np.uint8)], axis=2)
    return _readonly(rgba.astype(np.uint8, copy=True))


def provide_pictures(pictures: Mapping[str, Any]) -> None:
    """Make the host's pictures available to :func:`picture` by name (the
    sandbox and the CLI call this before a program runs)."""
    global _host
    _host = MappingProxyType(check_pictures(pictures))


def check_pictures(pictures: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The host's pictures as checked RGBA arrays: names a program can write,
    at most MAX_PICTURES of them and MAX_PICTURE_BYTES in all."""
    if not isinstance(pictures, Mapping):
        raise DslArgumentError(f"pictures must be a mapping of name to image, got {type(pictures).__name__}")
    if len(pictures) > MAX_PICTURES:
        raise DslArgumentError(f"pictures has {len(pictures)} images; at most {MAX_PICTURES}")
    out = {}
    for name, value in pictures.items():
        if not (isinstance(name, str) and name.isidentifier() and len(name) <= 64) or name in PATTERNS:
            raise DslArgumentError(
                f"pictures: name {str(name)[:80]!r} must be a Python identifier of at most 64 "
                f"characters and not a built-in pattern ({', '.join(PATTERNS)})"
            )
        out[name] = as_picture(value, f"pictures[{name!r}]", "pictures")
    total = sum(a.nbytes for a in out.values())
    if total > MAX_PICTURE_BYTES:
        raise DslArgumentError(
            f"pictures take {total} bytes as RGBA, more than the {MAX_PICTURE_BYTES} allowed; "
            "pass fewer or smaller images"
        )
    return out


def picture_names() -> list[str]:
    """The built-in pattern names, then the host's pictures."""
    return [*PATTERNS, *_host]


def _host_listing() -> str:
    return f"; the host passed {', '.join(map(repr, _host))}" if _host else ""


def picture(name: str, *, size: int = 256, color=None, background=None, text: str | None = None) -> np.ndarray:
    """A picture by name: a built-in pattern or an image the host passed.

    Parameters
    ----------
    name : ``'checker'``, ``'wood'``, ``'fabric'``, ``'brushed_metal'``, ``'screen'``,
        ``'label'``, or a host picture's name
    size : int
        Pixels on the long side of a built-in pattern (16 to 1024).
    color, background : RGB in [0, 1], optional
        The pattern's main and second colour (wood: light and dark grain;
        label: text and paper; checker: the two squares; fabric: the thread).
    text : str
        The words of a ``'label'`` (up to 60 characters, ``\\n`` for a new line).
    """
    f = "picture"
    if not isinstance(name, str):
        raise DslTypeError(f"{f}: name must be a string ({', '.join(picture_names())}), got {name!r:.60}")
    if name in _host:
        return _host[name]
    if name not in PATTERNS:
        raise DslArgumentError(
            f"{f}: unknown picture {name!r}; built-in patterns are {', '.join(PATTERNS)}"
            f"{_host_listing() or '; the host passed no pictures'}" + suggest(name, picture_names())
        )
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or not 16 <= size <= MAX_SIDE:
        raise DslArgumentError(f"{f}: size must be a whole number of pixels from 16 to {MAX_SIDE}, got {size!r}")
    fg = None if color is None else color3(color, "color", f)
    bg = None if background is None else color3(background, "background", f)
    if name == "label":
        if not isinstance(text, str) or not text.strip():
            raise DslArgumentError(f"{f}: a 'label' needs text='...', the words to print on it, got {text!r}")
        if len(text) > 60:
            raise DslArgumentError(f"{f}: label text is {len(text)} characters; at most 60")
        return _readonly(_label(text, int(size), fg or (0.1, 0.1, 0.12), bg or (0.96, 0.94, 0.88)))
    if text is not None:
        raise DslArgumentError(f"{f}: text= is only for 'label', not {name!r}")
    return _pattern(name, int(size), fg, bg)


# -- built-in patterns ------------------------------------------------------------------------


def _rgba(rgb: np.ndarray) -> np.ndarray:
    """(h, w, 3) floats in 0..1 as opaque RGBA uint8."""
    h, w = rgb.shape[:2]
    out = np.empty((h, w, 4), np.uint8)
    out[..., :3] = np.round(np.clip(rgb, 0.0, 1.0) * 255.0)
    out[..., 3] = 255
    return out


def _noise(h: int, w: int, cells: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """(h, w) smooth value noise in 0..1 from a random grid of ``cells``, smoothly
    interpolated and periodic, so a picture made of it tiles without seams."""
    grid = rng.random(cells)
    y = np.arange(h) * cells[0] / h
    x = np.arange(w) * cells[1] / w
    iy, ix = y.astype(int), x.astype(int)
    ty, tx = y - iy, x - ix
    sy, sx = ty * ty * (3 - 2 * ty), tx * tx * (3 - 2 * tx)
    iy1, ix1 = (iy + 1) % cells[0], (ix + 1) % cells[1]
    a, b = grid[np.ix_(iy, ix)], grid[np.ix_(iy, ix1)]
    c, d = grid[np.ix_(iy1, ix)], grid[np.ix_(iy1, ix1)]
    top = a + (b - a) * sx
    return top + ((c + (d - c) * sx) - top) * sy[:, None]


def _mix(a, b, t: np.ndarray) -> np.ndarray:
    return np.asarray(a)[None, None, :] * (1.0 - t[..., None]) + np.asarray(b)[None, None, :] * t[..., None]


@functools.lru_cache(maxsize=32)
def _pattern(name: str, size: int, fg, bg) -> np.ndarray:
    rng = np.random.default_rng(26)  # the same picture in every run
    n = size
    if name == "checker":
        k = np.arange(n) * 8 // n
        t = ((k[:, None] + k[None, :]) % 2).astype(float)
        rgb = _mix(fg or (0.1, 0.1, 0.1), bg or (0.92, 0.92, 0.92), t)
    elif name == "wood":
        # Grain along u: growth rings of a flat-sawn board, wobbling, with fine pores.
        y = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
        # long, gently drifting grain: the rings bend slowly along u and a little across it
        wobble = 0.35 * _noise(n, n, (4, 2), rng) + 0.05 * _noise(n, n, (24, 3), rng)
        rings = (y * 11.0 + wobble * 2.5) % 1.0
        t = np.clip(np.abs(rings - 0.5) * 2.0, 0.0, 1.0) ** 3
        pores = _noise(n, n, (n // 2, 6), rng)
        t = np.clip(0.8 * t + 0.25 * (pores - 0.5) + 0.1, 0.0, 1.0)
        rgb = _mix(fg or (0.78, 0.58, 0.37), bg or (0.52, 0.33, 0.18), t)
    elif name == "fabric":
        # A plain weave: threads over and under, each shaded round, with slubs.
        threads = 32
        p = np.linspace(0.0, threads, n, endpoint=False)
        cell, frac = p.astype(int), p % 1.0
        over = (cell[:, None] + cell[None, :]) % 2 == 0
        across = np.sin(np.pi * frac)[None, :] * np.ones((n, 1))
        along = np.sin(np.pi * frac)[:, None] * np.ones((1, n))
        shade = np.where(over, along, across)
        slub = _noise(n, n, (threads, 4), rng)
        t = 0.55 + 0.35 * shade + 0.15 * (slub - 0.5)
        base = np.asarray(fg or (0.45, 0.5, 0.6))
        rgb = base[None, None, :] * t[..., None] if bg is None else _mix(bg, base, np.clip(t, 0.0, 1.0))
    elif name == "brushed_metal":
        streaks = rng.random((n, 1)) * 0.6 + _noise(n, n, (n // 2, 2), rng) * 0.4
        t = 0.75 + 0.2 * (streaks - 0.5) + 0.1 * _noise(n, n, (2, 2), rng)
        rgb = np.asarray(fg or (0.78, 0.79, 0.81))[None, None, :] * t[..., None]
    else:  # screen: a desktop, 16:10, with a window and a taskbar
        h = max(16, round(n * 10 / 16))
        y = np.linspace(0.0, 1.0, h)[:, None] * np.ones((1, n))
        x = np.ones((h, 1)) * np.linspace(0.0, 1.0, n)[None, :]
        top, bottom = np.asarray(fg or (0.1, 0.35, 0.75)), np.asarray(bg or (0.55, 0.2, 0.6))
        rgb = _mix(top, bottom, 0.6 * y + 0.4 * x)
        rgb[(y > 0.92)] = (0.12, 0.12, 0.14)  # taskbar
        win = (x > 0.18) & (x < 0.72) & (y > 0.16) & (y < 0.78)
        rgb[win] = (0.96, 0.96, 0.97)
        rgb[win & (y < 0.22)] = (0.25, 0.27, 0.32)  # title bar
        for row in range(6):  # lines of "text"
            y0 = 0.28 + row * 0.07
            rgb[win & (y > y0) & (y < y0 + 0.025) & (x > 0.22) & (x < 0.68 - 0.05 * (row % 3))] = (0.55, 0.57, 0.6)
        for k in range(4):  # icons on the left
            y0 = 0.1 + k * 0.14
            rgb[(x > 0.04) & (x < 0.1) & (y > y0) & (y < y0 + 0.08)] = (0.95, 0.8 - 0.15 * k, 0.3 + 0.15 * k)
    return _readonly(_rgba(rgb))


def _fill(contours: list[np.ndarray], h: int, w: int) -> np.ndarray:
    """(h, w) coverage in 0..1 of polygons (pixel units, y down) by the even-odd rule,
    from 4 sample rows per pixel row and 4 sample columns per pixel."""
    sub = 4
    rows = (np.arange(h * sub) + 0.5) / sub
    inside = np.zeros((h * sub, w * sub + 1), np.int32)
    edges = np.concatenate([np.stack([c, np.roll(c, -1, axis=0)], axis=1) for c in contours if len(c) > 2])
    (x0, y0), (x1, y1) = edges[:, 0].T, edges[:, 1].T
    ylo, yhi = np.minimum(y0, y1), np.maximum(y0, y1)
    for k in range(len(edges)):  # each edge toggles the rows it crosses, right of its crossing
        if yhi[k] == ylo[k]:
            continue
        r0, r1 = np.searchsorted(rows, ylo[k]), np.searchsorted(rows, yhi[k])
        if r0 >= r1:
            continue
        ys = rows[r0:r1]
        xs = x0[k] + (ys - y0[k]) * (x1[k] - x0[k]) / (y1[k] - y0[k])
        cols = np.clip(np.ceil(xs * sub - 0.5).astype(int), 0, w * sub)
        np.add.at(inside, (np.arange(r0, r1), cols), 1)
    covered = (np.cumsum(inside, axis=1)[:, :-1] % 2).astype(np.float32)
    return covered.reshape(h, sub, w, sub).mean(axis=(1, 3))


def _label(text: str, size: int, ink, paper) -> np.ndarray:
    """Words centred on paper, with a thin border, ``size`` pixels on the long side."""
    from adsl.text import text_profile

    lines = text.count("\n") + 1
    profile = text_profile(text, 1.0, align="center")
    lo, hi = profile.bounds
    tw, th = float(hi[0] - lo[0]), float(hi[1] - lo[1])
    aspect = max((tw + 0.8) / (th + 0.8 * lines), 0.25)
    w, h = (size, max(16, round(size / aspect))) if aspect >= 1 else (max(16, round(size * aspect)), size)
    scale = min(0.84 * w / tw, 0.7 * h / th)
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    contours = [
        np.column_stack([(c[:, 0] - cx) * scale + w / 2, h / 2 - (c[:, 1] - cy) * scale]) for c in profile.contours()
    ]
    t = _fill(contours, h, w)
    border = max(1, min(w, h) // 40)
    frame = np.zeros((h, w), bool)
    frame[border : 2 * border, border:-border] = frame[-2 * border : -border, border:-border] = True
    frame[border:-border, border : 2 * border] = frame[border:-border, -2 * border : -border] = True
    t = np.maximum(t, frame)
    return _rgba(_mix(paper, ink, t))


# -- files --------------------------------------------------------------------------------------


def decode_image(data: bytes, name: str = "picture") -> np.ndarray:
    """A PNG, JPEG or WebP file from the host as a checked RGBA picture; the size
    is read from the header and refused before any pixel is decoded."""
    import io

    from PIL import Image, UnidentifiedImageError

    if not isinstance(data, (bytes, bytearray)) or not data:
        raise DslArgumentError(f"{name}: expected the bytes of a PNG or JPEG file, got {type(data).__name__}")
    try:
        with Image.open(io.BytesIO(data)) as img:
            if img.format not in ("PNG", "JPEG", "WEBP"):
                raise DslArgumentError(f"{name} is a {img.format} image; pass PNG, JPEG or WebP")
            w, h = img.size
            if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
                raise DslArgumentError(f"{name} is {w} x {h} pixels; each side must be 1 to {MAX_SIDE} (scale it down)")
            rgba = np.asarray(img.convert("RGBA"))
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        if isinstance(exc, DslArgumentError):
            raise
        raise DslArgumentError(f"{name} is not a readable PNG, JPEG or WebP image ({exc})") from None
    return as_picture(rgba, name, "pictures")


def png_bytes(rgba: np.ndarray) -> bytes:
    """An (h, w, 4) or (h, w, 3) uint8 array as the bytes of a PNG file (deterministic)."""
    a = np.ascontiguousarray(rgba, dtype=np.uint8)
    h, w, c = a.shape
    rows = np.concatenate([np.zeros((h, 1), np.uint8), a.reshape(h, w * c)], axis=1)  # filter 0 on every row

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", w, h, 8, 6 if c == 4 else 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + chunk(b"IEND", b"")
    )
