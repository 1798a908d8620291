"""Rounded and blended solids: round_edges, fillet, blend, smooth.

``round_edges`` is the morphological opening by a ball (every point a ball of
the radius inside the solid can reach), which rounds convex edges to exactly
that radius and leaves flat faces flat. It is computed without a 3D Minkowski
sum (manifold3d's takes tens of seconds on a few hundred triangles):

- a straight prism (a box, a cylinder, an ``extrude`` without twist or taper)
  erodes exactly as its profile offset inwards in 2D, and the eroded prism is
  dilated as the union of convex hulls of ball copies placed on each triangle
  of the eroded profile (a Minkowski sum distributes over a union);
- a full revolution is opened in its (r, z) profile mirrored about the axis;
- any other convex solid erodes as the intersection of its face planes moved
  inwards, and dilates as the hull of ball copies on the eroded vertices.

``fillet`` is the opening's twin, the closing (concave edges filled): in 2D for
prisms and revolutions, and between the solids of a shape as :func:`blend`.

``blend`` unions solids and fills the seam where they meet with a smooth
fillet: the solid ``smin(d_a, d_b) < 0`` of their signed distances (a
quadratic smooth minimum) is meshed near the seam, shrunk a little so that
away from the seam it lies inside the inputs, and unioned with them. The
inputs' own surfaces are kept exactly; only the fillet is a level-set mesh.

``smooth`` is subdivision-surface smoothing with manifold3d (vertex normals,
curved triangles, refined to the tolerance): a box becomes a cushion.
"""

from __future__ import annotations

import math

import numpy as np
from manifold3d import CrossSection, JoinType, Manifold, OpType, triangulate

from adsl.asset import Asset, ensure_asset
from adsl.axes import finite, positive
from adsl.errors import DslArgumentError, DslTypeError
from adsl.solid_ops import frozen, operated, shape_manifold, size_of
from adsl.tessellation import circle_segments, local_tolerance, segments_for

__all__ = ["blend", "fillet", "round_edges", "smooth"]

_SMOOTH_KINDS = ("sphere", "capsule", "torus", "rounded_cube")
_MAX_GRID_POINTS = 120_000
_MAX_PIECES = 64  # convex pieces of a prism's eroded profile (one hull each, then a union)  # a blend's level-set grid (the work stays well under a second)


# -- round_edges -------------------------------------------------------------------------
def round_edges(shape: Asset, radius: float) -> Asset:
    """``shape`` (one solid) with every convex edge rounded to ``radius``; flat faces stay flat.

    Exact for boxes, cylinders, straight extrusions and full revolutions (any
    profile, holes included) and for every convex solid; the radius is in the
    shape's units. A rounded ``cube`` is a ``rounded_cube``.
    """
    f = "round_edges"
    shape = frozen(shape, f)
    r = positive(radius, "radius", f)
    form = _canonical(shape, f)
    if form is not None and form[0] == "smooth":
        return shape.copy()

    def build(tolerance: float) -> tuple[Manifold, float]:
        n = segments_for("sphere", local_tolerance(tolerance, r))  # the ball's own size, like RoundedCube's
        if form is not None:
            kind, data, matrix, scale = form
            rc = r / scale
            if kind == "prism":
                section, z0, z1 = data(tolerance)
                local = _opened_prism(section, z0, z1, rc, n, f)
            else:
                section = data(tolerance)
                around = circle_segments(section.bounds()[2] * scale, tolerance)  # as many as the revolve's
                local = Manifold.revolve(_opened_lathe(section, rc, n, opening=True, func=f), around)
            return local.transform(np.ascontiguousarray(matrix[:3, :4])), tolerance * r
        man = shape_manifold(shape, tolerance, f)
        if not _is_convex(man):
            raise DslArgumentError(
                f"{f}: {shape.label!r} is neither a box, a cylinder, a straight extrude, a full revolve nor "
                f"convex, so its edges cannot be rounded exactly; round the pieces before combining them "
                f"(round_edges(cube(...)), then boolean_union), or build the outline as a profile "
                f"(profile_difference) and extrude it"
            )
        return _opened_convex(man, r, n, f), tolerance * r

    return operated("round_edges", f, shape, {"radius": r}, build)


