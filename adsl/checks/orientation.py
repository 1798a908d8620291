"""Which way a part faces: ``facing``.

A face is named in the part's own terms (the side that looks toward
``face`` at rest, turned with the joints that carry it) or, without a name,
taken as the part's thinnest axis: a screen, a seat, a door panel. That axis
has no sign of its own, so it is signed away from what the part is attached
to (a screen faces away from the lid it is set in).
"""

from __future__ import annotations

import math

import numpy as np

from adsl.checks.context import Context, listing
from adsl.checks.hints import name_of
from adsl.checks.kinematics import axis_name
from adsl.checks.symmetry import surface_points
from adsl.checks.verdicts import Verdict

__all__ = ["check_facing", "thinnest_axis"]

_AXIS_VECTORS = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
                 "+z": (0, 0, 1), "-z": (0, 0, -1)}  # fmt: skip


def thinnest_axis(points: np.ndarray) -> np.ndarray:
    """Unit direction along which the points spread least (their principal axis of least variance)."""
    centred = points - points.mean(axis=0)
    _, vectors = np.linalg.eigh(centred.T @ centred)
    return vectors[:, 0]


def check_facing(ctx: Context) -> Verdict:
    c = ctx.constraint
    geo = ctx.geo.at(c.at) if c.at else ctx.geo
    want = np.asarray(_AXIS_VECTORS[c.direction], dtype=float)
    pose = f" at {', '.join(f'{k}={v:g}' for k, v in c.at.items())}" if c.at else ""
    nodes = ctx.nodes(c.part)
    failures, seen = [], []
    for node in nodes:
        normal, what = _normal(ctx, geo, node, c.face)
        angle = math.degrees(math.acos(float(np.clip(normal @ want, -1.0, 1.0))))
        heading = axis_name(normal) if max(abs(normal)) > 1 - 1e-9 else _rounded(normal)
        if angle <= c.angle:
            seen.append(f"{node.path} ({angle:.0f} deg)")
            continue
        failures.append((angle, f"{node.path}'s {what} points {heading}{pose}, {angle:.0f} deg from {c.direction} "
                         f"(allowed {c.angle:g})", node.path))  # fmt: skip
    expected = f"angle to {c.direction} <= {c.angle:g} deg"
    if not failures:
        return ctx.verdict(True, f"{listing(seen, 4)} face{'s' if len(nodes) == 1 else ''} {c.direction}{pose}.",
                           expected=expected, parts=[n.path for n in nodes])  # fmt: skip
    angle, msg, path = max(failures)
    if len(failures) > 1:
        msg += f" ({len(failures)} of {len(nodes)} fail)"
    return ctx.verdict(False, msg + ".", measured=round(angle, 3), expected=expected, parts=[f[2] for f in failures],
                       hint=f"Turn it to face {c.direction}: rotate_shape({name_of(path)}, axis=..., angle=...) about "
                            "its centre (or, for a part on a joint, check the pose given in 'at').")  # fmt: skip


def _normal(ctx: Context, geo, node, face) -> tuple[np.ndarray, str]:
    """The facing direction at this pose, and how the message names it."""
    if face is not None:
        rest = np.asarray(_AXIS_VECTORS[face], dtype=float)
        delta = geo._delta.get(node.leaves[0])
        n = rest if delta is None else delta[:3, :3] @ rest
        return n / np.linalg.norm(n), f"{face} face"
    points, _ = surface_points(geo, list(node.leaves), budget=600)
    axis = thinnest_axis(points)
    centre = points.mean(axis=0)
    ref = _attached_centre(ctx, geo, node)
    if ref is not None and abs(float((centre - ref) @ axis)) > 1e-12:
        axis = axis if (centre - ref) @ axis > 0 else -axis
    elif axis[np.argmax(np.abs(axis))] < 0:
        axis = -axis
    return axis, "thinnest axis (signed away from what holds it)"


def _attached_centre(ctx: Context, geo, node) -> np.ndarray | None:
    """Centre of the parts ``node`` touches (those on its own link first: the
    lid a screen is set in, not the base it rests on when shut), else of the
    whole asset; None if it is the whole asset."""
    mine = set(node.leaves)
    others = [i for i in range(geo.n) if i not in mine and geo.valid[i]]
    if not others:
        return None
    touching = sorted({j for i, j in geo.near_pairs(list(mine), others, margin=ctx.tol) for j in (i, j)
                       if j not in mine and any(geo.touching(k, j, ctx.tol) for k in mine)})  # fmt: skip
    link = geo.scene.parts[node.leaves[0]].link
    own = [j for j in touching if geo.scene.parts[j].link == link]  # what it is set in moves with it
    ids = own or touching or others
    w = np.abs(geo.volumes[ids])
    return (geo.centroids[ids] * w[:, None]).sum(axis=0) / w.sum() if w.sum() > 0 else geo.centroids[ids].mean(axis=0)


def _rounded(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.2f}" for x in v) + ")"
