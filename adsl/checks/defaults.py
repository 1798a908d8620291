"""The default checks run on every execution without a plan.

Each yields verdicts with a ``severity``: errors fail the report, warnings do
not. The list follows CONSTRAINTS.md: not empty, no degenerate part, nothing
floats, no deep interpenetration (shallow ones warn), resting on z = 0
(warning), every joint well formed and attached, and each moving joint
swept through its range without running deep into the body (shallow
collisions warn) and still attached at both ends of its limit (warning).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from adsl.checks import budget, moves
from adsl.checks.constraint_fields import Severity
from adsl.checks.context import DEEP_OVERLAP, Context, listing
from adsl.checks.geometry import Geometry
from adsl.checks.hints import NO_SAFE_FIX, Hint, fmt_volume, name_of, names, unpenetrate_hint
from adsl.checks.joint_kinds import JointClearance
from adsl.checks.joints import attached_verdict, clearance_verdict
from adsl.checks.structure import floating_verdict
from adsl.checks.verdicts import Verdict

__all__ = ["DEEP_OVERLAP", "MAX_PAIR_VERDICTS", "default_verdicts"]

# A part this close to the floor (fraction of the asset's height) likely meant to reach it: a leg 1 cm short
# on a table, a tail wheel just clear. Farther up, a gap is visible and deliberate (landing-gear struts that
# hang 12 % of the model's height above the floor): no warning.
NEAR_FLOOR = 0.05
SHALLOW_OVERLAP = 0.05  # ... above this fraction (or tol^3 * 1000 in volume), a warning
EXACT_PLAN_TRIANGLES = 4000  # ... of pairs this small (larger ones get the box-based advice)
EXACT_PLANS = 3  # deep pairs whose hint is searched on the solids (each costs a few hundred booleans)
MAX_PAIR_VERDICTS = 20  # deep-overlap pairs reported one by one; the rest in one verdict
MOTION_SAMPLES = 5  # poses per joint in the default clearance sweep: both limits and three between


@dataclass(frozen=True)
class _Default:
    """Stands in for a constraint so default verdicts share the plumbing."""

    kind: str
    id: str
    severity: Severity = "error"
    tol: float | None = None


def _ctx(geo: Geometry, kind: str, id: str, severity: Severity = "error") -> Context:
    return Context.of(geo, _Default(kind, f"default:{id}", severity))


def default_verdicts(geo: Geometry) -> list[Verdict]:
    with budget.limit():  # one time budget for the pairwise tests of the whole report
        return _default_verdicts(geo)


def _default_verdicts(geo: Geometry) -> list[Verdict]:
    out = [_not_empty(geo)]
    if geo.scene.is_empty:
        return out

    def run(kind: str, id: str, check, *args):
        return _guarded(geo, kind, id, check, *args)

    out.append(run("degenerate", "degenerate", _degenerate, geo))
    # first: under a budget, interpenetration matters most (and primes contacts)
    overlaps = run("not_overlapping", "overlaps", _overlaps, geo)
    out.append(
        run(
            "connected",
            "connected",
            lambda: _within_budget(
                geo, floating_verdict(_ctx(geo, "connected", "connected"), list(range(geo.n)), ground=True)
            ),
        )
    )
    out.extend(overlaps if isinstance(overlaps, list) else [overlaps])
    out.append(run("on_floor", "on_floor", _on_floor, geo))
    out.append(run("near_floor", "near_floor", _near_floor, geo))
    for j in geo.scene.joints:
        form = run("joint", f"joint:{j.name}", _joint_form, geo, j)
        out.append(form)
        if (units := run("joint_units", f"units:{j.name}", _degrees_for_radians, geo, j)) is not None:
            out.append(units)  # listed only when it fires
        attached = run(
            "attached",
            f"attached:{j.name}",
            lambda j=j: attached_verdict(_ctx(geo, "attached", f"attached:{j.name}"), j),
        )
        out.append(attached)
        # A limit in degrees would make every pose below, and its advice, wrong too.
        if form.passed and units is None and j.joint_type != "fixed":
            out.append(run("joint_clearance", f"clearance:{j.name}", _motion_clearance, geo, j))
            if attached.passed:
                out.append(
                    run(
                        "attached",
                        f"detaches:{j.name}",
                        lambda j=j: attached_verdict(
                            _ctx(geo, "attached", f"detaches:{j.name}", "warning"), j, "limits"
                        ),
                    )
                )
    return out


def _guarded(geo: Geometry, kind: str, id: str, check, *args):
    """``check(*args)``, or a failed error verdict naming the check when it raises: a
    check that cannot decide must not leave the report without it (or without a report)."""
    try:
        return check(*args)
    except MemoryError:
        raise  # the worker answers "out of memory" and is replaced
    except Exception as exc:
        return _ctx(geo, kind, id).verdict(
            False,
            f"the {kind} check could not be computed on this scene ({type(exc).__name__}: {exc}).",
            hint="Look for parts of extreme size or position (e.g. a scale of 1e300) and bring them to "
            "the asset's scale; then re-run.",
        )


def _motion_clearance(geo: Geometry, j) -> Verdict:
    """Moving the joint through its range drives its link into the rest: the
    rest pose alone would never show it. An error when the collision buries
    more than DEEP_OVERLAP of a part (as at rest), else a warning, since the
    agent may have chosen a range that grazes on purpose."""
    sweep = JointClearance(kind="joint_clearance", name=j.name, samples=MOTION_SAMPLES,
                           severity="warning", id=f"default:clearance:{j.name}")  # fmt: skip
    return clearance_verdict(Context.of(geo, sweep), j, deep=DEEP_OVERLAP)


def _not_empty(geo: Geometry) -> Verdict:
    ctx = _ctx(geo, "not_empty", "not_empty")
    if geo.scene.is_empty:
        emptied = geo.scene.emptied
        why = f" ({listing(list(emptied), 4)}: boolean results that removed everything)" if emptied else ""
        return ctx.verdict(False, f"the asset is empty: no part has any geometry{why}.", measured=0,
                           expected=">= 1 part", hint="Attach at least one shape to the root asset.")  # fmt: skip
    return ctx.verdict(True, f"{geo.n} parts.", measured=geo.n, expected=">= 1 part")


def _degenerate(geo: Geometry) -> Verdict:
    ctx = _ctx(geo, "degenerate", "degenerate")
    eps = ctx.tol**3
    bad = [(path, "an empty boolean result: it removed everything") for path in geo.scene.emptied]
    for i, p in enumerate(geo.scene.parts):
        if not len(p.faces):
            bad.append((p.path, "no triangles"))
        elif not np.isfinite(p.vertices).all() or not np.isfinite(p.bounds).all():
            bad.append((p.path, "non-finite vertices"))
        elif (opened := geo.open_edges(i)) > 0:
            bad.append((p.path, f"not a closed surface: {opened} open or unpaired edges"))
        elif geo.volumes[i] < -eps:
            bad.append((p.path, f"inverted (volume {fmt_volume(geo.volumes[i])})"))
        elif geo.volumes[i] <= eps:
            ext = p.bounds[1] - p.bounds[0]
            bad.append((p.path, f"zero volume (extent {', '.join(ctx.f(e) for e in ext)})"))
    if not bad:
        return ctx.verdict(True, "every part is a finite solid with volume.", expected=f"volume > {fmt_volume(eps)}")
    return ctx.verdict(
        False, f"{len(bad)} degenerate part{'s' if len(bad) > 1 else ''}: "
        + "; ".join(f"{p} ({why})" for p, why in bad[:8]) + ".",
        measured=len(bad), expected=f"volume > {fmt_volume(eps)}", parts=[p for p, _ in bad],
        hint="Give every size a positive, finite value (no zero extents, NaN or inf), and do not "
             "subtract a shape from itself; an intersection needs operands that overlap, and a "
             "difference must leave something of its first operand; an imported mesh must be closed "
             "(watertight).",
    )  # fmt: skip


def _overlaps(geo: Geometry) -> list[Verdict]:
    ctx = _ctx(geo, "no_overlap", "overlap")
    floor = ctx.tol**3 * 1000.0
    deep, shallow = [], []
    pairs, _ = budget.ranked_overlap_pairs(geo, geo.near_pair_array(range(geo.n)), min_volume=floor,
                                           min_fraction=SHALLOW_OVERLAP)  # fmt: skip
    limit, untested = budget.current(), pairs[:0]
    tris = np.array([len(p.faces) for p in geo.scene.parts], dtype=np.int64)
    for k, (i, j) in enumerate(budget.rows(pairs)):
        if limit.spent:
            untested = pairs[k:]
            break
        tick = time.perf_counter()
        vol, depth, inter = geo.overlap_box(i, j)
        limit.record(int(tris[i] + tris[j]), time.perf_counter() - tick)
        if vol <= 0.0:
            continue
        if abs(geo.volumes[i]) > abs(geo.volumes[j]):
            i, j = j, i  # the smaller part first: hints suggest moving it
        smaller = abs(geo.volumes[i])
        frac = vol / smaller if smaller > 0 else math.inf
        if frac > DEEP_OVERLAP:
            deep.append((i, j, vol, depth, frac, inter))
        elif vol > floor or frac > SHALLOW_OVERLAP:  # below both: numerical contact, not worth a word
            shallow.append((i, j, vol, depth, frac, inter))
    out = []
    deep.sort(key=lambda d: -d[4])  # the worst first
    for rank, (i, j, vol, depth, frac, inter) in enumerate(deep[:MAX_PAIR_VERDICTS]):
        a, b = geo.scene.parts[i].path, geo.scene.parts[j].path
        whole = " (one lies inside the other)" if frac > 0.999 else ""
        out.append(_ctx(geo, "no_overlap", "overlap:" + "|".join(sorted((a, b)))).verdict(
            False, f"{a} and {b} interpenetrate: {frac:.0%} of the smaller part{whole}, volume "
                   f"{fmt_volume(vol)}, depth {ctx.f(depth)}.",
            measured=vol, expected=f"<= {DEEP_OVERLAP:.0%} of the smaller part", parts=[a, b],
            hint=_deep_overlap_hint(geo, i, j, inter, exact=rank < EXACT_PLANS and frac <= 0.999),
        ))  # fmt: skip
    if len(deep) > MAX_PAIR_VERDICTS:
        rest = deep[MAX_PAIR_VERDICTS:]
        pairs = [f"{geo.scene.parts[i].path} / {geo.scene.parts[j].path}" for i, j, *_ in rest]
        out.append(_ctx(geo, "no_overlap", "overlap:more").verdict(
            False, f"{len(rest)} more deeply interpenetrating pairs: {listing(pairs, 5)}.",
            measured=len(rest), expected=f"<= {DEEP_OVERLAP:.0%} of the smaller part",
            parts=[geo.scene.parts[k].path for d in rest for k in d[:2]],
            hint="Fix the pairs above first; these follow the same pattern.",
        ))  # fmt: skip
    if len(untested):
        out.append(_cut_off(geo, limit, untested, int(tris[untested].sum())))
    elif not deep:
        out.append(ctx.verdict(True, "no two parts interpenetrate deeply.",
                               expected=f"<= {DEEP_OVERLAP:.0%} of the smaller part"))  # fmt: skip
    if shallow:
        w = _ctx(geo, "no_overlap", "overlap:shallow", "warning")
        pairs = [f"{geo.scene.parts[i].path} / {geo.scene.parts[j].path} ({frac:.1%}, depth {ctx.f(d)})"
                 for i, j, _, d, frac, _ in shallow]  # fmt: skip
        i, j, _, _, _, inter = max(shallow, key=lambda s: s[2])
        a, b = geo.scene.parts[i].path, geo.scene.parts[j].path
        out.append(w.verdict(False, f"{len(shallow)} shallow overlap{'s' if len(shallow) > 1 else ''}: "
                             f"{listing(pairs, 5)}.", measured=max(s[2] for s in shallow),
                             expected=f"<= {fmt_volume(floor)} and <= {SHALLOW_OVERLAP:.0%} of the smaller part",
                             parts=[geo.scene.parts[k].path for s in shallow for k in s[:2]],
                             hint=_shallow_hint(geo, i, j, inter, exact=True)))  # fmt: skip
    return out


def _within_budget(geo: Geometry, verdict: Verdict) -> Verdict:
    """A connectivity pass that rests on untested contacts becomes a warning."""
    assumed = budget.current().assumed
    if not assumed or not verdict.passed:
        return verdict
    return _ctx(geo, "connected", "connected", "warning").verdict(
        False, f"too many touching parts to check in {budget.current().seconds:g} s: {assumed} pairs were taken "
               "as touching because their boxes meet, so a part may still float.", measured=assumed,
        expected="every contact tested", hint="Union parts that form one solid (boolean_union), or use fewer parts "
                                             f"({NO_SAFE_FIX}: nothing was measured to fix).",
    )  # fmt: skip


def _cut_off(geo: Geometry, limit: budget.Budget, untested: np.ndarray, triangles: int) -> Verdict:
    """The pairs the budget left untested: a warning, never a pass."""
    paths = [p.path for p in geo.scene.parts]
    worst = [f"{paths[i]} / {paths[j]}" for i, j in untested[:5].tolist()]
    return _ctx(geo, "no_overlap", "overlap:budget", "warning").verdict(
        False, budget.cut_off_message(limit, len(untested), triangles, worst), measured=len(untested),
        expected="every overlapping pair tested", parts=[paths[k] for k in untested[:5].ravel().tolist()],
        hint="Parts that all overlap one another are usually one solid: boolean_union them, or space them "
             "apart; fewer, coarser parts also check faster.",
    )  # fmt: skip


def _same_link_union(a: str, b: str) -> str:
    return (
        f"If {name_of(a)} and {name_of(b)} belong together (a boss in an arm, a bar through a pole), "
        f"make them one solid: boolean_union({name_of(a)}, {name_of(b)})."
    )


def _apart(geo: Geometry, i: int, j: int, inter, exact: bool) -> str:
    """The exact move that separates them (searched on the solids), or the box-based advice."""
    a, b = geo.scene.parts[i].path, geo.scene.parts[j].path
    parts = geo.scene.parts
    small = len(parts[i].faces) + len(parts[j].faces) <= EXACT_PLAN_TRIANGLES
    if exact and small and not budget.current().spent:
        return moves.penetration_plan(geo, geo.tol, (a, [i]), (b, [j]))[0]
    return unpenetrate_hint(a, b, geo.bounds[i], geo.bounds[j], inter)


def _shallow_hint(geo: Geometry, i: int, j: int, inter, exact: bool = False) -> str:
    """Pull them apart; for two parts of one rigid link, first offer the union."""
    a, b = geo.scene.parts[i].path, geo.scene.parts[j].path
    apart = _apart(geo, i, j, inter, exact)
    if geo.scene.parts[i].link == geo.scene.parts[j].link:
        return apart.prefixed(_same_link_union(a, b) + " Otherwise: ")
    return apart


def _deep_overlap_hint(geo: Geometry, i: int, j: int, inter, exact: bool = False) -> str:
    """Pull them apart, or union them; unless a joint lies between them: a
    union across a joint is impossible, and a part running inside another
    along the joint axis (a piston in its column) needs a bore instead."""
    scene = geo.scene
    a, b = scene.parts[i].path, scene.parts[j].path
    if scene.parts[i].link == scene.parts[j].link:
        return _apart(geo, i, j, inter, exact).prefixed(_same_link_union(a, b) + " Otherwise: ")
    joint = _joint_between(scene, scene.parts[i].link, scene.parts[j].link)
    moving = f" (joint {joint.name!r} moves one against the other)" if joint else ""
    links = f"They are on different links{moving}, so they cannot be unioned into one solid"
    nested, axis = False, None
    if joint is not None and joint.joint_type != "fixed":
        axis = scene.link_frames(None)[joint.parent][:3, :3] @ joint.axis
        k = int(np.argmax(np.abs(axis)))
        inner, outer = (i, j) if abs(geo.volumes[i]) <= abs(geo.volumes[j]) else (j, i)
        bi, bo, t = geo.bounds[inner], geo.bounds[outer], geo.tol
        nested = abs(axis[k]) > 1 - 1e-6 and all(
            bi[0, m] >= bo[0, m] - t and bi[1, m] <= bo[1, m] + t for m in range(3) if m != k
        )
    # a part nested along the joint axis may only back out along it (a hub off its nose), never sideways
    # out of its bore (a piston out of its column)
    apart = _link_apart(geo, i, j, exact, along=axis if nested else None)
    if apart is None and not nested:
        apart = _apart(geo, i, j, inter, exact)
    if apart is not None:
        return Hint(f"{links}. {apart}", apart.fix)
    ni, no = names(scene.parts[inner].path, scene.parts[outer].path)
    return Hint(
        f"{links}. {ni} runs inside {no} along the joint axis ({NO_SAFE_FIX}: a design choice): hollow "
        f"{no} so {ni} slides or turns in a bore: {no} = boolean_difference({no}, <a copy of {ni}>) (the "
        "same size keeps their surfaces in contact)."
    )


def _link_apart(geo: Geometry, i: int, j: int, exact: bool, along: np.ndarray | None = None) -> Hint | None:
    """For parts on two links: the move of the whole jointed link (a
    propeller with its hub and blades, its joint along) that clears them."""
    if not exact or budget.current().spent:
        return None
    scene = geo.scene
    paths = {link.name: link.path for link in scene.links}
    options = []
    for x, y in ((i, j), (j, i)):
        link_path = paths.get(scene.parts[x].link, "")
        if not link_path:
            continue
        movers = [k for k, p in enumerate(scene.parts) if p.link == scene.parts[x].link]
        if sum(len(scene.parts[k].faces) for k in movers) + len(scene.parts[y].faces) > 4 * EXACT_PLAN_TRIANGLES:
            continue
        hint, move = moves.penetration_plan(geo, geo.tol, (link_path, movers), (scene.parts[y].path, [y]),
                                            movable_b=False)  # fmt: skip
        if move is not None and (along is None or np.linalg.norm(np.cross(move.offset, along)) <= 1e-9):
            options.append((float(np.linalg.norm(move.offset)), hint))
    return min(options, key=lambda o: o[0])[1] if options else None


def _joint_between(scene, a: str, b: str):
    """The joint nearest ``a`` or ``b`` on the chain of links between them."""
    by_child = {j.child: j for j in scene.joints}

    def chain(link: str) -> list:
        out = []
        while link in by_child and len(out) <= len(by_child):
            out.append(by_child[link])
            link = by_child[link].parent
        return out

    ca, cb = chain(a), chain(b)
    shared = {j.name for j in ca} & {j.name for j in cb}
    between = [j for j in ca + cb if j.name not in shared]
    return between[0] if between else None


def _on_floor(geo: Geometry) -> Verdict:
    ctx = _ctx(geo, "grounded", "grounded", "warning")
    zmin = float(geo.bounds[:, 0, 2].min())
    expected = f"lowest z = 0 +/- {ctx.f(ctx.tol)}"
    if abs(zmin) <= ctx.tol:
        return ctx.verdict(True, "the asset rests on z = 0.", measured=zmin, expected=expected)
    return ctx.verdict(False, f"the asset's lowest point is z = {ctx.f(zmin)}, not 0.", measured=zmin,
                       expected=expected,
                       hint=f"Stand it on the floor: {moves.move_statement('.', (0, 0, -zmin))} (in a program, "
                            "place_on_axis(asset, 0.0, axis='+z')). A wall-mounted or hanging object may stay where "
                            "it is: this is only a warning.",
                       fix=moves.move_statement(".", (0, 0, -zmin)))  # fmt: skip


def _near_floor(geo: Geometry) -> Verdict:
    """A part that almost reaches the floor while others stand on it: the
    short leg, the hanging tail wheel. It is held by the rest (so nothing
    floats) and the asset's lowest point is at 0 (so the asset is grounded),
    yet it stops just short. Parts with anything lower at their footprint
    (a hub inside its tyre, a book on the bottom shelf, a stretcher between
    legs) are left alone, and so are parts touching one that stands on the
    floor (an axle strut beside its wheel)."""
    ctx = _ctx(geo, "grounded", "near_floor", "warning")
    ok = np.flatnonzero(geo.valid)
    b = geo.bounds
    low = b[:, 0, 2]
    height = float(b[ok, 1, 2].max() - low[ok].min()) if len(ok) else 0.0
    reach = NEAR_FLOOR * height
    expected = f"every part within {ctx.f(ctx.tol)} of z = 0 or higher than {ctx.f(reach)} above it"
    slack = ctx.tol + geo.deviation
    if not len(ok) or not (np.abs(low[ok]) <= slack[ok]).any():
        return ctx.verdict(True, "no part rests on the floor, so none falls short of it.", expected=expected)
    hanging, held = [], set(geo.components(ctx.tol, 0.0)[0])  # floating parts are default:connected's
    standing = ok[np.abs(low[ok]) <= slack[ok]]
    for i in ok[(low[ok] > slack[ok]) & (low[ok] <= reach)].tolist():
        if i not in held:
            continue
        # held by a part that stands on the floor (an axle strut beside its wheel): at that height on purpose
        pairs = geo.near_pairs([i], standing, margin=ctx.tol)
        if any(geo.touching(a, b, ctx.tol) for a, b in pairs):
            continue
        foot = (np.minimum(b[ok, 1, :2], b[i, 1, :2]) - np.maximum(b[ok, 0, :2], b[i, 0, :2]) > 0).all(axis=1)
        if not (foot & (low[ok] < low[i] - slack[i])).any():
            hanging.append(i)
    if not hanging:
        return ctx.verdict(True, "no part stops just short of the floor.", expected=expected)
    hanging.sort(key=lambda i: low[i])
    paths = [geo.scene.parts[i].path for i in hanging]
    listed = listing([f"{p} {ctx.f(float(low[i]))} above it" for p, i in zip(paths, hanging, strict=True)], 5)
    first = paths[0]
    box, drop = geo.bounds[hanging[0]], float(low[hanging[0]])
    height_i = float(box[1, 2] - box[0, 2])
    factor = (height_i + drop) / height_i if height_i > 0 else math.inf
    fix = (
        moves.scale_statement(first, (1.0, 1.0, factor), (*box.mean(axis=0)[:2], box[1, 2]))
        if len(hanging) == 1 and factor <= 1.5
        else None
    )
    return ctx.verdict(
        False, f"{len(hanging)} part{'s' if len(hanging) > 1 else ''} almost reach{'es' if len(hanging) == 1 else ''}"
        f" the floor while others stand on it: {listed} (tol {ctx.f(ctx.tol)}).",
        measured=float(low[hanging[0]]), expected=expected, parts=paths,
        hint=f"If {name_of(first)} should stand on the floor, make it {low[hanging[0]]:.4g} longer at its bottom "
             "(keeping its top where it is, so it stays attached), or lower what holds it with it; if it is meant "
             "to hang clear, ignore this warning." + (f" In place: {fix}" if fix else f" ({NO_SAFE_FIX} here.)"),
        fix=fix,
    )  # fmt: skip


def _joint_form(geo: Geometry, j) -> Verdict:
    ctx = _ctx(geo, "joint", f"joint:{j.name}")
    problems = []
    if j.joint_type != "fixed" and not (np.isfinite(j.axis).all() and np.linalg.norm(j.axis) > 1e-9):
        problems.append(f"axis {tuple(float(a) for a in j.axis)} is zero or not finite")
    if j.joint_type == "prismatic" and j.limit is None:
        problems.append("a prismatic joint needs a limit (lower, upper)")
    if j.limit is not None:
        lo, hi = j.limit
        if not (math.isfinite(lo) and math.isfinite(hi)):
            problems.append(f"limit ({lo:g}, {hi:g}) is not finite")
        elif lo > hi:
            problems.append(f"limit lower {lo:g} > upper {hi:g}")
        elif not (lo - 1e-9 <= j.initial <= hi + 1e-9):
            problems.append(f"initial {j.initial:g} is outside limit ({lo:g}, {hi:g})")
    if not math.isfinite(j.initial):
        problems.append(f"initial {j.initial} is not finite")
    if not problems:
        return ctx.verdict(True, f"joint {j.name!r} ({j.joint_type}) is well formed.", parts=[j.path] if j.path else [])
    return ctx.verdict(False, f"joint {j.name!r}: " + "; ".join(problems) + ".", parts=[j.path] if j.path else [],
                       hint="Give the joint a unit axis such as axis='+x', a limit with lower <= upper "
                            "(radians for revolute, scene units for prismatic) and an initial value "
                            "inside it.")  # fmt: skip


def _degrees_for_radians(geo: Geometry, j) -> Verdict | None:
    """An error for a revolute limit wider than one turn: degrees typed as
    radians (a joint that spins freely is continuous, with limit=None)."""
    if j.joint_type != "revolute" or j.limit is None:
        return None
    lo, hi = j.limit
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo <= 2 * math.pi + 1e-6:
        return None
    ctx = _ctx(geo, "joint", f"joint_units:{j.name}")
    return ctx.verdict(False, f"joint {j.name!r} turns through {hi - lo:g} rad ({(hi - lo) / (2 * math.pi):.3g} "
                       "turns): revolute limits are radians.", measured=hi - lo, expected="span <= 2 pi",
                       parts=[j.path] if j.path else [],
                       hint=f"If you meant degrees, convert them: limit=({math.radians(lo):.4g}, {math.radians(hi):.4g}) "
                            "(math.radians); for a joint that spins freely use limit=None.")  # fmt: skip
