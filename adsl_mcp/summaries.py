"""Scene summaries for agents: part boxes, joints, hierarchy, short text."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from adsl_mcp.models import AnchorSet, ErrorInfo, JointInfo, NodeInfo, PartBox, Verdict

if TYPE_CHECKING:
    from adsl.scene import Scene

_DIGITS = 4


def _v(a) -> tuple[float, float, float]:
    return tuple(round(float(x), _DIGITS) + 0.0 for x in a)  # + 0.0 drops -0.0


def part_boxes(scene: Scene) -> list[PartBox]:
    return [
        PartBox(
            path=p.path, link=p.link, kind=p.kind, min=_v(p.bounds[0]), max=_v(p.bounds[1]),
            size=_v(p.bounds[1] - p.bounds[0]), triangles=p.triangle_count,
        )
        for p in scene.parts
    ]


def joint_infos(scene: Scene) -> list[JointInfo]:
    return [
        JointInfo(
            name=j.name, type=j.joint_type, parent=j.parent, child=j.child, axis=_v(j.axis),
            origin=_v(j.origin[:3, 3]), limit=None if j.limit is None else (round(j.limit[0], 6), round(j.limit[1], 6)),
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
        center=_v(c), top=at(2, hi[2]), bottom=at(2, lo[2]), left=at(0, lo[0]), right=at(0, hi[0]),
        front=at(1, lo[1]), back=at(1, hi[1]),
    )


def nodes(scene: Scene, selector: str | None = None) -> list[NodeInfo]:
    """Every hierarchy node (containers and leaf parts) in tree order.

    ``selector`` keeps the nodes whose path matches the glob (per segment,
    ``**`` for any depth) and their descendants.
    """
    from adsl.checks.select import PathIndex

    leaves = {p.path: p for p in scene.parts}
    index = PathIndex(scene.paths, scene.label)  # node path -> the leaf parts under it, built once
    order = index.node_paths
    children: dict[str, list[str]] = {path: [] for path in order}
    for path in order:
        if "/" in path:
            children[path.rsplit("/", 1)[0]].append(path)
    out = []
    for path in order:
        if selector and not _selected(path, selector):
            continue
        under = [scene.parts[i] for i in index.leaves[path]]
        lo = np.min([p.bounds[0] for p in under], axis=0)
        hi = np.max([p.bounds[1] for p in under], axis=0)
        leaf = leaves.get(path)
        out.append(
            NodeInfo(
                path=path, label=scene.labels.get(path, ""), is_part=leaf is not None,
                link=leaf.link if leaf else None, kind=leaf.kind if leaf else None,
                children=children.get(path, []), min=_v(lo), max=_v(hi), size=_v(hi - lo),
                anchors=anchors(lo, hi), triangles=sum(p.triangle_count for p in under), parts=len(under),
            )
        )
    return out


def _selected(path: str, selector: str) -> bool:
    """``selector`` matches ``path`` or one of its ancestors (the checker's own glob rules)."""
    from adsl.checks.select import match_path

    segments = path.split("/")
    return any(match_path(selector, "/".join(segments[:i])) for i in range(1, len(segments) + 1))


def glob_match(path: str, selector: str) -> bool:
    """Per-segment glob with ``**`` spanning any number of segments."""
    from adsl.checks.select import match_path

    return match_path(selector, path)


def fmt_vec(v: Iterable[float]) -> str:
    return "(" + ", ".join(f"{float(x) + 0.0:.3f}" for x in v) + ")"  # + 0.0: no "-0.000"


def part_lines(boxes: list[PartBox], limit: int) -> list[str]:
    lines = [f"  {b.path} [{b.kind}, link {b.link}]: min {fmt_vec(b.min)} max {fmt_vec(b.max)}" for b in boxes[:limit]]
    if len(boxes) > limit:
        lines.append(f"  ... {len(boxes) - limit} more parts (inspect_asset lists them all)")
    return lines


def error_text(err: ErrorInfo) -> str:
    where = f" at line {err.line}" if err.line else ""
    lines = [f"{err.type}{where}: {err.message}"]
    if err.code:
        lines.append(f"    {err.line}: {err.code.rstrip()}")
    if err.hint:
        lines.append(f"hint: {err.hint}")
    return "\n".join(lines)


def verdict_lines(verdicts: list[Verdict], limit: int = 12) -> list[str]:
    lines = []
    for v in verdicts[:limit]:
        sev = f"{v.severity} " if v.severity and not v.passed else ""
        ident = f" [{v.id}]" if v.id else ""
        line = f"  {'PASS' if v.passed else 'FAIL'} {sev}{v.kind}{ident}: {v.message}"
        if not v.passed and v.hint:
            line += f"\n      fix: {v.hint}"
        lines.append(line)
    if len(verdicts) > limit:
        lines.append(f"  ... {len(verdicts) - limit} more (see structured content / report.json)")
    return lines
