"""Benchmark: default checks + 20 constraints on a ~200-part asset.

Run: python bench/bench_checks.py [--repeat N]

The asset is a furnished room built with the DSL: two bookcases with shelves
and books (boxes, some tilted), round ornaments resting on shelves, a table
with cylinder legs, a cabinet with a sliding drawer and a hinged door. Every
run evaluates a fresh Scene, so "cold" includes building every BVH and
manifold solid; "warm" re-checks the same Scene (cached geometry).
Target: cold < 1 s.
"""

from __future__ import annotations

import argparse
import statistics
import time

from adsl.core import Asset, Cube, Cylinder, Sphere, place_on_axis, rotate_shape
from adsl.evaluate import evaluate


def bookcase(label: str, x0: float, books_per_shelf: int = 21) -> Asset:
    b = Asset(label)
    b.attach_part("side_l", Cube((0.02, 0.3, 1.8), center=(x0 - 0.61, 0, 0.9)))
    b.attach_part("side_r", Cube((0.02, 0.3, 1.8), center=(x0 + 0.61, 0, 0.9)))
    for s in range(5):
        z = 0.01 + s * 0.4
        shelf = b.attach_part(f"shelf_{s}", Cube((1.2, 0.3, 0.02), center=(x0, 0, z)))
        if s == 4:
            continue
        row = Asset(f"row_{s}")
        x = x0 - 0.58
        for k in range(books_per_shelf):
            h = 0.2 + 0.01 * ((k * 7) % 9)
            leaning = k % 5 == 4  # every fifth book leans, in a wider slot
            slot = 0.075 if leaning else 0.045
            book = Cube((0.04, 0.22, h), center=(x + slot / 2, 0, 0))
            if leaning:
                book = rotate_shape(book, axis="y", angle=8.0)
            row.attach_part(f"book_{k}", place_on_axis(book, shelf, axis="+z"))
            x += slot
        b.attach_part(f"books_{s}", row)
        ball = place_on_axis(Sphere(0.04, center=(x + 0.045, 0, 0)), shelf, axis="+z")
        b.attach_part(f"ornament_{s}", ball)
    return b


def table(x0: float) -> Asset:
    t = Asset("Table")
    top = t.attach_part("top", Cube((1.2, 0.8, 0.04), center=(x0, -1.5, 0.74)))
    for i, (sx, sy) in enumerate([(-1, -1), (1, -1), (-1, 1), (1, 1)]):
        t.attach_part(f"leg_{i}", Cylinder(0.03, height=0.72, center=(x0 + sx * 0.55, -1.5 + sy * 0.35, 0.36)))
    for i in range(4):
        cup = Cylinder(0.04, height=0.1, center=(x0 - 0.3 + 0.2 * i, -1.5, 0))
        t.attach_part(f"cup_{i}", place_on_axis(cup, top, axis="+z"))
    return t


def cabinet(x0: float) -> Asset:
    c = Asset("Cabinet")
    c.attach_part("bottom", Cube((0.6, 0.5, 0.02), center=(x0, -3, 0.01)))
    c.attach_part("back", Cube((0.58, 0.02, 0.6), center=(x0 - 0.01, -2.76, 0.32)))
    c.attach_part("side", Cube((0.02, 0.5, 0.6), center=(x0 + 0.29, -3, 0.32)))
    c.attach_part("drawer", Cube((0.5, 0.45, 0.15), center=(x0, -3.0, 0.095)))
    c.prismatic("drawer", axis="-y", limit=(0.0, 0.35))
    c.attach_part("door", Cube((0.02, 0.5, 0.4), center=(x0 - 0.31, -3, 0.4)))
    c.revolute("door", axis="-z", origin=(x0 - 0.30, -2.75, 0.4), limit=(0.0, 1.5))  # hinged on the back board
    return c


def room(cases: int = 2) -> Asset:
    """Two bookcases give ~205 parts; each extra one adds ~95."""
    r = Asset("Room")
    r.attach_part("case_a", bookcase("A", -1.0))
    r.attach_part("case_b", bookcase("B", 1.0))
    for k in range(2, cases):
        r.attach_part(f"case_{k}", bookcase(f"C{k}", 1.0 + 1.4 * (k - 1)))
    r.attach_part("table", table(0.0))
    r.attach_part("cabinet", cabinet(-2.5))
    return r


