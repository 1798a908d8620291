"""Triangle meshes and manifold3d solids: conversion both ways."""

from __future__ import annotations

import numpy as np
from manifold3d import Manifold

__all__ = ["manifold_from_mesh", "merge_duplicate_vertices", "mesh_arrays"]


def mesh_arrays(man: Manifold) -> tuple[np.ndarray, np.ndarray]:
    """Read-only float64 vertices and int64 faces of a manifold."""
    mesh = man.to_mesh64()
    v = np.asarray(mesh.vert_properties)[:, :3]
    f = np.asarray(mesh.tri_verts, dtype=np.int64)
    if man.num_prop() > 0 and len(mesh.merge_from_vert):
        # vertex properties (normals from smooth) split a vertex where they differ, which would
        # leave the mesh open along creases: join each copy back to the vertex it came from
        remap = np.arange(len(v))
        remap[np.asarray(mesh.merge_from_vert, dtype=np.int64)] = np.asarray(mesh.merge_to_vert, dtype=np.int64)
        used, f = np.unique(remap[f], return_inverse=True)
        v, f = v[used], f.reshape(-1, 3)
    v = np.ascontiguousarray(v, dtype=np.float64)
    f = np.ascontiguousarray(f, dtype=np.int64)
    v.setflags(write=False)
    f.setflags(write=False)
    return v, f


def manifold_from_mesh(vertices: np.ndarray, faces: np.ndarray) -> Manifold:
    """A triangle mesh as a float64 ``Manifold``.

    A mesh that is not closed as given (an STL-style triangle soup) is
    retried with exact duplicate vertices merged; one that is still open
    comes back with ``status() != Error.NoError`` (an empty solid)."""
    from manifold3d import Error, Mesh64

    def build(v, f):
        # copies: nanobind refuses read-only arrays
        return Manifold(Mesh64(vert_properties=np.array(v, dtype=np.float64, order="C"),
                               tri_verts=np.array(f, dtype=np.uint64, order="C")))  # fmt: skip

    m = build(vertices, faces)
    if m.status() != Error.NoError:
        m = build(*merge_duplicate_vertices(vertices, faces))
    return m


def merge_duplicate_vertices(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices with exact duplicates merged, and faces remapped onto them."""
    if not len(vertices):
        return vertices, faces
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    f = inverse.reshape(-1)[faces]
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])
    return unique, f[keep]
