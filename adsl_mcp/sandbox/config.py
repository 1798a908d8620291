"""Limits and switches for the sandbox: one typed object, no module state."""

from __future__ import annotations

import os
import re
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator

GiB = 1 << 30
MiB = 1 << 20

_UNITS = {"k": 1 << 10, "m": MiB, "g": GiB, "t": 1 << 40}


def parse_bytes(value: Any) -> int:
    """``"2G"``, ``"512M"``, ``"1.5GiB"`` or a plain integer -> bytes."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return int(value)
    match = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([kmgt]?)(?:i?b)?\s*", str(value).lower())
    if match is None or isinstance(value, bool):
        raise ValueError(f"memory size must be a number of bytes or like '2G' / '512M', got {value!r}")
    number, unit = match.groups()
    return int(float(number) * _UNITS.get(unit, 1))


class SandboxConfig(BaseModel):
    """How untrusted programs are run.

    Every limit applies to one program run. Environment variables
    ``ADSL_MCP_TIMEOUT`` (seconds) and ``ADSL_MCP_MEMORY`` (bytes or ``2G``)
    feed :meth:`from_env`; explicit arguments win over them.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    timeout: float = Field(30.0, gt=0, le=3600, description="wall-clock limit per run, seconds")
    memory: int = Field(2 * GiB, ge=256 * MiB, description="address-space limit per run, bytes")
    max_output: int = Field(
        1 * MiB, ge=1024, description="stdout+stderr kept per run, bytes; a run printing more is stopped"
    )
    max_parts: int = Field(10_000, ge=1, description="leaf parts allowed in one scene")
    max_triangles: int = Field(
        2_000_000, ge=1, description="triangles allowed in one scene, all parts together"
    )
    workers: int = Field(
        default_factory=lambda: os.cpu_count() or 1, ge=1, le=256, description="programs run at the same time"
    )
    unsafe_no_sandbox: bool = Field(
        False,
        description="run without the OS layers (rlimits, Landlock, seccomp); trusted single-user setups only",
    )
    bubblewrap: bool = Field(True, description="wrap the zygote in bubblewrap when the kernel allows it")
    python_guard: bool = Field(
        True,
        description="import allowlist and audit hook (friendly errors, not a boundary); "
        "off only to test the OS layers alone",
    )

    @field_validator("memory", mode="before")
    @classmethod
    def _memory_units(cls, value: Any) -> int:
        return parse_bytes(value)

    @classmethod
    def from_env(cls, env: dict[str, str] | None = None, **overrides: Any) -> SandboxConfig:
        """Defaults, then ``ADSL_MCP_TIMEOUT`` / ``ADSL_MCP_MEMORY``, then ``overrides``."""
        env = os.environ if env is None else env
        values: dict[str, Any] = {}
        if env.get("ADSL_MCP_TIMEOUT"):
            try:
                values["timeout"] = float(env["ADSL_MCP_TIMEOUT"])
            except ValueError:
                raise ValueError(
                    f"ADSL_MCP_TIMEOUT must be a number of seconds, got {env['ADSL_MCP_TIMEOUT']!r}"
                ) from None
        if env.get("ADSL_MCP_MEMORY"):
            values["memory"] = env["ADSL_MCP_MEMORY"]
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**values)

    @property
    def max_result(self) -> int:
        """Largest encoded scene accepted from a child, bytes (worst case:
        three unshared float64 vertices and one int32 face row per triangle)."""
        return self.max_triangles * 96 + self.max_parts * 2048 + MiB
