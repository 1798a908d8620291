"""Joint kinds: joint, joint_clearance, attached (joint_motion and swing are
in :mod:`adsl.checks.motion`; joint selection and axes in :mod:`adsl.checks.kinematics`).

Motion is sampled through ``Scene.posed`` (via :meth:`Geometry.at`), so the
same kinematics drive the checks, the renders and the URDF export.
"""

from __future__ import annotations

import math

import numpy as np

from adsl.checks import moves
from adsl.checks.context import DEEP_OVERLAP, Context
from adsl.checks.hints import NO_SAFE_FIX, Hint, fmt_volume, name_of, place_hint, separation, with_fix
from adsl.checks.kinematics import (
    AXIS_VECTORS,
    axis_name,
    joint_label,
    moving_links,
    over_joints,
    world_axis,
    zero_frames,
)
from adsl.checks.motion import flip_advice
from adsl.checks.verdicts import Verdict
from adsl.errors import JointError
from adsl.scene import JointSpec

__all__ = [
    "JointError",  # raised by the joint selection; still importable from here
    "attached_verdict",
    "check_attached",
    "check_joint",
    "check_joint_clearance",
    "clearance_verdict",
]  # fmt: skip


def check_joint(ctx: Context) -> Verdict:
    return over_joints(ctx, _joint_one)


def _joint_one(ctx: Context, j: JointSpec) -> Verdict:
    c, scene = ctx.constraint, ctx.geo.scene
    problems, hints, fixes = [], [], []
    if c.type is not None:
        # a revolute joint has a limit, a continuous one spins freely: a hinge left unlimited is not revolute
        got = "continuous" if j.joint_type in ("revolute", "continuous") and j.limit is None else j.joint_type
        if got != c.type:
            problems.append(f"type is {got}" + (" (no limit)" if got == "continuous" else "") + f", expected {c.type}")
            fixes.append(None)  # a different kind of joint is a design choice
            hints.append("give it a limit: revolute(..., limit=(lower, upper))" if c.type == "revolute" and
                         got == "continuous" else "use revolute(..., limit=None)" if c.type == "continuous"
                         else f"create it with {c.type}(...)")  # fmt: skip
    measured, sense = None, ""
    if c.axis is not None:
        line = isinstance(c.axis, str) and c.axis in ("x", "y", "z")
        signed = "+" + c.axis if line else c.axis
        want = np.asarray(AXIS_VECTORS[signed] if isinstance(c.axis, str) else c.axis, dtype=float)
        want /= np.linalg.norm(want)
        got = world_axis(scene, j)
        cos = float(np.clip(np.dot(got, want), -1.0, 1.0))
        angle = math.degrees(math.acos(abs(cos) if line else cos))  # a bare 'z' is a line: either sense
        measured = angle
        if line:
            sense = f": the {c.axis} line in its {'positive' if cos > 0 else 'negative'} sense"
        if angle > 0.5:
            wanted = f"the {c.axis} line (either sense)" if line else axis_name(want)
            problems.append(f"axis is {axis_name(got)} (world, zero pose), expected {wanted} ({angle:.1f} deg off)")
            # the program's joint stores its axis in world terms (zero pose); revolute(axis=...) takes it
            # in the joint's frame, which a rotated subtree turns
            frame = zero_frames(scene)[j.parent] @ j.origin
            hints.append(_axis_hint(c.axis, frame[:3, :3].T @ want, got, angle))
            fixes.append(moves.joint_statement(j.name, axis=want))
    if c.limit is not None:
        ltol = c.limit_tol or (0.01 if j.joint_type in ("revolute", "continuous") else ctx.tol)
        unit = "rad" if j.joint_type in ("revolute", "continuous") else "m"
        if j.limit is None:
            problems.append(f"it has no limit, expected ({c.limit[0]:.4g}, {c.limit[1]:.4g}) {unit}")
            hints.append(f"pass limit=({c.limit[0]:.4g}, {c.limit[1]:.4g})")
            fixes.append(moves.joint_statement(j.name, c.limit))
        else:
            off = max(abs(j.limit[0] - c.limit[0]), abs(j.limit[1] - c.limit[1]))
            measured = off if measured is None else measured
            if off > ltol:
                deg = (
                    f" ({math.degrees(j.limit[0]):.0f} to {math.degrees(j.limit[1]):.0f} deg)" if unit == "rad" else ""
                )
                problems.append(
                    f"limit is ({j.limit[0]:.4g}, {j.limit[1]:.4g}) {unit}{deg}, expected "
                    f"({c.limit[0]:.4g}, {c.limit[1]:.4g}) within {ltol:g}"
                )
                hints.append(f"pass limit=({c.limit[0]:.4g}, {c.limit[1]:.4g})")
                fixes.append(moves.joint_statement(j.name, c.limit))
    if not problems:
        axis = axis_name(world_axis(scene, j))
        return ctx.verdict(True, f"joint {joint_label(ctx, j)!r} ({j.joint_type}, axis {axis}{sense}) as expected.",
                           measured=measured, parts=[j.path] if j.path else [])  # fmt: skip
    return ctx.verdict(False, f"joint {joint_label(ctx, j)!r}: " + "; ".join(problems) + ".", measured=measured,
                       expected=", ".join(filter(None, [c.type, c.axis if isinstance(c.axis, str) else None])) or None,
                       parts=[j.path] if j.path else [], hint=_joint_hint(hints, fixes))  # fmt: skip


