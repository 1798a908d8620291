"""2D profiles: outlines (with holes) that extrude, revolve, loft and sweep turn into solids.

A :class:`Profile` is an immutable value: ``Polygon``, ``Circle`` and
``Rectangle`` make one, ``offset_profile`` grows or shrinks one, and
``profile_union`` / ``profile_difference`` / ``profile_intersection`` (also the
operators ``a | b``, ``a - b``, ``a & b``) combine them. Curved outlines are
kept exact until a solid is tessellated, so they follow the evaluation
tolerance like ``Cylinder`` does. Every constructor checks its result at the
default tolerance: a profile that is empty, self-intersecting or of zero
area is refused where it is made, not later inside the geometry kernel.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from manifold3d import CrossSection, JoinType, OpType

from adsl.axes import finite, is_number, non_negative, positive
from adsl.curves import point_array
from adsl.errors import DslArgumentError, DslTypeError
from adsl.tessellation import DEFAULT_TOLERANCE, circle_segments

__all__ = [
    "Circle",
    "Polygon",
    "Profile",
    "Rectangle",
    "as_profile",
    "offset_profile",
    "polygon",
    "profile_difference",
    "profile_intersection",
    "profile_union",
]


def _segments(radius: float, tolerance: float) -> int:
    """Segments per turn of an arc of ``radius``: each curve its own count, from its size."""
    return circle_segments(radius, tolerance)


def _sag(radius: float, tolerance: float) -> float:
    return radius * (1.0 - math.cos(math.pi / _segments(radius, tolerance))) if radius > 0 else 0.0


class Profile:
    """A region of the plane: one or more outlines, each possibly with holes.

    Build one with ``Polygon``, ``Circle``, ``Rectangle``, ``offset_profile``
    or by combining profiles with ``|`` (union), ``-`` (difference) and ``&``
    (intersection). ``area`` and ``bounds`` are measured at the default
    tolerance; ``contours()`` gives the tessellated outlines.
    """

    __slots__ = ("_args", "_cache", "_op")

    def __init__(self, op: str, args: tuple) -> None:
        self._op = op
        self._args = args
        self._cache: dict[float, CrossSection] = {}

    # -- tessellation ------------------------------------------------------------
    def cross_section(self, tolerance: float | None = None) -> CrossSection:
        """The manifold3d ``CrossSection`` with curves tessellated to ``tolerance``."""
        tol = DEFAULT_TOLERANCE if tolerance is None else tolerance
        cs = self._cache.get(tol)
        if cs is None:
            cs = _build(self._op, self._args, tol)
            self._cache[tol] = cs
        return cs

    def contours(self, tolerance: float | None = None) -> list[np.ndarray]:
        """Tessellated outlines as ``(k, 2)`` arrays: outer ones counter-clockwise, holes clockwise."""
        return [np.asarray(c, dtype=np.float64) for c in self.cross_section(tolerance).to_polygons()]

    def deviation(self, tolerance: float | None = None) -> float:
        """Largest gap between the tessellated and the true outline (0 for polygons)."""
        return _curve_deviation(self, DEFAULT_TOLERANCE if tolerance is None else tolerance)

    @property
    def area(self) -> float:
        """Enclosed area (holes subtracted)."""
        return float(self.cross_section().area())

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(min, max)`` corners of the profile's box, each ``(2,)``."""
        b = self.cross_section().bounds()
        return np.array(b[:2], dtype=np.float64), np.array(b[2:], dtype=np.float64)

    @property
    def pieces(self) -> int:
        """Number of separate regions."""
        return len(self.cross_section().decompose())

    @property
    def has_holes(self) -> bool:
        """True when some outline is a hole."""
        return any(_signed_area(c) < 0 for c in self.contours())

    # -- combination ---------------------------------------------------------------
    def __or__(self, other: Any) -> Profile:
        return profile_union(self, other)

    __add__ = __or__

    def __sub__(self, other: Any) -> Profile:
        return profile_difference(self, other)

    def __and__(self, other: Any) -> Profile:
        return profile_intersection(self, other)

    def __repr__(self) -> str:
        lo, hi = self.bounds
        return f"Profile({self._op}, area={self.area:.6g}, box=({lo[0]:g}, {lo[1]:g})..({hi[0]:g}, {hi[1]:g}))"

    def describe(self) -> dict:
        """A JSON-safe record of how the profile was made."""
        if self._op == "polygon":
            outer, holes = self._args
            return {"polygon": outer.tolist(), "holes": [h.tolist() for h in holes]}
        if self._op == "circle":
            r, c = self._args
            return {"circle": {"radius": r, "center": c.tolist()}}
        if self._op == "rectangle":
            size, c, r = self._args
            return {"rectangle": {"size": size.tolist(), "center": c.tolist(), "radius": r}}
        if self._op == "offset":
            base, delta = self._args
            return {"offset": {"profile": base.describe(), "delta": delta}}
        if self._op == "drawn":  # made by another module (adsl.text): it keeps its own record
            return dict(self._args[1])
        return {self._op: [p.describe() for p in self._args]}


