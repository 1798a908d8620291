"""Point lists as curves: checked input, smooth interpolation, frames along a path.

``spline_points`` is the one public name: a centripetal Catmull-Rom curve
through control points (it never overshoots into loops or cusps the way a
uniform one can). The rest serves the profile solids: checked point arrays,
the chord-error rule that picks sample counts, and rotation-minimising
frames for sweeps.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from adsl.errors import DslArgumentError, DslTypeError
from adsl.tessellation import DEFAULT_TOLERANCE, MAX_SEGMENTS, MIN_SEGMENTS, chord_error

__all__ = ["point_array", "rotation_minimising_frames", "spline_points"]


def point_array(
    points: Any, func: str, name: str = "points", *, dims: tuple[int, ...] = (2,), minimum: int = 3
) -> np.ndarray:
    """``points`` as a new ``(n, d)`` float array with ``d`` in ``dims`` and at
    least ``minimum`` rows, every number finite; else an error naming the argument."""
    want = " or ".join(f"{d}D" for d in dims)
    try:
        arr = np.array(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise DslTypeError(
            f"{func}: {name} must be a list of {want} points such as [(0, 0), (1, 0), (1, 1)], got {_short(points)}"
        ) from None
    if arr.ndim != 2 or arr.shape[1] not in dims:
        raise DslTypeError(
            f"{func}: {name} must be a list of {want} points such as [(0, 0), (1, 0), (1, 1)], "
            f"got an array of shape {arr.shape}"
        )
    if len(arr) < minimum:
        raise DslArgumentError(f"{func}: {name} needs at least {minimum} points, got {len(arr)}")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if len(bad):
        i = int(bad[0])
        raise DslArgumentError(
            f"{func}: {name}[{i}] = {tuple(arr[i].tolist())} is not finite; every coordinate must be a finite number"
        )
    return arr


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _drop_repeats(pts: np.ndarray, closed: bool) -> np.ndarray:
    scale = max(1.0, float(np.abs(pts).max()))
    step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-12 * scale])
    pts = pts[keep]
    if closed and len(pts) > 1 and np.linalg.norm(pts[0] - pts[-1]) <= 1e-12 * scale:
        pts = pts[:-1]
    return pts


def _catmull_rom(p: np.ndarray, closed: bool, t: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Centripetal Catmull-Rom (alpha 0.5) through the rows of ``p``, at local
    parameters ``t`` in [0, 1] of spans ``span`` (span i joins p[i] and p[i+1])."""
    if closed:
        ext = np.vstack([p[-1], p, p[0], p[1]])
    else:  # mirrored end points give a natural, overshoot-free start and end
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    p0, p1, p2, p3 = (ext[span + k] for k in range(4))
    # Barry-Goldman pyramid with knot gaps |dp|^0.5 (centripetal)
    d01 = np.maximum(np.linalg.norm(p1 - p0, axis=1) ** 0.5, 1e-12)
    d12 = np.maximum(np.linalg.norm(p2 - p1, axis=1) ** 0.5, 1e-12)
    d23 = np.maximum(np.linalg.norm(p3 - p2, axis=1) ** 0.5, 1e-12)
    t0, t1 = np.zeros_like(d01), d01
    t2, t3 = t1 + d12, t1 + d12 + d23
    u = (t1 + t * d12)[:, None]
    t0, t1, t2, t3 = (x[:, None] for x in (t0, t1, t2, t3))
    a1 = ((t1 - u) * p0 + (u - t0) * p1) / (t1 - t0)
    a2 = ((t2 - u) * p1 + (u - t1) * p2) / (t2 - t1)
    a3 = ((t3 - u) * p2 + (u - t2) * p3) / (t3 - t2)
    b1 = ((t2 - u) * a1 + (u - t0) * a2) / (t2 - t0)
    b2 = ((t3 - u) * a2 + (u - t1) * a3) / (t3 - t1)
    return ((t2 - u) * b1 + (u - t1) * b2) / (t2 - t1)


def spline_points(points: Any, samples: int | None = None, *, closed: bool = False) -> np.ndarray:
    """Points on a smooth curve through every control point (2D or 3D).

    Parameters
    ----------
    points : (n, 2) or (n, 3) float, n >= 2
        Control points; the curve passes through each of them, in order.
    samples : int, optional
        How many points to return in total (>= the number of control points;
        each control point is one of them). ``None`` picks enough that the
        curve stays within the default chord error (0.2 mm) of the smooth
        one, 12 to 256 per full turn, so a revolved or swept spline looks
        smooth at any size.
    closed : bool
        Join the last control point back to the first smoothly (a loop; the
        first point is not repeated at the end).

    Returns
    -------
    (m, d) float array: a profile outline for ``Polygon``/``revolve``, a
    ``wall=`` curve or a ``sweep`` path.
    """
    f = "spline_points"
    pts = point_array(points, f, dims=(2, 3), minimum=2)
    if not isinstance(closed, bool):
        raise DslTypeError(f"{f}: closed must be True or False, got {closed!r}")
    pts = _drop_repeats(pts, closed)
    if len(pts) < (3 if closed else 2):
        raise DslArgumentError(
            f"{f}: points must contain at least {3 if closed else 2} distinct points, got {len(pts)}"
        )
    spans = len(pts) if closed else len(pts) - 1
    if samples is None:
        span, t = _adaptive_params(pts, closed, spans)
    else:
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
            raise DslTypeError(f"{f}: samples must be a whole number, got {samples!r}")
        if samples < len(pts):
            raise DslArgumentError(
                f"{f}: samples={samples} is fewer than the {len(pts)} control points; give "
                f"samples >= {len(pts)} (each control point is a sample) or samples=None"
            )
        per = _share_by_length(pts, closed, spans, int(samples) - (0 if closed else 1))
        span = np.repeat(np.arange(spans), per)
        t = np.concatenate([np.arange(k) / k for k in per])
    out = _catmull_rom(pts, closed, t, span)
    if not closed:
        out = np.vstack([out, pts[-1]])
    return out


