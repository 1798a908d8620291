"""Derived values of asset nodes: leaves, bounds, solids and Scenes, cached.

Every node carries a version number that :mod:`adsl.asset` bumps on each
mutation of the node or of anything below it. An entry is valid for the
version it was computed at, so a stale value can never be read, whatever
path edited the tree. This is the only module that reads or writes the cache;
the modules that compute the values ask for them through :func:`memo`.

Copies start with the entries that stay valid (or are cheap to map):
:func:`carry` decides which, in one place.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

__all__ = ["BOUNDS", "LEAVES", "carry", "carry_translated_bounds", "entries", "memo", "scene_key", "solid_key"]

V = TypeVar("V")

LEAVES = "leaves"  # [(leaf node, initial-pose move or None)]
BOUNDS = "bounds"  # (2, 3) read-only exact box


def solid_key(tolerance: float) -> tuple[str, float]:
    """Key of a boolean node's evaluated :class:`adsl.csg.Solid`."""
    return ("solid", tolerance)


def scene_key(tolerance: float) -> tuple[str, float]:
    """Key of a node's evaluated :class:`adsl.scene.Scene`."""
    return ("scene", tolerance)


class _Entries:
    """The derived values of one node, valid at ``version``."""

    __slots__ = ("values", "version")

    def __init__(self, version: int) -> None:
        self.version = version
        self.values: dict[Any, Any] = {}


def _current(node: Any) -> _Entries:
    store = node.__dict__.get("_derived")
    if store is None or store.version != node._version:
        store = _Entries(node._version)
        node.__dict__["_derived"] = store
    return store


def memo(node: Any, key: Any, compute: Callable[[], V]) -> V:
    """The value ``key`` of ``node`` at its current version, computed once."""
    values = _current(node).values
    if key in values:
        return values[key]
    value = compute()
    values[key] = value
    return value


def entries(node: Any) -> dict[Any, Any]:
    """A snapshot of the valid entries of ``node`` (for tests and diagnostics)."""
    return dict(_current(node).values)


def carry(source: Any, copy: Any, matrix: np.ndarray | None) -> None:
    """Start ``copy`` (a fresh node rebuilt from ``source`` through ``matrix``,
    ``None`` for a plain copy) with the entries that stay valid: boolean
    solids (mapped by ``matrix``) and, for a plain copy, the box. Every entry
    is a new object, so a copy never shares one with its source."""
    store = source.__dict__.get("_derived")
    if store is None or store.version != source._version:
        return
    out = _current(copy).values
    for key, value in store.values.items():
        if isinstance(key, tuple) and key[0] == "solid":
            out[key] = value.copy() if matrix is None else value.transformed(matrix)
        elif matrix is None and key == BOUNDS:
            out[key] = _readonly(value.copy())


def carry_translated_bounds(source: Any, copy: Any, delta: np.ndarray) -> None:
    """A translation moves the exact box exactly: give ``copy`` its source's box moved by ``delta``."""
    store = source.__dict__.get("_derived")
    if store is None or store.version != source._version or BOUNDS not in store.values:
        return
    _current(copy).values[BOUNDS] = _readonly(store.values[BOUNDS] + delta)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
