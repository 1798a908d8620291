"""Pairwise kinds: contact, supported_by, the six directions, aligned, inside,
no_overlap.

Quantifiers: every match of ``a`` is checked; ``b`` stands for the union of
all its matches (a container for the union of its leaves). So
``contact(a='table/leg_*', b='table/top')`` asks every leg to touch the top.
"""

from __future__ import annotations

import numpy as np

from adsl.checks import moves
from adsl.checks.constraint_fields import anchor_fractions
from adsl.checks.context import DEEP_OVERLAP, Context, listing
from adsl.checks.hints import (
    NO_SAFE_FIX,
    Hint,
    anchors_for,
    drop_hint,
    fmt_volume,
    gap_hint,
    name_of,
    place_hint,
    with_fix,
)
from adsl.checks.verdicts import Verdict

__all__ = [
    "DIRECTIONS",
    "check_aligned",
    "check_contact",
    "check_direction",
    "check_inside",
    "check_no_overlap",
    "check_supported_by",
]  # fmt: skip

# kind -> (axis index, True if a lies on the positive side of b)
DIRECTIONS = {
    "above": (2, True), "below": (2, False),
    "right_of": (0, True), "left_of": (0, False),
    "behind": (1, True), "in_front_of": (1, False),
}  # fmt: skip
_AXES = "xyz"


def _first_failure(ctx: Context, failures: list[tuple[float, str, str, list[str]]], total: int,
                   expected: str, passed_msg: str, parts: list[str], ok_measured: float = 0.0) -> Verdict:  # fmt: skip
    """One verdict from per-match failures ``(measured, message, hint, parts)``."""
    if not failures:
        return ctx.verdict(True, passed_msg, measured=ok_measured, expected=expected, parts=parts)
    failures.sort(key=lambda f: -abs(f[0]))
    measured, message, hint, fparts = failures[0]
    # one fix for every failing match (the verdict names them all), when each has one
    fixes = [getattr(f[2], "fix", None) for f in failures]
    fix = "; ".join(dict.fromkeys(fixes)) if all(fixes) else None
    if len(failures) > 1:
        others = [f[3][0] for f in failures[1:]]
        message += f" ({len(failures)} of {total} fail; also {listing(others, 4)})"
    return ctx.verdict(False, message + ".", measured=measured, expected=expected,
                       parts=fparts + [p for f in failures[1:] for p in f[3]], hint=hint, fix=fix)  # fmt: skip


def check_contact(ctx: Context) -> Verdict:
    c, geo = ctx.constraint, ctx.geo
    a_nodes, b_leaves = ctx.nodes(c.a), ctx.leaves(c.b)
    failures = []
    for node in a_nodes:
        dist, pair = geo.group_distance(node.leaves, b_leaves)
        if pair is None:
            failures.append((0.0, f"{node.path} is part of {c.b}", "Name two different parts.", [node.path]))
            continue
        t = geo.contact_tol(pair[0], pair[1], ctx.tol)
        vol, depth, worst = geo.group_overlap(node.leaves, b_leaves)
        near = ctx.path(pair[1])
        a_box = ctx.box(node.leaves)
        if vol > 0 and depth > t:
            other = ctx.path(worst[1])
            plan, _ = moves.penetration_plan(geo, ctx.tol, (node.path, list(node.leaves)), (other, [worst[1]]),
                                             movable_b=False)  # fmt: skip
            failures.append((depth, f"{node.path} penetrates {other} by {ctx.f(depth)} "
                             f"(overlap volume {fmt_volume(vol)})",
                             plan.prefixed(f"If the overlap is intended (a part set into another), give this "
                                           f"constraint tol >= {depth:.4g}. Otherwise: "),
                             [node.path, other]))  # fmt: skip
        elif dist > t and vol <= 0:
            msg, hint = gap_hint(node.path, near, a_box, geo.bounds[pair[1]], ctx.tol, dist, geo.closing_move(*pair))
            closing = geo.closing_move(*pair)
            n = float(np.linalg.norm(closing))
            t = moves.advance(geo, list(node.leaves), b_leaves, closing / n, 2 * dist + ctx.tol, ctx.tol) if n else None
            if t is not None:
                hint = _close_gap(ctx, node, near, b_leaves, closing / n * t)
            failures.append((dist, msg, hint, [node.path, near]))
    expected = f"gap <= {ctx.f(ctx.tol)} and depth <= {ctx.f(ctx.tol)}"
    return _first_failure(ctx, failures, len(a_nodes), expected,
                          f"{listing([n.path for n in a_nodes])} touch{'es' if len(a_nodes) == 1 else ''} {c.b}.",
                          [n.path for n in a_nodes] + [c.b])  # fmt: skip


