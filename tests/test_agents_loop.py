"""The Plan-Execute-Critic loop end to end through MCP: real sandbox, renderer,
checker and store; only the model is scripted (behind the real SDKs)."""

from __future__ import annotations

import base64
import io
import json
import warnings

import pytest
from _agent_fakes import FakeEndpoint, Script, sampling_callback
from mcp import Client, MCPDeprecationWarning
from PIL import Image

from adsl_mcp.agents.memory import numbered
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.server import build_server

# slow: the agent loop over a real App: up to 28 s a test
pytestmark = [pytest.mark.slow, pytest.mark.anyio]
ENV_VARS = (
    "ADSL_LLM_PROVIDER",
    "ADSL_LLM_BASE_URL",
    "ADSL_LLM_API_KEY",
    "ADSL_LLM_MODEL",
    "ADSL_LLM_TIMEOUT",
    # credentials the SDKs find on their own
    "OPENAI_API_KEY",
    "OPENAI_ADMIN_KEY",
    "ANTHROPIC_API_KEY",
    "ANTHROPIC_AUTH_TOKEN",
    "ANTHROPIC_PROFILE",
    "ANTHROPIC_CONFIG_DIR",
    "ANTHROPIC_IDENTITY_TOKEN",
    "ANTHROPIC_IDENTITY_TOKEN_FILE",
)


@pytest.fixture
def anyio_backend():
    return "asyncio"


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("agents"), workers=2))
    yield app
    app.close()


@pytest.fixture
def server(app, monkeypatch):
    for name in ENV_VARS:
        monkeypatch.delenv(name, raising=False)
    return build_server(app.config, app=app)  # the agent tools arrive through the add-on hook


def use(monkeypatch, fake: FakeEndpoint) -> None:
    for key, value in fake.env().items():
        monkeypatch.setenv(key, value)


def table(legs: int = 4, *, typo: bool = False, floating: bool = False) -> str:
    corners = ((-0.45, -0.25), (0.45, -0.25), (0.45, 0.25), (-0.45, 0.25))[:legs]
    cube = "Cub" if typo else "Cube"
    lines = [
        "from adsl import *",
        "",
        'table = Asset("table")',
        f'table.attach_part("top", {cube}((1.0, 0.6, 0.05), center=(0, 0, 0.725)))',
        f"for i, (x, y) in enumerate({corners!r}, 1):",
        '    table.attach_part(f"leg_{i}", Cube((0.05, 0.05, 0.7), center=(x, y, 0.35)))',
    ]
    if floating:
        lines.append('table.attach_part("lamp", Sphere(0.1, center=(0, 0, 1.5)))')
    lines.append("scene = table")
    return "\n".join(lines) + "\n"


def coder(program: str) -> str:
    return f"Here is the program.\n\n```python\n{program}```\n"


PLAN = json.dumps(
    {
        "object_name": "table",
        "components": [
            {"name": "top", "description": "1.0 x 0.6 x 0.05 m slab at 0.75 m"},
            {"name": "leg_1", "description": "four 0.05 m square legs, 0.7 m tall, under the corners"},
        ],
        "relations": [{"kind": "count", "part": "leg_*", "n": 4, "id": "four-legs"}, {"kind": "grounded"}],
        "critic_checklist": ["four legs, one under each corner", "the top rests on the legs"],
    }
)
APPROVE = json.dumps({"approved": True, "observations": ["looks right"], "required_changes": []})
APPROVE_CODE = json.dumps(
    {"approved": True, "observations": ["the code matches"], "required_changes": [], "image_critic_corrections": []}
)
ADD_LEG = json.dumps(
    {
        "approved": False,
        "observations": ["one corner has no leg"],
        "required_changes": ["add the fourth leg under the back-left corner"],
    }
)
ADD_LEG_CODE = json.dumps(
    {
        "approved": False,
        "observations": ["only three corners are listed"],
        "required_changes": ["add (-0.45, 0.25) to the corner list"],
        "image_critic_corrections": [],
    }
)
DEBUG = json.dumps(
    {"bug_description": "line 4 calls Cub, which does not exist", "suggested_fix": "call Cube instead of Cub"}
)


