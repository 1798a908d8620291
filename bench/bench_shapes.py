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

_VASE_CTRL = np.column_stack([
    0.05 + 0.04 * np.sin(np.linspace(0, 2.6, 64)) + 0.01 * np.linspace(0, 1, 64),
    np.linspace(0, 0.3, 64),
])
_VASE_CTRL[0] = (0.0, 0.0)  # starts on the axis: a closed floor


def hollow_vase() -> Asset:
    """A 64-point spline profile revolved with a wall."""
    return revolve(spline_points(_VASE_CTRL, samples=64), wall=0.003)


def loft_20() -> Asset:
    """20 sections: squares turning into circles and back, growing and shrinking."""
    z = np.linspace(0, 1, 20)
    sections = [Rectangle(0.2 + 0.1 * np.sin(3 * t), radius=0.05 * (1 + np.cos(5 * t))) if i % 2
                else Circle(0.12 + 0.05 * np.sin(3 * t)) for i, t in enumerate(z)]
    return loft(sections, z)


def sweep_100() -> Asset:
    """A circle carried along a 100-point helix."""
    t = np.linspace(0, 4 * np.pi, 100)
    return sweep(Circle(0.01), np.column_stack([0.1 * np.cos(t), 0.1 * np.sin(t), 0.02 * t]))


def hull_10() -> Asset:
    """The hull of 10 spheres and boxes."""
    rng = np.random.default_rng(3)
    shapes = [Sphere(0.05, center=tuple(rng.uniform(-0.3, 0.3, 3))) if i % 2
              else Cube(0.08, center=tuple(rng.uniform(-0.3, 0.3, 3))) for i in range(10)]
    return hull(*shapes)


def timed(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of one build + evaluate; CPU time (all threads)
    is the steadier figure on a shared, overloaded machine."""
    t, c = time.perf_counter(), time.process_time()
    evaluate(fn())
    return time.perf_counter() - t, time.process_time() - c


def row(name: str, fn, target: float) -> None:
    timed(fn)  # warm
    runs = [timed(fn) for _ in range(REPEATS)]
    wall = [w for w, _ in runs]
    cpu = statistics.median(c for _, c in runs) * 1e3
    print(f"| {name:<44} | {statistics.median(wall) * 1e3:9.1f} | {min(wall) * 1e3:9.1f} | {cpu:7.1f} "
          f"| {f'< {target:g}':>8} |")


def main() -> None:
    print(f"| {'case (warm, build + evaluate)':<44} | {'median ms':>9} | {'best ms':>9} | {'cpu ms':>7} "
          f"| {'target':>8} |")
    print(f"|{'-' * 46}|{'-' * 11}|{'-' * 11}|{'-' * 9}|{'-' * 10}|")
    row("hollow vase, 64-point spline profile, wall=", hollow_vase, 30)
    row("loft through 20 sections", loft_20, 50)
    row("sweep along a 100-point path", sweep_100, 50)
    row("hull of 10 shapes", hull_10, 20)


if __name__ == "__main__":
    main()
