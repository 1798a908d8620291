"""The Code Critic's way out of a wrong plan constraint (issue case 1: a false or wrong
constraint both critics reject), end to end through MCP: real sandbox, checker, renderer and
store; only the model is scripted (behind the real SDK)."""

from __future__ import annotations

import json

import pytest
from _agent_fakes import FakeEndpoint, Script
from mcp import Client
from test_agents_loop import APPROVE, ENV_VARS, coder, table, use

from adsl_mcp.agents.memory import CheckSummary
from adsl_mcp.agents.roles import CodeCritique, Overrule
from adsl_mcp.agents.rulings import demote, rule
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.server import build_server

pytestmark = pytest.mark.anyio


@pytest.fixture
def anyio_backend():
    return "asyncio"


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("agent-rulings"), workers=2))
    yield app
    app.close()


@pytest.fixture
def server(app, monkeypatch):
    for name in ENV_VARS:
        monkeypatch.delenv(name, raising=False)
    return build_server(app.config, app=app)


# The Planner meant the table's height but wrote the top slab's: a correct table fails it.
WRONG_PLAN = json.dumps(
    {
        "object_name": "table",
        "components": [
            {"name": "top", "description": "1.0 x 0.6 x 0.05 m slab, its top face at 0.75 m"},
            {"name": "leg_1", "description": "four 0.05 m square legs, 0.7 m tall, under the corners"},
        ],
        "constraints": [
            {"id": "four-legs", "kind": "count", "part": "leg_*", "n": 4},
            {"id": "table-height", "kind": "size", "part": "top", "axis": "z", "min": 0.74, "max": 0.76},
        ],
        "critic_checklist": ["four legs, one under each corner", "0.75 m tall"],
    }
)
RULING = (
    "`top` is the 0.05 m slab; the table itself measures 0.75 m tall (overall size z), as the request "
    "asks, so the constraint names the wrong part"
)
OVERRULE_CODE = json.dumps(
    {
        "approved": True,
        "observations": ["four legs under the corners; 0.75 m tall"],
        "required_changes": [],
        "image_critic_corrections": [],
        "overrule": [{"id": "table-height", "reason": RULING}],
    }
)


async def test_a_wrong_plan_constraint_both_critics_reject_is_overruled_and_the_loop_stops(server, monkeypatch):
    script = Script(
        {"planner": [WRONG_PLAN], "coder": [coder(table())], "image_critic": [APPROVE], "code_critic": [OVERRULE_CODE]}
    )
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a four-legged table 0.75 m tall", "max_rounds": 3})
            assert not r.is_error, r.content[0].text
            out = r.structured_content
            trace = json.loads((await client.read_resource(out["trace_uri"])).contents[0].text)["runs"][-1]
    # The critics saw the failure; the Code Critic's ruling ended the run in round 1.
    assert "FAILED [table-height]" in script.by_role("code_critic")[0].seen
    assert out["approved"] and out["rounds"] == 1 and out["stopped"] == "approved"
    assert out["failing"] == []
    assert out["overruled"] == [f"table-height: {RULING} (round 1)"]
    assert f"overruled: table-height: {RULING}" in r.content[0].text
    assert trace["rulings"] == [
        {"id": "table-height", "reason": RULING, "round": 1, "accepted": True, "refused_because": ""}
    ]
    checks = trace["rounds"][0]["critique"]["checks"]
    assert [w["id"] for w in checks["warnings"] if "overruled" in w["message"]] == ["table-height"]


