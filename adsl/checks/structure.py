"""Kinds about sets of parts and the asset as a whole: exists, count, size,
evenly_spaced, varies, connected, grounded, stable (symmetric is in
:mod:`adsl.checks.symmetry`)."""

from __future__ import annotations

import math

import numpy as np

from adsl.checks import moves
from adsl.checks.context import MAX_LISTED, Context, listing
from adsl.checks.hints import NO_SAFE_FIX, Hint, name_of, with_fix
from adsl.checks.verdicts import Verdict
from adsl.scene import DEFAULT_DENSITY
from adsl.select import SelectorError

__all__ = [
    "check_connected",
    "check_count",
    "check_evenly_spaced",
    "check_varies",
    "check_exists",
    "check_grounded",
    "check_size",
    "check_stable",
    "floating_verdict",
]  # fmt: skip
_AXES = "xyz"


def check_exists(ctx: Context) -> Verdict:
    nodes = ctx.nodes(ctx.constraint.part, solid=False)  # raises SelectorError (-> failed verdict) when empty
    return ctx.verdict(True, f"{ctx.constraint.part} matches {listing([n.path for n in nodes])}.",
                       measured=len(nodes), expected=">= 1", parts=[n.path for n in nodes])  # fmt: skip


def check_count(ctx: Context) -> Verdict:
    c = ctx.constraint
    try:
        nodes = ctx.nodes(c.part, solid=False)
        closest: list[str] = []
    except SelectorError as exc:
        nodes, closest = [], exc.closest
    n = len(nodes)
    lo, hi = (c.n, c.n) if c.n is not None else (c.min, c.max)
    expected = str(c.n) if c.n is not None else f"in [{lo if lo is not None else 0}, {hi if hi is not None else 'inf'}]"
    ok = (lo is None or n >= lo) and (hi is None or n <= hi)
    found = listing([x.path for x in nodes]) if nodes else "none"
    if ok:
        return ctx.verdict(True, f"{c.part} matches {n} part{'s' if n != 1 else ''}.", measured=n,
                           expected=expected, parts=[x.path for x in nodes])  # fmt: skip
    if not nodes and closest:  # most often a misspelt selector, not missing parts
        hint = (f"No part path matches {c.part!r}; fix the selector (closest existing paths: "
                f"{', '.join(closest)}) or, if the parts are really missing, add {lo}.")  # fmt: skip
    elif lo is not None and n < lo:
        want = lo - n
        hint = (f"Add {want} more (e.g. copy one and place it with align_anchors / distribute_along_axis"
                f"{'; closest existing paths: ' + ', '.join(closest) if closest else ''}).")  # fmt: skip
    else:
        hint = f"Remove {n - hi} of them, or narrow the selector."
    return ctx.verdict(False, f"{c.part} matches {n} part{'s' if n != 1 else ''} ({found}), expected {expected}.",
                       measured=n, expected=expected, parts=[x.path for x in nodes], hint=hint)  # fmt: skip


def check_size(ctx: Context) -> Verdict:
    c = ctx.constraint
    k = _AXES.index(c.axis)
    nodes = ctx.nodes(c.part)
    expected = " and ".join(s for s in (f">= {c.min}" if c.min is not None else "",
                                          f"<= {c.max}" if c.max is not None else "") if s)  # fmt: skip
    worst, bad = None, []
    for node in nodes:
        box = ctx.box(node.leaves)
        ext = float(box[1, k] - box[0, k])
        target = c.min if c.min is not None and ext < c.min - ctx.tol else (
            c.max if c.max is not None and ext > c.max + ctx.tol else None)  # fmt: skip
        if target is None:
            continue
        bad.append(node.path)
        if worst is None or abs(ext - target) > abs(worst[0] - worst[1]):
            worst = (ext, target, node.path)
    if worst is None:
        exts = [float(ctx.box(n.leaves)[1, k] - ctx.box(n.leaves)[0, k]) for n in nodes]
        if len(nodes) == 1:
            return ctx.verdict(True, f"{nodes[0].path} is {ctx.f(exts[0])} along {c.axis}, in range.",
                               measured=exts[0], expected=expected, parts=[nodes[0].path])  # fmt: skip
        return ctx.verdict(True, f"{listing([n.path for n in nodes])}: {ctx.f(min(exts))} to {ctx.f(max(exts))} "
                           f"along {c.axis}, each in range.", measured=[min(exts), max(exts)],
                           expected=expected, parts=[n.path for n in nodes])  # fmt: skip
    ext, target, path = worst
    return ctx.verdict(False, f"{path} is {ctx.f(ext)} along {c.axis}, expected {expected}"
                       + (f" ({len(bad)} of the {len(nodes)} matched parts are out of range)" if len(bad) > 1 else "")
                       + ".", measured=ext, expected=expected, parts=bad,
                       hint=_size_hint(ctx, nodes, bad, k, ext, target, path))  # fmt: skip


