"""The unit shapes of the primitive kinds, one :class:`Primitive` subclass each.

Every primitive is an affine image of a canonical unit shape: unit cube centred
at the origin, unit sphere, unit cylinder of radius 1 from z=0 to z=1, a unit
frustum from z=0 to z=1 whose larger end radius is 1, a rounded box, a torus of
major radius 1 around z, a capsule of radius 1 from z=0 to z=length/radius, or
a tube of outer radius 1 from z=0 to z=1. A torus is a circle swept by a ball
and a capsule a segment swept by one, so their supports are sums of two simple
supports.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from adsl.primitive_leaf import Primitive
from adsl.tessellation import (
    cone_template,
    revolved_template,
    rounded_template,
    unit_template,
)

__all__ = [
    "CubeSolid", "SphereSolid", "CylinderSolid", "ConeSolid", "RoundedCubeSolid", "TorusSolid", "CapsuleSolid",
    "TubeSolid", "cone_end_radii",
]  # fmt: skip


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
class CubeSolid(Primitive):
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
class SphereSolid(Primitive):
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
        return unit_template("sphere", self.segments("sphere", tolerance))


@dataclass(frozen=True, eq=False)
class CylinderSolid(Primitive):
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
        return unit_template("cylinder", self.segments("cylinder", tolerance))


@dataclass(frozen=True, eq=False)
class ConeSolid(Primitive):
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
        return cone_template(*cone_end_radii(self.params), self.segments("cone", tolerance))


@dataclass(frozen=True, eq=False)
class RoundedCubeSolid(Primitive):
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
        return rounded_template(
            float(h[0]), float(h[1]), float(h[2]), float(r), self.segments("sphere", tolerance, float(r))
        )


def _uniform_frame(origin: np.ndarray, axis: np.ndarray, r: float) -> np.ndarray:
    """Unit shape around +z -> one around ``axis`` at ``origin``, scaled by ``r`` in every direction."""
    m = np.eye(4)
    u = axis / np.linalg.norm(axis)
    e1, e2 = _perpendicular_pair(u)
    m[:3, 0], m[:3, 1], m[:3, 2] = r * e1, r * e2, r * u
    m[:3, 3] = origin
    return m


@dataclass(frozen=True, eq=False)
class TorusSolid(Primitive):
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
        return revolved_template("torus", self.ratio, *self.counts("torus", self.ratio, tolerance))


@dataclass(frozen=True, eq=False)
class CapsuleSolid(Primitive):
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
        return revolved_template("capsule", self.ratio, *self.counts("capsule", self.ratio, tolerance))


@dataclass(frozen=True, eq=False)
class TubeSolid(CylinderSolid):
    """Unit cylinder with a coaxial hole of radius inner / outer (its hull is the cylinder's)."""

    kind: ClassVar[str] = "tube"

    @staticmethod
    def local_frame(p):
        return _round_frame(p["p0"], p["p1"], p["outer_radius"])

    def template(self, tolerance):
        ratio = self.params["inner_radius"] / self.params["outer_radius"]
        return revolved_template("tube", ratio, *self.counts("tube", ratio, tolerance))
