"""Selective memory: what each role sees in each round.

*Persistent* memory is the request (with its reference images) and the plan;
every role gets it, every round. *Transient* memory is only the latest
program and the latest feedback on it: older programs, old debugger output
and old renders are never sent again. The critics keep a short textual
record of their earlier verdicts so their advice stays consistent, and the
renders of a round are dropped when the round ends.

Each ``*_input`` method gives one role's prompt values (the placeholders of
its prompt file: request, plan, program, feedback, ...) and its user turn
(images and a one-line instruction).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

from adsl_mcp.agents.backends import ImagePart, Message
from adsl_mcp.agents.roles import CodeCritique, DebugDecision, ImageCritique, ObjectPlan

__all__ = ["CheckSummary", "Memory", "RoleInput", "numbered"]

MAX_ERROR_CHARS = 3000  # a traceback beyond this is noise for the model


@dataclass
class CheckSummary:
    """The checker's verdicts, reduced to what a model needs to read."""

    passed: bool  # no error-severity verdict failed
    failing: list[dict[str, Any]] = field(default_factory=list)  # error severity
    warnings: list[dict[str, Any]] = field(default_factory=list)
    passed_count: int = 0
    summary: str = ""

    def text(self) -> str:
        lines = [f"Checker: {self.passed_count} passed, {len(self.failing)} failed, "
                 f"{len(self.warnings)} warnings."]
        for label, items in (("FAILED", self.failing), ("warning", self.warnings)):
            for v in items:
                line = f"- {label} [{v.get('id') or v.get('kind')}] {v.get('message', '')}".rstrip()
                if v.get("hint"):
                    line += f" Hint: {v['hint']}"
                lines.append(line)
        return "\n".join(lines)


def numbered(source: str) -> str:
    """The program with line numbers, so errors and critiques can cite lines."""
    return "\n".join(f"{i:4d}| {line}" for i, line in enumerate(source.splitlines(), 1))


def _clip(text: str, limit: int = MAX_ERROR_CHARS) -> str:
    if len(text) <= limit:
        return text
    head = limit // 3
    return text[:head] + "\n... [clipped] ...\n" + text[-(limit - head):]


@dataclass
class RoleInput:
    """What one role call gets: its prompt's placeholder values and the user turn."""

    values: dict[str, str]
    messages: list[Message]


