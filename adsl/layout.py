"""Relational placement and repeated layouts.

Every function returns new trees (translated or rotated copies); inputs never
move. All of them measure the exact boxes of :mod:`adsl.bounds`, so rotated
round parts and booleans touch what they are placed against.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from adsl.asset import Asset, concat_shapes, ensure_asset
from adsl.axes import as_vec3, finite, is_number, non_negative, signed_axis, suggest
from adsl.bounds import _aabb, anchor_fractions
from adsl.errors import DslArgumentError, DslTypeError
from adsl.transforms import rotate_shape, translated

__all__ = [
    "align_centers", "align_anchors", "place_on_axis", "offset_from",
    "distribute_along_axis", "stack_shapes", "grid_shapes", "radial_shapes",
]  # fmt: skip


def _point_or_shape(value: Any, func: str, name: str) -> tuple[np.ndarray | None, Asset | None]:
    if isinstance(value, Asset):
        return None, value
    return as_vec3(value, name, func), None


def _axes_list(axes: Any, func: str) -> list[int]:
    if isinstance(axes, str):
        key = axes.strip().lower()
        items: Iterable[Any] = [key] if key in ("x", "y", "z", "+x", "+y", "+z", "-x", "-y", "-z") else list(key)
    else:
        items = axes
    try:
        return sorted({signed_axis(a, "axes", func)[0] for a in items})
    except TypeError:
        raise DslTypeError(f"{func}: axes must be axis names such as ('x', 'z') or 'xz', got {axes!r}") from None


def align_centers(shape: Asset, target: Any, axes: Any = ("x", "y", "z")) -> Asset:
    """Copy of ``shape`` whose box centre matches ``target``'s (an Asset or a
    point) on the chosen ``axes``; other coordinates are unchanged."""
    func = "align_centers"
    shape = ensure_asset(shape, func)
    point, other = _point_or_shape(target, func, "target")
    if other is not None:
        box = _aabb(other, func)
        point = (box[0] + box[1]) / 2
    own = _aabb(shape, func)
    delta = np.zeros(3)
    for k in _axes_list(axes, func):
        delta[k] = point[k] - (own[0][k] + own[1][k]) / 2
    return translated(shape, delta)


def align_anchors(
    shape: Asset, target: Any, anchor: str = "center", target_anchor: str | None = None, offset: Any = (0, 0, 0)
) -> Asset:
    """Copy of ``shape`` moved so its ``anchor`` lands on ``target``'s
    ``target_anchor`` (default: the same name) or on a point, plus ``offset``."""
    func = "align_anchors"
    shape = ensure_asset(shape, func)
    src_frac = anchor_fractions(anchor, func, "anchor")
    point, other = _point_or_shape(target, func, "target")
    if other is not None:
        name = anchor if not target_anchor else target_anchor
        frac = anchor_fractions(name, func, "target_anchor")
        box = _aabb(other, func)
        point = box[0] + (box[1] - box[0]) * frac
    elif target_anchor is not None:
        raise DslTypeError(f"{func}: target_anchor applies to an Asset target, not to the point {target!r}")
    own = _aabb(shape, func)
    source = own[0] + (own[1] - own[0]) * src_frac
    return translated(shape, point + as_vec3(offset, "offset", func) - source)


def place_on_axis(shape: Asset, target: Any, axis: Any = "+z", gap: float = 0.0) -> Asset:
    """Copy of ``shape`` moved along one axis only so that it sits ``gap``
    beyond ``target`` on the signed ``axis`` (``'+z'``: its bottom on the
    target's top; ``'-x'``: its right side against the target's left side).
    A number target is the boundary coordinate."""
    func = "place_on_axis"
    shape = ensure_asset(shape, func)
    k, s = signed_axis(axis, "axis", func)
    g = non_negative(gap, "gap", func)
    if is_number(target):
        boundary = finite(target, "target", func)
    elif isinstance(target, Asset):
        box = _aabb(target, func)
        boundary = box[1][k] if s > 0 else box[0][k]
    else:
        raise DslTypeError(f"{func}: target must be an Asset or a coordinate number, got {target!r:.60}")
    own = _aabb(shape, func)
    delta = np.zeros(3)
    delta[k] = boundary + s * g - (own[0][k] if s > 0 else own[1][k])
    return translated(shape, delta)


def offset_from(shape: Asset, reference: Any, offset: Sequence[float | None]) -> Asset:
    """Copy of ``shape`` whose box centre is ``reference`` (an Asset's centre,
    a point, or ``None`` for the origin) plus ``offset``; ``None`` entries
    (in either) leave that coordinate unchanged."""
    func = "offset_from"
    shape = ensure_asset(shape, func)
    off = _optional3(offset, func, "offset")
    if reference is None:
        ref: list[float | None] = [0.0, 0.0, 0.0]
    elif isinstance(reference, Asset):
        box = _aabb(reference, func)
        ref = list((box[0] + box[1]) / 2)
    else:
        ref = _optional3(reference, func, "reference")
    own = _aabb(shape, func)
    center = (own[0] + own[1]) / 2
    delta = np.zeros(3)
    for k in range(3):
        if ref[k] is not None and off[k] is not None:
            delta[k] = ref[k] + off[k] - center[k]
    return translated(shape, delta)


def _optional3(value: Any, func: str, name: str) -> list[float | None]:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
        raise DslArgumentError(f"{func}: {name} must have 3 entries (numbers or None), got {value!r}")
    return [None if v is None else finite(v, f"{name}[{i}]", func) for i, v in enumerate(value)]


def _shape_list(shapes: Any, func: str) -> list[Asset]:
    if isinstance(shapes, Asset):
        raise DslTypeError(f"{func}: shapes must be a list of Assets, got a single {shapes.label!r}")
    try:
        items = list(shapes)
    except TypeError:
        raise DslTypeError(f"{func}: shapes must be a list of Assets, got {shapes!r:.60}") from None
    return [ensure_asset(s, func, f"shapes[{i}]") for i, s in enumerate(items)]


def distribute_along_axis(shapes: Iterable[Asset], axis: Any = "+x", spacing: float = 1.0) -> Asset:
    """Container of copies whose centres are ``spacing`` apart along the signed
    ``axis``; the first shape stays fixed, only that axis changes."""
    func = "distribute_along_axis"
    k, s = signed_axis(axis, "axis", func)
    step = non_negative(spacing, "spacing", func)
    items = _shape_list(shapes, func)
    placed, target = [], None
    for shape in items:
        box = _aabb(shape, func)
        c = (box[0][k] + box[1][k]) / 2
        target = c if target is None else target + s * step
        delta = np.zeros(3)
        delta[k] = target - c
        placed.append(translated(shape, delta))
    return concat_shapes(placed, label="Axis Layout")


def stack_shapes(shapes: Iterable[Asset], axis: Any = "+z", gap: float = 0.0) -> Asset:
    """Container of copies stacked along the signed ``axis`` with ``gap``
    between neighbouring boxes; the first shape stays fixed, only that axis changes."""
    func = "stack_shapes"
    k, s = signed_axis(axis, "axis", func)
    g = non_negative(gap, "gap", func)
    items = _shape_list(shapes, func)
    placed, edge = [], None
    for shape in items:
        box = _aabb(shape, func)
        lo, hi = box[0][k], box[1][k]
        delta = np.zeros(3)
        if edge is not None:  # leading face of this one goes `gap` past the previous trailing face
            delta[k] = edge + s * g - (lo if s > 0 else hi)
        edge = (hi if s > 0 else lo) + delta[k]
        placed.append(translated(shape, delta))
    return concat_shapes(placed, label="Axis Layout")


def _plane_axes(plane: Any, func: str) -> tuple[int, int]:
    if not isinstance(plane, str):
        raise DslTypeError(f"{func}: plane must be a string such as 'xy', 'xz' or 'yz', got {plane!r}")
    letters = [c for c in plane.lower() if c in "xyz"]
    if len(letters) != 2 or letters[0] == letters[1] or len(plane.strip()) != 2:
        valid = ["xy", "xz", "yz", "yx", "zx", "zy"]
        raise DslArgumentError(
            f"{func}: plane must name two different axes, one of {valid}, got {plane!r}{suggest(plane, valid)}"
        )
    return "xyz".index(letters[0]), "xyz".index(letters[1])


def _count(value: Any, name: str, func: str) -> int:
    if not is_number(value) or int(value) != value or value <= 0:
        raise DslArgumentError(f"{func}: {name} must be a positive whole number, got {value!r}")
    return int(value)


def grid_shapes(
    shapes: Iterable[Asset],
    rows: int | None = None,
    cols: int | None = None,
    spacing: Any = (1.0, 1.0),
    plane: str = "xy",
    center: Any = (0, 0, 0),
    order: str = "row-major",
) -> Asset:
    """Container of copies whose box centres sit on a ``rows x cols`` lattice
    centred at ``center``: columns advance along +first plane axis, rows
    along -second plane axis (row 0 on the +y side for ``'xy'``)."""
    func = "grid_shapes"
    u, v = _plane_axes(plane, func)
    if is_number(spacing):
        pitch = (finite(spacing, "spacing", func),) * 2
    else:
        vals = list(spacing) if hasattr(spacing, "__len__") and not isinstance(spacing, str) else None
        if vals is None or len(vals) != 2:
            raise DslArgumentError(f"{func}: spacing must be a number or 2 numbers (u, v), got {spacing!r}")
        pitch = (finite(vals[0], "spacing[0]", func), finite(vals[1], "spacing[1]", func))
    c = as_vec3(center, "center", func)
    key = order.strip().lower() if isinstance(order, str) else order
    if key not in ("row-major", "column-major"):
        raise DslArgumentError(
            f"{func}: order must be 'row-major' or 'column-major', got {order!r}"
            f"{suggest(order, ['row-major', 'column-major'])}"
        )
    items = _shape_list(shapes, func)
    n = len(items)
    if rows is None and cols is None:
        rows, cols = 1, max(n, 1)
    elif rows is None:
        cols = _count(cols, "cols", func)
        rows = max(1, math.ceil(n / cols))
    elif cols is None:
        rows = _count(rows, "rows", func)
        cols = max(1, math.ceil(n / rows))
    else:
        rows, cols = _count(rows, "rows", func), _count(cols, "cols", func)
        if rows * cols < n:
            raise DslArgumentError(f"{func}: {rows} rows x {cols} cols hold {rows * cols} shapes, got {n}")
    placed = []
    for i, shape in enumerate(items):
        row, col = divmod(i, cols) if key == "row-major" else divmod(i, rows)[::-1]
        target = c.copy()
        target[u] += (col - (cols - 1) / 2) * pitch[0]
        target[v] += ((rows - 1) / 2 - row) * pitch[1]
        box = _aabb(shape, func)
        placed.append(translated(shape, target - (box[0] + box[1]) / 2))
    return concat_shapes(placed, label="Grid Shapes")


_RADIAL_ZERO = {0: np.array([0, 1.0, 0]), 1: np.array([0, 0, 1.0]), 2: np.array([1.0, 0, 0])}


def radial_shapes(
    shapes: Iterable[Asset],
    radius: float,
    axis: Any = "+z",
    center: Any = (0, 0, 0),
    start_angle: float = 0.0,
    sweep: float = 360.0,
    *,
    rotate_with_layout: bool = False,
    rotation_offset: float = 0.0,
) -> Asset:
    """Container of copies whose box centres are evenly spaced on a circle of
    ``radius`` around the signed ``axis`` through ``center`` (angles in degrees).

    Zero degrees lies on +x for a z axis, +y for an x axis, +z for a y axis;
    positive angles turn right-handed about the signed axis. A full 360 sweep
    does not repeat the first slot; a partial arc includes both ends. With
    ``rotate_with_layout`` each copy is first turned about its own centre by
    its slot angle plus ``rotation_offset``.
    """
    func = "radial_shapes"
    r = non_negative(radius, "radius", func)
    k, s = signed_axis(axis, "axis", func)
    c = as_vec3(center, "center", func)
    start = finite(start_angle, "start_angle", func)
    arc = finite(sweep, "sweep", func)
    extra = finite(rotation_offset, "rotation_offset", func)
    normal = np.zeros(3)
    normal[k] = s
    first = _RADIAL_ZERO[k]
    second = np.cross(normal, first)
    items = _shape_list(shapes, func)
    n = len(items)
    if n <= 1:
        step = 0.0
    else:
        step = arc / (n if abs(abs(arc) - 360.0) <= 1e-9 else n - 1)
    placed = []
    for i, shape in enumerate(items):
        theta = start + i * step
        if rotate_with_layout:
            shape = rotate_shape(shape, axis=normal, angle=theta + extra)
        t = math.radians(theta)
        target = c + r * (math.cos(t) * first + math.sin(t) * second)
        box = _aabb(shape, func)
        placed.append(translated(shape, target - (box[0] + box[1]) / 2))
    return concat_shapes(placed, label="Radial Shapes")
