"""Tool replies an agent found unclear or inconsistent, through the in-memory MCP client.

Each test is one reviewer finding: a joint value given in degrees, a nested
joint named by its last segment, a repeated edit, the URDF name map and
URIs, and the list of example programs.
"""

from __future__ import annotations

import base64
import json
import posixpath
import re

import pytest
from mcp import Client

from adsl_mcp import docs

# slow: a real App and server, with renders
pytestmark = pytest.mark.slow

# A lamp whose upper arm hangs on the lower arm: joints "lower_arm" and "lower_arm/upper_arm".
DESK_LAMP = """from adsl import *

lamp = Asset("DeskLamp")
lamp.attach_part("foot", Cylinder(0.08, height=0.02, center=(0, 0, 0.01)))
arm = Asset("lower_arm")
arm.attach_part("rod", Cube((0.02, 0.02, 0.3), center=(0, 0, 0.17)))
arm.attach_part("upper_arm", Cube((0.02, 0.02, 0.25), center=(0, 0, 0.445)))
arm.revolute("upper_arm", axis="+x", origin=(0, 0, 0.32), limit=(-1.0, 1.0))
lamp.attach_part("lower_arm", arm)
lamp.revolute("lower_arm", axis="+y", origin=(0, 0, 0.02), limit=(0.0, 1.92))
scene = lamp
"""

# Two doors whose joints share the last segment: "left/door" and "right/door".
TWO_DOORS = """from adsl import *

box = Asset("Wardrobe")
box.attach_part("body", Cube((0.8, 0.4, 1.0), center=(0, 0, 0.5)))
for side, x in (("left", -0.2), ("right", 0.2)):
    wing = Asset(side)
    wing.attach_part("door", Cube((0.4, 0.02, 1.0), center=(x, -0.21, 0.5)))
    wing.revolute("door", axis="+z", origin=(2 * x, -0.21, 0.5), limit=(0.0, 1.5))
    box.attach_part(side, wing)
scene = box
"""


def stored(app, source: str) -> str:
    ex = app.run(source)
    assert ex.ok, ex.error
    return ex.record.asset_id


@pytest.fixture(scope="module")
def lamp(app):
    return stored(app, DESK_LAMP)


def text_of(result) -> str:
    return "\n".join(c.text for c in result.content if c.type == "text")


async def call(server, tool: str, args: dict):
    async with Client(server) as c:
        return await c.call_tool(tool, args)


async def render(server, asset_id: str, joint_values: dict):
    return await call(
        server, "render_views", {"asset_id": asset_id, "views": 1, "size": 64, "joint_values": joint_values}
    )


# -- 1. a revolute value in degrees ---------------------------------------------
async def test_joint_value_in_degrees_gets_the_radians(server, lamp):
    r = await render(server, lamp, {"lower_arm": 90})
    assert r.is_error
    text = text_of(r)
    assert "joint_values['lower_arm'] = 90 is outside its limit [0, 1.92] (radians; 90 degrees = 1.571)" in text
    assert "pass a value from 0 to 1.92" in text
    r = await render(server, lamp, {"upper_arm": -45})  # by its last segment: the reply names the full one
    assert (
        "= -45 is outside its limit [-1, 1] (radians; -45 degrees = -0.7854) for joint 'lower_arm/upper_arm'"
        in text_of(r)
    )


async def test_value_just_past_the_limit_is_not_called_degrees(server, lamp):
    r = await render(server, lamp, {"lower_arm": 2.5})
    assert r.is_error
    assert "(radians)" in text_of(r) and "degrees" not in text_of(r)


# -- 2. a nested joint by its last segment --------------------------------------
async def test_render_accepts_a_nested_joint_by_its_last_segment(server, lamp):
    r = await render(server, lamp, {"upper_arm": 0.6})
    assert not r.is_error, text_of(r)
    assert r.structured_content["joint_values"] == {"lower_arm/upper_arm": 0.6}
    assert "pose {'lower_arm/upper_arm': 0.6}" in text_of(r)
    full = await render(server, lamp, {"lower_arm/upper_arm": 0.6})
    assert full.structured_content["view_uris"] == r.structured_content["view_uris"]  # one pose, one cache entry


