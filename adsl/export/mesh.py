"""Single-file mesh export: OBJ (+ MTL colours), binary STL, binary PLY, GLB.

OBJ, STL and PLY keep aDSL's Z-up world coordinates at the initial pose (no
axis swap: these formats carry no convention, and CAD/slicer tools expect
Z-up). OBJ writes one ``o`` object per part, named by its path, with a
material per distinct colour in a ``.mtl`` next to it (``Kd`` colour, ``d``
alpha). PLY stores per-vertex RGBA colours. STL has no colour. ``.glb`` is
delegated to :mod:`adsl.export.glb` (which converts to Y-up).
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from adsl.export._io import output_path, write_files
from adsl.export._prepare import material_name, scene_for_export

__all__ = ["export_mesh", "Piece", "concatenate_pieces", "obj_and_mtl", "stl_bytes", "ply_bytes", "MESH_SUFFIXES"]

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb")


class Piece(NamedTuple):
    """One coloured mesh to write (a part, possibly moved into a link frame)."""

    name: str
    vertices: np.ndarray  # (n, 3) float
    faces: np.ndarray  # (m, 3) int
    color: tuple[float, float, float]
    alpha: float
    textures: tuple = ()  # adsl.scene.Texture in this piece's frame (MJCF draws them; other formats keep the colour)


def export_mesh(obj, path) -> str:
    """Write ``obj`` (Asset or Scene) to ``path``; the format follows the suffix
    (``.obj`` with a ``.mtl`` beside it, binary ``.stl``, binary ``.ply``,
    ``.glb``). Returns the path."""
    path = output_path(path, MESH_SUFFIXES, "export_mesh")
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".glb":
        from adsl.export.glb import export_glb

        return export_glb(obj, path)
    scene = scene_for_export(obj, "export_mesh")
    pieces = [Piece(p.path, p.vertices, p.faces, p.color, p.alpha) for p in scene.parts]
    if suffix == ".obj":
        mtl_path = os.path.splitext(path)[0] + ".mtl"
        obj_data, mtl_data = obj_and_mtl(pieces, os.path.basename(mtl_path), scene.label)
        write_files({mtl_path: mtl_data, path: obj_data})
    elif suffix == ".stl":
        write_files({path: stl_bytes(pieces, scene.label)})
    else:
        write_files({path: ply_bytes(pieces, scene.label)})
    return path


def obj_and_mtl(pieces: Sequence[Piece], mtl_filename: str, title: str = "") -> tuple[bytes, bytes]:
    """Wavefront OBJ text referencing ``mtl_filename``, and that MTL's text."""
    out = io.StringIO()
    # One line whatever the label holds: a newline would start OBJ statements of its own.
    out.write(f"# {' '.join((title or 'aDSL asset').split())}: written by adsl-mcp (Z-up, scene units)\n")
    out.write(f"mtllib {mtl_filename}\n")
    materials: dict[str, tuple] = {}
    offset = 1  # OBJ indices are 1-based and global across objects
    for piece in pieces:
        name = material_name(piece.color, piece.alpha)
        materials.setdefault(name, (piece.color, piece.alpha))
        out.write(f"o {_obj_name(piece.name)}\nusemtl {name}\n")
        # One %-format per block is much faster than numpy.savetxt's per-row loop.
        out.write("v %.9g %.9g %.9g\n" * len(piece.vertices) % tuple(piece.vertices.ravel().tolist()))
        out.write("f %d %d %d\n" * len(piece.faces) % tuple((piece.faces + offset).ravel().tolist()))
        offset += len(piece.vertices)
    mtl = io.StringIO()
    mtl.write("# materials written by adsl-mcp\n")
    for name, (color, alpha) in materials.items():
        r, g, b = color
        mtl.write(
            f"newmtl {name}\nKa 0 0 0\nKd {r:.6g} {g:.6g} {b:.6g}\nKs 0.1 0.1 0.1\nNs 20\nd {alpha:.6g}\nillum 2\n\n"
        )
    return out.getvalue().encode("utf-8"), mtl.getvalue().encode("utf-8")


def _obj_name(name: str) -> str:
    # OBJ statements are whitespace-separated: a name must be one token.
    return "_".join(name.split()) or "part"


def concatenate_pieces(pieces: Sequence[Piece]) -> tuple[np.ndarray, np.ndarray]:
    """All pieces as one (vertices, faces) mesh, in order."""
    vertices = np.concatenate([p.vertices for p in pieces]).astype(np.float64)
    offsets = np.cumsum([0] + [len(p.vertices) for p in pieces[:-1]])
    faces = np.concatenate([p.faces + o for p, o in zip(pieces, offsets, strict=False)])
    return vertices, faces


def stl_bytes(pieces: Sequence[Piece], title: str = "") -> bytes:
    """Binary STL of all pieces (float32 triangles with unit face normals)."""
    vertices, faces = concatenate_pieces(pieces)
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    data = np.zeros(len(faces), dtype=record)
    data["normal"] = normals
    data["v"] = tri
    # The header must not start with "solid", or readers take the file for ASCII STL.
    header = f"adsl-mcp binary STL {title}".encode("ascii", "replace")[:80].ljust(80, b" ")
    return header + np.uint32(len(faces)).tobytes() + data.tobytes()


def ply_bytes(pieces: Sequence[Piece], title: str = "") -> bytes:
    """Binary little-endian PLY with per-vertex RGBA colours (uchar)."""
    vertices, faces = concatenate_pieces(pieces)
    vertex = np.zeros(
        len(vertices),
        dtype=[
            ("x", "<f4"),
            ("y", "<f4"),
            ("z", "<f4"),
            ("red", "u1"),
            ("green", "u1"),
            ("blue", "u1"),
            ("alpha", "u1"),
        ],
    )
    vertex["x"], vertex["y"], vertex["z"] = vertices.T
    rgba = np.concatenate(
        [np.tile(np.round(np.array([*p.color, p.alpha]) * 255), (len(p.vertices), 1)) for p in pieces]
    ).astype(np.uint8)
    for i, channel in enumerate(("red", "green", "blue", "alpha")):
        vertex[channel] = rgba[:, i]
    face = np.zeros(len(faces), dtype=[("n", "u1"), ("v", "<i4", 3)])
    face["n"] = 3
    face["v"] = faces
    safe_title = " ".join((title or "aDSL asset").split())
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"comment {safe_title}: written by adsl-mcp (Z-up)\n"
        f"element vertex {len(vertices)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
        f"element face {len(faces)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    return header.encode("ascii", "replace") + vertex.tobytes() + face.tobytes()
