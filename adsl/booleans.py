"""Constructive solid geometry: union, intersection, difference, xor.

A boolean node is **one solid** (one leaf part of the Scene). Its operands
stay attached as parts (``op_0``, ``op_1``, ... and ``base`` for a
difference) for inspection; the solid itself is evaluated by manifold3d on
first use and cached.
"""

from __future__ import annotations

from adsl.asset import Asset, ensure_asset
from adsl.csg import BooleanLeaf
from adsl.errors import DslTypeError

__all__ = ["boolean_union", "boolean_intersection", "boolean_difference", "boolean_xor"]

_LABELS = {
    "union": "BooleanUnion",
    "intersection": "BooleanIntersection",
    "difference": "BooleanDifference",
    "xor": "BooleanXor",
    "hull": "Hull",  # adsl.profile_solids.hull
}


def _boolean(mode: str, named: list[tuple[str, Asset]]) -> Asset:
    node = Asset(_LABELS[mode])
    for name, shape in named:
        node.attach_part(name, shape)
    node._set_leaf(BooleanLeaf(mode))  # after attaching: boolean nodes refuse new parts
    return node


def _operands(func: str, shapes: tuple, minimum: int) -> list[Asset]:
    if len(shapes) == 1 and isinstance(shapes[0], (list, tuple)):
        shapes = tuple(shapes[0])  # boolean_union([a, b, c]) reads naturally too
    if len(shapes) < minimum:
        raise DslTypeError(f"{func}: needs at least {minimum} shape(s), got {len(shapes)}")
    return [ensure_asset(s, func, f"shapes[{i}]") for i, s in enumerate(shapes)]


def boolean_union(*shapes: Asset) -> Asset:
    """One solid covering every operand (parts ``op_0``, ``op_1``, ...)."""
    ops = _operands("boolean_union", shapes, 1)
    return _boolean("union", [(f"op_{i}", s) for i, s in enumerate(ops)])


def boolean_intersection(*shapes: Asset) -> Asset:
    """One solid: the volume common to every operand."""
    ops = _operands("boolean_intersection", shapes, 1)
    return _boolean("intersection", [(f"op_{i}", s) for i, s in enumerate(ops)])


def boolean_difference(base: Asset, *subtractors: Asset) -> Asset:
    """One solid: ``base`` minus every subtractor (parts ``base``, ``op_0``, ...)."""
    ops = _operands("boolean_difference", (base, *subtractors), 1)
    named = [("base", ops[0])] + [(f"op_{i}", s) for i, s in enumerate(ops[1:])]
    return _boolean("difference", named)


def boolean_xor(*shapes: Asset) -> Asset:
    """One solid: the points inside an odd number of operands (two operands:
    the symmetric difference)."""
    ops = _operands("boolean_xor", shapes, 1)
    return _boolean("xor", [(f"op_{i}", s) for i, s in enumerate(ops)])
