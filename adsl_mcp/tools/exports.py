"""The export_asset tool: GLB / OBJ / STL / PLY / URDF files as resource links."""

from __future__ import annotations

from typing import Annotated, Literal

from mcp.server.mcpserver import Context, MCPServer
from mcp.types import CallToolResult, ResourceLink
from pydantic import Field

from adsl_mcp.app import MIME, App
from adsl_mcp.errors import tool_errors
from adsl_mcp.models import ExportFile, ExportResult
from adsl_mcp.tools._common import CACHES, Steps, in_thread, respond, version_uri
from adsl_mcp.tools.programs import AssetId
from adsl_mcp.tools.views import Version


def export_uri(asset_id: str, version: int, fmt: str, rel: str) -> str:
    """Resource URI of one exported file.

    URDF meshes keep their path relative to ``robot.urdf`` (``meshes/...``), so a
    client resolving the URDF's mesh filenames against its URI finds them.
    """
    if fmt == "urdf":
        if rel == "robot.urdf" or rel.startswith("meshes/"):
            return version_uri(asset_id, version, rel)
        return version_uri(asset_id, version, f"urdf/{rel}")
    if fmt == "glb":
        return version_uri(asset_id, version, "scene.glb")
    return version_uri(asset_id, version, f"exports/{rel}")


def register(mcp: MCPServer, app: App) -> None:
    @mcp.tool(title="Export an asset", annotations=CACHES)
    async def export_asset(
        asset_id: AssetId,
        format: Annotated[Literal["glb", "obj", "stl", "ply", "urdf"], Field(description=(
            "glb: one binary glTF with colours and the part hierarchy; obj/stl/ply: a single mesh; "
            "urdf: robot.urdf plus one mesh per link, with joints, limits and inertials."))],
        ctx: Context,
        version: Version = None,
    ) -> Annotated[CallToolResult, ExportResult]:
        """Export a stored version; returns resource links to the files (read them with
        resources/read). Exports are written once per version and then reused."""
        with tool_errors("export_asset"):
            steps = Steps(ctx, 1)
            await steps(0, f"exporting {format}")
            rec = await in_thread(app.ok_version, asset_id, version)
            out = await in_thread(app.export, asset_id, format, rec.version)
            files = []
            for path in out.files:
                rel = path.relative_to(out.root).as_posix()
                files.append(ExportFile(name=rel, uri=export_uri(asset_id, rec.version, format, rel),
                                        mime_type=MIME.get(path.suffix.lower(), "application/octet-stream"),
                                        bytes=path.stat().st_size))
            model = ExportResult(asset_id=asset_id, version=rec.version, format=format, files=files)
            links = [ResourceLink(type="resource_link", name=f.name, uri=f.uri, mime_type=f.mime_type, size=f.bytes)
                     for f in files]
            text = f"{asset_id} v{rec.version} exported as {format}: " + ", ".join(
                f"{f.name} ({f.bytes} bytes) -> {f.uri}" for f in files[:12])
            if len(files) > 12:
                text += f", ... {len(files) - 12} more"
            return respond(model, text, links)