MAX_RESCALE = 4.0  # a per-part scale factor beyond this (or below its inverse) is not a resize
SMALL_RESCALE = (2 / 3, 1.5)  # the factors a hint applies by itself; beyond them the size is a design choice


def _size_hint(ctx: Context, nodes, bad: list[str], k: int, ext: float, target: float, path: str) -> str:
    """The scale_shape fix for the worst part. When the selector matched many
    parts that all miss, measuring the whole asset as one node ('.') is the
    likelier intent, and a per-part factor would be absurd advice."""
    c = ctx.constraint
    factor = target / ext if ext > 0 else math.inf
    sane = 1 / MAX_RESCALE <= factor <= MAX_RESCALE
    if len(nodes) > 1 and len(bad) > 1:
        box = ctx.box([i for n in nodes for i in n.leaves])
        span = float(box[1, k] - box[0, k])
        fits = (c.min is None or span >= c.min - ctx.tol) and (c.max is None or span <= c.max + ctx.tol)
        root = ctx.geo.index.label
        whole = "part '.'" + (f" (or {root!r})" if root else "")
        matched = f"{c.part!r} matched {len(nodes)} parts, each measured on its own"
        if fits:
            return (f"{matched}; together they span {ctx.f(span)} along {c.axis}, in range. To check the asset "
                    f"as one node, write {whole}.")  # fmt: skip
        if not sane:
            return (f"{matched}, and {path} would need {factor:.3g} times its size. To size the whole asset "
                    f"(it spans {ctx.f(span)} along {c.axis}), write {whole}.")  # fmt: skip
    if not SMALL_RESCALE[0] <= factor <= SMALL_RESCALE[1]:
        why = (
            "more likely the selector names the wrong part than the part needs a resize"
            if not sane
            else "a change that large is a redesign"
        )
        return Hint(f"{path} would need {factor:.3g} times its size along {c.axis}: {why} ({NO_SAFE_FIX}).")
    scale = [1.0, 1.0, 1.0]
    scale[k] = factor
    box = ctx.box(ctx.leaves(path))
    centre = box.mean(axis=0)
    centre[2] = box[0, 2]  # it keeps standing where it stands
    return with_fix(
        f"Resize it in place to {ctx.f(target)} (x{factor:.4g} along {c.axis}, its bottom kept), or "
        "build it with that size",
        moves.scale_statement(path, scale, centre),
    )


