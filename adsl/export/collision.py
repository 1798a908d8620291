"""Collision geometry that simulators use as intended.

MuJoCo, PyBullet and most engines collide with the *convex hull* of a mesh,
so one concave link mesh (a carcass of eight boards, an open drawer) turns
into a solid block. :func:`part_geoms` gives each part shapes an engine
collides with exactly:

* a cube, sphere or cylinder under a rigid (or box-preserving) transform
  becomes an exact ``box`` / ``sphere`` / ``cylinder`` with its pose;
* a solid whose faces all lie on three perpendicular plane families (an open
  drawer, a notched board) is cut into exact boxes along those planes;
* a convex solid (a cone, a rounded cube, a squashed sphere) is its own hull;
* a solid of revolution (a lathe, a ``wall=`` shell, a tube, a torus, a
  boolean of them such as a wheel rim) is cut into convex ring segments of its
  own profile (:mod:`adsl.export.lathe`, which recognises one from its mesh),
  within a millimetre of its surface;
* a part under 1 mm thick (raised letters, a decal) is the hull of each of its
  connected pieces (each glyph);
* a stacked prism (a plate with bolt holes, a flange, an extruded profile:
  faces parallel or perpendicular to one axis over at least half its height)
  is cut into layers whose sections are split into convex polygons and
  extruded, exact but for dents under 1 mm; its curved layers (a rounded
  crown) go through the next steps as one block (:mod:`adsl.export.prisms`);
* a tube, handle or bent bar (a sweep) is halved across its long axis until
  each piece is nearly convex (:mod:`adsl.export.slabs`, at most 48 pieces
  adding 0.5 mm, else 192 adding 1 mm: a union of a loft, wings and struts);
* anything else is split into convex pieces by CoACD (V-HACD when CoACD is
  missing), bounded to :data:`MAX_HULLS` hulls of :data:`MAX_HULL_VERTICES`
  vertices and :data:`DECOMPOSE_SECONDS` (it runs in a child process that is
  killed then; the part falls back to its convex hull, and its geoms say so:
  ``complete=False``, which the export's sidecar and reply report), and kept
  in the hull store (:mod:`adsl.export.hull_store`).

Every part's pieces are cached in the process by geometry, so one export's
URDF and MJCF compute them once.

Modes: ``"auto"`` (the above), ``"convex"`` (the same pieces, all written as
convex meshes) and ``"mesh"`` (one mesh per link, the old behaviour).
"""

from __future__ import annotations

import hashlib
import math
from collections import Counter, OrderedDict
from dataclasses import dataclass

import numpy as np

from adsl.choices import COLLISION_MODES
from adsl.errors import ExportError
from adsl.export import hull_store

__all__ = ["COLLISION_MODES", "GEOM_KINDS", "Geom", "check_mode", "geom_counts", "incomplete_parts", "part_geoms"]

GEOM_KINDS = ("box", "cylinder", "sphere", "convex", "mesh")
MAX_HULLS = 16  # convex pieces per part from the decomposition
MAX_HULL_VERTICES = 64
MAX_BOXES = 64  # exact boxes per rectilinear part before falling back to hulls
MAX_GRID = 40  # distinct plane positions per axis for the box split
THIN = 1e-3  # m: a part this thin across its largest face collides as its pieces' hulls
COACD_THRESHOLD = 0.08  # concavity per hull, relative to the part's size
DECOMPOSE_SECONDS = 30.0  # a decomposition still running then is abandoned for the part's single hull
_ORTHO_TOL = 1e-9
_CACHE: OrderedDict[str, tuple[list[tuple[np.ndarray, np.ndarray]], bool]] = OrderedDict()
_CACHE_SIZE = 512


@dataclass(frozen=True, eq=False)
class Geom:
    """One collision shape in a link frame (metres).

    ``pose`` places the shape's centre and axes (a cylinder runs along its
    local z). ``size``: box full extents, cylinder ``(radius, length)``,
    sphere ``(radius,)``. Convex and mesh geoms carry triangles in the link
    frame instead (``pose`` is the identity).
    """

    kind: str
    part: str
    pose: np.ndarray
    size: tuple[float, ...] = ()
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    friction: float | None = None  # sliding coefficient from the part's material; None: the engine's default
    complete: bool = True  # False: the decomposition ran out of time and this is the part's whole hull


def check_mode(mode, what: str) -> str:
    if mode not in COLLISION_MODES:
        raise ExportError(
            f"{what}: collision must be one of {', '.join(map(repr, COLLISION_MODES))}, got {mode!r} "
            "('auto': exact primitives, else convex pieces; 'convex': convex meshes only; "
            "'mesh': one mesh per link)"
        )
    return mode


