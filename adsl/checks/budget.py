"""A time budget and cost model for the default checks' pairwise tests.

An exact overlap test (a manifold3d intersection) costs about a millisecond
per thousand triangles, and a pile of parts that all touch has O(n²)
candidate pairs, so the default checks of 160 overlapping spheres once ran
for minutes in the server. Three measures keep them bounded:

* **pruning**: the intersection of two solids lies inside the intersection
  of their boxes, so a pair whose box overlap is too small to be reported
  is dropped without an exact test (the verdicts are the same);
* **ordering**: the remaining pairs are tested worst-first by that upper
  bound, so what a cut-off leaves untested is the least likely to matter;
* **a deadline** (:func:`limit`, default :data:`CHECK_SECONDS`): once spent,
  the loop stops and :func:`cut_off_message` tells the agent what was left
  and what it would cost.
"""

from __future__ import annotations

import contextvars
import math
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "CHECK_SECONDS",
    "Budget",
    "current",
    "deepest_first",
    "join_untested",
    "limit",
    "ranked_overlap_pairs",
    "rows",
]

CHECK_SECONDS = float(os.environ.get("ADSL_CHECK_SECONDS", "5"))  # pairwise tests of one report
SECONDS_PER_TRIANGLE = 4e-6  # one exact overlap test, per triangle of the pair (measured: spheres, 2 cores)


@dataclass
class Budget:
    """A deadline plus a record of the exact tests run under it."""

    seconds: float
    started: float = field(default_factory=time.perf_counter)
    tested: int = 0  # exact pair tests run
    tested_triangles: int = 0  # ... and the triangles they involved
    tested_seconds: float = 0.0  # ... and the time they took
    assumed: int = 0  # contact-graph pairs taken as touching, untested, once spent

    @property
    def spent(self) -> bool:
        return time.perf_counter() - self.started >= self.seconds

    def record(self, triangles: int, seconds: float) -> None:
        self.tested += 1
        self.tested_triangles += triangles
        self.tested_seconds += seconds

    def estimate(self, triangles: int) -> float:
        """Seconds the exact tests of ``triangles`` would take: the rate measured
        so far, or :data:`SECONDS_PER_TRIANGLE` before any test ran."""
        if self.tested_triangles < 10_000:
            return triangles * SECONDS_PER_TRIANGLE
        return triangles * self.tested_seconds / self.tested_triangles


_CURRENT: contextvars.ContextVar[Budget | None] = contextvars.ContextVar("adsl_check_budget", default=None)


@contextmanager
def limit(seconds: float | None = None) -> Iterator[Budget]:
    """Run the enclosed checks under one budget (nested calls share the outer one)."""
    outer = _CURRENT.get()
    if outer is not None:
        yield outer
        return
    budget = Budget(CHECK_SECONDS if seconds is None else float(seconds))
    token = _CURRENT.set(budget)
    try:
        yield budget
    finally:
        _CURRENT.reset(token)


def current() -> Budget:
    """The budget in force, or an unlimited one outside :func:`limit`."""
    return _CURRENT.get() or Budget(math.inf)


def ranked_overlap_pairs(
    geo, pairs: np.ndarray, *, min_volume: float, min_fraction: float
) -> tuple[np.ndarray, np.ndarray]:
    """Candidate ``(k, 2)`` pairs that could overlap by more than ``min_volume``
    or ``min_fraction`` of the smaller part, worst bound first, with that bound
    (the fraction of the smaller part their boxes share)."""
    if not len(pairs):
        return np.zeros((0, 2), dtype=np.int64), np.zeros(0)
    ij = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    a, b = geo.bounds[ij[:, 0]], geo.bounds[ij[:, 1]]
    # Grown by the tessellation deviation: a mesh may bulge past its exact box by that much.
    grow = (geo.deviation[ij[:, 0]] + geo.deviation[ij[:, 1]])[:, None]
    ext = np.minimum(a[:, 1], b[:, 1]) - np.maximum(a[:, 0], b[:, 0]) + grow
    box_volume = np.prod(np.maximum(ext, 0.0), axis=1)
    smaller = np.minimum(np.abs(geo.volumes[ij[:, 0]]), np.abs(geo.volumes[ij[:, 1]]))
    bound = np.minimum(box_volume, smaller)
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = np.where(smaller > 0, bound / np.where(smaller > 0, smaller, 1.0), np.inf)
    fraction[box_volume <= 0] = 0.0
    keep = (box_volume > 0) & ((bound > min_volume) | (fraction > min_fraction))
    order = np.lexsort((-bound[keep], -fraction[keep]))
    return ij[keep][order], fraction[keep][order]


def rows(pairs: np.ndarray, block: int = 256) -> Iterator[list[int]]:
    """``pairs`` as ``[i, j]`` lists, converted a block at a time (a loop cut
    short by the deadline never converts the whole array)."""
    for start in range(0, len(pairs), block):
        yield from pairs[start : start + block].tolist()


def deepest_first(geo, pairs: np.ndarray) -> np.ndarray:
    """``(k, 2)`` pairs ordered by how deep their boxes overlap, deepest first:
    the pairs most likely to touch, so a contact graph joins with few failed tests."""
    if len(pairs) < 2:
        return pairs
    a, b = geo.bounds[pairs[:, 0]], geo.bounds[pairs[:, 1]]
    depth = (np.minimum(a[:, 1], b[:, 1]) - np.maximum(a[:, 0], b[:, 0])).min(axis=1)
    return pairs[np.argsort(-depth, kind="stable")]


def join_untested(budget: Budget, roots: list[int], pairs: np.ndarray) -> list[int]:
    """Union-find parents after joining every pair in ``pairs`` (vectorised:
    hook the larger root under the smaller until no pair straddles two roots),
    counting the joins no test confirmed in ``budget.assumed``."""
    label = np.asarray(roots, dtype=np.int64)
    i, j = pairs[:, 0], pairs[:, 1]
    while True:
        li, lj = label[i], label[j]
        apart = li != lj
        if not apart.any():
            break
        budget.assumed += int(apart.sum())
        np.minimum.at(label, np.maximum(li[apart], lj[apart]), np.minimum(li[apart], lj[apart]))
        while True:  # labels only ever decrease, so chains end
            hop = label[label]
            if (hop == label).all():
                break
            label = hop
    return label.tolist()


def cut_off_message(budget: Budget, untested: int, triangles: int, worst: list[str]) -> str:
    """The warning when the budget stops the pairwise tests."""
    more = budget.estimate(triangles)
    return (
        f"too many overlapping parts to check in {budget.seconds:g} s: {budget.tested} pairs tested, "
        f"{untested} more left untested (about {more:.0f} s more of exact tests); the worst untested, "
        f"by how much their boxes overlap: {', '.join(worst)}."
    )
