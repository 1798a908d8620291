"""Walks over an asset tree, and the values they derive (cached in :mod:`adsl.derived`).

The walks only read a tree; :mod:`adsl.asset` owns it and every edit of it.
``walk_posed`` is the one place that poses a tree at its initial joint
values: leaves, bounds, boolean solids and the evaluated Scene all use it.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from adsl import derived
from adsl.errors import DslArgumentError

if TYPE_CHECKING:
    from adsl.asset import Asset
    from adsl.joints import Joint

__all__ = ["Posed", "box_center", "children_of", "exact_box", "iter_nodes", "posed_leaves", "walk_posed"]


def children_of(node: Asset) -> dict[str, Asset]:
    """Every direct child by name, parts first then joint children (read from
    the tree itself, so a subclass attribute named ``children`` cannot hide one)."""
    return {**node._parts, **{n: j.child for n, j in node._joints.items()}}


def iter_nodes(node: Asset, *, joints: bool = True) -> Iterable[Asset]:
    """Depth-first pre-order over a subtree (operands and joint children included)."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        kids = list(n._parts.values())
        if joints:
            kids += [j.child for j in n._joints.values()]
        stack.extend(reversed(kids))


class Posed(NamedTuple):
    """One node met by :func:`walk_posed`."""

    node: Asset
    path: tuple[str, ...]  # names from the walk's root
    pose: np.ndarray | None  # its move at the initial joint values (None: not moved)
    joint: Joint | None  # the joint it hangs from, when it is a joint child


def walk_posed(root: Asset) -> Iterator[Posed]:
    """The tree at its initial pose, depth first: a node, then its parts, then
    its joint children; boolean operands stay inside their boolean. The one
    place that poses a tree (bounds, solids and the Scene all use it)."""
    stack = [Posed(root, (), None, None)]
    while stack:
        visit = stack.pop()
        yield visit
        node, path, pose = visit.node, visit.path, visit.pose
        if node._leaf is not None and node._leaf.boolean_mode is not None:
            continue
        kids = [Posed(c, (*path, n), pose, None) for n, c in node._parts.items()]
        for name, joint in node._joints.items():
            move = joint.motion_matrix(joint.initial)
            kids.append(Posed(joint.child, (*path, name), move if pose is None else pose @ move, joint))
        stack.extend(reversed(kids))


def posed_leaves(node: Asset) -> list[tuple[Asset, np.ndarray | None]]:
    """Every leaf solid below ``node`` with its initial-pose move (``None``
    when not moved). Boolean operands are inside their boolean."""
    return derived.memo(
        node, derived.LEAVES, lambda: [(v.node, v.pose) for v in walk_posed(node) if v.node._leaf is not None]
    )


def exact_box(node: Asset) -> np.ndarray | None:
    """The exact (2, 3) read-only box of every solid below ``node``, or None when there is none."""

    def compute():
        boxes = [b for b in (leaf._leaf.leaf_bounds(leaf, pose) for leaf, pose in posed_leaves(node)) if b is not None]
        if not boxes:
            return None
        arr = np.array(boxes)
        out = np.stack([arr[:, 0].min(axis=0), arr[:, 1].max(axis=0)])
        out.setflags(write=False)
        return out

    return derived.memo(node, derived.BOUNDS, compute)


def box_center(node: Asset) -> np.ndarray:
    b = exact_box(node)
    if b is None:
        raise DslArgumentError(
            f"shape_center: {node._label!r} has no geometry (an empty Asset or an empty boolean "
            f"result); attach a primitive before querying or placing it"
        )
    return (b[0] + b[1]) / 2
