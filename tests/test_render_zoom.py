"""render_views can frame a selector instead of the whole asset (issue 14): a small detail fills
the view, the rest is still drawn around it, and the reply says what was framed."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
import trimesh
from mcp import Client
from PIL import Image

from adsl.render import render_views
from adsl.scene import Scene

# slow: renders through a real App
pytestmark = pytest.mark.slow

SIZE = 128


@pytest.fixture(scope="module")
def cabinet() -> Scene:
    """A big body with a small knob on its front face."""
    body = trimesh.creation.box((0.8, 0.4, 1.0)).apply_translation((0, 0, 0.5))
    knob = trimesh.creation.box((0.04, 0.03, 0.04)).apply_translation((0.3, -0.215, 0.8))
    return Scene.from_meshes({"body": body, "door/knob": knob})


def knob_pixels(views) -> int:
    return int((views[0] == np.array(views.legend["door/knob"], dtype=np.uint8)).all(axis=2).sum())


def test_framing_a_part_fills_the_view_with_it(cabinet):
    whole = render_views(cabinet, views=1, size=SIZE, mode="parts")
    zoomed = render_views(cabinet, views=1, size=SIZE, mode="parts", frame="door/knob")
    assert zoomed.framed == ("door/knob",) and whole.framed == ()
    assert knob_pixels(zoomed) > 20 * max(knob_pixels(whole), 1)  # a few pixels become most of the view
    body = (zoomed[0] == np.array(zoomed.legend["body"], dtype=np.uint8)).all(axis=2)
    assert body.any()  # the body behind the knob is still drawn (the far plane reaches it)
    by_group = render_views(cabinet, views=1, size=SIZE, mode="parts", frame="door")  # a group frames too
    assert knob_pixels(by_group) == knob_pixels(zoomed)


def test_frame_that_matches_nothing_names_the_closest_paths(cabinet):
    with pytest.raises(ValueError, match=r"frame 'door/knop' matches no part; closest paths: .*door/knob"):
        render_views(cabinet, views=1, size=SIZE, frame="door/knop")


async def test_render_views_frame_is_stated_in_the_reply(app, server):
    from adsl_mcp import docs

    ex = app.run(docs.example_source("laptop"))
    assert ex.ok, ex.error
    asset = ex.record.asset_id
    async with Client(server) as c:  # validates the structured result against the outputSchema
        r = await c.call_tool("render_views", {"asset_id": asset, "views": 2, "size": 96, "frame": "keyboard"})
        plain = await c.call_tool("render_views", {"asset_id": asset, "views": 2, "size": 96})
        bad = await c.call_tool("render_views", {"asset_id": asset, "views": 2, "size": 96, "frame": "keybord"})
    assert not r.is_error, r.content[0].text
    frame = r.structured_content["frame"]
    assert frame["selector"] == "keyboard" and frame["parts"] == 1
    keyboard = app.scene(asset).part("keyboard").bounds
    assert frame["min"] == pytest.approx(keyboard[0], abs=1e-4) and frame["max"] == pytest.approx(keyboard[1], abs=1e-4)
    assert "\nframed on 'keyboard' (1 part, box min (" in r.content[0].text
    assert plain.structured_content["frame"] is None and "framed on" not in plain.content[0].text
    assert r.structured_content["view_uris"] != plain.structured_content["view_uris"]  # cached apart
    images = [Image.open(io.BytesIO(base64.b64decode(x.content[1].data))) for x in (r, plain)]
    assert np.asarray(images[0]).tobytes() != np.asarray(images[1]).tobytes()
    assert bad.is_error and "frame 'keybord' matches no part" in bad.content[0].text
