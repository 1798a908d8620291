"""Collision pieces of a lathed solid from its own construction, without CoACD.

A solid of revolution (``revolve``, a ``wall=`` shell, a ``Tube``, a
``Torus``) is its 2D profile swept around an axis, and its mesh is that
profile repeated at N angles. :func:`lathe_pieces` recovers axis, profile and
angles from the mesh, splits the profile into convex 2D pieces (ear clipping,
then merging neighbours while their hull adds at most :data:`PROFILE_TOL`)
and sweeps each piece through groups of consecutive angles whose chord sags
at most :data:`SAGITTA`. Every piece is the hull of its profile piece copied
at those angles, so its outer side is the mesh itself and its inner side
sits at most ``SAGITTA`` inside the mesh's concave side: a bowl's collision
wall is its own wall, not a CoACD hull 1-8 mm fatter.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["MAX_PIECES", "PROFILE_TOL", "SAGITTA", "lathe_pieces"]

SAGITTA = 4e-4  # m: largest gap between a piece's inner chord and the mesh
PROFILE_TOL = 3e-4  # m: largest thickness a 2D merge may add on a concave side
MAX_PIECES = 400  # beyond this the sectors widen (sagitta doubled) until it fits
_REL = 1e-7


def lathe_pieces(vertices: np.ndarray, faces: np.ndarray, scale: float = 1.0):
    """Point sets whose convex hulls are the pieces covering a solid of revolution within ``SAGITTA + PROFILE_TOL`` (times
    ``scale``, metres per unit of ``vertices``); None when the mesh is not one."""
    found = _revolution(vertices, faces)
    if found is None:
        return None
    centre, axes, profile, angles = found
    pieces2d = _convex_pieces(profile, PROFILE_TOL / scale)
    if pieces2d is None or len(pieces2d) < 1:
        return None
    sag = SAGITTA / scale
    ring = np.append(angles, angles[0] + 2 * math.pi)
    for _ in range(8):
        out = []
        for piece in pieces2d:
            if _round_about_axis(piece, sag):  # a disc or cone on the axis: one piece, not slivers meeting there
                out.append(_sweep(piece, ring, centre, axes))
                continue
            r_max = float(piece[:, 0].max())
            out += [_sweep(piece, ring[a : b + 1], centre, axes) for a, b in _sectors(angles, r_max, sag)]
        if len(out) <= MAX_PIECES:
            return out
        sag *= 2
    return None


def _revolution(vertices: np.ndarray, faces: np.ndarray):
    """(centre, (u, w, axis), closed profile (k, 2) of (r, z) in boundary order,
    the N ring angles sorted) or None."""
    if len(vertices) < 8:
        return None
    extent = float(np.ptp(vertices, axis=0).max())
    tol = 1e-6 * extent
    centre = vertices.mean(axis=0)  # every ring is symmetric, so the mean is on the axis
    cov = np.cov((vertices - centre).T)
    evals, evecs = np.linalg.eigh(cov)
    for k in range(3):  # the axis is the eigenvector whose two others have equal spread
        others = [i for i in range(3) if i != k]
        if abs(evals[others[0]] - evals[others[1]]) <= 1e-6 * max(evals.max(), 1e-300):
            axis = evecs[:, k]
            u = evecs[:, others[0]]
            break
    else:
        return None
    w = np.cross(axis, u)
    local = vertices - centre
    z, x, y = local @ axis, local @ u, local @ w
    r = np.hypot(x, y)
    on_axis = r <= tol
    theta = np.arctan2(y, x)
    # Rings by (r, z) within tol: gaps between sorted values, not rounding, which would
    # split a ring whose radii straddle a rounding boundary in two.
    key = np.column_stack([_clusters(r, tol), _clusters(z, tol)])
    key[on_axis, 0] = -1
    _, profile_id, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    profile_id = profile_id.ravel()
    rings = [np.flatnonzero(profile_id == i) for i in range(len(counts))]
    rings = [idx for idx in rings if not on_axis[idx[0]]]
    if not rings:
        return None
    # Each ring is a regular polygon of its own: size-based tessellation gives the
    # inner and outer wall of a tube different counts, so only the spacing is checked.
    for idx in rings:
        n = len(idx)
        if n < 3:
            return None
        at = np.sort(np.mod(theta[idx] - theta[idx[0]], 2 * math.pi))
        if (np.abs(at - np.arange(n) * (2 * math.pi / n)) * r[idx[0]] > 10 * tol).any():
            return None
    # The pieces are swept at the angles of the finest ring: every other ring's
    # vertices then lie within their own chord sag of the sweep.
    finest = max(rings, key=len)
    angles = np.sort(np.mod(theta[finest] - theta[finest[0]], 2 * math.pi)) + theta[finest[0]]
    # The profile: the mesh cut by a meridian plane through no vertex. Each crossing
    # lies on an edge between two profile points; read at the same fraction of the
    # edge in (r, z), it lies on the profile itself (collinear extra points dropped).
    spokes = np.sort(np.mod(theta[~on_axis], math.pi))
    gaps = np.diff(np.append(spokes, spokes[0] + math.pi))
    widest = int(np.argmax(gaps))
    mid = spokes[widest] + 0.5 * gaps[widest]
    d = math.cos(mid) * u + math.sin(mid) * w
    normal = np.cross(axis, d)
    loops = _section(local, faces, normal, d, np.column_stack([r, z]), tol)
    loops = [loop for loop in loops if loop[:, 0].max() > tol]
    if len(loops) != 1:
        return None
    profile = _clip_half_plane(loops[0], tol)
    if profile is None or len(profile) < 3:
        return None
    return centre, (u, w, axis), profile, angles


def _clusters(values: np.ndarray, tol: float) -> np.ndarray:
    """A label per value: equal for values chained by gaps of at most ``tol``."""
    order = np.argsort(values, kind="stable")
    labels = np.empty(len(values), dtype=np.int64)
    labels[order] = np.concatenate([[0], np.cumsum(np.diff(values[order]) > tol)])
    return labels


def _section(local, faces, normal, d, rz, tol):
    """Closed loops ``(k, 2)`` where the plane through the origin with ``normal`` cuts
    the mesh, each point as (r, z) interpolated along its edge from the vertices' ``rz``,
    r negative on the far side of the axis (against ``d``)."""
    dist = local @ normal
    side = dist >= 0
    s = side[faces]
    tri = faces[s.any(axis=1) & ~s.all(axis=1)]
    a, b = tri, np.roll(tri, -1, axis=1)  # the three edges of each cut face
    crosses = side[a] != side[b]
    da, db = dist[a], dist[b]
    t = np.where(crosses, da / np.where(crosses, da - db, 1.0), 0.0)
    p = local[a] + t[..., None] * (local[b] - local[a])
    along = rz[a] + t[..., None] * (rz[b] - rz[a])
    along[..., 0] *= np.where(p @ d >= 0, 1.0, -1.0)
    flat = along[crosses].reshape(-1, 2, 2)  # two crossings per face
    flat = flat[np.linalg.norm(flat[:, 0] - flat[:, 1], axis=1) > tol]
    segments = [(tuple(map(float, x)), tuple(map(float, y))) for x, y in flat]
    if not segments:
        return []
    key = lambda p: (round(p[0] / tol), round(p[1] / tol))  # noqa: E731
    ends: dict[tuple, list[int]] = {}
    for i, (a, b) in enumerate(segments):
        ends.setdefault(key(a), []).append(i)
        ends.setdefault(key(b), []).append(i)
    if any(len(v) != 2 for v in ends.values()):
        return []
    used = [False] * len(segments)
    loops = []
    for start in range(len(segments)):
        if used[start]:
            continue
        used[start] = True
        loop = [segments[start][0], segments[start][1]]
        while True:
            k = key(loop[-1])
            nxt = [i for i in ends[k] if not used[i]]
            if not nxt:
                break
            used[nxt[0]] = True
            a, b = segments[nxt[0]]
            loop.append(b if key(a) == k else a)
        if key(loop[-1]) == key(loop[0]):
            loop.pop()
        loops.append(np.array(loop))
    return loops


def _clip_half_plane(loop: np.ndarray, tol: float) -> np.ndarray | None:
    """The part of a closed loop at x >= 0 (a full section crosses the axis where
    the solid does), with points on the axis snapped to x = 0."""
    out = []
    n = len(loop)
    for i in range(n):
        a, b = loop[i], loop[(i + 1) % n]
        a_in, b_in = a[0] >= -tol, b[0] >= -tol
        if a_in:
            out.append((max(a[0], 0.0), a[1]))
        if a_in != b_in:
            t = a[0] / (a[0] - b[0])
            out.append((0.0, a[1] + t * (b[1] - a[1])))
    if len(out) < 3:
        return None
    pts = np.array(out)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > tol])
    pts = pts[keep]
    if np.linalg.norm(pts[0] - pts[-1]) <= tol:
        pts = pts[:-1]
    return _drop_collinear(pts, tol)


def _drop_collinear(pts: np.ndarray, tol: float) -> np.ndarray:
    keep = []
    n = len(pts)
    for i in range(n):
        a, b, c = pts[i - 1], pts[i], pts[(i + 1) % n]
        ab, bc = b - a, c - b
        if abs(ab[0] * bc[1] - ab[1] * bc[0]) > tol * (np.linalg.norm(ab) + np.linalg.norm(bc)):
            keep.append(i)
    return pts[keep]


def _round_about_axis(piece: np.ndarray, tol: float) -> bool:
    """Whether the piece touches the axis and turned all the way round is still convex:
    it and its mirror image across the axis make one convex region."""
    if piece[:, 0].min() > tol:
        return False
    both = np.concatenate([piece, piece * [-1, 1]])
    return abs(_area(_hull2d(both))) <= 2 * abs(_area(_hull2d(piece))) + tol * float(np.ptp(both, axis=0).max())


def _area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _triangulate(poly: np.ndarray) -> list[tuple[int, int, int]] | None:
    """Ear clipping of a simple counter-clockwise polygon (indices)."""
    idx = list(range(len(poly)))
    tris = []

    def cross(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    guard = 0
    while len(idx) > 3:
        guard += 1
        if guard > 4 * len(poly) ** 2:
            return None
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross(a, b, c) <= 0:
                continue
            inside = False
            for j in idx:
                if j in (i0, i1, i2):
                    continue
                p = poly[j]
                if cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0:
                    inside = True
                    break
            if not inside:
                tris.append((i0, i1, i2))
                del idx[k]
                break
        else:
            return None
    tris.append(tuple(idx))
    return tris


def _hull2d(points: np.ndarray) -> np.ndarray:
    pts = sorted(map(tuple, np.unique(points, axis=0)))
    if len(pts) < 3:
        return np.array(pts)

    def half(seq):
        out = []
        for p in seq:
            while (
                len(out) >= 2
                and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]))
                <= 0
            ):
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def _convex_pieces(profile: np.ndarray, tol: float) -> list[np.ndarray] | None:
    """Convex 2D pieces (vertex arrays) covering the profile; merged greedily while
    a merged piece's hull exceeds its parts by at most ``tol`` times its longest side."""
    if _area(profile) < 0:
        profile = profile[::-1]
    tris = _triangulate(profile)
    if tris is None:
        return None
    pieces = [set(t) for t in tris]
    areas = [abs(_area(profile[list(t)])) for t in tris]
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                if len(pieces[i] & pieces[j]) < 2:
                    continue  # not neighbours along an edge
                union = pieces[i] | pieces[j]
                hull = _hull2d(profile[sorted(union)])
                span = float(np.ptp(hull, axis=0).max())
                if abs(_area(hull)) - (areas[i] + areas[j]) <= tol * span:
                    pieces[i], areas[i] = union, areas[i] + areas[j]
                    del pieces[j], areas[j]
                    merged = True
                    break
            if merged:
                break
    return [profile[sorted(p)] for p in pieces]


def _sectors(angles: np.ndarray, r_max: float, sag: float):
    """Index ranges ``(a, b)`` (inclusive, b may be N for the wrap) of consecutive
    ring angles spanning at most the angle whose chord at ``r_max`` sags ``sag``."""
    n = len(angles)
    span = 2 * math.acos(max(-1.0, 1 - sag / r_max)) if r_max > sag else 2 * math.pi
    step = 2 * math.pi / n
    per = max(1, min(n, int(span / step + 1e-9)))
    if per >= n:
        per = max(1, n // 3)  # a hull of the whole ring would fill the hole
    out = []
    a = 0
    while a < n:
        b = min(a + per, n)
        out.append((a, b))
        a = b
    return out


def _sweep(piece: np.ndarray, thetas: np.ndarray, centre: np.ndarray, axes) -> np.ndarray:
    """The points of a 2D piece of (r, z) copied at each angle: its convex piece's hull input."""
    u, w, axis = axes
    r, z = piece[:, 0][None, :, None], piece[:, 1][None, :, None]
    c, s = np.cos(thetas)[:, None, None], np.sin(thetas)[:, None, None]
    points = centre + r * (c * u + s * w) + z * axis
    return points.reshape(-1, 3)
