"""Repair hints phrased with aDSL layout operators.

The checker measures; this module turns a measurement into the operator call
an agent would write to fix it (``place_on_axis``, ``align_anchors``,
``distribute_along_axis``, ``scale_shape``, joint ``axis``/``limit``).
"""

from __future__ import annotations

import math
import re

import numpy as np

__all__ = [
    "NO_SAFE_FIX",
    "Hint",
    "with_fix",
    "drop_hint",
    "fmt",
    "name_of",
    "place_hint",
    "separation",
    "side_words",
    "unpenetrate_hint",
]

_AXES = "xyz"
NO_SAFE_FIX = "no safe automatic fix"  # said by every hint that leaves the repair to the designer


class Hint(str):
    """A hint's prose that carries its exact repair, ``fix``: statements to
    append to the program (after ``scene = ...``), or None when the repair is a
    design choice. A verdict built from it reports both."""

    fix: str | None

    def __new__(cls, text: str, fix: str | None = None) -> Hint:
        out = super().__new__(cls, text)
        out.fix = fix
        return out

    def prefixed(self, text: str) -> Hint:
        """The same fix after more prose."""
        return Hint(text + self, self.fix)


def with_fix(text: str, code: str | None) -> Hint:
    """``text`` ending with ``code`` (the one statement it suggests), as a :class:`Hint`."""
    return Hint(f"{text}: {code}" if code else text, code)


# (word when a is on the negative side, word when on the positive side)
_SIDE_WORDS = {0: ("left of", "right of"), 1: ("in front of", "behind"), 2: ("below", "above")}


def _decimals(tol: float) -> int:
    """Decimals that show the tolerance itself to within 5 %."""
    d = min(8, max(3, math.ceil(-math.log10(max(tol, 1e-12)))))
    while d < 8 and abs(round(tol, d) - tol) > 0.05 * tol:
        d += 1
    return d


def fmt(x: float, tol: float) -> str:
    """A length printed with enough decimals to compare it with the
    tolerance: 0.0014 against a tolerance of 0.001 prints as ``0.0014``, not
    ``0.001``, so a failure never reads like rounding noise."""
    if not math.isfinite(x):
        return str(x)
    if x != 0 and abs(x) < 1e-3 and tol < 1e-4:
        return f"{x:.3g}"
    d = _decimals(tol)

    def ambiguous(d: int) -> bool:  # the printed value compares with the printed tolerance unlike the true one
        shown, limit = round(abs(x), d), round(tol, d)
        return (shown > limit) != (abs(x) > tol) or (shown == limit and abs(abs(x) - tol) > 1e-9 * tol)

    while d < 8 and ambiguous(d):
        d += 1
    return f"{x:.{d}f}"


def fmt_volume(v: float) -> str:
    return f"{v:.3g}"


_GENERIC = re.compile(r"(part|op)_\d+")  # names the layout operators and booleans generate


def name_of(path: str) -> str:
    """How an agent most likely refers to a part: its last segment, or
    ``scene['books/row/part_2']`` for the generic names layouts and loops
    generate (no variable holds those). A glob names no one part, so it is
    written ``<the parts 'legs/*' matches>``, which no agent takes for a variable."""
    if any(ch in path for ch in "*?["):
        return f"<the parts {path!r} matches>"
    segments = path.split("/")
    if _GENERIC.fullmatch(segments[-1]):
        return f"scene[{path!r}]"
    return segments[-1] or path


def side_words(axis: int, positive: bool) -> str:
    return _SIDE_WORDS[axis][1 if positive else 0]


def separation(a: np.ndarray, b: np.ndarray) -> tuple[int, float, bool]:
    """The axis along which box ``a`` is most clearly apart from box ``b``.

    Returns ``(axis, gap, a_on_positive_side)``; ``gap`` may be <= 0 when the
    boxes overlap on every axis.
    """
    pos = a[0] - b[1]  # a beyond b on +k
    neg = b[0] - a[1]  # a beyond b on -k
    gaps = np.maximum(pos, neg)
    k = int(np.argmax(gaps))
    return k, float(gaps[k]), bool(pos[k] >= neg[k])


