"""Deformers on any solid: bend, twist and taper along an axis.

Each maps every point of the shape's solid through a smooth function of its
position along ``axis`` (measured from the low end of the shape's box on that
axis, about the axis line through the box's centre). The mesh is first split
into edges short enough that the deformed surface stays within the tolerance
of the true curved one (manifold3d ``refine_to_length``), then moved in one
vectorised call (``warp_batch``). The result is one solid leaf whose box is its
mesh's box.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from manifold3d import Manifold

from adsl.asset import Asset
from adsl.axes import finite, is_number, parse_axis
from adsl.errors import DslArgumentError, DslTypeError
from adsl.solid_ops import frozen, operated, shape_manifold
from adsl.tessellation import segments_for

__all__ = ["bend", "taper", "twist"]

_MAX_TRIANGLES = 400_000


def _frame(man: Manifold, axis: Any, func: str, across: Any = None):
    """(origin at the low end of the box's centre line, unit axis, length along it,
    the axis' perpendicular pair) for ``man``."""
    u = parse_axis(axis, "axis", func)
    b = np.asarray(man.bounding_box())
    lo, hi = b[:3], b[3:]
    center = (lo + hi) / 2
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    t = corners @ u
    origin = center + (t.min() - center @ u) * u
    if across is None:
        helper = np.eye(3)[int(np.argmin(np.abs(u)))]
        e1 = np.cross(u, helper)
    else:
        e1 = parse_axis(across, "toward", func)
        e1 = e1 - (e1 @ u) * u
        if np.linalg.norm(e1) < 1e-9:
            raise DslArgumentError(
                f"{func}: toward={across!r} is parallel to axis={axis!r}; give a direction across it"
            )
    e1 = e1 / np.linalg.norm(e1)
    return origin, u, float(t.max() - t.min()), e1, np.cross(u, e1)


def _refined(man: Manifold, edge: float, func: str) -> Manifold:
    b = np.asarray(man.bounding_box())
    area = man.surface_area()
    estimate = man.num_tri() + 4 * area / max(edge * edge, 1e-300)
    if estimate > _MAX_TRIANGLES:
        raise DslArgumentError(
            f"{func}: the deformed surface would need about {int(estimate)} triangles (over {_MAX_TRIANGLES}) for "
            f"a part {float((b[3:] - b[:3]).max()):g} across; deform less, or deform a smaller part"
        )
    return man.refine_to_length(edge)


def twist(shape: Asset, angle: float, axis: Any = "z") -> Asset:
    """``shape`` twisted by ``angle`` degrees (right-handed about ``axis``) from
    its low end (not turned) to its high end (turned ``angle``), about the axis
    line through the centre of its box."""
    f = "twist"
    a = finite(angle, "angle", f)
    if abs(a) > 3600:
        raise DslArgumentError(f"{f}: angle must be within +-3600 degrees (10 turns), got {angle!r}")
    shape = frozen(shape, f)

    def build(tolerance: float):
        man = shape_manifold(shape, tolerance, f)
        origin, u, length, e1, e2 = _frame(man, axis, f)
        rel = np.asarray(man.to_mesh64().vert_properties)[:, :3] - origin
        reach = float(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1).max())
        n = segments_for("cylinder", tolerance)
        step = math.radians(360 / n) / max(math.radians(abs(a)), 1e-12)  # length fraction per segment
        edge = min(length * step, 2 * math.pi * max(reach, 1e-12) / n)
        rate = math.radians(a) / length

        def warp(p: np.ndarray) -> np.ndarray:
            r = p - origin
            t = r @ u
            x, y = r @ e1, r @ e2
            c, s = np.cos(rate * t), np.sin(rate * t)
            return origin + np.outer(t, u) + np.outer(x * c - y * s, e1) + np.outer(x * s + y * c, e2)

        return _refined(man, edge, f).warp_batch(warp), tolerance * max(reach, 1e-12)

    return operated("twist", f, shape, {"angle": a, "axis": str(axis)}, build)


