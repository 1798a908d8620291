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
    timeout : wall-clock seconds one program may run in the sandbox.
    memory_mb : address-space limit of one sandbox worker, MiB.
    workers : sandbox worker processes kept warm (programs run in parallel
        up to this many).
    unsafe_no_sandbox : run programs in-process with no isolation (debugging
        trusted programs only; never expose such a server to an agent you do
        not trust).
    log_level : Python logging level name for the server's stderr log.
    max_source_chars : longest program accepted, characters.
    max_parts_listed : per-part boxes returned inline before paging.
    """

    workspace: Path | None = None
    timeout: float = 30.0
    memory_mb: int = 2048
    workers: int = 2
    unsafe_no_sandbox: bool = False
    log_level: str = "warning"
    max_source_chars: int = 200_000
    max_parts_listed: int = 60