CONSTRAINTS = [
    {"kind": "count", "part": "case_*/books_*/book_*", "min": 100},
    {"kind": "supported_by", "a": "case_a/books_*/book_*", "b": "case_a/shelf_*"},
    {"kind": "supported_by", "a": "case_*/ornament_*", "b": "case_*/shelf_*"},
    {"kind": "contact", "a": "case_*/shelf_*", "b": "case_*/side_*"},
    {"kind": "evenly_spaced", "part": "case_a/shelf_*", "axis": "z"},
    {"kind": "symmetric", "part": "table/leg_*", "plane": "x"},
    {"kind": "symmetric", "part": "case_*/side_*", "plane": "x"},
    {"kind": "supported_by", "a": "table/top", "b": "table/leg_*"},
    {"kind": "supported_by", "a": "table/cup_*", "b": "table/top"},
    {"kind": "grounded", "part": "table/leg_*"},
    {"kind": "no_overlap", "a": "**", "b": "**"},
    {"kind": "connected"},
    {"kind": "stable", "part": "table"},
    {"kind": "aligned", "a": "table/cup_*", "b": "table/top", "axes": ["y"]},
    {"kind": "left_of", "a": "case_a", "b": "case_b"},
    {"kind": "in_front_of", "a": "table", "b": "case_a"},
    {"kind": "joint_motion", "name": "drawer", "part": "cabinet/drawer", "direction": "-y"},
    {"kind": "joint_clearance", "name": "drawer"},
    {"kind": "joint_clearance", "name": "door"},
    {"kind": "attached", "name": "door"},
]


def _time(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cases", default="2,5,10", help="bookcases per room, comma-separated (2 = ~205 parts)")
    args = ap.parse_args()

    t0 = time.perf_counter()
    import coal  # noqa: F401
    import manifold3d  # noqa: F401

    from adsl.checks import check_constraints, default_checks

    t_import = time.perf_counter() - t0
    assert len(CONSTRAINTS) == 20
    print(
        f"\nimport adsl.checks + coal + manifold3d: {t_import * 1000:.0f} ms; repeat={args.repeat}; "
        "median (min-max) ms\n"
    )
    print("| parts | triangles | default checks, cold | defaults + 20 constraints, cold | same, warm (cached) |")
    print("|------:|----------:|---------------------:|--------------------------------:|--------------------:|")
    first = None
    for cases in (int(c) for c in args.cases.split(",")):
        cold_d, cold_all, warm = [], [], []
        for _ in range(args.repeat):
            fresh = evaluate(room(cases))  # a new Scene: nothing cached
            cold_d.append(_time(lambda s=fresh: default_checks(s)))
            fresh = evaluate(room(cases))
            cold_all.append(_time(lambda s=fresh: check_constraints(s, CONSTRAINTS)))
            warm.append(_time(lambda s=fresh: check_constraints(s, CONSTRAINTS)))
        report = check_constraints(fresh, CONSTRAINTS)
        first = first or (fresh, report, statistics.median(cold_all))

        def cell(xs):
            return f"{statistics.median(xs) * 1000:.0f} ({min(xs) * 1000:.0f}-{max(xs) * 1000:.0f})"

        print(f"| {len(fresh.parts)} | {fresh.triangle_count} | {cell(cold_d)} | {cell(cold_all)} | {cell(warm)} |")
    scene, report, cold = first
    verdict = "OK" if cold < 1.0 else "SLOWER THAN TARGET"
    print(
        f"\ntarget: {len(scene.parts)} parts, defaults + 20 constraints < 1000 ms cold: {verdict} "
        f"({len(report.verdicts)} verdicts, {sum(not v.passed for v in report.verdicts)} failed)"
    )
    for v in report.verdicts:
        if not v.passed:
            print(f"  failed [{v.severity}] {v.kind}: {v.message}")


if __name__ == "__main__":
    main()