def check_evenly_spaced(ctx: Context) -> Verdict:
    c = ctx.constraint
    if c.around is not None:
        return _evenly_around(ctx)
    k = _AXES.index(c.axis)
    nodes = ctx.nodes(c.part)
    centres = sorted((float(ctx.box(n.leaves)[:, k].mean()), n.path) for n in nodes)
    # Parts sharing a position along the axis form one row; rows of a regular grid share it evenly.
    rows: list[list[tuple[float, str]]] = []
    same = min(ctx.tol, ctx.geo.tol)  # one position: a wide tol loosens the gaps, not what counts as coinciding
    for v, p in centres:
        if rows and v - rows[-1][0][0] <= same:
            rows[-1].append((v, p))
        else:
            rows.append([(v, p)])
    paths = [r[0][1] for r in rows]
    x = np.array([r[0][0] for r in rows])
    positions = _positions(ctx, c.axis, [(float(np.mean([v for v, _ in r])), [p for _, p in r]) for r in rows])
    expected = f"gap spread <= {ctx.f(ctx.tol)}, no two members at one position"
    counts = {len(r) for r in rows}
    if len(nodes) > 1 and (len(rows) < 2 or len(counts) > 1):
        shared = [r for r in rows if len(r) > 1]
        return ctx.verdict(False, f"{sum(len(r) for r in shared)} of {len(nodes)} members share a position along "
                           f"{c.axis}: {positions}.", measured=float(len(nodes) - len(rows)), expected=expected,
                           parts=[p for r in shared for _, p in r],
                           hint=f"Spread them out: distribute_along_axis([{', '.join(name_of(p) for _, p in centres)}"
                                f"], axis='+{c.axis}', spacing=<gap>) gives each its own position ({NO_SAFE_FIX}: the "
                                "spacing is a design choice).")  # fmt: skip
    if len(rows) < 3:
        return ctx.verdict(True, f"{len(rows)} position(s) along {c.axis} ({positions}): spacing is trivially even.",
                           measured=0.0, expected=expected, parts=[p for _, p in centres])  # fmt: skip
    gaps = np.diff(x)
    spread = float(gaps.max() - gaps.min())
    if spread <= ctx.tol:
        return ctx.verdict(True, f"{len(x)} parts evenly spaced {ctx.f(gaps.mean())} along {c.axis} ({positions}).",
                           measured=spread, expected=expected, parts=paths)  # fmt: skip
    ideal = x[0] + np.arange(len(x)) * (x[-1] - x[0]) / (len(x) - 1)
    off = x - ideal
    w = int(np.argmax(np.abs(off)))
    # every part of a row moves with it (a grid's column), each off part to its even position
    fix = []
    for row, o in zip(rows, off, strict=True):
        if abs(o) > ctx.tol / 4:
            move = np.zeros(3)
            move[k] = -o
            fix += [moves.Move(p, tuple(move)).code(ctx.geo.scene) for _, p in row]
    names = ", ".join(name_of(p) for p in paths)
    return ctx.verdict(
        False,
        f"gaps along {c.axis} range from {ctx.f(gaps.min())} to {ctx.f(gaps.max())}; "
        f"{paths[w]} is {ctx.f(off[w])} off the even position ({positions}).",
        measured=spread, expected=expected, parts=paths,
        hint=f"Respace them evenly ({float(ideal[1] - ideal[0]):.6g} apart along {c.axis}, the ends kept; with "
             f"the layout operator, distribute_along_axis([{names}], axis='+{c.axis}', "
             f"spacing={float(ideal[1] - ideal[0]):.6g})): {'; '.join(fix)}",
        fix="; ".join(fix),
    )  # fmt: skip


def _positions(ctx: Context, what: str, items: list[tuple[float, list[str]]], unit: str = "") -> str:
    """``x: leg_0 -0.45, leg_1+leg_3 0.45``: each position with the members at it."""
    shown = [f"{'+'.join(paths[:3])}{'+...' if len(paths) > 3 else ''} {ctx.f(v) if not unit else f'{v:.1f}'}"
             f"{unit}" for v, paths in items[:MAX_LISTED]]  # fmt: skip
    more = f" ... and {len(items) - MAX_LISTED} more" if len(items) > MAX_LISTED else ""
    return f"{what} at " + ", ".join(shown) + more


