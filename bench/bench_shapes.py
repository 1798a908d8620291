"""Profile-solid benchmark: build and evaluate the issue-13 cases, warm.

Run from the repo root: ``nice python bench/bench_shapes.py``. Each case
builds a fresh asset from its inputs (profiles, splines, sections) and
evaluates it to a Scene, so construction, tessellation and the kernel's
validation all count. "Warm": one untimed run first, so imports and the
primitive templates are loaded. Prints the median and best of several runs.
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

REPEATS = 15

_VASE_CTRL = np.column_stack(
    [
        0.05 + 0.04 * np.sin(np.linspace(0, 2.6, 64)) + 0.01 * np.linspace(0, 1, 64),
        np.linspace(0, 0.3, 64),
    ]
)
_VASE_CTRL[0] = (0.0, 0.0)  # starts on the axis: a closed floor


def hollow_vase() -> Asset:
    """A 64-point spline profile revolved with a wall."""
    return revolve(spline_points(_VASE_CTRL, samples=64), wall=0.003)


def loft_20() -> Asset:
    """20 sections: squares turning into circles and back, growing and shrinking."""
    z = np.linspace(0, 1, 20)
    sections = [
        Rectangle(0.2 + 0.1 * np.sin(3 * t), radius=0.05 * (1 + np.cos(5 * t)))
        if i % 2
        else Circle(0.12 + 0.05 * np.sin(3 * t))
        for i, t in enumerate(z)
    ]
    return loft(sections, z)


def sweep_100() -> Asset:
    """A circle carried along a 100-point helix."""
    t = np.linspace(0, 4 * np.pi, 100)
    return sweep(Circle(0.01), np.column_stack([0.1 * np.cos(t), 0.1 * np.sin(t), 0.02 * t]))


def hull_10() -> Asset:
    """The hull of 10 spheres and boxes."""
    rng = np.random.default_rng(3)
    shapes = [
        Sphere(0.05, center=tuple(rng.uniform(-0.3, 0.3, 3)))
        if i % 2
        else Cube(0.08, center=tuple(rng.uniform(-0.3, 0.3, 3)))
        for i in range(10)
    ]
    return hull(*shapes)


# -- issue 26: rounded, blended, deformed solids and lettering on ~10k-triangle inputs -----------
def _gear(teeth: int = 200, points: int = 2500) -> Polygon:
    t = np.linspace(0, 2 * np.pi, points, endpoint=False)
    r = 0.1 + 0.004 * np.tanh(4 * np.sin(teeth * t))
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


_GEAR = _gear()  # extruded: ~10k triangles
_VASE_10K = spline_points(_VASE_CTRL, samples=80)  # revolved with wall=: ~10k triangles


def round_cylinder() -> Asset:
    """round_edges of a cylinder (convex profile: one hull)."""
    return round_edges(Cylinder(0.1, height=0.05), 0.01)


def round_bracket() -> Asset:
    """round_edges of an L bracket (a concave corner: several hulls)."""
    return round_edges(
        extrude(Polygon([(0, 0), (0.1, 0), (0.1, 0.03), (0.03, 0.03), (0.03, 0.1), (0, 0.1)]), 0.02), 0.004
    )


def round_vase() -> Asset:
    """round_edges of an 80-point revolve with a wall (the 2D lathe path)."""
    return round_edges(revolve(_VASE_10K, wall=0.004), 0.001)


def fillet_gear() -> Asset:
    """fillet of the 2500-point gear extrusion (2D closing)."""
    return fillet(extrude(_GEAR, 0.02), 0.001)


def smooth_10k() -> Asset:
    """smooth of a 10k-triangle part (the gear)."""
    return smooth(extrude(_GEAR, 0.02), rounding=0.5)


def smooth_boxes() -> Asset:
    """smooth of a seat-and-back made of two boxes (the intended use)."""
    return smooth(boolean_union(Cube((0.45, 0.42, 0.06)), Cube((0.45, 0.06, 0.4), center=(0, 0.18, 0.2))))


def blend_spout() -> Asset:
    """blend of a teapot body and spout."""
    return blend(Sphere(0.1), Cylinder(0.015, (0.07, 0, 0), (0.17, 0, 0.06)), radius=0.015)


def twist_bar() -> Asset:
    """twist of a bar by 180 degrees."""
    return twist(Cube((0.1, 0.05, 0.5)), 180)


def bend_plank() -> Asset:
    """bend of a plank by 60 degrees."""
    return bend(Cube((0.05, 0.02, 0.6)), 60, toward="+y")


def text_20() -> Asset:
    """a 20-character text_profile, extruded."""
    return extrude(text_profile("Moby Dick; or, Whale", 0.01), 0.001)


def timed(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of one build + evaluate; CPU time (all threads)
    is the steadier figure on a shared, overloaded machine."""
    t, c = time.perf_counter(), time.process_time()
    evaluate(fn())
    return time.perf_counter() - t, time.process_time() - c


def row(name: str, fn, target: float, repeats: int = REPEATS) -> None:
    timed(fn)  # warm
    runs = [timed(fn) for _ in range(repeats)]
    wall = [w for w, _ in runs]
    cpu = statistics.median(c for _, c in runs) * 1e3
    print(
        f"| {name:<44} | {statistics.median(wall) * 1e3:9.1f} | {min(wall) * 1e3:9.1f} | {cpu:7.1f} "
        f"| {f'< {target:g}':>8} |"
    )


def main() -> None:
    print(
        f"| {'case (warm, build + evaluate)':<44} | {'median ms':>9} | {'best ms':>9} | {'cpu ms':>7} | {'target':>8} |"
    )
    print(f"|{'-' * 46}|{'-' * 11}|{'-' * 11}|{'-' * 9}|{'-' * 10}|")
    row("hollow vase, 64-point spline profile, wall=", hollow_vase, 30)
    row("loft through 20 sections", loft_20, 50)
    row("sweep along a 100-point path", sweep_100, 50)
    row("hull of 10 shapes", hull_10, 20)
    for name, fn, target in [
        ("round_edges, cylinder", round_cylinder, 300),
        ("round_edges, L bracket", round_bracket, 300),
        (f"round_edges, vase revolve ({_tris(lambda: revolve(_VASE_10K, wall=0.004))} tri)", round_vase, 300),
        (f"fillet, gear extrude ({_tris(lambda: extrude(_GEAR, 0.02))} tri)", fillet_gear, 300),
        ("smooth, gear extrude", smooth_10k, 300),
        ("smooth, seat and back (2 boxes)", smooth_boxes, 300),
        ("blend, teapot body and spout", blend_spout, 1000),
        ("twist 180, bar", twist_bar, 100),
        ("bend 60, plank", bend_plank, 100),
        ("text_profile, 20 characters, extruded", text_20, 100),
    ]:
        row(name, fn, target, repeats=5)


def _tris(fn) -> int:
    return sum(len(p.faces) for p in evaluate(fn()).parts)


if __name__ == "__main__":
    sys.stdout.reconfigure(line_buffering=True)
    main()
