"""One place that turns exceptions into what an agent reads.

Requests the caller can fix (unknown asset, bad argument, failed version,
edit that does not match) become ``ToolError``s carrying our message
unchanged: MCP clients get ``isError: true`` with that text. Anything else is
a bug: it is logged with an id and reported as "internal error <id>", so the
agent knows not to retry the same call blindly and the operator can find the
traceback in the server's stderr log.
"""

from __future__ import annotations

import logging
import secrets
from collections.abc import Iterator
from contextlib import contextmanager

from mcp.server.mcpserver.exceptions import ResourceError, ResourceNotFoundError, ToolError

from adsl_mcp.exceptions import UserError
from adsl_mcp.store import StoreError

log = logging.getLogger("adsl_mcp")

__all__ = ["tool_errors", "resource_errors", "USER_ERRORS"]

USER_ERRORS = (UserError, StoreError)


def _user_error_types() -> tuple[type[BaseException], ...]:
    extra: list[type[BaseException]] = []
    try:  # the language's own errors (bad DSL arguments, geometry failures)
        from adsl.errors import AdslError

        extra.append(AdslError)
    except ImportError:
        pass
    return USER_ERRORS + tuple(extra)


@contextmanager
def tool_errors(tool: str) -> Iterator[None]:
    """Run a tool body; translate its failures for the agent."""
    try:
        yield
    except ToolError:
        raise
    except _user_error_types() as exc:
        raise ToolError(str(exc)) from exc
    except Exception as exc:
        incident = secrets.token_hex(4)
        log.exception("internal error %s in tool %s", incident, tool)
        raise ToolError(
            f"internal error {incident} in {tool} ({type(exc).__name__}: {exc}). This is a server bug, "
            "not a problem with your program; retrying the same call will likely fail the same way."
        ) from exc


@contextmanager
def resource_errors(uri: str) -> Iterator[None]:
    """Run a resource read; unknown things are 'not found', bugs are logged."""
    try:
        yield
    except ResourceError:
        raise
    except _user_error_types() as exc:
        raise ResourceNotFoundError(f"{uri}: {exc}") from exc
    except FileNotFoundError as exc:
        raise ResourceNotFoundError(f"{uri}: not found") from exc
    except Exception as exc:
        incident = secrets.token_hex(4)
        log.exception("internal error %s reading %s", incident, uri)
        raise ResourceError(f"internal error {incident} reading {uri} ({type(exc).__name__})") from exc
