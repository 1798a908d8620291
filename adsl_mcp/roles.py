"""Role prompts (the files in ``adsl_mcp/prompts/``) and their MCP registration.

Each ``prompts/<role>.md`` starts with a ``role: <name>`` line; the rest is a
``string.Template`` body with ``$placeholders`` (``$request``, ``$plan``,
``$program``, ``$error``, ``$checks``, ``$feedback``, ``$round``,
``$max_rounds``, ``$dsl_reference``, ``$dsl_example``). The agent loop reads
the same files through :func:`load_prompt`.
"""

from __future__ import annotations

import string
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Annotated

from pydantic import Field

__all__ = ["PromptTemplate", "load_prompt", "prompt_names", "register", "ROLES"]

ROLES = ("planner", "coder", "debugger", "image_critic", "code_critic", "workflow")
_DIR = Path(__file__).parent / "prompts"


@dataclass(frozen=True)
class PromptTemplate:
    role: str
    body: str

    def render(self, **values: object) -> str:
        """The prompt with placeholders filled; the DSL docs are filled in automatically."""
        values = {k: ("" if v is None else str(v)) for k, v in values.items()}
        if "$dsl_reference" in self.body and "dsl_reference" not in values:
            values["dsl_reference"] = _doc("reference")
        if "$dsl_example" in self.body and "dsl_example" not in values:
            values["dsl_example"] = _doc("example")
        return string.Template(self.body).safe_substitute(values)


def _doc(which: str) -> str:
    from adsl_mcp import docs

    try:
        return docs.reference() if which == "reference" else docs.example()
    except FileNotFoundError:
        return "(the DSL reference is not installed; call the get_dsl_reference tool)"


@cache
def load_prompt(role: str) -> PromptTemplate:
    path = _DIR / f"{role}.md"
    if not path.exists():
        raise KeyError(f"no prompt for role {role!r}; roles are {', '.join(prompt_names())}")
    first, _, body = path.read_text("utf-8").partition("\n")
    name = first.removeprefix("role:").strip()
    if not first.startswith("role:") or name != role:
        raise ValueError(f"{path} must start with 'role: {role}', got {first!r}")
    return PromptTemplate(role=name, body=body.lstrip("\n"))


def prompt_names() -> list[str]:
    return sorted(p.stem for p in _DIR.glob("*.md"))


Text = Annotated[str, Field(description="Free text")]


def register(mcp) -> None:
    """Add one MCP prompt per role."""
    from mcp.server.mcpserver import UserMessage

    def say(role: str, **values: object) -> list:
        return [UserMessage(load_prompt(role).render(**values))]

    @mcp.prompt(title="Planner: request to plan and constraints")
    def planner(request: Annotated[str, Field(description="What to model, in words.")]) -> list:
        """Turn a request into a part hierarchy, relations and checkable constraints."""
        return say("planner", request=request)

    @mcp.prompt(title="Coder: plan to aDSL program")
    def coder(
        request: Annotated[str, Field(description="What to model.")],
        plan: Annotated[str, Field(description="The planner's output.")] = "",
        feedback: Annotated[str, Field(description="Critic or debugger feedback to address.")] = "",
        program: Annotated[str, Field(description="The latest program, when revising.")] = "",
    ) -> list:
        """Write (or revise) an aDSL program for a request and plan."""
        return say(
            "coder",
            request=request,
            plan=plan,
            feedback=feedback,
            program=program or "(none yet: write the complete program)",
        )

    @mcp.prompt(title="Debugger: diagnose a failed program")
    def debugger(
        program: Annotated[str, Field(description="The program that failed.")],
        error: Annotated[str, Field(description="The error from run_program (type, line, message, hint).")],
        request: Annotated[str, Field(description="What the program should model.")] = "",
    ) -> list:
        """Find the bug in a failed aDSL program and propose exact edits."""
        return say("debugger", program=program, error=error, request=request)

    @mcp.prompt(title="Image critic: review renders")
    def image_critic(
        request: Annotated[str, Field(description="What was asked for.")],
        plan: Annotated[str, Field(description="The planner's checklist.")] = "",
        checks: Annotated[str, Field(description="check_constraints results.")] = "",
        feedback: Annotated[str, Field(description="Feedback from earlier rounds.")] = "",
        round: Annotated[str, Field(description="Current round number.")] = "1",
        max_rounds: Annotated[str, Field(description="Maximum rounds.")] = "3",
    ) -> list:
        """Compare the multi-view render with the request and checklist; name the worst problem."""
        return say(
            "image_critic",
            request=request,
            plan=plan,
            checks=checks,
            feedback=feedback,
            round=round,
            max_rounds=max_rounds,
        )

    @mcp.prompt(title="Code critic: verify feedback against the program")
    def code_critic(
        request: Annotated[str, Field(description="What was asked for.")],
        program: Annotated[str, Field(description="The current program.")],
        plan: Annotated[str, Field(description="The planner's output.")] = "",
        checks: Annotated[str, Field(description="check_constraints results.")] = "",
        feedback: Annotated[str, Field(description="The image critic's suggestions.")] = "",
    ) -> list:
        """Decide from the code which image-critic suggestions are real; approve or list changes."""
        return say("code_critic", request=request, program=program, plan=plan, checks=checks, feedback=feedback)

    @mcp.prompt(title="Workflow: drive Plan-Execute-Critic with these tools")
    def workflow(
        request: Annotated[str, Field(description="What to model.")],
        max_rounds: Annotated[str, Field(description="Revision rounds before stopping.")] = "4",
    ) -> list:
        """Step-by-step instructions for a host model to plan, run, check, look and revise."""
        return say("workflow", request=request, max_rounds=max_rounds)
