"""Every tool and resource through the SDK's in-memory client, in both protocol eras.

The server runs real programs in the real sandbox, renders with pyrender and
exports with adsl.export; small view sizes keep it quick.
"""

from __future__ import annotations

import base64
import io
import json
import warnings

import pytest
from mcp import Client, MCPDeprecationWarning, MCPError
from mcp.types import ResourceTemplateReference
from PIL import Image

from adsl_mcp import docs
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.server import build_server

# slow: a real App and server, with renders
pytestmark = pytest.mark.slow

warnings.filterwarnings("ignore", category=MCPDeprecationWarning)
MODES = pytest.mark.parametrize("mode", ["legacy", "auto"])
APP_WORKERS = 2  # the conftest app fixture: concurrent calls need two sandbox workers

LAPTOP = docs.example_source("laptop")
BROKEN = "from adsl import *\nbox = Cube((1, 1, 1), center=(0, 0, 0.5))\nscene = boxx\n"


@pytest.fixture(scope="module")
def laptop(app):
    """One stored articulated asset shared by the read-only tests."""
    ex = app.run(LAPTOP, name="laptop")
    assert ex.ok, ex.error
    return ex.record.asset_id


def png(block) -> Image.Image:
    assert block.type == "image" and block.mime_type == "image/png"
    return Image.open(io.BytesIO(base64.b64decode(block.data)))


@MODES
async def test_run_program_returns_boxes_checks_image_and_progress(server, mode):
    seen = []

    async def on_progress(progress, total, message):
        seen.append((progress, total, message))

    async with Client(server, mode=mode) as c:
        r = await c.call_tool(
            "run_program", {"source": LAPTOP, "name": "my laptop", "view_size": 128}, progress_callback=on_progress
        )
    assert not r.is_error, r.content[0].text
    out = r.structured_content
    assert out["ok"] is True and out["version"] == 1 and out["parent"] is None and out["status"] == "ok"
    assert out["asset_id"].startswith("my-laptop-")
    assert out["part_count"] == 6 and out["joint_count"] == 1
    text = r.content[0].text
    assert r.content[0].type == "text" and text.startswith("OK: stored")
    # the text carries the parts and joints (each once); the structured content only counts them
    for path in ("base", "keyboard", "lid/screen"):
        assert f"\n  {path} [" in text
    assert "joint lid: revolute base -> lid at (" in text and "limit [0, 2]" in text
    assert "parts" not in out and "joints" not in out
    checks = out["checks"]
    assert checks["passed"] is True and checks["total"] >= 5 and checks["failed"] == []
    assert {"default:connected", "default:overlap", "default:grounded", "default:joint:lid"} <= set(
        checks["passed_ids"]
    )
    assert len(checks["passed_ids"]) == checks["total"]
    assert out["resources"]["robot_urdf"].endswith("/v/1/robot.urdf")
    image = png(r.content[1])
    assert image.size[0] >= 4 * 128 * 0.9 and image.size[1] >= 2 * 128 * 0.9  # a 4 x 2 grid of views
    assert len(seen) >= 3 and all(t is not None for _, t, _ in seen)
    assert [p for p, _, _ in seen] == sorted(p for p, _, _ in seen)


@MODES
async def test_failed_program_is_an_error_stored_and_fixable(server, mode):
    async with Client(server, mode=mode) as c:
        r = await c.call_tool("run_program", {"source": BROKEN, "render": False})
        assert r.is_error  # no client can mistake it for success
        out = r.structured_content
        assert out is not None, r.content[0].text
        assert out["ok"] is False and out["status"] == "failed" and out["version"] == 1
        assert out["error"] == {"type": "NameError", "line": 3}  # where; the text says what and how to fix it
        assert "FAILED" in r.content[0].text and "NameError at line 3" in r.content[0].text
        assert "    3: scene = boxx" in r.content[0].text
        asset = out["asset_id"]

        r = await c.call_tool("get_program", {"asset_id": asset})
        assert r.structured_content["status"] == "failed" and r.structured_content["error"]["type"] == "NameError"
        assert r.content[0].text.endswith(BROKEN)
        assert (await c.read_resource(r.structured_content["uri"])).contents[0].text == BROKEN
        r = await c.call_tool("render_views", {"asset_id": asset, "size": 64})
        assert r.is_error and "failed" in r.content[0].text and "edit_program" in r.content[0].text

        r = await c.call_tool(
            "edit_program",
            {"asset_id": asset, "render": False, "edits": [{"old": "scene = boxx", "new": "scene = box"}]},
        )
        assert not r.is_error
        assert r.structured_content["ok"] and r.structured_content["version"] == 2
        assert r.structured_content["parent"] == 1
        r = await c.call_tool("get_program", {"asset_id": asset})
        assert r.content[0].text.endswith("scene = box\n")
        assert "# history: v1 failed (NameError), v2 ok\n" in r.content[0].text
        assert [v["status"] for v in r.structured_content["versions"]] == ["failed", "ok"]