async def test_a_default_check_can_not_be_overruled(server, monkeypatch):
    plan = json.loads(WRONG_PLAN)
    plan["constraints"] = plan["constraints"][:1]
    floating = table(floating=True)  # a lamp hovering over the table: a default check fails
    probe = Script(
        {
            "planner": [json.dumps(plan)],
            "coder": [coder(floating)],
            "image_critic": [APPROVE],
            "code_critic": [json.dumps({"approved": False, "observations": [], "required_changes": ["x"]})],
        }
    )
    with FakeEndpoint(probe, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            await client.call_tool("create_asset", {"request": "a table", "max_rounds": 1})
    failed = [
        line.split("]")[0].split("[")[1]
        for line in probe.by_role("code_critic")[0].seen.splitlines()
        if line.startswith("- FAILED [default:")
    ]
    assert failed, "the floating lamp must fail a default check"
    sneaky = json.dumps(
        {
            "approved": True,
            "observations": ["the lamp is meant to hover 0.7 m above the top"],
            "required_changes": [],
            "image_critic_corrections": [],
            "overrule": [{"id": failed[0], "reason": "the lamp hovers 0.7 m above on purpose"}],
        }
    )
    script = Script(
        {"planner": [json.dumps(plan)], "coder": [coder(floating)], "image_critic": [APPROVE], "code_critic": [sneaky]}
    )
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a table", "max_rounds": 2})
            out = r.structured_content
            trace = json.loads((await client.read_resource(out["trace_uri"])).contents[0].text)["runs"][-1]
    assert not out["approved"] and out["rounds"] == 2 and out["stopped"] == "max_rounds"
    assert failed[0] in [f["id"] for f in out["failing"]] and out["overruled"] == []
    assert (
        all(
            not x["accepted"] and "default checks can never be overruled" in x["refused_because"]
            for x in trace["rulings"]
        )
        and len(trace["rulings"]) == 2
    )
    # The Code Critic hears in round 2 that its ruling was refused, and the Coder gets its observations.
    assert "overrule of default:" in script.by_role("code_critic")[1].seen
    assert "the lamp is meant to hover" in script.by_role("coder")[1].seen


def test_rulings_need_a_failed_plan_constraint_and_a_measurement():
    checks = CheckSummary(
        passed=False,
        failing=[
            {"id": "lid-on-body", "message": "lid sinks 0.46 m into body"},
            {"id": "default:connected", "message": "2 pieces"},
        ],
    )
    rulings = rule(
        [
            Overrule(id="lid-on-body", reason="the lid sits in a 0.02 m rebate, as drawn"),
            Overrule(id="default:connected", reason="0 m gap, it is fine"),
            Overrule(id="legs", reason="4 legs measured"),
            Overrule(id="lid-on-body", reason="it looks fine"),
        ],
        checks,
        2,
    )
    assert [r.accepted for r in rulings] == [True, False, False, False]
    assert "no failed plan constraint has the id 'legs'" in rulings[2].refused_because
    assert "measured values" in rulings[3].refused_because
    demoted = demote(checks, {"lid-on-body": rulings[0].reason})
    assert [v["id"] for v in demoted.failing] == ["default:connected"] and not demoted.passed
    assert demoted.warnings[0]["id"] == "lid-on-body" and "0.02 m rebate" in demoted.warnings[0]["message"]
    assert demote(checks, {"default:connected": "x"}).failing == checks.failing  # never demoted
    one = CodeCritique.model_validate({"approved": True, "overrule": {"id": "a", "reason": "b 1"}})
    assert one.overrule == [Overrule(id="a", reason="b 1")]


async def test_passing_by_an_overrule_needs_the_image_critic_too(server, monkeypatch):
    doubt = json.dumps(
        {"approved": False, "observations": ["the top looks thin"], "required_changes": ["make the top thicker"]}
    )
    script = Script(
        {
            "planner": [WRONG_PLAN],
            "coder": [coder(table()), coder(table())],
            "image_critic": [doubt, APPROVE],
            "code_critic": [OVERRULE_CODE, OVERRULE_CODE.replace('"overrule"', '"x"')],
        }
    )
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool("create_asset", {"request": "a four-legged table 0.75 m tall", "max_rounds": 3})
    out = r.structured_content
    # Round 1: the Code Critic overruled, but the Image Critic did not approve: go on. Round 2: the
    # ruling stands (the constraint is a warning now), both approve.
    assert out["approved"] and out["rounds"] == 2 and out["history"][0]["approved"] is False
    assert out["overruled"] == [f"table-height: {RULING} (round 1)"]
    round2 = script.by_role("code_critic")[1].seen
    assert "FAILED [table-height]" not in round2 and "warning [table-height] overruled by the Code Critic" in round2
    assert "do not bend the asset to them" in script.by_role("coder")[1].seen
