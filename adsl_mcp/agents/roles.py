"""The five agent roles: their answer schemas and their system prompts.

The role instructions are the project's one set of role prompts,
``adsl_mcp/prompts/<role>.md`` (also served as MCP prompts by the server):
a template whose first line is ``role: <name>``. The loop fills the
template's placeholders from its memory, puts the role line first, and
appends the JSON schema the answer must match (validated with the pydantic
models below). The Coder answers with a fenced Python block instead.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

__all__ = [
    "Component",
    "ObjectPlan",
    "PlannerAnswer",
    "DebugDecision",
    "ImageCritique",
    "CodeCritique",
    "Overrule",
    "Role",
    "ROLES",
    "SystemPrompt",
    "system_prompt",
]


class _Answer(BaseModel):
    # Models often add a stray key ("reasoning"); ignoring it is kinder than a
    # retry, and nothing downstream reads unknown keys.
    model_config = ConfigDict(extra="ignore")


class Component(_Answer):
    name: str = Field(min_length=1, description="part name, as the program names it")
    description: str = Field(min_length=1, description="shape, size in metres, placement, colour")
    parent: str | None = Field(None, description="the component it belongs to, if any")
    count: int | None = Field(None, ge=1, description="how many identical copies")


class ObjectPlan(_Answer):
    """The Planner's checkable specification of the asset."""

    object_name: str = Field(min_length=1)
    components: list[Component] = Field(min_length=1)
    relations: list[str | dict[str, Any]] = Field(
        default_factory=list,
        description=(
            "how components sit relative to each other, in words (notes that nothing checks); "
            "write each checkable rule once, in `constraints`"
        ),
    )
    constraints: list[dict[str, Any]] = Field(
        default_factory=list, description="constraints in the shared vocabulary, checked on every execution"
    )
    critic_checklist: list[str] = Field(default_factory=list, description="criteria the critics verify")
    reference_view: int | None = Field(
        None, ge=0, le=7, description="for a reference image: the render view (0-7) closest to its viewpoint"
    )

    @field_validator("relations")
    @classmethod
    def _checkable_relations(cls, value: list[str | dict[str, Any]]) -> list[str | dict[str, Any]]:
        # Older plans (and models that ignore the format) put constraint objects here: still checked.
        from adsl_mcp.agents.constraints import validate_constraint

        return [
            r if isinstance(r, str) else validate_constraint(r, f"relations[{i}]", f"r{i + 1}-{r.get('kind')}")
            for i, r in enumerate(value)
        ]

    @field_validator("constraints")
    @classmethod
    def _valid_constraints(cls, value: list[dict[str, Any]]) -> list[dict[str, Any]]:
        from adsl_mcp.agents.constraints import validate_constraints

        return validate_constraints(value, field="constraints")

    def checks(self) -> list[dict[str, Any]]:
        """Every constraint the plan states, each rule once: identical rules written twice (say as a
        relation and again as a constraint) are merged, so they are neither run nor counted twice."""
        from adsl_mcp.agents.constraints import merge_duplicates

        return merge_duplicates([*self.constraints, *(r for r in self.relations if isinstance(r, dict))])


class PlannerAnswer(ObjectPlan):
    """What the Planner must answer: a plan with at least one checkable constraint.

    A plan passed to critique_asset, or stood in for an edit, may have none (the
    default checks still run); a Planner's plan is where the asset's own checks
    come from, so one made of text alone goes back to the Planner.
    """

    @model_validator(mode="after")
    def _something_to_check(self) -> PlannerAnswer:
        if not self.checks():
            from adsl.checks.schema import KINDS

            raise ValueError(
                "the plan has nothing to check: no relation or constraint is a constraint object "
                "(plain-text relations are notes that nothing checks). Write the relations as constraint "
                'objects, e.g. {"kind": "contact", "a": "top", "b": "leg_*"}, with one of the kinds '
                f"{', '.join(KINDS)}; text may stay beside them as notes, but not on its own"
            )
        return self


def _as_list(value: Any) -> Any:
    """A lone string where a list of strings belongs is that one item."""
    return [value] if isinstance(value, str) else value


class DebugDecision(_Answer):
    bug_description: str = Field(min_length=1)
    suggested_fix: str = Field(min_length=1)

    @field_validator("suggested_fix", mode="before")
    @classmethod
    def _edits_as_text(cls, value: Any) -> Any:
        # The debugger prompt asks for {old, new} edits "when possible": keep them, as JSON text.
        return value if isinstance(value, str) else json.dumps(value)


class ImageCritique(_Answer):
    approved: bool
    observations: list[str] = Field(default_factory=list)
    required_changes: list[str] = Field(default_factory=list)

    _lists = field_validator("observations", "required_changes", mode="before")(_as_list)


class Overrule(_Answer):
    # The Code Critic's ruling that a failed plan constraint is itself wrong, not the asset (its
    # prompt says when; a docstring here would repeat that in every answer schema).
    id: str = Field(min_length=1)
    reason: str = Field(min_length=1)


class CodeCritique(ImageCritique):
    image_critic_corrections: list[str] = Field(default_factory=list)
    overrule: list[Overrule] = Field(default_factory=list)

    _corrections = field_validator("image_critic_corrections", mode="before")(_as_list)

    @field_validator("overrule", mode="before")
    @classmethod
    def _one_ruling(cls, value: Any) -> Any:
        return [value] if isinstance(value, dict) else value

    @model_validator(mode="after")
    def _no_approval_with_changes(self) -> CodeCritique:
        # An approval that still asks for changes is not one: the loop would
        # stop while the critic wants another revision.
        if self.approved and self.required_changes:
            self.approved = False
        return self


