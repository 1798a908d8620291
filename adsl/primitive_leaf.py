"""The primitive leaf: one analytic solid as an affine image of a unit shape.

A :class:`Primitive` record holds a primitive's construction parameters plus
one affine ``xform`` accumulated by transforms, and the ``matrix`` from its
canonical unit shape (see :mod:`adsl.unit_shapes`) to the world. Exact support
functions of the unit shape give exact bounds under any transform.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from adsl.axes import alpha01, color3
from adsl.leaves import AffineLeaf
from adsl.tessellation import Template, local_tolerance, revolved_counts, segments_for

__all__ = ["Primitive"]


@dataclass(frozen=True, eq=False)
class Primitive(AffineLeaf, ABC):
    """One primitive solid: ``world = xform @ local`` (read-only values).

    The base of every analytic leaf kind, and the extension point for new
    ones: a kind is one subclass naming its ``kind`` and giving
    :meth:`local_frame` (unit shape -> own frame), :meth:`unit_support`
    (exact support points, hence exact bounds under any transform) and
    :meth:`template` (its tessellated unit solid). Bounds, CSG, the Scene and
    every export reach a leaf only through the leaf protocol that
    :class:`adsl.leaves.AffineLeaf` implements from those, so a new kind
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
        return cls(MappingProxyType(params), xform, local, color3(color, "color", func), alpha01(alpha, "alpha", func))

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
        """The unit shape tessellated for the chord error of ``tolerance`` at its world size
        (its deviation relative to the unit shape)."""

    # -- shared by every kind -------------------------------------------------
    def segments(self, kind: str, tolerance: float, radius: float = 1.0) -> int:
        """Segments per turn for a curve of unit-shape ``radius``: ``resolution=``
        if given, else from its size in the world (joint poses are rigid, so the
        count does not change with the pose)."""
        res = self.params.get("resolution")
        if res is not None:
            return res
        return segments_for(kind, local_tolerance(tolerance, radius * self.surface_scale()))

    def counts(self, kind: str, ratio: float, tolerance: float) -> tuple[int, int]:
        """(around, profile) segments of a revolved unit shape (torus, capsule, tube)."""
        return revolved_counts(kind, ratio, self.surface_scale(), tolerance, self.params.get("resolution"))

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
