"""Typed requests are the one way into App: a bad field is a UserError naming the
field, the value and what is valid; run and arun take the same steps."""

from __future__ import annotations

import anyio
import pytest

from adsl.choices import COLLISION_MODES, EXPORT_FORMATS, VIEW_COUNT, VIEW_ELEVATION, VIEW_SIZE
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.errors import UserError
from adsl_mcp.requests import STANDARD_RENDER, CheckRequest, ExportRequest, RenderRequest, RunRequest

BOX = "from adsl import *\nbox = Asset('box')\nbox.attach_part('b', Cube((0.2, 0.2, 0.2), center=(0, 0, 0.1)))\nscene = box\n"


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("requests"), workers=1))
    yield app
    app.close()


def test_defaults_are_given_once():
    render = RenderRequest(asset_id="a")
    assert (render.views, render.elevation, render.size, render.mode) == (
        VIEW_COUNT,
        VIEW_ELEVATION,
        VIEW_SIZE,
        "shaded",
    )
    assert STANDARD_RENDER == dict(views=VIEW_COUNT, elevation=VIEW_ELEVATION, size=VIEW_SIZE, mode="shaded")
    assert ExportRequest(asset_id="a", format="glb").collision == COLLISION_MODES[0] == "auto"
    assert set(EXPORT_FORMATS) == {"glb", "obj", "stl", "ply", "urdf", "mjcf", "usd"}


@pytest.mark.parametrize(
    ("kind", "fields", "needles"),
    [
        (RenderRequest, dict(asset_id="a", size=4), ["RenderRequest: size = 4", "greater than or equal to 16"]),
        (RenderRequest, dict(asset_id="a", mode="wire"), ["mode = 'wire'", "'shaded', 'parts' or 'depth'"]),
        (ExportRequest, dict(asset_id="a", format="gltf"), ["format = 'gltf'", "'glb'", "'mjcf'"]),
        (ExportRequest, dict(asset_id="a", format="urdf", collision="hull"), ["collision = 'hull'", "'convex'"]),
        (CheckRequest, dict(asset_id="a"), ["constraints is required"]),
        (RunRequest, dict(source="x", asset_id="Bad Id"), ["asset_id = 'Bad Id'", "pattern"]),
        (RunRequest, dict(source="x", colour="red"), ["colour is not an option", "physics"]),
    ],
)
def test_a_bad_field_names_itself_its_value_and_what_is_valid(kind, fields, needles):
    with pytest.raises(UserError) as info:
        kind.of(**fields)
    for needle in needles:
        assert needle in str(info.value)


def test_the_shorthand_builds_the_same_request(app):
    with pytest.raises(UserError, match="ExportRequest: format = 'gltf'"):
        app.export("box-000000", "gltf")
    with pytest.raises(UserError, match="RenderRequest: size = 4"):
        app.render("box-000000", size=4)
    with pytest.raises(TypeError, match="either a RenderRequest or its fields"):
        app.render(RenderRequest(asset_id="a"), version=2)


def test_run_and_arun_take_the_same_steps(app):
    done = app.run(RunRequest(source=BOX, name="box"))
    assert done.ok and done.report["passed"]
    progress: list[str] = []
    again = anyio.run(
        lambda: app.arun(
            RunRequest(source=BOX, asset_id=done.record.asset_id, parent=1),
            progress=lambda _f, message: progress.append(message),
        )
    )
    assert again.ok and (again.record.version, again.record.parent) == (2, 1)
    assert again.report == done.report
    assert progress == [
        "running the program in the sandbox",
        "checking and storing",
        "running default checks",
        "stored",
    ]
    for runner in (app.run, lambda r: anyio.run(app.arun, r)):  # the same refusals before anything runs
        with pytest.raises(UserError, match="unknown asset_id 'nope-123456'"):
            runner(RunRequest(source=BOX, asset_id="nope-123456"))
        with pytest.raises(UserError, match="source is empty"):
            runner(RunRequest(source="  "))