def _close_gap(ctx: Context, node, near: str, b_leaves, offset: np.ndarray) -> str:
    """Move the part onto ``near`` by ``offset``; but a part that stands on the
    floor or touches another part would come off it, so stretch it instead,
    keeping its other end where it is (a short leg grows up to the top)."""
    geo = ctx.geo
    box = ctx.box(node.leaves)
    k = int(np.argmax(np.abs(offset)))
    held = abs(box[0, 2]) <= ctx.tol and offset[2] > ctx.tol
    held |= any(j not in b_leaves for j in moves._touching(geo, list(node.leaves), ctx.tol))
    ext = float(box[1, k] - box[0, k])
    if held and ext > 0 and np.abs(np.delete(offset, k)).max(initial=0.0) <= ctx.tol:
        scale = [1.0, 1.0, 1.0]
        scale[k] = (ext + abs(offset[k])) / ext
        centre = box.mean(axis=0)
        centre[k] = box[0, k] if offset[k] > 0 else box[1, k]  # the end that stays
        if 0.5 <= scale[k] <= 2.0:
            return with_fix(
                f"Lengthen it by {ctx.f(abs(offset[k]))} towards {near}, keeping its other end where "
                "it is (moving it would pull it off what holds it)",
                moves.scale_statement(node.path, scale, centre),
            )
        return Hint(
            f"It is {ctx.f(abs(offset[k]))} short of {near} but held where it is; closing that would take "
            f"{scale[k]:.3g} times its length ({NO_SAFE_FIX}): a design choice."
        )
    return with_fix(
        f"Move it against {near} (exactly, along the nearest points; in a program "
        f"{drop_hint(node.path, near, k, bool(offset[k] > 0))} follows sloped and curved surfaces)",
        moves.Move(node.path, tuple(offset)).code(ctx.geo.scene),
    )


