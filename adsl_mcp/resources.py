"""MCP resources: the docs, the example programs and every stored artifact.

Per-version artifacts are produced on first read (render, export) and then
served from the store, so a host can fetch ``scene.glb`` or a view PNG
without calling a tool first.
"""

from __future__ import annotations

import json

import anyio
from mcp.server.mcpserver import MCPServer
from mcp.server.mcpserver.exceptions import ResourceNotFoundError

from adsl.choices import VIEW_COUNT, VIEW_SIZE
from adsl_mcp import docs
from adsl_mcp.app import MIME, App
from adsl_mcp.errors import resource_errors
from adsl_mcp.tools._common import version_uri

V = "adsl://assets/{asset_id}/v/{n}"
TEXT_EXPORTS = ("obj", "mtl")  # exported files that are text (served as text resources)


def _version(n: str) -> int:
    try:
        value = int(n)
    except ValueError:
        raise ResourceNotFoundError(f"version {n!r} is not a number; use adsl://assets/<id>/v/<n>/...") from None
    if value < 1:
        raise ResourceNotFoundError(f"version {value} does not exist; versions start at 1")
    return value


def register(mcp: MCPServer, app: App) -> None:
    @mcp.resource(docs.REFERENCE_URI, name="dsl_reference", title="aDSL language reference", mime_type="text/markdown")
    def dsl_reference() -> str:
        """The aDSL reference: primitives, booleans, transforms, layout, joints."""
        with resource_errors(docs.REFERENCE_URI):
            return docs.reference()

    @mcp.resource(
        docs.SHAPES_URI, name="dsl_shapes", title="aDSL profiles and profile solids", mime_type="text/markdown"
    )
    def dsl_shapes() -> str:
        """Profiles (Polygon, Circle, Rectangle), extrude, revolve, loft, sweep, hull and wall=, with examples."""
        with resource_errors(docs.SHAPES_URI):
            return docs.shapes()

    @mcp.resource(docs.EXAMPLE_URI, name="dsl_example", title="aDSL worked example", mime_type="text/markdown")
    def dsl_example() -> str:
        """A worked example: from a request to a checked program."""
        with resource_errors(docs.EXAMPLE_URI):
            return docs.example()

    for example_name in docs.example_names():
        _register_example(mcp, example_name)

    names = ", ".join(docs.example_names()) or "none installed"

    @mcp.resource(
        "adsl://examples/{name}",
        name="example",
        title="Example program",
        mime_type="text/x-python",
        description=f"An example aDSL program by name, one of: {names}.",
    )
    def example(name: str) -> str:
        try:
            return docs.example_source(name)
        except KeyError as exc:
            raise ResourceNotFoundError(str(exc.args[0])) from None

    @mcp.resource("adsl://assets", name="assets", title="Stored assets", mime_type="application/json")
    def assets() -> str:
        """The 100 most recently updated assets (list_assets pages through all of them)."""
        with resource_errors("adsl://assets"):
            rows, total = app.store.list_assets(limit=100)
            return json.dumps(
                {"total": total, "assets": [dict(a.to_dict(), uri=f"adsl://assets/{a.asset_id}") for a in rows]},
                indent=1,
            )

    @mcp.resource("adsl://assets/{asset_id}", name="asset", title="Asset summary", mime_type="application/json")
    def asset(asset_id: str) -> str:
        """The asset's latest version, its history and the URIs of its artifacts."""
        with resource_errors(f"adsl://assets/{asset_id}"):
            rec = app.store.get_asset(asset_id)
            history = [v.to_dict() for v in app.store.versions(asset_id)]
            latest = history[-1]
            uris = {"program": version_uri(asset_id, rec.latest, "program.py")}
            if latest["status"] == "ok":
                uris |= {
                    k: version_uri(asset_id, rec.latest, rel)
                    for k, rel in (
                        ("report", "report.json"),
                        ("scene_glb", "scene.glb"),
                        ("robot_urdf", "robot.urdf"),
                        ("view_0", "views/0.png"),
                    )
                }
            return json.dumps({"asset": rec.to_dict(), "latest": latest, "uris": uris, "versions": history}, indent=1)

    @mcp.resource(f"{V}/program.py", name="program", title="Program of a version", mime_type="text/x-python")
    def program(asset_id: str, n: str) -> str:
        with resource_errors(f"{asset_id} v{n} program.py"):
            return app.store.read_program(asset_id, _version(n))

    @mcp.resource(f"{V}/report.json", name="report", title="Default-check report", mime_type="application/json")
    def report(asset_id: str, n: str) -> str:
        with resource_errors(f"{asset_id} v{n} report.json"):
            return json.dumps(app.report(asset_id, _version(n)), indent=1)

    @mcp.resource(f"{V}/scene.glb", name="scene_glb", title="Binary glTF of a version", mime_type="model/gltf-binary")
    def scene_glb(asset_id: str, n: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} scene.glb"):
            return app.export(asset_id, "glb", _version(n)).files[0].read_bytes()

    @mcp.resource(f"{V}/robot.urdf", name="robot_urdf", title="URDF of a version", mime_type="application/xml")
    def robot_urdf(asset_id: str, n: str) -> str:
        with resource_errors(f"{asset_id} v{n} robot.urdf"):
            return app.export(asset_id, "urdf", _version(n)).files[0].read_text("utf-8")

    @mcp.resource(f"{V}/robot.xml", name="robot_mjcf", title="MJCF (MuJoCo) of a version", mime_type="application/xml")
    def robot_mjcf(asset_id: str, n: str) -> str:
        with resource_errors(f"{asset_id} v{n} robot.xml"):
            return app.export(asset_id, "mjcf", _version(n)).files[0].read_text("utf-8")

    @mcp.resource(
        f"{V}/robot.usdc",
        name="robot_usd",
        title="USD stage (binary crate; Isaac Sim, Omniverse) of a version",
        mime_type=MIME[".usdc"],
    )
    def robot_usd(asset_id: str, n: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} robot.usdc"):
            return app.export(asset_id, "usd", _version(n)).files[0].read_bytes()

    _register_typed_exports(mcp, app)  # before the catch-all templates below, which would match them too

    @mcp.resource(
        f"{V}/collision/{{mode}}/{{file}}",
        name="sim_bundle_file",
        title="URDF/MJCF with another collision mode",
        mime_type="application/octet-stream",
    )
    def sim_bundle_file(asset_id: str, n: str, mode: str, file: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} collision/{mode}/{file}"):
            return _urdf_member(app, asset_id, _version(n), file, mode)

    @mcp.resource(
        f"{V}/collision/{{mode}}/meshes/{{folder}}/{{file}}",
        name="sim_bundle_mesh",
        title="URDF/MJCF mesh with another collision mode",
        mime_type="application/octet-stream",
    )
    def sim_bundle_mesh(asset_id: str, n: str, mode: str, folder: str, file: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} collision/{mode}/meshes/{folder}/{file}"):
            return _urdf_member(app, asset_id, _version(n), f"meshes/{folder}/{file}", mode)

    @mcp.resource(
        f"{V}/robot.joint_states.json",
        name="urdf_joint_states",
        title="Joint states beside robot.urdf",
        mime_type="application/json",
    )
    def urdf_joint_states(asset_id: str, n: str) -> str:
        """Initial joint values and the DSL -> URDF link and joint name maps of the URDF export."""
        with resource_errors(f"{asset_id} v{n} robot.joint_states.json"):
            return _urdf_member(app, asset_id, _version(n), "robot.joint_states.json").decode("utf-8")

    @mcp.resource(
        f"{V}/meshes/{{file}}", name="urdf_mesh", title="URDF link mesh", mime_type="application/octet-stream"
    )
    def urdf_mesh(asset_id: str, n: str, file: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} meshes/{file}"):
            return _urdf_member(app, asset_id, _version(n), f"meshes/{file}")

    @mcp.resource(
        f"{V}/meshes/{{folder}}/{{file}}",
        name="urdf_link_mesh",
        title="URDF link mesh",
        mime_type="application/octet-stream",
    )
    def urdf_link_mesh(asset_id: str, n: str, folder: str, file: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} meshes/{folder}/{file}"):
            return _urdf_member(app, asset_id, _version(n), f"meshes/{folder}/{file}")

    @mcp.resource(
        f"{V}/exports/{{file}}", name="export_file", title="Exported mesh", mime_type="application/octet-stream"
    )
    def export_file(asset_id: str, n: str, file: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} exports/{file}"):
            stem, _, ext = file.rpartition(".")
            if stem != "scene" or ext not in ("obj", "mtl", "stl", "ply", "glb"):
                raise ResourceNotFoundError(
                    f"exports/{file}: expected scene.obj, scene.mtl, scene.stl, scene.ply or scene.glb"
                )
            # scene.mtl is the material library written with scene.obj
            files = app.export(asset_id, "obj" if ext == "mtl" else ext, _version(n)).files
            return next(f for f in files if f.suffix == f".{ext}").read_bytes()

    @mcp.resource(
        f"{V}/views/{{i}}.png", name="view", title=f"Standard view ({VIEW_SIZE} px, shaded)", mime_type="image/png"
    )
    def view(asset_id: str, n: str, i: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} views/{i}.png"):
            out = app.render(asset_id, _version(n), composite=False)
            return _pick(out.files, i).read_bytes()

    @mcp.resource(
        f"{V}/views/{{key}}/{{i}}.png", name="custom_view", title="View from a render_views call", mime_type="image/png"
    )
    def custom_view(asset_id: str, n: str, key: str, i: str) -> bytes:
        with resource_errors(f"{asset_id} v{n} views/{key}/{i}.png"):
            app.ok_version(asset_id, _version(n))
            path = app.store.artifact_path(asset_id, _version(n), f"views/{key}/{i}.png")
            if not path.exists():
                raise ResourceNotFoundError(f"no rendered view views/{key}/{i}.png; call render_views first")
            return path.read_bytes()


