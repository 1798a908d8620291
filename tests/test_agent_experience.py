"""What an agent sees when it makes the usual mistakes, through the in-memory MCP client.

Each test is a mistake a reviewer made while building assets only through the
tools; it pins the reply that tells the agent how to fix it.
"""

from __future__ import annotations

import re

import pytest
from mcp import Client

# slow: runs programs through a real App (sandbox, worker pool, renders)
pytestmark = pytest.mark.slow


def text_of(result) -> str:
    return "\n".join(c.text for c in result.content if c.type == "text")


def read_failure(result, failed: dict) -> dict:
    """A failed check as the agent gets it: its data from the structured content, its message
    and fix from the text (each is sent once)."""
    line = re.search(
        rf"^  FAIL \w+ {re.escape(failed['kind'])} \[{re.escape(failed['id'])}\]: (.*)$"
        r"(?:\n      fix: (.*)$)?",
        text_of(result),
        re.M,
    )
    assert line, (failed, text_of(result))
    return {**failed, "passed": False, "message": line[1], "hint": line[2]}


def read_error(result) -> dict:
    """A failed run's error: type and line from the structured content, the rest from the text."""
    error = dict(result.structured_content["error"])
    text = text_of(result)
    error["message"] = re.search(rf"^{error['type']}(?: at line \d+)?: (.*)$", text, re.M)[1]
    hint = re.search(r"^hint: (.*)$", text, re.M)
    error["hint"] = hint[1] if hint else None
    return error


def default_check(result, check_id: str) -> dict | None:
    """One default check of a run_program reply: None when it passed, else as read_failure."""
    checks = result.structured_content["checks"]
    failed = [f for f in checks["failed"] if f["id"] == check_id]
    assert failed or check_id in checks["passed_ids"], (check_id, checks)
    return read_failure(result, failed[0]) if failed else None


async def run(server, source: str, **kw):
    async with Client(server) as c:
        return await c.call_tool("run_program", {"source": source, "render": False, **kw})


async def test_missing_scene_names_the_asset_the_program_built(server):
    r = await run(server, "from adsl import *\nchair = Cube(0.4, center=(0, 0, 0.2))\n")
    assert r.is_error
    assert r.structured_content["error"]["type"] == "MissingScene"
    assert "such as `scene = chair`" in text_of(r)


CHAIR = """from adsl import *

class Chair(Asset):
    def __init__(self):
        super().__init__(label="Chair")
        self.seat = self.attach_part("seat", Cube((0.45, 0.45, 0.04), center=(0, 0, 0.45)))
        for i, corner in enumerate(("left_front", "right_front", "right_back", "left_back"), 1):
            leg = align_anchors(Cube((0.04, 0.04, 0.43)), self.seat, f"{corner}_top", f"{corner}_bottom")
            self.attach_part(f"leg_{i}", leg)
        back = align_anchors(Cube((0.45, 0.03, 0.45)), self.seat, "back_bottom", "back_top")
        self.backrest = self.attach_part("backrest", back)

scene = Chair()
"""


@pytest.fixture(scope="module")
def chair(app):
    ex = app.run(CHAIR, name="chair")
    assert ex.ok, ex.error
    return ex.record.asset_id


async def check(server, asset_id, *constraints):
    """Each constraint's verdict as the agent gets it: passed (by name only), or failed with its data,
    message and fix."""
    async with Client(server) as c:
        r = await c.call_tool("check_constraints", {"asset_id": asset_id, "constraints": list(constraints)})
    assert not r.is_error
    out = r.structured_content
    failed = {f["id"]: f for f in out["failed"]}
    verdicts = []
    for i, constraint in enumerate(constraints):
        names = [n for n in [*out["passed_ids"], *failed] if n == constraint.get("id") or n.endswith(f"#{i}")]
        assert len(names) == 1, (i, names, out)
        verdicts.append(read_failure(r, failed[names[0]]) if names[0] in failed else {"id": names[0], "passed": True})
    return verdicts


async def test_constraint_missing_field_hint_lists_the_kinds_fields(server, chair):
    (v,) = await check(server, chair, {"kind": "supported_by", "a": "seat"})
    assert v["kind"] == "invalid" and v["message"] == "invalid supported_by constraint: b: Field required"
    # constraint_schema() is a Python function an MCP agent cannot call: name the fields instead
    assert v["hint"] == (
        "Fix the named field. supported_by needs a, b; optional: axis, id, tol, severity, description. "
        "(Every match of `a` rests on the surface of `b` under it along `axis` (a drawer on its bay's floor); "
        "`'-z'`: `a` hangs from `b`.)"
    )


async def test_unknown_kind_suggests_the_kind_that_means_it(server, chair):
    (v,) = await check(server, chair, {"kind": "on_top_of", "a": "backrest", "b": "seat"})
    assert "(did you mean 'supported_by' or 'above'?)" in v["message"]
    assert "check_constraints tool description" in v["hint"]


