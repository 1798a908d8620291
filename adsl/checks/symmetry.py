"""The symmetric kind: a set of parts against its mirror image, measured on
their surfaces net of what tessellation explains, with a mirrored partner
as the fix for one unmatched part. Also the surface sampling other checks
reuse (:func:`surface_points`)."""

from __future__ import annotations

import math

import numpy as np

from adsl.checks import moves
from adsl.checks.context import Context, listing
from adsl.checks.hints import NO_SAFE_FIX, Hint, with_fix
from adsl.checks.verdicts import Verdict
from adsl.select import match_path

__all__ = ["SYMMETRY_SAMPLES", "check_symmetric", "surface_points"]
_AXES = "xyz"


def _mirror_errors(boxes: np.ndarray, k: int, about: float) -> tuple[np.ndarray, np.ndarray]:
    """For each box: the index of the box nearest its mirror image, and that error."""
    mirrored = boxes.copy()
    mirrored[:, 0, k], mirrored[:, 1, k] = 2 * about - boxes[:, 1, k], 2 * about - boxes[:, 0, k]
    err = np.abs(mirrored[:, None] - boxes[None, :]).max(axis=(2, 3))
    best = err.argmin(axis=1)
    return best, err[np.arange(len(boxes)), best]


SYMMETRY_SAMPLES = 3000  # points spread by area over the mirrored surfaces, besides their vertices
_VERTICES_PER_PART = 200
_FACE_POINTS_PER_MESH = 64  # a fine mesh is mostly sampled by its vertices; each point costs a BVH query


