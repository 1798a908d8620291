"""Exact geometric queries on a Scene, computed once and cached per scene.

* Surface distance: coal BVH distance (exact for separated meshes), or the
  closed form when both parts are axis-aligned boxes.
* Interpenetration: manifold3d intersection volume (exact, also when one
  part lies wholly inside another), or the box-box closed form.
* Broad phase: sort-and-sweep over the parts' exact world boxes, so the cost
  grows with the number of nearby pairs, not with all pairs.

A posed view (:meth:`Geometry.at`) reuses the rest-pose solids and moves them
by rigid transforms; nothing is re-tessellated or rebuilt.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from adsl.checks import budget
from adsl.meshes import manifold_from_mesh
from adsl.scene import Scene
from adsl.select import PathIndex

__all__ = ["Geometry", "box_distance", "geometry_of"]

_CACHE: weakref.WeakKeyDictionary[Scene, Geometry] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def geometry_of(scene: Scene) -> Geometry:
    """The cached :class:`Geometry` of ``scene`` (built on first use)."""
    with _LOCK:  # the MCP server checks from worker threads
        geo = _CACHE.get(scene)
        if geo is None:
            geo = _CACHE[scene] = Geometry(scene, weak=True)
        return geo


def box_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance between boxes ``(..., 2, 3)``; 0 when they touch or overlap."""
    gap = np.maximum(0.0, np.maximum(a[..., 0, :] - b[..., 1, :], b[..., 0, :] - a[..., 1, :]))
    return np.sqrt((gap * gap).sum(axis=-1))