def _joint_hint(hints: list[str], fixes: list[str | None]) -> Hint:
    """The prose of every problem, with one edit that fixes them all when each has one."""
    text = _sentence("; ".join(hints))
    if all(fixes):
        fix = "; ".join(fixes)
        return Hint(f"{text[:-1]}; in place: {fix}", fix)
    return Hint(f"{text[:-1]} ({NO_SAFE_FIX}: the kind of joint is a design choice).")


def _axis_hint(axis, want: np.ndarray, got: np.ndarray, angle: float) -> str:
    """How to match the axis; a reversed one is the same line, and flipping
    it changes which way the part opens, so confirm the motion first."""
    if not isinstance(axis, str):
        return f"pass axis={tuple(round(float(v), 6) + 0.0 for v in want)}"
    name = axis_name(want)
    if axis in ("x", "y", "z"):
        return f"pass axis='{name}' (or '-{axis}' for the opposite sense)"
    if angle > 179.5:
        return (f"{axis_name(got)} is the same line as {name} with the opposite sense, so the joint turns or slides "
                f"the other way round. Confirm the opening direction with a joint_motion check before changing "
                f"anything; if it does open the wrong way, pass axis='{name}' (or write axis '{name[1]}' here "
                "to accept either sense)")  # fmt: skip
    return f"pass axis='{name}'"


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + "."


def _samples(j: JointSpec, n: int) -> np.ndarray:
    if j.limit is not None:
        return np.linspace(j.limit[0], j.limit[1], n)
    if j.joint_type in ("revolute", "continuous"):
        return j.initial + np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.array([j.initial])


def check_joint_clearance(ctx: Context) -> Verdict:
    return over_joints(ctx, clearance_verdict)


