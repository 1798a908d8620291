"""The Planner's relations as checkable constraints.

The Planner writes its spatial relations in the checker's own vocabulary
(``adsl.checks``), so the very objects it emits are verified on every
execution. This module validates them at plan time, so a malformed relation
goes back to the Planner rather than to the checker, and renders the
vocabulary compactly for the Planner's prompt.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

__all__ = ["validate_constraints", "vocabulary_text"]

# Fields every kind accepts; left out of the per-kind lines to save tokens.
_COMMON = {"kind", "id", "tol", "severity", "description"}


def validate_constraints(items: list[Any]) -> list[dict[str, Any]]:
    """Validate each relation with the checker's parser; give each an ``id``.

    Raises:
        ValueError: naming the relation's index and the checker's account of the problem.
    """
    from adsl.checks.schema import parse_constraint

    out: list[dict[str, Any]] = []
    for i, item in enumerate(items):
        try:
            parse_constraint(item)
        except ValueError as exc:
            raise ValueError(f"relations[{i}]: {exc} (put relations the vocabulary cannot express in 'notes')") from None
        checked = dict(item)
        checked.setdefault("id", f"r{i + 1}-{checked['kind']}")
        out.append(checked)
    return out


@lru_cache(maxsize=1)
def vocabulary_text() -> str:
    """One line per kind, ``- kind(required; optional ...)``, from the checker's JSON schema."""
    from adsl.checks.schema import constraint_schema

    schema = constraint_schema()
    defs = schema.get("$defs", {})
    variants = schema.get("oneOf") or schema.get("anyOf") or []
    lines = []
    for variant in variants:
        model = defs.get(variant.get("$ref", "").rsplit("/", 1)[-1], variant)
        props = model.get("properties", {})
        kind = props.get("kind", {}).get("const") or (props.get("kind", {}).get("enum") or ["?"])[0]
        required = [f for f in model.get("required", []) if f not in _COMMON]
        optional = [f for f in props if f not in _COMMON and f not in required]
        fields = ", ".join(required)
        if optional:
            fields += ("; " if fields else "") + "optional " + ", ".join(optional)
        lines.append(f"- {kind}({fields})")
    return "\n".join(lines)
