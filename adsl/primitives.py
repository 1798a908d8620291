"""Primitive solids: Cube, Sphere, Cylinder, Cone, RoundedCube, Torus, Capsule, Tube.

The constructors agents call: they check their arguments and give the node one
immutable primitive leaf (:mod:`adsl.primitive_leaf`) of its unit shape's kind
(:mod:`adsl.unit_shapes`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from adsl.asset import Asset
from adsl.axes import as_vec3, is_number, non_negative, parse_axis, positive
from adsl.errors import DslArgumentError, DslTypeError
from adsl.tessellation import check_resolution
from adsl.unit_shapes import (
    CapsuleSolid,
    ConeSolid,
    CubeSolid,
    CylinderSolid,
    RoundedCubeSolid,
    SphereSolid,
    TorusSolid,
    TubeSolid,
)

__all__ = [
    "Cube", "Sphere", "Cylinder", "Cone", "RoundedCube", "Torus", "Capsule", "Tube",
    "cube", "sphere", "cylinder", "cone", "rounded_cube", "torus", "capsule", "tube",
]  # fmt: skip


# -- constructors --------------------------------------------------------------
def _size3(scale: Any, func: str, name: str = "scale") -> np.ndarray:
    if is_number(scale):
        size = np.full(3, positive(scale, name, func))
    else:
        size = as_vec3(scale, name, func)
        if np.any(size <= 0):
            raise DslArgumentError(
                f"{func}: every {name} entry must be > 0 (full edge lengths), got {tuple(size.tolist())}"
            )
    return size


def _set_resolution(params: dict, resolution: Any, func: str) -> None:
    """Segments per full turn of the solid's curves, when given (else chosen from its size)."""
    res = check_resolution(resolution, func)
    if res is not None:
        params["resolution"] = res


class Cube(Asset):
    """A box with full edge lengths ``scale`` (a number for a cube) centred at ``center``."""

    def __init__(
        self,
        scale: Any = 1.0,
        center: Any = (0, 0, 0),
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
    ) -> None:
        super().__init__(label="Cube", material=material)
        params = {"center": as_vec3(center, "center", "Cube"), "size": _size3(scale, "Cube")}
        self._set_leaf(CubeSolid.make(params, color, alpha, "Cube"))


class Sphere(Asset):
    """A sphere of ``radius`` centred at ``center``."""

    def __init__(
        self,
        radius: float,
        center: Any = (0, 0, 0),
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="Sphere", material=material)
        params = {"center": as_vec3(center, "center", "Sphere"), "radius": positive(radius, "radius", "Sphere")}
        _set_resolution(params, resolution, "Sphere")
        self._set_leaf(SphereSolid.make(params, color, alpha, "Sphere"))


def _axis_ends(f: str, p0: Any, p1: Any, height: Any, center: Any, axis: Any) -> tuple[np.ndarray, np.ndarray]:
    """The two end centres of a round solid, from ``p0``/``p1`` or ``height``/``center``/``axis``."""
    if p0 is not None or p1 is not None:
        if height is not None:
            raise DslTypeError(f"{f}: give either p0/p1 or height (with axis), not both")
        if p0 is None or p1 is None:
            raise DslTypeError(f"{f}: p0 and p1 must be given together (the two cap centres)")
        a, b = as_vec3(p0, "p0", f), as_vec3(p1, "p1", f)
        if np.linalg.norm(b - a) <= 1e-12:
            raise DslArgumentError(
                f"{f}: p0 and p1 must differ (zero-length {f.lower()}), both are {tuple(a.tolist())}"
            )
        return a, b
    if height is not None:
        h = positive(height, "height", f)
        u = parse_axis(axis, "axis", f)
        c = as_vec3(center, "center", f)
        return c - u * h / 2, c + u * h / 2
    raise DslTypeError(f"{f}: give the cap centres p0 and p1, or height= (and axis=)")


class Cylinder(Asset):
    """A flat-capped cylinder between cap centres ``p0`` and ``p1``, or of
    ``height`` centred at ``center`` along ``axis`` (``'x'``, ``'-y'``, a vector)."""

    def __init__(
        self,
        radius: float,
        p0: Any = None,
        p1: Any = None,
        *,
        height: float | None = None,
        center: Any = (0, 0, 0),
        axis: Any = "z",
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="Cylinder", material=material)
        f = "Cylinder"
        r = positive(radius, "radius", f)
        a, b = _axis_ends(f, p0, p1, height, center, axis)
        params = {"p0": a, "p1": b, "radius": r}
        _set_resolution(params, resolution, f)
        self._set_leaf(CylinderSolid.make(params, color, alpha, f))


class Cone(Asset):
    """A cone or frustum: ``radius_bottom`` at ``p0`` (the ``-axis`` end),
    ``radius_top`` at ``p1``; either radius may be 0 (a pointed end). Placed
    like :class:`Cylinder`: by ``p0``/``p1`` or by ``height``, ``center``, ``axis``."""

    def __init__(
        self,
        radius_bottom: float,
        radius_top: float,
        p0: Any = None,
        p1: Any = None,
        *,
        height: float | None = None,
        center: Any = (0, 0, 0),
        axis: Any = "z",
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="Cone", material=material)
        f = "Cone"
        r0 = non_negative(radius_bottom, "radius_bottom", f)
        r1 = non_negative(radius_top, "radius_top", f)
        if r0 == 0 and r1 == 0:
            raise DslArgumentError(
                f"{f}: radius_bottom and radius_top are both 0 (no solid); give at least one "
                f"radius > 0, e.g. Cone(0.1, 0, height=0.2) for a pointed cone"
            )
        a, b = _axis_ends(f, p0, p1, height, center, axis)
        params = {"p0": a, "p1": b, "radius_bottom": r0, "radius_top": r1}
        _set_resolution(params, resolution, f)
        self._set_leaf(ConeSolid.make(params, color, alpha, f))


