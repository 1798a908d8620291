"""HTTP routes of the viewer page, and a small local server for ``adsl view``.

Routes (``prefix`` defaults to ``/view``)::

    {prefix}/{asset_id}/                the page
    {prefix}/{asset_id}/manifest.json   the viewer manifest (?version=N)
    {prefix}/{asset_id}/asset.glb       the asset as binary glTF (?version=N)
    {prefix}/{asset_id}/versions.json   the version history (what a page that follows the latest polls)
    {prefix}/_static/...                viewer.js, CSS and the vendored three.js

The same route list serves the stand-alone ``adsl view`` server and is added
to the MCP server's streamable-HTTP app by :func:`adsl_mcp.viewer.register`.
Both guard every route with the MCP SDK's own Host/Origin check (421 for a
foreign Host, 403 for a foreign Origin), so a web page cannot reach the viewer
by DNS rebinding; on the MCP server the check uses the allowlist ``/mcp`` uses.
"""

from __future__ import annotations

import json
import socket
import threading
import webbrowser
from collections.abc import Awaitable, Callable
from pathlib import Path

from mcp.server.transport_security import TransportSecurityMiddleware, TransportSecuritySettings
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, PlainTextResponse, RedirectResponse, Response
from starlette.routing import Route

from .sources import SceneSource, StaticSource, StoreSource, ViewerError

__all__ = [
    "STATIC_DIR",
    "LOOPBACK",
    "loopback_security",
    "mcp_security",
    "viewer_routes",
    "routes_for",
    "viewer_app",
    "page_html",
    "serve",
]

STATIC_DIR = Path(__file__).parent / "static"
LOOPBACK = ("127.0.0.1", "localhost", "::1")
Lookup = Callable[[str], SceneSource]
# Called on every request, so a server's allowlist is read once it exists;
# ``None`` means no Host/Origin check, exactly as for the SDK's transports.
Security = Callable[[], "TransportSecuritySettings | None"]
Endpoint = Callable[[Request], Awaitable[Response]]


def loopback_security() -> TransportSecuritySettings:
    """Loopback Host names on any port, and pages served from them: what the
    SDK allows on ``/mcp`` when bound to a loopback address."""
    hosts = ["127.0.0.1:*", "localhost:*", "[::1]:*"]
    return TransportSecuritySettings(
        enable_dns_rebinding_protection=True, allowed_hosts=hosts, allowed_origins=[f"http://{h}" for h in hosts]
    )


def _guarded(endpoint: Endpoint, security: Security | None) -> Endpoint:
    """``endpoint`` behind the SDK's DNS-rebinding check, with the settings
    ``security()`` returns at request time (no ``security``: unchanged)."""
    if security is None:
        return endpoint

    async def checked(request: Request) -> Response:
        refused = await TransportSecurityMiddleware(security()).validate_request(request)
        return refused if refused is not None else await endpoint(request)

    return checked


def page_html(
    *, static: str, asset_id: str, version: int | None = None, glb: bool = False, follow: bool = False
) -> str:
    """The viewer page with its static base URL and data URLs filled in; with
    ``glb`` the page loads ``asset.glb`` itself instead of the manifest; with
    ``follow`` it polls ``versions.json`` and shows each new version."""
    config = {"asset_id": asset_id, "manifest": "manifest.json", "download": "asset.glb", "version": version}
    if glb:
        config["glb"] = "asset.glb"
    if follow:
        config["versions"] = "versions.json"
    config = json.dumps(config).replace("<", "\\u003c")
    template = (STATIC_DIR / "index.html").read_text("utf-8")
    return template.replace("{{static}}", static).replace("{{config}}", config)


def _version_param(request: Request) -> int | None:
    raw = request.query_params.get("version")
    if raw in (None, "", "latest"):
        return None
    try:
        value = int(raw)
    except ValueError:
        raise ViewerError(f"version must be a positive integer or 'latest', got {raw!r}") from None
    if value < 1:
        raise ViewerError(f"version must be a positive integer or 'latest', got {raw!r}")
    return value