async def test_failed_program_goes_to_the_debugger_and_the_fix_runs(server, app, monkeypatch):
    script = Script(
        {
            "planner": [PLAN],
            "coder": [coder(table(typo=True)), coder(table())],
            "debugger": [DEBUG],
            "image_critic": [APPROVE],
            "code_critic": [APPROVE_CODE],
        }
    )
    progress = []

    async def on_progress(done, total, message):
        progress.append(message)

    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool(
                "create_asset",
                {"request": "a simple four-legged table", "max_rounds": 4},
                progress_callback=on_progress,
            )
            assert not r.is_error, r.content[0].text
            out = r.structured_content
            trace = json.loads((await client.read_resource(out["trace_uri"])).contents[0].text)

    assert script.roles() == ["planner", "coder", "debugger", "coder", "image_critic", "code_critic"]
    debugger_input = script.by_role("debugger")[0].seen
    assert "NameError" in debugger_input and "Cub" in debugger_input
    # The repair Coder sees the diagnosis and only its latest program.
    repair = script.by_role("coder")[1].seen
    assert "call Cube instead of Cub" in repair and repair.count("Your latest program") == 1
    assert out["approved"] and out["rounds"] == 2 and out["best_round"] == 2 and out["stopped"] == "approved"
    versions = app.store.versions(out["asset_id"])
    assert [v.status for v in versions] == ["failed", "ok"] and out["version"] == versions[1].version
    assert out["history"][0]["executed"] is False and "NameError" in out["history"][0]["error"]
    # Both critics saw the render (one composite grid image each).
    assert [c.images for c in script.calls if c.role.endswith("critic")] == [1, 1]
    assert any("debugger" in m for m in progress) and any("code critic" in m for m in progress)
    # Hosts that read only content get a text account and the best version's render.
    assert [b.type for b in r.content] == ["text", "image"] and "approved" in r.content[0].text
    assert [c["role"] for c in trace["runs"][-1]["calls"]] == script.roles()
    assert all(c["input_tokens_est"] > 0 for c in trace["runs"][-1]["calls"])


