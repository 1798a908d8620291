"""What a run returns: the scene, or a diagnosed error, plus what was printed."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from pydantic import BaseModel, ConfigDict, Field

if TYPE_CHECKING:
    from adsl.scene import Scene

# Text fields coming back from a child are untrusted: cap them.
_MAX_MESSAGE = 4000
_MAX_TRACEBACK = 16000


class ProgramError(BaseModel):
    """Why a program produced no scene, phrased for the agent that wrote it.

    ``type`` is the Python exception name (``NameError``, ``ValueError``...)
    or one of the sandbox's own kinds: ``Timeout``, ``MemoryLimit``,
    ``Crash``, ``OutputLimit``, ``PartLimit``, ``TriangleLimit``,
    ``MissingScene``, ``NotAnAsset``, ``InvalidScene``, ``SandboxViolation``, ``SystemExit``,
    ``SandboxUnavailable``, ``SandboxError``.
    """

    model_config = ConfigDict(extra="ignore")

    type: str = Field(max_length=200)
    message: str = Field(max_length=_MAX_MESSAGE)
    line: int | None = Field(None, description="1-based line in the program")
    code: str | None = Field(None, max_length=1000, description="text of that line")
    hint: str | None = Field(None, max_length=_MAX_MESSAGE)
    traceback: str = Field("", max_length=_MAX_TRACEBACK, description="user frames only")

    @classmethod
    def from_untrusted(cls, data: object) -> ProgramError:
        """Build from a child's JSON, truncating over-long strings first."""
        if not isinstance(data, dict):
            return cls(type="SandboxError", message="the sandboxed process sent a malformed error report")
        limits = {
            "type": 200,
            "message": _MAX_MESSAGE,
            "code": 1000,
            "hint": _MAX_MESSAGE,
            "traceback": _MAX_TRACEBACK,
        }
        clean: dict[str, object] = {}
        for key, cap in limits.items():
            value = data.get(key)
            if isinstance(value, str):
                clean[key] = value[:cap]
        line = data.get("line")
        if isinstance(line, int) and not isinstance(line, bool) and line > 0:
            clean["line"] = line
        clean.setdefault("type", "SandboxError")
        clean.setdefault("message", "")
        return cls(**clean)

    def __str__(self) -> str:
        where = f" (line {self.line}: {self.code})" if self.line else ""
        hint = f"\nHint: {self.hint}" if self.hint else ""
        return f"{self.type}: {self.message}{where}{hint}"


@dataclass
class SandboxRun:
    """Outcome of one :meth:`Sandbox.run`."""

    ok: bool
    scene: Scene | None = None
    stdout: str = ""
    error: ProgramError | None = None
    seconds: float = 0.0
    layers: list[str] = field(default_factory=list)

    def __repr__(self) -> str:
        what = f"{len(self.scene.parts)} parts" if self.scene is not None else repr(self.error and self.error.type)
        return f"SandboxRun(ok={self.ok}, {what}, {self.seconds:.3f}s, layers={self.layers})"