def clearance_verdict(ctx: Context, j: JointSpec, deep: float | None = None) -> Verdict:
    """The sweep's verdict; with ``deep``, a failure is an error when the worst
    new overlap exceeds that fraction of the smaller part, else a warning."""
    c, geo = ctx.constraint, ctx.geo
    limit = c.max_volume if c.max_volume is not None else ctx.tol**3 * 1000.0
    moving = moving_links(geo.scene, j)
    mov = [i for i, p in enumerate(geo.scene.parts) if p.link in moving]
    rest = [i for i, p in enumerate(geo.scene.parts) if p.link not in moving]
    expected = f"new overlap volume <= {fmt_volume(limit)}"
    if not mov or not rest or j.joint_type == "fixed":
        why = "fixed" if j.joint_type == "fixed" else "no moving or static parts"
        return ctx.verdict(True, f"joint {joint_label(ctx, j)!r}: nothing to collide ({why}).",
                           expected=expected)  # fmt: skip
    at_rest = {pair: geo.overlap(*pair)[0] for pair in geo.near_pairs(mov, rest)}
    # An asset standing on the floor cannot swing through it: the floor is an obstacle too.
    ok = geo.valid
    floor = bool(ok.any()) and abs(float(geo.bounds[ok, 0, 2].min())) <= ctx.tol
    if floor:
        at_rest.update({(i, FLOOR): _below_floor(geo, i) for i in mov})
    qs = _samples(j, c.samples)
    # With the default limit, also a tenth of the smaller part (see no_overlap).
    relative = None if c.max_volume is not None else DEEP_OVERLAP
    hits = _collisions(geo, j.name, qs, mov, rest, at_rest, limit, relative, floor)
    if not hits:
        # Only new overlap counts here; one already there at rest (a drawer built into its bay) is said, not judged.
        built_in = sorted(((v, pair) for pair, v in at_rest.items() if pair[1] != FLOOR and v > limit), reverse=True)
        a, b = (geo.scene.parts[i].path for i in built_in[0][1]) if built_in else ("", "")
        also = (
            f"; {a} and {b} already overlap at rest ({fmt_volume(built_in[0][0])}: no_overlap judges that)"
            if (built_in)
            else ""
        )
        return ctx.verdict(True, f"joint {joint_label(ctx, j)!r} moves through [{qs[0]:g}, {qs[-1]:g}] without hitting anything "
                           f"new ({len(qs)} poses){also}.", measured=0.0, expected=expected)  # fmt: skip
    sampled = len(qs)
    if deep is not None and j.limit is not None:
        # A coarse sweep can land between the worst poses: before calling a collision shallow (a warning),
        # look between the samples, so a drawer driven 12 % through a panel is an error wherever it peaks.
        def fraction(h) -> float:
            ids = [h[2][0]] if h[2][1] == FLOOR else list(h[2])
            smallest = float(np.abs(geo.volumes[ids]).min())
            return h[1] / smallest if smallest > 0 else math.inf

        if max(fraction(h) for h in hits) <= deep:
            finer = np.setdiff1d(np.linspace(j.limit[0], j.limit[1], 4 * (len(qs) - 1) + 1), qs)
            hits = hits + _collisions(geo, j.name, finer, mov, rest, at_rest, limit, relative, floor)
            sampled += len(finer)
    q, vol, (i, k) = max(hits, key=lambda h: h[1])
    a, b = geo.scene.parts[i].path, ("the floor (z = 0)" if k == FLOOR else geo.scene.parts[k].path)
    if k != FLOOR and geo.scene.parts[i].link not in moving:
        a, b = b, a
    bad = sorted(h[0] for h in hits)
    first = min(bad, key=lambda x: abs(x - j.initial))
    # Advise flipping only when the mirrored motion is actually free.
    mirrored = _collisions(geo, j.name, -qs, mov, rest, at_rest, limit, relative, floor)  # the range, axis negated
    if k == FLOOR and j.limit is None:
        hint = (f"{name_of(a)} passes {ctx.f(-_lowest(geo, j, qs, mov))} below the floor as it turns: raise its "
                "axis (and what holds it) so its reach clears z = 0, or shorten it.")  # fmt: skip
    elif not mirrored:
        hint = flip_advice(j, ctx.geo.scene)
    elif j.limit is None and (turn := _axis_that_clears(geo, j, qs, mov, rest, limit, relative, floor)) is not None:
        local = j.origin[:3, :3].T @ turn  # the DSL's axis= is in the joint frame
        hint = with_fix(
            f"{name_of(a)} hits {name_of(b)} turning a full circle about its axis; about "
            f"'{axis_name(local)}' (its own axle) it clears everything: revolute(..., "
            f"axis='{axis_name(local)}'); in place",
            moves.joint_statement(j.name, axis=turn),
        )
    elif j.joint_type == "prismatic":  # where a slide's origin sits does not matter, only its path
        hint = (f"{name_of(a)} runs into {name_of(b)} whichever way it slides: open the pocket it moves in "
                f"along the joint axis (cut it with a copy of {name_of(a)} extended past {name_of(b)}'s face), "
                "or add clearance.")  # fmt: skip
    else:
        hint = (f"The joint collides in both directions: move its origin (the hinge line) to the edge where "
                f"{a} meets {b}, or add clearance (round the ends, leave a gap).")  # fmt: skip
    if j.limit is not None:

        def collides(q: float) -> bool:
            return bool(_collisions(geo, j.name, [q], mov, rest, at_rest, limit, relative, floor))

        safe = _safe_range(j, [float(s) for s in qs], set(bad), collides)
        hint = Hint(hint + safe, getattr(hint, "fix", None) or getattr(safe, "fix", None))
    if not getattr(hint, "fix", None):
        hint = Hint(
            f"{hint} ({NO_SAFE_FIX}: no collision-free range around rest; where the joint goes is a design choice)"
        )
    smaller = float(np.abs(geo.volumes[[i] if k == FLOOR else [i, k]]).min())
    frac = vol / smaller if smaller > 0 else math.inf
    verdict = ctx.verdict(
        False,
        f"joint {joint_label(ctx, j)!r} drives {a} into {b}: {len(hits)} of {sampled} sampled poses collide, the nearest "
        f"to rest at {first:.4g}, the worst at {q:.4g} (new overlap volume {fmt_volume(vol)}, "
        f"{frac:.0%} of the smaller part).",
        measured=vol,
        expected=expected,
        parts=[a, b],
        hint=hint,
    )
    if deep is not None:
        verdict = verdict.model_copy(update={"severity": "error" if frac > deep else "warning"})
    return verdict