def place_hint(a: str, b: str, axis: int, a_positive: bool, gap: float | None = None) -> str:
    """``place_on_axis`` call putting ``a`` flush against ``b`` on its current side."""
    sign = "+" if a_positive else "-"
    extra = f", gap={gap:g}" if gap else ""
    na, nb = names(a, b)
    return f"place_on_axis({na}, {nb}, axis='{sign}{_AXES[axis]}'{extra})"


def drop_hint(a: str, b: str, axis: int, positive: bool) -> str:
    """``drop_onto`` call sliding ``a`` along the signed ``axis`` until its
    surface meets ``b``'s (real surfaces, not boxes)."""
    na, nb = names(a, b)
    return f"drop_onto({na}, {nb}, axis='{'+' if positive else '-'}{_AXES[axis]}')"


def anchors_for(axis: int, a_positive: bool) -> tuple[str, str]:
    """(anchor of a, anchor of b) that meet when a sits on that side of b."""
    lo, hi = {0: ("left", "right"), 1: ("front", "back"), 2: ("bottom", "top")}[axis]
    return (lo, hi) if a_positive else (hi, lo)


def gap_hint(
    a: str,
    b: str,
    a_box: np.ndarray,
    b_box: np.ndarray,
    tol: float,
    dist: float,
    move: np.ndarray | None = None,
) -> tuple[str, str]:
    """(message, hint) for ``a`` standing ``dist`` apart from ``b``.

    ``move`` is the translation of ``a`` that closes the gap (from the
    nearest surface points), used when the boxes alone show no direction.
    """
    k, gap, positive = separation(a_box, b_box)
    na, nb = names(a, b)
    if gap > 0:
        anchor, target = anchors_for(k, positive)
        msg = f"{a} is {fmt(dist, tol)} {side_words(k, positive)} {b} (gap)"
        hint = (
            f"Close the gap with {place_hint(a, b, k, positive)} (moves it along {_AXES[k]} only), "
            f"or align_anchors({na}, {nb}, anchor='{anchor}', target_anchor='{target}') "
            "if it should also be centred; or lengthen it by the gap."
        )
        return msg, hint
    msg = f"{a} is {fmt(dist, tol)} away from {b} (gap)"
    if move is None or not np.any(move):
        return msg, f"Move {na} toward {nb} by {fmt(dist, tol)}, or make it larger so they meet."
    offset = tuple(round(float(v), 6) + 0.0 for v in move)
    k = int(np.argmax(np.abs(move)))  # their boxes overlap: a sloped, curved or rotated surface
    return msg, (f"{drop_hint(a, b, k, bool(move[k] > 0))} slides it until the surfaces touch; or "
                 f"translate_shape({na}, {offset}) brings its nearest point onto {nb}; "
                 "or make it larger so they meet.")  # fmt: skip


def names(a: str, b: str) -> tuple[str, str]:
    """Short names for two parts, kept distinct when their last segments clash."""
    na, nb = name_of(a), name_of(b)
    if na == nb and a != b:  # two parts of one name: the paths tell them apart
        return f"scene[{a!r}]", f"scene[{b!r}]"
    return na, nb


def unpenetrate_hint(a: str, b: str, a_box: np.ndarray, b_box: np.ndarray, inter: np.ndarray | None) -> Hint:
    """Hint to pull ``a`` out of ``b`` along the intersection's thinnest axis."""
    if inter is None:
        inter = np.stack([np.maximum(a_box[0], b_box[0]), np.minimum(a_box[1], b_box[1])])
    ext = inter[1] - inter[0]
    k = int(np.argmin(ext))
    positive = bool((a_box[0, k] + a_box[1, k]) >= (b_box[0, k] + b_box[1, k]))
    return Hint(
        f"Separate them along {_AXES[k]} (the overlap is thinnest there): "
        f"{place_hint(a, b, k, positive)} makes them touch without overlapping; "
        f"or shorten the part that pokes through ({NO_SAFE_FIX}: the exact move was not searched)."
    )