def taper(shape: Asset, scale: Any, axis: Any = "z") -> Asset:
    """``shape`` with its cross-sections scaled linearly along ``axis``: 1 at the
    low end, ``scale`` (a number, or two numbers for the two directions across
    the axis) at the high end, about the axis line through the centre of its box."""
    f = "taper"
    if is_number(scale):
        s = (finite(scale, "scale", f),) * 2
    else:
        try:
            s = tuple(float(x) for x in scale)
        except (TypeError, ValueError):
            s = ()
        if len(s) != 2 or not all(math.isfinite(x) for x in s):
            raise DslTypeError(f"{f}: scale must be a number or two numbers, got {scale!r:.80}")
    if min(s) < 0:
        raise DslArgumentError(f"{f}: scale must be >= 0 (0 ends in an edge or a point), got {scale!r}")
    shape = frozen(shape, f)

    def build(tolerance: float):
        man = shape_manifold(shape, tolerance, f)
        u = parse_axis(axis, "axis", f)
        across = next(name for name, e in zip("xyz", np.eye(3), strict=True) if abs(u @ e) < 0.9)
        origin, u, length, e1, e2 = _frame(man, axis, f, across=across)  # scale[0] along x (y for an x axis)
        # Planes across the axis stay flat; faces along it bend a little (a bilinear
        # surface): an edge of a tenth of the part keeps that within about 1%.
        edge = max(length, 1e-12) * max(math.sqrt(tolerance), 0.02)
        ks = np.array(s) - 1.0

        def warp(p: np.ndarray) -> np.ndarray:
            r = p - origin
            t = r @ u
            frac = np.clip(t / max(length, 1e-300), 0.0, 1.0)
            x, y = r @ e1, r @ e2
            return origin + np.outer(t, u) + np.outer(x * (1 + ks[0] * frac), e1) + np.outer(y * (1 + ks[1] * frac), e2)

        out = _refined(man, edge, f).warp_batch(warp)
        return out, tolerance * length

    return operated("taper", f, shape, {"scale": s[0] if s[0] == s[1] else list(s), "axis": str(axis)}, build)


def bend(shape: Asset, angle: float, axis: Any = "z", toward: Any = "+x") -> Asset:
    """``shape`` bent into an arc of ``angle`` degrees: its centre line along
    ``axis`` (through the centre of its box) keeps its length and curves
    toward ``toward`` (a direction across the axis); the low end stays put.
    A bent plank, a curved chair back, a banana."""
    f = "bend"
    a = finite(angle, "angle", f)
    if not 0 < abs(a) <= 360:
        raise DslArgumentError(f"{f}: angle must be in (0, 360] degrees (or negative to bend away), got {angle!r}")
    shape = frozen(shape, f)

    def build(tolerance: float):
        man = shape_manifold(shape, tolerance, f)
        origin, u, length, e1, e2 = _frame(man, axis, f, across=toward)
        theta = math.radians(a)
        radius = length / theta  # signed: negative bends away from ``toward``
        rel = np.asarray(man.to_mesh64().vert_properties)[:, :3] - origin
        inward = rel @ e1
        if np.any(inward * np.sign(radius) >= abs(radius)):
            thick = float(np.abs(inward).max())
            raise DslArgumentError(
                f"{f}: angle={a:g} bends a part {length:g} long into a radius of {abs(radius):g}, less than its "
                f"{thick:g} half-thickness toward {toward!r}, so it would fold through itself; "
                f"use |angle| < {math.degrees(length / thick):.3g}"
            )
        n = segments_for("cylinder", tolerance)
        pieces = max(1, math.ceil(abs(a) / (360 / n)))  # along the arc, as many as a circle of n would have
        edge = min(length / pieces, max(abs(radius) - float(np.abs(inward).max()), 1e-12) * 2 * math.pi / n)

        def warp(p: np.ndarray) -> np.ndarray:
            r = p - origin
            t, w, v = r @ u, r @ e1, r @ e2
            phi = t / radius
            arm = radius - w
            return origin + np.outer(radius - arm * np.cos(phi), e1) + np.outer(arm * np.sin(phi), u) + np.outer(v, e2)

        return _refined(man, edge, f).warp_batch(warp), tolerance * abs(radius)

    return operated("bend", f, shape, {"angle": a, "axis": str(axis), "toward": str(toward)}, build)