def geom_counts(geoms) -> dict[str, int]:
    """``{kind: count}`` in :data:`GEOM_KINDS` order, kinds that occur only."""
    counts = Counter(g.kind for g in geoms)
    return {k: counts[k] for k in GEOM_KINDS if counts[k]}


def part_geoms(
    path: str, kind: str, unit_frame: np.ndarray | None, vertices: np.ndarray, faces: np.ndarray, mode: str
) -> list[Geom]:
    """Collision geoms of one part already in its link frame (metres).

    ``unit_frame`` is the part's unit-shape matrix in that frame
    (:attr:`adsl.scene.Part.primitive`), ``kind`` its primitive kind.
    """
    exact = exact_primitive(kind, unit_frame) if unit_frame is not None else None
    if exact is not None and not _fits_unit_shape(kind, unit_frame, vertices):
        exact = None  # the matrix does not describe this mesh (a scene from elsewhere): use the mesh
    if exact is not None:
        if mode == "auto":
            return [Geom(exact[0], path, exact[1], exact[2])]
        return [_hull_geom(path, vertices, faces)]
    boxes = box_split(vertices, faces)
    if boxes is not None:
        if mode == "auto":
            return [Geom("box", path, pose, size) for pose, size in boxes]
        return [_box_mesh(path, pose, size) for pose, size in boxes]
    pieces, complete = convex_cover(vertices, faces)
    return [Geom("convex", path, np.eye(4), (), v, f, complete=complete) for v, f in pieces]


def incomplete_parts(geoms) -> list[str]:
    """Parts whose decomposition timed out (each collides as its single convex hull), in order."""
    return list(dict.fromkeys(g.part for g in geoms if not g.complete))


# -- exact primitives ------------------------------------------------------
def exact_primitive(kind: str, m: np.ndarray):
    """``(geom kind, pose, size)`` when the unit shape under ``m`` is still a
    box, sphere or cylinder; None when the transform skews or squashes it."""
    if kind not in ("cube", "sphere", "cylinder"):
        return None
    cols = m[:3, :3].T.copy()  # rows: the images of the unit axes
    norms = np.linalg.norm(cols, axis=1)
    if not norms.min() > 0:
        return None
    unit = cols / norms[:, None]
    gram = unit @ unit.T
    if np.abs(gram - np.eye(3)).max() > _ORTHO_TOL:
        return None
    rot = unit.T
    if np.linalg.det(rot) < 0:  # a mirror image of a symmetric shape is the same shape
        rot[:, 0] = -rot[:, 0]
    pose = np.eye(4)
    pose[:3, :3] = rot
    pose[:3, 3] = m[:3, 3]
    if kind == "cube":
        return "box", pose, tuple(float(n) for n in norms)
    if kind == "sphere":
        if abs(norms[0] - norms[1]) > _ORTHO_TOL * norms.max() or abs(norms[0] - norms[2]) > _ORTHO_TOL * norms.max():
            return None
        return "sphere", pose, (float(norms[0]),)
    if abs(norms[0] - norms[1]) > _ORTHO_TOL * norms[:2].max():
        return None  # an elliptic cylinder
    pose[:3, 3] = m[:3, 3] + 0.5 * m[:3, 2]  # the unit cylinder runs z in [0, 1]
    return "cylinder", pose, (float(norms[0]), float(norms[2]))


def _fits_unit_shape(kind: str, m: np.ndarray, vertices: np.ndarray, tol: float = 1e-6) -> bool:
    """Whether the mesh lies on the unit shape ``m`` maps (inscribed, reaching its extremes)."""
    local = (vertices - m[:3, 3]) @ np.linalg.inv(m[:3, :3]).T
    if kind == "cube":
        extent = np.abs(local).max(axis=0)
        return bool((np.abs(extent - 0.5) <= tol).all())
    radial = np.linalg.norm(local if kind == "sphere" else local[:, :2], axis=1)
    if not (radial.max() <= 1 + tol and radial.max() >= 1 - tol):
        return False
    return kind == "sphere" or bool(abs(local[:, 2].min()) <= tol and abs(local[:, 2].max() - 1) <= tol)


