"""Limits of the HTTP transport: sessions, connections, and how long a client may take
to send its request headers.

The SDK caps sessions (10 000) and expires idle ones after 30 minutes; one
local client can open sessions faster than that frees them, and uvicorn
waits forever for the headers of a connection that sends none, so a few
hundred half-open connections use up the server's file descriptors. Here
every one of those is a setting with a default sized for one machine
(``adsl-mcp --help`` lists them): connections past ``max_connections`` are
closed as they arrive, and a connection that has not sent a whole request
head within ``header_timeout`` seconds is closed.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

__all__ = ["HttpLimits", "add_http_arguments", "http_limits_from_args", "serve"]


@dataclass(frozen=True)
class HttpLimits:
    max_sessions: int = 100
    session_idle_timeout: float = 300.0
    max_connections: int = 256
    header_timeout: float = 10.0


def add_http_arguments(p: argparse.ArgumentParser) -> None:
    d = HttpLimits()
    p.add_argument(
        "--max-sessions",
        type=_positive_int,
        default=d.max_sessions,
        help=f"HTTP sessions open at once; past it, new sessions get 503 (default {d.max_sessions})",
    )
    p.add_argument(
        "--session-idle-timeout",
        type=_positive_float,
        default=d.session_idle_timeout,
        metavar="SECONDS",
        help=f"an HTTP session with no request for this long is closed (default {d.session_idle_timeout:g})",
    )
    p.add_argument(
        "--max-connections",
        type=_positive_int,
        default=d.max_connections,
        help=f"HTTP connections open at once; more are closed on arrival (default {d.max_connections})",
    )
    p.add_argument(
        "--header-timeout",
        type=_positive_float,
        default=d.header_timeout,
        metavar="SECONDS",
        help=f"a connection that has not sent its request headers within this is closed (default {d.header_timeout:g})",
    )


def http_limits_from_args(args: argparse.Namespace) -> HttpLimits:
    return HttpLimits(args.max_sessions, args.session_idle_timeout, args.max_connections, args.header_timeout)


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text}")
    return value


def _positive_float(text: str) -> float:
    value = float(text)
    if not 0 < value < 1e6:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


def guarded_protocol(limits: HttpLimits):
    """uvicorn's h11 protocol, closing connections past the cap and those slow to send headers."""
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class Guarded(H11Protocol):
        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            self._head_timer = None
            if len(self.connections) > limits.max_connections:
                transport.abort()  # frees the descriptor now; the client may retry
                return
            self._head_timer = self.loop.call_later(limits.header_timeout, self._head_overdue)

        def _head_overdue(self) -> None:
            if self.cycle is None and not self.transport.is_closing():
                self.transport.abort()

        def handle_events(self) -> None:
            super().handle_events()
            if self.cycle is not None and self._head_timer is not None:
                self._head_timer.cancel()  # a request head arrived; uvicorn's own timeouts take over
                self._head_timer = None

        def connection_lost(self, exc) -> None:
            if getattr(self, "_head_timer", None) is not None:
                self._head_timer.cancel()
            super().connection_lost(exc)

    return Guarded


def serve(
    server,
    limits: HttpLimits,
    *,
    host: str,
    port: int,
    path: str,
    stateless: bool,
    transport_security,
    tokens: dict[str, str] | None = None,
) -> None:
    """Serve ``server`` (an MCPServer) over streamable HTTP within ``limits``; with ``tokens``
    (``{token: principal}``), each principal gets its own server and store (:mod:`adsl_mcp.principals`)."""
    import anyio
    import uvicorn

    def asgi(mcp_server):
        return mcp_server.streamable_http_app(
            streamable_http_path=path,
            stateless_http=stateless,
            transport_security=transport_security,
            host=host,
            session_idle_timeout=limits.session_idle_timeout,
            max_sessions=limits.max_sessions,
        )

    if tokens:
        from adsl_mcp.principals import MultiUserApp, principal_server

        app = MultiUserApp(tokens, lambda name: asgi(principal_server(server, name)))
    else:
        app = asgi(server)
    # asyncio accepts up to ``backlog`` connections per wake-up before any of them is set up (and
    # closed if over the cap): a backlog the size of the cap keeps a burst below the descriptor limit.
    config = uvicorn.Config(
        app, host=host, port=port, log_config=None, http=guarded_protocol(limits), backlog=limits.max_connections
    )
    anyio.run(uvicorn.Server(config).serve)
