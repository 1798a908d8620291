"""Reference images given to the agent tools: base64, data URLs or resource URIs."""

from __future__ import annotations

import base64
import binascii
import io
from typing import Any

from adsl_mcp.agents.backends import ImagePart

__all__ = ["ImageInputError", "decode_image", "load_image"]

MAX_SIDE = 768  # larger references cost tokens without helping the model
_MAGIC = {b"\x89PNG\r\n\x1a\n": "image/png", b"\xff\xd8\xff": "image/jpeg"}


class ImageInputError(ValueError):
    pass


def decode_image(data: bytes, *, what: str = "image") -> ImagePart:
    """Validate PNG/JPEG bytes and shrink them to at most ``MAX_SIDE`` pixels a side."""
    mime = next((m for magic, m in _MAGIC.items() if data.startswith(magic)), None)
    if mime is None:
        raise ImageInputError(f"{what}: the data is not a PNG or JPEG image (starts with {data[:8]!r})")
    from PIL import Image

    try:
        img = Image.open(io.BytesIO(data))
        img.load()
    except Exception as exc:
        raise ImageInputError(f"{what}: the {mime} data does not decode: {exc}") from None
    if max(img.size) <= MAX_SIDE:
        return ImagePart(data, mime, width=img.width, height=img.height)
    img.thumbnail((MAX_SIDE, MAX_SIDE))
    out = io.BytesIO()
    img.convert("RGB").save(out, format="PNG")
    return ImagePart(out.getvalue(), "image/png", width=img.width, height=img.height)


async def load_image(value: str, ctx: Any = None, *, what: str = "image") -> ImagePart:
    """An image argument: base64 PNG/JPEG, a ``data:`` URL, or a resource URI read through ``ctx``."""
    text = value.strip()
    if not text:
        raise ImageInputError(f"{what} is empty; pass base64 PNG/JPEG data, a data: URL or a resource URI")
    if text.startswith("data:"):
        header, _, text = text.partition(",")
        if ";base64" not in header:
            raise ImageInputError(f"{what}: only base64 data URLs are supported, got {header!r}")
    elif "://" in text[:40]:
        if ctx is None:
            raise ImageInputError(f"{what}: resource URI {text!r} needs an MCP request to read it")
        try:
            contents = list(await ctx.read_resource(text))
        except Exception as exc:
            raise ImageInputError(f"{what}: could not read resource {text!r}: {exc}") from None
        if not contents:
            raise ImageInputError(f"{what}: resource {text!r} is empty")
        content = contents[0].content
        data = content if isinstance(content, bytes) else content.encode("latin-1", "replace")
        return decode_image(data, what=what)
    try:
        data = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        raise ImageInputError(
            f"{what}: not valid base64 (got {len(text)} characters starting {text[:16]!r}); pass "
            "base64 PNG/JPEG data, a data: URL or a resource URI such as adsl://assets/<id>/v/<n>/views/0.png"
        ) from None
    return decode_image(data, what=what)
