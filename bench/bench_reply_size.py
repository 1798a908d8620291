"""Reply sizes an agent pays for: text plus structured content, in characters.

Drives the real server through the SDK's in-memory client (which validates
every structured result against the tool's outputSchema) and measures, per
reply, the characters of its text blocks plus those of its structured content
as JSON (``json.dumps`` with its default separators, as a host that pastes it
into a prompt would). Images are not counted: they are billed by pixels.

    python bench/bench_reply_size.py          # prints the table, exits 1 if a target is missed

Targets (issue 14): get_dsl_reference at most 1.05 x the docs it delivers
(reference.md + example.md); run_program of TableWithBooks with render
<= 5k; a 13-part desk <= 8k; a 60-part asset (a stocked bookshelf) <= 10k;
check_constraints with 20 constraints <= 6k.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import anyio

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import _reply_programs as programs  # noqa: E402


def size(result) -> tuple[int, int]:
    """(text characters, structured-content characters) of one tool result."""
    text = sum(len(block.text) for block in result.content if block.type == "text")
    structured = len(json.dumps(result.structured_content)) if result.structured_content is not None else 0
    return text, structured


async def measure() -> list[tuple[str, int, int, float]]:
    """Rows of (reply, text, structured, target) for every reply the issue sets a target for."""
    from mcp import Client

    from adsl_mcp import docs
    from adsl_mcp.config import ServerConfig
    from adsl_mcp.server import build_server

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        server = build_server(ServerConfig(workspace=tmp))
        try:
            async with Client(server) as c:

                async def call(tool: str, args: dict):
                    r = await c.call_tool(tool, args)
                    if r.is_error:
                        raise SystemExit(f"{tool} failed: {r.content[0].text}")
                    return r

                r = await call("get_dsl_reference", {})
                rows.append(("get_dsl_reference", *size(r), 1.05 * (len(docs.reference()) + len(docs.example()))))
                r = await call("run_program", {"source": programs.table_with_books(), "render": True})
                rows.append(("run_program TableWithBooks, with render", *size(r), 5000))
                r = await call("run_program", {"source": programs.desk_13(), "render": True})
                if r.structured_content["part_count"] != 13:
                    raise SystemExit(f"the desk has {r.structured_content['part_count']} parts, not 13")
                desk = r.structured_content["asset_id"]
                rows.append(("run_program 13-part desk, with render", *size(r), 8000))
                r = await call("run_program", {"source": programs.STOCKED_BOOKSHELF, "render": True})
                if r.structured_content["part_count"] != 60:
                    raise SystemExit(f"the bookshelf has {r.structured_content['part_count']} parts, not 60")
                rows.append(("run_program 60-part stocked bookshelf, with render", *size(r), 10000))
                r = await call("check_constraints", {"asset_id": desk, "constraints": programs.DESK_CONSTRAINTS})
                rows.append(
                    (f"check_constraints, 20 on the desk ({len(r.structured_content['failed'])} fail)", *size(r), 6000)
                )
        finally:
            server.adsl_app.close()
    return rows


def table(rows: list[tuple[str, int, int, float]]) -> str:
    lines = ["| reply | text | structured | total | target |", "| --- | ---: | ---: | ---: | ---: |"]
    for name, text, structured, target in rows:
        total = text + structured
        mark = "" if total <= target else " (missed)"
        lines.append(f"| {name} | {text:,} | {structured:,} | {total:,} | <= {target:,.0f}{mark} |")
    return "\n".join(lines)


def main() -> int:
    rows = anyio.run(measure)
    print(table(rows))
    return 0 if all(t + s <= target for _, t, s, target in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
