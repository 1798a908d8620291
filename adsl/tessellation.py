"""Tessellation: segment counts and cached unit templates within a tolerance.

Primitive meshes come from cached unit templates mapped by the primitive's
affine matrix (no kernel call per part). ``tolerance`` is relative: the mesh
of a curved surface stays within ``tolerance * radius`` of the true surface.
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
    "check_tolerance",
    "cone_template",
    "revolved_template",
    "rounded_template",
    "segments_for",
    "unit_template",
]

DEFAULT_TOLERANCE = 0.005
_MAX_SEGMENTS = 512


def check_tolerance(tolerance: float) -> float:
    t = float(tolerance)
    if not (math.isfinite(t) and 1e-5 <= t <= 0.2):
        raise DslArgumentError(
            f"evaluate: tolerance is relative to the radius and must be in [1e-05, 0.2], got {tolerance!r}"
        )
    return t


class Template(NamedTuple):
    """A tessellated unit solid: its mesh, its largest gap to the true surface
    (relative to the unit size) and the same solid as a manifold."""

    vertices: np.ndarray
    faces: np.ndarray
    deviation: float
    manifold: Manifold


@lru_cache(maxsize=64)
def segments_for(kind: str, tolerance: float) -> int:
    """Circular segment count (a multiple of 4) keeping ``kind``'s relative
    tessellation error within ``tolerance``."""
    n = 4 * max(2, math.ceil(math.pi / math.acos(1.0 - tolerance) / 4))
    if kind in ("cylinder", "cone"):  # flat facets: only the rim polygon deviates
        return n
    while n < _MAX_SEGMENTS and unit_template("sphere", n).deviation > tolerance:
        n += 4
    return n


def _circle_segments(tolerance: float) -> int:
    """Segments (a multiple of 4, at most the cap) of a regular polygon
    inscribed in a unit circle whose chord sag ``1 - cos(pi / n)`` is within ``tolerance``."""
    n = 4 * max(2, math.ceil(math.pi / math.acos(1.0 - min(tolerance, 0.5)) / 4))
    return min(n, _MAX_SEGMENTS)


def _sag(n: int) -> float:
    return 1.0 - math.cos(math.pi / n)


@lru_cache(maxsize=256)
def revolved_template(kind: str, ratio: float, tolerance: float) -> Template:
    """A unit torus, capsule or tube revolved from its (r, z) profile with
    manifold3d. The profile's vertices lie on the true outline and every
    revolved band is a ring of flat trapezoids, so the gap to the surface is
    at most the profile's chord sag plus the revolution's sag at the widest
    radius; the segment counts split the tolerance between the two."""
    if kind == "tube":  # flat profile: only the revolution sags
        n = _circle_segments(tolerance)
        outline = [(ratio, 0.0), (1.0, 0.0), (1.0, 1.0), (ratio, 1.0)]
        deviation = _sag(n)
    elif kind == "torus":  # relative to the minor radius, which ``ratio`` is
        m = _circle_segments(tolerance / 2)
        n = _circle_segments(ratio * tolerance / (2 * (1 + ratio)))
        a = 2 * math.pi * np.arange(m) / m
        outline = np.column_stack([1 + ratio * np.cos(a), ratio * np.sin(a)])
        deviation = ratio * _sag(m) + (1 + ratio) * _sag(n)
    else:  # capsule of radius 1 and length ``ratio``: two quarter arcs joined by the side
        n = m = _circle_segments(tolerance / 2)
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

