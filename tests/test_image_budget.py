"""A reply's images stay under what a client takes in one message (adsl_mcp.image_budget)."""

from __future__ import annotations

import base64
import io
import json

import _reply_programs as programs
import numpy as np
import pytest
from mcp import Client
from PIL import Image

from adsl_mcp.image_budget import REPLY_IMAGE_BUDGET, encoded_size, fit_images


def _png(pixels: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(pixels.astype(np.uint8)).save(buf, "PNG")
    return buf.getvalue()


def test_images_within_the_budget_go_as_rendered():
    small = _png(np.full((64, 64, 3), 200))
    fitted = fit_images([small, small])
    assert fitted.note == "" and [c.mime_type for c in fitted.contents] == ["image/png"] * 2
    assert base64.b64decode(fitted.contents[0].data) == small
    assert fitted.encoded == 2 * encoded_size(small)


def test_images_over_the_budget_become_smaller_jpegs_and_the_note_says_so():
    rng = np.random.default_rng(1)
    noisy = [_png(rng.integers(0, 255, (512, 512, 3))) for _ in range(3)]  # noise: the worst case for any codec
    budget = 200 * 1024
    assert sum(encoded_size(p) for p in noisy) > budget
    fitted = fit_images(noisy, budget)
    assert sum(len(c.data) for c in fitted.contents) == fitted.encoded <= budget
    assert {c.mime_type for c in fitted.contents} == {"image/jpeg"} and len(fitted.contents) == 3
    sizes = {Image.open(io.BytesIO(base64.b64decode(c.data))).size for c in fitted.contents}
    ((w, h),) = sizes
    assert w == h < 512
    assert f"sent as JPEG at {w} px wide (from 512)" in fitted.note and "200 KiB" in fitted.note


@pytest.mark.slow
async def test_eight_1024px_views_of_the_60_part_bookshelf_fit_one_reply(app, server):
    ex = app.run(programs.STOCKED_BOOKSHELF)
    assert ex.ok and len(ex.scene.parts) == 60, ex.error
    async with Client(server) as c:
        r = await c.call_tool("render_views", {"asset_id": ex.record.asset_id, "size": 1024, "composite": False})
    assert not r.is_error, r.content
    images = [b for b in r.content if b.type == "image"]
    assert len(images) == 8
    sent = sum(len(b.data) for b in images)
    assert sent <= REPLY_IMAGE_BUDGET, sent
    message = json.dumps(r.model_dump(mode="json", by_alias=True))
    assert len(message) < 1024 * 1024  # what a client with a 1 MiB cap receives
    text = r.content[0].text
    if images[0].mime_type == "image/jpeg":
        assert "sent as JPEG" in text and "KiB" in text, text
    else:
        assert "JPEG" not in text
    first = Image.open(io.BytesIO(base64.b64decode(images[0].data)))
    assert min(first.size) >= 256, first.size  # still a picture an agent can read
