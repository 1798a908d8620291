"""The aDSL MCP server: ``build_server(config)`` and the ``adsl-mcp`` entry point.

Transports: stdio (default; what desktop hosts launch) and streamable HTTP
(``--transport http``), bound to 127.0.0.1 with DNS-rebinding protection
unless told otherwise. Logs go to stderr only: on stdio, stdout carries
nothing but protocol messages.
"""

from __future__ import annotations

import argparse
import logging
import sys
import warnings
from pathlib import Path

import anyio
from mcp import MCPDeprecationWarning, MCPError
from mcp.server.mcpserver import MCPServer
from mcp.server.mcpserver.exceptions import ToolError, UnexpectedToolError
from mcp.server.subscriptions import InMemorySubscriptionBus
from pydantic import ValidationError

from adsl_mcp import __version__
from adsl_mcp.app import App
from adsl_mcp.config import LIMIT_FLAGS, ServerConfig, add_limit_arguments, limits_from_args
from adsl_mcp.http_limits import add_http_arguments, http_limits_from_args, serve
from adsl_mcp.subscriptions import Subscriptions, asset_uri

__all__ = ["build_server", "main", "INSTRUCTIONS", "TOOL_NAMES"]

log = logging.getLogger("adsl_mcp")

TOOL_NAMES = (
    "get_dsl_reference",
    "run_program",
    "edit_program",
    "render_views",
    "check_constraints",
    "inspect_asset",
    "export_asset",
    "list_assets",
    "get_program",
)

INSTRUCTIONS = """\
aDSL builds 3D assets (furniture, props, articulated objects) from short Python programs.
Loop: get_dsl_reference once -> plan parts, relations and constraints -> run_program(source)
-> read the error (line, hint) or the part boxes, default checks and 8-view image ->
check_constraints(asset_id, constraints) -> fix with edit_program(asset_id, edits) -> repeat ->
export_asset(asset_id, "glb" | "urdf"). Every run is stored as a new version; nothing is overwritten.
The `workflow` prompt spells the loop out; axes are +x right, +y back, +z up, metres."""


_INVALID_PARAMS = -32602


class AdslServer(MCPServer):
    """``MCPServer`` whose argument errors tell an agent how to fix the call.

    The SDK's own texts for a rejected argument, an unknown tool and a prompt
    called without a required argument are pydantic dumps or a bare
    "Internal server error"; these overrides say what was wrong, what is
    accepted and which name was meant."""

    async def call_tool(self, name, arguments, context=None):
        from adsl_mcp.tools.arguments import explain_tool_arguments, explain_unknown

        try:
            return await super().call_tool(name, arguments, context)
        except UnexpectedToolError:
            raise
        except ToolError as exc:
            tools = {t.name: t for t in await self.list_tools()}  # the public listing, as a client sees it
            tool = tools.get(name)
            if tool is None:
                raise ToolError(explain_unknown("tool", name, tools)) from exc
            cause = exc.__cause__
            # Only the SDK's own argument check (its generated model is "<tool>Arguments");
            # a ValidationError a tool raises on purpose keeps its text.
            if isinstance(cause, ValidationError) and cause.title == f"{name}Arguments":
                raise ToolError(explain_tool_arguments(name, tool.input_schema, arguments, cause)) from cause
            raise

    async def list_resources(self):
        """The fixed resources, then the 100 most recently updated assets (the
        list changes when an asset appears; subscribers are told)."""
        from mcp.types import Resource

        fixed = await super().list_resources()
        app = getattr(self, "adsl_app", None)
        if app is None:
            return fixed
        rows, _ = await anyio.to_thread.run_sync(lambda: app.store.list_assets(limit=100))
        return fixed + [
            Resource(
                uri=asset_uri(a.asset_id),
                name=a.asset_id,
                title=a.name,
                mime_type="application/json",
                description=f"{a.name}: latest v{a.latest} ({a.latest_status}), {a.versions} versions",
            )
            for a in rows
        ]

    async def get_prompt(self, name, arguments=None, context=None):
        from adsl_mcp.tools.arguments import explain_prompt_arguments, explain_unknown

        prompts = {p.name: p for p in await self.list_prompts()}
        prompt = prompts.get(name)
        if prompt is None:
            raise MCPError(_INVALID_PARAMS, explain_unknown("prompt", name, prompts))
        problem = explain_prompt_arguments(name, prompt.arguments or [], arguments or {})
        if problem:
            raise MCPError(_INVALID_PARAMS, problem)
        return await super().get_prompt(name, arguments, context)


def build_server(config: ServerConfig | None = None, *, app: App | None = None) -> MCPServer:
    """A ready MCP server over one ``App`` (store + sandbox); the app is ``server.adsl_app``."""
    config = config or ServerConfig()
    app = app or App(config)
    bus = InMemorySubscriptionBus()
    subscriptions = Subscriptions(bus)
    server = AdslServer(
        "adsl",
        title="aDSL 3D modelling",
        version=__version__,
        instructions=INSTRUCTIONS,
        log_level=config.log_level.upper(),
        subscriptions=bus,
        middleware=[subscriptions],
    )
    from adsl_mcp import resources, roles
    from adsl_mcp.tools import register_all

    register_all(server, app)
    resources.register(server, app)
    resources.register_completions(server, app)
    roles.register(server)
    _register_addons(server, app)
    _serve_subscriptions(server, app, subscriptions)
    server.adsl_app = app  # for callers that need to close it (main, tests)
    return server