FLOOR = -1  # stands for the floor plane z = 0 in a collision pair


def _below_floor(geo, i: int) -> float:
    """Volume of part ``i`` below z = 0 at this pose."""
    if geo.bounds[i, 0, 2] >= 0.0:
        return 0.0
    m = geo.manifold(i)
    return max(float(m.volume()) - float(m.trim_by_plane((0.0, 0.0, 1.0), 0.0).volume()), 0.0)


def _lowest(geo, j: JointSpec, qs, mov) -> float:
    return min(float(geo.at({j.name: float(q)}).bounds[mov, 0, 2].min()) for q in qs)


def _collisions(
    geo, name, qs, mov, rest, at_rest, limit, relative: float | None = None, floor: bool = False
) -> list[tuple[float, float, tuple[int, int]]]:
    """``(q, excess volume, pair)`` for each sampled value where moving parts
    run into static ones (or, with ``floor``, below z = 0) beyond their
    rest-pose overlap; the floor's index in a pair is :data:`FLOOR`."""
    hits = []
    for q in qs:
        g = geo.at({name: float(q)})
        worst = None
        pairs = g.near_pairs(mov, rest) + ([(i, FLOOR) for i in mov if g.bounds[i, 0, 2] < 0.0] if floor else [])
        for pair in pairs:
            now = _below_floor(g, pair[0]) if pair[1] == FLOOR else g.overlap(*pair)[0]
            excess = now - at_rest.get(pair, 0.0)
            sizes = [pair[0]] if pair[1] == FLOOR else list(pair)
            bar = limit if relative is None else min(limit, relative * float(np.abs(geo.volumes[sizes]).min()))
            if excess > bar and (worst is None or excess > worst[1]):
                worst = (float(q), excess, pair)
        if worst:
            hits.append(worst)
    return hits


def _axis_that_clears(geo, j: JointSpec, qs, mov, rest, limit, relative, floor) -> np.ndarray | None:
    """For a continuous joint that collides: a cardinal axis of its parent's frame about which the
    same parts turn a full circle without collision (a wheel set on the wrong axis), else None."""
    import dataclasses

    from adsl.checks.geometry import Geometry

    scene = geo.scene
    for turn in np.eye(3):
        if abs(abs(float(turn @ j.axis)) - 1.0) < 1e-6:
            continue  # the axis it has (either sense collides: the mirrored sweep was tried)
        joints = tuple(dataclasses.replace(k, axis=turn) if k.name == j.name else k for k in scene.joints)
        other = Geometry(dataclasses.replace(scene, joints=joints))
        at_rest = {pair: other.overlap(*pair)[0] for pair in other.near_pairs(mov, rest)}
        if floor:
            at_rest.update({(i, FLOOR): _below_floor(other, i) for i in mov})
        if not _collisions(other, j.name, qs, mov, rest, at_rest, limit, relative, floor):
            return turn
    return None


def _safe_range(j: JointSpec, qs: list[float], bad: set[float], collides) -> str:
    """Advice to shrink the limit to the collision-free range around rest: the
    free samples, each end pushed by bisection up to where the collision
    starts, so a 5-pose default sweep and an 8-pose check advise the same limit."""

    def free_end(samples: list[float]) -> float | None:
        last = None
        for q in samples:
            if q in bad:
                return None if last is None else _last_good(last, q, collides)
            last = q
        return last

    hi = free_end([q for q in qs if q >= j.initial])
    lo = free_end([q for q in reversed(qs) if q <= j.initial])
    span = qs[-1] - qs[0]
    if hi is None or lo is None or hi - lo <= 0.05 * span:  # a sliver of the range is no advice
        return ""
    return with_fix(
        f" Or keep the axis and shrink the range to limit=({lo:.4g}, {hi:.4g}) (collision-free)",
        moves.joint_statement(j.name, (lo, hi)),
    )


