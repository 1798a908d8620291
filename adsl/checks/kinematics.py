"""Joints of a Scene as the checks see them: selecting them by name or glob,
the links a joint moves, its world axis, and its named values (rest, the
ends of its limit) with the words a verdict uses for them."""

from __future__ import annotations

import math

import numpy as np

from adsl.checks.context import Context, listing
from adsl.checks.verdicts import Verdict
from adsl.errors import JointError
from adsl.scene import JointSpec, Scene
from adsl.select import match_path

__all__ = [
    "AXIS_VECTORS",
    "axis_name",
    "find_joint",
    "find_joints",
    "is_glob",
    "joint_label",
    "joint_value",
    "motion_start",
    "moving_links",
    "over_joints",
    "pose_words",
    "world_axis",
    "zero_frames",
]  # fmt: skip

AXIS_VECTORS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
                 "+z": (0, 0, 1), "-z": (0, 0, -1)}  # fmt: skip


def find_joint(scene: Scene, name: str) -> JointSpec:
    """The joint called ``name`` (:meth:`adsl.scene.Scene.find_joint`: a nested
    joint may also be named by its last segment when that is unambiguous)."""
    return scene.find_joint(name)


def find_joints(scene: Scene, name: str) -> list[JointSpec]:
    """Every joint ``name`` selects: an exact name, or a glob in the part
    selector grammar (``wheel_*``, ``**/door``), matched against the joint's
    full name and, for names without ``/``, its last segment."""
    if not is_glob(name):
        return [find_joint(scene, name)]
    hits = [
        j
        for j in scene.joints
        if match_path(name, j.name) or ("/" not in name and match_path(name, j.name.rsplit("/", 1)[-1]))
    ]
    if hits:
        return hits
    names = [j.name for j in scene.joints]
    if not names:
        raise JointError(f"joint selector {name!r} matches nothing: the asset has no joints")
    raise JointError(f"joint selector {name!r} matches no joint; joints are {listing(names)}")


def is_glob(name: str) -> bool:
    return any(ch in name for ch in "*?[")


def joint_label(ctx: Context, j: JointSpec) -> str:
    """How a verdict names the joint: as the constraint did, or (for a glob) in full."""
    name = getattr(ctx.constraint, "name", None)
    return j.name if not name or is_glob(name) else name


def over_joints(ctx: Context, check) -> Verdict:
    """Run ``check(ctx, joint)`` for every joint the constraint's ``name``
    selects: it passes when every one passes, and a failure names the others."""
    joints = find_joints(ctx.geo.scene, ctx.constraint.name)
    verdicts = [check(ctx, j) for j in joints]
    if len(verdicts) == 1:
        return verdicts[0]
    bad = [(j, v) for j, v in zip(joints, verdicts, strict=True) if not v.passed]
    if not bad:
        return ctx.verdict(True, f"all {len(joints)} joints matching {ctx.constraint.name!r} pass "
                           f"({listing([j.name for j in joints])}).", expected=verdicts[0].expected,
                           parts=[p for v in verdicts for p in v.parts])  # fmt: skip
    first = bad[0][1]
    message = first.message.rstrip(".")
    if len(bad) > 1:
        message += f" ({len(bad)} of {len(joints)} joints fail; also {listing([j.name for j, _ in bad[1:]], 4)})"
    fixes = [v.fix for _, v in bad]  # one edit for every failing joint, when each has one
    return first.model_copy(
        update={
            "message": message + ".",
            "parts": list(dict.fromkeys(p for _, v in bad for p in v.parts)),
            "fix": "; ".join(fixes) if all(fixes) else None,
        }
    )


def moving_links(scene: Scene, joint: JointSpec) -> set[str]:
    """The joint's child link and every link below it."""
    children: dict[str, list[str]] = {}
    for j in scene.joints:
        children.setdefault(j.parent, []).append(j.child)
    out, todo = set(), [joint.child]
    while todo:
        link = todo.pop()
        if link not in out:
            out.add(link)
            todo.extend(children.get(link, []))
    return out


def world_axis(scene: Scene, joint: JointSpec) -> np.ndarray:
    """The joint axis in world coordinates at the zero (construction) pose."""
    a = zero_frames(scene)[joint.parent][:3, :3] @ joint.axis
    n = np.linalg.norm(a)
    return a / n if n > 0 else a


def axis_name(v: np.ndarray) -> str:
    """'+x' for a cardinal direction, else the rounded vector."""
    for name, u in AXIS_VECTORS.items():
        if np.dot(v, u) > 1 - 1e-9:
            return name
    return str(tuple(round(float(c), 4) for c in v))


def joint_value(joint: JointSpec, which, start: float) -> float:
    if not isinstance(which, str):
        return float(which)
    if which == "rest":
        return joint.initial
    if joint.limit is not None:
        return joint.limit[1] if which == "upper" else joint.limit[0]
    step = math.pi / 2 if joint.joint_type in ("revolute", "continuous") else 1.0
    return start + (step if which == "upper" else -step)


def motion_start(joint: JointSpec, start, at) -> float:
    """Where ``joint_motion`` starts. By default the end of the limit opposite
    to ``at`` (the lower limit for the default ``at='upper'``: the shut lid,
    the closed door), whatever pose the joint rests in; without a limit, rest."""
    if start is not None:
        return joint_value(joint, start, joint.initial)
    if joint.limit is None:
        return joint.initial
    lo, hi = joint.limit
    target = joint_value(joint, at, joint.initial)
    return hi if abs(target - lo) <= 1e-12 else lo


def pose_words(joint: JointSpec, q: float) -> str:
    """``0 (lower limit)``, ``1.85 (rest)``: a joint value and what it is."""
    what = []
    if joint.limit is not None:
        what += [w for w, v in zip(("lower limit", "upper limit"), joint.limit, strict=True) if abs(q - v) <= 1e-12]
    if abs(q - joint.initial) <= 1e-12:
        what.append("rest")
    return f"{q:.4g}" + (f" ({', '.join(what)})" if what else "")


def zero_frames(scene: Scene) -> dict[str, np.ndarray]:
    return scene.link_frames({j.name: 0.0 for j in scene.joints})
