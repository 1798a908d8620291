"""The files of a render in a stored version: their key, and reuse across versions.

Every render is written once into its version's ``views/`` folder (the
standard views) or ``views/<key>/`` and served from there. A version whose
scene is byte-identical to one already rendered gets that render's files
hard-linked in instead of rendering again.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from adsl.atomic import atomic_write

__all__ = ["Rendered", "content_digest", "link_render", "render_key"]

log = logging.getLogger("adsl_mcp")


@dataclass
class Rendered:
    files: list[Path]  # one PNG per view
    composite: Path | None
    azimuths: list[float]
    legend: dict[str, tuple[int, int, int]] | None
    key: str
    joint_values: dict[str, float] = field(default_factory=dict)  # the pose, by full joint name


def render_key(**params: Any) -> str:
    blob = json.dumps(params, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def content_digest(data: bytes) -> str:
    """SHA-256 of a scene file: ``Scene.to_bytes`` is deterministic (fixed zip
    timestamps), so equal scenes have equal files."""
    return hashlib.sha256(data).hexdigest()


def link_render(donor: Path, folder: Path) -> dict | None:
    """Link the finished views in ``donor`` into ``folder``; their meta, or None when the donor is unusable.

    Version files are immutable, so hard links are safe; meta.json is
    written last, as the marker that the folder is complete.
    """
    try:
        meta = json.loads((donor / "meta.json").read_text())
        names = [f"{i}.png" for i in range(meta["count"])]
        if (donor / "composite.png").exists():
            names.append("composite.png")
        folder.mkdir(parents=True, exist_ok=True)
        for name in names:
            _link_or_copy(donor / name, folder / name)
    except (OSError, ValueError, KeyError):  # the donor went away or is damaged: render afresh
        log.debug("could not reuse the render in %s", donor, exc_info=True)
        return None
    atomic_write(folder / "meta.json", json.dumps(meta))
    return meta


def _link_or_copy(src: Path, dst: Path) -> None:
    """Hard-link ``src`` to ``dst`` (replacing it), copying where links are not possible."""
    tmp = dst.with_name(f".{dst.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        os.link(src, tmp)
    except OSError:
        shutil.copyfile(src, tmp)
    os.replace(tmp, dst)
