"""Server configuration: one typed object, every limit with its unit."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = ["ServerConfig"]


@dataclass(frozen=True)
class ServerConfig:
    """Everything ``build_server`` and the ``adsl`` CLI need to know.

    Attributes
    ----------
    workspace : the store's directory; ``None`` means ``$ADSL_MCP_HOME`` or
        the per-user data directory.
    timeout : wall-clock seconds one program may run in the sandbox
        (``None``: ``$ADSL_MCP_TIMEOUT``, else the sandbox default of 30).
    memory_mb : address-space limit of one program run, MiB (``None``:
        ``$ADSL_MCP_MEMORY``, else 2048).
    workers : programs run at the same time (``None``: one per CPU).
    unsafe_no_sandbox : run programs in-process with no isolation (debugging
        trusted programs only; never expose such a server to an agent you do
        not trust).
    bubblewrap : wrap the sandbox in bubblewrap (``None``: the sandbox's
        default, on where the kernel allows it).
    log_level : Python logging level name for the server's stderr log.
    max_source_chars : longest program accepted, characters.
    max_parts_listed : per-part boxes returned inline before paging.
    """

    workspace: Path | None = None
    timeout: float | None = None
    memory_mb: int | None = None
    workers: int | None = None
    unsafe_no_sandbox: bool = False
    bubblewrap: bool | None = None
    log_level: str = "warning"
    max_source_chars: int = 200_000
    max_parts_listed: int = 60
