"""Primitive solids: Cube, Sphere, Cylinder, Cone, RoundedCube, Torus, Capsule, Tube.

Each primitive node holds one immutable :class:`Primitive` record: the
construction parameters plus one affine ``xform`` accumulated by transforms.
Internally every primitive is an affine image ``matrix`` of a canonical
*unit shape* (unit cube centred at the origin, unit sphere, unit cylinder of
radius 1 from z=0 to z=1, a unit frustum from z=0 to z=1 whose larger end
radius is 1, a rounded box, a torus of major radius 1 around z, a capsule of
radius 1 from z=0 to z=length/radius, or a tube of outer radius 1 from z=0 to
z=1), which gives exact support functions, and therefore exact bounds, under
any transform. A torus is a circle swept by a ball and a capsule a segment
swept by one, so their supports are sums of two simple supports.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from adsl.asset import Asset
from adsl.axes import alpha01, as_vec3, color3, is_number, non_negative, parse_axis, positive
from adsl.errors import DslArgumentError, DslTypeError
from adsl.solids import (
    AffineLeaf,
    Template,
    cone_template,
    revolved_template,
    rounded_template,
    segments_for,
    unit_template,
)

__all__ = [
    "Primitive", "Cube", "Sphere", "Cylinder", "Cone", "RoundedCube", "Torus", "Capsule", "Tube",
    "cube", "sphere", "cylinder", "cone", "rounded_cube", "torus", "capsule", "tube",
]  # fmt: skip

@dataclass(frozen=True, eq=False)
class Primitive(AffineLeaf, ABC):
    """One primitive solid: ``world = xform @ local`` (read-only values).

    The base of every analytic leaf kind, and the extension point for new
    ones: a kind is one subclass naming its ``kind`` and giving
    :meth:`local_frame` (unit shape -> own frame), :meth:`unit_support`
    (exact support points, hence exact bounds under any transform) and
    :meth:`template` (its tessellated unit solid). Bounds, CSG, the Scene and
    every export reach a leaf only through the leaf protocol that
    :class:`adsl.solids.AffineLeaf` implements from those, so a new kind
    needs no edit anywhere else.
    """

    params: Mapping[str, Any]  # construction parameters, local frame
    xform: np.ndarray  # (4, 4) accumulated transform
    matrix: np.ndarray  # (4, 4) unit shape -> world
    color: tuple[float, float, float]
    alpha: float | None

    kind: ClassVar[str] = ""
    curved_columns: ClassVar[int] = 3  # leading columns of ``matrix`` that stretch a curved surface

    @classmethod
    def make(cls, params: dict, color, alpha, func: str) -> Primitive:
        local = cls.local_frame(params)
        for v in params.values():
            if isinstance(v, np.ndarray):
                v.setflags(write=False)
        xform = np.eye(4)
        xform.setflags(write=False)
        local.setflags(write=False)
        return cls(MappingProxyType(params), xform, local,
                   color3(color, "color", func), alpha01(alpha, "alpha", func))

    # -- what a kind provides -------------------------------------------------
    @staticmethod
    @abstractmethod
    def local_frame(params: Mapping[str, Any]) -> np.ndarray:
        """4x4 from the unit shape to the primitive's own frame."""

    @abstractmethod
    def unit_support(self, dirs: np.ndarray) -> np.ndarray:
        """Support points of the unit shape for ``(k, 3)`` local directions."""

    @abstractmethod
    def template(self, tolerance: float) -> Template:
        """The unit shape tessellated within ``tolerance`` (relative)."""

    # -- shared by every kind -------------------------------------------------
    def transformed(self, m: np.ndarray) -> Primitive:
        xform = m @ self.xform
        matrix = m @ self.matrix
        xform.setflags(write=False)
        matrix.setflags(write=False)
        return type(self)(self.params, xform, matrix, self.color, self.alpha)

    @property
    def local_matrix(self) -> np.ndarray:
        """Unit shape -> the primitive's own frame, before any transform (exact,
        where ``matrix`` carries the rounding of every transform applied)."""
        return self.local_frame(self.params)

    def describe(self) -> str:
        bits = []
        for k, v in self.params.items():
            if k == "half":
                continue
            bits.append(f"{k}={_fmt(v)}")
        if not np.allclose(self.xform, np.eye(4)):
            bits.append("transformed")
        return ", ".join(bits)

    def support(self, directions: np.ndarray, pose: np.ndarray | None = None):
        """Support values and points for ``(k, 3)`` world directions.

        ``pose`` (4x4) moves the solid first (a joint pose). Ties are broken by
        the centroid of the supporting face, edge or rim segment.
        """
        a = self.matrix if pose is None else pose @ self.matrix
        lin, t = a[:3, :3], a[:3, 3]
        local_dirs = directions @ lin  # rows: L^T d
        local_pts = self.unit_support(local_dirs)
        pts = local_pts @ lin.T + t
        return np.einsum("ij,ij->i", pts, directions), pts

    def bounds(self, pose: np.ndarray | None = None) -> np.ndarray:
        """(2, 3) exact world box of the solid."""
        vals, _ = self.support(_BOX_DIRS, pose)
        return np.stack([-vals[3:], vals[:3]])

    def surface_scale(self, pose: np.ndarray | None = None) -> float:
        """Largest stretch of the curved directions (turns relative tessellation
        error into scene units)."""
        a = self.matrix if pose is None else pose @ self.matrix
        return float(np.linalg.norm(a[:3, : self.curved_columns], 2))


