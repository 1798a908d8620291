"""A cap on the post-processing calls one MCP session holds at once.

Checks, renders, exports and physics run in a small shared worker pool. One
session firing many of them at once would fill the pool's queue and make
every other session wait; with a per-session cap, the extra calls of that
session fail at once with "busy" while the others are served.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

from adsl_mcp.errors import UserError

__all__ = ["SESSION_POST_CALLS", "SessionSlots"]

SESSION_POST_CALLS = 2  # default of ServerConfig.session_post_calls


class SessionSlots:
    """Counts each session's running post-processing calls; ``hold`` refuses one over ``limit``."""

    def __init__(self, limit: int = SESSION_POST_CALLS):
        if limit < 1:
            raise ValueError(f"session_post_calls = {limit}: must be at least 1")
        self.limit = limit
        self._held: dict[str, int] = {}
        self._lock = threading.Lock()

    @contextmanager
    def hold(self, session: str | None, what: str) -> Iterator[None]:
        """One slot of ``session`` for the duration; ``None`` (CLI, batch, stdio) is not capped."""
        if session is None:
            yield
            return
        with self._lock:
            held = self._held.get(session, 0)
            if held >= self.limit:
                raise UserError(
                    f"busy: this session already has {held} post-processing call"
                    f"{'s' if held != 1 else ''} (checks, renders, exports, physics) running, the most one "
                    f"session may hold at once; wait for one to finish, then ask for the {what} again"
                )
            self._held[session] = held + 1
        try:
            yield
        finally:
            with self._lock:
                left = self._held[session] - 1
                if left:
                    self._held[session] = left
                else:
                    del self._held[session]

    def running(self, session: str) -> int:
        with self._lock:
            return self._held.get(session, 0)
