"""Collision pieces of a stacked prism from its own cross-sections, without CoACD.

Machined and extruded parts (a plate with bolt holes, a flange, an extruded
profile, booleans of such along one axis) have faces that are all parallel or
perpendicular to one axis over most of their height. Between two consecutive
heights of the flat faces such a solid is a prism: its cross-section
extruded. :func:`prism_pieces` cuts the solid at those heights and splits
each prism layer's section into convex polygons (triangulated by manifold3d,
then merged across every diagonal whose removal keeps both ends convex: the
Hertel-Mehlhorn partition), each extruded over the layer. That is exact: the
pieces' union is the layer, holes stay open. Layers with slanted or curved
faces (a hub's rounded crown) are cut out as one block and handed back to the
caller's general path (lathe, slabs, CoACD), which is cheap on a small block.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

__all__ = ["DENT", "MAX_PIECES", "MAX_SECTION_POINTS", "prism_pieces"]

MAX_PIECES = 400  # convex pieces over all prism layers; past this the part goes the general way
MAX_SECTION_POINTS = 4000  # a layer's section beyond this goes the general way (the dent filling is quadratic)
DENT = 1e-3  # m: a section's dents (a bolt hole's facets) shallower than this are filled before partitioning
_PARALLEL = 1e-6  # |cos| tolerance of "parallel" and "perpendicular" to the axis


def prism_pieces(vertices: np.ndarray, faces: np.ndarray, rest, dent: float = DENT):
    """``(point sets whose hulls are the pieces, complete)`` for a solid that is a prism
    along one axis over at least half its height; None for any other solid.

    ``rest(vertices, faces)`` covers a block of non-prism layers the same way
    (``(point sets, complete)``, or None when it cannot).
    """
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = np.linalg.norm(normal, axis=1)
    keep = area > 1e-12 * max(float(area.max(initial=0.0)), 1e-300)
    if not keep.any():
        return None
    n = normal[keep] / area[keep, None]
    # The axis with the most prism height first: an extruded U (a book's cover) is one exact
    # layer along its extrusion, but its boards' large faces would cut its curved spine into a
    # block for the slower general path.
    candidates = []
    for axis in _candidate_axes(n, area[keep]):
        layers = _layers(vertices, tri[keep], n, axis)
        if layers is not None:
            candidates.append((axis, layers))
    candidates.sort(key=lambda c: -_prism_share(c[1]))
    for axis, layers in candidates:
        found = _along(vertices, faces, axis, layers, rest, dent)
        if found is not None:
            return found
    return None


def _candidate_axes(n: np.ndarray, area: np.ndarray) -> list[np.ndarray]:
    """The normals of the largest flat faces, one per direction (a plate's face first), and the
    direction across the two largest: an extrusion's axis, whose end faces are cut into small
    triangles (a rounded U's)."""
    tried: list[np.ndarray] = []
    for i in np.argsort(-area)[:64]:
        a = n[i]
        if any(abs(float(a @ t)) > 1 - _PARALLEL for t in tried):
            continue
        tried.append(a)
        if len(tried) == 3:
            break
    if len(tried) >= 2:
        across = np.cross(tried[0], tried[1])
        if np.linalg.norm(across) > 1e-6 and not any(abs(float(across @ t)) > 1 - _PARALLEL for t in tried):
            tried.append(across / np.linalg.norm(across))
    return tried


def _layers(vertices, tri, n, axis):
    """``[(z0, z1, curved)]`` along ``axis`` when prism layers fill at least half the height, else None."""
    cos = n @ axis
    flat = np.abs(cos) > 1 - _PARALLEL
    slanted = ~flat & (np.abs(cos) > _PARALLEL)
    h = vertices @ axis
    lo, hi = float(h.min()), float(h.max())
    height = hi - lo
    if not height > 0:
        return None
    tol = 1e-9 * max(float(np.ptp(vertices, axis=0).max()), height)
    th = tri @ axis  # (m, 3) heights of each face's corners
    # Layers end at the flat faces and where slanted ones begin and end.
    s_lo, s_hi = th[slanted].min(axis=1), th[slanted].max(axis=1)
    levels = np.unique(np.concatenate([[lo, hi], th[flat, 0], s_lo, s_hi]))
    levels = levels[np.concatenate([[True], np.diff(levels) > tol])]
    layers = []
    for z0, z1 in pairwise(levels):  # a prism when no slanted face reaches in
        curved = bool(((s_lo < z1 - tol) & (s_hi > z0 + tol)).any())
        if layers and layers[-1][2] and curved:
            layers[-1] = (layers[-1][0], z1, True)  # one block for consecutive curved layers
        else:
            layers.append((z0, z1, curved))
    return layers if _prism_share(layers) >= 0.5 else None


def _prism_share(layers) -> float:
    """The fraction of the height in prism (not curved) layers."""
    return sum(z1 - z0 for z0, z1, curved in layers if not curved) / (layers[-1][1] - layers[0][0])


def _along(vertices, faces, axis, layers, rest, dent):
    frame = _frame(axis)
    from adsl.meshes import manifold_from_mesh

    local = vertices @ frame  # the axis is local z
    solid = manifold_from_mesh(local, faces)
    if solid.is_empty():
        return None
    out: list[np.ndarray] = []
    complete = True
    for z0, z1, curved in layers:
        if curved:
            block = solid.trim_by_plane((0.0, 0.0, 1.0), z0).trim_by_plane((0.0, 0.0, -1.0), -z1)
            if block.is_empty():
                continue
            mesh = block.to_mesh64()
            v = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3] @ frame.T
            got = rest(v, np.asarray(mesh.tri_verts, dtype=np.int64))
            if got is None:
                return None
            out += got[0]
            complete = complete and got[1]
            continue
        polygons = solid.slice((z0 + z1) / 2).to_polygons()
        if sum(len(p) for p in polygons) > MAX_SECTION_POINTS:
            return None
        for piece in convex_partition([_fill_dents(p, dent) for p in polygons]):
            out.append(np.concatenate([np.column_stack([piece, np.full(len(piece), z)]) for z in (z0, z1)]) @ frame.T)
        if len(out) > MAX_PIECES:
            return None
    return (out, complete) if out else None


def _frame(axis: np.ndarray) -> np.ndarray:
    """A rotation whose third column is ``axis`` (local -> world is ``frame``, world -> local ``@ frame``)."""
    a = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, a)
    u /= np.linalg.norm(u)
    return np.column_stack([u, np.cross(a, u), a])