@MODES
async def test_edit_that_does_not_match_once_stores_nothing(server, app, mode):
    async with Client(server, mode=mode) as c:
        source = "from adsl import *\n# a\n# a\nscene = Cube(1, center=(0, 0, 0.5))\n"
        r = await c.call_tool("run_program", {"source": source, "render": False})
        assert not r.is_error, r.content[0].text
        asset = r.structured_content["asset_id"]
        r = await c.call_tool(
            "edit_program",
            {"asset_id": asset, "edits": [{"old": "Cube(1,", "new": "Cube(2,"}, {"old": "# a", "new": "# b"}]},
        )
        assert r.is_error and "edits[1].old matches at lines 2, 3 of the program (match count 2)" in r.content[0].text
        assert "Nothing was stored" in r.content[0].text
        r = await c.call_tool("edit_program", {"asset_id": asset, "edits": [{"old": "Sphere(", "new": "x"}]})
        assert r.is_error and "edits[0].old does not occur" in r.content[0].text
        assert "match count 0" in r.content[0].text
        r = await c.call_tool("edit_program", {"asset_id": asset, "edits": []})
        assert r.is_error
    assert [v.version for v in app.store.versions(asset)] == [1]


async def test_timeout_is_reported_with_its_kind(tmp_path):
    quick = build_server(ServerConfig(workspace=tmp_path, timeout=1.5, workers=1))
    try:
        async with Client(quick) as c:
            r = await c.call_tool(
                "run_program", {"source": "from adsl import *\nwhile True:\n    pass\n", "render": False}
            )
    finally:
        quick.adsl_app.close()
    assert r.is_error and r.structured_content["error"]["type"] == "Timeout", r.content[0].text


@MODES
async def test_render_views_modes_pose_and_errors(server, laptop, mode):
    async with Client(server, mode=mode) as c:
        r = await c.call_tool("render_views", {"asset_id": laptop, "views": 4, "size": 96, "composite": False})
        assert not r.is_error and [b.type for b in r.content] == ["text"] + ["image"] * 4
        assert png(r.content[1]).size == (96, 96)
        out = r.structured_content
        assert out["azimuths"] == [0.0, 90.0, 180.0, 270.0] and len(out["view_uris"]) == 4
        # the per-call views are resources too
        blob = (await c.read_resource(out["view_uris"][2])).contents[0]
        assert base64.b64decode(blob.blob)[:4] == b"\x89PNG"

        r = await c.call_tool("render_views", {"asset_id": laptop, "size": 64, "mode": "parts"})
        assert not r.is_error and "keyboard" in r.structured_content["legend"]
        r = await c.call_tool(
            "render_views", {"asset_id": laptop, "size": 64, "joint_values": {"lid": 0.5}, "highlight": ["keyboard"]}
        )
        assert not r.is_error and r.structured_content["joint_values"] == {"lid": 0.5}

        r = await c.call_tool("render_views", {"asset_id": laptop, "size": 64, "joint_values": {"lid": 9}})
        assert r.is_error and "outside its limit" in r.content[0].text
        r = await c.call_tool("render_views", {"asset_id": laptop, "size": 64, "joint_values": {"door": 1}})
        assert r.is_error and "unknown joint 'door'" in r.content[0].text and "lid" in r.content[0].text
        r = await c.call_tool("render_views", {"asset_id": laptop, "size": 64, "mode": "xray"})
        assert r.is_error  # rejected by the input schema
        r = await c.call_tool("render_views", {"asset_id": laptop, "version": 99})
        assert r.is_error and "no version 99" in r.content[0].text