_BOX_DIRS = np.vstack([np.eye(3), -np.eye(3)])


def _fmt(v: Any) -> str:
    if isinstance(v, np.ndarray):
        return "(" + ", ".join(f"{x:g}" for x in v.tolist()) + ")"
    return f"{v:g}" if isinstance(v, float) else repr(v)


def _round_frame(p0: np.ndarray, p1: np.ndarray, r: float) -> np.ndarray:
    """Unit round solid (radius 1, z from 0 to 1) -> the one from ``p0`` to ``p1`` of radius ``r``."""
    m = np.eye(4)
    u = p1 - p0
    e1, e2 = _perpendicular_pair(u / np.linalg.norm(u))
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r * e1, r * e2, u, p0
    return m


def _perpendicular_pair(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing unit ``u`` to a right-handed frame (e1, e2, u)."""
    x, y, z = u  # plain arithmetic: np.cross costs more than the rest of a constructor
    if abs(x) < 0.9:  # e1 = (1, 0, 0) x u
        e1 = np.array([0.0, -z, y])
    else:  # e1 = (0, 1, 0) x u
        e1 = np.array([z, 0.0, -x])
    e1 /= np.sqrt(e1 @ e1)
    a, b, c = e1
    return e1, np.array([y * c - z * b, z * a - x * c, x * b - y * a])


def cone_end_radii(p: Mapping[str, Any]) -> tuple[float, float]:
    """The unit frustum's radii at z=0 and z=1 (the larger one is 1)."""
    r0, r1 = p["radius_bottom"], p["radius_top"]
    big = max(r0, r1)
    # A radius a billionth of the other is an apex; the kernel refuses subnormal radii outright.
    return tuple(0.0 if r / big < 1e-9 else r / big for r in (r0, r1))


def _tie_sign(v: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """sign(v) with components that are ~0 relative to ``scale`` set to 0."""
    return np.where(np.abs(v) > 1e-12 * scale[:, None], np.sign(v), 0.0)


def _unit_dirs(dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row norms of ``dirs`` and ``dirs`` normalised (zero rows stay zero)."""
    norm = np.linalg.norm(dirs, axis=1)
    safe = np.where(norm > 0, norm, 1.0)[:, None]
    return norm, np.where(norm[:, None] > 0, dirs / safe, 0.0)


def _radial(dirs: np.ndarray, norm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit xy direction of each row (zero when the row is along z) and its xy length."""
    radial = dirs[:, :2]
    rn = np.linalg.norm(radial, axis=1)
    keep = rn > 1e-12 * norm
    return np.where(keep[:, None], radial / np.where(keep, rn, 1.0)[:, None], 0.0), rn


@dataclass(frozen=True, eq=False)
class _CubeSolid(Primitive):
    """Unit cube centred at the origin."""

    kind: ClassVar[str] = "cube"

    @staticmethod
    def local_frame(p):
        m = np.eye(4)
        m[:3, :3] = np.diag(p["size"])
        m[:3, 3] = p["center"]
        return m

    def unit_support(self, dirs):
        return 0.5 * _tie_sign(dirs, np.linalg.norm(dirs, axis=1))

    def template(self, tolerance):
        return unit_template("cube", 0)


@dataclass(frozen=True, eq=False)
class _SphereSolid(Primitive):
    """Unit sphere."""

    kind: ClassVar[str] = "sphere"

    @staticmethod
    def local_frame(p):
        m = np.eye(4)
        m[:3, :3] *= p["radius"]
        m[:3, 3] = p["center"]
        return m

    def unit_support(self, dirs):
        return _unit_dirs(dirs)[1]

    def template(self, tolerance):
        return unit_template("sphere", segments_for("sphere", tolerance))


@dataclass(frozen=True, eq=False)
class _CylinderSolid(Primitive):
    """Unit cylinder of radius 1 from z=0 to z=1."""

    kind: ClassVar[str] = "cylinder"
    curved_columns: ClassVar[int] = 2  # only the radial directions are curved

    @staticmethod
    def local_frame(p):
        return _round_frame(p["p0"], p["p1"], p["radius"])

    def unit_support(self, dirs):
        norm = np.linalg.norm(dirs, axis=1)
        xy, _ = _radial(dirs, norm)
        z = np.where(dirs[:, 2] > 1e-12 * norm, 1.0, np.where(dirs[:, 2] < -1e-12 * norm, 0.0, 0.5))
        return np.column_stack([xy, z])

    def template(self, tolerance):
        return unit_template("cylinder", segments_for("cylinder", tolerance))


@dataclass(frozen=True, eq=False)
class _ConeSolid(Primitive):
    """Unit frustum from z=0 to z=1 whose larger end radius is 1."""

    kind: ClassVar[str] = "cone"
    curved_columns: ClassVar[int] = 2

    @staticmethod
    def local_frame(p):
        return _round_frame(p["p0"], p["p1"], max(p["radius_bottom"], p["radius_top"]))

    def unit_support(self, dirs):
        # the hull of two rims: the better rim wins, a tie is the slant line between them
        low, high = cone_end_radii(self.params)
        norm = np.linalg.norm(dirs, axis=1)
        xy, rn = _radial(dirs, norm)
        lead = (high - low) * rn + dirs[:, 2]  # top rim's support minus the bottom rim's
        top = lead > 1e-12 * norm
        bottom = lead < -1e-12 * norm
        r = np.where(top, high, np.where(bottom, low, (low + high) / 2))
        z = np.where(top, 1.0, np.where(bottom, 0.0, 0.5))
        return np.column_stack([xy * r[:, None], z])

    def template(self, tolerance):
        return cone_template(*cone_end_radii(self.params), segments_for("cone", tolerance))


@dataclass(frozen=True, eq=False)
class _RoundedCubeSolid(Primitive):
    """A rounded box in its own frame (the matrix only places it)."""

    kind: ClassVar[str] = "rounded_cube"

    @staticmethod
    def local_frame(p):
        m = np.eye(4)
        m[:3, 3] = p["center"]
        return m

    def unit_support(self, dirs):
        p = self.params
        norm, unit = _unit_dirs(dirs)
        return _tie_sign(dirs, norm) * (p["half"] - p["radius"]) + p["radius"] * unit

    def template(self, tolerance):
        h, r = self.params["half"], self.params["radius"]
        return rounded_template(float(h[0]), float(h[1]), float(h[2]), float(r),
                                segments_for("sphere", tolerance))


def _uniform_frame(origin: np.ndarray, axis: np.ndarray, r: float) -> np.ndarray:
    """Unit shape around +z -> one around ``axis`` at ``origin``, scaled by ``r`` in every direction."""
    m = np.eye(4)
    u = axis / np.linalg.norm(axis)
    e1, e2 = _perpendicular_pair(u)
    m[:3, 0], m[:3, 1], m[:3, 2] = r * e1, r * e2, r * u
    m[:3, 3] = origin
    return m


@dataclass(frozen=True, eq=False)
class _TorusSolid(Primitive):
    """Unit circle of radius 1 in the xy plane swept by a ball of radius minor / major
    (a torus is a circle plus a ball, so its support is the sum of theirs)."""

    kind: ClassVar[str] = "torus"

    @staticmethod
    def local_frame(p):
        return _uniform_frame(p["center"], p["axis"], p["major_radius"])

    @property
    def ratio(self) -> float:
        return self.params["minor_radius"] / self.params["major_radius"]

    def unit_support(self, dirs):
        norm, ball = _unit_dirs(dirs)
        xy, _ = _radial(dirs, norm)  # along the axis the whole circle ties: its centre
        return np.column_stack([xy, np.zeros(len(dirs))]) + self.ratio * ball

    def template(self, tolerance):
        return revolved_template("torus", self.ratio, tolerance)


@dataclass(frozen=True, eq=False)
class _CapsuleSolid(Primitive):
    """Segment from z=1 to z=length/radius - 1 swept by the unit ball."""

    kind: ClassVar[str] = "capsule"

    @staticmethod
    def local_frame(p):
        return _uniform_frame(p["p0"], p["p1"] - p["p0"], p["radius"])

    @property
    def ratio(self) -> float:
        return float(np.linalg.norm(self.params["p1"] - self.params["p0"])) / self.params["radius"]

    def unit_support(self, dirs):
        norm, ball = _unit_dirs(dirs)
        top = self.ratio - 1.0
        z = np.where(dirs[:, 2] > 1e-12 * norm, top, np.where(dirs[:, 2] < -1e-12 * norm, 1.0, (1.0 + top) / 2))
        return np.column_stack([np.zeros((len(dirs), 2)), z]) + ball

    def template(self, tolerance):
        return revolved_template("capsule", self.ratio, tolerance)


@dataclass(frozen=True, eq=False)
class _TubeSolid(_CylinderSolid):
    """Unit cylinder with a coaxial hole of radius inner / outer (its hull is the cylinder's)."""

    kind: ClassVar[str] = "tube"

    @staticmethod
    def local_frame(p):
        return _round_frame(p["p0"], p["p1"], p["outer_radius"])

    def template(self, tolerance):
        return revolved_template("tube", self.params["inner_radius"] / self.params["outer_radius"], tolerance)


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


class Cube(Asset):
    """A box with full edge lengths ``scale`` (a number for a cube) centred at ``center``."""

    def __init__(self, scale: Any = 1.0, center: Any = (0, 0, 0), color: Any = (1, 1, 1),
                 alpha: float | None = None,
                 material: str | None = None) -> None:
        super().__init__(label="Cube", material=material)
        params = {"center": as_vec3(center, "center", "Cube"), "size": _size3(scale, "Cube")}
        self._set_leaf(_CubeSolid.make(params, color, alpha, "Cube"))


class Sphere(Asset):
    """A sphere of ``radius`` centred at ``center``."""

    def __init__(self, radius: float, center: Any = (0, 0, 0), color: Any = (1, 1, 1),
                 alpha: float | None = None,
                 material: str | None = None) -> None:
        super().__init__(label="Sphere", material=material)
        params = {"center": as_vec3(center, "center", "Sphere"),
                  "radius": positive(radius, "radius", "Sphere")}
        self._set_leaf(_SphereSolid.make(params, color, alpha, "Sphere"))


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

    def __init__(self, radius: float, p0: Any = None, p1: Any = None, *,
                 height: float | None = None, center: Any = (0, 0, 0), axis: Any = "z",
                 color: Any = (1, 1, 1), alpha: float | None = None,
                 material: str | None = None) -> None:
        super().__init__(label="Cylinder", material=material)
        f = "Cylinder"
        r = positive(radius, "radius", f)
        a, b = _axis_ends(f, p0, p1, height, center, axis)
        params = {"p0": a, "p1": b, "radius": r}
        self._set_leaf(_CylinderSolid.make(params, color, alpha, f))


class Cone(Asset):
    """A cone or frustum: ``radius_bottom`` at ``p0`` (the ``-axis`` end),
    ``radius_top`` at ``p1``; either radius may be 0 (a pointed end). Placed
    like :class:`Cylinder`: by ``p0``/``p1`` or by ``height``, ``center``, ``axis``."""

    def __init__(self, radius_bottom: float, radius_top: float, p0: Any = None, p1: Any = None, *,
                 height: float | None = None, center: Any = (0, 0, 0), axis: Any = "z",
                 color: Any = (1, 1, 1), alpha: float | None = None,
                 material: str | None = None) -> None:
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
        self._set_leaf(_ConeSolid.make(params, color, alpha, f))


class RoundedCube(Asset):
    """A box of full edge lengths ``scale`` whose edges and corners are rounded
    with ``radius`` (``0 < radius <= min(scale) / 2``; the maximum gives a capsule-like box)."""

    def __init__(self, scale: Any, radius: float, center: Any = (0, 0, 0),
                 color: Any = (1, 1, 1), alpha: float | None = None,
                 material: str | None = None) -> None:
        super().__init__(label="RoundedCube", material=material)
        f = "RoundedCube"
        size = _size3(scale, f)
        r = positive(radius, "radius", f)
        if r > size.min() / 2 * (1 + 1e-12):
            raise DslArgumentError(
                f"{f}: radius must be <= min(scale)/2 = {size.min() / 2:g}, got {radius!r}"
            )
        r = min(r, float(size.min() / 2))
        params = {"center": as_vec3(center, "center", f), "size": size, "radius": r,
                  "half": size / 2}
        self._set_leaf(_RoundedCubeSolid.make(params, color, alpha, f))


class Torus(Asset):
    """A ring: a circle of ``major_radius`` (from ``center`` to the middle of the
    tube) around ``axis``, swept by a disc of ``minor_radius < major_radius``."""

    def __init__(self, major_radius: float, minor_radius: float, center: Any = (0, 0, 0), *,
                 axis: Any = "z", color: Any = (1, 1, 1), alpha: float | None = None,
                 material: str | None = None) -> None:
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
        params = {"center": as_vec3(center, "center", f), "axis": parse_axis(axis, "axis", f),
                  "major_radius": big, "minor_radius": small}
        self._set_leaf(_TorusSolid.make(params, color, alpha, f))


class Capsule(Asset):
    """A rod with hemispherical ends of ``radius``. ``p0``/``p1`` are its two
    tips (the ends of the rounded caps), or ``height`` is its full length
    centred at ``center`` along ``axis``: it fills the same length as the
    Cylinder given the same arguments. ``height = 2 * radius`` is a sphere."""

    def __init__(self, radius: float, p0: Any = None, p1: Any = None, *,
                 height: float | None = None, center: Any = (0, 0, 0), axis: Any = "z",
                 color: Any = (1, 1, 1), alpha: float | None = None,
                 material: str | None = None) -> None:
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
        self._set_leaf(_CapsuleSolid.make(params, color, alpha, f))


class Tube(Asset):
    """A hollow cylinder (pipe, rim, ring, cup wall without a floor): the
    space between ``outer_radius`` and ``inner_radius``, placed like
    :class:`Cylinder` by ``p0``/``p1`` or by ``height``, ``center``, ``axis``."""

    def __init__(self, outer_radius: float, inner_radius: float, p0: Any = None, p1: Any = None, *,
                 height: float | None = None, center: Any = (0, 0, 0), axis: Any = "z",
                 color: Any = (1, 1, 1), alpha: float | None = None,
                 material: str | None = None) -> None:
        super().__init__(label="Tube", material=material)
        f = "Tube"
        outer = positive(outer_radius, "outer_radius", f)
        inner = non_negative(inner_radius, "inner_radius", f)
        if inner == 0:
            raise DslArgumentError(f"{f}: inner_radius must be > 0, got {inner_radius!r}; a solid rod is "
                                   f"Cylinder(radius, height=h)")
        if inner >= outer:
            raise DslArgumentError(
                f"{f}: inner_radius must be < outer_radius, got inner_radius={inner_radius!r} with "
                f"outer_radius={outer_radius!r} (the wall thickness is outer_radius - inner_radius)"
            )
        a, b = _axis_ends(f, p0, p1, height, center, axis)
        params = {"p0": a, "p1": b, "outer_radius": outer, "inner_radius": inner}
        self._set_leaf(_TubeSolid.make(params, color, alpha, f))


# The paper exposes both spellings; they are the same classes.
cube = Cube
sphere = Sphere
cylinder = Cylinder
cone = Cone
rounded_cube = RoundedCube
torus = Torus
capsule = Capsule
tube = Tube
