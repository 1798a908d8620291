"""The five agent roles, their system prompts and their answer schemas.

Each role is a system prompt (a Markdown file whose first line is
``role: <name>``) plus, for every role but the Coder, a pydantic model that
its JSON answer must validate against. The Coder answers with one fenced
Python block instead.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

__all__ = [
    "Component",
    "ObjectPlan",
    "DebugDecision",
    "ImageCritique",
    "CodeCritique",
    "Role",
    "ROLES",
    "AnswerError",
    "parse_answer",
    "extract_program",
    "system_prompt",
]


class _Answer(BaseModel):
    # Models often add a stray key ("reasoning", "notes"); ignoring it is kinder
    # than a retry, and nothing downstream reads unknown keys.
    model_config = ConfigDict(extra="ignore")


class Component(_Answer):
    name: str = Field(min_length=1, description="part name, used as the part's name in the program")
    description: str = Field(min_length=1, description="shape, size and placement in words")


class ObjectPlan(_Answer):
    """The Planner's checkable specification of the asset."""

    object_name: str = Field(min_length=1)
    components: list[Component] = Field(min_length=1)
    relations: list[dict[str, Any]] = Field(
        default_factory=list,
        description="constraints in the shared vocabulary (kind + fields); checked on every execution",
    )
    critic_checklist: list[str] = Field(default_factory=list, description="criteria the critics verify")
    notes: list[str] = Field(
        default_factory=list, description="relations that the constraint vocabulary cannot express"
    )

    @field_validator("relations")
    @classmethod
    def _relations_are_constraints(cls, value: list[dict[str, Any]]) -> list[dict[str, Any]]:
        from adsl_mcp.agents.constraints import validate_constraints

        return validate_constraints(value)


class DebugDecision(_Answer):
    bug_description: str = Field(min_length=1)
    suggested_fix: str = Field(min_length=1)


class ImageCritique(_Answer):
    approved: bool
    observations: list[str] = Field(default_factory=list)
    required_changes: list[str] = Field(default_factory=list)


class CodeCritique(ImageCritique):
    image_critic_corrections: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _no_approval_with_changes(self) -> "CodeCritique":
        # An approval that still asks for changes is not an approval: the loop
        # would stop while the critic wants another revision.
        if self.approved and self.required_changes:
            self.approved = False
        return self


@dataclass(frozen=True)
class Role:
    """One agent role: its prompt file, answer schema and token budget."""

    name: str
    schema: type[BaseModel] | None  # None: answers with a Python block (Coder)
    reference: str  # DSL docs in its system prompt: full | summary | none
    max_tokens: int


ROLES: dict[str, Role] = {
    "planner": Role("planner", ObjectPlan, "full", 4096),
    "coder": Role("coder", None, "full", 8192),
    "debugger": Role("debugger", DebugDecision, "summary", 2048),
    "image_critic": Role("image_critic", ImageCritique, "none", 2048),
    "code_critic": Role("code_critic", CodeCritique, "summary", 2048),
}


class AnswerError(ValueError):
    """A model answer that does not have the required shape; the text tells the model how to fix it."""


_FENCE = re.compile(r"```([A-Za-z0-9_+-]*)[ \t]*\n(.*?)```", re.DOTALL)


def _json_candidates(text: str) -> list[str]:
    """Fenced blocks first, then the outermost braces, then the whole text."""
    out = [body for lang, body in _FENCE.findall(text) if lang.lower() in ("", "json")]
    start, end = text.find("{"), text.rfind("}")
    if 0 <= start < end:
        out.append(text[start : end + 1])
    out.append(text)
    return out


def parse_answer(role: Role, text: str) -> BaseModel:
    """Validate a JSON answer against ``role.schema``.

    Raises:
        AnswerError: with the JSON or schema error, phrased for the model.
    """
    assert role.schema is not None, f"role {role.name!r} answers with code, not JSON"
    data, problem = None, "the answer contains no JSON object"
    for candidate in _json_candidates(text):
        try:
            data = json.loads(candidate)
        except json.JSONDecodeError as exc:
            problem = f"the JSON does not parse: {exc}"
            continue
        if isinstance(data, dict):
            break
        problem, data = "the JSON is not an object", None
    if data is None:
        raise AnswerError(f"{problem}. Answer with one JSON object matching the schema.")
    try:
        return role.schema.model_validate(data)
    except ValidationError as exc:
        lines = [
            f"- {'.'.join(str(p) for p in err['loc']) or '(root)'}: {err['msg']}"
            for err in exc.errors(include_url=False)
        ]
        raise AnswerError(
            "the JSON object does not match the schema:\n" + "\n".join(lines[:12])
            + "\nAnswer again with the corrected JSON object only."
        ) from None


