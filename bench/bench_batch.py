"""Throughput of ``adsl batch --mode run``: items per minute on each engine, and its overhead.

    python bench/bench_batch.py [--count 100] [--size 256] [--engines bare,local1,local2,ray]

The corpus is the bundled examples, each in ``count / 10`` variants that
differ by a 1 mm marker cube (so no render or export is reused between
items), run with ``--render`` and ``--export glb,urdf``. ``bare`` is the
same per-item function in a plain loop in this process: the floor an
engine's scheduling, process start and file moves are measured against.
Overhead per item is ``(wall * workers - bare wall) / count``: the
worker-seconds an engine spends per item beyond the work itself.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from adsl_mcp.batch.engines import LocalEngine, RayEngine  # noqa: E402
from adsl_mcp.batch.items import load_items  # noqa: E402
from adsl_mcp.batch.run import run_batch  # noqa: E402
from adsl_mcp.batch.work import Job, build_item  # noqa: E402

VARIANT = """
_bench = Asset("bench_{n}")
_bench.attach_part("model", scene)
_bench.attach_part("marker", Cube(0.001, center=(0, 0, {z:.4f})))
scene = _bench
"""


def corpus(folder: Path, count: int) -> Path:
    examples = sorted((ROOT / "examples").glob("*.py"))
    for n in range(count):
        src = examples[n % len(examples)]
        (folder / f"{src.stem}_{n:03d}.py").write_text(src.read_text() + VARIANT.format(n=n, z=-0.01 - n * 1e-4))
    return folder


def bare(job: Job, items) -> float:
    start = time.perf_counter()
    for item in items:
        build_item(job, item, Path(job.out) / item.id)
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--count", type=int, default=100)
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--collision", default="mesh", choices=("auto", "convex", "mesh"))
    p.add_argument("--engines", default="bare,local1,local2,ray")
    args = p.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-batch-"))
    try:
        (work / "programs").mkdir()
        programs = corpus(work / "programs", args.count)
        items = load_items(programs, "run")
        rows = []
        floor = None
        for name in args.engines.split(","):
            out = work / f"ds-{name}"
            job = Job(
                mode="run", out=str(out), render=True, size=args.size, formats=("glb", "urdf"), collision=args.collision
            )
            workers = {"bare": 1, "local1": 1, "local2": 2, "ray": 2}[name]
            if name == "bare":
                wall = bare(job, items)
                floor = wall
            else:
                engine = RayEngine(2) if name == "ray" else LocalEngine(workers)
                start = time.perf_counter()
                result = run_batch(job, items, engine)
                wall = time.perf_counter() - start
                assert result.summary["failed"] == 0, result.summary["failures_by_type"]
            overhead = "" if floor is None or name == "bare" else f"{(wall * workers - floor) / args.count:+.3f}"
            rows.append((name, workers, wall, args.count / wall * 60, overhead))
            print(
                f"{name:<7} workers={workers} wall={wall:7.1f} s  {args.count / wall * 60:6.1f} items/min  "
                f"overhead/item {overhead or '-'} s",
                flush=True,
            )
        print("\n| engine | workers | wall s | items/min | overhead per item (worker-s) |")
        print("| --- | --- | --- | --- | --- |")
        for name, workers, wall, rate, overhead in rows:
            print(f"| {name} | {workers} | {wall:.1f} | {rate:.1f} | {overhead or '–'} |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
