"""Joint kinds about which way a part moves: joint_motion (its centre moves
toward a direction) and swing (the sense a revolute joint turns it), with
the advice for a joint that moves the wrong way."""

from __future__ import annotations

import math

import numpy as np

from adsl.checks import moves
from adsl.checks.context import Context, listing
from adsl.checks.hints import NO_SAFE_FIX, Hint, fmt, name_of, with_fix
from adsl.checks.kinematics import (
    AXIS_VECTORS,
    axis_name,
    is_glob,
    joint_label,
    joint_value,
    motion_start,
    moving_links,
    over_joints,
    pose_words,
    world_axis,
)
from adsl.checks.verdicts import Verdict
from adsl.scene import JointSpec, Scene

__all__ = ["check_joint_motion", "check_swing", "flip_advice"]


def flip_advice(joint: JointSpec, scene: Scene) -> Hint:
    local = joint.axis_local
    n = np.linalg.norm(local)
    name = axis_name(local / n) if n > 0 else "?"
    flipped = ("-" + name[1:] if name.startswith("+") else "+" + name[1:]) if name[0] in "+-" else "the negated axis"
    lim = joint.limit
    neg = (f"limit=({0.0 - lim[1]:g}, {0.0 - lim[0]:g}) and initial={0.0 - joint.initial:g}"
           if lim else "negated joint values")  # fmt: skip
    call = "prismatic" if joint.joint_type == "prismatic" else "revolute"
    extra = "; or let towards=<target part> pick the sign" if call == "prismatic" else ""
    return with_fix(f"Reverse the motion of joint {joint.name!r}: {call}(..., axis='{flipped}') with the same "
                    f"limits, or keep axis='{name}' with {neg}{extra}; in place",
                    moves.joint_statement(joint.name, axis=-world_axis(scene, joint)))  # fmt: skip


def _centre(geo, leaves) -> np.ndarray:
    return geo.union_bounds(list(leaves)).mean(axis=0)


def check_joint_motion(ctx: Context) -> Verdict:
    return over_joints(ctx, _motion_one)


def _motion_one(ctx: Context, j: JointSpec) -> Verdict:
    c, geo = ctx.constraint, ctx.geo
    label = joint_label(ctx, j)
    nodes = ctx.nodes(c.part)
    moving = moving_links(geo.scene, j)
    if is_glob(c.name):  # a joint glob: each joint moves its own matches
        nodes = [n for n in nodes if any(geo.scene.parts[i].link in moving for i in n.leaves)] or nodes
    if j.joint_type == "fixed":
        return ctx.verdict(False, f"joint {label!r} is fixed: nothing moves.", parts=[n.path for n in nodes],
                           hint="Use revolute(...) or prismatic(...) for a moving part.")  # fmt: skip
    q0 = motion_start(j, c.start, c.at)
    q1 = joint_value(j, c.at, q0)
    if abs(q1 - q0) <= 1e-12:
        return ctx.verdict(False, f"joint {label!r} starts at {pose_words(j, q0)}, which is also the target "
                           f"{c.at!r}: no motion to test.", parts=[n.path for n in nodes],
                           hint="Pass a different at= (or start=), e.g. start='lower', at='upper'.")  # fmt: skip
    g0 = geo.at({j.name: q0}) if abs(q0 - j.initial) > 1e-12 else geo
    g1 = geo.at({j.name: q1}) if abs(q1 - j.initial) > 1e-12 else geo
    d = np.asarray(AXIS_VECTORS[c.direction], dtype=float)
    span = f"from {pose_words(j, q0)} to {pose_words(j, q1)}"
    failures = []
    for node in nodes:
        if j.joint_type in ("revolute", "continuous") and (spin := _spins_in_place(g0, j, node.leaves)):
            failures.append((0.0, f"{node.path} turns about the axis of joint {label!r}, which passes through "
                             f"it ({spin}): a rotation, not a move toward {c.direction}",
                             f"Claim which way it turns instead: {{'kind': 'swing', 'name': {j.name!r}, "
                             f"'part': {node.path!r}, 'direction': ...}} (the point farthest from the axis "
                             "moves that way as the joint opens)."))  # fmt: skip
            continue
        move = _centre(g1, node.leaves) - _centre(g0, node.leaves)
        along = float(move @ d)
        if along > ctx.tol:
            continue
        if not any(geo.scene.parts[i].link in moving for i in node.leaves):
            failures.append((0.0, f"{node.path} does not move with joint {label!r} "
                             "(it is not in the joint's child link)",
                             f"Make {name_of(node.path)} part of the child that {label!r} moves."))  # fmt: skip
            continue
        vec = ", ".join(ctx.f(v) for v in move)
        msg = (
            f"moving {label!r} {span} moves {node.path}'s centre by ({vec}): "
            f"{ctx.f(along)} along {c.direction}, expected > {ctx.f(ctx.tol)}"
        )
        failures.append((along, msg, _motion_hint(ctx, j, node.leaves, q0, q1, d)))
    expected = f"displacement along {c.direction} > {ctx.f(ctx.tol)} {span}"
    if not failures:
        return ctx.verdict(True, f"{listing([n.path for n in nodes])} move{'s' if len(nodes) == 1 else ''} "
                           f"toward {c.direction} when {label!r} goes {span}.",
                           expected=expected, parts=[n.path for n in nodes])  # fmt: skip
    measured, msg, hint = min(failures, key=lambda f: f[0])
    return ctx.verdict(False, msg + ".", measured=measured, expected=expected,
                       parts=[n.path for n in nodes], hint=hint)  # fmt: skip