def _canonical(shape: Asset, func: str):
    """``(kind, data, matrix, scale)`` of a single solid whose opening has a 2D
    form (``'prism'``: ``data(tol) -> (CrossSection, z0, z1)``; ``'lathe'``:
    ``data(tol) -> CrossSection`` in (r, z)), with ``matrix`` taking that form to
    the shape's frame, a similarity of ratio ``scale``; ``('smooth', ...)`` for
    a solid without edges; ``None`` for any other solid."""
    leaf = shape._leaf
    if leaf is None or shape._parts or shape._joints:
        return None
    kind = getattr(leaf, "kind", None)
    if kind in _SMOOTH_KINDS:
        return ("smooth", None, None, 1.0)
    p = getattr(leaf, "params", {})
    if kind == "cube":
        size = np.asarray(p["size"], dtype=np.float64)
        matrix = leaf.matrix @ np.diag([*(1.0 / size), 1.0])

        def data(tol, size=size):
            return CrossSection.square((size[0], size[1]), center=True), -size[2] / 2, size[2] / 2
    elif kind == "cylinder":
        radius, length = float(p["radius"]), float(np.linalg.norm(np.subtract(p["p1"], p["p0"])))
        matrix = leaf.matrix @ np.diag([1 / radius, 1 / radius, 1 / length, 1.0])

        def data(tol, radius=radius, length=length, leaf=leaf):
            return CrossSection.circle(radius, leaf.segments("cylinder", tol)), 0.0, length
    elif kind == "cone":
        r0, r1 = float(p["radius_bottom"]), float(p["radius_top"])
        length = float(np.linalg.norm(np.subtract(p["p1"], p["p0"])))
        big = max(r0, r1)
        matrix = leaf.matrix @ np.diag([1 / big, 1 / big, 1 / length, 1.0])
        outline = np.array([(0.0, 0.0), (r0, 0.0), (r1, length), (0.0, length)])
        outline = outline[[0, 1, 2, 3] if r1 > 0 else [0, 1, 3]] if r0 > 0 else outline[[0, 2, 3]]
        section = CrossSection([outline])
        return ("lathe", lambda tol, section=section: section, matrix, _similarity(matrix, func))
    elif kind == "extrude" and leaf.body.prism is not None:
        prof, h = leaf.body.prism
        matrix = leaf.matrix

        def data(tol, prof=prof, h=h):
            return prof.cross_section(tol), -h / 2, h / 2
    elif kind == "revolve" and leaf.body.lathe is not None:
        prof = leaf.body.lathe
        matrix = leaf.matrix
        scale = _similarity(matrix, func)
        return ("lathe", prof.cross_section, matrix, scale)
    else:
        return None
    return ("prism", data, matrix, _similarity(matrix, func))


def _similarity(matrix: np.ndarray, func: str) -> float:
    lin = matrix[:3, :3]
    gram = lin.T @ lin
    s2 = float(np.trace(gram) / 3)
    if not np.allclose(gram, s2 * np.eye(3), rtol=1e-9, atol=1e-12 * s2):
        raise DslArgumentError(
            f"{func}: the solid was scaled unevenly (by {np.sqrt(np.diag(gram)).round(6).tolist()} along its "
            f"own axes), so a round edge would come out oval; {func} the solid first, then scale it"
        )
    return math.sqrt(s2)


def _ball(r: float, n: int) -> np.ndarray:
    mesh = Manifold.sphere(r, n).to_mesh64()
    return np.asarray(mesh.vert_properties)[:, :3]


def _opened_prism(section: CrossSection, z0: float, z1: float, r: float, n: int, func: str) -> Manifold:
    if z1 - z0 <= 2 * r:
        raise DslArgumentError(
            f"{func}: radius={r:g} is too large: the solid is {z1 - z0:g} thick, and a rounded edge needs "
            f"at most half of that (radius < {(z1 - z0) / 2:g})"
        )
    inner = section.offset(-r, JoinType.Round, quality=n)
    if inner.is_empty() or inner.area() <= 0:
        lo, hi = np.asarray(section.bounds()).reshape(2, 2)
        raise DslArgumentError(
            f"{func}: radius={r:g} is too large for a profile {float((hi - lo).min()):g} across; "
            f"use a radius below half of its narrowest width"
        )
    ball = _ball(r, n)
    return _prism_sum(inner, z0 + r, z1 - r, ball, func)