def check_attached(ctx: Context) -> Verdict:
    c = ctx.constraint
    return over_joints(ctx, lambda ctx, j: attached_verdict(ctx, j, c.at))


RANGE_SAMPLES = 9  # poses of attached(at="range"): both limits and seven between
_BISECTIONS = 30  # at most this many halvings when searching where a joint's trouble starts
_RESOLUTION = 1e-5  # ... down to this (radians or metres); a limit fix is rounded to 1e-4, toward rest


def _last_good(ok: float, bad: float, fails) -> float:
    """The value nearest ``bad`` (to 1/4096 of the interval) from which ``ok`` is
    reached without ``fails``: where a collision or a detachment begins."""
    for _ in range(_BISECTIONS):  # to a fixed resolution, so any two sweeps of one joint meet at one value
        if abs(bad - ok) <= _RESOLUTION:
            break
        mid = (ok + bad) / 2
        ok, bad = (ok, mid) if fails(mid) else (mid, bad)
    return ok


def _attach_poses(j: JointSpec, at: str) -> list[float]:
    """Joint values ``attached`` tests besides rest: the ends of the limit
    (quarter turns for a continuous joint), or samples over the whole range."""
    if at == "rest" or j.joint_type == "fixed" or (j.limit is None and j.joint_type == "prismatic"):
        return []  # (a prismatic joint without a limit is malformed: default:joint says so)
    if j.limit is None:
        turns = (1, 2, 3) if at == "limits" else range(1, RANGE_SAMPLES)
        step = math.pi / 2 if at == "limits" else 2 * math.pi / RANGE_SAMPLES
        return [j.initial + k * step for k in turns]
    lo, hi = j.limit
    qs = [lo, hi] if at == "limits" else np.linspace(lo, hi, RANGE_SAMPLES).tolist()
    return [float(q) for q in qs if abs(q - j.initial) > 1e-12]


def _gap(ctx: Context, j: JointSpec, q: float, child: list[int], parent: list[int], play: float = 0.0):
    """``(touching, distance, pair)`` between the child and parent links at
    ``q``, measured at that pose: they touch within tol there, plus ``play``
    (the gap they already had at rest: a door hung 2 mm proud stays 2 mm off
    as it opens), so a drawer 8 mm clear of its runners has come off them."""
    at_rest = abs(q - j.initial) <= 1e-12
    geo = ctx.geo if at_rest else ctx.geo.at({j.name: q})
    dist, pair = geo.group_distance(child, parent)
    t = (geo.contact_tol(pair[0], pair[1], ctx.tol) if pair else ctx.tol) + play
    touching = dist <= t or geo.group_overlap(child, parent)[0] > 0
    return touching, dist, pair


def attached_verdict(ctx: Context, j: JointSpec, at: str = "rest") -> Verdict:
    """The child link touches the parent link at rest and, with ``at``, at
    the ends of the limit (``"limits"``) or all over it (``"range"``)."""
    geo = ctx.geo
    child = [i for i, p in enumerate(geo.scene.parts) if p.link == j.child]
    parent = [i for i, p in enumerate(geo.scene.parts) if p.link == j.parent]
    if not child or not parent:
        which = "child" if not child else "parent"
        return ctx.verdict(False, f"joint {j.name!r}: its {which} link {getattr(j, which)!r} has no geometry.",
                           hint="Give both links at least one part.")  # fmt: skip
    touching, dist, pair = _gap(ctx, j, j.initial, child, parent)
    t = geo.contact_tol(pair[0], pair[1], ctx.tol) if pair else ctx.tol
    expected = f"distance <= {ctx.f(t)}" + ("" if at == "rest" else f" at rest and {_AT_WORDS[at]}")
    a = geo.scene.parts[pair[0]].path if pair else j.child
    b = geo.scene.parts[pair[1]].path if pair else j.parent
    if not touching:
        k, _, positive = separation(geo.bounds[pair[0]], geo.bounds[pair[1]])
        return ctx.verdict(
            False, f"joint {j.name!r}: the moving part {a} floats {ctx.f(dist)} from {b} at rest.",
            measured=dist, expected=expected, parts=[a, b],
            hint=_reattach_hint(ctx, j, child, parent, pair, dist, a, b, place_hint(a, b, k, positive)),
        )  # fmt: skip
    qs = _attach_poses(j, at)
    posed = [(q, *_gap(ctx, j, q, child, parent, dist)) for q in qs]
    loose = [(q, d, p) for q, ok, d, p in posed if not ok]
    if not loose:
        widest = max([dist] + [d for _, _, d, _ in posed])
        gap = f" (largest gap {ctx.f(widest)})" if widest > ctx.tol / 10 else ""
        return ctx.verdict(True, f"joint {j.name!r}: {a} touches {b} {_where(j, at)}{gap}.", measured=widest,
                           expected=expected, parts=[a, b])  # fmt: skip
    q, gap, (i, k) = max(loose, key=lambda x: x[1])
    a, b = geo.scene.parts[i].path, geo.scene.parts[k].path
    others = [f"{x[0]:.4g}" for x in loose if x[0] != q]
    also = f"; also detached at {', '.join(others)}" if others else ""
    return ctx.verdict(
        False, f"joint {j.name!r} at {q:.4g}: {a} no longer touches {b} (gap {ctx.f(gap)}){also}.",
        measured=gap, expected=expected, parts=[a, b], hint=_detach_hint(ctx, j, a, b, loose, child, parent, dist),
    )  # fmt: skip


