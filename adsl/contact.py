"""Surface contact: ``drop_onto`` slides a shape along a direction until its
surface meets another shape's surface.

The moving shape and the target are their evaluated meshes (every vertex
lies on the true surface; between vertices the mesh is within the
tessellation tolerance of it). Moving ``A`` by ``t`` along ``d``, the
contact state can only change at a *contact event*: a vertex of ``A``
crossing the surface of ``B``, a vertex of ``B`` crossing ``A``'s, or an edge
of ``A`` crossing an edge of ``B``. Vertex events come from the kernel's ray
casts; edge events from solving the crossing of two segments in the plane
across ``d``: every pair of creased edges (box edges, rims), and the smooth
edges near the first vertex contact (a tessellated curve's edges may cross
a little before any vertex touches). The answer is the nearest event, so the
meshes touch exactly, with no bisection.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from manifold3d import Manifold, OpType

from adsl.asset import Asset, ensure_asset
from adsl.axes import finite, parse_axis
from adsl.errors import DslArgumentError
from adsl.meshes import manifold_from_mesh

__all__ = ["contact_body", "contact_distance", "drop_onto", "parts_contact_distance"]

# An edge whose two faces meet at more than this is a crease whose crossings
# are events of their own (box edges, rims); below it the surface is smooth.
_CREASE_DEGREES = 20.0
_PAIR_BLOCK = 400_000  # edge pairs solved per numpy block


def drop_onto(shape: Asset, target: Asset, axis: Any = "-z", offset: float = 0.0) -> Asset:
    """A copy of ``shape`` moved along ``axis`` (``'-z'``: down, or any
    vector) until its surface touches ``target``'s surface: real geometry,
    so it lands on slopes, curves and rotated parts, not on their boxes.

    ``offset`` > 0 stops that far short of contact (a gap), < 0 sinks in.
    A shape that starts inside the target backs out against ``axis`` to the
    nearest resting place. Raises ``ValueError`` when moving along ``axis``
    never brings the two into contact."""
    func = "drop_onto"
    shape = ensure_asset(shape, func)
    target = ensure_asset(target, func)
    if _contains(target, shape):
        raise DslArgumentError(
            f"{func}: the target {target.label!r} contains the shape {shape.label!r} itself, so it would always "
            f"touch; pass what it should rest on (e.g. scene['table'], or an Asset holding those parts)"
        )
    d = parse_axis(axis, "axis", func)
    gap = finite(offset, "offset", func)
    t = contact_distance(shape, target, d, func, axis_text=axis)
    from adsl.transforms import translated

    return translated(shape, d * (t - gap))


def _contains(root: Asset, node: Asset) -> bool:
    """Is ``node`` ``root`` or anywhere below it (parts, operands, joint children)?"""
    stack = [root]
    while stack:
        here = stack.pop()
        if here is node:
            return True
        stack.extend(here._parts.values())
        stack.extend(j.child for j in here._joints.values())
    return False


class _Body:
    """One shape's evaluated surface as a manifold, its vertices and its crease edges."""

    def __init__(self, shape: Asset, func: str, role: str) -> None:
        from adsl.evaluate import evaluate

        parts = evaluate(shape).parts
        if not parts:
            raise DslArgumentError(f"{func}: {role} {shape.label!r} has no geometry (an empty Asset)")
        self._build(parts, shape.label)

    @classmethod
    def of_parts(cls, parts, label: str) -> _Body:
        """A body from evaluated parts (anything with ``vertices``, ``faces``, ``deviation``)."""
        body = cls.__new__(cls)
        body._build(list(parts), label)
        return body

    def _build(self, parts, label: str) -> None:
        pieces = [manifold_from_mesh(p.vertices, p.faces) for p in parts]
        self.manifold = pieces[0] if len(pieces) == 1 else Manifold.batch_boolean(pieces, OpType.Add)
        mesh = self.manifold.to_mesh64()
        self.vertices = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
        self.faces = np.asarray(mesh.tri_verts, dtype=np.int64)
        self.edges, crease = _edges(self.vertices, self.faces)
        self.creases = self.vertices[self.edges[crease]]
        self.volume = self.manifold.volume()
        self.deviation = max(max(p.deviation, 0.0) for p in parts)
        self.label = label

    def facing(self, d: np.ndarray) -> np.ndarray:
        """Per vertex: does any face around it look along ``d``? Only such a
        vertex can meet another surface first when the body moves along ``d``."""
        v, f = self.vertices, self.faces
        normal = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]) @ d
        out = np.zeros(len(v), dtype=bool)
        for k in range(3):
            out[f[normal > 0, k]] = True
        return out


