"""drop_onto benchmark: how long one exact surface contact takes, warm.

Run from the repo root: ``python bench/bench_contact.py``. Each case builds
fresh shapes (no per-asset cache is reused) and drops one onto the other;
the table gives the median and best of several runs (wall clock) and the
triangle counts of the two meshes.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from adsl import *
from adsl.evaluate import evaluate

REPEATS = 7


def board():
    return rotate_shape(Cube((1.0, 0.5, 0.05), center=(0, 0, 1)), "y", 20)


def cup():
    return boolean_union(
        Tube(0.3, 0.25, height=0.4, center=(0, 0, 0.2)), Cylinder(0.3, height=0.05, center=(0, 0, 0.025))
    )


def vase():
    outline = [(0, 0), *spline_points([(0.055, 0), (0.09, 0.06), (0.085, 0.15), (0.045, 0.24), (0.048, 0.33)])]
    return revolve(outline, wall=0.005)


CASES = {
    "ball onto a sloped board": (lambda: Sphere(0.1, center=(0.2, 0, 2)), board),
    "box onto a box, crossed edges": (
        lambda: rotate_shape(Cube((1, 0.1, 0.1), center=(0, 0, 2)), "x", 45),
        lambda: rotate_shape(Cube((0.1, 1, 0.1)), "y", 45),
    ),
    "torus onto a cone": (lambda: Torus(0.2, 0.03, (0, 0, 2)), lambda: Cone(0.5, 0.0, height=0.5)),
    "ball into a cup (concave)": (lambda: Sphere(0.1, center=(0, 0, 1)), cup),
    "capsule onto a torus (curved-curved)": (
        lambda: Capsule(0.05, height=0.4, axis="x", center=(0.1, 0.05, 1)),
        lambda: Torus(0.3, 0.1, axis="y"),
    ),
    "stem into a vase (sweep in a shell)": (lambda: sweep(Circle(0.0035), [(0.01, 0, 0.1), (0.01, 0, 0.4)]), vase),
}


def main() -> None:
    print(f"| {'case':<38} | {'triangles':>13} | {'median ms':>9} | {'best ms':>9} |")
    print(f"|{'-' * 40}|{'-' * 15}|{'-' * 11}|{'-' * 11}|")
    for name, (make_shape, make_target) in CASES.items():
        drop_onto(make_shape(), make_target())  # warm the templates
        times = []
        for _ in range(REPEATS):
            shape, target = make_shape(), make_target()
            t = time.perf_counter()
            drop_onto(shape, target)
            times.append(time.perf_counter() - t)
        tris = "/".join(str(sum(len(p.faces) for p in evaluate(s).parts)) for s in (make_shape(), make_target()))
        print(f"| {name:<38} | {tris:>13} | {statistics.median(times) * 1e3:9.1f} | {min(times) * 1e3:9.1f} |")


if __name__ == "__main__":
    main()
