"""Images in a tool reply, kept under what a client accepts in one message.

Hosts cap a message (Claude Desktop and others at 1 MiB), and a reply whose
images go over it fails as a whole: eight 1024 px views of a 60-part
bookshelf came to about 2.9 MB of base64. So a reply's images together get a
budget; over it they are sent as JPEG, and if that is still too much, smaller,
until they fit. The text of the reply says what was sent, and the full-size
PNGs stay readable as resources.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from dataclasses import dataclass

from mcp.types import ImageContent

__all__ = ["REPLY_IMAGE_BUDGET", "FittedImages", "fit_images", "encoded_size"]

# base64 characters of all the images of one reply: room under a 1 MiB message for the text and JSON.
REPLY_IMAGE_BUDGET = 768 * 1024
_JPEG_QUALITY = 85
_MIN_SIDE = 64


def encoded_size(data: bytes) -> int:
    """Characters of ``data`` in base64, as it travels in the reply."""
    return 4 * ((len(data) + 2) // 3)


@dataclass(frozen=True)
class FittedImages:
    contents: list[ImageContent]
    note: str  # what was changed and why, for the reply's text ("" when sent as rendered)
    encoded: int  # base64 characters sent


def _content(data: bytes, mime: str) -> ImageContent:
    return ImageContent(type="image", data=base64.b64encode(data).decode("ascii"), mime_type=mime)


def _jpegs(images, scale: float) -> list[bytes]:
    from PIL import Image

    out = []
    for img in images:
        if scale < 1:
            size = (max(_MIN_SIDE, round(img.width * scale)), max(_MIN_SIDE, round(img.height * scale)))
            img = img.resize(size, Image.LANCZOS)
        buf = io.BytesIO()
        img.save(buf, "JPEG", quality=_JPEG_QUALITY, optimize=True)
        out.append(buf.getvalue())
    return out


def fit_images(pngs: Sequence[bytes], budget: int = REPLY_IMAGE_BUDGET) -> FittedImages:
    """``pngs`` as image contents within ``budget`` base64 characters in all:
    as they are when they fit, else as JPEG, scaled down as far as needed."""
    total = sum(encoded_size(p) for p in pngs)
    if total <= budget:
        return FittedImages([_content(p, "image/png") for p in pngs], "", total)
    from PIL import Image

    images = [Image.open(io.BytesIO(p)).convert("RGB") for p in pngs]
    scale = 1.0
    while True:
        jpegs = _jpegs(images, scale)
        sent = sum(encoded_size(j) for j in jpegs)
        smallest = min(min(img.width, img.height) for img in images) * scale
        if sent <= budget or smallest <= _MIN_SIDE:
            break
        # JPEG size grows about with the pixel count; aim a little under, then step down
        scale *= min(0.9, (budget / sent) ** 0.5 * 0.97)
    width = max(img.width for img in images)
    shown = round(width * scale) if scale < 1 else width
    count = len(pngs)
    note = (
        f"images: the {count} PNG{'s' if count != 1 else ''} ({total // 1024} KiB in base64) would exceed the "
        f"{budget // 1024} KiB a reply may carry, so {'they are' if count != 1 else 'it is'} sent as JPEG"
        f"{f' at {shown} px wide (from {width})' if scale < 1 else ''}, {sent // 1024} KiB; "
        "the full-size PNGs are the view resources"
    )
    return FittedImages([_content(j, "image/jpeg") for j in jpegs], note, sent)