async def test_ambiguous_last_segment_lists_the_candidates(app, server):
    doors = stored(app, TWO_DOORS)
    r = await render(server, doors, {"door": 0.3})
    assert r.is_error
    assert "joint_values['door']: joint 'door' is ambiguous: it could be left/door, right/door" in text_of(r)
    assert text_of(r).endswith("; give the full name")


async def test_unknown_joint_names_the_joints(server, lamp):
    r = await render(server, lamp, {"elbow": 0.3})
    assert r.is_error
    text = text_of(r)
    assert (
        "joint_values names unknown joint 'elbow'; this asset's joints are ['lower_arm', 'lower_arm/upper_arm']" in text
    )


# -- 3. one edit, every match ---------------------------------------------------
REPEATED = """from adsl import *

shelf = Asset("Shelf")
for i in range(3):
    shelf.attach_part(f"board_{i}", Cube((0.6, 0.3, 0.02), center=(0, 0, 0.01 + 0.3 * i)))
shelf.attach_part("post_l", Cube((0.02, 0.3, 0.62), center=(-0.31, 0, 0.31)))
shelf.attach_part("post_r", Cube((0.02, 0.3, 0.62), center=(0.31, 0, 0.31)))
scene = shelf
"""


async def test_edit_count_all_replaces_every_match(app, server):
    shelf = stored(app, REPEATED)
    edit = {"old": "Cube((0.02, 0.3, ", "new": "Cube((0.03, 0.3, "}
    r = await call(server, "edit_program", {"asset_id": shelf, "edits": [edit], "render": False})
    assert r.is_error
    assert 'add "count": 2 (or "all") to that edit' in text_of(r)  # the ambiguity error names the flag
    r = await call(server, "edit_program", {"asset_id": shelf, "edits": [dict(edit, count=3)], "render": False})
    assert r.is_error and "(match count 2, expected 3)" in text_of(r)
    for count in ("all", 2):
        r = await call(
            server,
            "edit_program",
            {"asset_id": shelf, "edits": [dict(edit, count=count)], "render": False, "from_version": 1},
        )
        assert not r.is_error, text_of(r)
        async with Client(server) as c:
            program = await c.call_tool("get_program", {"asset_id": shelf, "version": r.structured_content["version"]})
            source = (await c.read_resource(program.structured_content["uri"])).contents[0].text
        assert text_of(program).endswith(source)  # the text is the program, sent once
        assert source.count("Cube((0.03, 0.3, ") == 2 and "Cube((0.02, 0.3, " not in source


async def test_edit_program_describes_the_count_flag(server):
    async with Client(server) as c:
        tool = {t.name: t for t in (await c.list_tools()).tools}["edit_program"]
    assert '"count": "all"' in tool.description
    assert '"count" (n or "all")' in tool.input_schema["properties"]["edits"]["description"]


# -- 4. the URDF names and URIs -------------------------------------------------
async def test_urdf_export_says_how_names_were_mapped_and_its_uris_agree(server, lamp):
    async with Client(server) as c:
        r = await c.call_tool("export_asset", {"asset_id": lamp, "format": "urdf"})
        assert not r.is_error, text_of(r)
        text = text_of(r)
        assert "base -> DeskLamp (the root link, named after the asset)" in text
        assert "joints: lower_arm/upper_arm -> lower_arm_upper_arm" in text
        names = [f["name"] for f in r.structured_content["files"]]
        assert names[:2] == ["robot.urdf", "robot.joint_states.json"]  # listed before the capped mesh list
        uris = {f["name"]: f["uri"] for f in r.structured_content["files"]}
        base = f"adsl://assets/{lamp}/v/1"
        assert uris["robot.urdf"] == f"{base}/robot.urdf"
        assert uris["robot.joint_states.json"] == f"{base}/robot.joint_states.json"  # beside robot.urdf
        for name, uri in uris.items():
            assert uri == f"{base}/{name}", (name, uri)  # each file where robot.urdf's relative paths say
            contents = (await c.read_resource(uri)).contents[0]
            assert contents.blob if hasattr(contents, "blob") else contents.text
        states = json.loads((await c.read_resource(uris["robot.joint_states.json"])).contents[0].text)
        assert states["dsl_joint_names"]["lower_arm_upper_arm"] == "lower_arm/upper_arm"
        urdf = (await c.read_resource(uris["robot.urdf"])).contents[0].text
        assert '<joint name="lower_arm_upper_arm"' in urdf and '<link name="DeskLamp"' in urdf