def _reattach_hint(ctx: Context, j: JointSpec, child, parent, pair, dist: float, a: str, b: str, place: str) -> Hint:
    """Move the whole jointed link (its joint origin along) against its parent, exactly, when one straight
    move does it; the hinge line stays the designer's choice."""
    geo = ctx.geo
    text = (
        f"Build the child touching its parent (e.g. {place}) and put the joint origin on the hinge or slide "
        "line where they meet"
    )
    link_path = next((link.path for link in geo.scene.links if link.name == j.child), "")
    closing = geo.closing_move(*pair)
    n = float(np.linalg.norm(closing))
    t = moves.advance(geo, child, np.asarray(parent), closing / n, 2 * dist + ctx.tol, ctx.tol) if n else None
    if not link_path or t is None or not moves.sweeps_clear(geo, child, closing / n * t, ctx.tol):
        return Hint(f"{text} ({NO_SAFE_FIX}: no straight move of the link closes the gap).")
    move = moves.Move(link_path, tuple(closing / n * t))
    return with_fix(f"{text}; the link and its joint move together against {b}", move.code(geo.scene))


_AT_WORDS = {"limits": "at both ends of its limit", "range": "over its whole range"}


def _where(j: JointSpec, at: str) -> str:
    """The poses an attached verdict covered, in words."""
    if not _attach_poses(j, at):
        return "at rest"
    if j.limit is None:
        return ("at rest and a quarter, half and three-quarter turn from it" if at == "limits"
                else f"at {RANGE_SAMPLES} poses over a full turn")  # fmt: skip
    span = f"({j.limit[0]:.4g}, {j.limit[1]:.4g})"
    if at == "limits":
        return f"at rest and at both ends of its limit {span}"
    return f"at rest and at {RANGE_SAMPLES} poses over its limit {span}"


def _detach_hint(ctx: Context, j: JointSpec, a: str, b: str, loose, child, parent, play: float = 0.0) -> str:
    """Lengthen the overlap, or the limit that keeps the child attached (found by bisection)."""
    na, nb = name_of(a), name_of(b)
    if j.limit is None:
        return (f"{na} swings away from {nb} as the joint turns, so the joint axis misses where they meet: put "
                f"the joint origin on the axle or pivot line through their contact.")  # fmt: skip

    def last_attached(bad: float) -> float:
        return _last_good(j.initial, bad, lambda q: not _gap(ctx, j, q, child, parent, play)[0])

    # from rest towards the nearest detached pose on each side
    up = [x[0] for x in loose if x[0] > j.initial]
    down = [x[0] for x in loose if x[0] < j.initial]
    new_lo = last_attached(max(down)) if down else j.limit[0]
    new_hi = last_attached(min(up)) if up else j.limit[1]
    shrink = f"shrink the range to what stays attached: limit=({new_lo:.4g}, {new_hi:.4g})"
    fix = moves.joint_statement(j.name, (new_lo, new_hi))
    if j.joint_type == "revolute":  # a hinge keeps contact only if its line lies on both parts
        return with_fix(
            f"Put the hinge line on the edge where {na} meets {nb} at rest (the joint origin must lie "
            f"on both parts, e.g. the door's back edge against the side, not its front corner), or "
            f"{shrink}",
            fix,
        )
    return with_fix(
        f"Lengthen the overlap between {na} and {nb} (or the guide it runs in) so they still meet over "
        f"the whole range, or {shrink}",
        fix,
    )