# -- exact boxes for rectilinear solids ------------------------------------
def box_split(vertices: np.ndarray, faces: np.ndarray):
    """Exact boxes ``[(pose, size)]`` filling a solid whose faces all lie on
    three perpendicular plane families; None for any other solid.

    The solid's planes cut space into a grid of cells; cells whose centre is
    inside (by winding number) are merged greedily into maximal boxes.
    """
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = np.linalg.norm(normal, axis=1)
    keep = area > 1e-12 * max(float(area.max()), 1e-300)
    if not keep.any():
        return None
    n = normal[keep] / area[keep, None]
    e1 = n[np.argmax(area[keep])]
    across = np.abs(n @ e1) < 1e-6
    if not across.any():
        return None
    e2 = n[np.argmax(across)]
    frame = np.column_stack([e1, e2, np.cross(e1, e2)])
    if (np.abs(n @ frame).max(axis=1) < 1 - 1e-6).any():
        return None
    q = vertices @ frame
    extent = float(np.ptp(q, axis=0).max())
    planes = [_distinct(q[:, k], 1e-9 * extent) for k in range(3)]
    if any(len(p) < 2 or len(p) > MAX_GRID for p in planes):
        return None
    centres = [(p[1:] + p[:-1]) / 2 for p in planes]
    grid = np.stack(np.meshgrid(*centres, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = (winding_numbers(grid @ frame.T, tri) > 0.5).reshape([len(c) for c in centres])
    boxes = []
    for lo, hi in _merge_cells(inside):
        if len(boxes) >= MAX_BOXES:
            return None
        a = np.array([planes[k][lo[k]] for k in range(3)])
        b = np.array([planes[k][hi[k]] for k in range(3)])
        pose = np.eye(4)
        pose[:3, :3] = frame if np.linalg.det(frame) > 0 else frame * [1, 1, -1]
        pose[:3, 3] = frame @ ((a + b) / 2)
        boxes.append((pose, tuple(float(s) for s in b - a)))
    return boxes or None


def _distinct(values: np.ndarray, tol: float) -> np.ndarray:
    v = np.sort(values)
    return v[np.concatenate([[True], np.diff(v) > tol])]


def _merge_cells(inside: np.ndarray):
    """Greedy maximal boxes over a boolean cell grid: ``[(lo, hi)]`` index corners (hi exclusive)."""
    free = inside.copy()
    nx, ny, nz = free.shape
    for i, j, k in zip(*np.nonzero(inside), strict=True):
        if not free[i, j, k]:
            continue
        i1 = i + 1
        while i1 < nx and free[i1, j, k]:
            i1 += 1
        j1 = j + 1
        while j1 < ny and free[i:i1, j1, k].all():
            j1 += 1
        k1 = k + 1
        while k1 < nz and free[i:i1, j:j1, k1].all():
            k1 += 1
        free[i:i1, j:j1, k:k1] = False
        yield (i, j, k), (i1, j1, k1)


def winding_numbers(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Generalised winding number of each point w.r.t. closed triangles ``(m, 3, 3)``."""
    out = np.empty(len(points))
    step = max(1, 2_000_000 // max(len(tri), 1))
    for s in range(0, len(points), step):
        d = tri[None, :, :, :] - points[s : s + step, None, None, :]
        a, b, c = d[:, :, 0], d[:, :, 1], d[:, :, 2]
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("...i,...i", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("...i,...i", a, b) * lc
            + np.einsum("...i,...i", b, c) * la
            + np.einsum("...i,...i", c, a) * lb
        )
        out[s : s + step] = np.arctan2(det, den).sum(axis=1) / (2 * math.pi)
    return out


def _box_mesh(path: str, pose: np.ndarray, size) -> Geom:
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]) * size
    v = corners @ pose[:3, :3].T + pose[:3, 3]
    return _hull_geom(path, v, None)


def _hull_geom(path: str, vertices: np.ndarray, faces) -> Geom:
    v, f = _hull(vertices)
    return Geom("convex", path, np.eye(4), (), v, f)


# -- convex pieces ---------------------------------------------------------
def convex_pieces(vertices: np.ndarray, faces: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Convex hulls covering the solid: itself when convex, else a bounded
    decomposition (cached by geometry, translation-invariant)."""
    return decomposed(vertices, faces)[0]


def convex_cover(vertices: np.ndarray, faces: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray]], bool]:
    """``(hulls, complete)`` covering a solid that is not an exact primitive or boxes:
    itself when convex, else pieces from its construction (lathe rings, prism layers,
    slabs), else CoACD. Cached in this process by geometry (translation-invariant),
    so the URDF and the MJCF of one export share the work."""
    return _cached("cover ", vertices, faces, lambda local, key: _cover(local, faces))


def _cover(vertices: np.ndarray, faces: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray]], bool]:
    if _is_convex(vertices, faces):
        return [_capped(*_hull(vertices))], True
    thin = _thin_components(vertices, faces)
    if thin is not None:  # raised letters, a decal: each glyph's hull
        return [_capped(*_hull(points)) for points in thin], True
    from adsl.export.lathe import lathe_pieces

    lathe = lathe_pieces(vertices, faces)
    if lathe is not None:  # a lathe, or a boolean of lathes (a rim, a hub): ring pieces
        return [_hull(points) for points in lathe], True
    from adsl.export.prisms import prism_pieces

    prisms = prism_pieces(vertices, faces, _block_pieces)
    if prisms is not None:  # a plate with holes, an extruded profile: exact prism layers
        return [_capped(*_hull(points)) for points in prisms[0]], prisms[1]
    slabs = _slabs(vertices, faces)
    if slabs is not None:
        return [_capped(*_hull(points)) for points in slabs], True
    return decomposed(vertices, faces)