# -- 5. the example programs are listed -----------------------------------------
async def test_example_template_and_reference_list_the_examples(server):
    names = docs.example_names()
    assert len(names) >= 5
    async with Client(server) as c:
        templates = {t.uri_template: t for t in (await c.list_resource_templates()).resource_templates}
        r = await c.call_tool("get_dsl_reference", {})
    description = templates["adsl://examples/{name}"].description
    assert all(name in description for name in names), description
    assert "get_dsl_reference" not in description
    assert f"Example programs (read adsl://examples/<name>): {', '.join(names)}" in text_of(r)


async def test_inspect_asset_description_matches_its_text(server, lamp):
    async with Client(server) as c:
        tool = {t.name: t for t in (await c.list_tools()).tools}["inspect_asset"]
        r = await c.call_tool("inspect_asset", {"asset_id": lamp})
    assert "text shows each node's size and its bottom and top" in tool.description
    assert " bottom (" in text_of(r) and " top (" in text_of(r)
    anchors = set(r.structured_content["nodes"][0]["anchors"])
    assert anchors >= {"center", "top", "bottom", "left", "right", "front", "back"}


async def test_constraint_help_names_the_new_options(server):
    async with Client(server) as c:
        tool = {t.name: t for t in (await c.list_tools()).tools}["check_constraints"]
    text = str(tool.input_schema)
    assert "'.' is the whole asset" in text and "rest|limits|range" in text and "'z' either sense" in text


async def test_constraint_help_names_every_kind(server):
    """An agent learns the kinds from this description: the physics kinds were missing from it."""
    from adsl.checks.schema import KINDS

    async with Client(server) as c:
        tool = {t.name: t for t in (await c.list_tools()).tools}["check_constraints"]
    text = tool.input_schema["properties"]["constraints"]["description"]
    assert [k for k in KINDS if not re.search(rf"(?<![a-z_]){k}(?![a-z_])", text)] == []


# -- 6. an edit that misses by a space, a quote or a digit ------------------------
@pytest.mark.parametrize(
    "old, says",
    [
        (
            'shelf.attach_part("post_l", Cube((0.02, 0.3, 0.62), center=(-0.31, 0, 0.31)))',  # an extra space
            "it differs only in whitespace: yours has an extra ' ' near ",
        ),
        ("Asset('Shelf')", "it differs only in quotes: the program uses double quotes there"),
        ("center=(0.31, 0, 0.32)", "it differs in a number: 0.32 in yours is 0.31 in the program"),
    ],
)
async def test_edit_that_misses_shows_the_closest_passage(app, server, old, says):
    shelf = stored(app, REPEATED)
    old = old.replace("Cube((0.02", "Cube( (0.02")  # (only the first case contains it)
    r = await call(server, "edit_program", {"asset_id": shelf, "edits": [{"old": old, "new": "x"}], "render": False})
    assert r.is_error and "edits[0].old does not occur in the program" in text_of(r)
    assert "The closest passage, at line " in text_of(r) and says in text_of(r), text_of(r)
    assert [v.version for v in app.store.versions(shelf)] == [1]  # nothing was stored


def test_near_miss_names_the_line_and_passage():
    from adsl_mcp.edits import near_miss

    program = REPEATED.replace('"post_r"', '"post_r" ')
    assert near_miss(program, 'shelf.attach_part("post_r", Cube') == (
        "The closest passage, at line 7, is 'shelf.attach_part(\"post_r\" , Cube'; it differs only in whitespace: "
        "the program has ' ' that yours lacks near 'art(\"post_r\" , Cube'"
    )
    assert near_miss(program, "nothing like it at all") is None


# -- 7. exported files are served under the media type their links give ---------
TEXT_TYPES = ("model/obj", "text/plain", "application/xml", "application/json")


