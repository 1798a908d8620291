"""Exact rigid moves behind repair hints: how far a part must travel along a
direction to meet something, or to come out of something, measured on the
solids (coal distances, manifold3d intersections), never on boxes.

A box-based hint fails on nested and hollow parts: "place the spoke against
the shade's box" lifts it out of the lamp, "push the drawer against the
cavity's box" moves it through a wall. These moves are searched on the real
surfaces, and a move is only offered when, after it, the part still touches
what it touched and sits in nothing new.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adsl.checks.hints import NO_SAFE_FIX, Hint, drop_hint, with_fix
from adsl.checks.kinematics import moving_links

__all__ = ["Move", "advance", "clear_overlap", "overlap_after", "reach", "touches_after"]

_ADVANCE_STEPS = 64  # conservative-advancement iterations before giving up
_SCAN_STEPS = 16  # coarse samples along a clearing direction before bisecting
_BISECTIONS = 18  # halvings of a clearing distance (to 4e-6 of the search range)
AXIS_DIRECTIONS = {name: np.array(v, dtype=float) for name, v in (
    ("-z", (0, 0, -1)), ("+z", (0, 0, 1)), ("-x", (-1, 0, 0)), ("+x", (1, 0, 0)),
    ("-y", (0, -1, 0)), ("+y", (0, 1, 0)))}  # fmt: skip


@dataclass(frozen=True)
class Move:
    """A translation of ``path`` (a leaf or a container) by ``offset``."""

    path: str
    offset: tuple[float, float, float]

    def code(self, scene=None) -> str:
        """The statement that applies it to the program's ``scene``. The
        offset is measured at the initial pose; with ``scene``, it is turned
        into the construction frame the program builds in (a part on a link
        posed by a joint's ``initial`` value moves by the unturned offset)."""
        offset = np.asarray(self.offset, dtype=float)
        if scene is not None:
            offset = construction_rotation(scene, self.path).T @ offset
        return move_statement(self.path, offset)


def construction_rotation(scene, path: str) -> np.ndarray:
    """The rotation from construction to initial pose of the link that holds
    the node at ``path`` (its parent's link: a jointed node moves with its
    joint, so only the links above it turn the offset)."""
    if not scene.joints or not any(j.initial for j in scene.joints):
        return np.eye(3)
    parent = path.rpartition("/")[0]
    best = None
    for link in scene.links:  # the deepest link whose node contains the parent
        p = link.path
        if p == "" or parent == p or parent.startswith(p + "/"):
            if best is None or len(p) > len(best.path):
                best = link
    if best is None:
        return np.eye(3)
    zero = scene.link_frames({j.name: 0.0 for j in scene.joints})[best.name]
    now = scene.link_frames(None)[best.name]
    return (now @ np.linalg.inv(zero))[:3, :3]


def reach(path: str) -> str:
    """How any program reaches a part: through its root, ``scene["books/row/part_3"]``
    (a loop or a layout leaves no variable holding it)."""
    return f"scene[{path!r}]"


def _vec(v) -> tuple[float, ...]:
    return tuple(round(float(x), 6) + 0.0 for x in v)


def move_statement(path: str, offset) -> str:
    """``scene.move_part(path, offset)``: moves it in place, its joints and children along."""
    return f"scene.move_part({path!r}, {_vec(offset)})"


def scale_statement(path: str, scale, center) -> str:
    """``scene.resize_part(path, scale, center=...)``: a small resize in place."""
    return f"scene.resize_part({path!r}, {_vec(scale)}, center={_vec(center)})"


def joint_statement(name: str, limit: tuple[float, float] | None = None, *, axis=None) -> str:
    """``scene["cabinet"].joints["drawer"].limit = (lo, hi)`` (or ``.axis = (x, y, z)``, in the
    parent's frame as the joint stores it): a joint edited in place."""
    head, _, short = name.rpartition("/")
    joint = f"{reach(head) if head else 'scene'}.joints[{short!r}]"
    if axis is not None:
        return f"{joint}.axis = {tuple(round(float(v), 6) + 0.0 for v in axis)}"
    lo, hi = math.ceil(float(limit[0]) * 1e4) / 1e4, math.floor(float(limit[1]) * 1e4) / 1e4  # toward rest
    return f"{joint}.limit = ({lo:g}, {hi:g})"


def _moved(geo, i: int, offset: np.ndarray):
    import coal

    d = geo._delta.get(i)
    rot = np.eye(3) if d is None else d[:3, :3]
    trans = (np.zeros(3) if d is None else d[:3, 3]) + offset
    return coal.Transform3s(np.ascontiguousarray(rot), np.ascontiguousarray(trans))


def group_distance_after(geo, movers, targets, offset: np.ndarray) -> float:
    """Exact surface distance between ``movers`` shifted by ``offset`` and ``targets``."""
    import coal

    best = np.inf
    boxes = geo.bounds
    for i in movers:
        lo, hi = boxes[i, 0] + offset, boxes[i, 1] + offset
        gap = np.maximum(0.0, np.maximum(boxes[targets, 0] - hi, lo - boxes[targets, 1]))
        lower = np.sqrt((gap**2).sum(axis=1))
        for k in np.argsort(lower):
            if lower[k] >= best:
                break
            j = int(targets[k])
            res = coal.DistanceResult()
            d = coal.distance(geo._bvh(i), _moved(geo, i, offset), geo._bvh(j), geo._transform(j),
                              coal.DistanceRequest(), res)  # fmt: skip
            best = min(best, max(float(d), 0.0))
    return float(best)


def advance(geo, movers, targets, direction: np.ndarray, limit: float, tol: float) -> float | None:
    """How far ``movers`` travel along ``direction`` until they meet
    ``targets`` (within ``tol / 4``), by conservative advancement: a step
    never exceeds the current distance, so the path never passes through a
    surface. None when nothing is met within ``limit``."""
    movers = np.asarray(list(movers), dtype=np.int64)
    targets = np.asarray([j for j in targets if j not in set(movers.tolist())], dtype=np.int64)
    if not len(movers) or not len(targets):
        return None
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    # only targets the swept boxes could reach
    lo, hi = geo.bounds[movers, 0].min(axis=0), geo.bounds[movers, 1].max(axis=0)
    swept_lo = np.minimum(lo, lo + d * limit) - tol
    swept_hi = np.maximum(hi, hi + d * limit) + tol
    near = ((geo.bounds[targets, 0] <= swept_hi) & (geo.bounds[targets, 1] >= swept_lo)).all(axis=1)
    targets = targets[near]
    if not len(targets):
        return None
    t, touched, step = 0.0, None, tol
    graze = (tol**3) * 1e-3  # an overlap below this is surfaces sliding past each other, not a landing
    length = float(np.abs((hi - lo) @ d))  # a step no longer than the movers cannot jump over anything
    for _ in range(_ADVANCE_STEPS):
        dist = group_distance_after(geo, movers, targets, t * d)
        if dist <= tol / 4:
            if overlap_after(geo, movers, targets, (t + step) * d) > graze:
                return _last_free(geo, movers, targets, d, t, t + step, graze)
            # touching, but free to go on: a zero-clearance opening (a trackpad into its flush pocket) leads
            # to a landing further on; a face sliding over another (a cube over a table's edge) to none,
            # and then the first touch is the answer
            touched = t if touched is None else touched
            t += step
            step = min(2 * step, max(length, tol))
        else:
            t += dist
        if t > limit:
            break
    return touched


def _last_free(geo, movers, targets, d: np.ndarray, free: float, blocked: float, graze: float) -> float:
    """The travel in ``[free, blocked]`` where the movers start to overlap (bisection on the volume)."""
    if overlap_after(geo, movers, targets, free * d) > graze:
        return free
    for _ in range(_BISECTIONS):
        mid = (free + blocked) / 2
        free, blocked = (free, mid) if overlap_after(geo, movers, targets, mid * d) > graze else (mid, blocked)
    return free


SWEEP_SAMPLES = 9  # poses per joint at which a repair move must not add a collision


def sweeps_clear(geo, movers, offset: np.ndarray, tol: float) -> bool:
    """After the move, no joint drives a part of another link into the moved
    parts more than before it (a trackpad pulled up out of its pocket would
    stop the lid closing), over both limits and poses between. Joints that
    move the movers themselves are left out (the offset would turn with them)."""
    scene = geo.scene
    mine = {scene.parts[i].link for i in movers}
    for j in scene.joints:
        if j.joint_type == "fixed" or mine & moving_links(scene, j):
            continue
        if j.limit is not None:
            qs = np.linspace(j.limit[0], j.limit[1], SWEEP_SAMPLES)
        else:
            qs = j.initial + np.linspace(0, 2 * np.pi, SWEEP_SAMPLES, endpoint=False)
        moved = moving_links(scene, j)
        others = [k for k, p in enumerate(scene.parts) if p.link in moved and geo.valid[k]]
        for q in qs:
            posed = geo.at({j.name: float(q)})
            if (
                overlap_after(posed, movers, others, offset)
                > overlap_after(posed, movers, others, np.zeros(3)) + tol**3
            ):
                return False
    return True


def overlap_after(geo, movers, others, offset: np.ndarray) -> float:
    """Interpenetration volume of ``movers`` shifted by ``offset`` with ``others``."""
    total = 0.0
    for i in movers:
        lo, hi = geo.bounds[i, 0] + offset, geo.bounds[i, 1] + offset
        for j in others:
            if j == i or (np.minimum(hi, geo.bounds[j, 1]) - np.maximum(lo, geo.bounds[j, 0]) <= 0).any():
                continue
            total += float((geo.manifold(i).translate(list(map(float, offset))) ^ geo.manifold(j)).volume())
    return total


def clear_overlap(geo, movers, obstacles, direction: np.ndarray, tol: float) -> float | None:
    """The shortest travel along ``direction`` after which ``movers`` no
    longer interpenetrate ``obstacles`` (bisection on the exact intersection
    volume, searched up to the size of both along the direction)."""
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    movers, obstacles = list(movers), list(obstacles)
    size = geo.union_bounds(movers + obstacles)
    span = float(np.abs((size[1] - size[0]) @ d)) + tol
    eps = tol**3

    def clear(t: float) -> bool:
        return overlap_after(geo, movers, obstacles, t * d) <= eps

    if clear(0.0):
        return None
    # the first clear place on a coarse scan, then bisection: far along, the part may run into the
    # obstacle's other side (a spoon slid back into its tray meets the far wall)
    steps = np.linspace(0.0, span, _SCAN_STEPS + 1)[1:]
    ok = next((float(t) for t in steps if clear(float(t))), None)
    if ok is None:
        return None
    bad = ok - span / _SCAN_STEPS
    for _ in range(_BISECTIONS):
        mid = (ok + bad) / 2
        ok, bad = (mid, bad) if clear(mid) else (ok, mid)
    return ok


def touches_after(geo, movers, others, offset: np.ndarray, tol: float) -> bool:
    return group_distance_after(geo, list(movers), np.asarray(list(others), dtype=np.int64), offset) <= tol


# -- repair plans ---------------------------------------------------------------
def _fmt(x: float, tol: float) -> str:
    from adsl.checks.hints import fmt

    return fmt(x, tol)


def _touching(geo, leaves, tol: float) -> list[int]:
    """Parts other than ``leaves`` whose surfaces are within tol of them."""
    mine = set(leaves)
    out = set()
    for i, j in geo.near_pairs(list(leaves), range(geo.n), margin=tol):
        for a, b in ((i, j), (j, i)):
            if a in mine and b not in mine and geo.distance(a, b) <= geo.contact_tol(a, b, tol):
                out.add(b)
    return sorted(out)


def _landed_on(geo, movers, targets, offset: np.ndarray, tol: float) -> int | None:
    best, who = np.inf, None
    for j in targets:
        d = group_distance_after(geo, movers, np.array([j]), offset)
        if d < best:
            best, who = d, j
    return who if best <= tol else None


def floating_plan(
    geo, tol: float, movers: list[int], path: str, main: list[int], ground: bool, label: str | None = None
) -> tuple[str, Move | None]:
    """The repair of a floating piece, from the solids: its nearest
    neighbour first, and on that side the surface it would rest on (a drop
    straight down when something of the main piece lies under it within a
    few gaps, as a drawer over its cavity's floor), else the move that closes
    the gap to the nearest part; the floor only when it is nearer than any part."""
    dist, pair = geo.group_distance(movers, main)
    if pair is None:
        return Hint(f"Attach it to the main body ({NO_SAFE_FIX}: nothing to measure against)."), None
    nearest = geo.scene.parts[pair[1]].path
    what = label or path
    floor = float(geo.union_bounds(movers)[0, 2]) if ground else np.inf
    if 0 < floor < dist - tol:
        move = Move(path, (0.0, 0.0, -floor))
        return with_fix(f"{what} is nearest the floor ({_fmt(floor, tol)} above it; the nearest part, {nearest}, is "
                        f"{_fmt(dist, tol)} away): rest it on the floor", move.code(geo.scene)), move  # fmt: skip
    main_arr = np.asarray(main, dtype=np.int64)
    down = advance(geo, movers, main_arr, AXIS_DIRECTIONS["-z"], 4 * dist + tol, tol)
    if down is not None and not sweeps_clear(geo, movers, np.array([0.0, 0.0, -down]), tol):
        down = None  # resting there would be in a moving part's way
    if down is not None:
        offset = np.array([0.0, 0.0, -down])
        onto = _landed_on(geo, movers, main_arr, offset, tol)
        where = geo.scene.parts[onto].path if onto is not None else nearest
        move = Move(path, tuple(offset))
        side = "" if where == nearest else f" (the nearest part, {nearest}, is {_fmt(dist, tol)} away at its side)"
        return with_fix(f"{what} floats {_fmt(down, tol)} above {where}{side}: rest it on {where}'s surface "
                        f"(in a program, {drop_hint(path, where, 2, False)})", move.code(geo.scene)), move  # fmt: skip
    closing = geo.closing_move(*pair)
    n = float(np.linalg.norm(closing))
    if n > 0:
        t = advance(geo, movers, main_arr, closing / n, 2 * dist + tol, tol)
        if t is not None and sweeps_clear(geo, movers, closing / n * t, tol):
            move = Move(path, tuple(closing / n * t))
            return with_fix(f"{what} is {_fmt(dist, tol)} from {nearest}, the nearest part of the main piece: "
                            f"move it against {nearest}", move.code(geo.scene)), move  # fmt: skip
    return Hint(
        f"{what} is {_fmt(dist, tol)} from {nearest}, the nearest part of the main piece, and no straight "
        f"move brings it there ({NO_SAFE_FIX}): move or reshape it against {nearest}."
    ), None


def penetration_plan(
    geo, tol: float, a: tuple[str, list[int]], b: tuple[str, list[int]], movable_b: bool = True
) -> tuple[str, Move | None]:
    """The shortest exact move that pulls one part out of the other without
    running it into a third part or detaching it from anything it touched
    (a book in a row moves along the row, never out through the side panel
    or off the shelf); else shortening the part where it pokes in."""
    depth = max((geo.overlap(i, j)[1] for i in a[1] for j in b[1] if i != j), default=0.0)
    options = []
    for (path, mover), (other_path, obstacle) in ((a, b), (b, a)) if movable_b else ((a, b),):
        touched = [j for j in _touching(geo, mover, tol) if j not in obstacle]
        others = [j for j in range(geo.n) if j not in mover and j not in obstacle and geo.valid[j]]
        before = overlap_after(geo, mover, others, np.zeros(3))
        for name, d in AXIS_DIRECTIONS.items():
            t = clear_overlap(geo, mover, obstacle, d, tol)
            if t is None:
                continue
            offset = d * t
            slack = tol + float(geo.deviation[mover].max(initial=0.0))
            box = geo.union_bounds(mover)
            own = 0.5 * float(np.abs((box[1] - box[0]) @ d)) if mover is a[1] else 0.0  # the smaller part only
            reach = max(2 * depth, own) + tol
            start = overlap_after(geo, mover, obstacle, np.zeros(3))
            ok = (t <= reach  # a slide far out sideways (more than half the part) is not a repair
                  # nor a path through the obstacle's material (a spoon out through the tray's floor)
                  and all(overlap_after(geo, mover, obstacle, d * t * f) <= start + tol**3 for f in (0.25, 0.5, 0.75))
                  and all(group_distance_after(geo, mover, np.array([j]), offset) <= slack + geo.deviation[j]
                          for j in touched)
                  and overlap_after(geo, mover, others, offset) <= before + tol**3)  # fmt: skip
            options.append((t, ok, name, path, other_path, mover, offset))
    # the shortest move, the smaller part's when the two are about as short (coffee up, not the mug down)
    order = sorted((o for o in options if o[1]), key=lambda o: o[0] - (tol if o[3] == a[0] else 0.0))
    clear = (o for o in order if sweeps_clear(geo, o[5], o[6], tol))
    valid = [o for o in [next(clear, None)] if o is not None]
    if valid:
        t, _, name, path, other_path, _, offset = valid[0]
        move = Move(path, tuple(offset))
        return with_fix(
            f"Pull {path} out of {other_path} along {name} by {_fmt(t, tol)} (the shortest move that "
            "clears it without running into another part or leaving what it rests on)",
            move.code(geo.scene),
        ), move
    mine = [o for o in options if o[3] == a[0]]
    if mine:
        t, _, name, path, other_path, mover, offset = min(mine, key=lambda o: o[0])
        box = geo.union_bounds(mover)
        k = "xyz".index(name[1])
        ext = float(box[1, k] - box[0, k])
        if 0 < t < 0.5 * ext:
            scale = [1.0, 1.0, 1.0]
            scale[k] = (ext - t) / ext
            centre = box.mean(axis=0)
            centre[k] = box[0, k] if name[0] == "-" else box[1, k]  # keep the face away from the overlap
            m = np.eye(4)
            m[:3, :3], m[:3, 3] = np.diag(scale), centre - np.asarray(scale) * centre
            shrunk = sum(
                float((geo.manifold(i).transform(m[:3]) ^ geo.manifold(j)).volume())
                for i in mover
                for j in b[1]
                if i != j
            )
            if shrunk > tol**3:  # a curved part shortened along one axis may still poke in
                return Hint(
                    f"No single move or resize pulls {a[0]} out of {b[0]} without hitting or leaving "
                    f"another part ({NO_SAFE_FIX}): reshape one of them where they meet."
                ), None
            return with_fix(f"{path} pokes {_fmt(t, tol)} into {other_path} and no move clears it without "
                            "hitting or leaving another part: shorten it there by that much",
                            scale_statement(path, scale, centre)), None  # fmt: skip
    return Hint(
        f"No single move pulls {a[0]} out of {b[0]} without hitting or leaving another part "
        f"({NO_SAFE_FIX}): make one of them smaller where they meet, or union them."
    ), None