def _thin_components(vertices: np.ndarray, faces: np.ndarray):
    """The vertices of each connected piece of a part no thicker than
    :data:`THIN` across its flattest direction (raised or engraved letters, a
    decal, a sheet), else None. Each piece collides as its hull: it stays
    within that thickness of the face it lies on, though a glyph's counter
    (the inside of an O) is filled."""
    if len(vertices) < 4:
        return None
    flattest = np.linalg.eigh(np.cov((vertices - vertices.mean(axis=0)).T))[1][:, 0]
    if float(np.ptp(vertices @ flattest)) > THIN * (1 + 1e-6):
        return None
    from adsl.meshes import manifold_from_mesh

    solid = manifold_from_mesh(vertices, faces)
    if solid.is_empty():
        return None
    return [np.asarray(c.to_mesh64().vert_properties, dtype=np.float64)[:, :3] for c in solid.decompose()] or None


def _slabs(vertices: np.ndarray, faces: np.ndarray):
    """Slab pieces within :data:`adsl.export.slabs.GAP`, else (a union of lofts, wings and
    struts) within twice that in up to :func:`adsl.export.slabs.coarse_budget` pieces, else None."""
    from adsl.export import slabs

    found = slabs.slab_pieces(vertices, faces)
    budget = slabs.coarse_budget(len(faces))
    if found is None and budget > 0:
        found = slabs.slab_pieces(vertices, faces, gap=2 * slabs.GAP, max_pieces=budget)
    return found


def _block_pieces(vertices: np.ndarray, faces: np.ndarray):
    """Point sets covering a block cut from a prism (a rounded crown): as :func:`_cover`
    without the prism step."""
    if _is_convex(vertices, faces):
        return [vertices], True
    from adsl.export.lathe import lathe_pieces

    pieces = lathe_pieces(vertices, faces)
    if pieces is None:
        pieces = _slabs(vertices, faces)
    if pieces is not None:
        return pieces, True
    hulls, complete = decomposed(vertices, faces)
    return [v for v, _ in hulls], complete


def _geometry_key(local: np.ndarray, faces: np.ndarray) -> str:
    return hashlib.sha256(local.round(12).tobytes() + np.ascontiguousarray(faces).tobytes()).hexdigest()


def decomposed(vertices: np.ndarray, faces: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray]], bool]:
    """(:func:`convex_pieces`, complete): ``complete`` is False when the
    decomposition timed out or failed and the pieces are the one hull."""

    def decompose(local: np.ndarray, key: str):
        stored = _stored_key(key)
        hulls = hull_store.load(stored, geometry=key, extent=local.max(axis=0))
        if hulls is not None:
            return hulls, True
        hulls, complete = _decompose(local, faces)
        if complete:  # a timed-out fallback is not kept: another run may have the time
            hull_store.store(stored, hulls, geometry=key)
        return hulls, complete

    return _cached("", vertices, faces, decompose)


def _cached(kind: str, vertices: np.ndarray, faces: np.ndarray, make) -> tuple[list, bool]:
    """``make(local vertices, geometry key)`` once per geometry in this process (LRU), moved
    back to where ``vertices`` lie: the result depends on the shape, not on its position."""
    origin = vertices.min(axis=0)
    local = np.ascontiguousarray(vertices - origin)
    key = kind + _geometry_key(local, faces)
    entry = _CACHE.get(key)
    if entry is None:
        entry = _CACHE[key] = make(local, key[len(kind) :])
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    else:
        _CACHE.move_to_end(key)
    hulls, complete = entry
    return [(v + origin, f) for v, f in hulls], complete


