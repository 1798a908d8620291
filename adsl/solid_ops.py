"""What the operators on whole solids share (rounding, blending, smoothing, deforming).

An operator takes any shape, reads its solids as one manifold in the shape's
own frame (every leaf, booleans evaluated, joint children at ``initial``) and
returns one new solid leaf, a :class:`adsl.profile_solids.SolidLeaf`: bounds,
anchors, booleans, checks, renders and exports treat it like an extrusion.
Its mesh is rebuilt per tolerance from the input's mesh at that tolerance, and
its box is the box of that mesh at the default tolerance (flat and straight
parts exact, like every other mesh solid).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from manifold3d import Error, Manifold

from adsl.asset import Asset, ensure_asset
from adsl.errors import DslArgumentError
from adsl.profile_solids import MeshBody, SolidLeaf

__all__ = ["frozen", "operated", "shape_manifold", "size_of"]


def shape_manifold(shape: Asset, tolerance: float, func: str) -> Manifold:
    """Every solid of ``shape`` unioned into one manifold, in the shape's frame."""
    from adsl.booleans import boolean_union
    from adsl.csg import boolean_solid

    node = boolean_union(shape)  # a copy of ``shape`` when it already has a parent; inputs never move
    man = boolean_solid(node, tolerance).manifold
    if man.is_empty():
        raise DslArgumentError(f"{func}: {shape.label!r} has no solid to work on (an empty Asset or boolean)")
    return man


def frozen(shape: Asset, func: str) -> Asset:
    """A private copy of ``shape``: an operator's result must not change when the program edits its input later."""
    return ensure_asset(shape, func).copy()


def size_of(man: Manifold) -> float:
    """The largest edge of the manifold's box (the scale tolerances are relative to)."""
    b = np.asarray(man.bounding_box())
    return float((b[3:] - b[:3]).max())


def operated(
    kind: str, func: str, shape: Asset, params: dict, build: Callable[[float], tuple[Manifold, float]]
) -> Asset:
    """A solid leaf made by ``build(tolerance) -> (manifold, deviation)`` (which
    reads ``shape``, usually through :func:`shape_manifold`), with ``shape``'s
    colour and material. ``build`` must read a copy the program cannot edit
    later (:func:`frozen`)."""
    shape = ensure_asset(shape, func)
    rgba = shape.get_link_rgba()

    def made(tolerance: float) -> tuple[Manifold, float]:
        man, deviation = build(tolerance)
        if man.status() != Error.NoError or man.is_empty():
            return man, deviation  # MeshBody names the failure
        return man.as_original(), deviation

    return SolidLeaf(
        kind,
        params,
        MeshBody(func, made),
        np.eye(4),
        rgba[:3],
        None if rgba[3] >= 1.0 else rgba[3],
        func,
        _material(shape),
    )


def _material(shape: Asset) -> str | None:
    node: Asset | None = shape
    while node is not None:
        if node._material is not None:
            return node._material
        node = node._parent
    from adsl.walks import posed_leaves

    for leaf, _ in posed_leaves(shape):
        if leaf._material is not None:
            return leaf._material
    return None
