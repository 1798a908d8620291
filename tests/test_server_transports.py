"""The real entry point over stdio and streamable HTTP, and a third-party client (MCP Inspector)."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
import warnings
from pathlib import Path

import pytest
from external_tools import needs
from mcp import Client, MCPDeprecationWarning, StdioServerParameters

from adsl_mcp.server import TOOL_NAMES

# slow: the server over stdio and HTTP in subprocesses, and the MCP Inspector
pytestmark = pytest.mark.slow

warnings.filterwarnings("ignore", category=MCPDeprecationWarning)
ROOT = Path(__file__).resolve().parents[1]
INSPECTOR = ROOT / "node_modules" / ".bin" / "mcp-inspector"
CUBE = "from adsl import *\nprint('hello from the program')\nscene = Cube(0.5, center=(0, 0, 0.25))\n"


def _env() -> dict[str, str]:
    # stdio clients pass only HOME/PATH/...; the server needs the repo on its path.
    keep = {k: v for k, v in os.environ.items() if k in ("HOME", "PATH", "LANG", "PYOPENGL_PLATFORM")}
    return keep | {"PYTHONPATH": str(ROOT), "PYTHONUNBUFFERED": "1"}


async def test_stdio_entry_point_serves_tools_images_and_resources(tmp_path):
    params = StdioServerParameters(
        command=sys.executable, args=["-m", "adsl_mcp", "--workspace", str(tmp_path)], env=_env(), cwd=str(tmp_path)
    )
    async with Client(params, mode="legacy") as c:
        assert set(TOOL_NAMES) <= {t.name for t in (await c.list_tools()).tools}
        r = await c.call_tool("run_program", {"source": CUBE, "view_size": 64})
        assert not r.is_error, r.content[0].text
        assert [b.type for b in r.content] == ["text", "image"]
        assert "\nstdout:\nhello from the program" in r.content[0].text  # program output, not the wire
        program = await c.read_resource(r.structured_content["resources"]["program"])
        assert program.contents[0].text == CUBE
    assert (tmp_path / "index.sqlite").exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def http_server(tmp_path_factory):
    port = _free_port()
    workspace = tmp_path_factory.mktemp("http")
    proc = subprocess.Popen(
        [sys.executable, "-m", "adsl_mcp", "--transport", "http", "--port", str(port), "--workspace", str(workspace)],
        env=_env() | {"PATH": os.environ["PATH"]},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    url = f"http://127.0.0.1:{port}/mcp"
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            urllib.request.urlopen(url, timeout=1)
        except urllib.error.HTTPError:
            break  # up: a bare GET without a session is refused
        except OSError:
            if proc.poll() is not None:
                raise RuntimeError(proc.stderr.read().decode()) from None
            time.sleep(0.2)
    yield url
    proc.terminate()
    proc.wait(20)
    assert proc.stdout.read() == b""  # HTTP mode prints nothing on stdout either


@pytest.mark.parametrize("mode", ["legacy", "auto"])
async def test_http_transport(http_server, mode):
    async with Client(http_server, mode=mode) as c:
        assert set(TOOL_NAMES) <= {t.name for t in (await c.list_tools()).tools}
        r = await c.call_tool("run_program", {"source": CUBE, "render": False})
        assert r.structured_content["ok"]
        asset = r.structured_content["asset_id"]
        r = await c.call_tool("inspect_asset", {"asset_id": asset})
        assert r.structured_content["part_count"] == 1
    # the viewer add-on's page is served by the same HTTP server
    page = urllib.request.urlopen(http_server.removesuffix("/mcp") + f"/view/{asset}/", timeout=10)
    assert page.status == 200 and b"<html" in page.read().lower()


async def test_http_stateless_mode_serves_legacy_clients(tmp_path):
    port = _free_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "adsl_mcp",
            "--transport",
            "http",
            "--stateless",
            "--port",
            str(port),
            "--workspace",
            str(tmp_path),
        ],
        env=_env(),
        stderr=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}/mcp"
    try:
        for _ in range(300):
            try:
                urllib.request.urlopen(url, timeout=1)
            except urllib.error.HTTPError:
                break
            except OSError:
                time.sleep(0.2)
        async with Client(url, mode="legacy") as c:
            r = await c.call_tool("run_program", {"source": CUBE, "render": False})
            assert r.structured_content["ok"]
            r = await c.call_tool("list_assets", {})
            assert r.structured_content["total"] == 1
    finally:
        proc.terminate()
        proc.wait(20)


def test_http_rejects_foreign_host_headers(http_server):
    body = json.dumps({"jsonrpc": "2.0", "id": 1, "method": "tools/list"}).encode()
    request = urllib.request.Request(
        http_server,
        data=body,
        method="POST",
        headers={
            "Host": "evil.example",
            "Content-Type": "application/json",
            "Accept": "application/json, text/event-stream",
        },
    )
    with pytest.raises(urllib.error.HTTPError) as exc:
        urllib.request.urlopen(request, timeout=10)
    assert exc.value.code == 421  # DNS-rebinding protection on the loopback default


def test_help_documents_every_option():
    out = subprocess.run(
        [sys.executable, "-m", "adsl_mcp", "--help"], capture_output=True, text=True, env=_env(), timeout=60
    ).stdout
    for option in (
        "--workspace",
        "--transport",
        "--host",
        "--port",
        "--timeout",
        "--memory",
        "--workers",
        "--unsafe-no-sandbox",
        "--log-level",
    ):
        assert option in out
    bad = subprocess.run(
        [sys.executable, "-m", "adsl_mcp", "--workers", "0"], capture_output=True, text=True, env=_env(), timeout=60
    )
    assert bad.returncode == 2 and bad.stdout == ""
    assert "argument --workers: '0' is out of range: give 1 to 256 programs at once" in bad.stderr


@needs(shutil.which("node") is not None and INSPECTOR.exists(), "the MCP Inspector needs node and npm ci")
def test_mcp_inspector_cli_lists_and_calls_tools(tmp_path):
    # A Claude-Desktop-shaped config file, as users write it.
    config = tmp_path / "claude_desktop_config.json"
    config.write_text(
        json.dumps(
            {
                "mcpServers": {
                    "adsl": {
                        "command": sys.executable,
                        "args": ["-m", "adsl_mcp", "--workspace", str(tmp_path / "ws")],
                        "env": {"PYTHONPATH": str(ROOT)},
                    }
                }
            }
        )
    )
    base = [str(INSPECTOR), "--cli", "--config", str(config), "--server", "adsl"]
    listed = subprocess.run(base + ["--method", "tools/list"], capture_output=True, text=True, timeout=120)
    assert listed.returncode == 0, listed.stderr
    tools = {t["name"]: t for t in json.loads(listed.stdout)["tools"]}
    assert set(TOOL_NAMES) <= set(tools)
    assert tools["list_assets"]["annotations"]["readOnlyHint"] is True
    called = subprocess.run(
        base + ["--method", "tools/call", "--tool-name", "run_program", "--tool-arg", f"source={CUBE}", "render=false"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert called.returncode == 0, called.stderr
    result = json.loads(called.stdout)
    assert result["structuredContent"]["ok"] is True and not result.get("isError")
    assert result["content"][0]["text"].startswith("OK: stored")
    prompt = subprocess.run(
        base + ["--method", "prompts/get", "--prompt-name", "workflow", "--prompt-args", "request=a garden bench"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert prompt.returncode == 0, prompt.stderr
    assert "a garden bench" in json.loads(prompt.stdout)["messages"][0]["content"]["text"]


def test_stdio_stdout_carries_only_protocol_messages(tmp_path):
    """Raw JSON-RPC: every line the server writes is a JSON-RPC message, even
    when the program prints, the sandbox starts and the renderer initialises."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "adsl_mcp", "--workspace", str(tmp_path), "--log-level", "info"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=_env(),
    )

    def send(message: dict) -> None:
        proc.stdin.write((json.dumps(message) + "\n").encode())
        proc.stdin.flush()

    send(
        {
            "jsonrpc": "2.0",
            "id": 1,
            "method": "initialize",
            "params": {
                "protocolVersion": "2025-06-18",
                "capabilities": {},
                "clientInfo": {"name": "raw", "version": "0"},
            },
        }
    )
    send({"jsonrpc": "2.0", "method": "notifications/initialized"})
    send(
        {
            "jsonrpc": "2.0",
            "id": 2,
            "method": "tools/call",
            "params": {"name": "run_program", "arguments": {"source": CUBE, "view_size": 64}},
        }
    )
    lines = []
    deadline = time.time() + 120
    while time.time() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if json.loads(line).get("id") == 2:
            break
    proc.stdin.close()  # end of input: the server exits
    rest = proc.stdout.read()
    proc.wait(30)
    proc.stderr.close()
    lines += rest.splitlines(keepends=True)
    messages = [json.loads(line) for line in lines if line.strip()]  # raises on any stray text
    assert all(m.get("jsonrpc") == "2.0" for m in messages)
    result = next(m for m in messages if m.get("id") == 2)["result"]
    assert result["structuredContent"]["ok"] and not result.get("isError")
    assert "\nstdout:\nhello from the program" in result["content"][0]["text"]