@dataclass(frozen=True)
class Role:
    """One agent role: its answer schema, DSL docs level and answer budget."""

    name: str
    schema: type[BaseModel] | None  # None: answers with a Python block (Coder)
    reference: str  # DSL docs in its prompt: coder | summary | critic | none (see adsl_mcp.agents.reference)
    max_tokens: int


ROLES: dict[str, Role] = {
    "planner": Role("planner", PlannerAnswer, "summary", 4096),
    "coder": Role("coder", None, "coder", 8192),
    "debugger": Role("debugger", DebugDecision, "summary", 2048),
    "image_critic": Role("image_critic", ImageCritique, "none", 2048),
    "code_critic": Role("code_critic", CodeCritique, "critic", 2048),
}

_RIGID = "This asset is rigid: add no joints."
_CODER_FORMAT = (
    "Answer format: the complete program in exactly one ```python fenced block (text outside it "
    "is ignored). This conversation has no tools: answer with text only."
)
_REVISING_FORMAT = (
    " Better, change your latest program with small exact edits instead of rewriting it: one ```json "
    'block holding a list [{"old": "...", "new": "..."}], each `old` copied exactly from the program and '
    "occurring in it exactly once. The `  12| ` prefixes of the listing are for citing lines only: never "
    "copy them into an edit."
)


def _untitled(node: Any) -> Any:
    """A JSON schema without pydantic's ``title`` keys (the property names say it already)."""
    if isinstance(node, dict):
        return {k: _untitled(v) for k, v in node.items() if not (k == "title" and isinstance(v, str))}
    if isinstance(node, list):
        return [_untitled(v) for v in node]
    return node


@cache
def _schema_text(schema: type[BaseModel]) -> str:
    return json.dumps(_untitled(schema.model_json_schema()), separators=(",", ":"))


def answer_format(role: str, revising: bool = False) -> str:
    spec = ROLES[role]
    if spec.schema is None:
        return _CODER_FORMAT + (_REVISING_FORMAT if revising else "")
    return "Answer format: one JSON object, no prose around it, matching this JSON schema:\n" + _schema_text(
        spec.schema
    )


class SystemPrompt(str):
    """A system prompt whose first ``stable`` characters are the same in every call of a role.

    The stable head (role line, DSL docs) comes first so providers can cache
    it as a prompt prefix; the per-call template follows.
    """

    stable: int

    def __new__(cls, head: str, tail: str) -> SystemPrompt:
        obj = super().__new__(cls, head + tail)
        obj.stable = len(head)
        return obj


_POINTER = "(given at the top of this prompt)"


def _docs_block(role: str, articulated: bool, revising: bool = False, program: str | None = None) -> str:
    from adsl_mcp.agents.reference import critic_reference, reference_for, uses_profile_solids, worked_example

    level = ROLES[role].reference
    if level == "none":
        return ""
    if level == "critic" and program is not None and not uses_profile_solids(program):
        return (
            f"# aDSL API summary (conventions, signatures, rules, pitfalls)\n\n{critic_reference(articulated, False)}"
        )
    if revising and level == "coder":  # it has applied the rules once: the signatures and rules remain
        level = "summary"
    title = {
        "coder": "aDSL reference (every rule and signature)",
        "summary": "aDSL API summary (conventions, signatures, rules, pitfalls)",
        "critic": "aDSL API summary (conventions, signatures, rules, pitfalls)",
    }[level]
    if role == "coder" and not revising and articulated:  # the joint examples are the ones to follow
        from adsl_mcp.agents.reference import coder_reference

        return f"# {title}, with its articulation examples\n\n{coder_reference(True, joint_examples=True).strip()}\n"
    block = f"# {title}\n\n{reference_for(level, articulated).strip()}\n"
    if role == "coder" and not revising:  # one whole program to follow; a revising Coder has its own
        block += f"\n# Worked example (its classes are illustrations; write your own)\n\n{worked_example().strip()}\n"
    if role == "planner":
        from adsl_mcp.agents.constraints import vocabulary_text

        block += (
            "\n# Constraint kinds and their fields\n\n`kind(required; optional ...)`, valid in "
            "`constraints` (and in `relations` when written as objects):\n" + vocabulary_text() + "\n"
        )
    return block


def system_prompt(
    role: str, values: Mapping[str, Any], *, articulated: bool = False, revising: bool = False
) -> SystemPrompt:
    """The role's system prompt: ``role: <name>``, the DSL docs at the role's level, then
    the role's prompt file filled with ``values``, then the answer format.

    The docs sit in the stable head (see :class:`SystemPrompt`); the template's own
    ``$dsl_reference`` / ``$dsl_example`` slots point there. A Coder ``revising`` its
    own program gets the API summary and no worked example.
    """
    from adsl_mcp.roles import load_prompt

    head = f"role: {role}\n\n" + _docs_block(role, articulated, revising, values.get("program")) + "\n---\n\n"
    example = _POINTER if role != "coder" or not revising else "(left out: you have written your program)"
    filled = {"dsl_reference": _POINTER, "dsl_example": example, **values}
    tail = [load_prompt(role).render(**filled).strip()]
    if role in ("planner", "coder") and not articulated:
        tail.append(_RIGID)
    tail.append(answer_format(role, revising))
    return SystemPrompt(head, "\n\n".join(tail) + "\n")
