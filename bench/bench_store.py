"""Store throughput: versions written per second, from threads and from processes.

    python bench/bench_store.py [--versions 200]

Each version carries a 100 kB scene file plus two small JSON files, like a
real run_program result. Prints one row per configuration.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from adsl_mcp.store import Store

FILES = {"scene.adsl": b"x" * 100_000, "report.json": "{}", "run.json": "{}"}


def write(root: str, asset: str, n: int) -> None:
    store = Store(root)
    for i in range(n):
        store.add_version(f"scene = {i}\n", asset_id=asset, files=FILES)


def measure(kind: str, workers: int, per_worker: int) -> float:
    root = tempfile.mkdtemp(prefix="adsl-store-bench-")
    asset = Store(root).add_version("scene = 0\n", name="bench").asset_id
    start = time.perf_counter()
    if kind == "thread":
        runners = [threading.Thread(target=write, args=(root, asset, per_worker)) for _ in range(workers)]
    else:
        runners = [multiprocessing.Process(target=write, args=(root, asset, per_worker)) for _ in range(workers)]
    for r in runners:
        r.start()
    for r in runners:
        r.join()
    seconds = time.perf_counter() - start
    versions = Store(root).versions(asset)
    assert [v.version for v in versions] == list(range(1, workers * per_worker + 2)), "lost or duplicated versions"
    return workers * per_worker / seconds


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--versions", type=int, default=200, help="versions per configuration")
    args = p.parse_args()
    print(f"{'writers':<12} {'versions':>8} {'versions/s':>11} {'ms/version':>11}")
    for kind, workers in (("thread", 1), ("thread", 4), ("process", 2), ("process", 4)):
        rate = measure(kind, workers, args.versions // workers)
        label = f"{workers} {kind}{'es' if kind == 'process' else 's'}"
        print(f"{label:<12} {args.versions:>8} {rate:>11.0f} {1e3 / rate:>11.2f}")


if __name__ == "__main__":
    main()