def _axis_line(geo, j: JointSpec) -> tuple[np.ndarray, np.ndarray]:
    """A point on the joint's axis and its unit direction, in world coordinates at this pose."""
    frames = geo.scene.link_frames(None)
    child = frames[j.child]
    a = child[:3, :3] @ np.asarray(j.axis_local, dtype=float)
    n = np.linalg.norm(a)
    return child[:3, 3].copy(), (a / n if n > 0 else a)


def _spins_in_place(geo, j: JointSpec, leaves) -> str:
    """Non-empty when the part turns about an axis through itself (a wheel on
    its axle, a knob): its centre of volume lies within a quarter of its reach
    from the axis, so its box centre's shift says nothing about a direction."""
    origin, axis = _axis_line(geo, j)
    pts = np.concatenate([np.asarray(geo.scene.parts[i].vertices, dtype=float) for i in leaves])

    def off_axis(p):
        r = p - origin
        return np.linalg.norm(r - np.outer(r @ axis, axis), axis=-1)

    ids = list(leaves)
    w = np.abs(geo.volumes[ids])
    centre = (geo.centroids[ids] * w[:, None]).sum(axis=0) / w.sum() if w.sum() > 0 else pts.mean(axis=0)
    reach = float(off_axis(pts).max())
    near = float(off_axis(centre[None])[0])
    if reach <= 0 or near >= 0.25 * reach:
        return ""
    return f"its centre is {fmt(near, 1e-3 * reach)} from the axis, its reach {fmt(reach, 1e-3 * reach)}"


def check_swing(ctx: Context) -> Verdict:
    return over_joints(ctx, _swing_one)


def _swing_one(ctx: Context, j: JointSpec) -> Verdict:
    """The rotation sense: the velocity, as the joint starts to open, of the
    part's point farthest from the axis (its highest point, or for a
    vertical axis its frontmost, when it turns about an axis through itself)."""
    c, geo = ctx.constraint, ctx.geo
    label = joint_label(ctx, j)
    nodes = ctx.nodes(c.part)
    if j.joint_type not in ("revolute", "continuous"):
        return ctx.verdict(False, f"joint {label!r} is {j.joint_type}: it does not turn.", parts=[n.path for n in nodes],
                           hint="For a slide, claim joint_motion (the part moves along a direction).")  # fmt: skip
    q0 = motion_start(j, c.start, c.at)
    q1 = joint_value(j, c.at, q0)
    if abs(q1 - q0) <= 1e-12:
        return ctx.verdict(False, f"joint {label!r} starts at {pose_words(j, q0)}, which is also the target {c.at!r}.",
                           parts=[n.path for n in nodes], hint="Pass a different at= (or start=).")  # fmt: skip
    g0 = geo.at({j.name: q0}) if abs(q0 - j.initial) > 1e-12 else geo
    origin, axis = _axis_line(g0, j)
    sense = 1.0 if q1 > q0 else -1.0
    d = np.asarray(AXIS_VECTORS[c.direction], dtype=float)
    moving = moving_links(geo.scene, j)
    failures, seen = [], []
    for node in nodes:
        if not any(geo.scene.parts[i].link in moving for i in node.leaves):
            failures.append((-1.0, f"{node.path} does not move with joint {label!r}",
                             f"Make {name_of(node.path)} part of the child that {label!r} turns."))  # fmt: skip
            continue
        pts = np.concatenate([np.asarray(g0.scene.parts[i].vertices, dtype=float) for i in node.leaves])
        r = pts - origin
        radial = r - np.outer(r @ axis, axis)
        if _spins_in_place(g0, j, node.leaves):
            up = np.array([0.0, -1.0, 0.0]) if abs(axis[2]) > 0.9 else np.array([0.0, 0.0, 1.0])
            w, which = int(np.argmax(pts @ up)), ("frontmost point of {}" if up[1] else "highest point of {}")
        else:
            w, which = int(np.argmax(np.linalg.norm(radial, axis=1))), "point of {} farthest from the axis"
        v = sense * np.cross(axis, radial[w])
        speed = float(np.linalg.norm(v))
        cos = float(v @ d) / speed if speed > 0 else 0.0
        heading = axis_name(_nearest_axis(v)) if speed > 0 else "nowhere"
        where = ", ".join(ctx.f(x) for x in pts[w])
        if cos >= _SWING_COS:
            seen.append(f"the {which.format(node.path)} ({where}) heads {heading}")
            continue
        failures.append((cos, f"as {label!r} opens from {pose_words(j, q0)} toward {pose_words(j, q1)}, "
                         f"the {which.format(node.path)} ({where}) moves toward {heading}, not {c.direction} "
                         f"({math.degrees(math.acos(max(-1.0, min(1.0, cos)))):.0f} deg off)",
                         flip_advice(j, ctx.geo.scene) if cos < -_SWING_COS else
                         f"The part turns sideways to {c.direction}: choose the joint axis so the turn carries it "
                         f"toward {c.direction} (right-hand rule around the axis; {NO_SAFE_FIX}: which axis is a "
                         "design choice)."))  # fmt: skip
    expected = f"velocity of that point within {math.degrees(math.acos(_SWING_COS)):.0f} deg of {c.direction}"
    if not failures:
        return ctx.verdict(True, f"as {label!r} opens, {listing(seen, 3)}.", expected=expected,
                           parts=[n.path for n in nodes])  # fmt: skip
    cos, msg, hint = min(failures, key=lambda f: f[0])
    return ctx.verdict(False, msg + ".", measured=round(cos, 6), expected=expected, parts=[n.path for n in nodes],
                       hint=hint)  # fmt: skip