def surface_points(geo, leaves, budget: int = SYMMETRY_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """``(points, part)``: every part's vertices (thinned to a few hundred)
    plus points spread over its faces by area, so the middle of a large face
    is sampled too. Deterministic."""
    points, owner, _ = _surface_samples(geo, leaves, budget)
    return points, owner


def _surface_samples(geo, leaves, budget: int = SYMMETRY_SAMPLES):
    """:func:`surface_points` plus, per point, its triangle (-1 for a vertex,
    which lies on the true surface)."""
    rng = np.random.default_rng(0)
    parts = [geo.scene.parts[i] for i in leaves]
    areas = []
    for p in parts:
        tri = p.vertices[p.faces]
        areas.append(np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1) / 2)
    total = float(sum(a.sum() for a in areas)) or 1.0
    pts, owner, tris = [], [], []
    for i, p, area in zip(leaves, parts, areas, strict=True):
        v = p.vertices[:: max(1, len(p.vertices) // _VERTICES_PER_PART)]
        tris.append(np.full(len(v), -1))
        n = int(max(16, budget * float(area.sum()) / total))
        if not geo.is_box[i]:
            n = min(n, _FACE_POINTS_PER_MESH)
        if len(area) and area.sum() > 0:
            t = rng.choice(len(area), size=n, p=area / area.sum())
            r = rng.random((n, 2))
            flip = r.sum(axis=1) > 1
            r[flip] = 1 - r[flip]
            tri = p.vertices[p.faces[t]]
            v = np.concatenate([v, tri[:, 0] + r[:, :1] * (tri[:, 1] - tri[:, 0]) + r[:, 1:] * (tri[:, 2] - tri[:, 0])])
            tris.append(t)
        pts.append(v)
        owner.append(np.full(len(v), i))
    return np.concatenate(pts), np.concatenate(owner), np.concatenate(tris)


def _curved_triangles(geo, i: int) -> np.ndarray:
    """Per triangle of part ``i``: does it lie on a curved stretch (a
    neighbour across an edge bends away by a little, as facets of a curve
    do)? Only there may the mesh stand off the true surface by the
    tessellation error; flat faces, meeting at creases, are exact."""
    cache = geo._base.__dict__.setdefault("_curved", {})
    if i not in cache:
        p = geo._base.scene.parts[i]
        v, f = np.asarray(p.vertices, dtype=float), np.asarray(p.faces, dtype=np.int64)
        n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        half = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        owner = np.tile(np.arange(len(f)), 3)
        key = np.sort(half, axis=1)
        order = np.lexsort((key[:, 1], key[:, 0]))
        key, owner = key[order], owner[order]
        twin = np.flatnonzero(np.all(key[:-1] == key[1:], axis=1))
        a, b = owner[twin], owner[twin + 1]
        cos = np.einsum("ij,ij->i", n[a], n[b])
        bent = (cos < 1 - 1e-9) & (cos > _CREASE_COS)  # a smooth bend, not a crease (a rim, a box edge)
        curved = np.zeros(len(f), dtype=bool)
        curved[a[bent]] = True
        curved[b[bent]] = True
        cache[i] = curved
    return cache[i]


_CREASE_COS = math.cos(math.radians(30.0))  # neighbours meeting at more than this form an edge of the solid


def _nearest_triangle(geo, j: int, point: np.ndarray) -> int:
    import coal

    res = coal.DistanceResult()
    coal.distance(coal.Sphere(1e-12), coal.Transform3s(np.eye(3), np.asarray(point, dtype=float)), geo._bvh(j),
                  geo._transform(j), coal.DistanceRequest(), res)  # fmt: skip
    return int(res.b2)


def _mirror_deviation(geo, dist, nearest, owner, tris, points, tol: float) -> np.ndarray:
    """Mirror distance less what tessellation can explain at each point: the
    nearest surface's error where that surface is curved, and the sample's
    own where it was taken inside a curved triangle. Flat faces allow nothing,
    so a 0.6 mm pickguard on a flat top is never hidden by the round sides'
    tessellation. Only points that could exceed ``tol`` are examined."""
    out, dev, best = dist.copy(), geo.deviation, -np.inf
    for w in np.argsort(-dist):
        if dist[w] <= max(best, tol):
            break  # the raw distance bounds the net one: nothing further can exceed tol or the worst found
        allow = 0.0
        j, i = int(nearest[w]), int(owner[w])
        if (
            j >= 0
            and dev[j] > 0
            and not geo.is_box[j]
            and _curved_triangles(geo, j)[_nearest_triangle(geo, j, points[w])]
        ):
            allow += dev[j]
        if tris[w] >= 0 and dev[i] > 0 and _curved_triangles(geo, i)[int(tris[w])]:
            allow += dev[i]
        out[w] = max(float(dist[w]) - allow, 0.0)
        best = max(best, out[w])
    return out


def check_symmetric(ctx: Context) -> Verdict:
    """The matched set against its mirror image: the largest distance from a
    point of the mirrored surfaces to the nearest original surface (a
    one-sided Hausdorff distance, which for a mirror equals the two-sided one)."""
    c, geo = ctx.constraint, ctx.geo
    k = _AXES.index(c.plane)
    nodes = ctx.nodes(c.part)
    boxes = np.stack([ctx.box(n.leaves) for n in nodes])
    leaves = sorted({i for n in nodes for i in n.leaves})
    tol = ctx.tol + 2 * ctx.deviation(leaves)
    if c.about is not None:
        about = float(c.about)
    else:
        # The set's centre, unless one misplaced part drags it: then the
        # plane through a part's own centre that pairs up the most parts.
        centre = (boxes[:, 0, k].min() + boxes[:, 1, k].max()) / 2
        vols = [abs(geo.volumes[list(n.leaves)].sum()) for n in nodes]
        tols = np.full(len(nodes), tol)
        candidates = [centre] + [float(boxes[i, :, k].mean()) for i in np.argsort(vols)[::-1][:5]]
        scores = [(int((_mirror_errors(boxes, k, a)[1] > tols).sum()), i) for i, a in enumerate(candidates)]
        about = candidates[min(scores)[1]]
    plane = f"{c.plane} = {_plain(about, ctx.tol)}"
    expected = f"mirror distance <= {ctx.f(tol)}"
    if c.about is None and len(leaves) == 1 and geo.is_box[leaves[0]]:
        return ctx.verdict(True, f"{c.part} is one box, symmetric about its own centre ({plane}): this check "
                           "cannot fail.", note="Give about= or select several parts to compare.",
                           measured=0.0, expected=expected, parts=[n.path for n in nodes])  # fmt: skip
    points, owner, tris = _surface_samples(geo, leaves)
    points[:, k] = 2 * about - points[:, k]
    dist, nearest = geo.surface_distance(points, leaves)
    dist = _mirror_deviation(geo, dist, nearest, owner, tris, points, ctx.tol)
    tol = ctx.tol  # the deviation is net of tessellation: tol bounds it exactly
    expected = f"mirror deviation <= {ctx.f(tol)}"
    w = int(np.argmax(dist))
    err = float(dist[w])
    if err <= tol:
        return ctx.verdict(True, f"{c.part} is symmetric across {plane} (mirror distance {ctx.f(err)}).",
                           measured=err, expected=expected, parts=[n.path for n in nodes])  # fmt: skip

    # name leaf parts: "pedestal", not the whole desk, when a container was selected
    def named(i: int) -> str:
        return ctx.path(i)

    culprit = named(int(owner[w]))
    nearest_path = named(int(nearest[w])) if nearest[w] >= 0 else None
    bad = list(dict.fromkeys(named(int(i)) for i in owner[np.argsort(-dist)][: int((dist > tol).sum())]))
    mirrored_at = ", ".join(_plain(v, ctx.tol) for v in points[w])
    partner = f"; the nearest surface there is {nearest_path}'s" if nearest_path not in (None, culprit) else ""
    others = [p for p in bad if p != culprit]
    also = f"; also unmatched: {listing(others, 4)}" if others else ""
    whole = "the asset" if c.part in (".", geo.index.label) else c.part
    return ctx.verdict(
        False,
        f"{culprit} has no mirror image across {plane}: mirrored, its surface lies up to {ctx.f(err)} from any "
        f"surface of {whole} (at ({mirrored_at})){partner}{also}.",
        measured=err, expected=expected, parts=[culprit] + others,
        hint=_mirror_hint(ctx, culprit, others, k, about, whole == "the asset"),
    )  # fmt: skip


def _mirror_hint(ctx: Context, culprit: str, others: list[str], k: int, about: float, whole: bool) -> Hint:
    """A mirrored partner for one unmatched part, named so the same selector
    matches it and only where it overlaps nothing; for an asymmetry spread
    over several parts (or the whole asset), the list of them and no edit:
    which side is right is a design choice, and no part is ever deleted."""
    c = ctx.constraint
    if whole or others:
        return Hint(
            f"Parts without a mirror partner across {c.plane} = {_plain(about, ctx.tol)}: "
            f"{listing([culprit] + others, 6)} ({NO_SAFE_FIX}: which side is right is a design choice). "
            "Mirror the right ones with scale_shape(part, -1 along the plane's axis, center=a point on the "
            "plane), or move them so each has a partner."
        )
    head, _, name = culprit.rpartition("/")
    partner = f"{name}_mirrored"
    siblings = {p.rsplit("/", 1)[-1] for p in ctx.geo.index.node_paths if p.rpartition("/")[0] == head}
    while partner in siblings:
        partner += "_"
    path = f"{head}/{partner}" if head else partner
    if not match_path(c.part, path):
        return Hint(
            f"If {culprit} is right, it needs a mirrored partner, but a new part {path!r} would not match "
            f"the selector {c.part!r} ({NO_SAFE_FIX}): select both sides (e.g. a glob) or move it onto the "
            "plane."
        )
    scale, centre = [1, 1, 1], [0.0, 0.0, 0.0]
    scale[k], centre[k] = -1, float(about)
    clash = _mirror_overlap(ctx, culprit, k, about)
    if clash is not None:
        return Hint(
            f"If {culprit} is right, its mirror image would overlap {clash[0]} ({clash[1]:.0%} of the part; "
            f"{NO_SAFE_FIX}): move {clash[0]} or {culprit} first."
        )
    target = moves.reach(head) if head else "scene"
    code = (
        f"{target}.attach_part({partner!r}, scale_shape({moves.reach(culprit)}, {tuple(scale)}, "
        f"center={tuple(centre)}))"
    )
    return with_fix(
        f"If {culprit} is right, give it a mirrored partner {path!r} (the selector matches it and it "
        "overlaps nothing; a one-sided part such as a backrest needs no such check)",
        code,
    )


def _mirror_overlap(ctx: Context, culprit: str, k: int, about: float) -> tuple[str, float] | None:
    """The part the mirrored ``culprit`` would overlap most (and by what share of it), or None."""
    geo = ctx.geo
    mine = ctx.leaves(culprit)
    m = np.eye(4)[:3]
    m[k, k], m[k, 3] = -1.0, 2 * about
    vol = float(sum(abs(geo.volumes[i]) for i in mine)) or 1.0
    box = geo.union_bounds(mine)
    box[:, k] = np.sort(2 * about - box[:, k])
    worst = None
    for j in range(geo.n):
        if not geo.valid[j] or (np.minimum(box[1], geo.bounds[j, 1]) - np.maximum(box[0], geo.bounds[j, 0]) <= 0).any():
            continue
        share = sum(float((geo.manifold(i).transform(m) ^ geo.manifold(j)).volume()) for i in mine) / vol
        if share > 1e-3 and (worst is None or share > worst[1]):
            worst = (ctx.path(j), share)
    return worst


def _plain(x: float, tol: float) -> str:
    """A coordinate rounded to the tolerance, without float noise: 1.4e-17 is 0."""
    digits = max(0, min(8, math.ceil(-math.log10(max(tol, 1e-12)))))
    return f"{round(float(x), digits) + 0.0:g}"
