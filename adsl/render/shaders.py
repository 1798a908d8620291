"""pyrender's own shaders, with a cheaper shadow filter.

pyrender softens shadow edges with a 3 x 3 grid of bilinear shadow-map
lookups: 36 texture fetches for every fragment of every lit part, about a
third of the time of a shaded 1024² view on llvmpipe. With the 2048² shadow
map pyrender uses, one bilinear lookup (4 fetches) already gives a smooth
edge; the images differ by under 0.1 grey level on average
(tests/test_render_shaders.py holds that), and 8 shaded views of
TableWithBooks at 1024² take 0.47 s instead of 0.73 s (medians of 5,
alternating, on this project's machine). So the renderer is given a shader directory
that is pyrender's own, file for file (links), except that ``mesh.frag``
gets its ``PCF`` function reduced to that single lookup, rewritten at run
time from the installed pyrender's source.

The variant lives in ``shaders`` under :func:`adsl.user_cache.cache_dir`.
Where the source does not have the function as expected (another pyrender
version), or the cache is off or cannot be written, the stock shaders are used.
"""

from __future__ import annotations

import hashlib
import logging
import os
import re
from pathlib import Path

from adsl.user_cache import private_dir, write_private

__all__ = ["shader_dir"]

log = logging.getLogger("adsl.render")

_PCF = re.compile(r"float PCF\(sampler2D depths, vec2 size, vec2 uv, float compare\)\s*\{.*?\n\}", re.S)
_ONE_TAP = ("float PCF(sampler2D depths, vec2 size, vec2 uv, float compare){\n"
            "    return texture2DShadowLerp(depths, size, uv, compare);  // adsl: one bilinear tap\n}")  # fmt: skip
_made: dict[str, str | None] = {}


def shader_dir(stock: str) -> str | None:
    """A directory of pyrender's shaders from ``stock`` with the one-tap
    shadow filter, made once per variant under the user's cache; None: use ``stock``."""
    if stock in _made:
        return _made[stock]
    _made[stock] = None
    try:
        source = Path(stock, "mesh.frag").read_text()
    except OSError:
        return None
    variant, count = _PCF.subn(_ONE_TAP, source, count=1)
    if count != 1 or "texture2DShadowLerp(" not in source:
        log.debug("pyrender's mesh.frag has no PCF function as expected; stock shaders")
        return None
    name = hashlib.sha256(f"{stock}\n{variant}".encode()).hexdigest()[:16]
    folder = private_dir("shaders", name)  # None: off, or not safely ours (pyrender's own files then)
    if folder is None:
        return None
    try:
        _complete(folder, stock, variant)
    except OSError as exc:
        log.debug("cannot write the shader variant in %s (%s); stock shaders", folder, exc)
        return None
    _made[stock] = str(folder)
    return _made[stock]


def _complete(folder: Path, stock: str, variant: str) -> None:
    """Make ``folder`` hold links to ``stock``'s shaders and ``variant`` as mesh.frag,
    checking what is there first: a file edited or a link turned elsewhere since is
    replaced, so a render never compiles a shader other than these."""
    for name in os.listdir(stock):
        if name == "mesh.frag":
            continue
        link, target = folder / name, os.path.join(stock, name)
        if not (link.is_symlink() and os.readlink(link) == target):
            tmp = folder / f".{name}.{os.urandom(6).hex()}"
            tmp.symlink_to(target)
            os.replace(tmp, link)
    frag = folder / "mesh.frag"
    try:
        if not frag.is_symlink() and frag.read_text() == variant:
            return
    except (OSError, UnicodeDecodeError):
        pass
    write_private(frag, variant.encode())
