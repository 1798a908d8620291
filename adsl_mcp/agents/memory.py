"""Selective memory: what each role sees in each round.

*Persistent* memory is the request (with its reference images) and the plan;
every role gets it, every round. *Transient* memory is only the latest
program and the latest feedback on it: older programs, old debugger output
and old renders are never sent again. The critics keep a short textual
record of their earlier verdicts so their advice stays consistent, and the
renders of a round are dropped when the round ends.

Each ``*_input`` function builds one role's user message from the memory;
the system prompt (role instructions, DSL reference) is added by the caller.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

from adsl_mcp.agents.backends import ImagePart, Message
from adsl_mcp.agents.roles import CodeCritique, DebugDecision, ImageCritique, ObjectPlan

__all__ = ["CheckSummary", "Memory", "numbered"]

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
class Memory:
    request: str
    max_rounds: int
    reference_images: list[ImagePart] = field(default_factory=list)
    plan: ObjectPlan | None = None
    articulated: bool = False
    # transient working state: only the latest of each
    program: str | None = None
    feedback: str | None = None
    renders: ImagePart | None = None
    # the critics' textual record across rounds
    critic_log: list[str] = field(default_factory=list)
    corrections: list[str] = field(default_factory=list)

    # -- persistent context --------------------------------------------
    def plan_text(self, *, checklist_only: bool = False) -> str:
        if self.plan is None:
            return ""
        p = self.plan
        lines = [f"Plan for `{p.object_name}`."]
        if not checklist_only:
            lines.append("Components:")
            lines += [f"- {c.name}: {c.description}" for c in p.components]
            if p.relations:
                lines.append("Relations (checked on every run):")
                lines += [f"- {json.dumps(r, separators=(',', ':'))}" for r in p.relations]
            if p.notes:
                lines.append("Notes:")
                lines += [f"- {n}" for n in p.notes]
        if p.critic_checklist:
            lines.append("Checklist:")
            lines += [f"- {c}" for c in p.critic_checklist]
        return "\n".join(lines)

    def _persistent(self, *, checklist_only: bool = False) -> list[str]:
        parts = [f"Request:\n{self.request}"]
        plan = self.plan_text(checklist_only=checklist_only)
        if plan:
            parts.append(plan)
        return parts

    # -- transient state updates -----------------------------------------
    def set_program(self, program: str) -> None:
        self.program = program
        self.feedback = None

    def end_round(self) -> None:
        """Drop the data-heavy state of the finished round."""
        self.renders = None

    # -- per-role inputs -------------------------------------------------
    def planner_input(self) -> list[Message]:
        parts: list[str | ImagePart] = [f"Request:\n{self.request}"]
        if self.reference_images:
            parts.append(f"{len(self.reference_images)} reference image(s) follow.")
            parts += self.reference_images
        return [Message("user", parts)]

    def coder_input(self, round_no: int) -> list[Message]:
        parts: list[str | ImagePart] = list(self._persistent())
        if self.program is None:
            parts.append("Write the complete program for this plan.")
            if self.reference_images:
                parts.append("Reference image(s):")
                parts += self.reference_images
        else:
            parts.append(f"Your latest program:\n```python\n{self.program.rstrip()}\n```")
            parts.append(f"Feedback on it:\n{self.feedback or '(none)'}")
            parts.append("Answer with the complete revised program.")
        parts.append(f"Round {round_no} of {self.max_rounds}.")
        return [Message("user", parts)]

    def debugger_input(self, error: str) -> list[Message]:
        assert self.program is not None
        return [Message("user", self._persistent(checklist_only=True) + [
            f"Program:\n{numbered(self.program)}",
            f"Execution failed:\n{_clip(error)}",
        ])]

    def image_critic_input(self, round_no: int, checks: CheckSummary) -> list[Message]:
        assert self.renders is not None
        parts: list[str | ImagePart] = self._persistent(checklist_only=True)
        parts.append(f"Round {round_no} of {self.max_rounds}.")
        if self.critic_log:
            parts.append("Your earlier reviews:\n" + "\n".join(self.critic_log))
        if self.corrections:
            parts.append("Code Critic corrections (authoritative):\n"
                         + "\n".join(f"- {c}" for c in self.corrections))
        parts.append(checks.text())
        if self.reference_images:
            parts.append("Reference image(s):")
            parts += self.reference_images
        parts += ["Renders:", self.renders]
        return [Message("user", parts)]

    def code_critic_input(self, round_no: int, checks: CheckSummary, image: ImageCritique | None) -> list[Message]:
        assert self.program is not None and self.renders is not None
        parts: list[str | ImagePart] = self._persistent()
        parts.append(f"Round {round_no} of {self.max_rounds}.")
        parts.append(f"Program:\n{numbered(self.program)}")
        parts.append(checks.text())
        review = image.model_dump_json() if image is not None else "(the Image Critic gave no usable review)"
        parts.append(f"Image Critic review:\n{review}")
        parts += ["Renders:", self.renders]
        return [Message("user", parts)]

    # -- feedback from each stage ----------------------------------------
    def after_debug(self, error: str, decision: DebugDecision | None) -> None:
        first_line = error.strip().splitlines()[-1] if error.strip() else "unknown error"
        text = f"The program failed to run: {_clip(first_line, 400)}"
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