async def test_count_with_misspelt_selector_says_fix_the_selector(server, chair):
    (v,) = await check(server, chair, {"kind": "count", "part": "legs_*", "n": 4})
    assert not v["passed"] and v["measured"] == 0
    assert v["hint"].startswith("No part path matches 'legs_*'; fix the selector (closest existing paths: leg_")
    assert "Add 4 more" not in v["hint"]


async def test_aligned_axes_and_symmetric_plane_accept_the_words_agents_use(server, chair):
    aligned, mirror = await check(
        server, chair,
        {"kind": "aligned", "a": "backrest", "b": "seat", "axes": "y", "anchor": "back"},  # not ["y"]
        {"kind": "symmetric", "part": "**", "plane": "yz"},  # the plane itself, meaning normal x
    )  # fmt: skip
    assert aligned["passed"], aligned
    assert mirror["passed"], mirror
    async with Client(server) as c:
        tools = {t.name: t for t in (await c.list_tools()).tools}
    help_text = tools["check_constraints"].input_schema["properties"]["constraints"]["description"]
    assert "symmetric{part,plane (mirror normal: x|y|z),about?}" in help_text


async def test_a_floating_container_is_named_as_one_group(server):
    source = """from adsl import *
shelf = Asset("Shelf")
board = shelf.attach_part("board", Cube((0.8, 0.25, 0.02), center=(0, 0, 0.01)))
books = distribute_along_axis([Cube((0.03, 0.18, 0.22)) for _ in range(4)], axis="+x", spacing=0.04)
shelf.attach_part("books", align_anchors(books, board, "bottom", "top", offset=(0, 0, 0.01)))
scene = shelf
"""
    r = await run(server, source)
    v = default_check(r, "default:connected")
    assert not v["passed"]
    # one move of the container fixes all four books; the hint must not point at books['part_0'] alone
    assert v["hint"] == (
        "the whole group books floats 0.0100 above board: rest it on board's surface "
        "(in a program, drop_onto(books, board, axis='-z')): "
        "scene.move_part('books', (0.0, 0.0, -0.01))"
    )


async def test_render_text_says_views_and_mode_in_plain_words(server, chair):
    async with Client(server) as c:
        one = await c.call_tool("render_views", {"asset_id": chair, "views": 1, "size": 64, "mode": "parts"})
        four = await c.call_tool("render_views", {"asset_id": chair, "views": 4, "size": 64})
    assert text_of(one).splitlines()[0] == f"{chair} v1: 1 view in parts mode at elevation 15 deg, azimuth 0"
    assert text_of(four) == (
        f"{chair} v1: 4 views in shaded mode at elevation 15 deg, azimuths 0, 90, 180, 270 "
        "(one grid, left to right, top to bottom)"
    )


async def test_revolute_limit_in_degrees_is_flagged(server):
    source = """from adsl import *
box = Asset("Box")
box.attach_part("body", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1)))
box.attach_part("lid", Cube((0.4, 0.3, 0.01), center=(0, 0, 0.205)))
box.revolute("lid", axis="-x", origin=(0, 0.15, 0.2), limit=(0, 110))
scene = box
"""
    r = await run(server, source)
    checks = r.structured_content["checks"]
    v = default_check(r, "default:joint_units:lid")
    # an error: a limited hinge never means 17 turns (a free spin is limit=None)
    assert not checks["passed"] and v["severity"] == "error" and not v["passed"]
    assert v["message"] == "joint 'lid' turns through 110 rad (17.5 turns): revolute limits are radians."
    assert v["hint"].startswith("If you meant degrees, convert them: limit=(0, 1.92) (math.radians)")
    # the sweeps would pose the lid at 110 rad and advise limits in degrees: they are left out
    ids = {f["id"] for f in checks["failed"]} | set(checks["passed_ids"])
    assert "default:clearance:lid" not in ids and "default:detaches:lid" not in ids
    # an ordinary hinge gets no such verdict
    r = await run(server, source.replace("limit=(0, 110)", "limit=(0, 1.9)"))
    checks = r.structured_content["checks"]
    assert not [i for i in [*checks["passed_ids"], *(f["id"] for f in checks["failed"])] if "joint_units" in i]


async def test_asset_method_from_another_api_points_at_the_dsl_method(server):
    r = await run(server, 'from adsl import *\nbox = Asset("Box")\nbox.attach_part("lid", Cube(0.1))\n'
                          'box.hinge("lid", axis="-x")\nscene = box\n')  # fmt: skip
    error = read_error(r)
    assert (error["type"], error["line"]) == ("AttributeError", 4)
    assert error["hint"].startswith("Did you mean `.revolute(...)`? Its signature is Asset.revolute(child, *, axis")


async def test_anchor_word_from_everyday_speech_suggests_the_dsl_token(server):
    r = await run(server, 'from adsl import *\nseat = Cube((0.45, 0.45, 0.04))\n'
                          'scene = align_anchors(Cube(0.04), seat, "top", "under")\n')  # fmt: skip
    error = read_error(r)
    assert error["line"] == 3
    assert error["message"].endswith("(did you mean 'bottom'?)")  # not 'center'


