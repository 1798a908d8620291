"""Solids made of a stack of profile rings: loft (sections at heights) and sweep (a profile along a path).

Both build the mesh directly: one ring of 3D points per section (or path
point), quads between consecutive rings, and the profile triangulated as
end caps, then hand it to manifold3d, which verifies it is a closed solid.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from manifold3d import Manifold, Mesh64, triangulate

from adsl.axes import finite
from adsl.curves import point_array, rotation_minimising_frames
from adsl.errors import DslArgumentError, DslTypeError
from adsl.profile_solids import MeshBody, SolidLeaf, placement
from adsl.profiles import Profile, as_profile, offset_profile
from adsl.tessellation import chord_error

__all__ = ["loft", "sweep"]


def _ring_mesh(rings: list[np.ndarray], caps: tuple[list, list] | None, closed: bool) -> Manifold:
    """A closed solid from ``rings``: each an ``(m, k_c, 3)`` stack (m rings of
    one contour, outer contours counter-clockwise, holes clockwise, seen along
    the direction the rings advance). ``caps`` are the first and the last
    ring's outlines in 2D, triangulated for the end caps (None when ``closed``)."""
    verts, faces, offset = [], [], 0
    m = rings[0].shape[0]
    for stack in rings:
        k = stack.shape[1]
        idx = offset + np.arange(m * k).reshape(m, k)
        a = idx[:-1] if not closed else idx
        b = np.roll(a, -1, axis=1)
        c = idx[1:] if not closed else np.roll(idx, -1, axis=0)
        d = np.roll(c, -1, axis=1)
        faces.append(np.stack([a, b, c], axis=-1).reshape(-1, 3))
        faces.append(np.stack([b, d, c], axis=-1).reshape(-1, 3))
        verts.append(stack.reshape(-1, 3))
        offset += m * k
    if not closed:
        # triangulate numbers the contours' points end to end: map them to ring 0 and ring m-1
        low, high = (np.asarray(triangulate([np.ascontiguousarray(c) for c in cap]), dtype=np.int64) for cap in caps)
        sizes = np.array([s.shape[1] for s in rings])
        first = np.concatenate([[0], np.cumsum(m * sizes)[:-1]])
        which = np.repeat(np.arange(len(sizes)), sizes)
        local = np.concatenate([np.arange(k) for k in sizes])
        bottom = first[which] + local
        top = bottom + (m - 1) * sizes[which]
        faces.append(bottom[low][:, ::-1])
        faces.append(top[high])
    v = np.ascontiguousarray(np.vstack(verts), dtype=np.float64)
    f = np.ascontiguousarray(np.vstack(faces), dtype=np.uint64)
    return Manifold(Mesh64(vert_properties=v, tri_verts=f))


def _signed_area(c: np.ndarray) -> float:
    x, y = c[:, 0], c[:, 1]
    return 0.5 * float(x[:-1] @ y[1:] - y[:-1] @ x[1:] + x[-1] * y[0] - y[-1] * x[0])


# -- loft ------------------------------------------------------------------------------------
def _single_outline(p: Profile, func: str, name: str, tolerance: float) -> np.ndarray:
    cs = p.contours(tolerance)
    if len(cs) != 1:
        what = "has a hole" if any(_signed_area(c) < 0 for c in cs) else f"has {len(cs)} separate pieces"
        raise DslArgumentError(
            f"{func}: {name} {what}; each loft section must be one outline without holes "
            f"(for a hollow loft give wall=, or loft each piece on its own)"
        )
    c = cs[0]
    return c if _signed_area(c) > 0 else c[::-1]


def _centroid(c: np.ndarray) -> np.ndarray:
    """The area centroid of a closed outline (not the vertex mean, which follows
    how densely each stretch is sampled: a flat edge of 2 points against a curve
    of 30 would pull it toward the curve)."""
    x, y = c[:, 0], c[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2
    if abs(area) <= 1e-300:
        return c.mean(axis=0)
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6 * area)


def _normalised(c: np.ndarray) -> np.ndarray:
    """The outline about its centroid, scaled to a unit box on each axis: sections
    that differ only in size (or in aspect, a neck wider than it is deep at the heel)
    become one shape, so their arc-length positions match point for point."""
    return (c - _centroid(c)) / np.maximum(np.ptp(c, axis=0), 1e-300)


def _restart(c: np.ndarray, k: int, t: float) -> np.ndarray:
    """The outline re-started at the point ``t`` of the way along edge ``k``."""
    if t < 1e-12:
        return np.roll(c, -k, axis=0)
    hit = c[k] + t * (c[(k + 1) % len(c)] - c[k])
    return np.vstack([hit, c[k + 1 :], c[: k + 1]])


