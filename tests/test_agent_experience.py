"""What an agent sees when it makes the usual mistakes, through the in-memory MCP client.

Each test is a mistake a reviewer made while building assets only through the
tools; it pins the reply that tells the agent how to fix it.
"""

from __future__ import annotations

import pytest
from mcp import Client

from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.server import build_server


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("ws"), workers=1))
    yield app
    app.close()


@pytest.fixture(scope="module")
def server(app):
    return build_server(app.config, app=app)


def text_of(result) -> str:
    return "\n".join(c.text for c in result.content if c.type == "text")


async def run(server, source: str, **kw):
    async with Client(server) as c:
        return await c.call_tool("run_program", {"source": source, "render": False, **kw})


async def test_missing_scene_names_the_asset_the_program_built(server):
    r = await run(server, "from adsl import *\nchair = Cube(0.4, center=(0, 0, 0.2))\n")
    assert r.is_error
    assert r.structured_content["error"]["type"] == "MissingScene"
    assert "such as `scene = chair`" in text_of(r)
