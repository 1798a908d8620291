"""The export_asset tool: GLB / OBJ / STL / PLY / URDF / MJCF / USD files as resource links."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

from mcp.server.mcpserver import Context, MCPServer
from mcp.types import CallToolResult, ResourceLink
from pydantic import Field

from adsl.choices import CollisionMode, ExportFormat
from adsl_mcp.app import MIME, App
from adsl_mcp.errors import tool_errors
from adsl_mcp.models import ExportFile, ExportResult
from adsl_mcp.requests import ExportRequest
from adsl_mcp.tools._common import CACHES, Steps, in_thread, respond, session_of, version_uri
from adsl_mcp.tools.programs import AssetId
from adsl_mcp.tools.views import Version


def export_uri(asset_id: str, version: int, fmt: str, rel: str, collision: str = "auto") -> str:
    """Resource URI of one exported file.

    Every URDF file keeps its path relative to ``robot.urdf`` (``meshes/...``,
    ``robot.joint_states.json``), so a client resolving the URDF's mesh
    filenames against its URI finds them, and the sidecar sits beside it.
    An MJCF bundle has the same mesh files as the URDF, so it shares their
    URIs; bundles with another ``collision`` mode live under ``collision/<mode>/``.
    The USD stage (``robot.usdc``, binary crate) holds its meshes inline and has the same sidecar.
    """
    if fmt in SIM_FORMATS:
        return version_uri(asset_id, version, rel if collision == "auto" else f"collision/{collision}/{rel}")
    if fmt == "glb":
        return version_uri(asset_id, version, "scene.glb")
    return version_uri(asset_id, version, f"exports/{rel}")


SIM_FORMATS = ("urdf", "mjcf", "usd")  # robot bundles: a main file, a sidecar JSON, (urdf/mjcf) mesh files


def register(mcp: MCPServer, app: App) -> None:
    @mcp.tool(title="Export an asset", annotations=CACHES)
    async def export_asset(
        asset_id: AssetId,
        format: Annotated[
            ExportFormat,
            Field(
                description=(
                    "glb: one binary glTF with colours and the part hierarchy; obj/stl/ply: a single mesh; "
                    "urdf: robot.urdf plus meshes, with joints, limits and inertials; mjcf: robot.xml for MuJoCo, "
                    "the same bodies, joint damping and friction, a position servo per joint capped at its effort, no "
                    "contacts between a body and its parent, the root fixed (free when it stands on wheels); for passive "
                    "joints delete its <actuator> block and the keyframe's ctrl (the servo gains live there only); "
                    "usd: robot.usdc (binary) for Isaac Sim / Omniverse (UsdPhysics + PhysX joint attributes), the MJCF's "
                    "bodies, masses, collision pieces, friction, servos and damping as drives, meshes inline."
                )
            ),
        ],
        ctx: Context,
        version: Version = None,
        collision: Annotated[
            CollisionMode,
            Field(
                description=(
                    "urdf/mjcf/usd collision shapes: auto = exact boxes/cylinders/spheres, else convex pieces (things "
                    "can go into drawers); convex = convex meshes only; mesh = one mesh per link (simulators "
                    "collide with its hull)."
                )
            ),
        ] = "auto",
    ) -> Annotated[CallToolResult, ExportResult]:
        """Export a stored version; returns resource links to the files (read them with
        resources/read). Exports are written once per version and then reused."""
        with tool_errors("export_asset"):
            steps = Steps(ctx, 1)
            await steps(0, f"exporting {format}")
            rec = await in_thread(app.ok_version, asset_id, version)
            request = ExportRequest.of(
                asset_id=asset_id,
                version=rec.version,
                format=format,
                collision=collision,
                session=session_of(ctx, app.principal),
            )
            out = await in_thread(app.export, request)
            files = []
            hulls: dict[str, int] = {}
            hull_bytes = 0
            for path in out.files:
                rel = path.relative_to(out.root).as_posix()
                kind = mesh_file_kind(rel) if format in SIM_FORMATS else None
                if kind is not None:  # counted, not listed: a vase has hundreds; the main file names them
                    hulls[kind] = hulls.get(kind, 0) + 1
                    hull_bytes += path.stat().st_size
                    continue
                files.append(
                    ExportFile(
                        name=rel,
                        uri=export_uri(asset_id, rec.version, format, rel, collision),
                        mime_type=MIME.get(path.suffix.lower(), "application/octet-stream"),
                        bytes=path.stat().st_size,
                    )
                )
            model = ExportResult(asset_id=asset_id, version=rec.version, format=format, files=files)
            if format in SIM_FORMATS:
                side = _sidecar(out.files)
                model.collision, model.mass_kg = side.get("collision"), side.get("mass_kg")
                model.mesh_files, model.mesh_bytes = hulls, hull_bytes
            links = [
                ResourceLink(type="resource_link", name=f.name, uri=f.uri, mime_type=f.mime_type, size=f.bytes)
                for f in files
            ]
            # One base URI instead of a URI per file: each file's URI is the base plus its name.
            base = files[0].uri[: -len(files[0].name)] if files and files[0].uri.endswith(files[0].name) else None
            shown = (
                f"{f.name} ({f.bytes} bytes)"
                if base and f.uri == base + f.name
                else f"{f.name} ({f.bytes} bytes) -> {f.uri}"
                for f in files[:12]
            )
            where = f" under {base}" if base else ""
            text = f"{asset_id} v{rec.version} exported as {format}{where}: " + ", ".join(shown)
            if len(files) > 12:
                text += f", ... {len(files) - 12} more"
            if format in SIM_FORMATS:
                if hulls:
                    counts = ", ".join(f"{n} {k}" for k, n in hulls.items())
                    text += (
                        f"\nmesh files ({counts}; {hull_bytes} bytes) are not listed: the main file "
                        "names each, relative to its URI"
                    )
                text += "\n" + sim_summary(side) + "\n" + urdf_names(out.files, format)
            return respond(model, text, links)


def mesh_file_kind(rel: str) -> str | None:
    """A bundle's mesh file: ``"visual"`` (OBJ/MTL), ``"convex"`` (a collision hull STL) or
    ``"mesh"`` (a whole-link collision STL); None for the main file and the sidecar."""
    if not rel.startswith("meshes/"):
        return None
    if rel.endswith((".obj", ".mtl")):
        return "visual"
    return "convex" if "_hull_" in rel.rsplit("/", 1)[-1] else "mesh"


def _sidecar(files: list[Path]) -> dict:
    sidecar = next((p for p in files if p.name.endswith(".joint_states.json")), None)
    return json.loads(sidecar.read_text("utf-8")) if sidecar is not None else {}


def sim_summary(side: dict) -> str:
    """Collision geoms by kind, the total mass and (once) the parts weighed at the default density."""
    counts = ", ".join(f"{n} {kind}" for kind, n in side.get("collision", {}).items()) or "unknown"
    text = f"collision geoms: {counts}; total mass {side.get('mass_kg', 0):.3g} kg"
    late = side.get("collision_incomplete", [])
    if late:
        names = ", ".join(late[:3]) + (f" and {len(late) - 3} more" if len(late) > 3 else "")
        text += (
            f"; WARNING: the convex decomposition of {len(late)} part(s) timed out, so each collides as "
            f"one convex hull (its openings closed): {names}; export again (finished pieces are cached)"
        )
    unset = side.get("default_density_parts", [])
    if unset:
        names = ", ".join(unset[:3]) + (f" and {len(unset) - 3} more" if len(unset) > 3 else "")
        text += (
            f"; {len(unset)} parts weigh the default 1000 kg/m^3 (no material or density): {names}; "
            "give them material= or set_density"
        )
    return text


def urdf_names(files: list[Path], fmt: str = "urdf") -> str:
    """How the DSL's link and joint names became URDF names, from the export's sidecar JSON
    (MJCF bodies and USD prims take the same names).

    URDF names allow no '/', and the root link takes the asset's name, so an
    agent needs this map to find its joints in robot.urdf.
    """
    from adsl.scene import ROOT_LINK

    sidecar = next((p for p in files if p.name.endswith(".joint_states.json")), None)
    if sidecar is None:
        return "names: no joint-states sidecar was written, so the name map is unknown"
    data = json.loads(sidecar.read_text("utf-8"))
    links = data.get("links", {})  # DSL link -> URDF link (fixed joints merge links)
    joints = {dsl: urdf for urdf, dsl in data.get("dsl_joint_names", {}).items()}
    lines = []
    for kind, table in (("links", links), ("joints", joints)):
        notes = {ROOT_LINK: " (the root link, named after the asset)"} if kind == "links" else {}
        renamed = [f"{dsl} -> {urdf}{notes.get(dsl, '')}" for dsl, urdf in table.items() if dsl != urdf]
        if renamed:
            lines.append(f"  {kind}: " + ", ".join(renamed[:20]) + (", ..." if len(renamed) > 20 else ""))
    if len(set(links.values())) < len(links):
        lines.append("  links joined by a fixed joint are merged into one URDF link")
    kind = {"mjcf": "MJCF", "usd": "USD prim"}.get(fmt, "URDF")
    head = f"{kind} names (DSL -> {kind}; full map in {sidecar.name}: links, dsl_joint_names):"
    if not lines:
        return f"{head} every link and joint keeps its DSL name"
    return "\n".join([head, *lines, "  other names are unchanged"])
