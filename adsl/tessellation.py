"""Tessellation: segment counts and cached unit templates within a tolerance.

Primitive meshes come from cached unit templates mapped by the primitive's
affine matrix (no kernel call per part).

One visual tolerance sets every segment count: the chord error, the largest
gap between a tessellated curve and the true one, in scene units. The
``tolerance`` argument is that chord error relative to a reference radius of
4 cm (``REFERENCE_RADIUS``), so the default 0.005 allows 0.2 mm: a fifth of a
pixel when a 1 m asset fills a 1024-pixel view and about half a pixel in a
close-up of a 40 cm lamp shade, and the layer height of a 3D print. Each
curve then gets the segments its own radius needs (:func:`circle_segments`):
a 3 mm wire ring is cheap and a 40 cm shade smooth, and a 4 cm part keeps the
32 segments it had when the tolerance was relative to each radius. Counts
stay within ``MIN_SEGMENTS`` (so a tiny rod still reads round) and
``MAX_SEGMENTS`` (so a huge one cannot cost millions of triangles; its
deviation then grows past the chord error, and every part reports its true
deviation to the checks). A solid's ``resolution=`` overrides the count.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from manifold3d import CrossSection, Manifold

from adsl.errors import DslArgumentError
from adsl.meshes import mesh_arrays

__all__ = [
    "DEFAULT_TOLERANCE",
    "Template",
    "check_resolution",
    "check_tolerance",
    "chord_error",
    "circle_segments",
    "local_tolerance",
    "cone_template",
    "revolved_counts",
    "revolved_template",
    "rounded_template",
    "segments_for",
    "unit_template",
]

DEFAULT_TOLERANCE = 0.005
REFERENCE_RADIUS = 0.04  # scene units (m): the chord error is tolerance * this
MIN_SEGMENTS = 12
MAX_SEGMENTS = 256
MAX_RESOLUTION = 1024
_MAX_SEGMENTS = 512  # the sphere search's cap


def chord_error(tolerance: float) -> float:
    """The visual tolerance in scene units: largest gap allowed between a
    tessellated curve and the true one."""
    return tolerance * REFERENCE_RADIUS


def local_tolerance(tolerance: float, radius: float) -> float:
    """The chord error of ``tolerance`` relative to a curve of ``radius``
    (scene units), within what ``MIN_SEGMENTS``..``MAX_SEGMENTS`` can reach."""
    rel = chord_error(tolerance) / max(float(radius), 1e-300)
    return float(min(max(rel, 1.0 - math.cos(math.pi / MAX_SEGMENTS)), 1.0 - math.cos(math.pi / MIN_SEGMENTS)))


def circle_segments(radius: float, tolerance: float, resolution: int | None = None) -> int:
    """Segments (a multiple of 4, so a circle's extremes are vertices and its
    box exact) of a full circle of ``radius`` within the chord error; a given
    ``resolution`` wins."""
    if resolution is not None:
        return int(resolution)
    return _circle_segments(local_tolerance(tolerance, radius))


def check_resolution(resolution, func: str) -> int | None:
    """``resolution=`` of a curved solid: ``None`` (from the size) or segments
    per full turn, a multiple of 4 from 8 to ``MAX_RESOLUTION``."""
    if resolution is None:
        return None
    if (
        isinstance(resolution, bool)
        or not isinstance(resolution, (int, np.integer))
        or not (8 <= resolution <= MAX_RESOLUTION and resolution % 4 == 0)
    ):
        raise DslArgumentError(
            f"{func}: resolution is the number of segments per full turn of its curves, a multiple of 4 from 8 "
            f"to {MAX_RESOLUTION} (e.g. 64), or None to choose it from the size; got {resolution!r}"
        )
    return int(resolution)


def check_tolerance(tolerance: float) -> float:
    t = float(tolerance)
    if not (math.isfinite(t) and 1e-5 <= t <= 0.2):
        raise DslArgumentError(
            f"evaluate: tolerance is the chord error relative to a {REFERENCE_RADIUS * 100:g} cm radius (the default "
            f"{DEFAULT_TOLERANCE:g} allows {chord_error(DEFAULT_TOLERANCE) * 1000:g} mm) and must be in [1e-05, 0.2], "
            f"got {tolerance!r}"
        )
    return t


class Template(NamedTuple):
    """A tessellated unit solid: its mesh, its largest gap to the true surface
    (relative to the unit size) and the same solid as a manifold."""

    vertices: np.ndarray
    faces: np.ndarray
    deviation: float
    manifold: Manifold


@lru_cache(maxsize=1024)
def segments_for(kind: str, tolerance: float) -> int:
    """Circular segment count (a multiple of 4) keeping ``kind``'s relative
    tessellation error within ``tolerance``."""
    n = _circle_segments(tolerance)
    if kind in ("cylinder", "cone"):  # flat facets: only the rim polygon deviates
        return n
    while n < _MAX_SEGMENTS and unit_template("sphere", n).deviation > tolerance:
        n += 4
    return n


def _circle_segments(tolerance: float) -> int:
    """Segments (a multiple of 4, at most the cap) of a regular polygon
    inscribed in a unit circle whose chord sag ``1 - cos(pi / n)`` is within ``tolerance``."""
    n = 4 * max(2, math.ceil(math.pi / math.acos(1.0 - min(tolerance, 0.5)) / 4 - 1e-9))
    return min(n, _MAX_SEGMENTS)


def _sag(n: int) -> float:
    return 1.0 - math.cos(math.pi / n)


def revolved_counts(
    kind: str, ratio: float, scale: float, tolerance: float, resolution: int | None = None
) -> tuple[int, int]:
    """(around, profile) segment counts of a torus, capsule or tube whose unit
    shape is stretched by ``scale``: the chord error is split between the
    profile's arcs and the revolution at the widest radius."""
    if resolution is not None:
        return resolution, resolution
    if kind == "tube":
        return circle_segments(scale, tolerance), 0
    if kind == "torus":  # unit major radius 1, minor ``ratio``
        return (circle_segments(scale * (1 + ratio), tolerance / 2), circle_segments(scale * ratio, tolerance / 2))
    n = circle_segments(scale, tolerance / 2)  # capsule of unit radius
    return n, n