def _stored_key(key: str) -> str:
    """The on-disk key: the geometry's, and every setting the result depends on."""
    global _SETTINGS
    if _SETTINGS is None:
        from importlib.metadata import PackageNotFoundError, version

        try:
            tool = f"coacd {version('coacd')}"
        except PackageNotFoundError:
            tool = "vhacdx"
        _SETTINGS = f"1 {tool} {COACD_THRESHOLD} {MAX_HULLS} {MAX_HULL_VERTICES}"
    return hashlib.sha256(f"{key} {_SETTINGS}".encode()).hexdigest()


_SETTINGS: str | None = None


def _decompose(vertices: np.ndarray, faces: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray]], bool]:
    """(hulls, complete): complete unless the decomposition was stopped or failed."""
    hv, hf = _hull(vertices)
    volume = _volume(vertices, faces)
    if volume > 0 and _volume(hv, hf) <= volume * (1 + 1e-6):
        return [_capped(hv, hf)], True
    raw = _bounded(_raw_pieces, vertices, faces)
    hulls = [_capped(*_hull(np.asarray(v, dtype=np.float64))) for v, _ in raw or () if len(v) >= 4]
    return (hulls, True) if hulls else ([_capped(hv, hf)], False)


def _raw_pieces(vertices: np.ndarray, faces: np.ndarray) -> list:
    try:
        import coacd
    except ImportError:
        return _vhacd(vertices, faces)
    coacd.set_log_level("error")
    return [
        (np.asarray(v), np.asarray(f))
        for v, f in coacd.run_coacd(
            coacd.Mesh(vertices, faces),
            threshold=COACD_THRESHOLD,
            max_convex_hull=MAX_HULLS,
            max_ch_vertex=MAX_HULL_VERTICES,
            preprocess_mode="off",
            resolution=800,
            mcts_iterations=30,
            mcts_nodes=8,
            mcts_max_depth=2,
            seed=0,
        )
    ]


def _bounded(fn, *args):
    """``fn(*args)`` in a forked child killed after :data:`DECOMPOSE_SECONDS`
    (None then, or when it fails); in-process where fork is unavailable."""
    import multiprocessing as mp

    if "fork" not in mp.get_all_start_methods():
        return fn(*args)
    ctx = mp.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(send, fn, args), daemon=True)
    try:
        child.start()
    except OSError:  # no fork here (a restricted worker): run it in this process
        send.close()
        receive.close()
        return fn(*args)
    send.close()
    try:
        if receive.poll(DECOMPOSE_SECONDS):
            return receive.recv()
        return None
    except EOFError:
        return None
    finally:
        receive.close()
        if child.is_alive():
            child.kill()
        child.join()


def _child(send, fn, args) -> None:
    try:
        send.send(fn(*args))
    except BaseException:
        send.send(None)
    finally:
        send.close()


def _vhacd(vertices, faces):
    from vhacdx import compute_vhacd

    flat = np.column_stack([np.full(len(faces), 3), faces]).ravel().astype(np.uint32)
    return compute_vhacd(
        vertices, flat, maxConvexHulls=MAX_HULLS, resolution=100_000, maxNumVerticesPerCH=MAX_HULL_VERTICES
    )


def _hull(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from manifold3d import Manifold

    mesh = Manifold.hull_points(np.asarray(vertices, dtype=np.float64)).to_mesh64()
    return (np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3], np.asarray(mesh.tri_verts, dtype=np.int64))


def _capped(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A hull with at most :data:`MAX_HULL_VERTICES` vertices (farthest-point subset, re-hulled)."""
    if len(v) <= MAX_HULL_VERTICES:
        return v, f
    chosen = [int(np.argmax(np.linalg.norm(v - v.mean(axis=0), axis=1)))]
    dist = np.linalg.norm(v - v[chosen[0]], axis=1)
    while len(chosen) < MAX_HULL_VERTICES:
        i = int(np.argmax(dist))
        chosen.append(i)
        dist = np.minimum(dist, np.linalg.norm(v - v[i], axis=1))
    return _hull(v[chosen])


def _is_convex(v: np.ndarray, f: np.ndarray) -> bool:
    volume = _volume(v, f)
    return volume > 0 and _volume(*_hull(v)) <= volume * (1 + 1e-6)


def _volume(v: np.ndarray, f: np.ndarray) -> float:
    tri = v[f]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)
