"""A host passes an image to run_program; the program puts it on a part (the SDK's in-memory client).

The image travels as base64, is decoded and size-checked on the trusted side,
reaches the sandboxed program as ``picture("painting")``, is drawn in the
views, and is kept with the version so edit_program sees it again.
"""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
from mcp import Client
from PIL import Image

# slow: a real App and server, with renders
pytestmark = pytest.mark.slow

MAGENTA = (240, 0, 200)
PAINTING = """from adsl import *
canvas = decal(Cube((0.6, 0.02, 0.4), center=(0, 0, 0.3), color=(0.9, 0.9, 0.9)), picture("painting"))
frame = set_texture(boolean_difference(Cube((0.7, 0.04, 0.5), center=(0, 0, 0.3)),
                                       Cube((0.6, 0.06, 0.4), center=(0, 0, 0.3))), "wood", tile=0.15)
scene = Asset("painting")
scene.attach_part("frame", frame)
scene.attach_part("canvas", translate_shape(canvas, (0, 0.005, 0)))
scene.attach_part("stand", Cube((0.3, 0.2, 0.05), center=(0, 0, 0.025), color=(0.3, 0.3, 0.3)))
"""


def _png(width: int, height: int, rgb=MAGENTA) -> str:
    buf = io.BytesIO()
    Image.new("RGB", (width, height), rgb).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _magenta_share(block) -> float:
    img = np.asarray(Image.open(io.BytesIO(base64.b64decode(block.data))).convert("RGB")).astype(int)
    return float((np.abs(img - MAGENTA).sum(axis=2) < 90).mean())


async def test_a_host_image_reaches_the_program_the_views_and_the_next_edit(server):
    async with Client(server) as c:
        r = await c.call_tool(
            "run_program",
            {
                "source": PAINTING,
                "name": "painting",
                "view_size": 128,
                "pictures": {"painting": "data:image/png;base64," + _png(60, 40)},
            },
        )
        assert not r.is_error, r.content[0].text
        asset = r.structured_content["asset_id"]
        assert _magenta_share(r.content[1]) > 0.01, "the painting's colour shows in the views"
        r = await c.call_tool(
            "edit_program",
            {
                "asset_id": asset,
                "view_size": 128,
                "edits": [{"old": "Cube((0.6, 0.02, 0.4)", "new": "Cube((0.6, 0.021, 0.4)"}],
            },
        )
        assert not r.is_error, r.content[0].text
        assert _magenta_share(r.content[1]) > 0.01, "the edited version still has the host's picture"
        r = await c.call_tool(
            "run_program",
            {
                "source": PAINTING,
                "asset_id": asset,
                "render": False,
                "pictures": {"painting": _png(30, 20, (0, 200, 0))},
            },
        )
        assert not r.is_error, r.content[0].text
        r = await c.call_tool(
            "run_program",
            {
                "source": PAINTING.replace('"painting")', '"paintng")'),
                "render": False,
                "pictures": {"painting": _png(8, 8)},
            },
        )
    assert r.is_error
    assert "unknown picture 'paintng'" in r.content[0].text and "'painting'" in r.content[0].text


@pytest.mark.parametrize(
    ("pictures", "words"),
    [
        ({"painting": "not base64!"}, "pictures['painting'] is not valid base64"),
        ({"painting": base64.b64encode(b"GIF89a....").decode()}, "pictures['painting'] is not a readable PNG"),
        ({"painting": _png(1100, 8)}, "pictures['painting'] is 1100 x 8 pixels; each side must be 1 to 1024"),
        ({"wood": _png(8, 8)}, "not a built-in pattern"),
        ({"my painting": _png(8, 8)}, "must be a Python identifier"),
    ],
)
async def test_bad_host_images_are_refused_by_name(server, pictures, words):
    async with Client(server) as c:
        r = await c.call_tool("run_program", {"source": PAINTING, "render": False, "pictures": pictures})
    assert r.is_error
    assert words in r.content[0].text, r.content[0].text