def _curve_radius(p: Profile) -> float:
    """Radius of the largest tessellated arc in the profile (0: only straight edges)."""
    if p._op == "circle":
        return p._args[0]
    if p._op == "rectangle":
        return p._args[2]
    if p._op == "offset":
        return max(_curve_radius(p._args[0]), abs(p._args[1]))
    if p._op == "polygon":
        return 0.0
    if p._op == "drawn":
        return p._args[2]
    return max(_curve_radius(q) for q in p._args)


def _curve_deviation(p: Profile, tolerance: float) -> float:
    """Largest chord sag over the profile's arcs, each tessellated for its own radius."""
    if p._op in ("circle", "rectangle", "drawn"):
        return _sag(_curve_radius(p), tolerance)
    if p._op == "offset":
        return max(_curve_deviation(p._args[0], tolerance), _sag(abs(p._args[1]), tolerance))
    if p._op == "polygon":
        return 0.0
    return max(_curve_deviation(q, tolerance) for q in p._args)


def _build(op: str, args: tuple, tolerance: float) -> CrossSection:
    if op == "polygon":
        outer, holes = args
        cs = CrossSection([outer])
        return cs if not holes else cs - CrossSection(list(holes))
    if op == "circle":
        r, c = args
        return CrossSection.circle(r, _segments(r, tolerance)).translate(tuple(c))
    if op == "rectangle":
        size, c, r = args
        if r == 0:
            return CrossSection.square(tuple(size), True).translate(tuple(c))
        inner = size / 2 - r
        n = _segments(r, tolerance)
        disks = [
            CrossSection.circle(r, n).translate((sx * inner[0] + c[0], sy * inner[1] + c[1]))
            for sx in (-1, 1)
            for sy in (-1, 1)
        ]
        return CrossSection.batch_hull(disks)
    if op == "drawn":  # (draw(segments) -> CrossSection, record, largest curve radius)
        return args[0](_segments(args[2], tolerance))
    if op == "offset":
        base, delta = args
        return (
            base.cross_section(tolerance)
            .offset(delta, JoinType.Round, 2.0, _segments(abs(delta), tolerance))
            .simplify()
        )
    parts = [p.cross_section(tolerance) for p in args]
    mode = {"union": OpType.Add, "difference": OpType.Subtract, "intersection": OpType.Intersect}[op]
    return CrossSection.batch_boolean(parts, mode)


