"""Load test: concurrent streamable-HTTP clients calling run_program.

Starts ``adsl-mcp --transport http`` on a free loopback port with a fresh
workspace, then runs CLIENTS concurrent MCP sessions (the SDK's Client), each
making CALLS run_program calls: the first creates an asset, the rest store
new versions of it (so the store's cross-thread version numbering is under
load too). Prints latency percentiles and checks that every call succeeded
and every version was stored exactly once.

    python bench/bench_server_load.py [--clients 8] [--calls 25] [--render] [--workers N]
                                      [--post-workers N] [--servers 2 --shared-asset]
    python bench/bench_server_load.py --render --scaling 1,2   # the same load per pool size

``--post-workers N`` sizes the pool of post-processing workers (default checks,
renders) per server; ``--scaling`` repeats the run for each listed pool size,
so the render-on throughput can be compared as the pool grows.

``--servers N`` starts N server processes on one workspace (clients spread
round-robin); ``--shared-asset`` makes every client add versions to one
asset, so version numbering is contended across processes.
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import warnings
from pathlib import Path

import anyio

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = """from adsl import *
table = Asset("table")
top = table.attach_part("top", Cube(({w:.3f}, 0.6, 0.04), center=(0, 0, 0.72), color=(0.6, 0.4, 0.2)))
for i, corner in enumerate(["left_front", "right_front", "right_back", "left_back"], 1):
    table.attach_part(f"leg_{{i}}", align_anchors(Cube((0.05, 0.05, 0.7)), top,
                      anchor=corner + "_top", target_anchor=corner + "_bottom"))
scene = table
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(port: int, workspace: str, workers: int | None, post_workers: int | None = None) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "adsl_mcp", "--transport", "http", "--port", str(port), "--workspace", workspace]
    if workers:
        cmd += ["--workers", str(workers)]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if post_workers:
        env["ADSL_MCP_POST_WORKERS"] = str(post_workers)
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    url = f"http://127.0.0.1:{port}/mcp"
    deadline = time.time() + 90
    while time.time() < deadline:
        try:
            urllib.request.urlopen(url, timeout=1)
        except urllib.error.HTTPError:
            return proc
        except OSError:
            if proc.poll() is not None:
                raise SystemExit(f"server exited: {proc.stderr.read().decode()}") from None
            time.sleep(0.2)
    proc.kill()
    raise SystemExit("server did not start within 90 s")


async def one_client(
    url: str, k: int, calls: int, render: bool, latencies: list, errors: list, ids: list, shared: str | None = None
) -> None:
    from mcp import Client

    async with Client(url) as client:
        asset_id = shared
        for i in range(calls):
            args = {"source": PROGRAM.format(w=1.0 + 0.01 * (k * calls + i)), "render": render, "view_size": 256}
            if asset_id:
                args["asset_id"] = asset_id
            t0 = time.perf_counter()
            try:
                r = await client.call_tool("run_program", args)
            except Exception as exc:  # transport failures count as errors too
                errors.append(f"client {k} call {i}: {type(exc).__name__}: {exc}")
                continue
            latencies.append(time.perf_counter() - t0)
            if r.is_error or not r.structured_content.get("ok"):
                errors.append(f"client {k} call {i}: {r.content[0].text[:200]}")
                continue
            asset_id = r.structured_content["asset_id"]
            ids.append((asset_id, r.structured_content["version"]))


async def run(
    urls: list[str], clients: int, calls: int, render: bool, shared: str | None = None
) -> tuple[list, list, list, float]:
    latencies: list[float] = []
    errors: list[str] = []
    ids: list[tuple[str, int]] = []
    t0 = time.perf_counter()
    async with anyio.create_task_group() as tg:
        for k in range(clients):
            tg.start_soon(one_client, urls[k % len(urls)], k, calls, render, latencies, errors, ids, shared)
    return latencies, errors, ids, time.perf_counter() - t0


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100 * (len(ordered) - 1))))]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clients", type=int, default=8)
    p.add_argument("--calls", type=int, default=25)
    p.add_argument("--render", action="store_true", help="also render the 8-view image (256 px) on every call")
    p.add_argument("--workers", type=int, default=None, help="sandbox workers per server (default: one per CPU)")
    p.add_argument("--servers", type=int, default=1, help="server processes sharing one workspace")
    p.add_argument("--shared-asset", action="store_true", help="all clients add versions to one asset")
    p.add_argument(
        "--post-workers", type=int, default=None, help="post-processing workers per server (default: one per CPU)"
    )
    p.add_argument("--scaling", default=None, help="comma-separated pool sizes: one run per size")
    args = p.parse_args()
    warnings.filterwarnings("ignore")
    sizes = [int(n) for n in args.scaling.split(",")] if args.scaling else [args.post_workers]
    return max(one_load(args, size) for size in sizes)


def one_load(args, post_workers: int | None) -> int:
    with tempfile.TemporaryDirectory(prefix="adsl-bench-") as workspace:
        ports = [free_port() for _ in range(args.servers)]
        servers = [start_server(port, workspace, args.workers, post_workers) for port in ports]
        try:
            urls = [f"http://127.0.0.1:{port}/mcp" for port in ports]
            for url in urls:  # warm-up: sandbox zygote, post-processing workers, renderer
                _, _, warm, _ = anyio.run(run, [url], max(1, post_workers or 1), 1, args.render)
            shared = warm[0][0] if args.shared_asset and warm else None
            latencies, errors, ids, wall = anyio.run(run, urls, args.clients, args.calls, args.render, shared)
        finally:
            for server in servers:
                server.terminate()
                server.wait(30)
        total = args.clients * args.calls
        per_asset: dict[str, list[int]] = {}
        for asset_id, version in ids:
            per_asset.setdefault(asset_id, []).append(version)
        first = {a: (2 if a == shared else 1) for a in per_asset}  # the shared asset's v1 is the warm-up
        gaps = [a for a, v in per_asset.items() if sorted(v) != list(range(first[a], first[a] + len(v)))]
    pool = post_workers or os.cpu_count()
    print(
        f"adsl-mcp HTTP load: {args.clients} clients x {args.calls} run_program calls on {args.servers} "
        f"server(s){', one shared asset' if shared else ''} (render={'on' if args.render else 'off'}, "
        f"{pool} post-processing workers, {os.cpu_count()} CPUs)"
    )
    print(f"{'calls':>6} {'errors':>6} {'p50 ms':>8} {'p95 ms':>8} {'max ms':>8} {'mean ms':>8} {'calls/s':>8}")
    if latencies:
        p50, p95 = percentile(latencies, 50) * 1e3, percentile(latencies, 95) * 1e3
        print(
            f"{total:>6} {len(errors):>6} {p50:>8.0f} {p95:>8.0f} "
            f"{max(latencies) * 1e3:>8.0f} {statistics.mean(latencies) * 1e3:>8.0f} {len(latencies) / wall:>8.1f}"
        )
    for e in errors[:10]:
        print("error:", e)
    if gaps:
        print(f"version numbering broken for {gaps}")
    ok = not errors and not gaps and len(ids) == total
    print("result:", "OK (zero errors, every version stored once)" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