def _register_typed_exports(mcp: MCPServer, app: App) -> None:
    """Each exported file under its own media type (OBJ, MTL, URDF, MJCF and JSON as text, so
    hosts can show them): the mesh exports, the robot bundles' link meshes, and the bundles
    written with another collision mode."""
    for ext in ("obj", "mtl", "stl", "ply", "glb"):
        export_file, link_mesh, other_mesh = _readers(app, ext)
        mime = MIME[f".{ext}"]
        mcp.resource(f"{V}/exports/scene.{ext}", name=f"export_{ext}", title=f"Exported scene.{ext}", mime_type=mime)(
            export_file
        )
        if ext in ("obj", "mtl", "stl"):
            mcp.resource(
                f"{V}/meshes/{{folder}}/{{stem}}.{ext}",
                name=f"urdf_mesh_{ext}",
                title=f"URDF/MJCF link mesh (.{ext})",
                mime_type=mime,
            )(link_mesh)
            mcp.resource(
                f"{V}/collision/{{mode}}/meshes/{{folder}}/{{stem}}.{ext}",
                name=f"sim_bundle_mesh_{ext}",
                title=f"URDF/MJCF link mesh (.{ext}) with another collision mode",
                mime_type=mime,
            )(other_mesh)
    for name in ("robot.urdf", "robot.xml", "robot.usdc", "robot.joint_states.json"):
        mcp.resource(
            f"{V}/collision/{{mode}}/{name}",
            name=f"sim_bundle_{name.replace('.', '_')}",
            title=f"{name} with another collision mode",
            mime_type=MIME[name[name.rindex(".") :]],
        )(_bundle_file(app, name))