# -- checks ------------------------------------------------------------------------
def _signed_area(c: np.ndarray) -> float:
    x, y = c[:, 0], c[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _crossing(c: np.ndarray) -> tuple[int, int, np.ndarray] | None:
    """The first pair of non-adjacent edges of the closed outline ``c`` that
    touch or cross, as (i, j, a point near the contact), else None."""
    n = len(c)
    a, b = c, np.roll(c, -1, axis=0)
    scale = max(1e-300, float(np.ptp(c, axis=0).max()))
    eps = 1e-12 * scale * scale
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))
    i, j = i[keep], j[keep]
    if not len(i):
        return None

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    ai, bi, aj, bj = a[i], b[i], a[j], b[j]
    o1, o2 = orient(ai, bi, aj), orient(ai, bi, bj)
    o3, o4 = orient(aj, bj, ai), orient(aj, bj, bi)
    s1 = np.where(np.abs(o1) <= eps, 0, np.sign(o1)) * np.where(np.abs(o2) <= eps, 0, np.sign(o2))
    s2 = np.where(np.abs(o3) <= eps, 0, np.sign(o3)) * np.where(np.abs(o4) <= eps, 0, np.sign(o4))
    boxes = (np.minimum(ai, bi) <= np.maximum(aj, bj) + 1e-12 * scale).all(axis=1) & (
        np.minimum(aj, bj) <= np.maximum(ai, bi) + 1e-12 * scale
    ).all(axis=1)
    hit = np.flatnonzero((s1 <= 0) & (s2 <= 0) & boxes)
    if not len(hit):
        return None
    k = int(hit[0])
    return int(i[k]), int(j[k]), (ai[k] + bi[k] + aj[k] + bj[k]) / 4


def _outline(points: Any, func: str, name: str) -> np.ndarray:
    """A checked simple outline, counter-clockwise, without a repeated closing point."""
    c = point_array(points, func, name)
    scale = max(1e-300, float(np.ptp(c, axis=0).max()))
    if len(c) > 3 and np.linalg.norm(c[0] - c[-1]) <= 1e-12 * scale:
        c = c[:-1]  # a closing repeat of the first point is fine
    step = np.linalg.norm(c - np.roll(c, -1, axis=0), axis=1)
    dup = np.flatnonzero(step <= 1e-12 * scale)
    if len(dup):
        k = int(dup[0])
        raise DslArgumentError(
            f"{func}: {name}[{k}] and {name}[{(k + 1) % len(c)}] are the same point "
            f"{tuple(c[k].tolist())}; remove the repeat"
        )
    hit = _crossing(c)
    if hit is not None:
        i, j, near = hit
        n = len(c)
        raise DslArgumentError(
            f"{func}: {name} is self-intersecting: edge {name}[{i}]->{name}[{(i + 1) % n}] meets edge "
            f"{name}[{j}]->{name}[{(j + 1) % n}] near ({near[0]:.6g}, {near[1]:.6g}); order the points "
            f"so the outline goes around once without crossing itself, or combine simple profiles "
            f"with | and -"
        )
    area = _signed_area(c)
    if abs(area) <= 1e-9 * scale * scale:
        raise DslArgumentError(
            f"{func}: {name} enclose zero area (the points lie on one line, e.g. "
            f"{tuple(c[0].tolist())} .. {tuple(c[-1].tolist())}); give at least three points "
            f"that go around a region"
        )
    c = c if area > 0 else c[::-1].copy()
    c.setflags(write=False)
    return c


def _checked(p: Profile, func: str, what: str) -> Profile:
    cs = p.cross_section()
    if cs.is_empty() or cs.area() <= 0:
        raise DslArgumentError(f"{func}: {what}")
    return p


def as_profile(value: Any, func: str, name: str = "profile") -> Profile:
    """A Profile as is; a list of points as ``Polygon(points)``."""
    if isinstance(value, Profile):
        return value
    if isinstance(value, (str, bytes)) or is_number(value) or value is None:
        raise DslTypeError(
            f"{func}: {name} must be a Profile (Polygon, Circle, Rectangle, ...) or a list of 2D "
            f"points, got {value!r:.80}"
        )
    return polygon(value, (), func, name)