def _serve_subscriptions(server: MCPServer, app: App, subscriptions: Subscriptions) -> None:
    """``resources/subscribe`` and ``unsubscribe`` (protocol versions up to 2025-11-25; later
    ones listen on the bus), fed by every version the app's store commits. They go on the
    private low-level server (which then advertises ``resources.subscribe``): in mcp 2.4.1 only
    the low-level ``Server(on_subscribe_resource=...)`` takes them, MCPServer neither passes
    them through nor exposes that server, and ``Extension.methods()`` refuses spec methods."""
    from mcp.types import SubscribeRequestParams, UnsubscribeRequestParams

    lowlevel = server._lowlevel_server
    lowlevel.add_request_handler("resources/subscribe", SubscribeRequestParams, subscriptions.subscribe)
    lowlevel.add_request_handler("resources/unsubscribe", UnsubscribeRequestParams, subscriptions.unsubscribe)
    import weakref

    # Weakly: a test may build many servers over one App; a dropped one must not be kept alive by its store.
    alive = weakref.WeakMethod(subscriptions.version_stored)

    def version_stored(record, new_asset: bool) -> None:
        notify = alive()
        if notify is not None:
            notify(record, new_asset)

    app.store.add_listener(version_stored)
    server.adsl_subscriptions = subscriptions


def _register_addons(server: MCPServer, app: App) -> None:
    """Optional add-ons (agent loop, viewer) register themselves when installed.

    A broken add-on is logged (with its traceback, on stderr) and skipped: the
    core tools keep working without it.
    """
    import importlib

    for module in ("adsl_mcp.agents", "adsl_mcp.viewer"):
        try:
            addon = importlib.import_module(module)
        except ImportError as exc:
            if exc.name and module.startswith(exc.name):
                continue  # not present in this build
            log.error("add-on %s not loaded: %s", module, exc, exc_info=True)
            continue
        register = getattr(addon, "register", None)
        if register is None:
            continue
        try:
            register(server, app)
        except Exception as exc:
            log.error("add-on %s failed to register: %s", module, exc, exc_info=True)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="adsl-mcp",
        description="MCP server for aDSL: run, render, check and export 3D-asset programs.",
        epilog='Example Claude Desktop entry: {"command": "/path/to/adsl-mcp", "args": []}',
    )
    p.add_argument(
        "--transport",
        choices=["stdio", "http"],
        default="stdio",
        help="stdio (default; for desktop hosts) or streamable HTTP",
    )
    p.add_argument(
        "--workspace",
        type=Path,
        default=None,
        help="store directory (default: $ADSL_MCP_HOME, else the per-user data dir)",
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="HTTP bind address (default 127.0.0.1; loopback gets DNS-rebinding protection)",
    )
    p.add_argument("--port", type=int, default=8765, help="HTTP port (default 8765)")
    p.add_argument("--path", default="/mcp", help="HTTP endpoint path (default /mcp)")
    p.add_argument(
        "--allowed-host",
        action="append",
        default=[],
        metavar="HOST[:PORT]",
        help="extra Host header to accept over HTTP (repeatable; e.g. myhost:8765)",
    )
    p.add_argument(
        "--stateless",
        action="store_true",
        help="HTTP without sessions (any worker serves any request; no server-to-client requests)",
    )
    add_limit_arguments(p)
    add_http_arguments(p)
    p.add_argument(
        "--workers", type=_workers, default=None, help="programs run at the same time, 1 to 256 (default: one per CPU)"
    )
    p.add_argument(
        "--auth-tokens",
        type=Path,
        default=None,
        metavar="FILE",
        help="HTTP multi-user mode: FILE (chmod 600) has lines 'NAME TOKEN'; each request needs "
        "'Authorization: Bearer TOKEN' (else 401) and each NAME sees only its own store, "
        "WORKSPACE/principals/NAME",
    )
    p.add_argument(
        "--session-post-calls",
        type=_session_calls,
        default=2,
        metavar="N",
        help="checks, renders, exports and physics runs one MCP session may have running at once; "
        "more fail at once with 'busy' (default 2)",
    )
    p.add_argument(
        "--unsafe-no-sandbox",
        action="store_true",
        help="DANGEROUS: run programs without the OS isolation layers (Landlock, seccomp, dropped "
        "privileges, no network); only for trusted programs on a single-user machine",
    )
    p.add_argument(
        "--check-sandbox",
        action="store_true",
        help="print the isolation layers every program gets on this machine, run a trial program, "
        "and exit (status 1 when the sandbox is incomplete)",
    )
    p.add_argument(
        "--log-level",
        default="warning",
        choices=["debug", "info", "warning", "error"],
        help="stderr log level (default warning)",
    )
    p.add_argument(
        "--claude-desktop-config",
        action="store_true",
        help="print a claude_desktop_config.json entry for this installation and exit",
    )
    p.add_argument("--version", action="version", version=f"adsl-mcp {__version__}")
    return p


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of programs: give 1 to 256") from None
    if not 1 <= value <= 256:
        raise argparse.ArgumentTypeError(f"{text!r} is out of range: give 1 to 256 programs at once")
    return value


