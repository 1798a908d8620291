"""Limits and switches for the sandbox: one typed object, no module state."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator

GiB = 1 << 30
MiB = 1 << 20

_UNITS = {"k": 1 << 10, "m": MiB, "g": GiB, "t": 1 << 40}


def parse_bytes(value: Any, *, bare: int = 1) -> int:
    """``"2G"``, ``"512M"``, ``"1.5GiB"``, ``"100B"`` or a plain number -> bytes.

    A number without a unit counts ``bare`` bytes each (text only; an int
    or float is always bytes)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return int(value)
    match = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([kmgt]?)(i?b)?\s*", str(value).lower())
    if match is None or isinstance(value, bool):
        raise ValueError(f"memory size must be a number of bytes or like '2G' / '512M', got {value!r}")
    number, unit, suffix = match.groups()
    scale = _UNITS[unit] if unit else 1 if suffix else bare
    return int(float(number) * scale)


# The limits that can be set as text (environment variables here, flags in
# adsl_mcp.config): field -> variable.
LIMIT_VARIABLES = {
    "timeout": "ADSL_MCP_TIMEOUT",
    "memory": "ADSL_MCP_MEMORY",
    "max_output": "ADSL_MCP_MAX_OUTPUT",
    "max_parts": "ADSL_MCP_MAX_PARTS",
    "max_triangles": "ADSL_MCP_MAX_TRIANGLES",
}

# How each is written: what to give, bytes per bare number (sizes only; None
# for plain numbers), and the unit its bounds are shown in.
_TEXT_FORMS = {
    "timeout": ("a number of seconds", None, ""),
    "memory": ("MiB, or a size like '512M' or '2G'", MiB, " MiB"),
    "max_output": ("bytes, or a size like '64K' or '1M'", 1, " bytes"),
    "max_parts": ("a whole number of parts", None, ""),
    "max_triangles": ("a whole number of triangles", None, ""),
}

_BOUNDS = {
    "gt": ("more than", float.__gt__),
    "ge": ("at least", float.__ge__),
    "lt": ("less than", float.__lt__),
    "le": ("at most", float.__le__),
}


def parse_limit(field: str, text: str) -> float | int:
    """One limit written as text (a variable or a flag) -> the sandbox's value.

    Raises ValueError with the text and what would be valid; the caller
    puts the variable or flag name in front."""
    scale = _TEXT_FORMS[field][1]
    try:
        if scale is not None:
            value: float | int = parse_bytes(text, bare=scale)
        else:
            value = float(text) if field == "timeout" else int(text)
    except ValueError:
        kind = "a size" if scale else "a number" if field == "timeout" else "a whole number"
        raise ValueError(f"{text!r} is not {kind}: {valid_limit(field)}") from None
    if not all(check(float(value), bound) for _, check, bound in _bounds(field)):
        raise ValueError(f"{text!r} is out of range: {valid_limit(field)}")
    return value


def valid_limit(field: str) -> str:
    """What a valid value of a text-settable limit looks like, in words."""
    what, scale, unit = _TEXT_FORMS[field]
    bounds = " and ".join(f"{word} {_number(bound / (scale or 1))}" for word, _, bound in _bounds(field))
    return f"give {what}, {bounds}{unit}"


def _bounds(field: str) -> list[tuple[str, Any, float]]:
    """(words, check, bound) for each of the field's pydantic bounds."""
    found = []
    for rule in SandboxConfig.model_fields[field].metadata:
        for attr, (word, check) in _BOUNDS.items():
            if getattr(rule, attr, None) is not None:
                found.append((word, check, float(getattr(rule, attr))))
    return found


def _number(x: float) -> str:
    return str(int(x)) if x == int(x) else str(x)


class SandboxConfig(BaseModel):
    """How untrusted programs are run.

    Every limit applies to one program run. :meth:`from_env` reads them
    from ``ADSL_MCP_TIMEOUT`` (seconds), ``ADSL_MCP_MEMORY`` (MiB, or a size
    like ``2G``), ``ADSL_MCP_MAX_OUTPUT`` (bytes, or a size like ``64K``),
    ``ADSL_MCP_MAX_PARTS`` and ``ADSL_MCP_MAX_TRIANGLES``; explicit
    arguments win over them. Constructed directly, ``memory`` and
    ``max_output`` are bytes (or a size string).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    timeout: float = Field(30.0, gt=0, le=3600, description="wall-clock limit per run, seconds")
    memory: int = Field(2 * GiB, ge=256 * MiB, description="address-space limit per run, bytes")
    max_output: int = Field(
        1 * MiB, ge=1024, description="stdout+stderr kept per run, bytes; a run printing more is stopped"
    )
    max_parts: int = Field(10_000, ge=1, description="leaf parts allowed in one scene")
    max_triangles: int = Field(2_000_000, ge=1, description="triangles allowed in one scene, all parts together")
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

    @field_validator("memory", "max_output", mode="before")
    @classmethod
    def _byte_units(cls, value: Any) -> int:
        return parse_bytes(value)

    @classmethod
    def from_env(cls, env: Mapping[str, str] | None = None, **overrides: Any) -> SandboxConfig:
        """Defaults, then the ``ADSL_MCP_*`` limit variables, then ``overrides``
        (``None`` values ignored). A variable that an override replaces is not read."""
        env = os.environ if env is None else env
        overrides = {k: v for k, v in overrides.items() if v is not None}
        values: dict[str, Any] = {}
        for field, variable in LIMIT_VARIABLES.items():
            text = env.get(variable, "").strip()
            if text and field not in overrides:
                try:
                    values[field] = parse_limit(field, text)
                except ValueError as exc:
                    raise ValueError(f"{variable}={exc}") from None
        return cls(**values, **overrides)

    @property
    def max_result(self) -> int:
        """Largest encoded scene accepted from a child, bytes (worst case:
        three unshared float64 vertices and one int32 face row per triangle,
        plus the most picture bytes a scene may hold)."""
        from adsl.pictures import MAX_PICTURE_BYTES

        return self.max_triangles * 96 + self.max_parts * 2048 + MiB + MAX_PICTURE_BYTES
