"""The one exception type for requests the caller can fix."""

from __future__ import annotations

__all__ = ["UserError"]


class UserError(Exception):
    """A request the caller can fix; the message says how."""
