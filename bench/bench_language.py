"""Language benchmark: build and evaluate typical programs.

Run from the repo root: ``python bench/bench_language.py``. Prints one table
row per case with the median and best of several runs (wall clock). "warm"
means module-level tessellation templates are already cached; every run
builds a fresh Asset, so no per-asset cache is reused.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from adsl import *
from adsl.evaluate import evaluate

REPEATS = 5


def table_with_books() -> Asset:
    table = Asset("Table")
    top = table.attach_part("tabletop", Cube((1.0, 0.6, 0.05), center=(0, 0, 0.725)))
    for i, corner in enumerate(("left_front", "right_front", "right_back", "left_back"), 1):
        table.attach_part(f"leg_{i}", align_anchors(Cube((0.08, 0.08, 0.7)), top, f"{corner}_top", f"{corner}_bottom"))
    rng = np.random.default_rng(7)
    books = []
    for _ in range(3):
        book = Asset("Book")
        book.attach_part("body", Cube((0.21, 0.29, 0.05), alpha=0.8))
        book = translate_shape(book, (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0))
        books.append(rotate_shape(book, axis="+z", angle=rng.uniform(-15, 15)))
    root = Asset("TableWithBooks")
    root.attach_part("table", table)
    pile = Asset("Books")
    pile.attach_part("stack", stack_shapes(books))
    root.attach_part("books", align_anchors(pile, top, "bottom", "top"))
    return root


def assembly_500() -> Asset:
    kinds = (
        lambda: Cube((0.1, 0.1, 0.1)),
        lambda: Sphere(0.05),
        lambda: Cylinder(0.04, height=0.1),
        lambda: RoundedCube((0.1, 0.08, 0.06), 0.02),
    )
    shapes = [kinds[i % 4]() for i in range(500)]
    shapes = [rotate_shape(s, axis=(1, 1, 0), angle=7 * i) for i, s in enumerate(shapes)]
    return grid_shapes(shapes, cols=25, spacing=(0.15, 0.15))


def plate_400() -> Asset:
    holes = [
        Cylinder(0.01, height=0.1, center=(x, y, 0))
        for x in np.linspace(-0.45, 0.45, 20)
        for y in np.linspace(-0.45, 0.45, 20)
    ]
    return boolean_difference(Cube((1.0, 1.0, 0.02)), *holes)


def laptop() -> Asset:
    a = Asset("Laptop")
    a.attach_part("body", Cube((0.3, 0.2, 0.02), center=(0, -0.1, 0.01)))
    a.attach_part("lid", Cube((0.3, 0.2, 0.01), center=(0, -0.1, 0.025)))
    a.revolute("lid", axis="-x", origin=(0, 0, 0.02), limit=(0, 2.18), initial=1.83)
    return a


def timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def row(name: str, fn, target: str = "") -> None:
    times = [timed(fn) for _ in range(REPEATS)]
    print(f"| {name:<38} | {statistics.median(times) * 1e3:9.1f} | {min(times) * 1e3:9.1f} | {target:>8} |")


def main() -> None:
    print(f"| {'case':<38} | {'median ms':>9} | {'best ms':>9} | {'target':>8} |")
    print(f"|{'-' * 40}|{'-' * 11}|{'-' * 11}|{'-' * 10}|")
    t = time.perf_counter()
    s = evaluate(table_with_books())
    print(
        f"| {'TableWithBooks build+evaluate (cold)':<38} | {(time.perf_counter() - t) * 1e3:9.1f} | {'':>9} | {'':>8} |"
    )
    row("TableWithBooks build+evaluate (warm)", lambda: evaluate(table_with_books()), "< 50")
    tw = table_with_books()
    evaluate(tw)
    row("TableWithBooks evaluate (cached)", lambda: evaluate(tw))
    row("laptop build+evaluate+pose", lambda: evaluate(laptop()).posed({"lid": 0.5}))
    row("500-part assembly build+evaluate", lambda: evaluate(assembly_500()), "< 1000")
    row("plate - 400 holes build+evaluate", lambda: evaluate(plate_400()), "< 1000")
    row("plate - 400 holes shape_aabb", lambda: shape_aabb(plate_400()))
    big = evaluate(assembly_500())
    print(
        f"\n500-part scene: {len(big.parts)} parts, {big.triangle_count} triangles; "
        f"TableWithBooks: {len(s.parts)} parts"
    )


if __name__ == "__main__":
    main()
