"""Exact bounds, anchors and support queries.

Every query sees the actual solids: primitives analytically under any affine
transform (a rotated sphere's box is the box of its ellipsoid), booleans
through their evaluated manifold, and jointed children posed at their
``initial`` value. Results are new arrays in the shape's own frame.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from adsl.asset import Asset, ensure_asset
from adsl.axes import parse_axis, suggest
from adsl.errors import DslArgumentError, DslTypeError
from adsl.walks import exact_box, posed_leaves

__all__ = [
    "leaves", "shape_aabb", "shape_min", "shape_max", "shape_size", "shape_center",
    "shape_anchor", "shape_support", "shape_bounds_along", "shape_extent_along",
    "anchor_fractions", "ANCHOR_TOKENS",
]  # fmt: skip

ANCHOR_TOKENS = {
    "left": (0, 0.0), "right": (0, 1.0),
    "front": (1, 0.0), "back": (1, 1.0),
    "bottom": (2, 0.0), "top": (2, 1.0),
}  # fmt: skip
_CENTER_WORDS = ("center", "centre", "middle")
_ANCHOR_SYNONYMS = {"under": "bottom", "below": "bottom", "lower": "bottom", "base": "bottom", "up": "top", "upper": "top", "above": "top", "over": "top", "rear": "back", "behind": "back"}  # fmt: skip


def leaves(node: Asset) -> list[tuple[Asset, np.ndarray | None]]:
    """Every leaf solid below ``node`` with its joint pose at ``initial``
    (``None`` when not moved). Boolean operands are inside their boolean."""
    return posed_leaves(node)


def _aabb(shape: Any, func: str) -> np.ndarray:
    shape = ensure_asset(shape, func)
    out = exact_box(shape)
    if out is None:
        raise DslArgumentError(
            f"{func}: {shape.label!r} has no geometry (an empty Asset or an empty boolean "
            f"result); attach a primitive before querying or placing it"
        )
    return out


def shape_aabb(shape: Asset) -> tuple[np.ndarray, np.ndarray]:
    """Exact world axis-aligned box ``(min, max)`` of every solid in ``shape``."""
    box = _aabb(shape, "shape_aabb")
    return box[0].copy(), box[1].copy()


def shape_min(shape: Asset) -> np.ndarray:
    """Minimum corner of :func:`shape_aabb`."""
    return _aabb(shape, "shape_min")[0].copy()


def shape_max(shape: Asset) -> np.ndarray:
    """Maximum corner of :func:`shape_aabb`."""
    return _aabb(shape, "shape_max")[1].copy()


def shape_size(shape: Asset) -> np.ndarray:
    """Edge lengths ``max - min`` of :func:`shape_aabb`."""
    box = _aabb(shape, "shape_size")
    return box[1] - box[0]


def shape_center(shape: Asset) -> np.ndarray:
    """Centre of :func:`shape_aabb`."""
    box = _aabb(shape, "shape_center")
    return (box[0] + box[1]) / 2


def anchor_fractions(anchor: Any, func: str = "shape_anchor", name: str = "anchor") -> np.ndarray:
    """Box fractions (0, 0.5 or 1 per axis) of an anchor such as ``'left_front_top'``."""
    if not isinstance(anchor, str):
        raise DslTypeError(f"{func}: {name} must be a string such as 'top' or 'left_front_bottom', got {anchor!r}")
    text = anchor.strip().lower()
    frac = np.full(3, 0.5)
    seen: dict[int, str] = {}
    for token in text.replace("-", "_").replace(" ", "_").split("_"):
        if not token or token in _CENTER_WORDS:
            continue
        if token not in ANCHOR_TOKENS:
            valid = list(ANCHOR_TOKENS) + ["center"]
            raise DslArgumentError(
                f"{func}: {name} {anchor!r} has unknown token {token!r}; combine "
                f"{', '.join(valid)} with '_' (e.g. 'left_front_top'){suggest(_ANCHOR_SYNONYMS.get(token, token), valid)}"
            )
        k, f = ANCHOR_TOKENS[token]
        if k in seen and seen[k] != token:
            raise DslArgumentError(
                f"{func}: {name} {anchor!r} names both {seen[k]!r} and {token!r} on the {'xyz'[k]} axis"
            )
        seen[k] = token
        frac[k] = f
    return frac


def shape_anchor(shape: Asset, anchor: str = "center") -> np.ndarray:
    """A named point of the AABB: faces (``top``), edges (``left_top``),
    corners (``right_back_bottom``); unnamed axes use the centre."""
    frac = anchor_fractions(anchor)
    box = _aabb(shape, "shape_anchor")
    return box[0] + (box[1] - box[0]) * frac


def _support(shape: Asset, direction: np.ndarray, func: str) -> tuple[float, np.ndarray]:
    """Support value and point of ``shape`` along unit ``direction``."""
    shape = ensure_asset(shape, func)
    d = direction[None, :]
    values, points = [], []
    for leaf, pose in posed_leaves(shape):
        found = leaf._leaf.leaf_support(leaf, d, pose)
        if found is not None:
            values.append(float(found[0][0]))
            points.append(found[1][0])
    if not values:
        raise DslArgumentError(f"{func}: {shape.label!r} has no geometry to query")
    vals = np.array(values)
    best = vals.max()
    tie = vals >= best - 1e-9 * max(1.0, float(np.abs(vals).max()))
    # Several solids touching the same supporting plane: report the middle of them.
    pts = np.array(points)[tie]
    return float(best), (pts.min(axis=0) + pts.max(axis=0)) / 2


def shape_support(shape: Asset, direction: Any) -> np.ndarray:
    """The point of ``shape`` farthest along ``direction`` (``'+z'`` or a vector).

    Where a whole face or edge is extreme, the middle of it is returned.
    """
    return _support(shape, parse_axis(direction, "direction", "shape_support"), "shape_support")[1]


def shape_bounds_along(shape: Asset, direction: Any) -> tuple[float, float]:
    """``(lo, hi)``: the extent of ``shape`` projected on the unit ``direction``."""
    d = parse_axis(direction, "direction", "shape_bounds_along")
    hi = _support(shape, d, "shape_bounds_along")[0]
    lo = -_support(shape, -d, "shape_bounds_along")[0]
    return lo, hi


def shape_extent_along(shape: Asset, direction: Any) -> float:
    """Length of ``shape`` projected on the unit ``direction``."""
    lo, hi = shape_bounds_along(shape, direction)
    return hi - lo
