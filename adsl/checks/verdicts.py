"""What a check run returns: one :class:`Verdict` per constraint or default check, and the :class:`Report`."""

from __future__ import annotations

from pydantic import BaseModel, Field

from adsl.checks.constraint_fields import Severity

__all__ = ["Report", "Verdict"]


class Verdict(BaseModel):
    """The outcome of one constraint or default check."""

    id: str | None = None
    kind: str
    passed: bool
    severity: Severity = "error"
    measured: float | int | list[float] | None = None
    expected: str | None = None
    parts: list[str] = Field(default_factory=list)
    message: str
    hint: str | None = None
    # The repair as code: statements to append to the program after its ``scene = ...`` line
    # (they edit ``scene`` in place with move_part / resize_part / joint fields). None: no safe fix.
    fix: str | None = None


class Report(BaseModel):
    """Every verdict of one check run; ``passed`` ignores failed warnings."""

    passed: bool
    verdicts: list[Verdict]
    summary: str

    @property
    def failures(self) -> list[Verdict]:
        """Failed verdicts, errors first."""
        bad = [v for v in self.verdicts if not v.passed]
        return sorted(bad, key=lambda v: v.severity != "error")

    @classmethod
    def from_verdicts(cls, verdicts: list[Verdict]) -> Report:
        errors = [v for v in verdicts if not v.passed and v.severity == "error"]
        warnings = [v for v in verdicts if not v.passed and v.severity == "warning"]
        ok = len(verdicts) - len(errors) - len(warnings)
        summary = f"{ok}/{len(verdicts)} checks passed"
        if errors:
            summary += f"; {len(errors)} error{'s' if len(errors) != 1 else ''}: " + "; ".join(
                v.message.rstrip(".") for v in errors[:3]
            )
            if len(errors) > 3:
                summary += f"; ... {len(errors) - 3} more"
        if warnings:
            summary += f"; {len(warnings)} warning{'s' if len(warnings) != 1 else ''}"
        return cls(passed=not errors, verdicts=verdicts, summary=summary)
