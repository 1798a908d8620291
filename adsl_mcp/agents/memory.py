"""Selective memory: what each role sees in each round.

*Persistent* memory is the request (with its reference images) and the plan;
every role gets it, every round. *Transient* memory is only the latest
program and the latest feedback on it: older programs, old debugger output
and old renders are never sent again. The critics keep a short textual
record of their earlier verdicts so their advice stays consistent. A round's
images (:class:`Looks`) go to its critics (the Image Critic all of them, the
Code Critic the posed views or the reference pair it checks the program
against) and its rest views to the next Coder call only; the program carries
line numbers everywhere, the same for every role. An approving Code Critic's
observations and its overrulings reach the Coder too.

Each ``*_input`` method gives one role's prompt values (the placeholders of
its prompt file: request, plan, program, feedback, ...) and its user turn
(images and a one-line instruction).
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from adsl_mcp.agents.backends import ImagePart, Message
from adsl_mcp.agents.roles import CodeCritique, DebugDecision, ImageCritique, ObjectPlan

__all__ = ["CheckSummary", "Looks", "Memory", "RoleInput", "numbered", "program_diff"]

MAX_ERROR_CHARS = 3000  # a traceback beyond this is noise for the model
_DEFAULT = "default:"  # the id prefix of the checks every run gets
MAX_DIFF_CHARS = 1500  # the critics need what changed, not a second copy of the program


@dataclass
class CheckSummary:
    """The checker's verdicts, reduced to what a model needs to read."""

    passed: bool  # no error-severity verdict failed
    failing: list[dict[str, Any]] = field(default_factory=list)  # error severity
    warnings: list[dict[str, Any]] = field(default_factory=list)
    passed_count: int = 0
    summary: str = ""
    passing: list[dict[str, Any]] = field(default_factory=list)  # id, measured, expected (or message)
    size: list[float] | None = None  # the asset's overall box extent, x, y, z in metres

    def text(self, *, passes: bool = True, default_passes: bool = True) -> str:
        """The verdicts for a prompt: failures with messages and hints, warnings, and with
        ``passes`` the passed checks with their measured values (the default checks by name,
        with ``default_passes``)."""
        lines = [f"Checker: {self.passed_count} passed, {len(self.failing)} failed, {len(self.warnings)} warnings."]
        if self.size:
            lines.append("Overall size: " + " x ".join(f"{v:.3g}" for v in self.size) + " m (x, y, z).")
        hints: dict[str, str] = {}  # hint -> the first check that gave it
        for label, items in (("FAILED", self.failing), ("warning", self.warnings)):
            for v in items:
                name = v.get("id") or v.get("kind")
                line = f"- {label} [{name}] {v.get('message', '')}".rstrip()
                if v.get("measured") is not None and not any(ch.isdigit() for ch in v.get("message", "")):
                    line += f" (measured {_value(v['measured'])}, expected {v.get('expected', '?')})"
                if v.get("hint"):
                    first = hints.setdefault(v["hint"], name)
                    line += f" Hint: {v['hint']}" if first == name else f" Hint: as for [{first}]."
                lines.append(line)
        defaults = [str(v.get("id"))[len(_DEFAULT) :] for v in self.passing if str(v.get("id")).startswith(_DEFAULT)]
        own = [v for v in self.passing if not str(v.get("id")).startswith(_DEFAULT)]
        if passes and own:
            lines.append("Passed: " + "; ".join(_passed_text(v) for v in own) + ".")
        if passes and default_passes and defaults:
            lines.append("Default checks passed: " + _grouped(defaults) + ".")
        return "\n".join(lines)


def _value(x: Any) -> str:
    if isinstance(x, float):
        return f"{x + 0.0:.4g}" if x else "0"  # no "-0"
    if isinstance(x, list):
        return "[" + ", ".join(_value(v) for v in x) + "]"
    return str(x)


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3].rstrip() + "..."


def _passed_text(v: dict[str, Any]) -> str:
    """``id measured (expected)``, or the bare id when nothing was measured."""
    name = v.get("id") or v.get("kind")
    if v.get("measured") is not None:
        expected = f" ({_short(v['expected'], 40)})" if v.get("expected") else ""
        return f"{name} {_value(v['measured'])}{expected}"
    return str(name)


def _grouped(ids: list[str]) -> str:
    """``joint:lid``, ``joint:door`` -> ``joint (lid, door)``: each check kind named once."""
    groups: dict[str, list[str]] = {}
    for i in ids:
        kind, _, target = i.partition(":")
        groups.setdefault(kind, []).append(target)
    return ", ".join(
        k if targets == [""] else f"{k} ({', '.join(t for t in targets if t)})" for k, targets in groups.items()
    )


def numbered(source: str) -> str:
    """The program with line numbers, so errors and critiques can cite lines."""
    lines = source.splitlines()
    width = len(str(len(lines)))
    return "\n".join(f"{i:>{width}}| {line}" for i, line in enumerate(lines, 1))


