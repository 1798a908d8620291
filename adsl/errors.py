"""The language's exceptions.

Every argument error is a ``ValueError`` or ``TypeError`` subclass, so plain
``except ValueError`` keeps working; the subclasses let callers (the sandbox,
the MCP server) tell a DSL usage error from a bug.
"""

from __future__ import annotations

__all__ = ["AdslError", "DslArgumentError", "DslTypeError", "DslLookupError", "GeometryError"]


class AdslError(Exception):
    """Base class of every error raised on purpose by ``adsl``."""


class DslArgumentError(AdslError, ValueError):
    """A DSL call got a value it cannot use (message names argument, value, valid range)."""


class DslTypeError(AdslError, TypeError):
    """A DSL call got an argument of the wrong kind or a bad combination of arguments."""


class GeometryError(AdslError, ValueError):
    """The geometry kernel could not build a valid solid."""

    def __init__(self, message: str, *, path: str = "", status: str = "") -> None:
        super().__init__(message)
        self.path = path
        self.status = status


class DslLookupError(AdslError, KeyError, ValueError):
    """A name (part, joint, anchor target) that does not exist; lists what does."""

    def __str__(self) -> str:  # KeyError would repr-quote the message
        return str(self.args[0]) if self.args else ""