# -- constructors --------------------------------------------------------------------
def _point2(value: Any, name: str, func: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (2,):
        raise DslTypeError(f"{func}: {name} must be 2 numbers (x, y), got {value!r:.80}")
    if not np.isfinite(arr).all():
        raise DslArgumentError(f"{func}: {name} must be finite, got {tuple(arr.tolist())}")
    arr.setflags(write=False)
    return arr


def Polygon(points: Any, holes: Any = ()) -> Profile:
    """A polygon profile through ``points`` (at least 3, in either winding),
    with optional ``holes`` (each a point list inside the outline)."""
    return polygon(points, holes, "Polygon", "points")


def polygon(points: Any, holes: Any, _func: str, _name: str) -> Profile:
    """``Polygon`` with errors attributed to ``_func``'s argument ``_name``."""
    outer = _outline(points, _func, _name)
    if isinstance(holes, (str, bytes)) or is_number(holes) or holes is None:
        raise DslTypeError(f"{_func}: holes must be a list of point lists, got {holes!r:.80}")
    holes = list(holes)
    inner = tuple(_outline(h, _func, f"holes[{k}]") for k, h in enumerate(holes))
    p = Profile("polygon", (outer, inner))
    if inner:
        outer_area = _signed_area(outer)
        for k, h in enumerate(inner):
            cut = (CrossSection([outer]) - CrossSection([h])).area()
            if abs(outer_area - cut - abs(_signed_area(h))) > 1e-6 * outer_area:
                raise DslArgumentError(
                    f"{_func}: holes[{k}] is not inside the outline (it reaches outside it); "
                    f"move it inside, or use profile_difference(outline, hole) to cut across the edge"
                )
        _checked(p, _func, "the holes cover the whole outline; make them smaller")
    return p


def Circle(radius: float, center: Any = (0, 0)) -> Profile:
    """A disk profile of ``radius`` centred at ``center``."""
    r = positive(radius, "radius", "Circle")
    return Profile("circle", (r, _point2(center, "center", "Circle")))


def Rectangle(size: Any, center: Any = (0, 0), radius: float = 0) -> Profile:
    """A rectangle of full side lengths ``size`` (a number for a square),
    centred at ``center``, with corners rounded by ``radius`` when ``radius > 0``."""
    f = "Rectangle"
    if is_number(size):
        s = np.full(2, positive(size, "size", f))
    else:
        s = _point2(size, "size", f).copy()
        if np.any(s <= 0):
            raise DslArgumentError(f"{f}: both size entries must be > 0 (full side lengths), got {tuple(s.tolist())}")
    s.setflags(write=False)
    r = non_negative(radius, "radius", f)
    if r > s.min() / 2 * (1 + 1e-12):
        raise DslArgumentError(f"{f}: radius must be <= min(size)/2 = {s.min() / 2:g}, got {radius!r}")
    return Profile("rectangle", (s, _point2(center, "center", f), min(r, float(s.min()) / 2)))


def offset_profile(profile: Any, delta: float) -> Profile:
    """``profile`` grown outward by ``delta`` (> 0, corners rounded) or shrunk
    inward (< 0); holes shrink as the outline grows."""
    f = "offset_profile"
    base = as_profile(profile, f)
    d = finite(delta, "delta", f)
    if d == 0:
        raise DslArgumentError(f"{f}: delta must be non-zero (> 0 grows, < 0 shrinks), got {delta!r}")
    lo, hi = base.bounds
    return _checked(
        Profile("offset", (base, d)),
        f,
        f"delta={d:g} removes the whole profile (it is at most {float((hi - lo).min()):g} across); shrink by less",
    )


def _profiles(func: str, shapes: tuple, minimum: int) -> tuple[Profile, ...]:
    if len(shapes) == 1 and isinstance(shapes[0], (list, tuple)) and shapes[0] and isinstance(shapes[0][0], Profile):
        shapes = tuple(shapes[0])
    if len(shapes) < minimum:
        raise DslTypeError(f"{func}: needs at least {minimum} profiles, got {len(shapes)}")
    return tuple(as_profile(s, func, f"profiles[{i}]") for i, s in enumerate(shapes))


def profile_union(*profiles: Any) -> Profile:
    """The region covered by any of ``profiles`` (also ``a | b``)."""
    return Profile("union", _profiles("profile_union", profiles, 1))


def profile_difference(base: Any, *cutters: Any) -> Profile:
    """``base`` with every cutter removed (also ``a - b``)."""
    parts = _profiles("profile_difference", (base, *cutters), 1)
    return _checked(
        Profile("difference", parts), "profile_difference", "the cutters remove the whole base profile; nothing is left"
    )


def profile_intersection(*profiles: Any) -> Profile:
    """The region common to every profile (also ``a & b``)."""
    parts = _profiles("profile_intersection", profiles, 1)
    return _checked(
        Profile("intersection", parts),
        "profile_intersection",
        "the profiles do not overlap; their intersection is empty",
    )