def box_overlap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Extents ``(..., 3)`` of the intersection of boxes (negative: apart)."""
    return np.minimum(a[..., 1, :], b[..., 1, :]) - np.maximum(a[..., 0, :], b[..., 0, :])


def mean_thickness(volume: float, vertices: np.ndarray, faces: np.ndarray) -> float:
    """Penetration depth consistent with the overlap volume: the overlap's
    mean thickness along the world axis where it is thinnest (its volume over
    its shadow's area on the plane across that axis). A box-shaped overlap
    gets its smallest extent; a spoke's tip set 0.8 mm into a curved shade
    gets about 0.8 mm, where its mostly empty bounding box would say 5."""
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # length = twice the area
    shadow = np.abs(normals).sum(axis=0) / 4.0  # each axis' shadow is covered twice by a closed surface
    shadow = shadow[shadow > 0]
    return float(volume / shadow.max()) if len(shadow) else 0.0


def _unpaired_edges(faces: np.ndarray) -> int:
    """Directed edges with no reversed twin, plus duplicated directed edges."""
    if not len(faces):
        return 0
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]).astype(np.int64)
    n = int(edges.max()) + 1
    fwd = np.sort(edges[:, 0] * n + edges[:, 1])
    rev = edges[:, 1] * n + edges[:, 0]
    pos = np.minimum(np.searchsorted(fwd, rev), len(fwd) - 1)
    return int((fwd[pos] != rev).sum() + (np.diff(fwd) == 0).sum())


class Geometry:
    """Cached solids, distances and overlaps of one scene (optionally posed)."""

    def __init__(self, scene: Scene, *, weak: bool = False):
        """``weak``: hold the scene only weakly (the per-scene cache does, since
        a cached value that kept its own key alive would never be freed)."""
        self._scene_ref = weakref.ref(scene)
        self._posed_scene: Scene | None = None if weak else scene
        parts = scene.parts
        self.n = len(parts)
        self.bounds = np.stack([p.bounds for p in parts]) if parts else np.zeros((0, 2, 3))
        self.deviation = np.array([max(p.deviation, 0.0) for p in parts], dtype=float)
        self.index = PathIndex(scene.paths, scene.label)
        # Parts with no triangles or non-finite numbers are reported by the
        # default checks and left out of every geometric query.
        self.valid = np.array(
            [len(p.faces) > 0 and np.isfinite(p.vertices).all() and np.isfinite(p.bounds).all() for p in parts],
            dtype=bool,
        )
        good = self.bounds[self.valid]
        diag = float(np.linalg.norm(good[:, 1].max(axis=0) - good[:, 0].min(axis=0))) if len(good) else 0.0
        self.tol = max(1e-3 * diag, 1e-6)
        self.links = np.array([p.link for p in parts], dtype=object)
        self._base = self
        self._delta: dict[int, np.ndarray] = {}
        self._volumes: np.ndarray | None = None
        self._centroids: np.ndarray | None = None
        self._is_box: np.ndarray | None = None
        self._manifolds: dict[int, object] = {}
        self._bvhs: dict[int, object] = {}
        self._dist: dict[tuple[int, int], float] = {}
        self._overlap: dict[tuple[int, int], tuple[float, float, np.ndarray | None]] = {}
        self._poses: dict[tuple, Geometry] = {}
        self._components: dict[tuple, list[list[int]]] = {}
        self._open: dict[int, int] = {}

    @property
    def scene(self) -> Scene:
        """The scene measured: the original one, or the posed copy."""
        # (_posed_scene also holds the original strongly for a Geometry built directly)
        if self._posed_scene is not None:
            return self._posed_scene
        scene = self._scene_ref()
        if scene is None:
            raise ReferenceError("the Scene of this Geometry was garbage-collected")
        return scene

    # -- posing ----------------------------------------------------------
    def at(self, joint_values: Mapping[str, float]) -> Geometry:
        """This scene with joints moved to ``joint_values`` (shares solids)."""
        base = self._base
        key = tuple(sorted((k, round(float(v), 12)) for k, v in joint_values.items()))
        if key in base._poses:
            return base._poses[key]
        posed = base.scene.posed(dict(joint_values))
        geo = object.__new__(Geometry)
        geo.__dict__.update(base.__dict__)
        # posed() may return the scene itself: then keep base's (weak) hold
        geo._posed_scene = base._posed_scene if posed is base.scene else posed
        geo.bounds = np.stack([p.bounds for p in posed.parts]) if posed.parts else base.bounds
        geo._base = base
        geo._dist, geo._overlap, geo._poses, geo._components = {}, {}, {}, {}
        moved = base.scene.link_moves(dict(joint_values))
        geo._delta = {i: moved[p.link] for i, p in enumerate(base.scene.parts) if p.link in moved}
        geo._centroids = None
        geo._is_box = base.is_box.copy()
        for i, d in geo._delta.items():
            if np.abs(d[:3, :3] - np.eye(3)).max() > 1e-12:
                geo._is_box[i] = False
        base._poses[key] = geo
        return geo

    # -- per-part properties ----------------------------------------------
    @property
    def volumes(self) -> np.ndarray:
        """Signed mesh volume of every part (rigid motion does not change it)."""
        base = self._base
        if base._volumes is None:
            base._volumes = np.array([p.volume() for p in base.scene.parts], dtype=float)
        return base._volumes

    @property
    def is_box(self) -> np.ndarray:
        """True where a part is exactly its own axis-aligned box."""
        if self._is_box is None:
            flags = []
            for p, v in zip(self.scene.parts, self.volumes, strict=True):
                ext = p.bounds[1] - p.bounds[0]
                bvol = float(np.prod(ext))
                vb = np.stack([p.vertices.min(0), p.vertices.max(0)]) if len(p.vertices) else None
                flags.append(
                    vb is not None
                    and bvol > 0
                    and abs(v - bvol) <= 1e-9 * bvol
                    and np.allclose(vb, p.bounds, atol=1e-12 * max(1.0, float(np.abs(vb).max())))
                )
            self._is_box = np.array(flags, dtype=bool)
        return self._is_box

    @property
    def centroids(self) -> np.ndarray:
        """Volume centroid of every part at this pose."""
        if self._centroids is None:
            out = np.zeros((self.n, 3))
            for i, p in enumerate(self.scene.parts):
                tri = p.vertices[p.faces]
                if not len(tri):
                    continue
                w = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
                total = w.sum()
                out[i] = (
                    (w[:, None] * tri.sum(axis=1)).sum(axis=0) / (4.0 * total)
                    if abs(total) > 1e-300
                    else p.vertices.mean(axis=0)
                )
            self._centroids = out
        return self._centroids

    def manifold(self, i: int):
        """The part's solid as a ``manifold3d.Manifold`` at this pose.

        A mesh that is not closed as given (an STL-style triangle soup) is
        retried with coincident vertices merged; one that is still open
        yields an empty solid, and :meth:`open_edges` reports it.
        """
        base = self._base
        m = base._manifolds.get(i)
        if m is None:
            p = base.scene.parts[i]
            m = base._manifolds[i] = manifold_from_mesh(p.vertices, p.faces)
        d = self._delta.get(i)
        return m if d is None else m.transform(np.ascontiguousarray(d[:3, :4]))

    def open_edges(self, i: int) -> int:
        """Edges of the part's mesh not matched by an opposite edge (0 when
        closed and consistently oriented), after merging coincident vertices.

        Solids the evaluator produced through manifold3d are closed by
        construction; only raw meshes (``kind == "mesh"``) are inspected.
        """
        cache = self._base._open
        if i not in cache:
            p = self._base.scene.parts[i]
            if p.kind != "mesh" or not len(p.faces):
                cache[i] = 0
            else:
                cache[i] = _unpaired_edges(p.faces)
                if cache[i]:  # maybe only a triangle soup: merge and look again
                    from adsl.meshes import merge_duplicate_vertices

                    cache[i] = _unpaired_edges(merge_duplicate_vertices(p.vertices, p.faces)[1])
        return cache[i]

    def _bvh(self, i: int):
        base = self._base
        g = base._bvhs.get(i)
        if g is None:
            import coal

            p = base.scene.parts[i]
            g = coal.BVHModelOBBRSS()
            g.beginModel(len(p.faces), len(p.vertices))
            g.addVertices(p.vertices)
            g.addTriangles(p.faces)
            g.endModel()
            base._bvhs[i] = g
        return g

    def _transform(self, i: int):
        import coal

        d = self._delta.get(i)
        if d is None:
            return coal.Transform3s()
        return coal.Transform3s(np.ascontiguousarray(d[:3, :3]), np.ascontiguousarray(d[:3, 3]))

    # -- pair queries ------------------------------------------------------
    def distance(self, i: int, j: int) -> float:
        """Surface distance between parts ``i`` and ``j`` (0 when they meet)."""
        key = (i, j) if i < j else (j, i)
        d = self._dist.get(key)
        if d is None:
            if self.is_box[i] and self.is_box[j]:
                d = float(box_distance(self.bounds[i], self.bounds[j]))
            elif not (len(self.scene.parts[i].faces) and len(self.scene.parts[j].faces)):
                d = float(box_distance(self.bounds[i], self.bounds[j]))
            else:
                d = max(0.0, self._coal_distance(i, j)[0])
            self._dist[key] = d
        return d

    def _coal_distance(self, i: int, j: int) -> tuple[float, np.ndarray, np.ndarray]:
        import coal

        res = coal.DistanceResult()
        d = coal.distance(self._bvh(i), self._transform(i), self._bvh(j), self._transform(j),
                          coal.DistanceRequest(), res)  # fmt: skip
        return float(d), np.array(res.getNearestPoint1()), np.array(res.getNearestPoint2())

    def closing_move(self, i: int, j: int) -> np.ndarray:
        """Translation of part ``i`` that brings its nearest point onto part ``j``."""
        if self.is_box[i] and self.is_box[j]:
            a, b = self.bounds[i], self.bounds[j]
            return np.maximum(0.0, b[0] - a[1]) - np.maximum(0.0, a[0] - b[1])
        d, p1, p2 = self._coal_distance(i, j)
        return p2 - p1 if d > 0 else np.zeros(3)

    def overlap(self, i: int, j: int) -> tuple[float, float]:
        """``(volume, depth)`` of the interpenetration of parts ``i`` and ``j``.

        ``depth`` is :func:`mean_thickness`: the intersection's volume over
        its largest shadow on an axis plane.
        """
        vol, depth, _ = self.overlap_box(i, j)
        return vol, depth

    def overlap_box(self, i: int, j: int) -> tuple[float, float, np.ndarray | None]:
        """``(volume, depth, box)`` where ``box`` bounds the intersection."""
        key = (i, j) if i < j else (j, i)
        hit = self._overlap.get(key)
        if hit is None:
            ext = box_overlap(self.bounds[i], self.bounds[j])
            if (ext <= 0).any():
                hit = (0.0, 0.0, None)
            elif self.is_box[i] and self.is_box[j]:
                lo = np.maximum(self.bounds[i][0], self.bounds[j][0])
                hit = (float(np.prod(ext)), float(ext.min()), np.stack([lo, lo + ext]))
            else:
                inter = self.manifold(i) ^ self.manifold(j)
                vol = float(inter.volume())
                if vol <= 0.0:
                    hit = (0.0, 0.0, None)
                else:
                    bb = np.asarray(inter.bounding_box(), dtype=float).reshape(2, 3)
                    mesh = inter.to_mesh()
                    verts = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
                    depth = mean_thickness(vol, verts, np.asarray(mesh.tri_verts, dtype=np.int64))
                    hit = (vol, min(depth, float((bb[1] - bb[0]).min())), bb)
            self._overlap[key] = hit
        return hit

    def near_pairs(
        self, a: Iterable[int], b: Iterable[int] | None = None, margin: float = 0.0
    ) -> list[tuple[int, int]]:
        """Pairs ``(i, j)`` whose boxes, grown by ``margin``, meet (see :meth:`near_pair_array`)."""
        ij = self.near_pair_array(a, b, margin)
        return list(zip(ij[:, 0].tolist(), ij[:, 1].tolist(), strict=True))

    def near_pair_array(self, a: Iterable[int], b: Iterable[int] | None = None, margin: float = 0.0) -> np.ndarray:
        """Pairs ``(i, j)`` whose boxes, grown by ``margin``, meet.

        With ``b`` omitted: unordered pairs within ``a`` (``i < j``).
        Otherwise: ``i`` from ``a``, ``j`` from ``b``, ``i != j``.
        Sort-and-sweep (vectorised); cost grows with the number of boxes that
        meet along the sweep axis, near-linear for furniture-like scenes.
        Returns an ``(k, 2)`` int array with ``i < j`` in each row.
        """
        none = np.zeros((0, 2), dtype=np.int64)
        a = self._valid_only(a)
        within = b is None
        b = a if within else self._valid_only(b)
        if not len(a) or not len(b):
            return none
        ids = np.union1d(a, b)
        in_a, in_b = np.isin(ids, a), np.isin(ids, b)
        lo = self.bounds[ids, 0] - margin
        hi = self.bounds[ids, 1] + margin
        # Sweep along the axis where the boxes are most spread out.
        axis = int(np.argmax((lo + hi).std(axis=0)))
        order = np.argsort(lo[:, axis], kind="stable")
        ids, in_a, in_b, lo, hi = ids[order], in_a[order], in_b[order], lo[order], hi[order]
        n = len(ids)
        ends = np.searchsorted(lo[:, axis], hi[:, axis], side="right")
        counts = np.maximum(ends - np.arange(1, n + 1), 0)
        if not counts.sum():
            return none
        # Every (k, c) with k < c whose intervals meet along the sweep axis,
        # generated without a Python loop; then filter on the other axes.
        k = np.repeat(np.arange(n), counts)
        c = k + 1 + np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        ok = ((lo[c] <= hi[k]) & (hi[c] >= lo[k])).all(axis=1)
        if within:
            ok &= in_a[k] & in_a[c]
        else:
            ok &= (in_a[k] & in_b[c]) | (in_b[k] & in_a[c])
        i, j = ids[k[ok]], ids[c[ok]]
        return np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)

    def _valid_only(self, ids: Iterable[int]) -> np.ndarray:
        ids = np.unique(np.fromiter(ids, dtype=np.int64))
        return ids[self.valid[ids]] if len(ids) else ids

    # -- group queries (containers are the union of their leaves) ---------
    def group_distance(self, a: Sequence[int], b: Sequence[int]) -> tuple[float, tuple[int, int] | None]:
        """Exact minimum surface distance between two sets of parts.

        Box distances are lower bounds of mesh distances, so pairs are
        visited nearest box first and the search stops as soon as no box can
        beat the best exact distance found.
        """
        ia, ib = self._valid_only(a), self._valid_only(b)
        ia = ia[~np.isin(ia, ib)]
        if not len(ia) or not len(ib):
            return 0.0, None
        bd = box_distance(self.bounds[ia][:, None], self.bounds[ib][None, :]).ravel()
        best, pair = np.inf, None
        for k in np.argsort(bd, kind="stable"):
            if bd[k] >= best:
                break
            i, j = int(ia[k // len(ib)]), int(ib[k % len(ib)])
            d = self.distance(i, j)
            if d < best:
                best, pair = d, (i, j)
            if best <= 0.0:
                break
        return float(best), pair

    def group_overlap(self, a: Sequence[int], b: Sequence[int]) -> tuple[float, float, tuple[int, int] | None]:
        """``(total volume, worst depth, worst pair)`` of interpenetration
        between two sets (leaves within one set are not compared)."""
        sb = set(b)
        a = [i for i in a if i not in sb]
        sa = set(a)
        total, depth, worst, worst_vol = 0.0, 0.0, None, 0.0
        for i, j in self.near_pairs(a, b):
            vol, dep = self.overlap(i, j)
            total += vol
            depth = max(depth, dep)
            if vol > worst_vol:
                worst, worst_vol = ((i, j) if i in sa else (j, i)), vol
        return total, depth, worst

    def surface_distance(self, points: np.ndarray, leaves: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
        """``(distance, part)`` from each point to the nearest surface of the
        given parts: exact, in closed form for axis-aligned boxes and by coal
        BVH queries otherwise. Parts are visited nearest box first, and a part
        is queried only for points its box could bring closer."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        best = np.full(len(points), np.inf)
        owner = np.full(len(points), -1, dtype=np.int64)
        ids = self._valid_only(leaves)
        if not len(ids) or not len(points):
            return best, owner
        lo, hi = self.bounds[ids, 0][None], self.bounds[ids, 1][None]
        outside = np.maximum(0.0, np.maximum(lo - points[:, None], points[:, None] - hi))
        box_lb = np.sqrt((outside**2).sum(axis=-1))  # (points, parts): a lower bound of the surface distance
        for col in np.argsort(box_lb.min(axis=0), kind="stable"):
            j = int(ids[col])
            todo = np.flatnonzero(box_lb[:, col] < best)
            if not len(todo):
                continue
            d = (
                self._box_surface_distance(points[todo], j)
                if self.is_box[j]
                else self._mesh_point_distance(points[todo], j)
            )
            closer = d < best[todo]
            best[todo[closer]], owner[todo[closer]] = d[closer], j
        return best, owner

    def _box_surface_distance(self, points: np.ndarray, j: int) -> np.ndarray:
        lo, hi = self.bounds[j]
        out = np.maximum(0.0, np.maximum(lo - points, points - hi))
        outside = np.sqrt((out**2).sum(axis=1))
        inside = np.minimum(points - lo, hi - points).min(axis=1)  # to the nearest face, from within
        return np.where((out > 0).any(axis=1), outside, np.maximum(inside, 0.0))

    def _mesh_point_distance(self, points: np.ndarray, j: int) -> np.ndarray:
        import coal

        bvh, tj = self._bvh(j), self._transform(j)
        probe, req = coal.Sphere(1e-12), coal.DistanceRequest()
        out = np.empty(len(points))
        eye = np.eye(3)
        for k, p in enumerate(points):
            res = coal.DistanceResult()
            # a BVH is a triangle soup: from inside the solid this is the distance to its surface too
            d = coal.distance(probe, coal.Transform3s(eye, p), bvh, tj, req, res)
            out[k] = max(float(d), 0.0)
        return out

    def union_bounds(self, leaves: Sequence[int]) -> np.ndarray:
        """(2, 3) box of a set of parts (ignoring invalid ones, unless all are)."""
        ids = np.asarray(leaves, dtype=np.int64)
        b = self.bounds[ids[self.valid[ids]]] if self.valid[ids].any() else self.bounds[ids]
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])

    # -- contact graph -------------------------------------------------------
    def contact_tol(self, i: int, j: int, tol: float) -> float:
        """Contact tolerance for a pair: ``tol`` plus both tessellation errors."""
        return tol + float(self.deviation[i]) + float(self.deviation[j])

    def touching(self, i: int, j: int, tol: float) -> bool:
        """Surfaces within tolerance, or one solid inside the other."""
        known = self._overlap.get((i, j) if i < j else (j, i))
        if known is not None and known[0] > 0.0:  # already measured interpenetrating
            return True
        if self.distance(i, j) <= self.contact_tol(i, j, tol):
            return True
        return self.overlap(i, j)[0] > 0.0

    def components(
        self, tol: float, ground: float | None = 0.0, among: tuple[int, ...] | None = None
    ) -> list[list[int]]:
        """Connected components of the contact graph over all parts (or only
        the parts ``among``: then no other part bridges them).

        With ``ground`` a z value, parts resting on that plane (lowest point
        within tolerance of it) are joined through the floor.
        """
        key = (tol, ground, among)
        nodes = range(self.n) if among is None else among
        if key in self._components:
            return self._components[key]
        parent = list(range(self.n + 1))  # index n is the floor

        def find(x: int) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        margin = tol + 2.0 * float(self.deviation.max(initial=0.0))
        limit = budget.current()
        assumed = limit.assumed
        pairs = budget.deepest_first(self, self.near_pair_array(nodes, margin=margin))
        for k, (i, j) in enumerate(budget.rows(pairs)):
            if limit.spent:  # out of time: boxes that meet are taken as touching (and counted)
                parent = budget.join_untested(limit, [find(x) for x in parent], pairs[k:])
                break
            if find(i) != find(j) and self.touching(i, j, tol):
                parent[find(i)] = find(j)
        kept = [i for i in nodes if self.valid[i]]
        if ground is not None:
            for i in kept:
                # Resting means the lowest point is at the floor: a part that pokes
                # through it (a leg sunk into the ground, short of the top) is not held.
                if abs(self.bounds[i, 0, 2] - ground) <= tol + float(self.deviation[i]):
                    parent[find(i)] = find(self.n)
        groups: dict[int, list[int]] = {}
        for i in kept:
            groups.setdefault(find(i), []).append(i)
        floor = find(self.n)
        # The floor's component (or the largest) first: the others "float".
        out = sorted(groups.values(), key=lambda g: (find(g[0]) != floor, -len(g), g[0]))
        if limit.assumed == assumed:  # a cut-off graph is not kept for later checks
            self._components[key] = out
        return out