def _clip(text: str, limit: int = MAX_ERROR_CHARS) -> str:
    if len(text) <= limit:
        return text
    head = limit // 3
    return text[:head] + "\n... [clipped] ...\n" + text[-(limit - head) :]


@dataclass
class RoleInput:
    """What one role call gets: its prompt's placeholder values and the user turn."""

    values: dict[str, str]
    messages: list[Message]


@dataclass
class Looks:
    """One round's images for the models: the 8-view grid at rest, the posed views of the
    moving joints, and the reference beside its matching view (each None when not made)."""

    grid: ImagePart
    posed: ImagePart | None = None
    poses: list[str] = field(default_factory=list)  # the posed tiles' captions, one per pose
    pair: ImagePart | None = None

    def parts(self, reference: list[ImagePart], *, grid: bool = True) -> list[str | ImagePart]:
        """The images with their captions; without ``grid`` the rest views are left out when there is
        another view to show (the Code Critic reads the program; the Image Critic reads the grid)."""
        grid = grid or (self.pair is None and self.posed is None)
        out: list[str | ImagePart] = []
        if self.pair is not None:
            out += [
                "The reference image (left) beside the matching view of the asset (right), both cropped "
                "to the object and padded to one aspect ratio:",
                self.pair,
            ]
        elif reference:
            out += [f"Reference images ({len(reference)}):", *reference]
        if grid:
            out += ["The renders (8 views at rest):", self.grid]
        if self.posed is not None:
            out += [
                "Posed views, one tile per pose, each taken where its motion shows (along a hinge's "
                "axis, across a slide): " + "; ".join(self.poses),
                self.posed,
            ]
        return out