def check_supported_by(ctx: Context) -> Verdict:
    """``a`` rests on the surface of ``b`` under it: slid along -axis, its
    surface meets ``b``'s at once (exact first contact on the meshes, as
    ``drop_onto`` finds it), and the two do not interpenetrate. A drawer on
    the floor of its bay and a key in its pocket rest on the bay's and the
    pocket's floor, however high the rest of the support reaches."""
    c, geo = ctx.constraint, ctx.geo
    k, s = _AXES.index(c.axis[1]), (1.0 if c.axis[0] == "+" else -1.0)
    perp = [i for i in range(3) if i != k]
    a_nodes, b_leaves = ctx.nodes(c.a), ctx.leaves(c.b)
    up = "above" if s > 0 else "below"
    down = np.zeros(3)
    down[k] = -s
    failures, surfaces, rested = [], [], 0
    b_all = np.asarray(b_leaves, dtype=np.int64)
    for node in a_nodes:
        a_box = ctx.box(node.leaves)
        bs = b_all[b_all != node.leaves[0]] if len(node.leaves) == 1 else b_all[~np.isin(b_all, node.leaves)]
        if not len(bs):
            failures.append((0.0, f"{node.path}: {c.b} has no other part to rest on",
                             "Name a supporting part.", [node.path]))  # fmt: skip
            continue
        bb = geo.bounds[bs]
        foot = np.ones(len(bs), dtype=bool)
        for p in perp:
            foot &= np.minimum(a_box[1, p], bb[:, 1, p]) - np.maximum(a_box[0, p], bb[:, 0, p]) > 0
        t = ctx.tol + ctx.deviation(node.leaves) + float(geo.deviation[bs].max(initial=0.0))
        under = bs[foot]
        # Only supports reaching a's height range can touch it or be sunk into (not the shelves below)
        ub = geo.bounds[under]
        band = under[(ub[:, 0, k] <= a_box[1, k] + t) & (ub[:, 1, k] >= a_box[0, k] - t)]
        vol, depth, worst = _overlap(geo, node.leaves, band)
        if vol > 0 and depth > t:
            other = ctx.path(worst[1])
            failures.append((-depth, f"{node.path} sinks {ctx.f(depth)} into {other} (they interpenetrate: "
                             f"overlap volume {fmt_volume(vol)})",
                             _lift_out(ctx, node, other, worst[1], k, s), [node.path, other]))  # fmt: skip
            continue
        if len(band) and _rests_within(geo, node.leaves, band, down, t, vol):
            rested += 1
            if len(surfaces) < 3:  # the message names a few
                j = _touched(geo, node.leaves, band, down * t)
                surfaces.append(f"{ctx.path(j)} at {c.axis[1]} = {ctx.f(a_box[0 if s > 0 else 1, k])}")
            continue
        gap = _first_contact(geo, node.leaves, under, down) if len(under) else None
        if gap is not None and gap <= t:
            j = _touched(geo, node.leaves, under, down * max(gap, 0.0))
            surfaces.append(f"{ctx.path(j)} at {c.axis[1]} = {ctx.f(a_box[0 if s > 0 else 1, k])}")
            continue
        if gap is None:
            failures.append(_not_over(ctx, node, c, bs, k, s))
            continue
        j = _touched(geo, node.leaves, under, down * gap)
        other = ctx.path(j)
        drop = drop_hint(node.path, other, k, s < 0)
        hint = with_fix(f"Rest it on {other}'s surface (exactly {ctx.f(gap)} along {'-' if s > 0 else '+'}"
                        f"{c.axis[1]}; in a program, {drop})",
                        moves.Move(node.path, tuple(down * gap)).code(ctx.geo.scene))  # fmt: skip
        failures.append((gap, f"{node.path} hovers {ctx.f(gap)} {up} the surface of {other} "
                         f"{'under' if s > 0 else 'over'} it", hint,
                         [node.path, other]))  # fmt: skip
    more = f" ... and {rested - len(surfaces)} more" if rested > len(surfaces) else ""
    where = f" ({'on' if s > 0 else 'from'} {', '.join(surfaces)}{more})" if surfaces else ""
    return _first_failure(ctx, failures, len(a_nodes),
                          f"first contact along -{c.axis} within {ctx.f(ctx.tol)}, no interpenetration",
                          f"{listing([n.path for n in a_nodes])} {_rests(len(a_nodes), s)} {c.b}{where}.",
                          [n.path for n in a_nodes] + [c.b])  # fmt: skip


def _rests(n: int, s: float) -> str:
    verb = "rest" if s > 0 else "hang"
    return (verb + ("s" if n == 1 else "")) + (" on" if s > 0 else " from")


def _overlap(geo, movers, targets) -> tuple[float, float, tuple[int, int] | None]:
    """``(volume, depth, worst pair)`` of the movers' interpenetration with a few targets (pairwise,
    each pair cached; cheaper than a broad phase for the one or two supports at a part's height)."""
    total, depth, worst, worst_vol = 0.0, 0.0, None, 0.0
    for i in movers:
        for j in targets:
            vol, dep, _ = geo.overlap_box(int(i), int(j))
            total += vol
            depth = max(depth, dep)
            if vol > worst_vol:
                worst, worst_vol = (int(i), int(j)), vol
    return total, depth, worst


def _rests_within(geo, movers, targets, down: np.ndarray, t: float, volume: float) -> bool:
    """Moved ``t`` along ``down``, do the movers sink into the targets? Then
    they meet at once along it: the definition of resting, decided with one
    intersection per pair. Sliding along a wall adds no volume; a face, an
    edge or even a sphere's point on a surface adds some (``t³`` scale)."""
    if t <= 0:
        return False
    movers = [int(i) for i in movers]
    if geo.is_box[movers].all() and geo.is_box[np.asarray(targets, dtype=np.int64)].all():
        gap = _box_first_contact(geo, movers, [int(j) for j in targets], down)
        return gap is not None and gap <= t
    return moves.overlap_after(geo, list(movers), [int(j) for j in targets], down * t) - volume > 1e-3 * t**3


