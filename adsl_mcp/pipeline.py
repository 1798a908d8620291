"""A stored version written out as plain files.

The step after a program ran, shared by ``adsl run`` and ``adsl batch``:
the scene, the check report, the views and the chosen exports of one
version, copied from the store into a folder a user keeps.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from adsl.choices import VIEW_COUNT, VIEW_SIZE

__all__ = ["export_formats", "write_version"]


def export_formats(spec: str) -> tuple[list[str], list[str]]:
    """``"glb, URDF,.obj"`` as (known formats, unknown ones), lower case, in order."""
    from adsl.choices import EXPORT_FORMATS

    formats = [f.strip().lower().lstrip(".") for f in spec.split(",") if f.strip()]
    return [f for f in formats if f in EXPORT_FORMATS], [f for f in formats if f not in EXPORT_FORMATS]


def write_version(
    app: Any,
    asset_id: str,
    version: int,
    out: Path,
    *,
    report: dict,
    render: bool = False,
    size: int = VIEW_SIZE,
    mode: str = "shaded",
    each_view: bool = True,
    formats: Sequence[str] = (),
    collision: str = "auto",
    step: Any = None,
) -> None:
    """Write ``scene.adsl``, ``report.json``, the views and the exports of one version to ``out``.

    ``each_view`` keeps ``views/view_i.png`` beside the composite ``views.png``;
    ``collision`` is the URDF/MJCF collision mode (see ``App.export``);
    ``step(label)`` is called before each slow step (progress display).
    """
    from adsl_mcp.app import BUNDLE_FORMATS
    from adsl_mcp.requests import ExportRequest, RenderRequest

    step = step or (lambda label: None)
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(app.store.artifact_path(asset_id, version, "scene.adsl"), out / "scene.adsl")
    (out / "report.json").write_text(json.dumps(report, indent=1))

    def export_all() -> None:
        for fmt in formats:
            exported = app.export(ExportRequest.of(asset_id=asset_id, version=version, format=fmt, collision=collision))
            if fmt in BUNDLE_FORMATS:  # a folder of its own (URDF or MJCF + link meshes)
                shutil.copytree(exported.root, out / fmt, dirs_exist_ok=True)
            else:  # every file: an OBJ comes with its .mtl
                for path in exported.files:
                    shutil.copyfile(path, out / path.name)

    with ThreadPoolExecutor(max_workers=1) as pool:
        # The exports go to another worker than the render (App.start_for_one_run), so both run at once.
        exports = pool.submit(export_all) if render and formats else None
        if render:
            step(f"rendering {VIEW_COUNT} views at {size}px")
            rendered = app.render(RenderRequest.of(asset_id=asset_id, version=version, size=size, mode=mode))
            if each_view:
                (out / "views").mkdir(exist_ok=True)
                for i, path in enumerate(rendered.files):
                    shutil.copyfile(path, out / "views" / f"view_{i}.png")
            shutil.copyfile(rendered.composite, out / "views.png")
        if formats:
            step(f"exporting {', '.join(formats)}")
            if exports is None:
                export_all()
            else:
                exports.result()