def _evenly_around(ctx: Context) -> Verdict:
    """Angles of the members' volume centres about the axis split the full
    turn into equal gaps; the spread is measured as arc length at their mean
    radius, so ``tol`` stays a length."""
    c, geo = ctx.constraint, ctx.geo
    k = _AXES.index(c.around)
    nodes = ctx.nodes(c.part)
    cents = np.array([_centroid(geo, n.leaves) for n in nodes])
    centre = np.asarray(c.center, dtype=float) if c.center is not None else cents.mean(axis=0)
    u, v = [i for i in range(3) if i != k]
    rel = cents - centre
    radius = np.hypot(rel[:, u], rel[:, v])
    angles = np.degrees(np.arctan2(rel[:, v], rel[:, u])) % 360.0
    order = np.argsort(angles)
    paths = [nodes[i].path for i in order]
    listed = _positions(ctx, f"angles about {c.around}", [(float(angles[i]), [nodes[i].path]) for i in order], " deg")
    expected = f"arc gap spread <= {ctx.f(ctx.tol)}, no member on the axis, none coinciding"
    if len(nodes) < 2:
        return ctx.verdict(True, f"{len(nodes)} member: spacing around {c.around} is trivially even.",
                           measured=0.0, expected=expected, parts=paths)  # fmt: skip
    on_axis = [nodes[i].path for i in np.flatnonzero(radius <= ctx.tol)]
    if on_axis:
        return ctx.verdict(False, f"{listing(on_axis, 4)} lie{'s' if len(on_axis) == 1 else ''} on the axis "
                           f"{c.around} through ({', '.join(ctx.f(x) for x in centre)}): no angle to space.",
                           measured=0.0, expected=expected, parts=on_axis,
                           hint="Give center= the point the members turn about (the hub's centre).")  # fmt: skip
    a = angles[order]
    gaps = np.diff(np.append(a, a[0] + 360.0))
    r = float(radius.mean())
    arc = np.radians(gaps) * r
    spread = float(arc.max() - arc.min())
    if arc.min() <= ctx.tol:
        w = int(np.argmin(arc))
        return ctx.verdict(False, f"{paths[w]} and {paths[(w + 1) % len(paths)]} share an angle about "
                           f"{c.around} ({listed}).", measured=spread, expected=expected, parts=paths,
                           hint=f"Place them with radial_shapes([...], radius={r:.4g}, axis='+{c.around}') "
                                "so each gets its own angle.")  # fmt: skip
    if spread <= ctx.tol:
        return ctx.verdict(True, f"{len(nodes)} parts evenly spaced {360.0 / len(nodes):.1f} deg around "
                           f"{c.around} ({listed}).", measured=spread, expected=expected, parts=paths)  # fmt: skip
    sense = float(np.cross(np.eye(3)[u], np.eye(3)[v])[k])  # angles grow about +axis, or -axis for y
    turns = [(nodes[i].path, sense * (a[0] + m * 360.0 / len(nodes) - a[m])) for m, i in enumerate(order)]
    fix = "; ".join(
        f"scene.move_part({p!r}, axis='+{c.around}', angle={t:.6g}, "
        f"center={tuple(round(float(x), 6) + 0.0 for x in centre)})"
        for p, t in turns
        if abs(t) > 1e-6
    )
    return ctx.verdict(False, f"angular gaps about {c.around} range from {gaps.min():.1f} to {gaps.max():.1f} deg "
                       f"(arcs {ctx.f(arc.min())} to {ctx.f(arc.max())} at radius {ctx.f(r)}; {listed}).",
                       measured=spread, expected=expected, parts=paths,
                       hint=Hint(f"Respace them with radial_shapes([...], radius={r:.4g}, axis='+{c.around}'), "
                                 f"which puts {len(nodes)} members {360.0 / len(nodes):.4g} deg apart; in place, "
                                 f"{paths[0]} kept: {fix}", fix))  # fmt: skip


def _centroid(geo, leaves) -> np.ndarray:
    ids = list(leaves)
    w = np.abs(geo.volumes[ids])
    return (geo.centroids[ids] * w[:, None]).sum(axis=0) / w.sum() if w.sum() > 0 else geo.centroids[ids].mean(axis=0)


