"""The Code Critic's way out of a wrong plan: overruling a mis-specified constraint.

A plan can state a rule the request never asked for, or one the checker
reads differently from the Planner (``supported_by drawer body`` for a
drawer that hangs on runners). Without a way out the loop keeps asking the
Coder to bend a correct asset to the rule. The Code Critic may therefore
rule a *failed plan constraint* mis-specified, citing what was measured; the
loop then demotes it to a warning for the rest of the run, records the ruling
in the trace and the reply, and may stop when both critics approve.

What can never be overruled: the default checks (``default:`` ids, the
product's own floor under every asset), the checker's own failure, a
constraint that did not fail, and a ruling that cites no measurement.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, replace
from typing import Any

from adsl_mcp.agents.memory import CheckSummary
from adsl_mcp.agents.roles import Overrule

__all__ = ["Ruling", "rule", "demote", "DEFAULT_PREFIX"]

DEFAULT_PREFIX = "default:"
_MEASURED = re.compile(r"\d")  # a reason grounded in geometry names a number


@dataclass(frozen=True)
class Ruling:
    id: str
    reason: str
    round: int
    accepted: bool
    refused_because: str = ""

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    def text(self) -> str:
        if self.accepted:
            return f"overruled: {self.id}: {self.reason} (round {self.round})"
        return f"overrule of {self.id} refused: {self.refused_because}"


def rule(overrules: Iterable[Overrule], checks: CheckSummary, round_no: int) -> list[Ruling]:
    """Accept or refuse each of the Code Critic's overrules against this round's verdicts."""
    failing = [str(v.get("id")) for v in checks.failing]
    out = []
    for o in overrules:
        cid, reason = o.id.strip(), o.reason.strip()
        why = ""
        if cid.startswith(DEFAULT_PREFIX) or cid == "checker":
            why = "the default checks can never be overruled; fix the asset"
        elif cid not in failing:
            why = f"no failed plan constraint has the id {cid!r} (failed: {', '.join(failing) or 'none'})"
        elif not _MEASURED.search(reason):
            why = "the reason must cite the measured values that show the constraint is wrong"
        out.append(Ruling(cid, reason, round_no, not why, why))
    return out


def demote(checks: CheckSummary, overruled: Mapping[str, str]) -> CheckSummary:
    """``checks`` with the failures of overruled constraints moved to the warnings, marked as such."""
    keep, moved = [], []
    for v in checks.failing:
        reason = overruled.get(str(v.get("id")))
        if reason is None or str(v.get("id")).startswith(DEFAULT_PREFIX):
            keep.append(v)
        else:
            said = f"; the checker said: {v['message']}" if v.get("message") else ""
            moved.append(
                {k: x for k, x in v.items() if k != "hint"}
                | {"message": f"overruled by the Code Critic ({reason}){said}"}
            )
    if not moved:
        return checks
    return replace(checks, failing=keep, warnings=[*moved, *checks.warnings], passed=not keep)
