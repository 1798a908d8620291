"""The one error tree: every error a user or an agent can cause is an ``AdslError``.

Each is also a ``ValueError``, ``TypeError``, ``KeyError`` or ``RuntimeError``
subclass, so plain ``except ValueError`` keeps working; ``AdslError`` lets
callers (the sandbox, the MCP server) tell a usage error from a bug: anything
else raised inside ``adsl`` is a bug.
"""

from __future__ import annotations

__all__ = [
    "AdslError",
    "ConstraintError",
    "DslArgumentError",
    "DslLookupError",
    "DslTypeError",
    "ExportError",
    "GeometryError",
    "JointError",
    "RenderUnavailable",
    "SelectorError",
    "URDFLintError",
]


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


class SelectorError(AdslError, ValueError):
    """A part selector matched nothing; the message lists the closest paths."""

    def __init__(self, selector: str, message: str, closest: list[str]):
        super().__init__(message)
        self.selector = selector
        self.closest = closest


class JointError(AdslError, ValueError):
    """No joint of that name (or an ambiguous short name); the message lists the closest names."""


class ConstraintError(AdslError, ValueError):
    """Constraints that cannot be read at all (not JSON, not a list of objects)."""


class ExportError(AdslError, ValueError):
    """An exporter cannot write this asset or scene; the message names the part or joint and the fix."""


class URDFLintError(ExportError):
    """A URDF failed the linter; ``problems`` lists every finding."""

    def __init__(self, path: str, problems: list[str]):
        import os

        self.path, self.problems = path, problems
        lines = "\n  - ".join(problems)
        super().__init__(f"URDF {os.path.basename(path)!r} failed lint ({len(problems)}):\n  - {lines}")


class RenderUnavailable(AdslError, RuntimeError):
    """The machine cannot render offscreen (no usable EGL driver)."""
