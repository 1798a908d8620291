"""A program run as App carries it out: what it gives back, its progress, the sandbox's settings.

The steps themselves are :meth:`adsl_mcp.app.App.run` and ``arun``; this
module holds what they and their callers share.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from adsl_mcp.config import ServerConfig
from adsl_mcp.models import ErrorInfo
from adsl_mcp.store import VersionRecord

if TYPE_CHECKING:
    from adsl.scene import Scene

__all__ = [
    "Execution",
    "INFRASTRUCTURE_ERRORS",
    "Progress",
    "RUN_STEPS",
    "error_info",
    "limits_problem",
    "sandbox_config",
]

# Sandbox failures that say nothing about the program itself.
INFRASTRUCTURE_ERRORS = ("SandboxUnavailable", "SandboxError")

Progress = Callable[[float, str], None]
RUN_STEPS = 3  # a run's progress goes from 0 to this (sandbox, checks and store, stored)


@dataclass
class Execution:
    """A program run and the version it was stored as."""

    record: VersionRecord
    error: ErrorInfo | None
    stdout: str
    seconds: float
    scene: Scene | None = None
    report: dict | None = None
    layers: list[str] = field(default_factory=list)
    sandbox_error: Any = None  # the sandbox's own error report (with the traceback), when it failed

    @property
    def ok(self) -> bool:
        return self.error is None


def error_info(error: Any) -> ErrorInfo:
    if error is None:
        return ErrorInfo(type="Error", message="the program failed without an error report")
    data = error.model_dump() if hasattr(error, "model_dump") else dict(error)
    return ErrorInfo(
        type=data.get("type") or "Error",
        message=data.get("message") or "",
        line=data.get("line"),
        code=data.get("code"),
        hint=data.get("hint"),
    )


def limits_problem(config: ServerConfig) -> str | None:
    """Why the configured sandbox limits are invalid, or None when they are fine."""
    from pydantic import ValidationError

    try:
        sandbox_config(config)
    except ValidationError as exc:
        return "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
    except ValueError as exc:
        return str(exc)
    return None


def sandbox_config(config: ServerConfig):
    """The sandbox's config: our explicit settings over its environment defaults."""
    from adsl_mcp.sandbox import SandboxConfig

    return SandboxConfig.from_env(
        timeout=config.timeout,
        workers=config.workers,
        unsafe_no_sandbox=config.unsafe_no_sandbox or None,
        bubblewrap=config.bubblewrap,
        memory=None if config.memory_mb is None else int(config.memory_mb) << 20,
        max_output=config.max_output,
        max_parts=config.max_parts,
        max_triangles=config.max_triangles,
    )