async def test_critic_change_request_is_revised_and_approved(server, app, monkeypatch):
    script = Script(
        {
            "planner": [PLAN],
            "coder": [coder(table(legs=3)), coder(table())],
            "image_critic": [ADD_LEG, APPROVE],
            "code_critic": [ADD_LEG_CODE, APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "anthropic") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a simple four-legged table", "max_rounds": 3})
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert out["approved"] and out["rounds"] == 2 and out["version"] == 2
    first = out["history"][0]
    assert first["executed"] and not first["approved"] and first["failing"] == 1
    assert first["required_changes"] == ["add (-0.45, 0.25) to the corner list"]
    # The measured verdict reached the critics and, with the change, the Coder.
    assert "four-legs" in script.by_role("image_critic")[0].seen
    revision = script.by_role("coder")[1].seen
    assert "add (-0.45, 0.25) to the corner list" in revision and "four-legs" in revision
    # The DSL docs head of the Planner, Coder and Code Critic prompts is marked for the prompt cache.
    assert all(c.cached > 4000 for c in script.calls if c.role in ("planner", "coder", "code_critic"))
    # Renders are transient: the second Image Critic call carries one image, not two.
    assert [c.images for c in script.by_role("image_critic")] == [1, 1]
    # Earlier verdicts stay available to the Image Critic as text.
    assert "add the fourth leg" in script.by_role("image_critic")[1].seen


async def test_max_rounds_returns_the_best_round_unapproved(server, app, monkeypatch):
    script = Script(
        {
            "planner": [PLAN],
            "coder": [coder(table(legs=3)), coder(table(legs=2, floating=True))],
            "image_critic": [ADD_LEG],
            "code_critic": [ADD_LEG_CODE],
        }
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MCPDeprecationWarning)
        async with Client(server, mode="legacy", sampling_callback=sampling_callback(script)) as client:
            r = await client.call_tool("create_asset", {"request": "a simple four-legged table", "max_rounds": 2})
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert not out["approved"] and out["stopped"] == "max_rounds" and out["rounds"] == 2
    # The last round is critiqued too, and the better first round is returned.
    assert script.roles() == ["planner", "coder", "image_critic", "code_critic", "coder", "image_critic", "code_critic"]
    assert [h["failing"] for h in out["history"]] == [1, 2]
    assert out["best_round"] == 1 and out["version"] == out["history"][0]["version"]
    assert [f["id"] for f in out["failing"]] == ["four-legs"]


async def test_malformed_json_is_sent_back_and_retried(server, monkeypatch):
    script = Script({"planner": ["Sure! {object_name: table, components: [", PLAN]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("plan_asset", {"request": "a simple four-legged table"})
    assert not r.is_error, r.content[0].text
    assert r.structured_content["object_name"] == "table"
    assert r.structured_content["relations"][1]["id"] == "r2-grounded"
    first, second = script.by_role("planner")
    assert "could not be used" in second.texts[-1] and "JSON" in second.texts[-1]
    assert first.texts[0] in second.texts  # the retry keeps the original request


async def test_invalid_constraint_in_plan_is_explained_to_the_planner(server, monkeypatch):
    bad = json.loads(PLAN)
    bad["relations"] = [{"kind": "touching", "a": "top", "b": "leg_*"}]
    script = Script({"planner": [json.dumps(bad), PLAN]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("plan_asset", {"request": "a table"})
    assert not r.is_error
    feedback = script.by_role("planner")[1].texts[-1]
    assert "relations" in feedback and "touching" in feedback


async def test_plan_without_a_checkable_constraint_goes_back_to_the_planner(server, monkeypatch):
    words = json.loads(PLAN)
    words["relations"] = ["the top rests on the four legs", "the legs stand under the corners"]
    good = json.loads(PLAN)
    good["relations"].append("the top overhangs the legs a little")  # a note beside the constraints
    script = Script({"planner": [json.dumps(words), json.dumps(good)]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("plan_asset", {"request": "a simple four-legged table"})
    assert not r.is_error, r.content[0].text
    assert len(script.by_role("planner")) == 2
    feedback = script.by_role("planner")[1].texts[-1]
    assert "nothing to check" in feedback and "constraint objects" in feedback
    assert "supported_by" in feedback and "joint_motion" in feedback  # the kinds are listed
    relations = r.structured_content["relations"]
    assert relations[-1] == "the top overhangs the legs a little" and relations[0]["id"] == "four-legs"


async def test_planner_that_never_gives_a_checkable_plan_fails_clearly(server, monkeypatch):
    words = json.loads(PLAN)
    words["relations"] = ["the top rests on the four legs"]
    script = Script({"planner": [json.dumps(words)]})
    with FakeEndpoint(script, "anthropic") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a simple four-legged table"})
    assert r.is_error and "no valid plan" in r.content[0].text and "nothing to check" in r.content[0].text
    assert script.roles() == ["planner"] * 3  # the answer and its two re-asks; no Coder


async def test_coder_calls_never_exceed_max_rounds(server, monkeypatch):
    script = Script({"planner": [PLAN], "coder": ["I would build the table from five cubes."]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a simple four-legged table", "max_rounds": 2})
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert script.roles() == ["planner", "coder", "coder"]
    assert out["rounds"] == 2 and out["stopped"] == "max_rounds" and not out["approved"] and out["version"] is None
    assert all(
        h["error"].startswith("no usable program: the answer has no fenced Python block") for h in out["history"]
    )
    # The second call is told why the first answer was of no use.
    assert (
        "Your last answer could not be used: the answer has no fenced Python block" in script.by_role("coder")[1].seen
    )


async def test_unusable_coder_answer_uses_its_round_and_keeps_the_critique(server, monkeypatch):
    script = Script(
        {
            "planner": [PLAN],
            "coder": [coder(table(legs=3)), "Sure, I will add the missing leg.", coder(table())],
            "image_critic": [ADD_LEG, APPROVE],
            "code_critic": [ADD_LEG_CODE, APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "anthropic") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a simple four-legged table", "max_rounds": 3})
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert script.roles() == [
        "planner",
        "coder",
        "image_critic",
        "code_critic",
        "coder",
        "coder",
        "image_critic",
        "code_critic",
    ]
    assert out["approved"] and out["rounds"] == 3 and out["best_round"] == 3
    assert out["history"][1]["error"].startswith("no usable program") and out["history"][1]["version"] is None
    # The round after the unusable answer hears why, and still has the critics' change request.
    third = script.by_role("coder")[2].seen
    assert "Your last answer could not be used" in third and "add (-0.45, 0.25) to the corner list" in third


async def test_no_model_configured_is_a_clear_error(server):
    async with Client(server) as client:
        for tool, args in (
            ("create_asset", {"request": "a table"}),
            ("plan_asset", {"request": "a table"}),
            ("critique_asset", {"asset_id": "nothing-here"}),
        ):
            r = await client.call_tool(tool, args)
            assert r.is_error
            text = r.content[0].text
            assert "ADSL_LLM_PROVIDER" in text and "ADSL_LLM_MODEL" in text and "sampling" in text


@pytest.mark.parametrize(
    "env, needles",
    [
        ({"ADSL_LLM_PROVIDER": "openai", "ADSL_LLM_MODEL": "m"}, ["no API key", "ADSL_LLM_API_KEY", "OPENAI_API_KEY"]),
        (
            {"ADSL_LLM_PROVIDER": "anthropic", "ADSL_LLM_MODEL": "m"},
            ["no API key", "ADSL_LLM_API_KEY", "ANTHROPIC_API_KEY"],
        ),
        (
            {"ADSL_LLM_PROVIDER": "openai", "ADSL_LLM_MODEL": "m", "ADSL_LLM_API_KEY": "k", "ADSL_LLM_TIMEOUT": "abc"},
            ["ADSL_LLM_TIMEOUT='abc'", "positive number"],
        ),
    ],
)
async def test_half_configured_model_is_a_clear_error(server, monkeypatch, tmp_path, env, needles):
    monkeypatch.setenv("HOME", str(tmp_path))  # no anthropic credential profile on disk
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    async with Client(server) as client:
        for tool, args in (("plan_asset", {"request": "a table"}), ("create_asset", {"request": "a table"})):
            r = await client.call_tool(tool, args)
            assert r.is_error
            text = r.content[0].text
            assert "internal error" not in text and "server bug" not in text, text
            assert all(n in text for n in needles), text


async def test_critique_asks_the_code_critic_even_when_the_image_critic_approves(server, app, monkeypatch):
    rec = app.run(table(legs=3), name="table").record
    script = Script({"image_critic": [APPROVE], "code_critic": [ADD_LEG_CODE]})
    plan = json.loads(PLAN)
    with FakeEndpoint(script, "anthropic") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("critique_asset", {"asset_id": rec.asset_id, "plan": plan})
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert script.roles() == ["image_critic", "code_critic"]
    assert out["image_critic"]["approved"] and not out["code_critic"]["approved"] and not out["approved"]
    assert [f["id"] for f in out["failing"]] == ["four-legs"] and not out["checks_passed"]
    program_seen = script.by_role("code_critic")[0].seen
    assert "attach_part" in program_seen and "four-legs" in program_seen


async def test_edit_rewrites_the_latest_program_into_new_versions(server, app, monkeypatch):
    rec = app.run(table(legs=3), name="table").record
    script = Script({"coder": [coder(table())], "image_critic": [APPROVE], "code_critic": [APPROVE_CODE]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("edit_asset", {"asset_id": rec.asset_id, "instruction": "give it a fourth leg"})
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert out["asset_id"] == rec.asset_id and out["version"] == rec.version + 1 and out["approved"]
    edit_input = script.by_role("coder")[0].seen
    assert "give it a fourth leg" in edit_input and numbered(table(legs=3)) in edit_input
    assert app.store.read_program(rec.asset_id) == table()


def _png_b64() -> str:
    buf = io.BytesIO()
    Image.new("RGB", (1200, 600), (30, 120, 200)).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


async def test_reference_image_reaches_the_planner_downscaled(server, monkeypatch):
    script = Script({"planner": [PLAN]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("plan_asset", {"request": "a table like this", "image": _png_b64()})
            bad = await client.call_tool("plan_asset", {"request": "a table", "image": "not an image!"})
    assert not r.is_error and script.by_role("planner")[0].images == 1
    assert bad.is_error and "image: not valid base64" in bad.content[0].text


async def test_sampling_on_a_modern_connection_explains_the_limit(server):
    script = Script({"planner": [PLAN]})
    async with Client(server, sampling_callback=sampling_callback(script)) as client:  # 2026-07-28
        r = await client.call_tool("plan_asset", {"request": "a table"})
    assert r.is_error and "back-channel" in r.content[0].text and "ADSL_LLM_PROVIDER" in r.content[0].text
    assert script.calls == []


async def test_cancelled_run_stops_and_keeps_its_trace(app):
    import threading
    import time

    import anyio

    from adsl_mcp.agents.backends import backend_from_env
    from adsl_mcp.agents.environment import AppEnvironment, read_trace
    from adsl_mcp.agents.loop import AgentLoop

    waiting = threading.Event()

    def slow(call):  # the second Coder answer never comes in time
        waiting.set()
        time.sleep(3)
        return coder(table())

    script = Script(
        {
            "planner": [PLAN],
            "coder": [coder(table(legs=3)), slow],
            "image_critic": [ADD_LEG],
            "code_critic": [ADD_LEG_CODE],
        }
    )
    with FakeEndpoint(script, "openai") as fake:
        loop = AgentLoop(backend_from_env(env=fake.env()), AppEnvironment(app))
        async with anyio.create_task_group() as tg:
            tg.start_soon(loop.create, "a simple four-legged table")
            await anyio.to_thread.run_sync(waiting.wait, 60)
            cancelled_at = time.perf_counter()
            tg.cancel_scope.cancel()
        assert time.perf_counter() - cancelled_at < 2.0  # did not wait for the slow answer
    assert script.roles() == ["planner", "coder", "image_critic", "code_critic", "coder"]
    newest = max(app.store.list_assets(limit=1000)[0], key=lambda a: a.created)
    run = read_trace(app.store, newest.asset_id)["runs"][-1]
    assert run["kind"] == "create" and [c["role"] for c in run["calls"]] == script.roles()[:4]
    assert run["rounds"][0]["executed"] and run["result"] is None


def chest(axis: str) -> str:
    return (
        "\n".join(
            [
                "from adsl import *",
                'chest = Asset("chest")',
                'chest.attach_part("body", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1)))',
                'chest.attach_part("lid", Cube((0.4, 0.3, 0.02), center=(0, 0, 0.21)))',
                f'chest.revolute("lid", axis="{axis}", origin=(0, 0.15, 0.2), limit=(0.0, 1.5))',
                "scene = chest",
            ]
        )
        + "\n"
    )


async def test_articulated_run_checks_the_joint_and_fixes_its_direction(server, monkeypatch):
    plan = {
        "object_name": "chest",
        "components": [{"name": "body", "description": "box"}, {"name": "lid", "description": "hinged at the back"}],
        "relations": [
            {"id": "lid-hinge", "kind": "joint", "name": "lid", "type": "revolute"},
            {"id": "lid-opens-up", "kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"},
        ],
        "critic_checklist": ["the lid opens upward about the back edge"],
    }
    flip = json.dumps(
        {
            "approved": False,
            "observations": ["positive values turn the lid into the body"],
            "required_changes": ["use axis='-x' so positive values open the lid upward"],
            "image_critic_corrections": [],
        }
    )
    script = Script(
        {
            "planner": [json.dumps(plan)],
            "coder": [coder(chest("+x")), coder(chest("-x"))],
            "image_critic": [APPROVE],
            "code_critic": [flip, APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool(
                "create_asset", {"request": "a chest with a lid", "articulated": True, "max_rounds": 3}
            )
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert out["approved"] and out["rounds"] == 2
    coder_system = script.by_role("coder")[0].system
    assert "## Articulation" in coder_system and "do not add joints" not in coder_system
    first_round_checks = script.by_role("code_critic")[0].seen
    assert "FAILED [lid-opens-up]" in first_round_checks


async def test_reference_image_may_be_a_resource_uri(server, app, monkeypatch):
    rec = app.run(table(), name="table").record
    script = Script({"planner": [PLAN]})
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            uri = f"adsl://assets/{rec.asset_id}/v/{rec.version}/views/0.png"
            r = await client.call_tool("plan_asset", {"request": "a table like this one", "image": uri})
            missing = await client.call_tool(
                "plan_asset", {"request": "a table", "image": "adsl://assets/nope-000000/v/1/views/0.png"}
            )
    assert not r.is_error, r.content[0].text
    assert script.by_role("planner")[0].images == 1
    assert missing.is_error and "could not read resource" in missing.content[0].text


async def test_timeout_goes_to_the_debugger(tmp_path, monkeypatch):
    for name in ENV_VARS:
        monkeypatch.delenv(name, raising=False)
    quick = App(ServerConfig(workspace=tmp_path, timeout=2.0, workers=1))
    server = build_server(quick.config, app=quick)
    hang = "from adsl import *\nwhile True:\n    pass\nscene = Cube(1.0)\n"
    debug = json.dumps({"bug_description": "the while loop on line 2 never ends", "suggested_fix": "remove the loop"})
    script = Script(
        {
            "planner": [PLAN],
            "coder": [coder(hang), coder(table())],
            "debugger": [debug],
            "image_critic": [APPROVE],
            "code_critic": [APPROVE_CODE],
        }
    )
    try:
        with FakeEndpoint(script, "anthropic") as fake:
            use(monkeypatch, fake)
            async with Client(server) as client:
                r = await client.call_tool("create_asset", {"request": "a table", "max_rounds": 2})
    finally:
        quick.close()
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert out["approved"] and out["history"][0]["error"].startswith("Timeout")
    assert "Timeout" in script.by_role("debugger")[0].seen


async def test_adsl_mcp_over_stdio_reads_the_model_from_its_environment(tmp_path):
    """The real entry point in a subprocess, configured only by ADSL_LLM_* variables."""
    import os
    import sys
    from pathlib import Path

    from mcp import StdioServerParameters

    script = Script(
        {"planner": [PLAN], "coder": [coder(table())], "image_critic": [APPROVE], "code_critic": [APPROVE_CODE]}
    )
    root = str(Path(__file__).resolve().parents[1])
    with FakeEndpoint(script, "anthropic") as fake:
        env = {
            **fake.env(),
            "PYTHONPATH": root,
            "PATH": os.environ.get("PATH", ""),
            "HOME": os.environ.get("HOME", str(tmp_path)),
        }
        params = StdioServerParameters(
            command=sys.executable, args=["-m", "adsl_mcp", "--workspace", str(tmp_path)], env=env, cwd=root
        )
        async with Client(params) as client:
            names = {t.name for t in (await client.list_tools()).tools}
            assert {"plan_asset", "critique_asset", "create_asset", "edit_asset"} <= names
            r = await client.call_tool("create_asset", {"request": "a table", "max_rounds": 1})
    assert not r.is_error, r.content[0].text
    assert r.structured_content["approved"] and script.roles() == ["planner", "coder", "image_critic", "code_critic"]