def check_varies(ctx: Context) -> Verdict:
    """The matched parts differ: the spread (max - min) of their sizes along
    ``axis``, or the largest RGB distance between their colours (each part's
    volume-weighted mean colour), is at least ``min``."""
    c, geo = ctx.constraint, ctx.geo
    nodes = ctx.nodes(c.part)
    paths = [n.path for n in nodes]
    what = f"sizes along {c.axis}" if c.axis else "colours"
    expected = f"spread of {what} >= {c.min:g}"
    if len(nodes) < 2:
        return ctx.verdict(
            False,
            f"{c.part} matches {len(nodes)} part: nothing to vary.",
            measured=0.0,
            expected=expected,
            parts=paths,
            hint="Select the set of parts that should differ.",
        )
    if c.axis:
        k = _AXES.index(c.axis)
        values = np.array([float(np.ptp(ctx.box(n.leaves)[:, k])) for n in nodes])
        spread = float(values.max() - values.min())
        lo, hi = int(values.argmin()), int(values.argmax())
        detail = f"{paths[lo]} {ctx.f(values[lo])} to {paths[hi]} {ctx.f(values[hi])}"
        shown = ctx.f(spread)
        fix = (
            f"Vary them: scale_shape each by a different factor along {c.axis} (e.g. heights from "
            f"{values.mean() * 0.8:.4g} to {values.mean() * 1.2:.4g}), keeping their bases where they are."
        )
    else:
        cols = []
        for n in nodes:
            ids = list(n.leaves)
            w = np.abs(geo.volumes[ids]) + 1e-300
            cols.append((np.array([geo.scene.parts[i].color for i in ids]) * w[:, None]).sum(axis=0) / w.sum())
        cols = np.array(cols)
        dist = np.linalg.norm(cols[:, None] - cols[None], axis=-1)
        lo, hi = np.unravel_index(int(np.argmax(dist)), dist.shape)
        spread = float(dist[lo, hi])
        detail = (
            f"most different: {paths[lo]} {_rgb(cols[lo])} and {paths[hi]} {_rgb(cols[hi])}"
            if spread > 0
            else f"all {_rgb(cols[0])}"
        )
        fix = "Give them different colours: set_link_color or color= per part (e.g. from a small palette)."
        shown = f"{spread:.3g}"
    if spread >= c.min:
        return ctx.verdict(True, f"{len(nodes)} parts' {what} spread {shown} ({detail}).", measured=spread,
                           expected=expected, parts=paths)  # fmt: skip
    return ctx.verdict(False, f"{len(nodes)} parts' {what} spread only {shown} ({detail}).", measured=spread,
                       expected=expected, parts=paths, hint=fix)  # fmt: skip


def _rgb(c) -> str:
    return "(" + ", ".join(f"{x:.2f}" for x in c) + ")"


def floating_verdict(ctx: Context, leaves: list[int], ground: bool) -> Verdict:
    """One verdict naming every group of parts that floats free of the rest."""
    geo = ctx.geo
    wanted = set(leaves)

    among = None if len(wanted) == geo.n else tuple(sorted(wanted))  # a subset must hold together by itself

    def pieces(floor):
        comps = [[i for i in comp if i in wanted] for comp in geo.components(ctx.tol, floor, among)]
        return [cp for cp in comps if cp]

    comps = pieces(0.0 if ground else None)
    if len(comps) <= 1:
        # Say so when only the floor joins them (two chairs): "touching" would overstate it.
        via_floor = ground and len(pieces(None)) > 1
        msg = ("all parts connect, through contact or the floor." if via_floor
               else "every part touches the rest (one connected piece).")  # fmt: skip
        return ctx.verdict(True, msg, measured=1, expected="1 component", parts=[])
    main, floating = comps[0], comps[1:]
    groups = "; ".join("[" + listing([ctx.path(i) for i in cp], 4) + "]" for cp in floating[:5])
    everything_floating = {i for cp in floating for i in cp}
    plans = [_floating_plan(ctx, comp, everything_floating, main, ground) for comp in floating[:5]]
    hint = plans[0]
    fixes = [p.fix for p in plans]
    distinct = list(dict.fromkeys(fixes))  # pieces in one floating container share its one move
    if len(distinct) > 1 and all(fixes) and len(floating) <= 5:  # one edit for every floating piece
        others = "; ".join(f for f in distinct if f != hint.fix)
        hint = Hint(f"{hint}; the other pieces likewise: {others}", "; ".join(distinct))
    elif len(distinct) > 1:
        hint = Hint(f"{hint} ({NO_SAFE_FIX} for all {len(floating)} pieces at once: fix them one by one)")
    return ctx.verdict(False, f"{len(floating)} group{'s' if len(floating) > 1 else ''} of parts float free of "
                       f"the main piece: {groups}.", measured=len(comps), expected="1 component",
                       parts=[ctx.path(i) for cp in floating for i in cp], hint=hint)  # fmt: skip


