"""Smooth shading with sharp creases: per-corner normals for a triangle mesh.

A corner's normal averages the normals of the faces around its vertex that
lie within the crease angle of its own face, weighted by each face's angle
at that vertex (so thin revolve strips and fan apexes do not skew it).
Curved surfaces (a sphere, a lathe, a torus) then shade as one smooth
surface, while box edges, cylinder rims and a vase's lip stay sharp. The
renderer uses the corner normals directly; the GLB exporter splits each
vertex into one copy per distinct normal.

Boolean seams need one more rule. Where a rod pierces a tessellated cone, the
kernel puts the seam's vertices *inside* the cone's flat facets: such a
vertex sits on a straight line through one plane (its coplanar faces span
about half a turn), and the rod's faces on the other side of the line may be
within the crease angle. Averaging them bends the cone's normal toward the
rod's at the seam, and the long facet triangles carry that down to the rim
(pleats). So where the faces within ``SEAM_DEGREES`` of a corner's face (its
own surface: one tessellation step of a 30-segment circle) span at least
``_T_DEGREES`` around the vertex, a face further off is across a seam and
not averaged; a corner left with only
its own plane then takes the normals of its facet's other corners, spread
over a few rounds, so the cone shades as if the rod were not there and the
seam stays sharp. A fold between two facets of one surface (a straight
profile segment with a point in the middle) bends by one step and is still
averaged; a real flat face keeps its one normal.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CREASE_DEGREES", "SEAM_DEGREES", "corner_normals", "split_by_normals"]

#: Faces meeting at more than this stay sharp. A tessellated curve bends by
#: 360/segments per edge (11 deg at 32 segments); box edges and rims bend 90.
CREASE_DEGREES = 35.0
#: At a vertex inside a flat facet, faces beyond this are across a boolean seam.
SEAM_DEGREES = 12.0
_T_DEGREES = 150.0  # a surface spanning this much around a vertex passes through it
_COPLANAR = 1.0 - 1e-8  # cos of 0.008 deg: one facet (tessellation steps are >= 1.4 deg)
_SPREAD_ROUNDS = 6  # facet-to-facet steps a seam normal is spread over


def corner_normals(
    vertices: np.ndarray, faces: np.ndarray, crease_degrees: float = CREASE_DEGREES, seams: bool = False
) -> np.ndarray:
    """(m, 3, 3) unit normals of every triangle corner (zero for a corner of a zero-area triangle).

    ``seams``: the mesh comes from a boolean, so apply the seam rule (only a
    boolean has seams; a coarse sweep's 30-degree facet steps next to a flat
    side would otherwise be taken for one)."""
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
    cos = np.einsum("ij,ij->i", ni, nj)
    size = len(corner_vertex)
    coplanar = cos >= _COPLANAR
    near = cos >= np.cos(np.radians(SEAM_DEGREES))
    span = np.bincount(ci[near], weights=weight[cj[near]], minlength=size)
    on_surface = span >= np.radians(_T_DEGREES)  # the corner's own surface covers half a turn around its vertex
    keep = (cos >= np.cos(np.radians(crease_degrees))) & (~(on_surface[ci] & seams) | near)
    out = _gathered(ci[keep], normal[corner_face[cj[keep]]] * weight[cj[keep], None], size)
    cut = np.zeros(size, dtype=bool)
    cut[ci[~keep & (cos >= np.cos(np.radians(crease_degrees)))]] = True  # a seam left out
    flat = cut & (np.einsum("ij,ij->i", out, normal[corner_face]) >= _COPLANAR)
    if flat.any():
        ci, cj = ci[coplanar], cj[coplanar]
        for _ in range(_SPREAD_ROUNDS):
            facet = out.reshape(-1, 3, 3).sum(axis=1)  # each face's corners together
            spread = _gathered(ci, facet[corner_face[cj]] * weight[cj, None], size)
            out[flat] = spread[flat]
    return out.reshape(-1, 3, 3)


def _gathered(ci: np.ndarray, values: np.ndarray, size: int) -> np.ndarray:
    """Unit sums of ``values`` grouped by ``ci`` (zero where they cancel)."""
    out = np.zeros((size, 3))
    for k in range(3):
        out[:, k] = np.bincount(ci, weights=values[:, k], minlength=size)
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return np.divide(out, length, out=np.zeros_like(out), where=length > 1e-300)


def split_by_normals(
    vertices: np.ndarray, faces: np.ndarray, crease_degrees: float = CREASE_DEGREES, seams: bool = False
):
    """(vertices, faces, normals) with each vertex repeated once per distinct
    corner normal, for formats with one normal per vertex (glTF)."""
    f = np.asarray(faces, dtype=np.int64)
    normals = corner_normals(vertices, f, crease_degrees, seams).reshape(-1, 3)
    if not len(f):
        return np.asarray(vertices), f, np.zeros((len(vertices), 3))
    key = np.column_stack([f.ravel(), np.round(normals * 1e6).astype(np.int64)])
    unique, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    v = np.asarray(vertices)[unique[:, 0]]
    n = normals[first]
    zero = np.linalg.norm(n, axis=1) < 0.5  # degenerate corners: any unit normal keeps viewers happy
    n[zero] = (0.0, 0.0, 1.0)
    return v, inverse.reshape(-1, 3), n