class RoundedCube(Asset):
    """A box of full edge lengths ``scale`` whose edges and corners are rounded
    with ``radius`` (``0 < radius <= min(scale) / 2``; the maximum gives a capsule-like box)."""

    def __init__(
        self,
        scale: Any,
        radius: float,
        center: Any = (0, 0, 0),
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="RoundedCube", material=material)
        f = "RoundedCube"
        size = _size3(scale, f)
        r = positive(radius, "radius", f)
        if r > size.min() / 2 * (1 + 1e-12):
            raise DslArgumentError(f"{f}: radius must be <= min(scale)/2 = {size.min() / 2:g}, got {radius!r}")
        r = min(r, float(size.min() / 2))
        params = {"center": as_vec3(center, "center", f), "size": size, "radius": r, "half": size / 2}
        _set_resolution(params, resolution, f)
        self._set_leaf(RoundedCubeSolid.make(params, color, alpha, f))


class Torus(Asset):
    """A ring: a circle of ``major_radius`` (from ``center`` to the middle of the
    tube) around ``axis``, swept by a disc of ``minor_radius < major_radius``."""

    def __init__(
        self,
        major_radius: float,
        minor_radius: float,
        center: Any = (0, 0, 0),
        *,
        axis: Any = "z",
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="Torus", material=material)
        f = "Torus"
        big = positive(major_radius, "major_radius", f)
        small = positive(minor_radius, "minor_radius", f)
        if small >= big:
            raise DslArgumentError(
                f"{f}: minor_radius must be < major_radius (the ring would cross its own axis), got "
                f"minor_radius={minor_radius!r} with major_radius={major_radius!r}; for a flat ring use "
                f"Tube(outer_radius, inner_radius, height=h)"
            )
        params = {
            "center": as_vec3(center, "center", f),
            "axis": parse_axis(axis, "axis", f),
            "major_radius": big,
            "minor_radius": small,
        }
        _set_resolution(params, resolution, f)
        self._set_leaf(TorusSolid.make(params, color, alpha, f))


class Capsule(Asset):
    """A rod with hemispherical ends of ``radius``. ``p0``/``p1`` are its two
    tips (the ends of the rounded caps), or ``height`` is its full length
    centred at ``center`` along ``axis``: it fills the same length as the
    Cylinder given the same arguments. ``height = 2 * radius`` is a sphere."""

    def __init__(
        self,
        radius: float,
        p0: Any = None,
        p1: Any = None,
        *,
        height: float | None = None,
        center: Any = (0, 0, 0),
        axis: Any = "z",
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="Capsule", material=material)
        f = "Capsule"
        r = positive(radius, "radius", f)
        a, b = _axis_ends(f, p0, p1, height, center, axis)
        length = float(np.linalg.norm(b - a))
        if length < 2 * r * (1 - 1e-12):
            raise DslArgumentError(
                f"{f}: the length from tip to tip ({length:g}) must be >= 2 * radius = {2 * r:g} (the two "
                f"rounded ends); use a longer height/p0-p1, a smaller radius, or Sphere(radius) for a ball"
            )
        if length < 2 * r:
            b = a + (b - a) * (2 * r / length)
        params = {"p0": a, "p1": b, "radius": r}
        _set_resolution(params, resolution, f)
        self._set_leaf(CapsuleSolid.make(params, color, alpha, f))


class Tube(Asset):
    """A hollow cylinder (pipe, rim, ring, cup wall without a floor): the
    space between ``outer_radius`` and ``inner_radius``, placed like
    :class:`Cylinder` by ``p0``/``p1`` or by ``height``, ``center``, ``axis``."""

    def __init__(
        self,
        outer_radius: float,
        inner_radius: float,
        p0: Any = None,
        p1: Any = None,
        *,
        height: float | None = None,
        center: Any = (0, 0, 0),
        axis: Any = "z",
        color: Any = (1, 1, 1),
        alpha: float | None = None,
        material: str | None = None,
        resolution: int | None = None,
    ) -> None:
        super().__init__(label="Tube", material=material)
        f = "Tube"
        outer = positive(outer_radius, "outer_radius", f)
        inner = non_negative(inner_radius, "inner_radius", f)
        if inner == 0:
            raise DslArgumentError(
                f"{f}: inner_radius must be > 0, got {inner_radius!r}; a solid rod is Cylinder(radius, height=h)"
            )
        if inner >= outer:
            raise DslArgumentError(
                f"{f}: inner_radius must be < outer_radius, got inner_radius={inner_radius!r} with "
                f"outer_radius={outer_radius!r} (the wall thickness is outer_radius - inner_radius)"
            )
        a, b = _axis_ends(f, p0, p1, height, center, axis)
        params = {"p0": a, "p1": b, "outer_radius": outer, "inner_radius": inner}
        _set_resolution(params, resolution, f)
        self._set_leaf(TubeSolid.make(params, color, alpha, f))


# The paper exposes both spellings; they are the same classes.
cube = Cube
sphere = Sphere
cylinder = Cylinder
cone = Cone
rounded_cube = RoundedCube
torus = Torus
capsule = Capsule
tube = Tube