def _prism_sum(inner: CrossSection, z0: float, z1: float, ball: np.ndarray, func: str) -> Manifold:
    """The prism ``inner`` x [z0, z1] dilated by the ball (its vertex set ``ball``)."""
    polys = [np.asarray(c, dtype=np.float64) for c in inner.to_polygons()]
    if len(polys) == 1 and abs(inner.hull().area() - inner.area()) <= 1e-9 * inner.area():
        pieces = [polys[0]]
    else:
        verts = np.vstack(polys)
        if len(verts) > 4 * _MAX_PIECES:
            raise _too_many(func, len(verts))
        pieces = [verts[c] for c in _convex_pieces(verts, np.asarray(triangulate(polys)).tolist())]
        if len(pieces) > _MAX_PIECES:
            raise _too_many(func, len(pieces))
    hulls = []
    for pts in pieces:
        corners = np.vstack([np.column_stack([pts, np.full(len(pts), z)]) for z in (z0, z1)])
        hulls.append(Manifold.hull_points((corners[:, None, :] + ball[None, :, :]).reshape(-1, 3)))
    return hulls[0] if len(hulls) == 1 else Manifold.batch_boolean(hulls, OpType.Add)


def _too_many(func: str, count: int) -> DslArgumentError:
    return DslArgumentError(
        f"{func}: this profile has too many inside corners to round in 3D (its eroded outline has {count} corners or "
        f"convex pieces; at most {_MAX_PIECES} pieces are rounded); round its outline in 2D instead, "
        f"extrude(offset_profile(offset_profile(profile, -r), r), h), or round a simpler profile"
    )


def _convex_pieces(verts: np.ndarray, tris: list[list[int]]) -> list[list[int]]:
    """Triangles merged across shared edges while the result stays convex
    (Hertel-Mehlhorn): a few convex pieces instead of many slivers, so far
    fewer hulls to union."""
    pieces = [list(t) if _ccw2(verts, t) else list(t)[::-1] for t in tris]
    merged = True
    while merged:
        merged = False
        owner = {}
        for i, poly in enumerate(pieces):
            for a, b in zip(poly, poly[1:] + poly[:1], strict=True):
                owner[(a, b)] = i
        for (a, b), i in owner.items():
            j = owner.get((b, a))
            if j is None or j == i:
                continue
            p, q = pieces[i], pieces[j]
            ia, jb = p.index(a), q.index(b)
            # p runs ... a b ...; q runs ... b a ...: join p up to a, then q from a round to b
            joined = p[ia + 1 :] + p[: ia + 1]  # starts at b, ends at a
            rest = q[jb + 1 :] + q[: jb + 1]  # starts at a, ends at b
            candidate = joined + rest[1:-1]
            if _convex(verts, candidate):
                pieces[i] = candidate
                pieces[j] = []
                pieces = [x for x in pieces if x]
                merged = True
                break
    return pieces


def _ccw2(verts: np.ndarray, poly) -> bool:
    x, y = verts[poly, 0], verts[poly, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) > 0


def _convex(verts: np.ndarray, poly: list[int]) -> bool:
    pts = verts[poly]
    d1 = np.roll(pts, -1, axis=0) - pts
    d2 = np.roll(d1, -1, axis=0)
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    return bool(np.all(cross >= -1e-12 * float(np.abs(pts).max()) ** 2))


def _mirrored(section: CrossSection) -> CrossSection:
    """An (r, z) profile together with its mirror image across the axis (r -> -r)."""
    return section + section.mirror((1.0, 0.0))


def _opened_lathe(section: CrossSection, r: float, n: int, *, opening: bool, func: str) -> CrossSection:
    full = _mirrored(section)
    lo, hi = np.asarray(full.bounds()).reshape(2, 2)
    if opening:
        moved = full.offset(-r, JoinType.Round, quality=n)
        if moved.is_empty():
            raise DslArgumentError(
                f"{func}: radius={r:g} is too large for a profile {float((hi - lo).min()):g} across; use a "
                f"radius below half of its thinnest wall"
            )
        out = full - _corners(full - moved.offset(r, JoinType.Round, quality=n), r)
    else:
        out = full + _corners(full.offset(r, JoinType.Round, quality=n).offset(-r, JoinType.Round, quality=n) - full, r)
    big = 4 * float(np.abs(np.concatenate([lo, hi])).max()) + 4 * r
    return out ^ CrossSection.square((big, 2 * big)).translate((0.0, -big))