def extract_program(text: str) -> str:
    """The program from a Coder answer: its fenced Python block.

    When the answer holds several Python blocks, the last one that assigns
    ``scene`` wins (models sometimes quote a snippet before the program).

    Raises:
        AnswerError: when there is no Python block.
    """
    blocks = [body for lang, body in _FENCE.findall(text) if lang.lower() in ("python", "py", "")]
    if not blocks:
        raise AnswerError(
            "the answer has no fenced Python block. Answer with the complete program in one "
            "```python ... ``` block."
        )
    with_scene = [b for b in blocks if re.search(r"^\s*scene\s*=", b, re.MULTILINE)]
    program = (with_scene or blocks)[-1].strip("\n") + "\n"
    if not program.strip():
        raise AnswerError("the Python block is empty. Answer with the complete program.")
    return program


# -- system prompts ----------------------------------------------------------

PROMPT_DIR = Path(__file__).resolve().parent / "prompts"


@lru_cache(maxsize=None)
def prompt_template(role: str) -> str:
    """The role's prompt file text. The first line is always ``role: <role>``."""
    if role not in ROLES:
        raise ValueError(f"role {role!r} is not one of {sorted(ROLES)}")
    text = (PROMPT_DIR / f"{role}.md").read_text(encoding="utf-8")
    if text.splitlines()[:1] != [f"role: {role}"]:
        raise ValueError(f"{PROMPT_DIR / role}.md must start with the line 'role: {role}'")
    return text


def _schema_text(schema: type[BaseModel]) -> str:
    """A compact JSON schema of the answer, for the prompt."""
    js = schema.model_json_schema()
    return json.dumps(js, separators=(",", ":"))


@lru_cache(maxsize=32)
def system_prompt(role: str, *, articulated: bool = False, reference: str | None = None) -> str:
    """The role's system prompt: its template with the placeholders filled.

    Placeholders: ``{{reference}}`` (the DSL docs at the role's level, or
    ``reference`` when given), ``{{example}}`` (the worked example),
    ``{{articulation}}`` (joint guidance, or a note that the asset is rigid),
    ``{{answer_format}}`` (the JSON schema of the answer) and
    ``{{constraint_vocabulary}}``. The prompt is the same in every round, so
    providers can cache it.
    """
    from adsl_mcp.agents.reference import reference_for, worked_example

    spec = ROLES[role]
    text = prompt_template(role)
    values = {
        "reference": reference if reference is not None else reference_for(spec.reference, articulated),
        "example": worked_example(),
        "articulation": _articulation_text(role, articulated),
        "answer_format": _answer_format(spec),
        "constraint_vocabulary": _vocabulary_text() if "{{constraint_vocabulary}}" in text else "",
    }
    for key, value in values.items():
        text = text.replace("{{" + key + "}}", value)
    leftover = re.findall(r"\{\{(\w+)\}\}", text)
    if leftover:
        raise ValueError(f"prompt {role!r} has unknown placeholders {leftover}")
    return text.strip() + "\n"


def _answer_format(spec: Role) -> str:
    if spec.schema is None:
        return (
            "Answer with the complete program in exactly one ```python fenced block. "
            "Text outside the block is ignored."
        )
    return (
        "Answer with one JSON object (no prose around it) that matches this JSON schema:\n"
        + _schema_text(spec.schema)
    )


def _articulation_text(role: str, articulated: bool) -> str:
    if not articulated:
        return "The asset is rigid: do not add joints."
    return (prompt_section("articulation", role) or "").strip()


@lru_cache(maxsize=None)
def prompt_section(name: str, role: str) -> str | None:
    """A ``## <role>`` section of the shared ``<name>.md`` prompt fragment."""
    path = PROMPT_DIR / f"{name}.md"
    if not path.is_file():
        return None
    sections = re.split(r"^## ", path.read_text(encoding="utf-8"), flags=re.MULTILINE)
    for section in sections[1:]:
        title, _, body = section.partition("\n")
        if title.strip() == role:
            return body
    return None


def _vocabulary_text() -> str:
    from adsl_mcp.agents.constraints import vocabulary_text

    return vocabulary_text()
