"""The server's errors, and the one place that turns exceptions into what an agent reads.

Every error the caller can fix is an :class:`adsl.errors.AdslError`: the
language's own (bad DSL arguments, selectors, joints, exports, geometry) and
the server's :class:`UserError` (unknown asset, bad argument, failed version,
edit that does not match). Those become ``ToolError``s carrying our message
unchanged: MCP clients get ``isError: true`` with that text. Anything else is
a bug: it is logged with an id and reported as "internal error <id>", so the
agent knows not to retry the same call blindly and the operator can find the
traceback in the server's stderr log. The type alone decides, never the
message.
"""

from __future__ import annotations

import logging
import secrets
from collections.abc import Iterator
from contextlib import contextmanager

from adsl.errors import AdslError

log = logging.getLogger("adsl_mcp")

__all__ = ["UserError", "tool_errors", "resource_errors", "incident_message"]


class UserError(AdslError):
    """A request the caller can fix; the message says how."""


def incident_message(where: str, exc: BaseException) -> str:
    """Log ``exc`` under a fresh incident id and say so, for an error that is ours."""
    incident = secrets.token_hex(4)
    log.error("internal error %s in %s", incident, where, exc_info=exc)
    return (
        f"internal error {incident} in {where} ({type(exc).__name__}: {exc}). This is a server bug, "
        "not a problem with your program; retrying the same call will likely fail the same way."
    )


@contextmanager
def tool_errors(tool: str) -> Iterator[None]:
    """Run a tool body; translate its failures for the agent."""
    from mcp.server.mcpserver.exceptions import ToolError  # here, so the CLI never loads the MCP SDK

    try:
        yield
    except ToolError:
        raise
    except AdslError as exc:
        raise ToolError(str(exc)) from exc
    except Exception as exc:
        raise ToolError(incident_message(tool, exc)) from exc


@contextmanager
def resource_errors(uri: str) -> Iterator[None]:
    """Run a resource read; unknown things are 'not found', bugs are logged."""
    from mcp.server.mcpserver.exceptions import ResourceError, ResourceNotFoundError

    try:
        yield
    except ResourceError:
        raise
    except AdslError as exc:
        raise ResourceNotFoundError(f"{uri}: {exc}") from exc
    except FileNotFoundError as exc:
        raise ResourceNotFoundError(f"{uri}: not found") from exc
    except Exception as exc:
        incident = secrets.token_hex(4)
        log.exception("internal error %s reading %s", incident, uri)
        raise ResourceError(f"internal error {incident} reading {uri} ({type(exc).__name__})") from exc