def _corners(change: CrossSection, r: float) -> CrossSection:
    """The pieces of ``change`` (what opening or closing removes or adds) at
    corners, without the slivers the two offsets leave along smooth stretches
    of the outline: keeping those stretches' own vertices keeps them smooth."""
    pieces = [p for p in change.decompose() if p.area() > 1e-3 * r * r]
    return CrossSection.batch_boolean(pieces, OpType.Add) if pieces else CrossSection()


def _is_convex(man: Manifold) -> bool:
    hull = man.hull()
    return man.genus() == 0 and hull.volume() - man.volume() <= 1e-9 * max(hull.volume(), 1e-300)


def _opened_convex(man: Manifold, r: float, n: int, func: str) -> Manifold:
    """Opening of a convex solid: its face planes moved in by ``r`` bound the eroded
    solid, whose vertices' ball copies hull into the result."""
    from scipy.spatial import HalfspaceIntersection

    mesh = man.to_mesh64()
    v = np.asarray(mesh.vert_properties)[:, :3]
    tri = v[np.asarray(mesh.tri_verts)]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    keep = length > 1e-14 * max(1.0, float(length.max()))
    normal = normal[keep] / length[keep, None]
    offset = np.einsum("ij,ij->i", normal, tri[keep, 0])
    planes = np.unique(np.round(np.column_stack([normal, offset]), 12), axis=0)
    a, b = planes[:, :3], planes[:, 3] - r
    # The volume centroid is the interior point qhull needs: inside the eroded solid
    # whenever the ball fits around it (always, for the usual rounding radii).
    signed = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
    centroid = (signed[:, None] * tri.sum(axis=1)).sum(axis=0) / (4 * signed.sum())
    if float((b - a @ centroid).min()) <= 1e-9 * size_of(man):
        raise DslArgumentError(
            f"{func}: radius={r:g} is too large for this solid (a ball of that radius around its centre does "
            f"not fit inside it); use a smaller radius"
        )
    inner = HalfspaceIntersection(np.column_stack([a, -b]), centroid).intersections
    ball = _ball(r, n)
    return Manifold.hull_points((inner[:, None, :] + ball[None, :, :]).reshape(-1, 3))


# -- fillet -----------------------------------------------------------------------------------
def fillet(shape: Asset, radius: float) -> Asset:
    """``shape`` with its concave edges filled to ``radius``: the inside corners of
    a straight extrusion or a revolution's profile, and the seams between the
    solids of a shape with several (as :func:`blend` of them)."""
    f = "fillet"
    shape = frozen(shape, f)
    r = positive(radius, "radius", f)
    from adsl.walks import posed_leaves

    leaves = posed_leaves(shape)
    if len(leaves) > 1:
        return _blend_all([_posed_copy(leaf, pose) for leaf, pose in leaves], r, f, "fillet")
    if leaves and (leaves[0][1] is not None or leaves[0][0] is not shape):
        shape = _posed_copy(*leaves[0])  # the one solid of an Asset, as its own node
    if shape._boolean == "union":
        return _blend_all(list(shape._parts.values()), r, f, "fillet")
    form = _canonical(shape, f)
    if form is not None and form[0] == "smooth":
        return shape.copy()
    if form is None:
        raise DslArgumentError(
            f"{f}: {shape.label!r} is one solid that is neither a straight extrude, a full revolve nor a "
            f"union; give fillet the pieces together (an Asset of parts or a boolean_union), or use "
            f"blend(a, b, radius=...)"
        )

    def build(tolerance: float) -> tuple[Manifold, float]:
        kind, data, matrix, scale = form
        rc = r / scale
        n = circle_segments(r, tolerance)  # the fillet's own radius, like round_edges' ball
        if kind == "prism":
            section, z0, z1 = data(tolerance)
            closed = section.offset(rc, JoinType.Round, quality=n).offset(-rc, JoinType.Round, quality=n)
            local = Manifold.extrude(closed, z1 - z0).translate((0.0, 0.0, z0))
        else:
            section = data(tolerance)
            around = circle_segments(section.bounds()[2] * scale, tolerance)  # as many as the revolve's
            local = Manifold.revolve(_opened_lathe(section, rc, n, opening=False, func=f), around)
        return local.transform(np.ascontiguousarray(matrix[:3, :4])), tolerance * r

    return operated("fillet", f, shape, {"radius": r}, build)


