"""Mass, centre of mass and inertia of closed triangle meshes.

Each triangle and a reference point span a tetrahedron whose signed volume,
first and second moments have closed forms; over a closed, outward-wound
mesh they sum to the solid's (the divergence theorem). Exporters weigh
links with this, so a URDF or MJCF export needs no mesh library loaded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MassProperties", "mass_properties"]


@dataclass(frozen=True)
class MassProperties:
    volume: float
    mass: float
    center: np.ndarray  # (3,) centre of mass
    inertia: np.ndarray  # (3, 3) about the centre of mass, axes of the mesh's frame


def mass_properties(triangles: np.ndarray, density: float = 1.0) -> MassProperties:
    """Properties of the solid bounded by ``triangles`` ((n, 3, 3), outward winding) at ``density``."""
    tri = np.asarray(triangles, dtype=np.float64)
    reference = tri.reshape(-1, 3).mean(axis=0) if len(tri) else np.zeros(3)
    a, b, c = np.moveaxis(tri - reference, 1, 0)  # moments about a point near the mesh: no cancellation
    det = np.einsum("ij,ij->i", a, np.cross(b, c))  # six times each tetrahedron's signed volume
    volume = float(det.sum() / 6.0)
    s = a + b + c
    first = (det[:, None] * s).sum(axis=0) / 24.0  # integral of x over the solid
    # integral of x x^T over the tetrahedron (reference, a, b, c): det/120 (aa' + bb' + cc' + ss')
    second = np.einsum("i,ij,ik->jk", det, a, a) + np.einsum("i,ij,ik->jk", det, b, b)
    second += np.einsum("i,ij,ik->jk", det, c, c) + np.einsum("i,ij,ik->jk", det, s, s)
    second /= 120.0
    offset = first / volume if volume else np.zeros(3)
    covariance = second - volume * np.outer(offset, offset)  # about the centre of mass
    inertia = density * (np.trace(covariance) * np.eye(3) - covariance)
    return MassProperties(volume, density * volume, offset + reference, inertia)
