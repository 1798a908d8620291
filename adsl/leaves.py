"""The leaf protocol's records and its affine implementation.

A leaf is placed for a boolean as a :class:`Piece` and put in the Scene as a
:class:`PartMesh`; :class:`AffineLeaf` derives both (and the mesh, bounds and
support) for every solid that is one fixed template mapped by an affine matrix.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from manifold3d import Manifold

__all__ = ["AffineLeaf", "PartMesh", "Piece", "primitive_mesh"]


class Piece(NamedTuple):
    """One leaf placed for a boolean; ``None`` matrices are the identity."""

    frame: np.ndarray | None  # the leaf's own frame (the transforms applied to it)
    world: np.ndarray | None  # its unit manifold -> world
    body: Manifold
    deviation: float
    source: Any  # has ``local_matrix`` (unit manifold -> own frame, unrounded); None: body is already in ``frame``


class PartMesh(NamedTuple):
    """One leaf as a Scene part: world mesh, error, exact box and appearance."""

    vertices: np.ndarray
    faces: np.ndarray
    deviation: float
    bounds: np.ndarray
    color: tuple[float, float, float]
    alpha: float | None
    kind: str
    unit_frame: np.ndarray | None = None  # template -> world of an affine leaf (exporters' exact shapes)


class AffineLeaf:
    """The leaf protocol (see :mod:`adsl.asset`) for a solid that is a fixed
    mesh mapped by one affine ``matrix``: primitives, profile solids.

    A subclass gives ``kind``, ``xform`` (the transforms applied), ``matrix``
    (template -> world), ``local_matrix`` (template -> own frame, unrounded),
    ``color``, ``alpha``, ``template(tolerance)`` (vertices, faces, relative
    deviation, manifold), ``support(directions, pose)``, ``bounds(pose)``
    and ``surface_scale(pose)``; the rest follows."""

    boolean_mode = None  # only boolean leaves have a mode

    def mesh(self, pose: np.ndarray | None, tolerance: float):
        """World (vertices, faces, deviation), outward winding."""
        v, f, dev, _ = self.template(tolerance)
        a = self.matrix if pose is None else pose @ self.matrix
        verts = v @ a[:3, :3].T + a[:3, 3]
        faces = f[:, ::-1] if np.linalg.det(a[:3, :3]) < 0 else f
        return verts, np.ascontiguousarray(faces), dev * self.surface_scale(pose)

    def mesh_deviation(self, pose: np.ndarray | None, tolerance: float) -> float:
        # Templates carry a relative error; the rounded box's is already in
        # local units (its matrix has no scale), so one stretch factor fits both.
        return self.template(tolerance)[2] * self.surface_scale(pose)

    def leaf_bounds(self, node, pose: np.ndarray | None) -> np.ndarray | None:
        return self.bounds(pose)

    def leaf_support(self, node, directions: np.ndarray, pose: np.ndarray | None):
        return self.support(directions, pose)

    def leaf_piece(self, node, pose: np.ndarray | None, tolerance: float) -> Piece:
        return Piece(
            self.xform if pose is None else pose @ self.xform,
            self.matrix if pose is None else pose @ self.matrix,
            self.template(tolerance)[3],
            self.mesh_deviation(pose, tolerance),
            self,
        )

    def leaf_part(self, node, pose: np.ndarray | None, tolerance: float) -> PartMesh:
        verts, faces, deviation = self.mesh(pose, tolerance)
        return PartMesh(
            verts,
            faces,
            deviation,
            self.bounds(pose),
            self.color,
            self.alpha,
            self.kind,
            self.matrix if pose is None else pose @ self.matrix,
        )


def primitive_mesh(prim, pose: np.ndarray | None, tolerance: float):
    """World (vertices, faces, deviation) of a primitive, outward winding."""
    return prim.mesh(pose, tolerance)