@dataclass
class Memory:
    request: str
    max_rounds: int
    reference_images: list[ImagePart] = field(default_factory=list)
    plan: ObjectPlan | None = None
    articulated: bool = False
    # transient working state: only the latest of each
    program: str | None = None
    feedback: str | None = None
    rejected: str | None = None  # why the Coder's last answer held no usable program
    renders: ImagePart | None = None
    # the critics' textual record across rounds
    critic_log: list[str] = field(default_factory=list)
    corrections: list[str] = field(default_factory=list)

    # -- persistent context --------------------------------------------
    def plan_text(self, *, checklist_only: bool = False) -> str:
        if self.plan is None:
            return "(no plan: judge against the request)"
        p = self.plan
        lines = [f"Plan for `{p.object_name}`."]
        if not checklist_only:
            lines.append("Components:")
            for c in p.components:
                extra = ", ".join(x for x in (f"in {c.parent}" if c.parent else "",
                                             f"x{c.count}" if c.count else "") if x)
                lines.append(f"- {c.name}{f' ({extra})' if extra else ''}: {c.description}")
            words = [r for r in p.relations if isinstance(r, str)]
            if words:
                lines.append("Relations:")
                lines += [f"- {r}" for r in words]
            checks = p.checks()
            if checks:
                lines.append("Constraints (checked on every run):")
                lines += [f"- {json.dumps(c, separators=(',', ':'))}" for c in checks]
        if p.critic_checklist:
            lines.append("Checklist:")
            lines += [f"- {c}" for c in p.critic_checklist]
        return "\n".join(lines)

    def _images(self, intro: str) -> list[str | ImagePart]:
        if not self.reference_images:
            return []
        return [f"{intro} ({len(self.reference_images)}):", *self.reference_images]

    # -- transient state updates -----------------------------------------
    def set_program(self, program: str) -> None:
        self.program = program
        self.feedback = None
        self.rejected = None

    def unusable_answer(self, reason: str) -> None:
        """The Coder's answer held no program: say why next round, keeping the feedback it missed."""
        self.rejected = reason

    def end_round(self) -> None:
        """Drop the data-heavy state of the finished round."""
        self.renders = None

    # -- per-role inputs -------------------------------------------------
    def planner_input(self) -> RoleInput:
        parts: list[str | ImagePart] = ["Write the plan for the request above."]
        return RoleInput({"request": self.request}, [Message("user", parts + self._images("Reference images"))])

    def coder_input(self, round_no: int) -> RoleInput:
        if self.program is None:
            feedback = "(first attempt: write the complete program)"
            images = self._images("Reference images")
        else:
            feedback = (f"Your latest program:\n```python\n{self.program.rstrip()}\n```\n\n"
                        f"{self.feedback or '(no feedback)'}")
            images = []
        if self.rejected:
            feedback = f"Your last answer could not be used: {self.rejected}\n\n{feedback}"
        values = {"request": self.request, "plan": self.plan_text(), "feedback": feedback}
        turn = f"Round {round_no} of {self.max_rounds}. Answer in the format given above."
        return RoleInput(values, [Message("user", [turn, *images])])

    def debugger_input(self, error: str) -> RoleInput:
        assert self.program is not None
        values = {"request": self.request, "program": numbered(self.program), "error": _clip(error)}
        return RoleInput(values, [Message("user", ["Diagnose the failure above (program lines are numbered)."])])

    def image_critic_input(self, round_no: int, checks: CheckSummary) -> RoleInput:
        assert self.renders is not None
        earlier = []
        if self.critic_log:
            earlier.append("Your earlier reviews:\n" + "\n".join(self.critic_log))
        if self.corrections:
            earlier.append("Code Critic rulings (authoritative):\n" + "\n".join(f"- {c}" for c in self.corrections))
        values = {"round": str(round_no), "max_rounds": str(self.max_rounds), "request": self.request,
                  "plan": self.plan_text(checklist_only=True), "checks": checks.text(),
                  "feedback": "\n\n".join(earlier) or "(none: first review)"}
        parts: list[str | ImagePart] = [*self._images("Reference images"), "The renders:", self.renders]
        return RoleInput(values, [Message("user", parts)])

    def code_critic_input(self, round_no: int, checks: CheckSummary, image: ImageCritique | None) -> RoleInput:
        assert self.program is not None and self.renders is not None
        review = image.model_dump_json() if image is not None else "(the Image Critic gave no usable review)"
        values = {"request": self.request, "plan": self.plan_text(), "program": numbered(self.program),
                  "checks": checks.text(), "feedback": review}
        turn = f"Round {round_no} of {self.max_rounds} (program lines are numbered). The renders:"
        return RoleInput(values, [Message("user", [turn, self.renders])])

    # -- feedback from each stage ----------------------------------------
    def after_debug(self, error: str, decision: DebugDecision | None) -> None:
        text = f"It failed to run: {_clip(error.strip() or 'unknown error', 600)}"
        if decision is not None:
            text += f"\nDiagnosis: {decision.bug_description}\nFix: {decision.suggested_fix}"
        self.feedback = text

    def after_critique(self, round_no: int, checks: CheckSummary, image: ImageCritique | None,
                       code: CodeCritique | None) -> None:
        if image is not None:
            verdict = "approved" if image.approved else "; ".join(image.required_changes) or "revise"
            self.critic_log.append(f"- round {round_no}: {verdict}")
        self.corrections = list(code.image_critic_corrections) if code is not None else []
        lines = []
        if code is not None and code.required_changes:
            lines.append("Required changes:")
            lines += [f"- {c}" for c in code.required_changes]
        elif code is None and image is not None and image.required_changes:
            lines.append("Required changes:")
            lines += [f"- {c}" for c in image.required_changes]
        if not checks.passed or checks.warnings:
            lines.append(checks.text())
        self.feedback = "\n".join(lines) or "No changes requested."
