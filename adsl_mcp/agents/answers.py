"""Reading model answers: JSON validated against a role's schema, programs from fences.

Every failure is an :class:`AnswerError` whose text tells the model what
was wrong and how to answer instead; the loop sends it back as is.
"""

from __future__ import annotations

import json
import re
from typing import Any

from pydantic import BaseModel, ValidationError

from adsl_mcp.agents.roles import Role

__all__ = ["AnswerError", "parse_answer", "extract_program", "extract_revision"]

_FENCE = re.compile(r"```([A-Za-z0-9_+-]*)[ \t]*\n(.*?)```", re.DOTALL)


class AnswerError(ValueError):
    """A model answer without the required shape; the message is addressed to the model."""


def _json_candidates(text: str) -> list[str]:
    """Fenced blocks first, then the outermost braces, then the whole text."""
    out = [body for lang, body in _FENCE.findall(text) if lang.lower() in ("", "json")]
    start, end = text.find("{"), text.rfind("}")
    if 0 <= start < end:
        out.append(text[start : end + 1])
    out.append(text)
    return out


def parse_answer(role: Role, text: str) -> BaseModel:
    """Validate a JSON answer against ``role.schema``."""
    assert role.schema is not None, f"role {role.name!r} answers with code, not JSON"
    data, problem = None, "the answer contains no JSON object"
    for candidate in _json_candidates(text):
        try:
            data = json.loads(candidate)
        except json.JSONDecodeError as exc:
            problem = f"the JSON does not parse ({exc})"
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
            "the JSON object does not match the schema:\n"
            + "\n".join(lines[:12])
            + "\nAnswer again with the corrected JSON object only."
        ) from None


def extract_program(text: str) -> str:
    """The program in a Coder answer: its fenced Python block.

    With several Python blocks, the last one that assigns ``scene`` wins
    (models sometimes quote a snippet before the program).
    """
    blocks = [body for lang, body in _FENCE.findall(text) if lang.lower() in ("python", "py", "")]
    blocks = [b for b in blocks if b.strip()]
    if not blocks:
        raise AnswerError(
            "the answer has no fenced Python block. Answer with the complete program in one ```python ... ``` block."
        )
    with_scene = [b for b in blocks if re.search(r"^\s*scene\s*=", b, re.MULTILINE)]
    return (with_scene or blocks)[-1].strip("\n") + "\n"


def _edits(text: str) -> list[dict[str, Any]] | None:
    for lang, body in _FENCE.findall(text):
        if lang.lower() not in ("json", ""):
            continue
        try:
            data = json.loads(body)
        except json.JSONDecodeError:
            continue
        if isinstance(data, dict) and isinstance(data.get("edits"), list):
            data = data["edits"]
        if isinstance(data, list) and all(isinstance(e, dict) and {"old", "new"} <= set(e) for e in data):
            return data
    return None


_LINE_NUMBER = re.compile(r"^ *\d+\| ?", re.MULTILINE)


def _unnumbered(text: str) -> str:
    """``text`` without the ``  12| `` prefixes of a numbered listing, when every line has one."""
    lines = text.splitlines()
    if lines and all(_LINE_NUMBER.match(line) for line in lines):
        return _LINE_NUMBER.sub("", text)
    return text


def extract_revision(text: str, program: str | None) -> str:
    """The Coder's new program: a Python block, or exact edits applied to ``program``.

    The Coder sees its program with line numbers; an edit that copied them
    along is read without them.
    """
    edits = _edits(text) if program is not None else None
    if edits is None:
        return extract_program(text)
    from adsl_mcp.edits import apply_edits
    from adsl_mcp.errors import UserError

    def plain(edit: dict[str, Any]) -> dict[str, str]:
        old, new = str(edit["old"]), str(edit["new"])
        if old not in program and _unnumbered(old) != old:
            old, new = _unnumbered(old), _unnumbered(new)
        return {"old": old, "new": new}

    try:
        return apply_edits(program, [plain(e) for e in edits])
    except UserError as exc:
        raise AnswerError(f"{exc} Answer with corrected edits or with the complete program.") from None
