"""Sharing one HTTP server (issue 29): a per-session cap on concurrent post-processing
calls, judged by effect through real streamable HTTP clients."""

from __future__ import annotations

import anyio
import pytest
from mcp import Client

from tests.test_server_trusted_side import _start_http

CUBE = "from adsl import *\nscene = Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1))\n"
BIG_RENDER = {"views": 16, "size": 2048, "elevation": 31, "composite": False}  # seconds of GL work


@pytest.fixture(scope="module")
def capped_url(tmp_path_factory):
    proc, url = _start_http(tmp_path_factory.mktemp("capped"), "--session-post-calls", "1")
    yield url
    proc.terminate()
    proc.wait(20)


@pytest.mark.slow
async def test_a_session_over_its_cap_is_told_busy_while_others_are_served(capped_url):
    # legacy clients: protocol 2026-07-28 has no sessions (with --auth-tokens the principal is capped)
    async with Client(capped_url, mode="legacy") as a, Client(capped_url, mode="legacy") as b:
        run = await a.call_tool("run_program", {"source": CUBE, "render": False})
        assert not run.is_error, run.content[0].text
        asset = run.structured_content["asset_id"]
        check = {"asset_id": asset, "constraints": [{"kind": "grounded"}]}
        started, results = anyio.Event(), {}

        async def on_progress(progress, total, message):
            started.set()

        async def long_render():
            results["render"] = await a.call_tool(
                "render_views", dict(BIG_RENDER, asset_id=asset), progress_callback=on_progress
            )

        async with anyio.create_task_group() as tg:
            tg.start_soon(long_render)
            await started.wait()
            await anyio.sleep(0.5)  # the render now holds this session's one slot
            busy = await a.call_tool("check_constraints", check)
            # another session is served meanwhile (run_program's default checks use the kept-free worker)
            other = await b.call_tool("run_program", {"source": CUBE, "render": False})
            results["during"] = "render" not in results
        assert results["during"], "the render finished too soon to test the cap"
        assert busy.is_error
        assert "busy: this session already has 1 post-processing call" in busy.content[0].text, busy.content[0].text
        assert "wait for one to finish" in busy.content[0].text
        assert not other.is_error and other.structured_content["ok"], other.content[0].text
        assert not results["render"].is_error, results["render"].content[0].text
        again = await a.call_tool("check_constraints", check)  # the slot is free again
        assert not again.is_error, again.content[0].text
