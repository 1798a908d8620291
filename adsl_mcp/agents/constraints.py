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

__all__ = ["validate_constraint", "validate_constraints", "vocabulary_text"]

# Fields every kind accepts; left out of the per-kind lines to save tokens.
_COMMON = {"kind", "id", "tol", "severity", "description"}


def validate_constraint(item: Any, label: str, default_id: str) -> dict[str, Any]:
    """Validate one constraint with the checker's parser; give it ``default_id`` when it has no ``id``.

    Raises:
        ValueError: naming ``label`` and the checker's account of the problem.
    """
    from adsl.checks.schema import parse_constraint

    try:
        parse_constraint(item)
    except ValueError as exc:
        raise ValueError(f"{label}: {exc} (write a relation the vocabulary cannot express as plain "
                         "text in 'relations')") from None
    checked = dict(item)
    checked.setdefault("id", default_id)
    return checked


def validate_constraints(items: list[Any], *, field: str = "constraints") -> list[dict[str, Any]]:
    """:func:`validate_constraint` on each entry, labelled ``field[index]``."""
    return [validate_constraint(item, f"{field}[{i}]", f"{field[0]}{i + 1}-{item.get('kind') if isinstance(item, dict) else 'x'}")
            for i, item in enumerate(items)]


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
