"""The interactive 3D viewer: a three.js page for aDSL scenes.

One page, three ways in:

* ``adsl view ASSET_OR_FILE`` serves it on 127.0.0.1 (:mod:`.cli`);
* the MCP server's HTTP transport serves it at ``/view/{asset_id}/``
  (:func:`register` adds the routes, or mount :func:`viewer_routes`);
* MCP hosts that render MCP Apps show it inline from ``ui://adsl/viewer``
  for every tool whose definition carries :func:`ui_meta`.
"""

from __future__ import annotations

import json
from typing import Any

from .manifest import viewer_manifest
from .sources import SceneSource, StaticSource, StoreSource, ViewerError

__all__ = [
    "UI_URI",
    "UI_MIME_TYPE",
    "VIEWER_RESOURCE",
    "register",
    "ui_meta",
    "viewer_manifest",
    "viewer_routes",
    "viewer_resource_uri",
    "SceneSource",
    "StaticSource",
    "StoreSource",
    "ViewerError",
]

UI_URI = "ui://adsl/viewer"
UI_MIME_TYPE = "text/html;profile=mcp-app"
VIEWER_RESOURCE = "adsl://assets/{asset_id}/v/{version}/viewer.json"


def ui_meta() -> dict[str, Any]:
    """Tool ``meta`` that links a tool's results to the viewer App.

    Use as ``@mcp.tool(meta=ui_meta())``; the tool's ``structuredContent``
    must carry ``asset_id`` and ``version`` (an ok version) for the App to
    show it. Hosts without MCP Apps ignore the key.
    """
    return {"ui": {"resourceUri": UI_URI}}


def viewer_resource_uri(asset_id: str, version: int) -> str:
    return VIEWER_RESOURCE.format(asset_id=asset_id, version=int(version))


def viewer_routes(app, prefix: str = "/view", *, security=None):
    """Starlette routes for ``/view/{asset_id}/`` (see :mod:`.server`);
    ``security`` returns the Host/Origin allowlist each request must pass."""
    from .server import viewer_routes as routes

    return routes(app, prefix, security=security)


def register(mcp, app) -> None:
    """Add the viewer to an ``MCPServer``: the ``ui://adsl/viewer`` App, the
    per-version manifest resource it reads, and the ``/view`` HTTP routes
    (served by the streamable-HTTP transport only, behind the Host/Origin
    allowlist of its ``/mcp`` endpoint)."""
    from mcp.server.mcpserver.exceptions import ResourceError, ResourceNotFoundError

    from .app_html import app_html
    from .server import mcp_security

    store = getattr(app, "store", None)
    if store is None:
        raise TypeError(f"adsl_mcp.viewer.register needs the server App with a .store, got {type(app).__name__}")

    @mcp.resource(
        UI_URI,
        name="viewer",
        title="aDSL 3D viewer",
        description="Interactive viewer for an asset version: orbit, part tree, one slider per joint.",
        mime_type=UI_MIME_TYPE,
        meta={"ui": {"prefersBorder": True}},
    )
    def viewer_app() -> str:
        return app_html()

    @mcp.resource(
        VIEWER_RESOURCE,
        name="asset_viewer_manifest",
        title="Viewer manifest of an asset version",
        description="Meshes (base64 float32/uint32, link frames), links and joints of one version, as the viewer draws them.",
        mime_type="application/json",
    )
    def viewer_manifest_resource(asset_id: str, version: str) -> str:
        try:
            n = int(version)
        except ValueError:
            raise ResourceError(f"version must be an integer, got {version!r}") from None
        try:
            return json.dumps(StoreSource(app, asset_id).manifest(n), separators=(",", ":"))
        except ViewerError as exc:
            raise ResourceNotFoundError(str(exc)) from None

    for route in viewer_routes(app, security=mcp_security(mcp)):
        mcp.custom_route(route.path, methods=["GET"], include_in_schema=False)(route.endpoint)