def _edges(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(k, 2) vertex pairs of every edge, and which of them are creases
    (their faces meet at more than the crease angle)."""
    normal = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    half = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(len(f)), 3)
    key = np.sort(half, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, owner = key[order], owner[order]
    first = np.flatnonzero(np.all(key[:-1] == key[1:], axis=1))  # closed: each edge twice, adjacent when sorted
    cos = np.einsum("ij,ij->i", normal[owner[first]], normal[owner[first + 1]])
    return key[first], cos < np.cos(np.radians(_CREASE_DEGREES))


def _ray_events(points: np.ndarray, body: _Body, d: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """(point index, s) for every ``s`` where ``point + s * d`` is on
    ``body``'s surface, ``|s| <= reach``."""
    index, shift = [], []
    cast = body.manifold.ray_cast
    dx, dy, dz = d.tolist()
    for i, (x, y, z), start, end in zip(
        range(len(points)), points.tolist(), (points - reach * d).tolist(), (points + reach * d).tolist(), strict=True
    ):
        for hit in cast(start, end):
            hx, hy, hz = hit.position
            index.append(i)
            shift.append((hx - x) * dx + (hy - y) * dy + (hz - z) * dz)
    return np.asarray(index, dtype=np.int64), np.asarray(shift, dtype=np.float64)


def _edge_events(
    moving: np.ndarray, fixed: np.ndarray, d: np.ndarray, e1: np.ndarray, e2: np.ndarray, upto: float = np.inf
) -> np.ndarray:
    """Shifts ``t`` at which a ``moving`` edge moved by ``t * d`` crosses a ``fixed`` edge
    (only pairs that can cross at ``t <= upto``)."""
    if not len(moving) or not len(fixed):
        return np.zeros(0)
    if np.isfinite(upto):  # a pair crosses at t >= (nearest fixed end - farthest moving end) along d
        far = (moving @ d).max(axis=1)
        near = (fixed @ d).min(axis=1)
        moving = moving[far >= near.min() - upto]
        fixed = fixed[near <= far.max() + upto] if len(moving) else fixed[:0]
        if not len(moving) or not len(fixed):
            return np.zeros(0)
    basis = np.stack([e1, e2], axis=1)
    a2, b2 = moving @ basis, fixed @ basis  # (k, 2, 2) ends in the plane across d

    def box(seg):
        return seg.min(axis=1), seg.max(axis=1)

    alo, ahi = box(a2)
    blo, bhi = box(b2)
    keep_a = np.all((ahi >= blo.min(axis=0)) & (alo <= bhi.max(axis=0)), axis=1)
    keep_b = np.all((bhi >= alo.min(axis=0)) & (blo <= ahi.max(axis=0)), axis=1)
    moving, a2, alo, ahi = moving[keep_a], a2[keep_a], alo[keep_a], ahi[keep_a]
    fixed, b2, blo, bhi = fixed[keep_b], b2[keep_b], blo[keep_b], bhi[keep_b]
    out = []
    step = max(1, _PAIR_BLOCK // max(1, len(fixed)))
    for i in range(0, len(moving), step):
        sl = slice(i, i + step)
        near = np.all((ahi[sl, None] >= blo[None]) & (alo[sl, None] <= bhi[None]), axis=2)
        ia, ib = np.nonzero(near)
        if not len(ia):
            continue
        ia = ia + i
        p, r = a2[ia, 0], a2[ia, 1] - a2[ia, 0]
        q, s = b2[ib, 0], b2[ib, 1] - b2[ib, 0]
        denom = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
        qp = q - p
        ok = np.abs(denom) > 1e-12 * np.linalg.norm(r, axis=1) * np.linalg.norm(s, axis=1)
        denom = np.where(ok, denom, 1.0)
        u = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / denom  # along the moving edge
        w = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / denom  # along the fixed edge
        ok &= (u >= 0) & (u <= 1) & (w >= 0) & (w <= 1)
        pa = moving[ia, 0] + u[:, None] * (moving[ia, 1] - moving[ia, 0])
        pb = fixed[ib, 0] + w[:, None] * (fixed[ib, 1] - fixed[ib, 0])
        out.append(((pb - pa) @ d)[ok])
    return np.concatenate(out) if out else np.zeros(0)


def _edges_near(edges: np.ndarray, vertices: np.ndarray, rings: int = 2) -> np.ndarray:
    """The edges within ``rings`` steps of ``vertices`` along the mesh."""
    mark = np.zeros(int(edges.max()) + 1 if len(edges) else 0, dtype=bool)
    mark[vertices] = True
    for _ in range(rings):
        hit = mark[edges[:, 0]] | mark[edges[:, 1]]
        mark[edges[hit].ravel()] = True
    return edges[mark[edges[:, 0]] & mark[edges[:, 1]]]


def _overlaps(a: _Body, b: _Body, shift: np.ndarray) -> bool:
    """True when ``a`` moved by ``shift`` and ``b`` share volume (touching is not overlap)."""
    common = (a.manifold.translate(tuple(shift)) ^ b.manifold).volume()
    return common > 1e-9 * min(a.volume, b.volume)


def _perpendicular(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e1 = np.cross(d, [1.0, 0, 0] if abs(d[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(d, e1)


def contact_distance(
    shape: Asset, target: Asset, d: np.ndarray, func: str = "contact_distance", axis_text: Any = None
) -> float:
    """How far ``shape`` moves along unit ``d`` to rest on ``target`` (negative: it backs out)."""
    return _contact(_Body(shape, func, "shape"), _Body(target, func, "target"), d, func, axis_text)


def contact_body(parts, label: str = "parts") -> _Body:
    """The union of evaluated parts (anything with ``vertices``, ``faces``,
    ``deviation``) as a body :func:`parts_contact_distance` takes; build it
    once to measure many parts against the same support."""
    return _Body.of_parts(parts, label)


def parts_contact_distance(moving, fixed, d: np.ndarray) -> float | None:
    """:func:`contact_distance` between evaluated parts or bodies from
    :func:`contact_body` (the checker's solids, at any pose): how far
    ``moving`` travels along unit ``d`` until its surface meets ``fixed``'s;
    negative when it must back out; None when moving along ``d`` never brings
    them into contact."""
    a = moving if isinstance(moving, _Body) else _Body.of_parts(moving, "moving")
    b = fixed if isinstance(fixed, _Body) else _Body.of_parts(fixed, "fixed")
    try:
        return _contact(a, b, np.asarray(d, dtype=float), "contact")
    except DslArgumentError:
        return None


def _contact(a: _Body, b: _Body, d: np.ndarray, func: str, axis_text: Any = None) -> float:
    e1, e2 = _perpendicular(d)
    pa, pb = a.vertices @ d, b.vertices @ d
    reach = float(max(pa.max(), pb.max()) - min(pa.min(), pb.min())) * 2 + 1.0
    scale = max(1.0, float(np.abs(np.concatenate([a.vertices, b.vertices])).max()))
    # vertices whose line along d can meet the other body's shadow at all
    basis = np.stack([e1, e2], axis=1)
    a2, b2 = a.vertices @ basis, b.vertices @ basis
    pad = 1e-9 * scale
    a_in = np.all((a2 >= b2.min(axis=0) - pad) & (a2 <= b2.max(axis=0) + pad), axis=1)
    b_in = np.all((b2 >= a2.min(axis=0) - pad) & (b2 <= a2.max(axis=0) + pad), axis=1)
    eps = 1e-9 * scale
    free = not _overlaps(a, b, np.zeros(3))
    if free:  # only the faces that lead can make the first contact
        a_in &= a.facing(d)
        b_in &= b.facing(-d)
    a_idx, a_t = _ray_events(a.vertices[a_in], b, d, reach)  # a's vertex meets b's surface
    b_idx, b_t = _ray_events(b.vertices[b_in], a, -d, reach)  # b's vertex meets a's surface
    events = np.concatenate([a_t, b_t, _edge_events(a.creases, b.creases, d, e1, e2)])
    if free:
        ahead = events[events >= -eps]
        if not len(ahead):
            raise DslArgumentError(_never_message(a, b, d, events, axis_text, func, e1, e2))
        first = float(ahead.min())
        # Smooth edges may cross a little before the first vertex contact
        # (by about the tessellation error): only edges near a vertex that is
        # about to touch can, two rings of edges around them, so few pairs are solved.
        window = first + 8 * (a.deviation + b.deviation) + eps
        near_a = np.flatnonzero(a_in)[a_idx[(a_t >= -eps) & (a_t <= window)]]
        near_b = np.flatnonzero(b_in)[b_idx[(b_t >= -eps) & (b_t <= window)]]
        smooth = _edge_events(
            a.vertices[_edges_near(a.edges, near_a)], b.vertices[_edges_near(b.edges, near_b)], d, e1, e2
        )
        smooth = smooth[smooth >= -eps]
        if len(smooth):
            first = min(first, float(smooth.min()))
        if _overlaps(a, b, d * first):
            # The vertices that met first are not where the surfaces meet (a flat strip onto a lying
            # cylinder: its corners reach the curve, but its face crosses the cylinder's smooth ridge
            # earlier, where neither mesh has a vertex): solve every leading edge pair that can cross
            # before ``first``.
            lead_a = a.edges[a.facing(d)[a.edges].any(axis=1)]
            lead_b = b.edges[b.facing(-d)[b.edges].any(axis=1)]
            crossing = _edge_events(a.vertices[lead_a], b.vertices[lead_b], d, e1, e2, upto=first + eps)
            crossing = crossing[crossing >= -eps]
            if len(crossing):
                first = min(first, float(crossing.min()))
        return first if first > eps else 0.0
    # it starts inside the target: back out to the nearest free place behind
    behind = np.unique(events[events <= eps])[::-1]
    for k, e in enumerate(behind):
        lower = behind[k + 1] if k + 1 < len(behind) else e - reach
        if not _overlaps(a, b, d * (e + lower) / 2):
            return float(e)
    raise DslArgumentError(f"{func}: {a.label!r} could not be backed out of {b.label!r} along {_name(d, axis_text)}")


def _name(d: np.ndarray, axis_text: Any) -> str:
    return repr(axis_text) if isinstance(axis_text, str) else f"({', '.join(f'{x:g}' for x in d)})"


def _opposite(d: np.ndarray):
    k = int(np.argmax(np.abs(d)))
    if abs(d[k]) > 1 - 1e-12:
        return ("+" if d[k] < 0 else "-") + "xyz"[k]
    return tuple(round(float(-x), 6) for x in d)


def _never_message(a: _Body, b: _Body, d, events, axis_text, func: str, e1, e2) -> str:
    where = _name(d, axis_text)
    head = f"{func}: {a.label!r} moving along {where} never touches {b.label!r}"
    if len(events) and events.max() < 0:
        return (
            f"{head}: the target is behind it (it would touch moving the other way, axis={_opposite(d)!r}); "
            f"or move the shape to the other side of the target first"
        )

    def span(v, e):
        p = v @ e
        return f"[{p.min():.4g}, {p.max():.4g}]"

    cardinal = np.flatnonzero(np.abs(d) > 1 - 1e-12)
    if len(cardinal):
        names = [n for k, n in enumerate("xyz") if k != cardinal[0]]
        ends = [np.eye(3)[k] for k in range(3) if k != cardinal[0]]
    else:
        names, ends = ["u", "v"], [e1, e2]
    spans = "; ".join(f"{n} {span(a.vertices, e)} vs {span(b.vertices, e)}" for n, e in zip(names, ends, strict=True))
    apart = any(
        min((a.vertices @ e).max(), (b.vertices @ e).max()) < max((a.vertices @ e).min(), (b.vertices @ e).min())
        for e in ends
    )
    if not apart:
        return (
            f"{head}: it passes the target without meeting its surface (through an opening, or around "
            f"it; shape vs target: {spans}); make the shape wider than the opening, or move it over solid "
            f"material of the target"
        )
    return (
        f"{head}: seen along the axis their outlines do not overlap (shape vs target: {spans}); "
        f"move the shape over the target first, e.g. with align_centers(shape, target, axes='xy')"
    )
