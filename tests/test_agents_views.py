"""What each role of the loop sees: posed views, the reference image, verdict details, the
revising Coder's material, round-2 diffs, and the reply. Real sandbox, renderer, checker and
store; only the model is scripted (behind the real SDKs)."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from _agent_fakes import FakeEndpoint, Script
from mcp import Client
from PIL import Image
from test_agents_loop import (
    ADD_LEG,
    ADD_LEG_CODE,
    APPROVE,
    APPROVE_CODE,
    ENV_VARS,
    PLAN,
    chest,
    coder,
    table,
    use,
)

from adsl_mcp.agents.critic_views import POSE_SIZE
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.server import build_server

# slow: renders of every judged view: 20+ s a test
pytestmark = [pytest.mark.slow, pytest.mark.anyio]


@pytest.fixture
def anyio_backend():
    return "asyncio"


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("agent-views"), workers=2))
    yield app
    app.close()


@pytest.fixture
def server(app, monkeypatch):
    for name in ENV_VARS:
        monkeypatch.delenv(name, raising=False)
    return build_server(app.config, app=app)


def _image(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"))


CHEST_PLAN = {
    "object_name": "chest",
    "components": [{"name": "body", "description": "box"}, {"name": "lid", "description": "hinged at the back"}],
    "relations": ["the lid turns about the back top edge"],
    "constraints": [
        {"id": "lid-hinge", "kind": "joint", "name": "lid", "type": "revolute"},
        {"id": "lid-opens-up", "kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z", "at": 1.2},
    ],
    "critic_checklist": ["the lid opens upward about the back edge"],
}


async def test_critics_of_an_articulated_asset_see_each_joint_posed(server, monkeypatch):
    script = Script(
        {
            "planner": [json.dumps(CHEST_PLAN)],
            "coder": [coder(chest("-x"))],
            "image_critic": [APPROVE],
            "code_critic": [APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool(
                "create_asset", {"request": "a chest with a lid", "articulated": True, "max_rounds": 2}
            )
    assert not r.is_error, r.content[0].text
    # The Image Critic gets the 8-view grid at rest, then the posed composite; the Code Critic,
    # who reads the program, the posed composite alone.
    assert script.by_role("image_critic")[0].images == 2 and script.by_role("code_critic")[0].images == 1
    for role in ("image_critic", "code_critic"):
        call = script.by_role(role)[0]
        seen = "\n".join(call.texts)
        # the limit the main grid does not show, and the value the plan's joint_motion names, both
        # seen along the hinge (about x: from the right)
        assert "Posed views" in seen and "lid 1.5 rad (upper), from the right, along the hinge axis" in seen, seen
        assert "lid 1.2 rad (plan), from the right" in seen, seen
        posed = _image(call.pictures[-1])
        # two poses, one large tile each (cut to the rows that show something)
        assert posed.shape[1] == 2 * POSE_SIZE + 4 and 0.6 * POSE_SIZE < posed.shape[0] <= POSE_SIZE
        upper, plan = posed[:, :POSE_SIZE], posed[:, POSE_SIZE + 4 :]
        assert np.abs(upper.astype(int) - plan.astype(int)).sum() > 0  # really two poses
    text = r.content[0].text
    assert "round 1 (of at most 2)" in text
    out = r.structured_content
    assert set(out["exports"]) == {"glb", "urdf"} and out["exports"]["urdf"].endswith("/robot.urdf")


def _reference() -> str:
    """A tall blue object on a grey backdrop: what a photo of a vase reduces to."""
    import base64

    img = np.full((300, 400, 3), 200, dtype=np.uint8)
    img[40:260, 150:250] = (20, 40, 220)
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


def _blue(image: np.ndarray) -> np.ndarray:
    return (image[..., 2] > 180) & (image[..., 0] < 80)


async def test_an_image_request_shows_the_reference_to_every_judging_role(server, app, monkeypatch):
    plan = dict(json.loads(PLAN), reference_view=1)
    script = Script(
        {
            "planner": [json.dumps(plan)],
            "coder": [coder(table(legs=3)), coder(table())],
            "image_critic": [ADD_LEG, APPROVE],
            "code_critic": [ADD_LEG_CODE, APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "anthropic") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool(
                "create_asset", {"request": "recreate the table in the image", "image": _reference(), "max_rounds": 3}
            )
            assert not r.is_error, r.content[0].text
            out = r.structured_content
            stored_plan = json.loads((await client.read_resource(out["plan_uri"])).contents[0].text)
            trace = json.loads((await client.read_resource(out["trace_uri"])).contents[0].text)
            calls_before_edit = len(script.calls)
            edit = await client.call_tool(
                "edit_asset", {"asset_id": out["asset_id"], "instruction": "make the top darker"}
            )
    assert script.roles()[:calls_before_edit] == [
        "planner",
        "coder",
        "image_critic",
        "code_critic",
        "coder",
        "image_critic",
        "code_critic",
    ]
    planner = script.by_role("planner")[0]
    reference = planner.pictures[0]
    assert planner.images == 1 and "35° field of view" in planner.seen and "15° above the horizon" in planner.seen
    assert "reference_view" in planner.seen
    first_coder, revising_coder, edit_coder = script.by_role("coder")
    assert first_coder.pictures == [reference]
    # Both critics get the reference beside view 1, both cropped to the object; the Image Critic
    # then the grid (the Code Critic reads the program instead).
    for call in script.by_role("image_critic") + script.by_role("code_critic"):
        assert call.images == (2 if call.role == "image_critic" else 1), call.role
        assert "The reference image (left)" in "\n".join(call.texts)
        pair = _image(call.pictures[0])
        left, right = pair[:, : pair.shape[1] // 2], pair[:, pair.shape[1] // 2 :]
        assert _blue(left).mean() > 0.3 and not _blue(right).any()  # the reference cropped to its object
        assert pair.shape[0] == 320
    # The revising Coder sees the rest views the critics saw, the reference, the observations and
    # numbered lines.
    assert revising_coder.images == 2 and revising_coder.pictures[-1] == reference
    assert "The 8 views at rest the critics saw" in revising_coder.seen
    assert "one corner has no leg" in revising_coder.seen  # the Image Critic's observation
    assert '4| table.attach_part("top"' in revising_coder.seen
    # Critics get verdicts, not counts: failures with measured values, passes, the overall size.
    first_review = script.by_role("code_critic")[0].seen
    assert "FAILED [four-legs] leg_* matches 3 parts" in first_review
    assert "Passed: r2-grounded 0 (lowest z = 0" in first_review and "Default checks passed: not_empty" in first_review
    assert "Overall size: 1 x 0.6 x 0.75 m" in first_review
    # Round-2 critics get a short diff of what changed.
    for role in ("image_critic", "code_critic"):
        second = script.by_role(role)[1].seen
        assert "Changed since the last review" in second and "+for i, (x, y) in enumerate(" in second
    assert "Changed since the last review" not in script.by_role("code_critic")[0].seen
    # The reply: the round against the bound, where things are, and labelled token counts.
    text = r.content[0].text
    assert "round 2 (of at most 3)" in text and len(text) <= 4000
    assert out["program_uri"] == f"adsl://assets/{out['asset_id']}/v/{out['version']}/program.py"
    assert set(out["exports"]) == {"glb"} and out["size"] == pytest.approx([1.0, 0.6, 0.75], abs=1e-3)
    assert out["plan"].startswith("table: 2 components") and stored_plan["reference_view"] == 1
    assert list(out["input_tokens"]) == ["plan", "round 1", "round 2"]
    round1 = out["input_tokens"]["round 1"]
    assert set(round1) == {"coder", "image_critic", "code_critic", "total"}
    assert round1["image_critic"] > 300  # the images are counted
    # The trace keeps each round's observations.
    rounds = trace["runs"][-1]["rounds"]
    assert rounds[0]["critique"]["image_critic"]["observations"] == ["one corner has no leg"]
    assert rounds[1]["critique"]["image_critic"]["observations"] == ["looks right"]
    # An edit of the asset is judged against the same reference, kept with the asset.
    assert not edit.is_error, edit.content[0].text
    assert edit_coder.pictures[-1] == reference
    assert "The reference image (left)" in "\n".join(script.by_role("code_critic")[-1].texts)


FLAP_BOX = """from adsl import *
box = Asset("box")
box.attach_part("body", Cube((0.4, 0.3, 0.3), center=(0, 0, 0.15)))
side = Asset("side")
side.attach_part("flap", Cube((0.02, 0.3, 0.28), center=(0.21, 0, 0.15)))
box.attach_part("side", side)
box.revolute("side", axis="+y", origin=(0.22, 0, 0.01), limit=(0.0, 1.2))
box.attach_part("drawer", Cube((0.3, 0.28, 0.08), center=(0, -0.02, 0.2)))
box.prismatic("drawer", axis="-y", limit=(0.0, 0.2))
scene = box
"""


async def test_posed_tiles_look_along_each_hinge_and_across_each_slide(server, monkeypatch):
    plan = {
        "object_name": "box",
        "components": [
            {"name": "body", "description": "box"},
            {"name": "side", "description": "flap hinged about y"},
            {"name": "drawer", "description": "slides out to the front"},
        ],
        "constraints": [{"id": "flap", "kind": "joint", "name": "side", "type": "revolute", "axis": "y"}],
        "critic_checklist": ["the side flap folds out about its bottom edge", "the drawer slides out"],
    }
    script = Script(
        {
            "planner": [json.dumps(plan)],
            "coder": [coder(FLAP_BOX)],
            "image_critic": [APPROVE],
            "code_critic": [APPROVE_CODE],
        }
    )
    with FakeEndpoint(script, "openai") as fake:
        use(monkeypatch, fake)
        async with Client(server) as client:
            r = await client.call_tool(
                "create_asset", {"request": "a box with a side flap and a drawer", "articulated": True, "max_rounds": 1}
            )
    assert not r.is_error, r.content[0].text
    seen = "\n".join(script.by_role("image_critic")[0].texts)
    captions = seen.split("Posed views")[1]
    # A hinge about y is seen from the front (along its axis); a slide along y from the side.
    assert "side 1.2 rad (upper), from the front, along the hinge axis" in captions, captions
    assert "drawer 0.2 m (upper), from the right, across the slide" in captions, captions
    posed = _image(script.by_role("image_critic")[0].pictures[1])
    assert posed.shape[1] >= 2 * 384  # two tiles, each 384 px wide
    # The reply shows the asset at rest and opened (every joint at its upper limit).
    images = [b for b in r.content if b.type == "image"]
    assert len(images) == 2
    rest, opened = (_image(base64.b64decode(b.data)) for b in images)
    assert opened.shape[1] < rest.shape[1] * 0.6 or opened.shape[0] < rest.shape[0]  # the smaller of the two
    assert np.abs(opened[:, :200].astype(int) - rest[: opened.shape[0], :200].astype(int)).sum() > 0


LAMP_ARMS = """from adsl import *
lamp = Asset("lamp")
lamp.attach_part("base", Cube((0.2, 0.2, 0.03), center=(0, 0, 0.015)))
lower = Asset("lower_arm")
lower.attach_part("rod", Cube((0.02, 0.02, 0.3), center=(0, 0, 0.18)))
upper = Asset("upper_arm")
upper.attach_part("rod", Cube((0.02, 0.02, 0.3), center=(0, 0, 0.48)))
lower.attach_part("upper_arm", upper)
lower.revolute("upper_arm", axis="+x", origin=(0, 0, 0.33), limit=(-1.0, 1.0))
lamp.attach_part("lower_arm", lower)
lamp.revolute("lower_arm", axis="+y", origin=(0, 0, 0.03), limit=(-0.5, 0.5))
scene = lamp
"""


async def test_posed_captions_name_the_joints_full_path_and_upper_limits_come_first(app):
    from adsl_mcp.agents.critic_views import joint_poses, upper_pose

    rec = app.run(LAMP_ARMS, name="lamp").record
    scene = app.scene(rec.asset_id, rec.version)
    labels = [p.label for p in joint_poses(scene)]
    assert labels == [
        "lower_arm 0.5 rad (upper), from the front, along the hinge axis",
        "lower_arm/upper_arm 1 rad (upper), from the right, along the hinge axis",
        "lower_arm -0.5 rad (lower), from the front, along the hinge axis",
        "lower_arm/upper_arm -1 rad (lower), from the right, along the hinge axis",
    ]
    assert upper_pose(scene) == {"lower_arm": 0.5, "lower_arm/upper_arm": 1.0}