def convex_partition(polygons) -> list[np.ndarray]:
    """Convex polygons (vertex arrays, counter-clockwise) whose union is the region
    the loops bound (outer loops counter-clockwise, holes clockwise, as manifold3d
    writes them): a triangulation with every removable diagonal removed."""
    from manifold3d import triangulate

    loops = [np.asarray(p, dtype=np.float64) for p in polygons if len(p) >= 3]
    if not loops:
        return []
    pts = np.concatenate(loops)
    tris = np.asarray(triangulate(loops), dtype=np.int64)
    pieces: dict[int, list[int]] = {}
    owner: dict[tuple[int, int], int] = {}
    for i, (a, b, c) in enumerate(tris):
        if _cross(pts[a], pts[b], pts[c]) <= 0:
            continue  # a degenerate sliver
        pieces[i] = [int(a), int(b), int(c)]
        for e in ((a, b), (b, c), (c, a)):
            owner[(int(e[0]), int(e[1]))] = i
    eps = 1e-12 * float(np.ptp(pts, axis=0).max()) ** 2
    for (a, b), p in list(owner.items()):
        q = owner.get((b, a))
        if q is None or p == q or owner.get((a, b)) != p:
            continue
        merged = _merge(pieces[p], pieces[q], a, b)
        if merged is None or not (_convex_at(pts, merged, a, eps) and _convex_at(pts, merged, b, eps)):
            continue
        pieces[p] = merged
        del pieces[q]
        for i in range(len(merged)):
            owner[(merged[i], merged[(i + 1) % len(merged)])] = p
        owner.pop((a, b), None)
        owner.pop((b, a), None)
    return [pts[cycle] for cycle in pieces.values()]


def _fill_dents(loop: np.ndarray, tol: float) -> np.ndarray:
    """The loop with reflex vertices dropped (the shallowest first) while every original
    point a new edge replaces lies within ``tol`` of it: the region only grows, by at
    most ``tol``, and a round hole of 64 facets keeps a handful. A hole narrower than
    ``tol`` closes: it comes back empty."""
    pts = [np.asarray(p, dtype=np.float64) for p in loop]
    flat = 1e-12 * float(np.ptp(np.asarray(loop), axis=0).max()) ** 2  # a slice's collinear points go too
    covered: list[list[np.ndarray]] = [[] for _ in pts]  # originals between vertex i and the next

    def cost(i: int) -> float:
        a, b, c = pts[i - 1], pts[i], pts[(i + 1) % len(pts)]
        if _cross(a, b, c) > flat:
            return np.inf  # convex (the region is on the left): dropping it would cut into the region
        return max(_off_segment(q, a, c) for q in [*covered[i - 1], b, *covered[i]])

    costs = [cost(i) for i in range(len(pts))]
    while len(pts) > 3:
        best = int(np.argmin(costs))
        if not costs[best] <= tol:
            break
        covered[best - 1] += [pts[best], *covered[best]]
        del pts[best], covered[best], costs[best]
        for i in (best - 1, best % len(pts)):  # only the two neighbours' costs change
            costs[i] = cost(i)
    if len(pts) == 3 and _cross(*pts) < 0 and max(_off_segment(q, pts[0], pts[1]) for q in pts) <= tol:
        return np.empty((0, 2))
    return np.array(pts)


def _off_segment(q: np.ndarray, a: np.ndarray, c: np.ndarray) -> float:
    d = c - a
    t = float(np.clip((q - a) @ d / max(float(d @ d), 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(q - (a + t * d)))


def _merge(p: list[int], q: list[int], a: int, b: int) -> list[int] | None:
    """The cycle of ``p`` (holding edge a->b) and ``q`` (holding b->a) joined across that edge."""
    i, j = p.index(b), q.index(a)
    p_from_b = p[i:] + p[:i]  # b ... a
    q_from_a = q[j:] + q[:j]  # a ... b
    if p_from_b[-1] != a or q_from_a[-1] != b:
        return None
    return p_from_b + q_from_a[1:-1]


def _convex_at(pts: np.ndarray, cycle: list[int], v: int, eps: float) -> bool:
    k = cycle.index(v)
    return _cross(pts[cycle[k - 1]], pts[v], pts[cycle[(k + 1) % len(cycle)]]) >= -eps


def _cross(a, b, c) -> float:
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
