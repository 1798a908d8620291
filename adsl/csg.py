"""Constructive solid geometry through manifold3d.

Boolean nodes are evaluated once per tolerance with ``Manifold.batch_boolean``
and cached on the node as a :class:`Solid`, kept in the frame the CSG ran in;
transforming a boolean only changes that frame's matrix instead of recomputing
the CSG.
"""

from __future__ import annotations

import numpy as np
from manifold3d import Manifold, OpType

from adsl import derived
from adsl.choices import BOOLEAN_MODES
from adsl.errors import DslArgumentError, GeometryError
from adsl.leaves import PartMesh, Piece
from adsl.meshes import manifold_from_mesh, mesh_arrays
from adsl.tessellation import DEFAULT_TOLERANCE
from adsl.walks import posed_leaves

__all__ = ["BooleanLeaf", "Solid", "boolean_solid", "union_mesh"]


def union_mesh(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray] | None:
    """The boolean union of closed meshes as one mesh, or None when any of
    them is not a closed solid (the union would be meaningless)."""
    from manifold3d import Error

    solids = [manifold_from_mesh(v, f) for v, f in meshes]
    if any(m.status() != Error.NoError for m in solids):
        return None
    return mesh_arrays(_combine(solids, OpType.Add))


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
            self._arrays = mesh_arrays(self.manifold)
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
    placed = [
        [leaf._leaf.leaf_piece(leaf, pose, tolerance) for leaf, pose in posed_leaves(child)]
        for child in node._parts.values()
    ]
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