def routes_for(lookup: Lookup, prefix: str = "/view", *, security: Security | None = None) -> list[Route]:
    """Starlette routes serving the viewer for any asset ``lookup`` resolves;
    with ``security`` each request first passes the Host/Origin check."""
    prefix = prefix.rstrip("/")
    static_root = STATIC_DIR.resolve()

    async def static(request: Request) -> Response:
        rel = request.path_params["path"]
        path = (static_root / rel).resolve()
        if not path.is_file() or static_root not in path.parents:
            return PlainTextResponse(f"no viewer file {rel!r}", status_code=404)
        media = "text/javascript" if path.suffix == ".js" else None
        return FileResponse(path, media_type=media, headers={"Cache-Control": "max-age=3600"})

    async def page_redirect(request: Request) -> Response:
        return RedirectResponse(f"{prefix}/{request.path_params['asset_id']}/", status_code=307)

    async def page(request: Request) -> Response:
        try:
            source = lookup(request.path_params["asset_id"])
            version = _version_param(request)
        except ViewerError as exc:
            return PlainTextResponse(str(exc), status_code=exc.status)
        html = page_html(
            static="../_static", asset_id=source.asset_id, version=version, glb=source.is_glb, follow=source.grows
        )
        return Response(html, media_type="text/html; charset=utf-8", headers={"Cache-Control": "no-store"})

    async def manifest(request: Request) -> Response:
        try:
            source = lookup(request.path_params["asset_id"])
            body = await run_in_threadpool(source.manifest, _version_param(request))
        except ViewerError as exc:
            return PlainTextResponse(str(exc), status_code=exc.status)
        return JSONResponse(body, headers={"Cache-Control": "no-store"})

    async def glb(request: Request) -> Response:
        try:
            source = lookup(request.path_params["asset_id"])
            data = await run_in_threadpool(source.glb, _version_param(request))
        except ViewerError as exc:
            return PlainTextResponse(str(exc), status_code=exc.status)
        name = f"{source.asset_id}.glb"
        return Response(
            data,
            media_type="model/gltf-binary",
            headers={"Content-Disposition": f'attachment; filename="{name}"', "Cache-Control": "no-store"},
        )

    async def versions(request: Request) -> Response:
        try:
            source = lookup(request.path_params["asset_id"])
            history = await run_in_threadpool(source.versions)
        except ViewerError as exc:
            return PlainTextResponse(str(exc), status_code=exc.status)
        return JSONResponse({"asset_id": source.asset_id, "versions": history}, headers={"Cache-Control": "no-store"})

    endpoints = {
        f"{prefix}/_static/{{path:path}}": static,
        f"{prefix}/{{asset_id}}": page_redirect,
        f"{prefix}/{{asset_id}}/": page,
        f"{prefix}/{{asset_id}}/manifest.json": manifest,
        f"{prefix}/{{asset_id}}/asset.glb": glb,
        f"{prefix}/{{asset_id}}/versions.json": versions,
    }
    return [Route(path, _guarded(endpoint, security), methods=["GET"]) for path, endpoint in endpoints.items()]


def store_lookup(app) -> Lookup:
    """Resolve asset ids against the store of the server's ``App``."""
    return lambda asset_id: StoreSource(app, asset_id)


def viewer_routes(app, prefix: str = "/view", *, security: Security | None = None) -> list[Route]:
    """Routes for the MCP server's HTTP app: ``app`` is the server's ``App``;
    ``security`` as in :func:`routes_for`."""
    if not hasattr(getattr(app, "store", None), "get_asset") or not hasattr(app, "export"):
        raise TypeError(f"viewer_routes needs the server App, got {type(app).__name__}")
    return routes_for(store_lookup(app), prefix, security=security)


def mcp_security(mcp) -> Security:
    """The Host/Origin allowlist of ``mcp``'s streamable-HTTP transport (its
    ``--allowed-host`` values included), read per request because the
    transport builds it only when it starts. Served some other way (the SSE
    app), the viewer falls back to loopback names only."""

    def current() -> TransportSecuritySettings | None:
        try:
            manager = mcp.session_manager
        except RuntimeError:  # no streamable-HTTP app was built
            return loopback_security()
        return manager.security_settings

    return current


def viewer_app(lookup: Lookup, *, home: str | None = None, host: str = "127.0.0.1") -> Starlette:
    """A Starlette app with the viewer routes; ``/`` redirects to ``home``.

    Bound to a loopback address, it answers only requests whose Host header
    is a loopback name (the check the MCP server's ``/view`` routes use), so
    a web page cannot reach it by DNS rebinding.
    """
    security = loopback_security if host in LOOPBACK else None
    routes = routes_for(lookup, security=security)
    if home is not None:

        async def root(request: Request) -> Response:
            return RedirectResponse(f"/view/{home}/", status_code=307)

        routes.append(Route("/", _guarded(root, security), methods=["GET"]))
    return Starlette(routes=routes)


def single_scene_lookup(source: StaticSource) -> Lookup:
    def lookup(asset_id: str) -> SceneSource:
        if asset_id != source.asset_id:
            raise ViewerError(f"this viewer serves only {source.asset_id!r}, not {asset_id!r}", status=404)
        return source

    return lookup


def serve(
    lookup: Lookup,
    home: str,
    *,
    host: str = "127.0.0.1",
    port: int = 0,
    open_browser: bool = False,
    on_ready: Callable[[str], None] | None = None,
) -> None:
    """Serve the viewer until interrupted. ``port=0`` picks a free port;
    ``on_ready(url)`` is called once the socket listens."""
    import uvicorn

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise ViewerError(f"cannot listen on {host}:{port} ({exc.strerror}); pick another --port or omit it") from None
    sock.listen(64)
    url = f"http://{host}:{sock.getsockname()[1]}/view/{home}/"
    config = uvicorn.Config(viewer_app(lookup, home=home, host=host), log_level="warning", lifespan="off")
    server = uvicorn.Server(config)
    if on_ready is not None:
        on_ready(url)
    if open_browser:
        threading.Timer(0.5, webbrowser.open, args=(url,)).start()
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