def _first_contact(geo, movers, targets, direction: np.ndarray) -> float | None:
    """Exact distance the parts ``movers`` travel along ``direction`` (an
    axis) before their surface meets that of ``targets`` (None: never): in
    closed form when all are axis-aligned boxes, else on the meshes."""
    from adsl.contact import parts_contact_distance

    movers, targets = [int(i) for i in movers], [int(j) for j in targets]
    if not targets:
        return None
    if geo.is_box[movers].all() and geo.is_box[targets].all():
        return _box_first_contact(geo, movers, targets, np.asarray(direction, dtype=float))
    return parts_contact_distance(_body(geo, movers), _body(geo, targets), direction)


def _box_first_contact(geo, movers, targets, d: np.ndarray) -> float | None:
    """First contact of boxes sliding along the axis ``d``: over the pairs
    whose footprints across it overlap with positive area, the smallest gap
    ahead (negative when they already overlap along it)."""
    k = int(np.argmax(np.abs(d)))
    sign = 1.0 if d[k] > 0 else -1.0
    perp = [i for i in range(3) if i != k]
    if len(movers) == 1 and len(targets) == 1:  # the common case (a book on its shelf), without numpy overhead
        (alo, ahi), (blo, bhi) = geo.bounds[movers[0]].tolist(), geo.bounds[targets[0]].tolist()
        if any(min(ahi[p], bhi[p]) - max(alo[p], blo[p]) <= 0 for p in perp):
            return None
        if sign > 0:
            return blo[k] - ahi[k] if bhi[k] > alo[k] else None
        return alo[k] - bhi[k] if blo[k] < ahi[k] else None
    a, b = geo.bounds[movers][:, None], geo.bounds[targets][None, :]
    foot = np.ones((len(movers), len(targets)), dtype=bool)
    for p in perp:
        foot &= np.minimum(a[..., 1, p], b[..., 1, p]) - np.maximum(a[..., 0, p], b[..., 0, p]) > 0
    lead = a[..., 1, k] if sign > 0 else -a[..., 0, k]  # the mover's leading face
    face = b[..., 0, k] if sign > 0 else -b[..., 1, k]  # the target's face toward it
    trail = b[..., 1, k] if sign > 0 else -b[..., 0, k]  # targets wholly behind the mover never meet it
    back = a[..., 0, k] if sign > 0 else -a[..., 1, k]
    ahead = foot & (trail > back)
    return float((face - lead)[ahead].min()) if ahead.any() else None


def _body(geo, ids: list[int]):
    """The contact body of parts ``ids``, cached on the rest-pose geometry
    (supports are measured against many parts: the books on one shelf)."""
    from adsl.contact import contact_body

    parts = [geo.scene.parts[i] for i in ids]
    if geo._base is not geo:
        return contact_body(parts)
    cache = geo.__dict__.setdefault("_contact_bodies", {})
    key = tuple(ids)
    if key not in cache:
        cache[key] = contact_body(parts)
    return cache[key]


def _touched(geo, movers, targets, offset: np.ndarray) -> int:
    """Which of ``targets`` the movers touch once shifted by ``offset`` (the nearest)."""
    if len(targets) == 1:
        return int(targets[0])
    mover_ids = np.asarray(list(movers), dtype=np.int64)
    return min((moves.group_distance_after(geo, mover_ids, np.asarray([int(j)]), offset), int(j))
               for j in targets)[1]  # fmt: skip


def _not_over(ctx: Context, node, c, bs, k: int, s: float):
    """Nothing of ``b`` lies under ``a``: say where ``b`` is instead (above it: a hanging claim)."""
    geo = ctx.geo
    mine, theirs = anchors_for(k, s > 0)
    centre = (f"centre it over the support: align_anchors({name_of(node.path)}, {name_of(c.b)}, "
              f"anchor='{mine}', target_anchor='{theirs}') ({NO_SAFE_FIX}: moving it sideways is a design "
              "choice).")  # fmt: skip
    back = np.zeros(3)
    back[k] = s
    if _first_contact(geo, node.leaves, bs, back) is not None:
        flipped = ("-" if s > 0 else "+") + c.axis[1]
        return (0.0, f"{node.path} is not on {c.b}: {c.b} is {'above' if s > 0 else 'below'} it, not under it "
                f"along {c.axis}", f"If {node.path} hangs from {c.b}, claim supported_by with axis "
                f"'{flipped}'; otherwise {centre}", [node.path, c.b])  # fmt: skip
    toward = ("-" if s > 0 else "+") + c.axis[1]
    return (0.0, f"{node.path} is not over {c.b}: moving it along {toward} never meets {c.b}'s surface",
            centre[0].upper() + centre[1:], [node.path, c.b])  # fmt: skip