def _start_at_angle_zero(c: np.ndarray) -> np.ndarray:
    """The outline re-started at the point where a ray from its centroid along +x leaves it."""
    centre = _centroid(c)
    a, b = c, np.concatenate((c[1:], c[:1]))
    dy = b[:, 1] - a[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (centre[1] - a[:, 1]) / dy
    x = a[:, 0] + t * (b[:, 0] - a[:, 0])
    ok = (dy != 0) & (t >= 0) & (t < 1) & (x > centre[0])
    if not ok.any():
        return c
    k = int(np.flatnonzero(ok)[np.argmax(x[ok])])
    return _restart(c, k, float(t[k]))


_ALIGN_SAMPLES = 128
_ALIGN_MARGIN = 0.05  # keep the +x start unless another start matches the section below 5 % better


def _aligned(below: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``c`` re-started where it matches ``below`` with the least twist: of every
    start along it, the one whose normalised outline, point by point at equal
    arc length, lies closest to ``below``'s. Each starts at its +x point; that
    start is kept unless another is clearly better, so a circle (which matches
    itself at any start) is not turned."""
    even = np.arange(_ALIGN_SAMPLES) / _ALIGN_SAMPLES
    p, q = _sample(below, even, normalised=True), _sample(c, even, normalised=True)
    shifted = q[(np.arange(_ALIGN_SAMPLES)[:, None] + np.arange(_ALIGN_SAMPLES)[None, :]) % _ALIGN_SAMPLES]
    cost = ((shifted - p[None, :, :]) ** 2).sum(axis=(1, 2))  # cost[s]: c started s samples on
    best = int(np.argmin(cost))
    if cost[0] <= cost[best] * (1 + _ALIGN_MARGIN) + 1e-12:
        return c
    s = np.append(_arc_params(_normalised(c)), 1.0)
    k = int(np.clip(np.searchsorted(s, even[best], side="right") - 1, 0, len(c) - 1))
    t = (even[best] - s[k]) / max(s[k + 1] - s[k], 1e-300)
    return _restart(c, k, float(np.clip(t, 0.0, 1.0 - 1e-12)))


def _arc_params(c: np.ndarray) -> np.ndarray:
    step = np.linalg.norm(np.diff(np.vstack([c, c[:1]]), axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(step)[:-1]])
    return s / step.sum()


def _sample(c: np.ndarray, params: np.ndarray, normalised: bool = False) -> np.ndarray:
    """Points at ``params`` (fractions of the normalised outline's length) along ``c``."""
    shape = _normalised(c)
    ring = np.vstack([shape, shape[:1]]) if normalised else np.vstack([c, c[:1]])
    s = np.append(_arc_params(shape), 1.0)
    return np.column_stack([np.interp(params, s, ring[:, 0]), np.interp(params, s, ring[:, 1])])


def _common_params(outlines: list[np.ndarray]) -> np.ndarray:
    """Arc-length positions for every section: as many as the busiest section
    has vertices, evenly spread, plus every section's corners (vertices
    turning by more than 20 degrees), so no section loses a corner."""
    count = max(len(c) for c in outlines)
    corners = [np.zeros(1)]  # every section starts at its +x point
    for c in outlines:
        after = np.concatenate((c[1:], c[:1])) - c
        before = np.concatenate((after[-1:], after[:-1]))
        cos = np.einsum("ij,ij->i", before, after) / np.maximum(
            np.linalg.norm(before, axis=1) * np.linalg.norm(after, axis=1), 1e-300
        )
        corners.append(_arc_params(_normalised(c))[cos < math.cos(math.radians(20))])
    fixed = np.sort(np.concatenate(corners))
    fixed = fixed[np.concatenate([[True], np.diff(fixed) > 1e-9])]
    even = np.arange(count) / count
    # an even position this close to a corner gives way to it (the loop wraps at 1)
    near = np.abs(even[:, None] - fixed[None, :])
    near = np.minimum(near, 1 - near).min(axis=1) < 0.25 / count
    return np.sort(np.concatenate([fixed, even[~near]]))


def _heights(heights: Any, count: int, func: str) -> np.ndarray:
    try:
        h = np.array(heights, dtype=np.float64)
    except (TypeError, ValueError):
        raise DslTypeError(f"{func}: heights must be a list of numbers, one per profile, got {heights!r:.80}") from None
    if h.ndim != 1 or len(h) != count:
        raise DslArgumentError(
            f"{func}: heights must give one height per profile: {count} profiles but "
            f"{h.size if h.ndim else 1} heights ({heights!r:.80})"
        )
    if not np.isfinite(h).all():
        raise DslArgumentError(f"{func}: heights must be finite, got {h.tolist()}")
    step = np.diff(h)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise DslArgumentError(
            f"{func}: heights must increase strictly, but heights[{i}] = {h[i]:g} and heights[{i + 1}] = "
            f"{h[i + 1]:g}; sort the sections bottom to top"
        )
    return h


def _smooth_stack(sections: np.ndarray, z: np.ndarray, smooth: bool, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """(m, k, 2) sections at heights z -> rings (M, k, 3), cubic Hermite in z when smooth."""
    if not smooth or len(z) == 2:
        return np.concatenate([sections, np.broadcast_to(z[:, None, None], (*sections.shape[:2], 1))], axis=2), z
    dz = np.diff(z)
    slope = np.diff(sections, axis=0) / dz[:, None, None]
    tangents = np.zeros_like(sections)
    tangents[0], tangents[-1] = slope[0], slope[-1]
    w0, w1 = dz[1:, None, None], dz[:-1, None, None]  # non-uniform Catmull-Rom weights
    tangents[1:-1] = (w0 * slope[:-1] + w1 * slope[1:]) / (w0 + w1)
    size = float(np.abs(sections).max())
    rings, heights = [], []
    for i in range(len(z) - 1):
        bend = np.linalg.norm((tangents[i] - tangents[i + 1]) * dz[i] / 8, axis=1).max()
        k = int(np.clip(math.ceil(math.sqrt(bend / (chord_error(tolerance) + 1e-300 * size))), 1, 64))
        for j in range(k):
            t = j / k
            h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
            h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
            xy = h00 * sections[i] + h10 * dz[i] * tangents[i] + h01 * sections[i + 1] + h11 * dz[i] * tangents[i + 1]
            rings.append(xy)
            heights.append(z[i] + t * dz[i])
    rings.append(sections[-1])
    heights.append(z[-1])
    hz = np.array(heights)
    stack = np.stack(rings)
    return np.concatenate([stack, np.broadcast_to(hz[:, None, None], (*stack.shape[:2], 1))], axis=2), hz


def loft(
    profiles: Any,
    heights: Any,
    *,
    smooth: bool = True,
    center: Any = (0, 0, 0),
    axis: Any = "z",
    wall: float | None = None,
    color: Any = (1, 1, 1),
    alpha: float | None = None,
    material: str | None = None,
):
    """A solid through cross-sections ``profiles`` placed at ``heights`` along ``axis``.

    Parameters
    ----------
    profiles : list of Profile or (n, 2) points, at least 2
        Sections, each one outline without holes, in the plane perpendicular
        to ``axis``; they are resampled to one common vertex count and matched
        by arc length (each scaled to a unit box first, so sections that differ
        only in size or aspect match point for point), from the point straight
        along +x from the first one's centroid and, for the others, from the
        start that twists least against the section below.
    heights : list of float, scene units
        Strictly increasing positions of the sections along ``axis`` from ``center``.
    smooth : bool
        True: a smooth (cubic) surface through the sections; False: straight
        (ruled) between neighbouring sections.
    wall : float, optional
        Hollow the loft: every section loses an inner band of this width (a
        sleeve open at both ends, like a lampshade).
    """
    f = "loft"
    if isinstance(profiles, Profile) or not isinstance(profiles, (list, tuple)):
        raise DslTypeError(
            f"{f}: profiles must be a list of at least 2 sections (Profiles or point lists), got {profiles!r:.80}"
        )
    if len(profiles) < 2:
        raise DslArgumentError(f"{f}: needs at least 2 sections, got {len(profiles)}")
    if not isinstance(smooth, bool):
        raise DslTypeError(f"{f}: smooth must be True or False, got {smooth!r}")
    sections = [as_profile(p, f, f"profiles[{i}]") for i, p in enumerate(profiles)]
    z = _heights(heights, len(sections), f)
    inner = None
    if wall is not None:
        w = finite(wall, "wall", f)
        if w <= 0:
            raise DslArgumentError(f"{f}: wall must be > 0, got {wall!r}")
        inner = []
        for i, p in enumerate(sections):
            try:
                inner.append(offset_profile(p, -w))
            except DslArgumentError:
                raise DslArgumentError(
                    f"{f}: wall={w:g} fills the whole of profiles[{i}]; use a thinner wall"
                ) from None

    def stack(profs: list[Profile], tolerance: float, name: str) -> np.ndarray:
        outlines = [_start_at_angle_zero(_single_outline(p, f, f"{name}[{i}]", tolerance)) for i, p in enumerate(profs)]
        for i in range(1, len(outlines)):
            outlines[i] = _aligned(outlines[i - 1], outlines[i])
        params = _common_params(outlines)
        return np.stack([_sample(c, params) for c in outlines])

    def build(tolerance: float):
        outer = stack(sections, tolerance, "profiles")
        rings, _ = _smooth_stack(outer, z, smooth, tolerance)
        _check_pinch(rings, outer, z, f)
        parts, bottom, top = [rings], [rings[0, :, :2]], [rings[-1, :, :2]]
        if inner is not None:
            hole = stack(inner, tolerance, "inner sections")[:, ::-1]
            hole_rings, _ = _smooth_stack(hole, z, smooth, tolerance)
            if hole_rings.shape[0] != rings.shape[0]:  # same ring heights for both walls
                hole_rings = _resample_heights(hole_rings, rings[:, 0, 2])
            parts.append(hole_rings)
            bottom.append(hole_rings[0, :, :2])
            top.append(hole_rings[-1, :, :2])
        man = _ring_mesh(parts, (bottom, top), closed=False)
        return man, max(p.deviation(tolerance) for p in sections) + chord_error(tolerance)

    params = {"heights": z.tolist(), "smooth": smooth, "profiles": [p.describe() for p in sections]}
    if wall is not None:
        params["wall"] = float(wall)
    return SolidLeaf("loft", params, MeshBody(f, build), placement(center, axis, f), color, alpha, f, material)


def _ring_areas(rings: np.ndarray) -> np.ndarray:
    x, y = rings[..., 0], rings[..., 1]
    return 0.5 * (np.sum(x * np.roll(y, -1, axis=-1), axis=-1) - np.sum(y * np.roll(x, -1, axis=-1), axis=-1))


def _check_pinch(rings: np.ndarray, sections: np.ndarray, z: np.ndarray, func: str) -> None:
    """Refuse a loft whose surface pinches between sections: where the outlines
    are matched badly (a section mirrored or turned against its neighbour) the
    in-between rings cross themselves and their area collapses. The straight
    bands between rings are checked at their middles too."""
    rings = np.concatenate([rings, (rings[:-1] + rings[1:]) / 2])
    # sizes (square roots of areas) vary linearly between similar sections: a cone's middle has
    # a quarter of its base's area, not half
    expected = np.interp(rings[:, 0, 2], z, np.sqrt(np.abs(_ring_areas(sections)))) ** 2
    got = _ring_areas(rings)
    bad = np.flatnonzero(got < 0.5 * expected)
    if len(bad):
        k = int(bad[np.argmin(got[bad] / expected[bad])])
        i = int(np.clip(np.searchsorted(z, rings[k, 0, 2]) - 1, 0, len(z) - 2))
        raise DslArgumentError(
            f"{func}: the surface pinches between profiles[{i}] and profiles[{i + 1}]: at height "
            f"{rings[k, 0, 2]:.4g} its section has {max(got[k], 0.0) / expected[k]:.0%} of the area between "
            f"theirs. Sections are matched point by point along their outlines from the start that twists "
            f"least, and these cannot be matched without crossing (one is a mirror image of the other?): "
            f"add a section between, or draw them alike"
        )


def _resample_heights(rings: np.ndarray, z: np.ndarray) -> np.ndarray:
    src = rings[:, 0, 2]
    out = np.zeros((len(z), *rings.shape[1:]))
    for k in range(rings.shape[1]):
        for d in range(2):
            out[:, k, d] = np.interp(z, src, rings[:, k, d])
    out[:, :, 2] = z[:, None]
    return out


# -- sweep ------------------------------------------------------------------------------------
def _path(path: Any, func: str) -> tuple[np.ndarray, bool]:
    p = point_array(path, func, "path", dims=(3,), minimum=2)
    scale = max(1e-300, float(np.ptp(p, axis=0).max()))
    step = np.linalg.norm(np.diff(p, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-12 * scale])
    p = p[keep]
    if len(p) < 2:
        raise DslArgumentError(f"{func}: path needs at least 2 distinct points, got {len(p)}")
    closed = bool(len(p) > 3 and np.linalg.norm(p[0] - p[-1]) <= 1e-9 * scale)
    return (p[:-1] if closed else p), closed


def sweep(profile: Any, path: Any, *, color: Any = (1, 1, 1), alpha: float | None = None, material: str | None = None):
    """``profile`` carried along the 3D polyline ``path``, kept perpendicular to it.

    Parameters
    ----------
    profile : Profile or (n, 2) points
        The cross-section (holes allowed: a pipe is ``Circle(r) - Circle(r_in)``),
        centred on the path: its origin follows the path.
    path : (n, 3) points, n >= 2
        A polyline (``spline_points(...)`` for a smooth one). A path whose last
        point equals its first is a closed loop. The section turns with
        rotation-minimising frames (no twist); at the start its x axis is the
        one +z would carry onto the first segment by the shortest rotation.
    """
    f = "sweep"
    prof = as_profile(profile, f)
    pts, closed = _path(path, f)
    seg = np.diff(np.vstack([pts, pts[:1]]) if closed else pts, axis=0)
    length = np.linalg.norm(seg, axis=1)
    d = seg / length[:, None]
    n = len(pts)
    if closed:
        before, after = np.roll(d, 1, axis=0), d
    else:
        before = np.vstack([d[:1], d])
        after = np.vstack([d, d[-1:]])
    bis = before + after
    bis_len = np.linalg.norm(bis, axis=1)
    back = np.flatnonzero(bis_len < 1e-9)
    if len(back):
        i = int(back[0])
        raise DslArgumentError(
            f"{f}: path turns straight back on itself at path[{i}] = {tuple(pts[i].tolist())}; a sweep cannot fold"
        )
    t = bis / bis_len[:, None]
    first = placement((0, 0, 0), t[0], f)[:3, 0]
    loop = np.vstack([pts, pts[:1]]) if closed else pts
    ts = np.vstack([t, t[:1]]) if closed else t
    ref = rotation_minimising_frames(loop, ts, first)
    if closed:  # spread the frame's mismatch after one lap evenly along the loop
        end = ref[-1]
        gap = math.atan2(float(np.cross(end, first) @ t[0]), float(end @ first))
        ref = ref[:-1]
        turn = gap * np.arange(n) / n
        side = np.cross(t, ref)
        ref = np.cos(turn)[:, None] * ref + np.sin(turn)[:, None] * side
    side = np.cross(t, ref)
    cos_half = np.einsum("ij,ij->i", t, after)
    bend = after - before
    bend_len = np.linalg.norm(bend, axis=1)
    bend = np.where(bend_len[:, None] > 1e-12, bend / np.maximum(bend_len, 1e-300)[:, None], 0.0)
    stretch = 1.0 / np.maximum(cos_half, 1e-6) - 1.0
    lo, hi = prof.bounds
    reach = float(np.abs(np.stack([lo, hi])).max())

    def build(tolerance: float):
        contours = prof.contours(tolerance)
        rings = []
        for c in contours:
            q = ref[:, None, :] * c[None, :, :1] + side[:, None, :] * c[None, :, 1:]  # (n, k, 3)
            q = q + np.einsum("ikj,ij->ik", q, bend)[:, :, None] * stretch[:, None, None] * bend[:, None, :]
            rings.append(pts[:, None, :] + q)
        _check_folds(rings, d, pts, length, before, after, reach, closed, f)
        man = _ring_mesh(rings, None if closed else (contours, contours), closed)
        return man, prof.deviation(tolerance) * float(1 + stretch.max())

    params = {"path": pts.tolist(), "closed": closed, "profile": prof.describe()}
    return SolidLeaf("sweep", params, MeshBody(f, build), np.eye(4), color, alpha, f, material)


def _check_folds(rings, d, pts, length, before, after, reach, closed, func):
    """Refuse a path that bends tighter than the profile reaches (the tube would fold through itself)."""
    for stack in rings:
        nxt = np.roll(stack, -1, axis=0) if closed else stack[1:]
        cur = stack if closed else stack[:-1]
        advance = np.einsum("ikj,ij->ik", nxt - cur, d[: len(cur)])
        bad = np.flatnonzero((advance <= 1e-12 * reach).any(axis=1))
        if len(bad):
            i = int(bad[0])
            k = (i + 1) % len(pts)
            turn = math.acos(float(np.clip(before[k] @ after[k], -1, 1))) if k < len(before) else 0.0
            # a bend radius only where the path turns: on a straight run the fold comes from a turn nearby
            # (a radius of 1e+10 would mislead)
            bend = (
                f"its bend radius there is about {length[i] / turn:.3g}"
                if turn > 1e-6
                else "the turn near it is too sharp for the segment lengths there"
            )
            raise DslArgumentError(
                f"{func}: the path bends tighter than the profile near path[{k}] = "
                f"{tuple(np.round(pts[k], 6).tolist())}: {bend} "
                f"but the profile reaches {reach:.3g} from the path, so the swept solid would pass through "
                f"itself; bend more gently (spread the turn over more points or a larger radius) or use "
                f"a smaller profile"
            )