@MODES
async def test_check_constraints_verdicts_and_bad_input(server, laptop, mode):
    constraints = [
        {"id": "hinge", "kind": "joint", "name": "lid", "type": "revolute"},
        {"id": "six", "kind": "count", "part": "**", "n": 6},
        {"id": "too-tall", "kind": "size", "part": "base", "axis": "z", "min": 0.5},
    ]
    async with Client(server, mode=mode) as c:
        r = await c.call_tool("check_constraints", {"asset_id": laptop, "constraints": constraints})
        assert not r.is_error
        out = r.structured_content
        assert out["passed_ids"] == ["hinge", "six"] and out["total"] == 3
        (failed,) = out["failed"]
        assert (failed["id"], failed["kind"], failed["severity"]) == ("too-tall", "size", "error")
        assert "message" not in failed and "hint" not in failed  # the prose is in the text, once
        assert out["passed"] is False and "FAIL error size [too-tall]: " in r.content[0].text
        assert r.content[0].text.endswith("  passed (2): hinge, six")
        # an unknown kind is a failed verdict that says what the valid kinds are
        r = await c.call_tool("check_constraints", {"asset_id": laptop, "constraints": [{"kind": "levitates"}]})
        (failed,) = r.structured_content["failed"]
        assert not r.structured_content["passed"] and failed["id"] == "invalid#0"
        text = r.content[0].text
        assert "FAIL error invalid [invalid#0]: " in text and "levitates" in text and "supported_by" in text


@MODES
async def test_inspect_asset_hierarchy_anchors_and_filter(server, laptop, mode):
    async with Client(server, mode=mode) as c:
        r = await c.call_tool("inspect_asset", {"asset_id": laptop})
        out = r.structured_content
        assert not r.is_error and out["part_count"] == 6 and out["links"] == ["base", "lid"]
        nodes = {n["path"]: n for n in out["nodes"]}
        base = nodes["base"]
        assert base["is_part"] and base["anchors"]["bottom"][2] == pytest.approx(0.0, abs=1e-6)
        assert base["anchors"]["top"][2] == pytest.approx(0.018, abs=1e-6)
        assert not nodes["lid"]["is_part"] and nodes["lid"]["children"] == ["lid/shell", "lid/screen"]
        assert nodes["lid"]["parts"] == 2
        r = await c.call_tool("inspect_asset", {"asset_id": laptop, "part": "key*"})
        assert [n["path"] for n in r.structured_content["nodes"]] == ["keyboard"]
        r = await c.call_tool("inspect_asset", {"asset_id": laptop, "limit": 2})
        assert r.structured_content["next_offset"] == 2 and "offset=2" in r.content[0].text
        r = await c.call_tool("inspect_asset", {"asset_id": laptop, "part": "keybord"})
        assert r.is_error and "keyboard" in r.content[0].text


@MODES
async def test_export_every_format_as_readable_resource_links(server, laptop, mode):
    async with Client(server, mode=mode) as c:
        for fmt, magic in [("glb", b"glTF"), ("obj", b""), ("stl", b""), ("ply", b"ply")]:
            r = await c.call_tool("export_asset", {"asset_id": laptop, "format": fmt})
            assert not r.is_error, r.content[0].text
            link = r.content[1]
            assert link.type == "resource_link" and link.uri == r.structured_content["files"][0]["uri"]
            contents = (await c.read_resource(link.uri)).contents[0]
            assert contents.mime_type == link.mime_type  # served as the link says
            # text formats come as text, so hosts can show them; meshes as blobs
            data = contents.text.encode() if fmt == "obj" else base64.b64decode(contents.blob)
            assert data.startswith(magic) and len(data) == r.structured_content["files"][0]["bytes"]
            if fmt == "obj":  # the material library comes along, under the name the OBJ cites
                assert contents.mime_type == "model/obj"
                names = [f["name"] for f in r.structured_content["files"]]
                assert names == ["scene.obj", "scene.mtl"], names
                assert b"mtllib scene.mtl" in data
                mtl = (await c.read_resource(r.structured_content["files"][1]["uri"])).contents[0]
                assert mtl.mime_type == "text/plain" and "newmtl" in mtl.text
        r = await c.call_tool("export_asset", {"asset_id": laptop, "format": "urdf"})
        files = r.structured_content["files"]
        assert files[0]["name"] == "robot.urdf" and r.structured_content["mesh_files"]["visual"] >= 2
        urdf = (await c.read_resource(files[0]["uri"])).contents[0].text
        assert "<robot" in urdf and 'type="revolute"' in urdf
        for f in files[1:]:
            contents = (await c.read_resource(f["uri"])).contents[0]
            assert contents.mime_type == f["mime_type"], f  # link meshes: OBJ/MTL as text, STL as a blob
            assert contents.text if f["name"].endswith((".obj", ".mtl", ".json")) else contents.blob


