"""Several users on one HTTP server: bearer tokens, one store per principal.

``adsl-mcp --transport http --auth-tokens FILE`` reads lines ``NAME TOKEN``
(``#`` starts a comment). Every HTTP request must carry
``Authorization: Bearer TOKEN``; a missing or unknown token gets 401 before
any MCP or viewer code runs. Each principal is served by its own MCP server
over its own store, ``<workspace>/principals/NAME``, sharing the sandbox and
the post-processing workers: listing, reading, editing, resources,
completions, near-miss suggestions and the viewer's routes only ever see that
store, so one principal cannot reach, or learn the ids of, another's assets.

The SDK's OAuth resource-server support (``token_verifier`` + ``AuthSettings``)
checks tokens too, but needs an issuer URL and still gives every principal the
same tools over one store; a static token file is what a team sharing one
machine can set up, and separate stores make isolation hold by construction.
"""

from __future__ import annotations

import hmac
import json
import re
import stat
from collections.abc import Callable
from contextlib import AsyncExitStack, asynccontextmanager
from pathlib import Path
from typing import Any

__all__ = ["TokenFileError", "read_tokens", "MultiUserApp"]

NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")
MIN_TOKEN_CHARS = 16


class TokenFileError(ValueError):
    """The token file is unreadable, readable by others, or malformed (the message says which line)."""


def read_tokens(path: Path) -> dict[str, str]:
    """``{token: principal}`` from ``path``; refuses a file group or others may read."""
    path = Path(path)
    try:
        info = path.stat()
        text = path.read_text("utf-8")
    except (OSError, UnicodeError) as exc:
        raise TokenFileError(f"--auth-tokens {path}: cannot read it ({exc})") from None
    if info.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise TokenFileError(
            f"--auth-tokens {path}: mode {stat.filemode(info.st_mode)} lets other users read "
            f"the tokens; run chmod 600 {path}"
        )
    tokens: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 2:
            raise TokenFileError(f"--auth-tokens {path} line {number}: expected 'NAME TOKEN', got {len(fields)} fields")
        name, token = fields
        if not NAME.fullmatch(name):
            raise TokenFileError(
                f"--auth-tokens {path} line {number}: name {name!r} must be 1-64 letters, digits, "
                "'_' or '-' (it names the principal's store folder)"
            )
        if len(token) < MIN_TOKEN_CHARS:
            raise TokenFileError(
                f"--auth-tokens {path} line {number}: the token of {name!r} is {len(token)} "
                f"characters; use at least {MIN_TOKEN_CHARS} random ones "
                "(python -c 'import secrets; print(secrets.token_urlsafe(32))')"
            )
        if token in tokens:
            raise TokenFileError(f"--auth-tokens {path} line {number}: this token is also {tokens[token]!r}'s")
        tokens[token] = name
    if not tokens:
        raise TokenFileError(f"--auth-tokens {path}: no 'NAME TOKEN' lines")
    return tokens


class MultiUserApp:
    """ASGI app: authenticate the bearer token, then hand the request to that principal's app.

    ``make_app(principal)`` builds one principal's ASGI app (an MCP server's streamable HTTP
    app, with the viewer's routes); all are built up front and their lifespans run together.
    """

    def __init__(self, tokens: dict[str, str], make_app: Callable[[str], Any]):
        self._tokens = [(token.encode(), name) for token, name in tokens.items()]
        self._apps = {name: make_app(name) for name in sorted(set(tokens.values()))}

    def principal(self, authorization: bytes | None) -> str | None:
        """The principal whose token the header carries (compared in constant time), else None."""
        if not authorization or not authorization[:7].lower() == b"bearer ":
            return None
        given = authorization[7:].strip()
        found = None
        for token, name in self._tokens:  # no early exit: the time does not tell how much matched
            if hmac.compare_digest(token, given):
                found = name
        return found

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] == "lifespan":
            await self._lifespan(receive, send)
            return
        headers = dict(scope.get("headers") or [])
        name = self.principal(headers.get(b"authorization"))
        if name is None:
            await _unauthorized(scope, send, "authorization" not in {k.decode("latin-1") for k in headers})
            return
        await self._apps[name](dict(scope, adsl_principal=name), receive, send)

    async def _lifespan(self, receive, send) -> None:
        message = await receive()
        assert message["type"] == "lifespan.startup"
        async with AsyncExitStack() as stack:
            try:
                for app in self._apps.values():
                    await stack.enter_async_context(_lifespan_of(app))
            except Exception as exc:
                await send({"type": "lifespan.startup.failed", "message": str(exc)})
                return
            await send({"type": "lifespan.startup.complete"})
            await receive()  # lifespan.shutdown
        await send({"type": "lifespan.shutdown.complete"})


@asynccontextmanager
async def _lifespan_of(app):
    """A Starlette app's lifespan (the MCP session manager's task group) as a context manager."""
    async with app.router.lifespan_context(app):
        yield


def principal_server(shared, name: str):
    """The MCP server of one principal: its own store under the shared server's workspace,
    the shared server's sandbox and post-processing workers."""
    from dataclasses import replace

    from adsl_mcp.app import App
    from adsl_mcp.server import build_server

    base = shared.adsl_app
    config = replace(base.config, workspace=base.store.root / "principals" / name)
    app = App(config, post=base.post, sandbox=base.sandbox, principal=name)
    return build_server(config, app=app)


async def _unauthorized(scope, send, missing: bool) -> None:
    if scope["type"] != "http":  # websockets: refuse the handshake
        await send({"type": "websocket.close", "code": 1008})
        return
    why = (
        "this server requires 'Authorization: Bearer TOKEN'"
        if missing
        else "the bearer token is not one this server knows"
    )
    body = json.dumps({"error": "invalid_token", "error_description": why}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": 401,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                (b"www-authenticate", b'Bearer realm="adsl-mcp", error="invalid_token"'),
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})