def program_diff(old: str, new: str, limit: int = MAX_DIFF_CHARS) -> str:
    """A short unified diff of ``old`` to ``new`` (new line numbers in the hunk headers)."""
    lines = list(difflib.unified_diff(old.splitlines(), new.splitlines(), "reviewed", "now", n=1, lineterm=""))[2:]
    return _clip("\n".join(lines), limit) if lines else "(no change)"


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
    looks: Looks | None = None  # this round's images, for the critics
    coder_looks: Looks | None = None  # the last critiqued round's images, for the revising Coder
    reviewed: str | None = None  # the program the critics last reviewed (for the next round's diff)
    # the critics' textual record across rounds
    critic_log: list[str] = field(default_factory=list)
    corrections: list[str] = field(default_factory=list)
    # the Code Critic's accepted overrules, constraint id -> reason (they stay demoted for the run),
    # and the last round's refused ones (the Code Critic hears why)
    overruled: dict[str, str] = field(default_factory=dict)
    refused: list[str] = field(default_factory=list)

    # -- persistent context --------------------------------------------
    def plan_text(self, *, checklist_only: bool = False, constraints: bool = True) -> str:
        """The plan for a prompt; ``checklist_only`` gives the bare checklist items; without
        ``constraints`` the constraint objects are left out (a critic reads their verdicts)."""
        if self.plan is None:
            return "(no plan: judge against the request)"
        p = self.plan
        if checklist_only:
            return (
                "\n".join(f"- {c}" for c in p.critic_checklist)
                or f"(no checklist: judge `{p.object_name}` against the request)"
            )
        lines = [f"Plan for `{p.object_name}`.", "Components:"]
        for c in p.components:
            extra = ", ".join(x for x in (f"in {c.parent}" if c.parent else "", f"x{c.count}" if c.count else "") if x)
            lines.append(f"- {c.name}{f' ({extra})' if extra else ''}: {c.description}")
        words = [r for r in p.relations if isinstance(r, str)]
        if words:
            lines.append("Relations:")
            lines += [f"- {r}" for r in words]
        checks = p.checks() if constraints else []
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

    @property
    def reference_view(self) -> int:
        return (self.plan.reference_view if self.plan else None) or 0

    # -- transient state updates -----------------------------------------
    def set_program(self, program: str) -> None:
        self.program = program
        self.feedback = None
        self.rejected = None
        self.coder_looks = None

    def unusable_answer(self, reason: str) -> None:
        """The Coder's answer held no program: say why next round, keeping the feedback it missed."""
        self.rejected = reason

    def end_round(self) -> None:
        """The critics are done: their images go to the next Coder call only, then are dropped."""
        self.coder_looks, self.looks = self.looks, None
        self.reviewed = self.program

    # -- per-role inputs -------------------------------------------------
    def planner_input(self, camera: str | None = None) -> RoleInput:
        parts: list[str | ImagePart] = ["Write the plan for the request above."]
        if self.reference_images and camera:
            parts.append(camera)
        return RoleInput({"request": self.request}, [Message("user", parts + self._images("Reference images"))])

    def coder_input(self, round_no: int) -> RoleInput:
        if self.program is None:
            program = "(none yet: write the complete program)"
            feedback = "(none: first attempt)"
        else:
            program = (
                "Lines are numbered as the critics saw them; the numbers are not part of the "
                f"program.\n{numbered(self.program)}"
            )
            feedback = self.feedback or "(no feedback)"
        if self.rejected:
            feedback = f"Your last answer could not be used: {self.rejected}\n\n{feedback}"
        values = {"request": self.request, "plan": self.plan_text(), "program": program, "feedback": feedback}
        turn = f"Round {round_no} (of at most {self.max_rounds}). Answer in the format given above."
        if self.coder_looks is not None:  # the rest views; the critics' words cover the posed ones
            images = ["The 8 views at rest the critics saw of your latest program:", self.coder_looks.grid]
            images += self._images("Reference images")
        else:
            images = self._images("Reference images")
        return RoleInput(values, [Message("user", [turn, *images])])

    def debugger_input(self, error: str) -> RoleInput:
        assert self.program is not None
        values = {"request": self.request, "program": numbered(self.program), "error": _clip(error)}
        return RoleInput(values, [Message("user", ["Diagnose the failure above (program lines are numbered)."])])

    def _changes(self) -> str:
        if self.reviewed is None or self.program is None:
            return ""
        return f"Changed since the last review:\n{program_diff(self.reviewed, self.program)}"

    def image_critic_input(self, round_no: int, checks: CheckSummary) -> RoleInput:
        assert self.looks is not None
        earlier = []
        if self.critic_log:
            earlier.append("Your earlier reviews:\n" + "\n".join(self.critic_log))
        if self.corrections:
            earlier.append("Code Critic rulings (authoritative):\n" + "\n".join(f"- {c}" for c in self.corrections))
        if changes := self._changes():
            earlier.append(changes)
        values = {
            "round": str(round_no),
            "max_rounds": str(self.max_rounds),
            "request": self.request,
            "plan": self.plan_text(checklist_only=True),
            "checks": checks.text(default_passes=False),
            "feedback": "\n\n".join(earlier) or "(none: first review)",
        }
        return RoleInput(values, [Message("user", self.looks.parts(self.reference_images))])

    def code_critic_input(self, round_no: int, checks: CheckSummary, image: ImageCritique | None) -> RoleInput:
        assert self.program is not None and self.looks is not None
        review = image.model_dump_json() if image is not None else "(the Image Critic gave no usable review)"
        if self.refused:
            review += "\nYour earlier overrules that were refused:\n" + "\n".join(f"- {r}" for r in self.refused)
        program = numbered(self.program)
        if changes := self._changes():
            program += f"\n\n{changes}"
        values = {
            "request": self.request,
            "plan": self.plan_text(constraints=False),
            "program": program,
            "checks": checks.text(),
            "feedback": review,
        }
        turn = f"Round {round_no} (of at most {self.max_rounds}); program lines are numbered."
        return RoleInput(values, [Message("user", [turn, *self.looks.parts(self.reference_images, grid=False)])])

    # -- feedback from each stage ----------------------------------------
    def after_debug(self, error: str, decision: DebugDecision | None) -> None:
        text = f"It failed to run: {_clip(error.strip() or 'unknown error', 600)}"
        if decision is not None:
            text += f"\nDiagnosis: {decision.bug_description}\nFix: {decision.suggested_fix}"
        self.feedback = text

    def after_critique(
        self,
        round_no: int,
        checks: CheckSummary,
        image: ImageCritique | None,
        code: CodeCritique | None,
        rulings: Sequence[Any] = (),
    ) -> None:
        if image is not None:
            verdict = "approved" if image.approved else "; ".join(image.required_changes) or "revise"
            seen = f" (saw: {_short('; '.join(image.observations), 240)})" if image.observations else ""
            self.critic_log.append(f"- round {round_no}: {verdict}{seen}")
        self.corrections = list(code.image_critic_corrections) if code is not None else []
        lines = []
        if code is not None and code.required_changes:
            lines.append("Required changes:")
            lines += [f"- {c}" for c in code.required_changes]
        elif code is None and image is not None and image.required_changes:
            lines.append("Required changes:")
            lines += [f"- {c}" for c in image.required_changes]
        if image is not None and image.observations:
            lines.append("The Image Critic observed:")
            lines += [f"- {o}" for o in image.observations]
        if code is not None and code.observations:  # an approving critic's reading matters too
            lines.append("The Code Critic observed:")
            lines += [f"- {o}" for o in code.observations]
        if code is not None and code.image_critic_corrections:
            lines.append("The Code Critic overruled:")
            lines += [f"- {c}" for c in code.image_critic_corrections]
        accepted = [r for r in rulings if r.accepted]
        if accepted:
            lines.append("Constraints ruled mis-specified (now warnings; do not bend the asset to them):")
            lines += [f"- [{r.id}] {r.reason}" for r in accepted]
        self.refused = [r.text() for r in rulings if not r.accepted]
        if not checks.passed or checks.warnings:
            lines.append(checks.text(passes=False))  # the Coder fixes failures; the passes are for the critics
        self.feedback = "\n".join(lines) or "No changes requested."
