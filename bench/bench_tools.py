"""Per-tool latency of the MCP server, as an agent sees it (in-memory client, warm).

Builds the server on a fresh workspace, connects the SDK's in-memory Client,
runs each example once to warm the sandbox, the GL thread and the imports,
then calls every hot-path tool REPEAT times per example and prints the median
wall time per call (ms).

    python bench/bench_tools.py [--repeat 5] [--examples table_with_books,cabinet,room]

run_program / edit_program store a new version each call. "new geometry"
appends a tiny unique cube so every render is done afresh; "same geometry"
re-runs the example (edit_program: a whitespace edit), whose scene equals one
already rendered. render_views / export_asset after the first call are served
from the version's cached files (that is the point of measuring them warm).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import anyio

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# Appended to make each call's geometry new (a tiny cube inside the model), so nothing is reused.
MARKER = '\nscene.attach_part("bench_marker", Cube((0.002, 0.002, 0.002), center=(0, 0, {z:.5f})))\n'
CONSTRAINTS = [{"kind": "exists", "part": "**"}, {"kind": "connected"}, {"kind": "grounded"}]


async def timed(client, tool: str, args) -> float:
    args = args() if callable(args) else args
    t0 = time.perf_counter()
    result = await client.call_tool(tool, args)
    dt = time.perf_counter() - t0
    if result.is_error:
        raise SystemExit(f"{tool} failed: {result.content[0].text}")
    return dt


async def bench(examples: list[str], repeat: int) -> dict[str, dict[str, float]]:
    from mcp import Client

    from adsl_mcp.config import ServerConfig
    from adsl_mcp.server import build_server

    table: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        async with Client(build_server(ServerConfig(workspace=tmp))) as c:
            for name in examples:
                source = (ROOT / "examples" / f"{name}.py").read_text()
                first = await c.call_tool("run_program", {"source": source, "render": True, "view_size": 512})
                asset = first.structured_content["asset_id"]
                await c.call_tool("export_asset", {"asset_id": asset, "format": "glb"})  # writes the cache
                await c.call_tool("render_views", {"asset_id": asset, "size": 512})
                fresh = iter(range(10_000))
                calls = {
                    "run_program (render, new geometry)": (
                        "run_program",
                        lambda source=source, fresh=fresh: {
                            "source": source + MARKER.format(z=0.005 + next(fresh) * 1e-4),
                            "render": True,
                            "view_size": 512,
                        },
                    ),
                    "run_program (render, same geometry)": (
                        "run_program",
                        {"source": source, "render": True, "view_size": 512},
                    ),
                    "run_program (no render)": ("run_program", {"source": source, "render": False}),
                    "edit_program (render, same geometry)": (
                        "edit_program",
                        {
                            "asset_id": asset,
                            "edits": [{"old": "scene =", "new": "scene  ="}],
                            "from_version": 1,
                            "render": True,
                            "view_size": 512,
                        },
                    ),
                    "check_constraints": (
                        "check_constraints",
                        {"asset_id": asset, "version": 1, "constraints": CONSTRAINTS},
                    ),
                    "check_constraints (+defaults)": (
                        "check_constraints",
                        {"asset_id": asset, "version": 1, "constraints": CONSTRAINTS, "include_defaults": True},
                    ),
                    "render_views (cached)": ("render_views", {"asset_id": asset, "version": 1, "size": 512}),
                    "inspect_asset": ("inspect_asset", {"asset_id": asset, "version": 1}),
                    "export_asset glb (cached)": ("export_asset", {"asset_id": asset, "version": 1, "format": "glb"}),
                }
                row = {}
                for label, (tool, args) in calls.items():
                    row[label] = statistics.median([await timed(c, tool, args) for _ in range(repeat)]) * 1000
                table[name] = row
    return table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--examples", default="table_with_books,cabinet,room")
    args = ap.parse_args()
    examples = [e.strip() for e in args.examples.split(",") if e.strip()]
    table = anyio.run(bench, examples, args.repeat)
    labels = list(next(iter(table.values())))
    width = max(map(len, labels))
    print(f"median ms per call, {args.repeat} warm calls each (in-memory MCP client)")
    print(f"{'tool':<{width}}  " + "  ".join(f"{e:>16}" for e in examples))
    for label in labels:
        print(f"{label:<{width}}  " + "  ".join(f"{table[e][label]:>16.1f}" for e in examples))


if __name__ == "__main__":
    main()
