"""The MCP surface through the SDK's in-memory client: tools, schemas, prompts, errors."""

from __future__ import annotations

import warnings

import pytest
from mcp import Client, MCPDeprecationWarning, MCPError

from adsl_mcp.config import ServerConfig
from adsl_mcp.roles import ROLES, load_prompt
from adsl_mcp.server import TOOL_NAMES, build_server

# slow: a real App and server
pytestmark = pytest.mark.slow

warnings.filterwarnings("ignore", category=MCPDeprecationWarning)
MODES = pytest.mark.parametrize("mode", ["legacy", "auto"])  # 2025-11-25 handshake / 2026-07-28

READ_ONLY = {"get_dsl_reference", "check_constraints", "inspect_asset", "list_assets", "get_program"}


@pytest.fixture
def server(tmp_path):
    srv = build_server(ServerConfig(workspace=tmp_path))
    yield srv
    srv.adsl_app.close()


@MODES
async def test_tools_have_schemas_annotations_and_descriptions(server, mode):
    async with Client(server, mode=mode) as c:
        tools = {t.name: t for t in (await c.list_tools()).tools}
    assert set(TOOL_NAMES) <= set(tools)
    for name in TOOL_NAMES:
        tool = tools[name]
        assert tool.description and len(tool.description) > 40, name
        assert tool.output_schema and tool.output_schema.get("type") == "object", name
        a = tool.annotations
        assert a.read_only_hint is (name in READ_ONLY), name
        assert a.destructive_hint is False and a.idempotent_hint is not None, name
        for prop, schema in tool.input_schema.get("properties", {}).items():
            assert schema.get("description") or "$ref" in schema or "anyOf" in schema, (name, prop)
    assert tools["run_program"].annotations.idempotent_hint is False
    assert tools["run_program"].input_schema["required"] == ["source"]
    assert set(tools["edit_program"].input_schema["required"]) == {"asset_id", "edits"}
    assert "ok" in tools["run_program"].output_schema["properties"]


@MODES
async def test_unknown_asset_is_a_tool_error_that_says_what_to_do(server, mode):
    async with Client(server, mode=mode) as c:
        for tool, args in [
            ("get_program", {"asset_id": "nope-123456"}),
            ("inspect_asset", {"asset_id": "nope-123456"}),
            ("render_views", {"asset_id": "nope-123456"}),
            ("export_asset", {"asset_id": "nope-123456", "format": "glb"}),
            ("edit_program", {"asset_id": "nope-123456", "edits": [{"old": "a", "new": "b"}]}),
        ]:
            r = await c.call_tool(tool, args)
            assert r.is_error, tool
            assert "unknown asset_id 'nope-123456'" in r.content[0].text and "list_assets" in r.content[0].text
        r = await c.call_tool("export_asset", {"asset_id": "nope-123456", "format": "fbx"})
        assert r.is_error and "fbx" in r.content[0].text
        r = await c.call_tool("list_assets", {})
        assert not r.is_error and r.structured_content == {"assets": [], "total": 0, "next_offset": None}


@MODES
async def test_prompts_cover_every_role(server, mode):
    async with Client(server, mode=mode) as c:
        prompts = {p.name: p for p in (await c.list_prompts()).prompts}
        assert set(ROLES) <= set(prompts)
        r = await c.get_prompt("workflow", {"request": "a round side table"})
        text = r.messages[0].content.text
        assert "a round side table" in text
        for tool in ("run_program", "check_constraints", "render_views", "edit_program"):
            assert tool in text
        r = await c.get_prompt("debugger", {"program": "scene = Cube(1)", "error": "NameError at line 1"})
        assert "scene = Cube(1)" in r.messages[0].content.text and "NameError" in r.messages[0].content.text
        r = await c.get_prompt("image_critic", {"request": "a lamp", "round": "2", "max_rounds": "5"})
        assert "round 2 of at most 5" in r.messages[0].content.text
        for role, args in [
            ("planner", {"request": "a bunk bed"}),
            ("coder", {"request": "a bunk bed", "plan": "two beds stacked"}),
            ("code_critic", {"request": "a bunk bed", "program": "scene = Bed()"}),
        ]:
            text = (await c.get_prompt(role, args)).messages[0].content.text
            assert "a bunk bed" in text and "$" not in text.replace("$ADSL", "")  # every placeholder filled
            assert "align_anchors" in text  # the DSL reference is included


def test_prompt_files_declare_their_role():
    for role in ROLES:
        prompt = load_prompt(role)
        assert prompt.role == role and "$request" in prompt.body
    with pytest.raises(KeyError, match="roles are"):
        load_prompt("poet")


@MODES
async def test_unknown_resources_are_not_found(server, mode):
    async with Client(server, mode=mode) as c:
        with pytest.raises(MCPError, match="unknown asset_id"):
            await c.read_resource("adsl://assets/nope-123456")
        with pytest.raises(MCPError, match="no example named"):
            await c.read_resource("adsl://examples/no_such_thing")


def test_claude_desktop_config_is_absolute_and_runnable(tmp_path, capsys):
    import json
    import os

    from adsl_mcp.server import main

    main(["--claude-desktop-config", "--workspace", str(tmp_path / "ws"), "--timeout", "45"])
    entry = json.loads(capsys.readouterr().out)["mcpServers"]["adsl"]
    assert os.path.isabs(entry["command"]) and os.path.exists(entry["command"])
    args = entry["args"]
    assert args[args.index("--workspace") + 1] == str((tmp_path / "ws").resolve())
    assert args[args.index("--timeout") + 1] == "45.0"