def _posed_copy(leaf: Asset, pose: np.ndarray | None) -> Asset:
    from adsl.asset import rebuild

    return rebuild(leaf, pose)


# -- blend -----------------------------------------------------------------------------------------
def blend(*shapes: Asset, radius: float) -> Asset:
    """One solid: the union of ``shapes`` with a smooth fillet of about ``radius``
    wherever two of them meet (a spout flowing into a body). Each input's own
    surface is kept away from the seams; the result contains every input."""
    f = "blend"
    if len(shapes) == 1 and isinstance(shapes[0], (list, tuple)):
        shapes = tuple(shapes[0])
    if len(shapes) < 2:
        raise DslTypeError(f"{f}: needs at least 2 shapes to blend, got {len(shapes)}; for one shape use fillet")
    ops = [ensure_asset(s, f, f"shapes[{i}]") for i, s in enumerate(shapes)]
    return _blend_all(ops, positive(radius, "radius", f), f, "blend")


def _blend_all(ops: list[Asset], r: float, func: str, kind: str) -> Asset:
    group = Asset("BlendInputs")
    for i, s in enumerate(ops):
        group.attach_part(f"op_{i}", s)
    parts = list(group._parts.values())

    def build(tolerance: float) -> tuple[Manifold, float]:
        solids = [shape_manifold(p, tolerance, func) for p in parts]
        fills = []
        for i in range(len(solids)):
            for j in range(i + 1, len(solids)):
                piece = _seam_fill(solids[i], solids[j], r, tolerance)
                if piece is not None:
                    fills.append(piece)
        return Manifold.batch_boolean(solids + fills, OpType.Add), tolerance * r + r / 8

    return operated(kind, func, group, {"radius": r, "solids": len(parts)}, build)


def _box(man: Manifold) -> np.ndarray:
    b = np.asarray(man.bounding_box())
    return np.stack([b[:3], b[3:]])