def _lift_out(ctx: Context, node, other: str, j: int, k: int, s: float) -> Hint:
    """A part sunk into its support rises, exactly, until it only touches it."""
    up = np.zeros(3)
    up[k] = s
    t = moves.clear_overlap(ctx.geo, list(node.leaves), [j], up, ctx.tol)
    if t is None:
        return Hint(
            f"No straight move along {'+' if s > 0 else '-'}{_AXES[k]} lifts {node.path} out of {other} "
            f"({NO_SAFE_FIX}): reshape one of them where they meet."
        )
    verb = "Lift" if s > 0 else "Lower"  # a part claimed to hang from b leaves it downwards
    return with_fix(
        f"{verb} it out of {other} by exactly {ctx.f(t)} (in a program, "
        f"{drop_hint(node.path, other, k, s < 0)} rests it on the real surface)",
        moves.Move(node.path, tuple(up * t)).code(ctx.geo.scene),
    )


def _move_in(ctx: Context, node, b: str, a_box: np.ndarray, b_box: np.ndarray) -> Hint:
    """The smallest move that brings ``a``'s box inside ``b``'s on every axis, when it fits."""
    size, room = a_box[1] - a_box[0], b_box[1] - b_box[0]
    if (size > room + ctx.tol).any():
        k = int(np.argmax(size - room))
        return Hint(
            f"{node.path} is {ctx.f(float(size[k]))} along {_AXES[k]}, larger than {b} "
            f"({ctx.f(float(room[k]))}), so no move puts it inside ({NO_SAFE_FIX}): resize one of them."
        )
    shift = np.maximum(0.0, b_box[0] - a_box[0]) - np.maximum(0.0, a_box[1] - b_box[1])
    return with_fix(
        f"Move it in by {tuple(round(float(v), 6) + 0.0 for v in shift)}",
        moves.Move(node.path, tuple(shift)).code(ctx.geo.scene),
    )


def check_direction(ctx: Context) -> Verdict:
    c = ctx.constraint
    k, positive = DIRECTIONS[c.kind]
    word = c.kind.replace("_", " ")
    a_nodes = ctx.nodes(c.a)
    b_leaves = ctx.leaves(c.b)
    b_box = ctx.box(b_leaves)
    lo = -ctx.tol if c.gap_min is None else c.gap_min - ctx.tol
    hi = None if c.gap_max is None else c.gap_max + ctx.tol
    expected = f"gap >= {ctx.f(c.gap_min or 0.0)}" + ("" if c.gap_max is None else f" and <= {ctx.f(c.gap_max)}")
    failures, gaps = [], []
    for node in a_nodes:
        a_box = ctx.box(node.leaves)
        gap = float(a_box[0, k] - b_box[1, k]) if positive else float(b_box[0, k] - a_box[1, k])
        if gap < lo:  # the boxes say no; the solids may still lie on that side (a neck on a curved body)
            gap = _solid_gap(ctx, node.leaves, b_leaves, k, positive, gap)
        gaps.append(gap)
        if gap >= lo and (hi is None or gap <= hi):
            continue
        want = c.gap_min if gap < lo and c.gap_min else (c.gap_max if hi is not None and gap > hi else 0.0)
        if gap < lo:
            msg = _wrong_side(ctx, node, c.b, b_leaves, a_box, b_box, k, positive, gap) if gap < 0 \
                else f"{node.path} is only {ctx.f(gap)} {word} {c.b}"  # fmt: skip
        else:
            msg = f"{node.path} is {ctx.f(gap)} {word} {c.b}, more than gap_max {ctx.f(c.gap_max)}"
        offset = np.zeros(3)
        offset[k] = (want - gap) * (1.0 if positive else -1.0)
        hint = with_fix(
            f"Use {place_hint(node.path, c.b, k, positive, want)}, or in place",
            moves.Move(node.path, tuple(offset)).code(ctx.geo.scene),
        )
        failures.append((gap, msg, hint, [node.path]))
    return _first_failure(ctx, failures, len(a_nodes), expected,
                          f"{listing([n.path for n in a_nodes])} {'is' if len(a_nodes) == 1 else 'are'} {word} {c.b}"
                          f" (gap {ctx.f(min(gaps))}).",
                          [n.path for n in a_nodes] + [c.b], ok_measured=round(min(gaps), 9))  # fmt: skip