@pytest.mark.parametrize(
    "fmt, collision",
    [
        ("obj", "auto"),
        ("stl", "auto"),
        ("urdf", "auto"),
        ("mjcf", "auto"),
        ("urdf", "mesh"),
        ("usd", "auto"),
        ("usd", "mesh"),
    ],
)
async def test_every_exported_file_is_served_as_its_link_says(server, lamp, fmt, collision):
    async with Client(server) as c:
        r = await c.call_tool("export_asset", {"asset_id": lamp, "format": fmt, "collision": collision})
        assert not r.is_error, text_of(r)
        links = [b for b in r.content if b.type == "resource_link"]
        assert len(links) == len(r.structured_content["files"]) >= 1
        for link in links:
            contents = (await c.read_resource(link.uri)).contents[0]
            assert contents.mime_type == link.mime_type, link.uri
            if link.mime_type in TEXT_TYPES:  # text formats are text resources, so hosts can show them
                assert contents.text and len(contents.text.encode()) == link.size, link.uri
            else:
                assert len(base64.b64decode(contents.blob)) == link.size, link.uri


MUG = """from adsl import *
mug = Asset("Mug")
mug.attach_part("body", revolve([(0, 0), (0.04, 0), (0.04, 0.1)], wall=0.004, material="ceramic"))
scene = mug
"""


@pytest.mark.parametrize("collision", ["auto", "mesh"])
async def test_export_counts_mesh_files_instead_of_listing_them(server, app, collision):
    mug = stored(app, MUG)
    async with Client(server) as c:
        r = await c.call_tool("export_asset", {"asset_id": mug, "format": "urdf", "collision": collision})
        assert not r.is_error, text_of(r)
        names = [f["name"] for f in r.structured_content["files"]]
        assert names == ["robot.urdf", "robot.joint_states.json"], names
        counts = r.structured_content["mesh_files"]
        assert counts == (
            {"visual": 2, "convex": r.structured_content["collision"]["convex"]}
            if collision == "auto"
            else {"visual": 2, "mesh": 1}
        )
        assert r.structured_content["mesh_bytes"] > 0
        assert "are not listed: the main file names each" in text_of(r)
        assert len(text_of(r)) + len(json.dumps(r.structured_content)) < 3000
        urdf = (await c.read_resource(r.structured_content["files"][0]["uri"])).contents[0].text
        hull = urdf.split('filename="')[-1].split('"')[0]  # the last collision mesh the URDF names
        base = r.structured_content["files"][0]["uri"].rsplit("/", 1)[0]
        assert (await c.read_resource(f"{base}/{hull}")).contents[0].blob  # resolved against robot.urdf's URI


# One link of two colours: the MJCF gives each colour its own visual mesh, which the URDF has not.
TWO_COLOUR_LID = """from adsl import *
box = Asset("Box", material="wood")
box.attach_part("base", Cube((0.2, 0.2, 0.1), center=(0, 0, 0.05)))
lid = Asset("lid")
lid.attach_part("panel", Cube((0.2, 0.2, 0.01), center=(0, 0, 0.105), material="wood"))
lid.attach_part("knob", Cylinder(0.01, height=0.01, center=(0, -0.07, 0.115), material="steel"))
box.attach_part("lid", lid)
box.revolute("lid", axis="-x", origin=(0, 0.1, 0.1), limit=(0.0, 1.8))
scene = box
"""


@pytest.mark.parametrize("collision", ["auto", "mesh"])
async def test_every_mesh_the_mjcf_names_resolves_against_its_uri(server, app, collision):
    box = stored(app, TWO_COLOUR_LID)
    async with Client(server) as c:
        r = await c.call_tool("export_asset", {"asset_id": box, "format": "mjcf", "collision": collision})
        assert not r.is_error, text_of(r)
        main = r.structured_content["files"][0]
        xml = (await c.read_resource(main["uri"])).contents[0].text
        names = re.findall(r'<mesh [^>]*file="([^"]+)"', xml)
        assert any("_visual_1." in n for n in names), names  # the per-colour meshes are there to fetch
        base = main["uri"][: -len(main["name"])]
        for name in names:
            contents = (await c.read_resource(base + posixpath.normpath(name))).contents[0]
            assert getattr(contents, "text", None) or getattr(contents, "blob", None), name


async def test_a_nested_joint_line_says_its_origin_is_in_the_parent_frame(server):
    """The upper arm's hinge is written at z = 0.32; its parent link starts at 0.02, and the reply's 0.300
    read as a wrong hinge height."""
    r = await call(server, "run_program", {"source": DESK_LAMP, "render": False})
    text = text_of(r)
    assert "-> lower_arm/upper_arm at (0.000, 0.000, 0.300) in lower_arm's frame, axis" in text, text
    assert "joint lower_arm: revolute base -> lower_arm at (0.000, 0.000, 0.020), axis" in text
