"""Sandbox overhead: a warm sandboxed run vs evaluating the same program in
process, and throughput with two workers.

    python bench/bench_sandbox.py [--runs 30]

The program is the paper's appendix example (a table with three jittered
books stacked on it), written out here. "In-process" executes the source
and evaluates ``scene`` in this interpreter; "sandboxed" is
``Sandbox.run`` end to end: fork from the zygote, all layers, the program,
evaluation, ``Scene.to_bytes`` in the child and ``Scene.from_bytes`` here.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from adsl.evaluate import evaluate
from adsl_mcp.sandbox import Sandbox, SandboxConfig

TABLE_WITH_BOOKS = """
from adsl import *
import numpy as np


class Book(Asset):
    def __init__(self, scale):
        super().__init__(label="Book")
        self.body = self.attach_part("body", cube(scale, color=(0.6, 0.3, 0.1), alpha=0.8))


class Books(Asset):
    def __init__(self, width, length, thickness, count):
        super().__init__(label="Books")
        rng = np.random.default_rng(7)
        pile = []
        for _ in range(count):
            book = translate_shape(Book((width, length, thickness)),
                                   (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0))
            pile.append(rotate_shape(book, axis="+z", angle=rng.uniform(-15.0, 15.0)))
        self.stack = self.attach_part("stack", stack_shapes(pile, axis="z"))


class Table(Asset):
    def __init__(self, top_scale, leg_scale):
        super().__init__(label="Table")
        top_z = leg_scale[2] + top_scale[2] / 2.0
        self.tabletop = self.attach_part(
            "tabletop", cube(top_scale, center=(0.0, 0.0, top_z), color=(0.4, 0.2, 0.1)))
        corners = ("left_front", "right_front", "right_back", "left_back")
        for i, corner in enumerate(corners, 1):
            leg = align_anchors(cube(leg_scale, color=(0.3, 0.15, 0.07)), self.tabletop,
                                anchor=f"{corner}_top", target_anchor=f"{corner}_bottom")
            self.attach_part(f"leg_{i}", leg)


class TableWithBooks(Asset):
    def __init__(self):
        super().__init__(label="TableWithBooks")
        table = Table(top_scale=(1.0, 0.6, 0.05), leg_scale=(0.08, 0.08, 0.70))
        self.table = self.attach_part("table", table)
        books = align_anchors(Books(0.21, 0.29, 0.05, 3), table.tabletop,
                              anchor="bottom", target_anchor="top")
        self.books = self.attach_part("books", books)


scene = TableWithBooks()
"""


def in_process(source: str):
    namespace: dict = {"__name__": "__main__"}
    exec(compile(source, "program.py", "exec"), namespace)
    return evaluate(namespace["scene"])


def timings(fn, runs: int) -> list[float]:
    fn()  # warm up
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t) * 1000)
    return out


def throughput(sandbox: Sandbox, source: str, total: int, threads: int) -> float:
    done = []

    def worker(n):
        for _ in range(n):
            done.append(sandbox.run(source).ok)

    per = [total // threads + (i < total % threads) for i in range(threads)]
    pool = [threading.Thread(target=worker, args=(n,)) for n in per]
    t = time.perf_counter()
    for th in pool:
        th.start()
    for th in pool:
        th.join()
    elapsed = time.perf_counter() - t
    assert all(done) and len(done) == total
    return total / elapsed


def pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    args = parser.parse_args()

    scene = in_process(TABLE_WITH_BOOKS)
    t = time.perf_counter()
    sandbox = Sandbox(SandboxConfig(workers=2))
    startup = (time.perf_counter() - t) * 1000
    with sandbox:
        first = sandbox.run(TABLE_WITH_BOOKS)
        assert first.ok, first.error
        assert len(first.scene.parts) == len(scene.parts) == 8
        local = timings(lambda: in_process(TABLE_WITH_BOOKS), args.runs)
        boxed = timings(lambda: sandbox.run(TABLE_WITH_BOOKS), args.runs)
        trivial = timings(lambda: sandbox.run("from adsl import *\nscene = cube(1)\n"), args.runs)
        serial = throughput(sandbox, TABLE_WITH_BOOKS, args.runs, threads=1)
        parallel = throughput(sandbox, TABLE_WITH_BOOKS, args.runs, threads=2)
        layers = ", ".join(first.layers)

    print(f"layers: {layers}")
    print(f"zygote start-up: {startup:.0f} ms   runs per row: {args.runs}")
    print()
    print(f"{'TableWithBooks (8 parts)':<36} {'median ms':>10} {'p90 ms':>8}")
    print(f"{'in-process exec + evaluate':<36} {statistics.median(local):>10.1f} {pct(local, 0.9):>8.1f}")
    print(f"{'sandboxed run (end to end)':<36} {statistics.median(boxed):>10.1f} {pct(boxed, 0.9):>8.1f}")
    print(f"{'sandboxed trivial cube':<36} {statistics.median(trivial):>10.1f} {pct(trivial, 0.9):>8.1f}")
    overhead = statistics.median(boxed) - statistics.median(local)
    print(
        f"{'overhead (median difference)':<36} {overhead:>10.1f}   target < 30 ms: {'ok' if overhead < 30 else 'MISSED'}"
    )
    print()
    print(f"{'throughput, 1 caller':<36} {serial:>10.1f} runs/s")
    print(f"{'throughput, 2 callers (workers=2)':<36} {parallel:>10.1f} runs/s")


if __name__ == "__main__":
    main()