def _readers(app: App, ext: str):
    """Resource functions for ``exports/scene.<ext>``, ``meshes/<folder>/<stem>.<ext>`` and
    ``collision/<mode>/meshes/<folder>/<stem>.<ext>``."""
    text = ext in TEXT_EXPORTS

    def export_file(asset_id: str, n: str) -> str | bytes:
        with resource_errors(f"{asset_id} v{n} exports/scene.{ext}"):
            files = app.export(asset_id, "obj" if ext == "mtl" else ext, _version(n)).files  # .mtl comes with .obj
            path = next(f for f in files if f.suffix == f".{ext}")
            return path.read_text("utf-8") if text else path.read_bytes()

    def link_mesh(asset_id: str, n: str, folder: str, stem: str) -> str | bytes:
        rel = f"meshes/{folder}/{stem}.{ext}"
        with resource_errors(f"{asset_id} v{n} {rel}"):
            data = _urdf_member(app, asset_id, _version(n), rel)
            return data.decode("utf-8") if text else data

    def other_mesh(asset_id: str, n: str, mode: str, folder: str, stem: str) -> str | bytes:
        rel = f"meshes/{folder}/{stem}.{ext}"
        with resource_errors(f"{asset_id} v{n} collision/{mode}/{rel}"):
            data = _urdf_member(app, asset_id, _version(n), rel, mode)
            return data.decode("utf-8") if text else data

    return export_file, link_mesh, other_mesh


