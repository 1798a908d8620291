"""The agent loop's environment runs through App like every other caller: its
constraint checks run in post-processing workers, so a checker that crashes
or overruns costs the loop one failed verdict, never the server."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import anyio
import pytest
from _agent_fakes import FakeEndpoint, Script
from mcp import Client

from adsl_mcp.agents.environment import TRACE_FILE, AppEnvironment, read_trace
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.postpool import PostProcessFailed
from adsl_mcp.server import build_server

pytestmark = pytest.mark.anyio

PILE = (
    "from adsl import *\nimport random\nrandom.seed(1)\npile = Asset('pile')\n"
    "for i in range(160):\n"
    "    pile.attach_part(f's{i}', Sphere(0.1, center=(random.uniform(0, 0.3), random.uniform(0, 0.3), "
    "random.uniform(0.1, 0.4))))\nscene = pile\n"
)
TABLE = (
    "from adsl import *\ntable = Asset('table')\n"
    "table.attach_part('top', Cube((1.0, 0.6, 0.05), center=(0, 0, 0.725)))\n"
    "for i, (x, y) in enumerate(((-0.45, -0.25), (0.45, -0.25), (0.45, 0.25), (-0.45, 0.25)), 1):\n"
    "    table.attach_part(f'leg_{i}', Cube((0.05, 0.05, 0.7), center=(x, y, 0.35)))\nscene = table\n"
)


@pytest.fixture
def anyio_backend():
    return "asyncio"


@pytest.fixture
def app(tmp_path):
    app = App(ServerConfig(workspace=tmp_path / "ws", workers=1))
    yield app
    app.close()


@pytest.mark.slow
async def test_a_checker_crash_in_the_loop_is_an_error_and_the_server_goes_on(app):
    env = AppEnvironment(app)
    run = await env.execute(PILE, asset_id=None, name="pile")
    assert run.ok, run.error
    failures: list[Exception] = []

    async def check() -> None:
        try:
            await env.check(run, [{"kind": "no_overlap", "a": "s*", "b": "s*", "id": "apart"}])
        except PostProcessFailed as exc:
            failures.append(exc)

    def crash_the_checker() -> None:
        for _ in range(400):  # wait until a worker is busy with the check, then crash it as native code would
            busy = app.post.busy_pids()
            if busy:
                time.sleep(0.2)
                os.kill(busy[0], signal.SIGSEGV)
                return
            time.sleep(0.02)

    killer = threading.Thread(target=crash_the_checker)
    killer.start()
    await check()
    killer.join(30)
    assert len(failures) == 1 and "the worker process crashed (SIGSEGV)" in str(failures[0])
    assert "The server is unaffected" in str(failures[0])
    # This process is alive and its next check is served by a fresh worker.
    summary = await env.check(run, [{"kind": "count", "part": "s*", "n": 160, "id": "all"}])
    assert [p["id"] for p in summary.passing][-1] == "all"


PLAN = json.dumps(
    {
        "object_name": "table",
        "components": [
            {"name": "top", "description": "1.0 x 0.6 x 0.05 m slab"},
            {"name": "leg_1", "description": "four legs"},
        ],
        "relations": [{"kind": "count", "part": "leg_*", "n": 4, "id": "four-legs"}],
        "critic_checklist": ["four legs"],
    }
)
APPROVE = json.dumps({"approved": True, "observations": ["fine"], "required_changes": []})
APPROVE_CODE = json.dumps(
    {"approved": True, "observations": ["fine"], "required_changes": [], "image_critic_corrections": []}
)


@pytest.mark.slow
async def test_a_stopped_check_reaches_the_critics_as_a_failed_verdict(app, monkeypatch):
    for name in (
        "ADSL_LLM_PROVIDER",
        "ADSL_LLM_BASE_URL",
        "ADSL_LLM_API_KEY",
        "ADSL_LLM_MODEL",
        "OPENAI_API_KEY",
        "ANTHROPIC_API_KEY",
    ):
        monkeypatch.delenv(name, raising=False)
    app.post.budgets["check"] = 1e-6  # every constraint check overruns: its worker is killed
    script = Script(
        {
            "planner": [PLAN],
            "coder": [f"```python\n{TABLE}```"],
            "image_critic": [APPROVE],
            "code_critic": [APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "openai") as fake:
        for key, value in fake.env().items():
            monkeypatch.setenv(key, value)
        async with Client(build_server(app.config, app=app)) as client:
            r = await client.call_tool("create_asset", {"request": "a table", "max_rounds": 1})
            assert not r.is_error, r.content[0].text
            assert "the checker failed" in script.by_role("image_critic")[0].seen
            assert "did not finish within" in script.by_role("image_critic")[0].seen
            app.post.budgets["check"] = 60.0
            again = await client.call_tool(
                "check_constraints",
                {
                    "asset_id": r.structured_content["asset_id"],
                    "constraints": [{"kind": "count", "part": "leg_*", "n": 4}],
                },
            )
            assert not again.is_error and again.structured_content["passed"]


async def test_traces_append_under_the_assets_lock(app):
    """Concurrent saves (two loops on one asset) keep every run."""
    rec = app.store.add_version("# x", name="thing")
    env = AppEnvironment(app)
    async with anyio.create_task_group() as tg:
        for i in range(12):
            tg.start_soon(env.save_trace, rec.asset_id, {"round": i})
    runs = read_trace(app.store, rec.asset_id)["runs"]
    assert sorted(r["round"] for r in runs) == list(range(12))
    assert (app.store.asset_dir(rec.asset_id) / TRACE_FILE).is_file()


def test_asset_files_stay_beside_the_versions(app):
    rec = app.store.add_version("# x", name="thing")
    with pytest.raises(ValueError, match="would overwrite a version"):
        app.store.write_file(rec.asset_id, "v1/program.py", "x")
    with pytest.raises(ValueError, match="must be relative"):
        app.store.write_file(rec.asset_id, "../other/trace.json", "x")
    app.store.write_files(rec.asset_id, {"reference_0.png": b"a", "reference_1.png": b"b"})
    app.store.write_files(rec.asset_id, {"reference_0.jpeg": b"c"}, replacing="reference_*")
    assert sorted(p.name for p in app.store.asset_dir(rec.asset_id).glob("reference_*")) == ["reference_0.jpeg"]
    from adsl_mcp.store import UnknownAssetError

    with pytest.raises(UnknownAssetError):
        app.store.write_file("no-such-asset", "trace.json", "{}")
