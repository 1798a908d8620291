"""Smooth shading with sharp creases: per-corner normals for a triangle mesh.

A corner's normal averages the normals of the faces around its vertex that
lie within the crease angle of its own face, weighted by each face's angle
at that vertex (so thin revolve strips and fan apexes do not skew it).
Curved surfaces (a sphere, a lathe, a torus) then shade as one smooth
surface, while box edges, cylinder rims and a vase's lip stay sharp. The
renderer uses the corner normals directly; the GLB exporter splits each
vertex into one copy per distinct normal.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CREASE_DEGREES", "corner_normals", "split_by_normals"]

#: Faces meeting at more than this stay sharp. A tessellated curve bends by
#: 360/segments per edge (11 deg at 32 segments); box edges and rims bend 90.
CREASE_DEGREES = 35.0


def corner_normals(vertices: np.ndarray, faces: np.ndarray, crease_degrees: float = CREASE_DEGREES) -> np.ndarray:
    """(m, 3, 3) unit normals of every triangle corner (zero for a corner of a zero-area triangle)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if not len(f):
        return np.zeros((0, 3, 3))
    tri = v[f]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.divide(normal, length, out=np.zeros_like(normal), where=length > 0)
    # the angle of each triangle at each of its corners
    a = tri[:, [1, 2, 0]] - tri
    b = tri[:, [2, 0, 1]] - tri
    cos = np.einsum("ijk,ijk->ij", a, b) / np.maximum(np.linalg.norm(a, axis=2) * np.linalg.norm(b, axis=2), 1e-300)
    weight = np.arccos(np.clip(cos, -1.0, 1.0)).ravel()
    corner_vertex = f.ravel()
    corner_face = np.repeat(np.arange(len(f)), 3)
    # every pair of corners that share a vertex
    order = np.argsort(corner_vertex, kind="stable")
    _, start, count = np.unique(corner_vertex[order], return_index=True, return_counts=True)
    group = np.repeat(np.arange(len(start)), count)  # group of each sorted corner
    reps = count[group]
    i = np.repeat(np.arange(len(order)), reps)
    j = np.repeat(start[group], reps) + (np.arange(reps.sum()) - np.repeat(np.cumsum(reps) - reps, reps))
    ci, cj = order[i], order[j]
    ni, nj = normal[corner_face[ci]], normal[corner_face[cj]]
    keep = np.einsum("ij,ij->i", ni, nj) >= np.cos(np.radians(crease_degrees))
    ci, cj = ci[keep], cj[keep]
    out = np.zeros((len(corner_vertex), 3))
    contribution = normal[corner_face[cj]] * weight[cj, None]
    for k in range(3):
        out[:, k] = np.bincount(ci, weights=contribution[:, k], minlength=len(corner_vertex))
    length = np.linalg.norm(out, axis=1, keepdims=True)
    out = np.divide(out, length, out=np.zeros_like(out), where=length > 1e-300)
    return out.reshape(-1, 3, 3)


def split_by_normals(vertices: np.ndarray, faces: np.ndarray, crease_degrees: float = CREASE_DEGREES):
    """(vertices, faces, normals) with each vertex repeated once per distinct
    corner normal, for formats with one normal per vertex (glTF)."""
    f = np.asarray(faces, dtype=np.int64)
    normals = corner_normals(vertices, f, crease_degrees).reshape(-1, 3)
    if not len(f):
        return np.asarray(vertices), f, np.zeros((len(vertices), 3))
    key = np.column_stack([f.ravel(), np.round(normals * 1e6).astype(np.int64)])
    unique, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    v = np.asarray(vertices)[unique[:, 0]]
    n = normals[first]
    zero = np.linalg.norm(n, axis=1) < 0.5  # degenerate corners: any unit normal keeps viewers happy
    n[zero] = (0.0, 0.0, 1.0)
    return v, inverse.reshape(-1, 3), n
