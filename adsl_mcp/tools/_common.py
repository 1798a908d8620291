"""Pieces every tool module shares: responses, URIs, progress, annotations."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import anyio
import anyio.from_thread
from mcp.server.mcpserver import Context
from mcp.types import CallToolResult, ContentBlock, ImageContent, TextContent, ToolAnnotations
from pydantic import BaseModel

READ_ONLY = ToolAnnotations(read_only_hint=True, destructive_hint=False, idempotent_hint=True, open_world_hint=False)
# Writes a new immutable version each call: never destroys anything, not idempotent.
APPENDS = ToolAnnotations(read_only_hint=False, destructive_hint=False, idempotent_hint=False, open_world_hint=False)
# Writes cached artifacts into the store; the same call gives the same result.
CACHES = ToolAnnotations(read_only_hint=False, destructive_hint=False, idempotent_hint=True, open_world_hint=False)


def viewer_meta() -> dict | None:
    """Tool ``meta`` that lets MCP-Apps hosts show results in the 3D viewer (None without it)."""
    try:
        from adsl_mcp.viewer import ui_meta
    except ImportError:
        return None
    return ui_meta()


def asset_uri(asset_id: str) -> str:
    return f"adsl://assets/{asset_id}"


def version_uri(asset_id: str, version: int, rel: str) -> str:
    return f"adsl://assets/{asset_id}/v/{version}/{rel}"


def respond(
    model: BaseModel, text: str, extra: Sequence[ContentBlock] = (), *, is_error: bool = False
) -> CallToolResult:
    """A result with a short text rendering first, then images/links, plus structured content."""
    return CallToolResult(
        content=[TextContent(type="text", text=text), *extra],
        structured_content=model.model_dump(mode="json"),
        is_error=is_error,
    )


def png_content(data: bytes) -> ImageContent:
    import base64

    return ImageContent(type="image", data=base64.b64encode(data).decode("ascii"), mime_type="image/png")


class Steps:
    """Progress reporting that works from the event loop and from worker threads."""

    def __init__(self, ctx: Context | None, total: float):
        self.ctx, self.total = ctx, total

    async def __call__(self, done: float, message: str) -> None:
        if self.ctx is not None:
            await self.ctx.report_progress(done, self.total, message)

    def threaded(self, offset: float = 0.0) -> Callable[[float, str], None]:
        """A sync callback for code running under ``anyio.to_thread.run_sync``."""

        def report(fraction: float, message: str) -> None:
            try:
                anyio.from_thread.run(self.__call__, offset + fraction, message)
            except Exception:  # progress is best effort; never fail the work for it
                pass

        return report


def session_of(ctx: Context | None, principal: str | None = None) -> str | None:
    """Who a tool call counts against for the per-session cap on post-processing calls.

    A legacy streamable-HTTP session (its ``Mcp-Session-Id``, which the SDK's transport has
    already matched to a live session), else the authenticated principal (``--auth-tokens``:
    protocol 2026-07-28 requests carry no session, so the principal is the unit), else nobody:
    stdio has one client, and an unauthenticated 2026-07-28 request has no identity to count.
    """
    if ctx is None:
        return None
    try:
        headers = ctx.headers or {}
    except ValueError:  # called outside a request
        headers = {}
    if headers.get("mcp-session-id"):
        return f"session {headers['mcp-session-id']}"
    return f"principal {principal}" if principal else None


async def in_thread(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Run blocking work off the event loop."""
    return await anyio.to_thread.run_sync(lambda: fn(*args, **kwargs))