@lru_cache(maxsize=256)
def revolved_template(kind: str, ratio: float, n: int, m: int) -> Template:
    """A unit torus, capsule or tube revolved from its (r, z) profile with
    manifold3d, ``n`` segments around and ``m`` along the profile's arcs. The
    profile's vertices lie on the true outline and every revolved band is a
    ring of flat trapezoids, so the gap to the surface is at most the
    profile's chord sag plus the revolution's sag at the widest radius."""
    if kind == "tube":  # flat profile: only the revolution sags
        outline = [(ratio, 0.0), (1.0, 0.0), (1.0, 1.0), (ratio, 1.0)]
        deviation = _sag(n)
    elif kind == "torus":  # relative to the major radius 1; ``ratio`` is the minor one
        a = 2 * math.pi * np.arange(m) / m
        outline = np.column_stack([1 + ratio * np.cos(a), ratio * np.sin(a)])
        deviation = ratio * _sag(m) + (1 + ratio) * _sag(n)
    else:  # capsule of radius 1 and length ``ratio``: two quarter arcs joined by the side
        a = np.linspace(-math.pi / 2, 0.0, m // 4 + 1)
        bottom = np.column_stack([np.cos(a), 1 + np.sin(a)])
        top = np.column_stack([np.cos(a[::-1]), ratio - 1 - np.sin(a[::-1])])
        outline = np.vstack([bottom, top[1:] if ratio - 2 <= 1e-12 else top])
        outline[np.abs(outline[:, 0]) < 1e-12, 0] = 0.0
        deviation = _sag(m) + _sag(n)
    man = Manifold.revolve(CrossSection([np.asarray(outline, dtype=np.float64)]), n)
    v, f = mesh_arrays(man)
    return Template(v, f, deviation, man)


@lru_cache(maxsize=128)
def unit_template(kind: str, n: int) -> Template:
    """The unit ``'cube'`` (centred), ``'sphere'`` or ``'cylinder'`` (radius 1,
    z from 0 to 1) with ``n`` segments around."""
    if kind == "cube":
        man = Manifold.cube((1.0, 1.0, 1.0), center=True)
    elif kind == "sphere":
        man = Manifold.sphere(1.0, n)
    elif kind == "cylinder":
        man = Manifold.cylinder(1.0, 1.0, 1.0, n)
    else:
        raise DslArgumentError(f"no template for {kind!r}")
    v, f = mesh_arrays(man)
    return Template(v, f, _inscribed_deviation(v, f, kind), man)


@lru_cache(maxsize=512)
def rounded_template(hx: float, hy: float, hz: float, r: float, n: int) -> Template:
    """Rounded box as the hull of eight tessellated corner spheres."""
    sphere = unit_template("sphere", n)
    sv = sphere.vertices * r
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    inner = np.array([hx, hy, hz]) - r
    pts = (sv[None, :, :] + (corners * inner)[:, None, :]).reshape(-1, 3)
    man = Manifold.hull_points(pts)
    v, f = mesh_arrays(man)
    return Template(v, f, sphere.deviation * r, man)


@lru_cache(maxsize=512)
def cone_template(low: float, high: float, n: int) -> Template:
    """Unit frustum (end radii ``low`` at z=0 and ``high`` at z=1, the larger
    being 1). Both rims have their vertices at the same angles, so every side
    facet is a flat trapezoid and the widest gap to the true surface is the
    chord sag of the unit rim, ``1 - cos(pi / n)``."""
    man = Manifold.cylinder(1.0, low, high, n)
    v, f = mesh_arrays(man)
    return Template(v, f, 1.0 - math.cos(math.pi / n), man)


def _inscribed_deviation(v: np.ndarray, f: np.ndarray, kind: str) -> float:
    """Largest gap between a unit template (vertices on the surface) and the surface."""
    if kind == "cube":
        return 0.0
    tri = v[f]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    if kind == "cylinder":
        normal[:, 2] = 0.0  # caps are exact; side faces are vertical
    length = np.linalg.norm(normal, axis=1)
    side = length > 1e-12
    normal = normal[side] / length[side, None]
    dist = np.einsum("ij,ij->i", normal, tri[side, 0])
    return float(max(0.0, 1.0 - dist.min()))
