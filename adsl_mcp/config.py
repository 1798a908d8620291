"""Server configuration: one typed object, every limit with its unit."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

__all__ = ["LIMIT_FLAGS", "ServerConfig", "add_limit_arguments", "limits_from_args"]


@dataclass(frozen=True)
class ServerConfig:
    """Everything ``build_server`` and the ``adsl`` CLI need to know.

    A limit left ``None`` comes from its ``ADSL_MCP_*`` environment variable,
    else the sandbox default (see ``LIMIT_FLAGS``).

    Attributes
    ----------
    workspace : the store's directory; ``None`` means ``$ADSL_MCP_HOME`` or
        the per-user data directory.
    timeout : wall-clock seconds one program may run in the sandbox
        (``$ADSL_MCP_TIMEOUT``, else 30).
    memory_mb : address-space limit of one program run, MiB
        (``$ADSL_MCP_MEMORY``: MiB, or a size like ``2G``; else 2048).
    max_output : stdout+stderr kept per run, bytes; a run printing more is
        stopped (``$ADSL_MCP_MAX_OUTPUT``: bytes, or a size like ``64K``;
        else 1 MiB).
    max_parts : leaf parts allowed in one scene (``$ADSL_MCP_MAX_PARTS``,
        else 10000).
    max_triangles : triangles allowed in one scene, all parts together
        (``$ADSL_MCP_MAX_TRIANGLES``, else 2000000).
    workers : programs run at the same time (``None``: one per CPU).
    unsafe_no_sandbox : run programs in-process with no isolation (debugging
        trusted programs only; never expose such a server to an agent you do
        not trust).
    bubblewrap : wrap the sandbox in bubblewrap (``None``: the sandbox's
        default, on where the kernel allows it).
    log_level : Python logging level name for the server's stderr log.
    max_source_chars : longest program accepted, characters.
    max_parts_listed : per-part boxes returned inline before paging.
    session_post_calls : post-processing calls (checks, renders, exports,
        physics) one MCP session may have running at once; more fail at once
        with "busy" (``--session-post-calls``; calls without a session, from
        the CLI or batch, are not capped).
    """

    workspace: Path | None = None
    timeout: float | None = None
    memory_mb: int | None = None
    max_output: int | None = None
    max_parts: int | None = None
    max_triangles: int | None = None
    workers: int | None = None
    unsafe_no_sandbox: bool = False
    bubblewrap: bool | None = None
    log_level: str = "warning"
    max_source_chars: int = 200_000
    max_parts_listed: int = 60
    session_post_calls: int = 2  # adsl_mcp.session_slots.SESSION_POST_CALLS


class LimitFlag(NamedTuple):
    """One per-run limit as a command-line flag."""

    flag: str
    field: str  # ServerConfig's
    sandbox_field: str  # SandboxConfig's (and adsl_mcp.sandbox.config.LIMIT_VARIABLES')
    variable: str
    metavar: str
    help: str
    default: str  # the sandbox default, as one would type it

    @property
    def dest(self) -> str:
        """The attribute argparse stores the flag's value in."""
        return self.flag.removeprefix("--").replace("-", "_")


# Shared by `adsl-mcp` and `adsl run`. The help texts are literal so that
# building a parser does not import the sandbox; tests/test_server_config.py
# keeps the variables and defaults in step with SandboxConfig.
LIMIT_FLAGS = (
    LimitFlag(
        "--timeout",
        "timeout",
        "timeout",
        "ADSL_MCP_TIMEOUT",
        "SECONDS",
        "wall-clock limit per program run, seconds, at most 3600",
        "30",
    ),
    LimitFlag(
        "--memory",
        "memory_mb",
        "memory",
        "ADSL_MCP_MEMORY",
        "MIB",
        "memory limit per program run: MiB, or a size like 1G; at least 256 MiB",
        "2048",
    ),
    LimitFlag(
        "--max-output",
        "max_output",
        "max_output",
        "ADSL_MCP_MAX_OUTPUT",
        "BYTES",
        "stdout+stderr kept per program run: bytes, or a size like 64K; a run printing more is stopped",
        "1M",
    ),
    LimitFlag(
        "--max-parts", "max_parts", "max_parts", "ADSL_MCP_MAX_PARTS", "N", "leaf parts allowed in one scene", "10000"
    ),
    LimitFlag(
        "--max-triangles",
        "max_triangles",
        "max_triangles",
        "ADSL_MCP_MAX_TRIANGLES",
        "N",
        "triangles allowed in one scene, all parts together",
        "2000000",
    ),
)


def add_limit_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--timeout``, ``--memory``, ``--max-output``, ``--max-parts`` and
    ``--max-triangles``; a bad value is a usage error naming the flag."""
    for limit in LIMIT_FLAGS:
        parser.add_argument(
            limit.flag,
            type=_limit_type(limit),
            default=None,
            metavar=limit.metavar,
            help=f"{limit.help} (default ${limit.variable}, else {limit.default})",
        )


def limits_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The ``ServerConfig`` keyword arguments for the limit flags in ``args``."""
    return {limit.field: getattr(args, limit.dest) for limit in LIMIT_FLAGS}


def _limit_type(limit: LimitFlag):
    def parse(text: str) -> float | int:
        from adsl_mcp.sandbox.config import MiB, parse_limit

        try:
            value = parse_limit(limit.sandbox_field, text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return value // MiB if limit.field == "memory_mb" else value

    parse.__name__ = limit.field  # argparse names the type in some messages
    return parse