def _adaptive_params(pts: np.ndarray, closed: bool, spans: int) -> tuple[np.ndarray, np.ndarray]:
    """(span, t) of samples bowing equally away from the curve within each span,
    as many as keep the chord error within the default tolerance's (see :mod:`adsl.tessellation`);
    equal steps of turning where the 12..256-per-turn limits decide instead."""
    k = 32
    grid = np.arange(k + 1) / k
    dense = _catmull_rom(pts, closed, np.tile(grid, spans), np.repeat(np.arange(spans), k + 1))
    d_raw = np.diff(dense.reshape(spans, k + 1, -1), axis=1)
    d = d_raw / np.maximum(np.linalg.norm(d_raw, axis=2, keepdims=True), 1e-300)
    turn = np.arccos(np.clip(np.einsum("sij,sij->si", d[:, 1:], d[:, :-1]), -1.0, 1.0))
    # turning so far at each grid point (a vertex's turn is spread over its two halves)
    step = np.concatenate([turn[:, :1] / 2, (turn[:, 1:] + turn[:, :-1]) / 2, turn[:, -1:] / 2], axis=1)
    cum = np.concatenate([np.zeros((spans, 1)), np.cumsum(step, axis=1)], axis=1) + 1e-12 * grid
    # Like every curve: pieces short enough that the chord error stays within the default tolerance's,
    # 12 to 256 per full turn. A piece of length l turning by a bows out by about l * a / 8, so equal
    # bows come from equal steps of the integral of sqrt(turn * length) (aiming at half the error).
    seg = np.linalg.norm(d_raw, axis=2)  # (spans, k) grid step lengths
    bow = np.concatenate([np.zeros((spans, 1)), np.cumsum(np.sqrt(step * seg), axis=1)], axis=1) + 1e-12 * grid
    chord = chord_error(DEFAULT_TOLERANCE)
    coarse, fine = 2 * math.pi / MIN_SEGMENTS, 2 * math.pi / MAX_SEGMENTS
    spans_out, ts = [], []
    for s in range(spans):
        total = cum[s, -1]
        by_chord = math.ceil(bow[s, -1] / math.sqrt(4 * chord) - 1e-9)
        low, high = math.ceil(total / coarse - 1e-9), math.ceil(total / fine - 1e-9)
        count = max(1, min(max(by_chord, low), high))
        measure = bow[s] if low <= by_chord <= high else cum[s]
        levels = measure[-1] * np.arange(count) / count
        ts.append(np.interp(levels, measure, grid))
        spans_out.append(np.full(count, s))
    return np.concatenate(spans_out), np.concatenate(ts)


def _share_by_length(pts: np.ndarray, closed: bool, spans: int, total: int) -> np.ndarray:
    """``total`` segments shared among the spans in proportion to their lengths, at least one each."""
    ring = np.vstack([pts, pts[:1]]) if closed else pts
    length = np.linalg.norm(np.diff(ring, axis=0), axis=1)[:spans]
    extra = total - spans
    share = length / length.sum() * extra
    per = 1 + np.floor(share).astype(int)
    left = total - per.sum()
    if left > 0:  # largest remainders first
        per[np.argsort(-(share - np.floor(share)))[:left]] += 1
    return per


def rotation_minimising_frames(path: np.ndarray, tangents: np.ndarray, first: np.ndarray) -> np.ndarray:
    """(n, 3) reference vectors perpendicular to ``tangents`` that turn as
    little as possible along ``path`` (Wang et al.'s double reflection),
    starting from ``first`` (perpendicular to ``tangents[0]``)."""
    # plain floats: the recurrence is sequential, and numpy's per-call cost
    # on 3-vectors would dominate
    pts, tans = path.tolist(), tangents.tolist()
    r = [float(x) for x in first]
    out = [r]

    def dot(a, b):
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

    def reflect(v, n, c):
        k = 2.0 * dot(n, v) / c
        return [v[0] - k * n[0], v[1] - k * n[1], v[2] - k * n[2]]

    for i in range(len(pts) - 1):
        v1 = [pts[i + 1][j] - pts[i][j] for j in range(3)]
        c1 = dot(v1, v1)
        if c1 < 1e-300:
            out.append(r)
            continue
        r_l, t_l = reflect(r, v1, c1), reflect(tans[i], v1, c1)
        t = tans[i + 1]
        v2 = [t[j] - t_l[j] for j in range(3)]
        c2 = dot(v2, v2)
        r = r_l if c2 < 1e-300 else reflect(r_l, v2, c2)
        k = dot(r, t)
        r = [r[j] - k * t[j] for j in range(3)]
        norm = math.sqrt(dot(r, r))
        r = [x / norm for x in r]
        out.append(r)
    return np.array(out)
