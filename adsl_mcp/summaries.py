"""Scene summaries for agents: part boxes, joints, hierarchy, short text."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from adsl_mcp.models import AnchorSet, Checks, ErrorInfo, FailedCheck, JointInfo, NodeInfo, Verdict

if TYPE_CHECKING:
    from adsl.scene import Scene

_DIGITS = 4
PROSE_FIELDS = ("message", "hint")  # said in the text; structured content carries the rest of a verdict
MAX_LIST_ITEMS = 12  # longest list field kept in a failed check's data (the count says how many there were)
GROUP_MIN = 3  # sibling parts listed as one line when a long part list is summarised


def _v(a) -> tuple[float, float, float]:
    return tuple(round(float(x), _DIGITS) + 0.0 for x in a)  # + 0.0 drops -0.0


def joint_infos(scene: Scene) -> list[JointInfo]:
    return [
        JointInfo(
            name=j.name,
            type=j.joint_type,
            parent=j.parent,
            child=j.child,
            axis=_v(j.axis),
            origin=_v(j.origin[:3, 3]),
            limit=None if j.limit is None else (round(j.limit[0], 6), round(j.limit[1], 6)),
            initial=round(j.initial, 6),
        )
        for j in scene.joints
    ]


def anchors(lo: np.ndarray, hi: np.ndarray) -> AnchorSet:
    """Box anchors: the centre and the centre of each face (front is -y)."""
    c = (lo + hi) / 2

    def at(axis: int, value: float):
        p = c.copy()
        p[axis] = value
        return _v(p)

    return AnchorSet(
        center=_v(c),
        top=at(2, hi[2]),
        bottom=at(2, lo[2]),
        left=at(0, lo[0]),
        right=at(0, hi[0]),
        front=at(1, lo[1]),
        back=at(1, hi[1]),
    )


def nodes(
    scene: Scene, selector: str | None = None, offset: int = 0, limit: int | None = None
) -> tuple[list[NodeInfo], int]:
    """One page of the hierarchy nodes (containers and leaf parts) in tree order, and how many there are.

    ``selector`` keeps the nodes whose path matches the glob (per segment,
    ``**`` for any depth) and their descendants. Only the page is built
    (boxes, anchors, counts): a scene's node count is parts x depth, and
    a client asks for one page of it.
    """
    from adsl.select import PathIndex, matching_paths

    index = PathIndex(scene.paths, scene.label)  # node path -> the leaf parts under it, built once
    order = index.node_paths
    if selector:
        kept = set(matching_paths(selector, order))
        for path in order:  # and their descendants (parents come first in ``order``)
            if path not in kept and "/" in path and path.rsplit("/", 1)[0] in kept:
                kept.add(path)
        order = [path for path in order if path in kept]
    total = len(order)
    page = order[offset:] if limit is None else order[offset : offset + limit]
    wanted = set(page)
    children: dict[str, list[str]] = {path: [] for path in page}
    for path in index.node_paths:
        parent = path.rpartition("/")[0]
        if parent in wanted:
            children[parent].append(path)
    leaves = {p.path: p for p in scene.parts}
    lows = np.array([p.bounds[0] for p in scene.parts]).reshape(-1, 3)
    highs = np.array([p.bounds[1] for p in scene.parts]).reshape(-1, 3)
    triangles = np.array([p.triangle_count for p in scene.parts])
    out = []
    for path in page:
        under = list(index.leaves[path])
        lo, hi = lows[under].min(axis=0), highs[under].max(axis=0)
        leaf = leaves.get(path)
        out.append(
            NodeInfo(
                path=path,
                label=scene.labels.get(path, ""),
                is_part=leaf is not None,
                link=leaf.link if leaf else None,
                kind=leaf.kind if leaf else None,
                children=children[path],
                min=_v(lo),
                max=_v(hi),
                size=_v(hi - lo),
                anchors=anchors(lo, hi),
                triangles=int(triangles[under].sum()),
                parts=len(under),
            )
        )
    return out, total


def glob_match(path: str, selector: str) -> bool:
    """Per-segment glob with ``**`` spanning any number of segments."""
    from adsl.select import match_path

    return match_path(selector, path)


def fmt_vec(v: Iterable[float]) -> str:
    return "(" + ", ".join(f"{float(x) + 0.0:.3f}" for x in v) + ")"  # + 0.0: no "-0.000"


def box(bounds) -> list[list[float]]:
    """A [min, max] world box without float noise (4 decimals, as everywhere in replies)."""
    return [list(_v(bounds[0])), list(_v(bounds[1]))]


def part_lines(scene: Scene, limit: int) -> list[str]:
    """One line per part with its box; past ``limit`` parts, siblings are summed up as groups.

    The link is named only when the asset has more than one. When even the
    groups do not fit in ``limit`` lines, the rest is counted and left to
    inspect_asset.
    """
    parts = scene.parts
    linked = len({p.link for p in parts}) > 1
    if len(parts) <= limit:
        rows = [(p.path, p.kind + (f", link {p.link}" if linked else ""), p.bounds[0], p.bounds[1]) for p in parts]
    else:
        rows = _grouped_rows(parts, linked, limit)
    lines = [f"  {path} [{tag}]: min {fmt_vec(lo)} max {fmt_vec(hi)}" for path, tag, lo, hi in rows[:limit]]
    if len(rows) > limit:
        rest = rows[limit:]
        lines.append(f"  ... {len(rest)} more line(s) of parts; inspect_asset(part=...) lists every part")
    elif len(parts) > limit:
        lines.append("  (siblings summed up as path/*; inspect_asset(part='path/*') lists each part)")
    return lines


def picture_lines(scene: Scene) -> list[str]:
    """What the pictures cover, in one line, and a warning per decal that covers no
    face at all (wrong ``side``, or ``size``/``center`` off the shape): a miss the
    views may hide. Decals are told apart by picture and placement kind."""
    textured = [p for p in scene.parts if p.textures]
    if not textured:
        return []
    from adsl.textures import textured_pieces

    shown, decals = 0, {}
    for part in textured:
        _, pieces = textured_pieces(part.vertices, part.faces, part.textures)
        shown += bool(pieces)
        hit = {id(t) for t, *_ in pieces}
        for t in part.textures:
            if t.decal:
                key = (id(t.picture), t.projection, round(t.turns, 6))
                entry = decals.setdefault(key, [t, [], False])
                entry[1].append(part.path)
                entry[2] = entry[2] or id(t) in hit
    lines = [f"pictures: shown on {shown} of {len(textured)} parts that carry one"]
    for t, paths, covered in decals.values():
        if not covered:
            h, w = t.picture.shape[:2]
            where = "around the axis" if t.projection == "cylindrical" else "on the faces turned toward its side"
            lines.append(
                f"  warning: a {w} x {h} px decal covers no face of {', '.join(paths[:3])}"
                f"{' and more' if len(paths) > 3 else ''}: it goes {where}, within its size and centre; "
                "check side=, size= and center="
            )
    return lines


def _grouped_rows(parts: Sequence[Any], linked: bool, limit: int) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """Rows of (path, tag, min, max), the largest sibling groups summed up first until ``limit`` rows
    are enough: groups of one size go together, so like rows (of books, of slats) read alike."""
    siblings: dict[str, list[Any]] = {}
    for p in parts:
        siblings.setdefault(p.path.rpartition("/")[0], []).append(p)
    collapsed: set[str] = set()
    rows = len(parts)
    for size in sorted({len(g) for g in siblings.values() if len(g) >= GROUP_MIN}, reverse=True):
        if rows <= limit:
            break
        same = [parent for parent, g in siblings.items() if len(g) == size]
        collapsed.update(same)
        rows -= len(same) * (size - 1)
    out, done = [], set()
    for p in parts:
        parent = p.path.rpartition("/")[0]
        if parent not in collapsed:
            out.append((p.path, p.kind + (f", link {p.link}" if linked else ""), p.bounds[0], p.bounds[1]))
        elif parent not in done:
            done.add(parent)
            out.append(_group_row(parent, siblings[parent], linked))
    return out


def _group_row(parent: str, group: Sequence[Any], linked: bool) -> tuple[str, str, np.ndarray, np.ndarray]:
    kinds = {q.kind for q in group}
    links = {q.link for q in group}
    tag = f"{len(group)} parts" + (f", {next(iter(kinds))}" if len(kinds) == 1 else "")
    if linked:
        tag += f", link {next(iter(links))}" if len(links) == 1 else f", {len(links)} links"
    lo = np.min([q.bounds[0] for q in group], axis=0)
    hi = np.max([q.bounds[1] for q in group], axis=0)
    return (f"{parent}/*" if parent else "*", tag, lo, hi)


def joint_lines(joints: Iterable[JointInfo]) -> list[str]:
    """``joint lid: revolute base -> lid at (...), axis (...), limit [lo, hi], initial q``."""
    from adsl.scene import ROOT_LINK

    lines = []
    for j in joints:
        lim = f", limit [{j.limit[0]:.4g}, {j.limit[1]:.4g}]" if j.limit else ""
        rest = f", initial {j.initial:.4g}" if j.initial else ""
        # origin and axis are in the parent link's frame: on a nested joint that is not the program's numbers
        frame = f" in {j.parent}'s frame" if j.parent != ROOT_LINK else ""
        lines.append(
            f"joint {j.name}: {j.type} {j.parent} -> {j.child} at {fmt_vec(j.origin)}{frame}, "
            f"axis {fmt_vec(j.axis)}{lim}{rest}"
        )
    return lines


def error_text(err: ErrorInfo) -> str:
    where = f" at line {err.line}" if err.line else ""
    lines = [f"{err.type}{where}: {err.message}"]
    if err.code:
        lines.append(f"    {err.line}: {err.code.rstrip()}")
    if err.hint:
        lines.append(f"hint: {err.hint}")
    return "\n".join(lines)


def check_name(v: Verdict, index: int | None) -> str:
    """How a check is named in replies: its id, else ``kind#i`` (the i-th constraint sent)."""
    if v.id:
        return v.id
    return f"{v.kind}#{index}" if index is not None else v.kind