def _floating_plan(ctx: Context, comp: list[int], everything_floating: set[int], main: list[int], ground: bool) -> Hint:
    """The repair of one floating piece: one move of its outermost floating containers."""
    paths = list(dict.fromkeys(_mover(ctx, ctx.path(i), ctx.geo.bounds[i], everything_floating)[0] for i in comp))
    whole = len(paths) > 1 or paths[0] != ctx.path(comp[0])
    label = f"the whole group {' + '.join(paths)}" if whole else paths[0]
    movers = sorted({i for p in paths for i in ctx.leaves(p)})
    hint, move = moves.floating_plan(ctx.geo, ctx.tol, movers, paths[0], main, ground, label=label)
    if move is not None and len(paths) > 1:
        rest = "; ".join(moves.Move(p, move.offset).code(ctx.geo.scene) for p in paths[1:])
        hint = Hint(f"{hint}; {rest}", f"{hint.fix}; {rest}")
    return hint


def _mover(ctx: Context, path: str, box: np.ndarray, floating: set[int]) -> tuple[str, np.ndarray, bool]:
    """What to move: the outermost container of ``path`` that floats as a
    whole (one move fixes it all), else the part itself."""
    group = _floating_group(ctx, path, floating)
    return (group[0], ctx.box(group[1]), True) if group is not None else (path, box, False)


def _floating_group(ctx: Context, path: str, floating: set[int]) -> tuple[str, list[int]] | None:
    """The outermost container above ``path`` whose every part floats, or None."""
    segments, best = path.split("/"), None
    for k in range(len(segments) - 1, 0, -1):
        prefix = "/".join(segments[:k])
        try:
            ids = ctx.leaves(prefix)
        except SelectorError:
            break
        if not set(ids) <= floating:
            break
        best = (prefix, ids)
    return best


def check_connected(ctx: Context) -> Verdict:
    c = ctx.constraint
    return floating_verdict(ctx, ctx.leaves(c.part), c.ground)


def _target_leaves(ctx: Context, selector: str | None) -> list[int]:
    return ctx.leaves(selector) if selector else list(range(ctx.geo.n))


def check_grounded(ctx: Context) -> Verdict:
    """Each match of ``part`` (the whole asset when omitted) has its lowest point at ``z``."""
    c = ctx.constraint
    nodes = ctx.nodes(c.part) if c.part else [None]
    expected = f"lowest z = {c.z:g} +/- {ctx.f(ctx.tol)}"
    lows = []
    for node in nodes:
        leaves = node.leaves if node is not None else list(range(ctx.geo.n))
        lows.append((float(ctx.box(leaves)[0, 2]), node.path if node is not None else None))
    bad = [(z, path) for z, path in lows if abs(z - c.z) > ctx.tol]
    if not bad:
        what = c.part or "the asset"
        each = f" (each of {len(nodes)})" if len(nodes) > 1 else ""
        return ctx.verdict(True, f"{what}{each} rests on z = {c.z:g}.", measured=min(z for z, _ in lows),
                           expected=expected, parts=[p for _, p in lows if p])  # fmt: skip
    bad.sort(key=lambda b: -abs(b[0] - c.z))
    zmin, path = bad[0]
    dz = zmin - c.z
    where = "above" if dz > 0 else "below"
    what = path or "the asset"
    message = f"{what}'s lowest point is z = {ctx.f(zmin)}, {ctx.f(abs(dz))} {where} z = {c.z:g} (tol {ctx.f(ctx.tol)})"
    if len(nodes) > 1:
        others = [f"{p} by {ctx.f(z - c.z)}" for z, p in bad[1:]]
        message += (
            f"; {len(bad)} of the {len(nodes)} matches of {c.part!r} miss it"
            if len(bad) > 1
            else f"; the other {len(nodes) - 1} matches of {c.part!r} rest on it"
        )
        if others:
            message += f" (also {listing(others, 4)})"
    if path is None or (len(nodes) == 1 and len(bad) == 1 and path == (ctx.geo.index.label or ".")):
        hint = with_fix(
            f"Put it on the floor (in a program, place_on_axis(asset, {c.z:g}, axis='+z')); in place",
            moves.move_statement(".", (0, 0, -dz)),
        )
    elif len(nodes) > 1 and abs(dz) > 0.5 * float(np.ptp(ctx.box(_leaves_of(ctx, path))[:, 2])):
        hint = (
            f"{path} is {ctx.f(abs(dz))} {where} the floor, more than half its own height: it is likely not "
            f"meant to stand there, so narrow the selector {c.part!r} to the parts that should (e.g. the legs)."
        )
    elif len(nodes) > 1 and len(bad) < len(nodes):
        hint = (
            f"{name_of(path)} stops {ctx.f(abs(dz))} {where} where the others reach: make it "
            f"{'longer' if dz > 0 else 'shorter'} by {abs(dz):.4g} at its bottom (keep its top where it is, "
            "so it stays attached), or move what holds it."
        )
    else:
        hint = (
            f"Put it on the floor with place_on_axis({name_of(path)}, {c.z:g}, axis='+z') "
            f"or translate_shape({name_of(path)}, (0, 0, {-dz:.6g})), and move what it is attached to with it."
        )
    return ctx.verdict(False, message + ".", measured=zmin, expected=expected,
                       parts=[p for _, p in bad if p], hint=hint)  # fmt: skip