@MODES
async def test_export_mjcf_and_collision_modes(server, laptop, mode):
    async with Client(server, mode=mode) as c:
        r = await c.call_tool("export_asset", {"asset_id": laptop, "format": "mjcf"})
        assert not r.is_error, r.content[0].text
        files = r.structured_content["files"]
        assert files[0]["name"] == "robot.xml"
        assert "<mujoco" in (await c.read_resource(files[0]["uri"])).contents[0].text
        text = r.content[0].text
        assert "collision geoms: " in text and " box" in text and "total mass" in text
        r = await c.call_tool("export_asset", {"asset_id": laptop, "format": "urdf", "collision": "mesh"})
        files = r.structured_content["files"]
        assert "/collision/mesh/" in files[0]["uri"] and "mesh" in r.content[0].text
        for f in files:
            contents = (await c.read_resource(f["uri"])).contents[0]
            assert contents.blob if hasattr(contents, "blob") else contents.text
        r = await c.call_tool("export_asset", {"asset_id": laptop, "format": "urdf", "collision": "hull"})
        assert r.is_error and "collision" in r.content[0].text


@MODES
async def test_store_tools_and_reference(server, laptop, mode):
    async with Client(server, mode=mode) as c:
        r = await c.call_tool("list_assets", {"limit": 500})
        assert laptop in {a["asset_id"] for a in r.structured_content["assets"]}
        r = await c.call_tool("list_assets", {"query": laptop})
        assert [a["asset_id"] for a in r.structured_content["assets"]] == [laptop]
        r = await c.call_tool("list_assets", {"limit": 1})
        assert len(r.structured_content["assets"]) == 1 and r.structured_content["next_offset"] == 1
        r = await c.call_tool("get_program", {"asset_id": laptop, "version": 1})
        assert r.content[0].text.endswith(LAPTOP)
        r = await c.call_tool("get_dsl_reference", {})
        assert not r.is_error and r.content[0].text.startswith(docs.reference())
        assert docs.example() in r.content[0].text
        # the reference is sent once, as text: the structured content only says where the docs live
        assert set(r.structured_content) == {"uris", "examples"} and "laptop" in r.structured_content["examples"]
        assert r.structured_content["uris"]["shapes"] == docs.SHAPES_URI


@MODES
async def test_resources(server, laptop, mode):
    async with Client(server, mode=mode) as c:
        listed = {r.uri for r in (await c.list_resources()).resources}
        assert {"adsl://docs/reference", "adsl://docs/example", "adsl://examples/cabinet", "adsl://assets"} <= listed
        templates = {t.uri_template for t in (await c.list_resource_templates()).resource_templates}
        for suffix in ("program.py", "scene.glb", "robot.urdf", "robot.usdc", "views/{i}.png", "report.json"):
            assert f"adsl://assets/{{asset_id}}/v/{{n}}/{suffix}" in templates
        ref = (await c.read_resource("adsl://docs/reference")).contents[0]
        assert ref.mime_type == "text/markdown" and ref.text == docs.reference()
        shapes = (await c.read_resource(docs.SHAPES_URI)).contents[0]  # the profile vocabulary, its own doc
        assert shapes.mime_type == "text/markdown" and shapes.text == docs.shapes() and "revolve(" in shapes.text
        ex = (await c.read_resource("adsl://examples/cabinet")).contents[0]
        assert "prismatic" in ex.text
        listing = json.loads((await c.read_resource("adsl://assets")).contents[0].text)
        assert f"adsl://assets/{laptop}" in {a["uri"] for a in listing["assets"]}
        summary = json.loads((await c.read_resource(f"adsl://assets/{laptop}")).contents[0].text)
        assert summary["latest"]["status"] == "ok" and summary["uris"]["robot_urdf"].endswith("robot.urdf")
        base = f"adsl://assets/{laptop}/v/1"
        assert (await c.read_resource(f"{base}/program.py")).contents[0].text == LAPTOP
        report = json.loads((await c.read_resource(f"{base}/report.json")).contents[0].text)
        assert report["passed"] is True
        view = base64.b64decode((await c.read_resource(f"{base}/views/3.png")).contents[0].blob)
        assert Image.open(io.BytesIO(view)).size == (512, 512)
        glb = base64.b64decode((await c.read_resource(f"{base}/scene.glb")).contents[0].blob)
        assert glb[:4] == b"glTF"
        ref = ResourceTemplateReference(type="ref/resource", uri="adsl://assets/{asset_id}/v/{n}/program.py")
        done = await c.complete(ref, {"name": "asset_id", "value": laptop[:4]})
        assert laptop in done.completion.values
        done = await c.complete(ref, {"name": "n", "value": ""}, {"asset_id": laptop})
        assert done.completion.values == ["1"]
        ref = ResourceTemplateReference(type="ref/resource", uri="adsl://examples/{name}")
        assert (await c.complete(ref, {"name": "name", "value": "ca"})).completion.values == ["cabinet"]
        with pytest.raises(MCPError, match=r"views are 0\.\.7"):
            await c.read_resource(f"{base}/views/8.png")
        with pytest.raises(MCPError, match="no version 7"):
            await c.read_resource(f"adsl://assets/{laptop}/v/7/program.py")


