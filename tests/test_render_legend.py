"""Parts-mode images say which colour is which part: numbers on the parts and a key of swatches
and names (issue 14). Checked on real renders, through adsl.render and the MCP tool."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
import trimesh
from mcp import Client
from PIL import Image

from adsl.render import compose_grid, render_views
from adsl.render.legend import MAX_KEYED, keyed_views, legend_panel, mark_parts, numbered
from adsl.scene import Scene

# slow: renders through a real App
pytestmark = pytest.mark.slow

SIZE = 192


def box(extents, center):
    return trimesh.creation.box(extents).apply_translation(center)


@pytest.fixture(scope="module")
def views():
    """Three blocks in a row, the middle one large: each shows plenty of pixels from the front."""
    scene = Scene.from_meshes(
        {
            "left": box((0.3, 0.3, 0.3), (-0.6, 0, 0.15)),
            "middle": box((0.5, 0.3, 0.5), (0, 0, 0.25)),
            "right": box((0.3, 0.3, 0.3), (0.6, 0, 0.15)),
        }
    )
    return render_views(scene, views=2, size=SIZE, mode="parts")


def mask(image, rgb):
    return (image == np.array(rgb, dtype=np.uint8)).all(axis=2)


def test_numbers_are_drawn_inside_the_parts_they_name(views):
    legend = views.legend
    numbers = numbered(legend)
    assert numbers == {"left": 1, "middle": 2, "right": 3}
    front = views[0]
    marked = mark_parts(front, legend, numbers)
    changed = (marked != front).any(axis=2)
    assert changed.any()
    for path in legend:  # ink lands inside each part's silhouette, once per part
        inside = mask(front, legend[path])
        ys, xs = np.nonzero(inside)
        box_of_part = np.zeros_like(inside)
        box_of_part[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1] = True
        assert (changed & box_of_part).sum() > 10, path
    assert not (changed & mask(front, (255, 255, 255))).any()  # nothing drawn on the background
    assert (views[0] == front).all()  # the ID image itself is left as it was


def test_composite_adds_a_key_with_every_swatch(views):
    plain = compose_grid(list(views))
    keyed = compose_grid(views)  # a RenderedViews brings its legend
    assert keyed.shape[0] >= plain.shape[0] and keyed.shape[1] > plain.shape[1] + 60
    panel = keyed[:, plain.shape[1] :]
    for path, rgb in views.legend.items():  # each swatch is there, in its exact ID colour
        assert mask(panel, rgb).sum() > 50, path


def test_key_counts_the_parts_it_cannot_list():
    legend = {f"row/part_{i}": (i % 250, 40, 200) for i in range(MAX_KEYED + 5)}
    numbers = numbered(legend)
    assert len(numbers) == MAX_KEYED and numbers["row/part_0"] == 1
    panel = legend_panel(legend, numbers, 120)  # short sheet: the panel grows instead of cramming
    assert panel.shape[0] > 120 and panel.shape[1] > 2 * 100  # two columns of names


def test_views_sent_one_by_one_get_numbers_and_a_key_image(views):
    out = keyed_views(list(views), views.legend)
    assert len(out) == len(views) + 1
    assert all((a != b).any() for a, b in zip(out, views, strict=False))
    key = out[-1]
    assert all(mask(key, rgb).any() for rgb in views.legend.values())


CHAIR = """from adsl import *
c = Asset("chair")
seat = c.attach_part("seat", Cube((0.45, 0.45, 0.04), center=(0, 0, 0.45)))
for i, corner in enumerate(("left_front", "right_front", "right_back", "left_back"), 1):
    c.attach_part(f"leg_{i}", align_anchors(Cube((0.04, 0.04, 0.43)), seat, f"{corner}_top", f"{corner}_bottom"))
scene = c
"""


async def test_render_views_parts_mode_reply_points_at_the_key(app, server):
    ex = app.run(CHAIR)
    assert ex.ok, ex.error
    asset = ex.record.asset_id
    async with Client(server) as c:
        r = await c.call_tool("render_views", {"asset_id": asset, "views": 4, "size": 96, "mode": "parts"})
        single = await c.call_tool(
            "render_views", {"asset_id": asset, "views": 2, "size": 96, "mode": "parts", "composite": False}
        )
    assert (
        not r.is_error
        and "legend: numbers on the parts in the image, named in the key on the right" in r.content[0].text
    )
    assert "rgb(" not in r.content[0].text  # the colours are data (structured legend), not text
    image = Image.open(io.BytesIO(base64.b64decode(r.content[1].data)))
    assert image.size[0] > 4 * 96 + 60  # the key panel beside the 4 x 1 grid
    assert set(r.structured_content["legend"]) == {"seat", "leg_1", "leg_2", "leg_3", "leg_4"}
    assert [b.type for b in single.content] == ["text", "image", "image", "image"]  # 2 views + the key
    assert "named in the key in the last image" in single.content[0].text
