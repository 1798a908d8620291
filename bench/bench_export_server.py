"""First exports through the MCP server, cold: every example's ``export_asset`` urdf and mjcf.

Run from the repo root: ``python bench/bench_export_server.py [EXAMPLE ...]``.

One App and server over a fresh workspace, its on-disk caches (the hull store
and anything else :mod:`adsl.user_cache` keeps) in a new empty folder, the
SDK's in-memory client: per example ``run_program`` (its default checks and
render run then, not timed here), then ``export_asset`` urdf, then mjcf, each
timed from the client. The post-processing budget per export is
``adsl_mcp.postpool.BUDGETS["export"]`` (60 s); a reply that is an error is
printed as such. Figures are wall clock on a shared machine.
"""

from __future__ import annotations

import asyncio
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


async def _main(names: list[str]) -> None:
    from mcp import Client

    from adsl_mcp.app import App
    from adsl_mcp.config import ServerConfig
    from adsl_mcp.postpool import BUDGETS
    from adsl_mcp.server import build_server

    examples = sorted((ROOT / "examples").glob("*.py"))
    if names:
        examples = [p for p in examples if p.stem in names]
    with tempfile.TemporaryDirectory(prefix="adsl-server-cold-") as tmp:
        app = App(ServerConfig(workspace=Path(tmp) / "ws", workers=1))
        try:
            server = build_server(app.config, app=app)
            print(f"export budget {BUDGETS['export']:g} s")
            print(f"{'example':<16} {'urdf s':>7} {'mjcf s':>7}  reply")
            async with Client(server) as client:
                for path in examples:
                    ran = await client.call_tool("run_program", {"source": path.read_text()})
                    text = "\n".join(c.text for c in ran.content if c.type == "text")
                    asset = ran.structured_content.get("asset_id") if ran.structured_content else None
                    if ran.is_error or not asset:
                        print(f"{path.stem:<16} run_program failed: {text[:200]}")
                        continue
                    row, notes = [], []
                    for fmt in ("urdf", "mjcf"):
                        t0 = time.perf_counter()
                        out = await client.call_tool("export_asset", {"asset_id": asset, "format": fmt})
                        row.append(time.perf_counter() - t0)
                        if out.is_error:
                            notes.append(
                                f"{fmt} ERROR: " + " ".join(c.text for c in out.content if c.type == "text")[:160]
                            )
                    print(f"{path.stem:<16} {row[0]:>7.2f} {row[1]:>7.2f}  {'; '.join(notes) or 'ok'}", flush=True)
        finally:
            app.close()


def main() -> None:
    cache = tempfile.mkdtemp(prefix="adsl-cold-cache-")
    os.environ["ADSL_CACHE_DIR"] = cache  # before anything reads it, here and in the workers
    os.environ["XDG_CACHE_HOME"] = cache
    asyncio.run(_main(sys.argv[1:]))


if __name__ == "__main__":
    main()