async def test_edit_from_an_earlier_version_and_viewer_meta(server):
    source = "from adsl import *\nscene = Cube(0.4, center=(0, 0, 0.2))\n"
    async with Client(server) as c:
        tools = {t.name: t for t in (await c.list_tools()).tools}
        for name in ("run_program", "edit_program", "inspect_asset", "create_asset", "edit_asset"):  # MCP Apps
            assert tools[name].meta == {"ui": {"resourceUri": "ui://adsl/viewer"}}
        r = await c.call_tool("run_program", {"source": source, "render": False})
        asset = r.structured_content["asset_id"]
        r = await c.call_tool(
            "edit_program", {"asset_id": asset, "render": False, "edits": [{"old": "Cube(0.4", "new": "Cube(-0.4"}]}
        )
        assert r.is_error and r.structured_content["version"] == 2
        r = await c.call_tool(
            "edit_program",
            {"asset_id": asset, "render": False, "from_version": 1, "edits": [{"old": "Cube(0.4", "new": "Cube(0.5"}]},
        )
        out = r.structured_content
        assert out["ok"] and (out["version"], out["parent"]) == (3, 1)
        assert out["bounds"][1][0] == pytest.approx(0.25)


async def test_bad_sources_are_refused_before_running(app, tmp_path):
    small = build_server(
        ServerConfig(workspace=tmp_path, max_source_chars=100),
        app=App(ServerConfig(workspace=tmp_path, max_source_chars=100), store=app.store),
    )
    try:
        async with Client(small) as c:
            r = await c.call_tool("run_program", {"source": "   \n"})
            assert r.is_error and "source is empty" in r.content[0].text
            r = await c.call_tool("run_program", {"source": "x = 1\n" * 50})
            assert r.is_error and "over the limit of 100" in r.content[0].text
            r = await c.call_tool("run_program", {"source": "scene = 1", "asset_id": "Not An Id"})
            assert r.is_error  # rejected by the input schema's pattern
    finally:
        small.adsl_app.close()


async def test_empty_asset_runs_but_fails_checks_and_cannot_export(server):
    async with Client(server) as c:
        r = await c.call_tool("run_program", {"source": "from adsl import *\nscene = Asset('nothing')\n"})
        out = r.structured_content
        assert out["ok"] and out["part_count"] == 0 and out["checks"]["passed"] is False
        assert "render failed" in r.content[0].text and len(r.content) == 1
        r = await c.call_tool("export_asset", {"asset_id": out["asset_id"], "format": "glb"})
        assert r.is_error and "internal error" not in r.content[0].text


async def test_run_program_physics_flag_adds_mujoco_checks(server):
    pytest.importorskip("mujoco")
    source = (
        "from adsl import *\nbox = Asset('box')\nbox.attach_part('body', Cube((0.4, 0.3, 0.2), "
        "center=(0, 0, 0.1), material='wood'))\nbox.attach_part('lid', Cube((0.4, 0.3, 0.02), "
        "center=(0, 0, 0.21)))\nbox.revolute('lid', axis='-x', origin=(0, 0.15, 0.2), limit=(0, 1.5))\n"
        "scene = box\n"
    )
    async with Client(server) as c:
        plain = await c.call_tool("run_program", {"source": source, "render": False})
        assert "sim_stands" not in json.dumps(plain.structured_content)
        r = await c.call_tool("run_program", {"source": source, "render": False, "physics": True})
        assert not r.is_error, r.content[0].text
        text = json.dumps(r.structured_content)
        assert "sim_stands" in text and "sim_joint" in text
        r = await c.call_tool("inspect_asset", {"asset_id": r.structured_content["asset_id"]})
        assert r.structured_content["mass_kg"] == pytest.approx(700 * 0.4 * 0.3 * 0.2 + 1000 * 0.4 * 0.3 * 0.02)
        assert "1 of 2 parts have no material or density" in r.content[0].text