def _solid_gap(ctx: Context, a_leaves, b_leaves, k: int, positive: bool, box_gap: float) -> float:
    """The gap along the axis between the solids where their boxes overlap
    along it: ``a`` lies on the claimed side when, slid toward ``b``, it
    meets ``b``'s surface (at that distance) and, slid away, it never does,
    and they do not interpenetrate. Otherwise the box gap stands."""
    geo = ctx.geo
    near = [j for j in b_leaves if j not in set(a_leaves)]
    vol, depth, _ = geo.group_overlap(a_leaves, near)
    if not near or (vol > 0 and depth > ctx.tol + ctx.deviation(list(a_leaves) + near)):
        return box_gap
    toward = np.zeros(3)
    toward[k] = -1.0 if positive else 1.0
    if _first_contact(geo, a_leaves, near, -toward) is not None:
        return box_gap  # part of b lies beyond a on the claimed side
    meet = _first_contact(geo, a_leaves, near, toward)
    return box_gap if meet is None else max(float(meet), 0.0)


_OPPOSITE = {"above": "below", "below": "above", "left_of": "right of", "right_of": "left of",
             "in_front_of": "behind", "behind": "in front of"}  # fmt: skip


def _wrong_side(ctx: Context, node, b: str, b_leaves, a_box, b_box, k: int, positive: bool, gap: float) -> str:
    """Why a directional relation fails, without calling a separation an
    overlap: wholly on the other side, side by side (their ranges along the
    axis overlap but the parts are apart), or truly interpenetrating."""
    c = ctx.constraint
    word = c.kind.replace("_", " ")
    # how far a lies on the wrong side: its far face beyond b's near face
    beyond = float(b_box[0, k] - a_box[1, k]) if positive else float(a_box[0, k] - b_box[1, k])
    if beyond >= -ctx.tol:
        return (
            f"{node.path} is {_OPPOSITE[c.kind]} {b}, not {word} it: {ctx.f(max(beyond, 0.0))} apart along {_AXES[k]}"
        )
    shared = float(min(a_box[1, k], b_box[1, k]) - max(a_box[0, k], b_box[0, k]))
    vol, depth, _ = ctx.geo.group_overlap(node.leaves, b_leaves)
    if vol > 0 and depth > ctx.tol:  # a sliver below tol is contact, not interpenetration
        return (
            f"{node.path} is not {word} {b}: they interpenetrate by {ctx.f(depth)} (overlap volume "
            f"{fmt_volume(vol)}); "
            f"their {_AXES[k]} ranges share {ctx.f(shared)}"
        )
    dist = ctx.geo.group_distance(node.leaves, b_leaves)[0]
    apart = "they touch side by side" if dist <= ctx.tol else f"they are {ctx.f(dist)} apart, side by side"
    return (
        f"{node.path} is not {word} {b}: their {_AXES[k]} ranges share {ctx.f(shared)} and {apart}, "
        f"not one {word} the other"
    )