def named(verdicts: Sequence[Verdict], constraints: int | None = None) -> list[tuple[str, Verdict]]:
    """Each verdict with the name replies use for it.

    ``constraints``: how many of the verdicts, at the end, answer constraints
    the caller sent (the rest are default checks), so an unnamed one is
    called by the index of its constraint.
    """
    first = max(0, len(verdicts) - constraints) if constraints is not None else None
    return [(check_name(v, i - first if first is not None and i >= first else None), v) for i, v in enumerate(verdicts)]


def failures(checks: Sequence[tuple[str, Verdict]]) -> list[tuple[str, Verdict]]:
    """The failed ones, errors first (the order the text and ``Checks.failed`` share)."""
    return sorted(((n, v) for n, v in checks if not v.passed), key=lambda nv: nv[1].severity == "warning")


def tally(checks: Sequence[tuple[str, Verdict]]) -> Checks:
    """Passed checks by name; failed ones with their data but not their prose.

    Generic over the checker's verdict fields: only ``PROSE_FIELDS`` (in the
    text) and ``passed`` (the list says it) are left out; long lists are cut
    to ``MAX_LIST_ITEMS`` with a ``<field>_total`` count.
    """
    failed = []
    for name, v in failures(checks):
        data = {
            k: _brief(val)
            for k, val in v.model_dump(exclude={"passed", "id", *PROSE_FIELDS}).items()
            if val is not None and val != [] and val != {}
        }
        for key, val in list(data.items()):
            if isinstance(val, list) and len(val) > MAX_LIST_ITEMS and not _is_vector(val):
                data[key], data[f"{key}_total"] = val[:MAX_LIST_ITEMS], len(val)
        failed.append(FailedCheck(id=name, **data))
    return Checks(
        passed=not any(f.severity == "error" for f in failed),
        total=len(checks),
        passed_ids=[n for n, v in checks if v.passed],
        failed=failed,
    )


