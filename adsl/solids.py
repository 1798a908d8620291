"""Tessellation and CSG through manifold3d.

Primitive meshes come from cached unit templates mapped by the primitive's
affine matrix (no kernel call per part). Boolean nodes are evaluated once per
tolerance with ``Manifold.batch_boolean`` and cached on the node as a
:class:`Solid`, kept in the frame the CSG ran in; transforming a boolean only
changes that frame's matrix instead of recomputing the CSG.

``tolerance`` is relative: the mesh of a curved surface stays within
``tolerance * radius`` of the true surface.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np
from manifold3d import CrossSection, Manifold, OpType

from adsl import derived
from adsl.choices import BOOLEAN_MODES
from adsl.errors import DslArgumentError, GeometryError
from adsl.walks import posed_leaves

__all__ = [
    "DEFAULT_TOLERANCE",
    "AffineLeaf",
    "BooleanLeaf",
    "PartMesh",
    "Piece",
    "Solid",
    "Template",
    "boolean_solid",
    "check_tolerance",
    "manifold_from_mesh",
    "merge_duplicate_vertices",
    "primitive_mesh",
    "revolved_template",
    "segments_for",
    "union_mesh",
    "unit_template",
]

DEFAULT_TOLERANCE = 0.005
_MAX_SEGMENTS = 512


def check_tolerance(tolerance: float) -> float:
    t = float(tolerance)
    if not (math.isfinite(t) and 1e-5 <= t <= 0.2):
        raise DslArgumentError(
            f"evaluate: tolerance is relative to the radius and must be in [1e-05, 0.2], got {tolerance!r}"
        )
    return t


class Template(NamedTuple):
    """A tessellated unit solid: its mesh, its largest gap to the true surface
    (relative to the unit size) and the same solid as a manifold."""

    vertices: np.ndarray
    faces: np.ndarray
    deviation: float
    manifold: Manifold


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


@lru_cache(maxsize=64)
def segments_for(kind: str, tolerance: float) -> int:
    """Circular segment count (a multiple of 4) keeping ``kind``'s relative
    tessellation error within ``tolerance``."""
    n = 4 * max(2, math.ceil(math.pi / math.acos(1.0 - tolerance) / 4))
    if kind in ("cylinder", "cone"):  # flat facets: only the rim polygon deviates
        return n
    while n < _MAX_SEGMENTS and unit_template("sphere", n).deviation > tolerance:
        n += 4
    return n


def _circle_segments(tolerance: float) -> int:
    """Segments (a multiple of 4, at most the cap) of a regular polygon
    inscribed in a unit circle whose chord sag ``1 - cos(pi / n)`` is within ``tolerance``."""
    n = 4 * max(2, math.ceil(math.pi / math.acos(1.0 - min(tolerance, 0.5)) / 4))
    return min(n, _MAX_SEGMENTS)


def _sag(n: int) -> float:
    return 1.0 - math.cos(math.pi / n)


@lru_cache(maxsize=256)
def revolved_template(kind: str, ratio: float, tolerance: float) -> Template:
    """A unit torus, capsule or tube revolved from its (r, z) profile with
    manifold3d. The profile's vertices lie on the true outline and every
    revolved band is a ring of flat trapezoids, so the gap to the surface is
    at most the profile's chord sag plus the revolution's sag at the widest
    radius; the segment counts split the tolerance between the two."""
    if kind == "tube":  # flat profile: only the revolution sags
        n = _circle_segments(tolerance)
        outline = [(ratio, 0.0), (1.0, 0.0), (1.0, 1.0), (ratio, 1.0)]
        deviation = _sag(n)
    elif kind == "torus":  # relative to the minor radius, which ``ratio`` is
        m = _circle_segments(tolerance / 2)
        n = _circle_segments(ratio * tolerance / (2 * (1 + ratio)))
        a = 2 * math.pi * np.arange(m) / m
        outline = np.column_stack([1 + ratio * np.cos(a), ratio * np.sin(a)])
        deviation = ratio * _sag(m) + (1 + ratio) * _sag(n)
    else:  # capsule of radius 1 and length ``ratio``: two quarter arcs joined by the side
        n = m = _circle_segments(tolerance / 2)
        a = np.linspace(-math.pi / 2, 0.0, m // 4 + 1)
        bottom = np.column_stack([np.cos(a), 1 + np.sin(a)])
        top = np.column_stack([np.cos(a[::-1]), ratio - 1 - np.sin(a[::-1])])
        outline = np.vstack([bottom, top[1:] if ratio - 2 <= 1e-12 else top])
        outline[np.abs(outline[:, 0]) < 1e-12, 0] = 0.0
        deviation = _sag(m) + _sag(n)
    man = Manifold.revolve(CrossSection([np.asarray(outline, dtype=np.float64)]), n)
    v, f = _arrays(man)
    return Template(v, f, deviation, man)


@lru_cache(maxsize=128)
def unit_template(kind: str, n: int) -> Template:
    """The unit ``'cube'`` (centred), ``'sphere'`` or ``'cylinder'`` (radius 1,
    z from 0 to 1) with ``n`` segments around."""
    if kind == "cube":
        man = Manifold.cube((1.0, 1.0, 1.0), center=True)
    elif kind == "sphere":
        man = Manifold.sphere(1.0, n)
    elif kind == "cylinder":
        man = Manifold.cylinder(1.0, 1.0, 1.0, n)
    else:
        raise DslArgumentError(f"no template for {kind!r}")
    v, f = _arrays(man)
    return Template(v, f, _inscribed_deviation(v, f, kind), man)


@lru_cache(maxsize=512)
def rounded_template(hx: float, hy: float, hz: float, r: float, n: int) -> Template:
    """Rounded box as the hull of eight tessellated corner spheres."""
    sphere = unit_template("sphere", n)
    sv = sphere.vertices * r
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    inner = np.array([hx, hy, hz]) - r
    pts = (sv[None, :, :] + (corners * inner)[:, None, :]).reshape(-1, 3)
    man = Manifold.hull_points(pts)
    v, f = _arrays(man)
    return Template(v, f, sphere.deviation * r, man)


@lru_cache(maxsize=512)
def cone_template(low: float, high: float, n: int) -> Template:
    """Unit frustum (end radii ``low`` at z=0 and ``high`` at z=1, the larger
    being 1). Both rims have their vertices at the same angles, so every side
    facet is a flat trapezoid and the widest gap to the true surface is the
    chord sag of the unit rim, ``1 - cos(pi / n)``."""
    man = Manifold.cylinder(1.0, low, high, n)
    v, f = _arrays(man)
    return Template(v, f, 1.0 - math.cos(math.pi / n), man)


def _arrays(man: Manifold) -> tuple[np.ndarray, np.ndarray]:
    mesh = man.to_mesh64()
    v = np.ascontiguousarray(np.asarray(mesh.vert_properties)[:, :3], dtype=np.float64)
    f = np.ascontiguousarray(np.asarray(mesh.tri_verts), dtype=np.int64)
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


def union_mesh(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray] | None:
    """The boolean union of closed meshes as one mesh, or None when any of
    them is not a closed solid (the union would be meaningless)."""
    from manifold3d import Error

    solids = [manifold_from_mesh(v, f) for v, f in meshes]
    if any(m.status() != Error.NoError for m in solids):
        return None
    return _arrays(_combine(solids, OpType.Add))


def _inscribed_deviation(v: np.ndarray, f: np.ndarray, kind: str) -> float:
    """Largest gap between a unit template (vertices on the surface) and the surface."""
    if kind == "cube":
        return 0.0
    tri = v[f]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    if kind == "cylinder":
        normal[:, 2] = 0.0  # caps are exact; side faces are vertical
    length = np.linalg.norm(normal, axis=1)
    side = length > 1e-12
    normal = normal[side] / length[side, None]
    dist = np.einsum("ij,ij->i", normal, tri[side, 0])
    return float(max(0.0, 1.0 - dist.min()))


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
        return Piece(self.xform if pose is None else pose @ self.xform,
                     self.matrix if pose is None else pose @ self.matrix,
                     self.template(tolerance)[3], self.mesh_deviation(pose, tolerance), self)

    def leaf_part(self, node, pose: np.ndarray | None, tolerance: float) -> PartMesh:
        verts, faces, deviation = self.mesh(pose, tolerance)
        return PartMesh(verts, faces, deviation, self.bounds(pose), self.color, self.alpha, self.kind,
                        self.matrix if pose is None else pose @ self.matrix)


def primitive_mesh(prim, pose: np.ndarray | None, tolerance: float):
    """World (vertices, faces, deviation) of a primitive, outward winding."""
    return prim.mesh(pose, tolerance)


class Solid:
    """An evaluated boolean: a manifold in its own frame, the ``frame`` matrix
    taking it to the world (``None``: already there), and its tessellation
    error in scene units."""

    def __init__(self, local: Manifold, frame: np.ndarray | None, deviation: float) -> None:
        self.local = local
        self.frame = frame
        self.deviation = float(deviation)
        self._world: Manifold | None = None
        self._arrays: tuple[np.ndarray, np.ndarray] | None = None

    def copy(self) -> Solid:
        """The same solid as a new object (the kernel's manifold is immutable and shared)."""
        out = Solid(self.local, self.frame, self.deviation)
        out._world, out._arrays = self._world, self._arrays
        return out

    def transformed(self, m: np.ndarray) -> Solid:
        stretch = float(np.linalg.norm(m[:3, :3], 2))
        frame = m if self.frame is None else m @ self.frame
        return Solid(self.local, frame, self.deviation * stretch)

    @property
    def manifold(self) -> Manifold:
        if self._world is None:
            self._world = self.local if self.frame is None else self.local.transform(_affine(self.frame))
        return self._world

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if self._arrays is None:
            self._arrays = _arrays(self.manifold)
        return self._arrays

    @property
    def is_empty(self) -> bool:
        return self.local.is_empty()

    def bounds(self) -> np.ndarray | None:
        if self.local.is_empty():
            return None
        b = self.manifold.bounding_box()
        return np.array([b[:3], b[3:]], dtype=np.float64)


def _affine(m: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(m[:3, :4])


_OPS = {"union": OpType.Add, "intersection": OpType.Intersect}
_MODES = BOOLEAN_MODES


def boolean_solid(node, tolerance: float) -> Solid:
    """The cached solid of a boolean node (operands are every leaf below each
    operand, joint children posed at their initial value).

    The CSG runs in the frame of the first operand's first leaf when that
    frame rotates: faces the program made coplanar are then exactly coplanar
    again (rotated world coordinates differ in the last bits, and the kernel
    answers such near-coincident faces with zero-thickness fins), and a
    boolean rotated before its first evaluation gives the same solid as one
    rotated after. Fins the frame cannot prevent are collapsed afterwards."""
    return derived.memo(node, derived.solid_key(tolerance), lambda: _evaluate_boolean(node, tolerance))


def _evaluate_boolean(node, tolerance: float) -> Solid:
    placed = [[leaf._leaf.leaf_piece(leaf, pose, tolerance) for leaf, pose in posed_leaves(child)]
              for child in node._parts.values()]
    frame = _working_frame(placed)
    to_frame = None if frame is None else np.linalg.inv(frame)
    operands, deviation, rounded = [], 0.0, False
    for pieces in placed:
        manifolds = []
        for piece in pieces:
            m = _matrix_in_frame(piece, frame, to_frame)
            manifolds.append(piece.body if m is None else piece.body.transform(_affine(m)))
            rounded = rounded or (m is not None and not _axis_aligned(m))
            deviation = max(deviation, piece.deviation)
        operands.append(_combine(manifolds, OpType.Add))
    result = _apply(node._boolean, operands)
    status = result.status()
    if status.name != "NoError":
        raise GeometryError(
            f"boolean_{node._boolean} on {node.label!r} failed in the geometry kernel: {status.name}",
            status=status.name,
        )
    # Leftovers come from operands placed through rounded (rotated)
    # coordinates, and from intersections of exactly touching faces (a flat
    # sheet); elsewhere skipping the clean-up saves time.
    if rounded or node._boolean == "intersection":
        result = _without_slivers(result)
    return Solid(result, frame, deviation)


class BooleanLeaf:
    """The leaf kind of a boolean node: one solid made of its operands (the
    node's parts), evaluated by the kernel and cached per tolerance."""

    kind = "boolean"

    def __init__(self, mode: str) -> None:
        if mode not in _MODES:
            raise DslArgumentError(f"unknown boolean mode {mode!r}; valid: {', '.join(_MODES)}")
        self.boolean_mode = mode

    def transformed(self, m: np.ndarray) -> BooleanLeaf:
        return self  # the geometry is the operands'; they carry the transform

    def _posed(self, node, pose: np.ndarray | None, tolerance: float = DEFAULT_TOLERANCE) -> Solid:
        solid = boolean_solid(node, tolerance)
        return solid if pose is None else solid.transformed(pose)

    def leaf_bounds(self, node, pose: np.ndarray | None) -> np.ndarray | None:
        return self._posed(node, pose).bounds()

    def leaf_support(self, node, directions: np.ndarray, pose: np.ndarray | None):
        solid = boolean_solid(node, DEFAULT_TOLERANCE)
        if solid.is_empty:
            return None
        verts = solid.arrays[0]
        if pose is not None:
            verts = verts @ pose[:3, :3].T + pose[:3, 3]
        values, points = [], []
        for direction in directions:
            proj = verts @ direction
            best = proj.max()
            scale = max(1.0, float(np.abs(proj).max()))
            values.append(float(best))
            points.append(verts[proj >= best - 1e-9 * scale].mean(axis=0))
        return np.array(values), np.array(points)

    def leaf_piece(self, node, pose: np.ndarray | None, tolerance: float) -> Piece:
        sub = self._posed(node, pose, tolerance)
        return Piece(sub.frame, sub.frame, sub.local, sub.deviation, None)

    def leaf_part(self, node, pose: np.ndarray | None, tolerance: float) -> PartMesh | None:
        solid = self._posed(node, pose, tolerance)
        bounds = solid.bounds()
        if bounds is None:  # the boolean removed everything
            return None
        verts, faces = solid.arrays
        rgba = node.get_link_rgba()  # link colour if set, else the base operand's
        return PartMesh(verts, faces, solid.deviation, bounds, rgba[:3], rgba[3], "boolean")


def _working_frame(placed) -> np.ndarray | None:
    """The first leaf's frame when it rotates or shears; ``None`` (world)
    when it only moves, scales or swaps axes, which keeps faces exact."""
    first = next((pieces[0].frame for pieces in placed if pieces), None)
    return None if first is None or _axis_aligned(first) else first


def _axis_aligned(m: np.ndarray) -> bool:
    """True when ``m`` maps the axes onto the axes (one non-zero per row)."""
    return bool(np.all(np.count_nonzero(m[:3, :3], axis=1) == 1))


def _matrix_in_frame(piece: Piece, frame, to_frame) -> np.ndarray | None:
    """A leaf's matrix in the working frame (``None``: the identity); its own
    local matrix, unrounded, when its frame is the working frame."""
    if frame is None:
        return piece.world
    if piece.frame is not None and np.array_equal(piece.frame, frame):
        own = piece.source  # a boolean's manifold is already in its frame
        return None if own is None else own.local_matrix
    return to_frame if piece.world is None else to_frame @ piece.world


def _without_slivers(result: Manifold) -> Manifold:
    """``result`` with zero-thickness leftovers of near-coincident faces
    collapsed: ``as_original`` rejoins coplanar triangles that came from
    different operands, so ``simplify`` (at the kernel's own tolerance) may
    merge across them."""
    return result.as_original().simplify()


def _combine(pieces: list[Manifold], op: OpType) -> Manifold:
    if not pieces:
        return Manifold()
    if len(pieces) == 1:
        return pieces[0]
    return Manifold.batch_boolean(pieces, op)


def _apply(mode: str, operands: list[Manifold]) -> Manifold:
    if mode in _OPS:
        return _combine(operands, _OPS[mode])
    if mode == "difference":
        base, rest = operands[0], operands[1:]
        return base if not rest else base - _combine(rest, OpType.Add)
    if mode == "hull":
        return Manifold.batch_hull(operands)
    if mode == "xor":  # odd-parity region: fold pairwise symmetric differences
        out = operands[0]
        for other in operands[1:]:
            out = (out - other) + (other - out)
        return out
    raise DslArgumentError(f"unknown boolean mode {mode!r}")