async def test_a_passing_direction_check_reports_the_gap_it_measured(app, server, chair):
    (v,) = await check(server, chair, {"kind": "above", "a": "backrest", "b": "leg_*"})
    assert v == {"id": "above#0", "passed": True}  # a passed check is named, not spelt out, in the reply
    (v,) = app.check(chair, [{"kind": "above", "a": "backrest", "b": "leg_*"}])["verdicts"]  # the report has it
    assert v["passed"] and v["measured"] == pytest.approx(0.04)  # the seat lies between them
    assert v["message"] == "backrest is above leg_* (gap 0.0400)."


async def test_everyday_direction_and_joint_words_get_the_schema_value(server, chair):
    up, hinge, gap = await check(
        server, chair,
        {"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "up"},
        {"kind": "joint", "name": "lid", "type": "hinge"},
        {"kind": "above", "a": "backrest", "b": "seat", "gap": 0.1},
    )  # fmt: skip
    assert up["message"].endswith("got 'up' (for 'up' write '+z')")
    assert hinge["message"].endswith("got 'hinge' (for 'hinge' write 'revolute')")
    assert (
        gap["hint"]
        == "Fix the named field. above needs a, b; optional: gap_min, gap_max, id, tol, severity, description."
    )


async def test_workflow_prompt_says_to_check_joint_motion(server):
    # a lid hinged the wrong way passes every default check at rest; only motion checks catch it
    async with Client(server) as c:
        r = await c.get_prompt("workflow", {"request": "a box with a hinged lid"})
    text = r.messages[0].content.text
    assert '"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"' in text
    assert '"kind": "joint_clearance"' in text and "Revolute limits are radians" in text


async def test_missing_child_lookup_explains_names_not_arguments(server):
    r = await run(server, "from adsl import *\nc = Asset('Chair')\nc.attach_part('seat', Cube(0.4))\n"
                          "scene = c['legs']\n")  # fmt: skip
    error = read_error(r)
    assert error["message"] == "'Chair' has no child 'legs'; children are ['seat']"
    assert error["hint"].startswith(
        "asset['leg_1'] (or asset.leg_1) reaches a direct child by the name given to attach_part"
    )


async def test_direction_word_as_axis_suggests_the_signed_axis(server):
    r = await run(server, "from adsl import *\nscene = Cylinder(0.1, height=0.5, axis='up')\n")
    assert read_error(r)["message"] == (
        "Cylinder: axis must be one of +x, -x, +y, -y, +z, -z (or x, y, z), got 'up' (did you mean '+z'?)"
    )


async def test_one_constraint_object_or_json_text_is_accepted(server, chair):
    async with Client(server) as c:
        one = await c.call_tool(
            "check_constraints", {"asset_id": chair, "constraints": {"kind": "count", "part": "leg_*", "n": 4}}
        )
        text = await c.call_tool("check_constraints", {"asset_id": chair, "constraints": '[{"kind": "grounded"}]'})
        schema = {t.name: t for t in (await c.list_tools()).tools}["check_constraints"].input_schema
    assert not one.is_error and one.structured_content["passed_ids"] == ["count#0"]
    assert not text.is_error and text.structured_content["total"] == 1
    assert (text.structured_content["passed_ids"] or [f["id"] for f in text.structured_content["failed"]]) == [
        "grounded#0"
    ]
    assert schema["properties"]["constraints"]["type"] == "array"  # the advertised shape stays a list


async def test_selector_with_the_root_name_in_front_says_drop_it(server, chair):
    (v,) = await check(server, chair, {"kind": "contact", "a": "scene/seat", "b": "leg_1"})
    assert not v["passed"] and v["message"] == "selector 'scene/seat' matches no part; closest paths: seat."
    assert v["hint"] == "Paths start below the root asset: drop the leading 'scene/' and write 'seat'."


async def test_grounded_warning_allows_wall_mounted_objects(server):
    r = await run(server, "from adsl import *\nscene = Cube((0.8, 0.25, 0.02), center=(0, 0, 1.2))\n")
    v = default_check(r, "default:grounded")
    assert v["severity"] == "warning" and r.structured_content["checks"]["passed"]
    assert v["hint"].endswith("A wall-mounted or hanging object may stay where it is: this is only a warning.")


async def test_a_failing_check_reply_still_lists_what_passed(server, chair):
    async with Client(server) as c:
        r = await c.call_tool("check_constraints", {"asset_id": chair, "constraints": [
            {"kind": "count", "part": "leg_*", "n": 4, "id": "four-legs"},
            {"kind": "count", "part": "leg_*", "n": 3, "id": "three-legs"},
            {"kind": "grounded"},
        ]})  # fmt: skip
    lines = text_of(r).splitlines()
    assert "FAILED" in lines[0] and any("three-legs" in line for line in lines)
    # the failure alone would hide that the agent's other checks ran
    assert lines[-1] == "  passed (2): four-legs, grounded#2"  # an unnamed check by its index
    assert r.structured_content["passed_ids"] == ["four-legs", "grounded#2"]
