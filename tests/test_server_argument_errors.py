"""Rejected tool and prompt arguments reach the agent as a fix it can make.

Through the in-memory MCP client: each reply names the argument, shows what
was sent, says what is accepted, and spots a renamed argument.
"""

from __future__ import annotations

import pytest
from mcp import Client, MCPError

from adsl_mcp.tools.arguments import describe

# slow: a real App and server
pytestmark = pytest.mark.slow


async def call(server, tool: str, arguments: dict) -> str:
    async with Client(server) as c:
        r = await c.call_tool(tool, arguments)
    assert r.is_error
    return "\n".join(block.text for block in r.content if block.type == "text")


async def test_a_missing_argument_is_named_with_what_it_takes(server):
    text = await call(server, "run_program", {})
    assert text.startswith("run_program was called with invalid arguments:\n- `source` is required but missing.")
    assert "It takes a string: A complete aDSL program" in text
    assert text.endswith("Call run_program again with these fixed; nothing was run or stored.")
    assert "pydantic" not in text and "Arguments" not in text


async def test_a_renamed_argument_is_spotted(server):
    text = await call(server, "run_program", {"program": "scene = 1"})
    assert "`source` is required but missing (you passed `program`: rename it to `source`)" in text
    text = await call(server, "render_views", {"id": "a", "colour": 1})
    assert "(you passed `id`: rename it to `asset_id`)" in text
    assert "- not arguments of render_views: `colour`; it takes `asset_id`, `version`, `views`" in text


async def test_a_wrong_value_shows_the_value_and_the_accepted_range(server):
    text = await call(server, "render_views", {"asset_id": "x", "size": "big"})
    assert '- `size` = "big": input should be a valid integer' in text
    assert "It takes an integer from 16 to 2048 (default 1024): Pixel size of each (square) view." in text
    text = await call(server, "list_assets", {"limit": -3})
    assert "- `limit` = -3: input should be greater than or equal to 1. It takes an integer from 1 to 500" in text


async def test_a_wrong_choice_lists_the_choices(server):
    text = await call(server, "export_asset", {"asset_id": "x", "format": "fbx"})
    assert '- `format` = "fbx"' in text
    assert 'It takes one of "glb", "obj", "stl", "ply", "urdf"' in text


async def test_a_misspelt_tool_gets_the_nearest_name_and_the_list(server):
    text = await call(server, "run_progam", {})
    assert text.startswith("Unknown tool 'run_progam'. Did you mean `run_program`? The tools are: ")
    assert "check_constraints" in text and "get_dsl_reference" in text


async def test_an_error_raised_by_the_tool_itself_keeps_its_own_text(server):
    text = await call(server, "render_views", {"asset_id": "no-such-asset"})
    assert "no-such-asset" in text and "invalid arguments" not in text


async def test_a_prompt_without_its_required_argument_says_which(server):
    async with Client(server) as c:
        with pytest.raises(MCPError) as info:
            await c.get_prompt("workflow", {})
        assert info.value.code == -32602
        assert info.value.message == (
            "The `workflow` prompt needs more arguments:\n- `request` is required: What to model.\n"
            "Optional: `max_rounds`."
        )
        with pytest.raises(MCPError, match=r"`request` is required \(you passed `task`: rename it\)"):
            await c.get_prompt("workflow", {"task": "a chair"})
        with pytest.raises(MCPError, match=r"Unknown prompt 'workflo'. Did you mean `workflow`\?"):
            await c.get_prompt("workflo", {})
        ok = await c.get_prompt("workflow", {"request": "a chair"})
        assert "a chair" in ok.messages[0].content.text


def test_describe_reads_unions_lists_refs_and_bounds():
    assert describe({"anyOf": [{"type": "integer"}, {"type": "null"}], "default": None}) == (
        "an integer or null (default null)"
    )
    assert describe({"type": "array", "items": {"type": "string"}}) == "a list of strings"
    assert describe({"type": "number", "minimum": 0}) == "a number of at least 0"
    assert describe({}) is None
