"""Multi-user HTTP mode (issue 29, item 8), judged by effect through real streamable HTTP
clients: a bearer token per principal, one store each, 401 without a known token."""

from __future__ import annotations

import subprocess
import sys
import urllib.error
import urllib.request

import httpx2
import pytest
from mcp import Client, MCPError

from tests.test_server_sessions import BIG_RENDER
from tests.test_server_trusted_side import ROOT, _start_http

DESK = "from adsl import *\nscene = Cube((1.2, 0.6, 0.05), center=(0, 0, 0.7))\n"
TOKENS = {"alice": "alice-" + "a" * 30, "bob": "bob-" + "b" * 30}


class Bearer(httpx2.Auth):
    def __init__(self, token: str):
        self.token = token

    def auth_flow(self, request):
        request.headers["Authorization"] = f"Bearer {self.token}"
        yield request


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    workspace = tmp_path_factory.mktemp("multi")
    tokens = workspace.parent / f"{workspace.name}-tokens"
    tokens.write_text("# principals\n" + "".join(f"{name} {token}\n" for name, token in TOKENS.items()))
    tokens.chmod(0o600)
    proc, url = _start_http(workspace, "--auth-tokens", str(tokens), "--session-post-calls", "1")
    yield url
    proc.terminate()
    proc.wait(20)


def _status(url: str, token: str | None = None, data: bytes | None = None) -> int:
    headers = {"Content-Type": "application/json", "Accept": "application/json, text/event-stream"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    try:
        return urllib.request.urlopen(urllib.request.Request(url, data=data, headers=headers), timeout=20).status
    except urllib.error.HTTPError as exc:
        return exc.code


def _client(url: str, who: str) -> Client:
    return Client(url, auth=Bearer(TOKENS[who]))


def _text(result) -> str:
    return result.content[0].text


@pytest.mark.slow
async def test_each_principal_sees_and_edits_only_its_own_assets(server):
    async with _client(server, "alice") as alice, _client(server, "bob") as bob:
        mine = (
            await alice.call_tool("run_program", {"source": DESK, "name": "desk", "render": False})
        ).structured_content
        theirs = (
            await bob.call_tool("run_program", {"source": DESK, "name": "desk", "render": False})
        ).structured_content
        assert mine["ok"] and theirs["ok"]
        a, b = mine["asset_id"], theirs["asset_id"]
        assert a != b and a.startswith("desk") and b.startswith("desk")  # near-misses of each other

        listed = (await bob.call_tool("list_assets", {})).structured_content
        assert [x["asset_id"] for x in listed["assets"]] == [b]
        resources = [str(r.uri) for r in (await bob.list_resources()).resources]
        assert f"adsl://assets/{b}" in resources and not any(a in uri for uri in resources)

        for tool, args in [
            ("get_program", {"asset_id": a}),
            ("inspect_asset", {"asset_id": a}),
            ("check_constraints", {"asset_id": a, "constraints": [{"kind": "grounded"}]}),
            ("render_views", {"asset_id": a}),
            ("export_asset", {"asset_id": a, "format": "glb"}),
            ("edit_program", {"asset_id": a, "edits": [{"old": "0.7", "new": "0.9"}]}),
        ]:
            r = await bob.call_tool(tool, args)
            assert r.is_error and f"unknown asset_id {a!r}." in _text(r), (tool, _text(r))
            assert "Did you mean" not in _text(r) or f"{a!r}" not in _text(r).split("Did you mean")[1], _text(r)
        with pytest.raises(MCPError):
            await bob.read_resource(f"adsl://assets/{a}")

        typo = b[:-1] + ("0" if b[-1] != "0" else "1")
        r = await bob.call_tool("get_program", {"asset_id": typo})
        assert f"Did you mean {b!r}?" in _text(r), _text(r)  # only bob's own id is suggested
        assert a not in _text(r)

        own = (await alice.call_tool("list_assets", {})).structured_content["assets"]
        assert [(x["asset_id"], x["versions"]) for x in own] == [(a, 1)]  # bob's edit stored nothing
        assert not (await alice.call_tool("get_program", {"asset_id": a})).is_error

    view = server.removesuffix("/mcp") + f"/view/{a}/"
    assert _status(view, TOKENS["alice"]) == 200
    assert _status(view, TOKENS["bob"]) == 404
    assert _status(view) == 401


def test_a_missing_or_wrong_token_gets_401(server):
    body = b'{"jsonrpc": "2.0", "id": 1, "method": "tools/list", "params": {}}'
    assert _status(server, data=body) == 401
    assert _status(server, "alice-" + "a" * 29 + "b", data=body) == 401
    assert _status(server, TOKENS["alice"][:-1], data=body) == 401
    assert _status(server.removesuffix("/mcp") + "/view/anything/") == 401


@pytest.mark.slow
async def test_the_post_processing_cap_counts_per_principal(server):
    """2026-07-28 requests carry no session: in multi-user mode the principal is what is capped."""
    import anyio

    async with _client(server, "alice") as alice, _client(server, "alice") as again, _client(server, "bob") as bob:
        run = await alice.call_tool("run_program", {"source": DESK, "name": "desk", "render": False})
        assert run.structured_content["ok"], _text(run)
        asset = run.structured_content["asset_id"]
        results = {}

        async def long_render():
            results["render"] = await alice.call_tool("render_views", dict(BIG_RENDER, asset_id=asset))

        async with anyio.create_task_group() as tg:
            tg.start_soon(long_render)
            await anyio.sleep(3)  # a 2026-07-28 response may hold progress back; the render takes far longer
            busy = await again.call_tool(
                "check_constraints", {"asset_id": asset, "constraints": [{"kind": "grounded"}]}
            )
            other = await bob.call_tool("run_program", {"source": DESK, "render": False})
            results["during"] = "render" not in results
        assert results["during"], (
            "the render finished too soon to test the cap",
            _text(results["render"]),
            _text(busy),
        )
        assert busy.is_error and "busy: this session already has 1" in _text(busy), _text(busy)
        assert other.structured_content["ok"], _text(other)
        assert not results["render"].is_error, _text(results["render"])


@pytest.mark.parametrize(
    "line, mode, expected",
    [
        ("alice " + "a" * 30, 0o644, "lets other users read the tokens; run chmod 600"),
        ("alice short", 0o600, "use at least 16 random ones"),
        ("al/ice " + "a" * 30, 0o600, "must be 1-64 letters"),
    ],
)
def test_a_bad_token_file_is_a_usage_error_naming_the_problem(tmp_path, line, mode, expected):
    tokens = tmp_path / "tokens"
    tokens.write_text(line + "\n")
    tokens.chmod(mode)
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "adsl_mcp",
            "--transport",
            "http",
            "--auth-tokens",
            str(tokens),
            "--workspace",
            str(tmp_path / "ws"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
        env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)},
    )
    assert done.returncode == 2 and expected in done.stderr, done.stderr