def noted(checks: Sequence[tuple[str, Verdict]]) -> list[tuple[str, Verdict]]:
    """Passed checks that still have something to say (a hint such as "this cannot fail")."""
    return [(n, v) for n, v in checks if v.passed and v.hint]


def _brief(value: Any) -> Any:
    """Floats to 6 significant digits (the checker's noise is not data)."""
    if isinstance(value, float):
        return float(f"{value:.6g}")
    if isinstance(value, list):
        return [_brief(x) for x in value]
    if isinstance(value, dict):
        return {k: _brief(x) for k, x in value.items()}
    return value


def _is_vector(value: list) -> bool:
    return len(value) <= 4 and all(isinstance(x, (int, float)) for x in value)


def checks_head(checks: Checks) -> str:
    """``5/6 passed; 1 error, 2 warnings`` without repeating any message."""
    errors = sum(f.severity == "error" for f in checks.failed)
    warnings = len(checks.failed) - errors
    words = [f"{n} {w}{'s' if n != 1 else ''}" for n, w in ((errors, "error"), (warnings, "warning")) if n]
    return f"{len(checks.passed_ids)}/{checks.total} passed" + (f"; {', '.join(words)}" if words else "")


def verdict_lines(
    verdicts: Sequence[Verdict | tuple[str, Verdict]], limit: int = 12, *, rest: str = "report.json has them all"
) -> list[str]:
    """``FAIL error kind [name]: message`` and its fix, for at most ``limit`` verdicts
    (given as verdicts, or as the (name, verdict) pairs of ``named``)."""
    lines = []
    for item in verdicts[:limit]:
        name, v = item if isinstance(item, tuple) else (item.id, item)
        sev = f"{v.severity} " if v.severity and not v.passed else ""
        ident = f" [{name}]" if name else ""
        line = f"  {'PASS' if v.passed else 'FAIL'} {sev}{v.kind}{ident}: {v.message}"
        if v.hint:
            line += f"\n      {'note' if v.passed else 'fix'}: {v.hint}"
        lines.append(line)
    if len(verdicts) > limit:
        lines.append(f"  ... {len(verdicts) - limit} more ({rest})")
    return lines