_SWING_COS = math.cos(math.radians(80))  # "toward" a direction: within 80 deg of it


def _nearest_axis(v: np.ndarray) -> np.ndarray:
    k = int(np.argmax(np.abs(v)))
    out = np.zeros(3)
    out[k] = math.copysign(1.0, v[k])
    return out


def _motion_hint(ctx: Context, j: JointSpec, leaves, q0: float, q1: float, d: np.ndarray) -> str:
    """Why the motion went wrong: the start is already past the turn, the
    range runs the other way (a limit whose closed end is the upper one), the
    axis sign is reversed, or the axis is perpendicular to the intent."""
    geo, c = ctx.geo, ctx.constraint

    def along(a: float, b: float) -> float:
        ga = geo if abs(a - j.initial) <= 1e-12 else geo.at({j.name: a})
        gb = geo if abs(b - j.initial) <= 1e-12 else geo.at({j.name: b})
        return float((_centre(gb, leaves) - _centre(ga, leaves)) @ d)

    lower = j.limit[0] if j.limit is not None else None
    if c.start is not None and lower is not None and abs(q0 - lower) > 1e-9 and abs(q1 - lower) > 1e-9 \
            and along(lower, q1) > ctx.tol:  # fmt: skip
        return Hint(
            f"From the lower limit ({lower:g}) to {q1:g} the part does move toward {c.direction}; "
            f"it starts at {q0:g}, already past that motion. Leave start out to test the whole "
            f"range from the lower limit ({NO_SAFE_FIX} in the model: the claim is what to change)."
        )
    flip = along(q0, -q1 if abs(q0) <= 1e-12 else 2 * q0 - q1) > ctx.tol
    if j.limit is not None and along(q1, q0) > ctx.tol:
        back = (
            f"From {pose_words(j, q1)} to {pose_words(j, q0)} it does move toward {c.direction}: if "
            f"{q1:g} is the closed pose, test at={_end_word(j, q0)!r} (start={_end_word(j, q1)!r})."
        )
        if flip:
            return flip_advice(j, ctx.geo.scene).prefixed(
                back + " If it should open the other way from the closed pose: "
            )
        return Hint(f"{back} ({NO_SAFE_FIX} in the model: the claim's start and at are what to change)")
    if flip:
        return flip_advice(j, ctx.geo.scene)
    return Hint(
        f"The motion is sideways to {c.direction}: choose the joint axis so it moves toward {c.direction} "
        f"(revolute: the right-hand rule around the axis; prismatic: along the axis; {NO_SAFE_FIX}: which "
        "axis is a design choice)."
    )


def _end_word(j: JointSpec, q: float):
    if j.limit is not None and abs(q - j.limit[0]) <= 1e-12:
        return "lower"
    if j.limit is not None and abs(q - j.limit[1]) <= 1e-12:
        return "upper"
    return round(q, 6)