def _session_calls(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of calls: give 1 to 64") from None
    if not 1 <= value <= 64:
        raise argparse.ArgumentTypeError(f"{text!r} is out of range: give 1 to 64 calls per session")
    return value


def desktop_config(args: argparse.Namespace) -> dict:
    """A Claude Desktop ``mcpServers`` entry with absolute paths (hosts start servers elsewhere)."""
    import shutil

    from adsl_mcp.store import default_workspace

    beside = Path(sys.executable).with_name("adsl-mcp")  # the script of this very environment
    script = str(beside) if beside.exists() else shutil.which("adsl-mcp")
    command, prefix = (script, []) if script else (sys.executable, ["-m", "adsl_mcp"])
    workspace = (args.workspace or default_workspace()).expanduser().resolve()
    extra = []
    settings = [(limit.flag, getattr(args, limit.dest)) for limit in LIMIT_FLAGS] + [("--workers", args.workers)]
    for flag, value in settings:
        if value is not None:
            extra += [flag, str(value)]
    return {
        "mcpServers": {
            "adsl": {"command": str(Path(command).resolve()), "args": prefix + ["--workspace", str(workspace)] + extra}
        }
    }


def config_from_args(args: argparse.Namespace) -> ServerConfig:
    return ServerConfig(
        workspace=args.workspace,
        workers=args.workers,
        unsafe_no_sandbox=args.unsafe_no_sandbox,
        log_level=args.log_level,
        session_post_calls=args.session_post_calls,
        **limits_from_args(args),
    )


def _transport_security(args: argparse.Namespace):
    from mcp.server.transport_security import TransportSecuritySettings

    loopback = ["127.0.0.1:*", "localhost:*", "[::1]:*"]
    if args.host in ("127.0.0.1", "localhost", "::1") and not args.allowed_host:
        return None  # the SDK's loopback allowlist
    hosts = loopback + [h if ":" in h else f"{h}:*" for h in args.allowed_host]
    if args.host not in ("0.0.0.0", "::") and args.host not in ("127.0.0.1", "localhost", "::1"):
        hosts.append(f"{args.host}:*")
    origins = [f"http://{h}" for h in hosts] + [f"https://{h}" for h in hosts]
    return TransportSecuritySettings(enable_dns_rebinding_protection=True, allowed_hosts=hosts, allowed_origins=origins)


def main(argv: list[str] | None = None) -> None:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.claude_desktop_config:
        import json

        print(json.dumps(desktop_config(args), indent=2))
        return
    logging.basicConfig(
        stream=sys.stderr, level=args.log_level.upper(), format="%(asctime)s %(levelname)s %(name)s: %(message)s"
    )
    warnings.filterwarnings("ignore", category=MCPDeprecationWarning)
    config = config_from_args(args)
    from adsl_mcp.app import limits_problem

    problem = limits_problem(config)
    if problem:
        parser.error(f"invalid sandbox limit ({problem})")
    if args.check_sandbox:
        from adsl_mcp.app import sandbox_config
        from adsl_mcp.sandbox import Sandbox
        from adsl_mcp.sandbox.sandbox import check_report

        with Sandbox(sandbox_config(config)) as sandbox:
            ok, text = check_report(sandbox)
        print(text)
        sys.exit(0 if ok else 1)
    if args.transport == "http" and args.host in ("0.0.0.0", "::") and not args.allowed_host:
        log.warning(
            "listening on %s, but only loopback Host headers are accepted; add --allowed-host "
            "NAME:PORT for each name clients use (without --auth-tokens, HTTP has no authentication)",
            args.host,
        )
    tokens = None
    if args.auth_tokens is not None:
        from adsl_mcp.principals import TokenFileError, read_tokens

        if args.transport != "http":
            parser.error("--auth-tokens needs --transport http (stdio has one user)")
        try:
            tokens = read_tokens(args.auth_tokens)
        except TokenFileError as exc:
            parser.error(str(exc))
    server = build_server(config)
    server.adsl_app.warm_up()
    try:
        if args.transport == "stdio":
            server.run("stdio")
        else:
            users = f", {len(set(tokens.values()))} principals, bearer tokens required" if tokens else ""
            print(
                f"adsl-mcp: serving http://{args.host}:{args.port}{args.path} "
                f"(workspace {server.adsl_app.store.root}{users})",
                file=sys.stderr,
                flush=True,
            )
            serve(
                server,
                http_limits_from_args(args),
                host=args.host,
                port=args.port,
                path=args.path,
                stateless=args.stateless,
                transport_security=_transport_security(args),
                tokens=tokens,
            )
    except KeyboardInterrupt:
        pass
    finally:
        server.adsl_app.close()


if __name__ == "__main__":
    main()