def check_aligned(ctx: Context) -> Verdict:
    c = ctx.constraint
    fa = np.array(anchor_fractions(c.anchor))
    target = c.target_anchor or c.anchor
    fb = np.array(anchor_fractions(target))
    axes = sorted({_AXES.index(a) for a in c.axes})
    b_box = ctx.box(ctx.leaves(c.b))
    pb = b_box[0] + (b_box[1] - b_box[0]) * fb
    failures = []
    for node in ctx.nodes(c.a):
        a_box = ctx.box(node.leaves)
        pa = a_box[0] + (a_box[1] - a_box[0]) * fa
        diff = pa - pb
        err = max(abs(diff[k]) for k in axes)
        if err <= ctx.tol:
            continue
        bad = ", ".join(f"{_AXES[k]} by {ctx.f(diff[k])}" for k in axes if abs(diff[k]) > ctx.tol)
        offset = tuple(0.0 if k in axes else round(float(diff[k]), 6) for k in range(3))
        shift = tuple(-float(diff[k]) if k in axes else 0.0 for k in range(3))
        hint = with_fix(f"align_anchors({name_of(node.path)}, {name_of(c.b)}, anchor='{c.anchor}', "
                        f"target_anchor='{target}', offset={offset}) fixes {'/'.join(c.axes)} "
                        "and keeps the other axes; in place", moves.Move(node.path, shift).code(ctx.geo.scene))  # fmt: skip
        failures.append((err, f"{node.path}'s {c.anchor} is off {c.b}'s {target}: {bad}", hint, [node.path]))
    nodes = ctx.nodes(c.a)
    return _first_failure(ctx, failures, len(nodes), f"|difference| <= {ctx.f(ctx.tol)} on {'/'.join(c.axes)}",
                          f"{listing([n.path for n in nodes])} aligned with {c.b} on {'/'.join(c.axes)}.",
                          [n.path for n in nodes] + [c.b])  # fmt: skip


def check_inside(ctx: Context) -> Verdict:
    """``a`` within the region ``b`` encloses: its convex hull (the bay a
    drawer sits in, the shelf's box, a shade's open cone), measured as the
    largest distance of ``a``'s vertices outside the hull's planes (exact for
    a polyhedron in a convex region). ``mode: "box"`` keeps the box test."""
    c = ctx.constraint
    b_leaves = ctx.leaves(c.b)
    b_box = ctx.box(b_leaves)
    failures = []
    nodes = ctx.nodes(c.a)
    region = "box" if c.mode == "box" else "hull"
    if all(set(n.leaves) <= set(b_leaves) for n in nodes):
        return ctx.verdict(True, f"{listing([n.path for n in nodes])} {'is' if len(nodes) == 1 else 'are'} part of "
                           f"{c.b}, so inside its {region}: this check cannot fail.",
                           note="Name the part that should hold them as b (a cavity, a shelf).",
                           measured=0.0, expected=f"protrusion <= {ctx.f(ctx.tol)}",
                           parts=[n.path for n in nodes])  # fmt: skip
    planes = None if c.mode == "box" else _hull_planes(ctx.geo, b_leaves)
    for node in nodes:
        a_box = ctx.box(node.leaves)
        out = np.concatenate([b_box[0] - a_box[0], a_box[1] - b_box[1]])  # -x -y -z +x +y +z
        k = int(np.argmax(out))
        move = [0.0, 0.0, 0.0]
        if out[k] > ctx.tol or planes is None:
            worst, side = float(out[k]), ("-" if k < 3 else "+") + _AXES[k % 3]
            move[k % 3] = round(float(out[k] if k < 3 else -out[k]), 6)
        else:  # within the box: how far outside the hull
            pts = np.concatenate([_vertices(ctx.geo, i) for i in node.leaves])
            dist = pts @ planes[:, :3].T - planes[:, 3]
            w = np.unravel_index(int(np.argmax(dist)), dist.shape)
            worst = float(dist[w])
            normal = planes[w[1], :3]
            side = f"near ({', '.join(ctx.f(x) for x in pts[w[0]])})"
            move = [round(float(-x * worst), 6) for x in normal]
        if worst <= ctx.tol + ctx.deviation(list(node.leaves) + list(b_leaves)):
            continue
        where = f"on {side}" if side[0] in "+-" else side
        if side[0] in "+-":
            hint = _move_in(ctx, node, c.b, a_box, b_box)
        else:  # outside the hull: along the plane's normal, if that brings every point in
            moved = pts + np.asarray(move)
            inside = (moved @ planes[:, :3].T - planes[:, 3]).max() <= ctx.tol
            hint = (
                with_fix(
                    f"Move it in along the surface normal by {ctx.f(worst)}",
                    moves.Move(node.path, tuple(move)).code(ctx.geo.scene),
                )
                if inside
                else Hint(
                    f"No straight move brings {node.path} inside {c.b}'s {region} ({NO_SAFE_FIX}): make it "
                    "smaller, or claim contact if it sits on b's outer surface."
                )
            )
        failures.append((worst, f"{node.path} sticks out of {c.b}'s {region} by {ctx.f(worst)} {where}",
                         hint, [node.path]))  # fmt: skip
    return _first_failure(ctx, failures, len(nodes), f"protrusion from b's {region} <= {ctx.f(ctx.tol)}",
                          f"{listing([n.path for n in nodes])} inside {c.b} ({region}).",
                          [n.path for n in nodes] + [c.b])  # fmt: skip