def _leaves_of(ctx: Context, path: str) -> list[int]:
    return ctx.leaves(path)


def _hull(points: np.ndarray) -> np.ndarray:
    """2D convex hull (counter-clockwise, monotone chain)."""
    pts = np.unique(np.round(points, 12), axis=0)
    if len(pts) <= 2:
        return pts
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _margin(hull: np.ndarray, p: np.ndarray) -> float:
    """Signed distance from ``p`` to the hull's boundary (positive inside)."""
    if len(hull) == 1:
        return -float(np.linalg.norm(p - hull[0]))

    def seg_dist(a, b):
        ab = b - a
        t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
        return float(np.linalg.norm(p - (a + t * ab)))

    edges = [(hull[i], hull[(i + 1) % len(hull)]) for i in range(len(hull))]
    dist = min(seg_dist(a, b) for a, b in edges)
    if len(hull) == 2:
        return -dist
    inside = all((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0 for a, b in edges)
    return dist if inside else -dist


def check_stable(ctx: Context) -> Verdict:
    c, geo = ctx.constraint, ctx.geo
    leaves = [i for i in _target_leaves(ctx, c.part) if geo.valid[i]]
    vols = np.abs(geo.volumes[leaves])
    if vols.sum() <= 0:
        return ctx.verdict(False, "no volume to weigh.", parts=[c.part] if c.part else [],
                           hint="Give the parts positive volume.")  # fmt: skip
    # Weigh each part by its density relative to water, the default, so an asset
    # without densities gets exactly the volume-weighted centre it always had.
    relative = np.array(
        [1.0 if d is None else d / DEFAULT_DENSITY for d in (geo.scene.parts[i].density for i in leaves)]
    )
    weights = vols * relative
    com = (geo.centroids[leaves] * weights[:, None]).sum(axis=0) / weights.sum()
    zmin = float(ctx.box(leaves)[0, 2])
    pts = []
    for i in leaves:
        v = geo.scene.parts[i].vertices
        t = ctx.tol + float(geo.deviation[i])
        pts.append(v[v[:, 2] <= zmin + t, :2])
    hull = _hull(np.concatenate(pts))
    margin = _margin(hull, com[:2])
    expected = f"margin >= {ctx.f(-ctx.tol)}"
    what = c.part or "the asset"
    if margin >= -ctx.tol:
        return ctx.verdict(True, f"{what}'s centre of mass is {ctx.f(margin)} inside its support polygon.",
                           measured=margin, expected=expected)  # fmt: skip
    return ctx.verdict(
        False,
        f"{what} would tip: its centre of mass (x={ctx.f(com[0])}, y={ctx.f(com[1])}) lies {ctx.f(-margin)} "
        f"outside the polygon of its ground contacts at z = {ctx.f(zmin)}.",
        measured=margin, expected=expected, parts=[c.part] if c.part else [],
        hint="Move the supports under the centre of mass (e.g. legs at the top's corners with "
             "align_anchors(leg, top, anchor='bottom_left_front', target_anchor='bottom_left_front')), "
             "widen the base with scale_shape, shift the heavy part back over the base, or build the base "
             "heavier: attach set_density(base_shape, 7850) (steel; it returns a copy).",
    )  # fmt: skip