def _seam_fill(a: Manifold, b: Manifold, r: float, tolerance: float) -> Manifold | None:
    """The fillet solid between ``a`` and ``b`` (inside the seam's box), or
    ``None`` when they do not come within the blend's reach of each other."""
    k = 4 * (1 - math.sqrt(0.5)) * r  # quadratic smooth-min width whose corner depth matches a radius-r fillet
    reach = 1.5 * k
    ba, bb = _box(a), _box(b)
    lo = np.maximum(ba[0], bb[0]) - reach
    hi = np.minimum(ba[1], bb[1]) + reach
    if np.any(hi <= lo):
        return None
    spacing = max(k / 4, float(np.prod(hi - lo) / _MAX_GRID_POINTS) ** (1 / 3))
    axes = [np.arange(lo[i], hi[i] + spacing, spacing) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    da = _signed_distance(a, grid, lo - reach, hi + reach, spacing, 2 * reach)
    db = _signed_distance(b, grid, lo - reach, hi + reach, spacing, 2 * reach)
    if da is None or db is None:
        return None
    h = np.maximum(k - np.abs(da - db), 0.0) / k
    field = np.minimum(da, db) - h * h * k / 4
    if not np.any((h > 0) & (field < 0)):
        return None
    shape = tuple(len(x) for x in axes)
    values = (-field).reshape(shape)  # manifold3d's level sets are positive inside
    shrink = 0.75 * spacing  # away from the seam the level set must lie inside a or b (samples err by ~spacing / 2)
    sample = _trilinear(values, lo, spacing)
    bounds = [*(lo + spacing / 2), *(hi - spacing / 2)]
    piece = Manifold.level_set(sample, bounds, spacing, shrink, max(tolerance * r, spacing / 20))
    return None if piece.is_empty() else piece


def _signed_distance(
    man: Manifold, points: np.ndarray, lo: np.ndarray, hi: np.ndarray, spacing: float, reach: float
) -> np.ndarray | None:
    """Distance to the surface of ``man`` (negative inside), from dense samples
    of its surface within the box ``lo``..``hi``."""
    from scipy.spatial import cKDTree

    clip = Manifold.cube(tuple(hi - lo)).translate(tuple(lo))
    own = man.as_original()
    oid = own.original_id()
    mesh = (own ^ clip).refine_to_length(spacing / 2).to_mesh64()
    v = np.asarray(mesh.vert_properties)[:, :3]
    tris = np.asarray(mesh.tri_verts)
    run_index = np.asarray(mesh.run_index)
    run_ids = np.asarray(mesh.run_original_id)
    keep = np.zeros(len(tris), dtype=bool)
    for start, stop, rid in zip(run_index[:-1], run_index[1:], run_ids, strict=False):
        if rid == oid:
            keep[start // 3 : stop // 3] = True
    tris = tris[keep]
    if not len(tris):
        return None
    samples = v[np.unique(tris)]
    # An unbalanced tree answers lattice queries several times faster; beyond the
    # reach nothing blends, so the search stops there.
    tree = cKDTree(samples, balanced_tree=False, compact_nodes=False)
    dist, _ = tree.query(points, distance_upper_bound=reach)
    dist = np.minimum(dist, reach)
    inside = np.asarray(man.winding_number(points)) != 0
    return np.where(inside, -dist, dist)


def _trilinear(values: np.ndarray, lo: np.ndarray, spacing: float):
    nx, ny, nz = values.shape
    flat = values.ravel().tolist()
    x0, y0, z0 = (float(c) for c in lo)
    inv = 1.0 / spacing
    syz, sz = ny * nz, nz

    def sample(x: float, y: float, z: float) -> float:
        fx, fy, fz = (x - x0) * inv, (y - y0) * inv, (z - z0) * inv
        i, j, k = min(max(int(fx), 0), nx - 2), min(max(int(fy), 0), ny - 2), min(max(int(fz), 0), nz - 2)
        tx, ty, tz = fx - i, fy - j, fz - k
        base = i * syz + j * sz + k
        c00 = flat[base] * (1 - tz) + flat[base + 1] * tz
        c01 = flat[base + sz] * (1 - tz) + flat[base + sz + 1] * tz
        c10 = flat[base + syz] * (1 - tz) + flat[base + syz + 1] * tz
        c11 = flat[base + syz + sz] * (1 - tz) + flat[base + syz + sz + 1] * tz
        return (c00 * (1 - ty) + c01 * ty) * (1 - tx) + (c10 * (1 - ty) + c11 * ty) * tx

    return sample


# -- smooth -------------------------------------------------------------------------------------
def smooth(shape: Asset, *, rounding: float = 0.25, sharp_angle: float = 180.0) -> Asset:
    """``shape`` as a smooth subdivision surface: every edge sharper than
    ``sharp_angle`` degrees stays a crease, the others round off over a band
    about ``rounding`` (0.05 to 1) of the shape's thinnest extent wide. A box
    becomes a cushion that bulges a little beyond its faces."""
    f = "smooth"
    shape = frozen(shape, f)
    amount = finite(rounding, "rounding", f)
    if not 0.05 <= amount <= 1:
        raise DslArgumentError(
            f"{f}: rounding must be in [0.05, 1] (the fraction of a face that rounds), got {rounding!r}"
        )
    angle = finite(sharp_angle, "sharp_angle", f)
    if not 0 < angle <= 180:
        raise DslArgumentError(f"{f}: sharp_angle must be in (0, 180] degrees, got {sharp_angle!r}")

    def build(tolerance: float) -> tuple[Manifold, float]:
        man = shape_manifold(shape, tolerance, f)
        b = np.asarray(man.bounding_box())
        # Edges of one length everywhere: the curved band along each crease is
        # about one edge wide, the same on a thin slab as on a big block.
        edge = amount * float((b[3:] - b[:3]).min())
        estimate = man.num_tri() + 4 * man.surface_area() / (edge * edge)
        if estimate > 400_000:
            raise DslArgumentError(
                f"{f}: with rounding={amount:g} the surface of {shape.label!r} would need about {int(estimate)} "
                f"triangles (over 400000); use a larger rounding or a coarser input"
            )
        out = man.refine_to_length(edge).calculate_normals(angle).smooth_by_normals()
        # the normals have set the tangents; carried as properties through the refinement they would
        # cost time and split every crease vertex in the result
        out = out.set_properties(0, lambda pos, old: ())
        size = size_of(man)
        return out.refine_to_tolerance(tolerance * size), tolerance * size

    return operated("smooth", f, shape, {"rounding": amount, "sharp_angle": angle}, build)