def _vertices(geo, i: int) -> np.ndarray:
    return np.asarray(geo.scene.parts[i].vertices, dtype=float)


def _hull_planes(geo, leaves) -> np.ndarray:
    """``(k, 4)`` outward unit normals and offsets ``n . p = d`` of the convex hull of the parts."""
    from manifold3d import Manifold

    pts = np.concatenate([_vertices(geo, i) for i in leaves])
    mesh = Manifold.hull_points(pts).to_mesh()
    v = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    f = np.asarray(mesh.tri_verts, dtype=np.int64)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    length = np.linalg.norm(n, axis=1)
    keep = length > 1e-15
    n = n[keep] / length[keep, None]
    d = np.einsum("ij,ij->i", n, v[f[keep, 0]])
    return np.column_stack([n, d])


def check_no_overlap(ctx: Context) -> Verdict:
    c, geo = ctx.constraint, ctx.geo
    limit = c.max_volume if c.max_volume is not None else ctx.tol**3 * 1000.0
    a_nodes, b_nodes = ctx.nodes(c.a), ctx.nodes(c.b)
    of_a = {i: n.path for n in a_nodes for i in n.leaves}
    of_b = {i: n.path for n in b_nodes for i in n.leaves}
    totals: dict[tuple[str, str], list] = {}
    for i, j in geo.near_pairs(of_a, of_b):
        for x, y in ((i, j), (j, i)):
            na, nb = of_a.get(x), of_b.get(y)
            if na is None or nb is None or na == nb or nb.startswith(na + "/") or na.startswith(nb + "/"):
                continue
            key = (na, nb) if na < nb else (nb, na)
            if key in totals and (x, y) in totals[key][2]:
                continue
            vol, depth, inter = geo.overlap_box(x, y)
            entry = totals.setdefault(key, [0.0, 0.0, set(), None])
            entry[2].update({(x, y), (y, x)})
            if vol > 0:
                entry[0] += vol
                if depth >= entry[1]:
                    entry[1], entry[3] = depth, (x, y, inter)
    failures = []
    node_volume = {n.path: float(np.abs(geo.volumes[list(n.leaves)]).sum()) for n in a_nodes + b_nodes}
    for (na, nb), (vol, depth, _, worst) in totals.items():
        # With the default limit, small parts still fail when a tenth of the
        # smaller one is buried (tol^3 * 1000 can exceed a small part's volume).
        smaller = min(node_volume[na], node_volume[nb])
        if vol <= limit and (c.max_volume is not None or vol <= DEEP_OVERLAP * smaller):
            continue
        x, y, inter = worst
        if abs(geo.volumes[x]) > abs(geo.volumes[y]):
            x, y = y, x  # suggest moving the smaller part
        pa, pb = ctx.path(x), ctx.path(y)
        plan, _ = moves.penetration_plan(geo, ctx.tol, (pa, [x]), (pb, [y]))
        failures.append((vol, f"{na} and {nb} interpenetrate: volume {fmt_volume(vol)}, depth {ctx.f(depth)}",
                         plan, [na, nb]))  # fmt: skip
    expected = f"overlap volume <= {fmt_volume(limit)} per pair" + (
        "" if c.max_volume is not None else " and <= 10% of the smaller part"
    )
    return _first_failure(ctx, failures, max(1, len(totals)), expected,
                          f"no interpenetration among {c.a} / {c.b}.", [])  # fmt: skip