def _bundle_file(app: App, name: str):
    binary = name.endswith(".usdc")  # the USD crate; the rest of a bundle's top level is text

    def bundle_file(asset_id: str, n: str, mode: str) -> str | bytes:
        with resource_errors(f"{asset_id} v{n} collision/{mode}/{name}"):
            data = _urdf_member(app, asset_id, _version(n), name, mode)
            return data if binary else data.decode("utf-8")

    return bundle_file


def register_completions(mcp: MCPServer, app: App) -> None:
    """Argument completion for the resource templates: asset ids, versions, views, examples."""
    from mcp.types import Completion, ResourceTemplateReference

    @mcp.completion()
    async def complete(ref, argument, context) -> Completion | None:
        if not isinstance(ref, ResourceTemplateReference):
            return None
        known = dict(getattr(context, "arguments", None) or {})
        values = await anyio.to_thread.run_sync(lambda: _candidates(app, ref.uri, argument.name, known))
        matches = [v for v in values if v.startswith(argument.value or "")]
        return Completion(values=matches[:100], total=len(matches), has_more=len(matches) > 100)


def _candidates(app: App, template: str, name: str, known: dict[str, str]) -> list[str]:
    if name == "asset_id":
        return [a.asset_id for a in app.store.list_assets(limit=500)[0]]
    if name == "name" and template.startswith("adsl://examples/"):
        return docs.example_names()
    asset_id = known.get("asset_id")
    if name == "n" and asset_id:
        try:
            return [str(v.version) for v in reversed(app.store.versions(asset_id))]
        except KeyError:
            return []
    if name == "i":
        return [str(i) for i in range(VIEW_COUNT)]
    return []


def _register_example(mcp: MCPServer, name: str) -> None:
    @mcp.resource(
        f"adsl://examples/{name}", name=f"example_{name}", title=f"Example: {name}", mime_type="text/x-python"
    )
    def example_program() -> str:
        return docs.example_source(name)


def _pick(files, i: str):
    try:
        return files[int(i)]
    except (ValueError, IndexError):
        raise ResourceNotFoundError(f"view {i!r} does not exist; standard views are 0..{len(files) - 1}") from None


def _urdf_member(app: App, asset_id: str, version: int, rel: str, collision: str = "auto") -> bytes:
    """A file of the URDF bundle, or of the MJCF or USD bundle for what only that one writes (its main
    file, a link's per-colour visual meshes): they share one base URI, so every file either names resolves there."""
    fmt = {"robot.xml": "mjcf", "robot.usdc": "usd"}.get(rel, "urdf")
    out = app.export(asset_id, fmt, version, collision)
    found = _member(out, rel)
    if found is None and rel.startswith("meshes/"):
        found = _member(out := app.export(asset_id, "mjcf", version, collision), rel)
    if found is not None:
        return found.read_bytes()
    names = [p.relative_to(out.root).as_posix() for p in out.files]
    raise ResourceNotFoundError(f"the {out.format.upper()} export has no file {rel!r}; it has {names}")


def _member(out, rel: str):
    return next((p for p in out.files if p.relative_to(out.root).as_posix() == rel), None)
