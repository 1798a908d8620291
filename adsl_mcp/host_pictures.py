"""Images a host passes to a program (``run_program(pictures={...})``, ``adsl run --picture``).

They arrive as base64 (optionally a ``data:image/...;base64,`` URL) of a PNG,
JPEG or WebP file, are decoded here on the trusted side with their size
checked from the header before any pixel is read, and go into the sandbox as
RGBA arrays the program reads with ``picture(name)``. Each version stores the
pictures it ran with (``pictures/<name>.png``), so ``edit_program`` and a
re-run of the asset see them again without the host sending them twice.
"""

from __future__ import annotations

import base64
import binascii
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from adsl.errors import DslArgumentError
from adsl.pictures import MAX_PICTURES, MAX_SIDE, check_pictures, decode_image, png_bytes
from adsl_mcp.errors import UserError

__all__ = ["decode_pictures", "stored_pictures", "picture_files", "MAX_ENCODED"]

FOLDER = "pictures"
MAX_ENCODED = 8 * 1024 * 1024  # characters of base64 per image (a 1024² PNG is at most ~5.6 MB)
_DATA_URL = re.compile(r"^data:image/[a-z+.-]+;base64,", re.IGNORECASE)


def decode_pictures(encoded: Mapping[str, str]) -> dict[str, np.ndarray]:
    """``{name: base64 image}`` as checked RGBA arrays; a :class:`UserError` naming the bad one."""
    if len(encoded) > MAX_PICTURES:
        raise UserError(f"pictures has {len(encoded)} images; at most {MAX_PICTURES}")
    out = {}
    for name, text in encoded.items():
        where = f"pictures[{name!r}]"
        if not isinstance(text, str):
            raise UserError(f"{where} must be a base64 string of a PNG, JPEG or WebP file")
        if len(text) > MAX_ENCODED:
            raise UserError(
                f"{where} is {len(text)} characters of base64, more than {MAX_ENCODED}; send an image "
                f"of at most {MAX_SIDE} x {MAX_SIDE} pixels"
            )
        try:
            data = base64.b64decode(_DATA_URL.sub("", text.strip()), validate=True)
        except (binascii.Error, ValueError):
            raise UserError(
                f"{where} is not valid base64 (send the file's bytes base64-encoded, or a "
                "data:image/png;base64,... URL)"
            ) from None
        try:
            out[name] = decode_image(data, where)
        except DslArgumentError as exc:
            raise UserError(str(exc)) from None
    try:
        return check_pictures(out)  # names, count and bytes
    except DslArgumentError as exc:
        raise UserError(str(exc)) from None


def picture_files(pictures: Mapping[str, np.ndarray]) -> dict[str, bytes]:
    """Version files for ``pictures``: one PNG each."""
    return {f"{FOLDER}/{name}.png": png_bytes(rgba) for name, rgba in pictures.items()}


def stored_pictures(version_dir: Path) -> dict[str, np.ndarray]:
    """The pictures a stored version ran with (empty when none)."""
    folder = Path(version_dir) / FOLDER
    if not folder.is_dir():
        return {}
    return {
        path.stem: decode_image(path.read_bytes(), f"pictures[{path.stem!r}]") for path in sorted(folder.glob("*.png"))
    }
