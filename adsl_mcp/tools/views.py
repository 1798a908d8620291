"""The render_views tool: multi-view images of a stored version."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from mcp.server.mcpserver import Context, MCPServer
from mcp.types import CallToolResult
from pydantic import Field

from adsl.choices import VIEW_COUNT, VIEW_ELEVATION, RenderMode
from adsl_mcp.app import App
from adsl_mcp.errors import tool_errors
from adsl_mcp.image_budget import fit_images
from adsl_mcp.models import Frame, RenderResult
from adsl_mcp.requests import RenderRequest, ViewCount, ViewElevation, ViewSize
from adsl_mcp.summaries import fmt_vec
from adsl_mcp.tools._common import CACHES, Steps, in_thread, respond, session_of, version_uri
from adsl_mcp.tools.programs import AssetId

Version = Annotated[int | None, Field(ge=1, description="Version number; omit for the latest.")]
# A render the agent asks for is a closer look than the standard views a run shows (VIEW_SIZE).
CLOSER_LOOK_SIZE = 1024


def legend_note(parts: int, composite: bool) -> str:
    """Where a parts-mode image says which colour is which part."""
    from adsl.render.legend import MAX_KEYED

    keyed = min(parts, MAX_KEYED)
    where = "on the right" if composite else "in the last image"
    listed = "" if keyed == parts else f" (the first {keyed}; the structured legend has all {parts})"
    return f"legend: numbers on the parts in the image, named in the key {where}{listed}"


def _frame(app: App, asset_id: str, version: int, selector: str, pose: dict[str, float]) -> Frame:
    """The parts ``selector`` framed (at the rendered pose) and their box."""
    from adsl.render.selection import match_parts

    scene = app.scene(asset_id, version)
    scene = scene.posed(pose) if pose else scene
    chosen = set(match_parts(scene, selector, argument="frame"))
    parts = [p for p in scene.parts if p.path in chosen]
    lo = np.min([p.bounds[0] for p in parts], axis=0)
    hi = np.max([p.bounds[1] for p in parts], axis=0)
    return Frame(
        selector=selector, parts=len(parts), min=[round(float(x), 4) for x in lo], max=[round(float(x), 4) for x in hi]
    )


def _keyed_pngs(files, legend) -> list[bytes]:
    import numpy as np
    from PIL import Image

    from adsl.render.grid import to_png
    from adsl.render.legend import keyed_views

    views = [np.asarray(Image.open(p).convert("RGB")) for p in files]
    return [to_png(image) for image in keyed_views(views, legend)]


def register(mcp: MCPServer, app: App) -> None:
    @mcp.tool(title="Render views", annotations=CACHES)
    async def render_views(
        asset_id: AssetId,
        ctx: Context,
        version: Version = None,
        views: ViewCount = VIEW_COUNT,
        elevation: ViewElevation = VIEW_ELEVATION,
        size: ViewSize = CLOSER_LOOK_SIZE,
        mode: Annotated[
            RenderMode,
            Field(
                description=(
                    "shaded: lit material colours on a floor at z = 0 with shadows (a gap under a part means it "
                    "floats; anything below z = 0 is dimmed under a see-through floor); parts: one flat colour per part (legend "
                    "in the result); depth: grey by distance (near is dark)."
                )
            ),
        ] = "shaded",
        joint_values: Annotated[
            dict[str, float] | None,
            Field(
                description=(
                    "Pose to render, joint name -> value: radians for revolute joints (90 degrees = 1.571), metres "
                    "for prismatic ones; others stay at rest. A nested joint may be named by its last segment "
                    "('elbow' for 'arm/elbow') when that is unambiguous."
                )
            ),
        ] = None,
        highlight: Annotated[
            list[str] | None,
            Field(
                description=(
                    "Part paths or globs (like 'cabinet/door_*') drawn in orange, the rest ghosted (shaded mode only)."
                )
            ),
        ] = None,
        composite: Annotated[bool, Field(description="One grid image of all views instead of one image each.")] = True,
        frame: Annotated[
            str | None,
            Field(
                min_length=1,
                max_length=300,
                description=(
                    "Zoom: a part path, group or glob ('drawers/drawer_1/handle', 'lid', 'wheel_*') to fill the views "
                    "with instead of the whole asset; the rest is drawn around it, and what lies in front of it is "
                    "cut away."
                ),
            ),
        ] = None,
    ) -> Annotated[CallToolResult, RenderResult]:
        """Render a stored version from several directions (optionally posed, part-coloured, with
        parts highlighted, or zoomed onto a part with frame). Images are cached per version; view
        PNGs are also resources."""
        with tool_errors("render_views"):
            steps = Steps(ctx, 2)
            await steps(0, f"rendering {views} views at {size}px")
            rec = await in_thread(app.ok_version, asset_id, version)
            request = RenderRequest.of(
                asset_id=asset_id,
                version=rec.version,
                views=views,
                elevation=elevation,
                size=size,
                mode=mode,
                joint_values=joint_values,
                highlight=highlight,
                composite=composite,
                frame=frame,
                session=session_of(ctx, app.principal),
            )
            out = await in_thread(app.render, request)
            framed = await in_thread(_frame, app, asset_id, rec.version, frame, out.joint_values) if frame else None
            await steps(1, "encoding")
            if out.key == "std":
                uris = [version_uri(asset_id, rec.version, f"views/{i}.png") for i in range(len(out.files))]
            else:
                uris = [version_uri(asset_id, rec.version, f"views/{out.key}/{i}.png") for i in range(len(out.files))]
            model = RenderResult(
                asset_id=asset_id,
                version=rec.version,
                mode=mode,
                size=size,
                elevation=elevation,
                azimuths=out.azimuths,
                joint_values=out.joint_values,
                legend=out.legend,
                frame=framed,
                view_uris=uris,
                composite=composite,
            )
            if composite or not out.legend:
                pngs = [p.read_bytes() for p in ([out.composite] if composite else out.files)]
            else:  # parts mode, one image a view: number the parts on each, and add the key
                pngs = await in_thread(_keyed_pngs, out.files, out.legend)
            fitted = await in_thread(fit_images, pngs)
            pose = f", pose {out.joint_values}" if out.joint_values else ""  # by full joint name
            count = len(out.files)
            grid = " (one grid, left to right, top to bottom)" if composite and count > 1 else ""
            text = (
                f"{asset_id} v{rec.version}: {count} view{'s' if count != 1 else ''} in {mode} mode "
                f"at elevation {elevation:g} deg, azimuth{'s' if count != 1 else ''} "
                f"{', '.join(f'{a:g}' for a in out.azimuths)}{pose}{grid}"
            )
            if framed is not None:
                text += (
                    f"\nframed on {framed.selector!r} ({framed.parts} part{'s' if framed.parts != 1 else ''}, "
                    f"box min {fmt_vec(framed.min)} max {fmt_vec(framed.max)}, size "
                    f"{fmt_vec(np.subtract(framed.max, framed.min))}); the rest of the asset is cut off at "
                    "the image edges, and what lies in front of it is cut away"
                )
            if out.legend:
                text += "\n" + legend_note(len(out.legend), composite)
            if fitted.note:
                text += "\n" + fitted.note
            return respond(model, text, fitted.contents)
