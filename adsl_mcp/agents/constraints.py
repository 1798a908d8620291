"""The Planner's relations as checkable constraints.

The Planner writes its spatial relations in the checker's own vocabulary
(``adsl.checks``), so the very objects it emits are verified on every
execution. This module validates them at plan time, so a malformed relation
goes back to the Planner rather than to the checker, and renders the
vocabulary compactly for the Planner's prompt.
"""

from __future__ import annotations

import json
from functools import lru_cache
from typing import Any

__all__ = ["merge_duplicates", "validate_constraint", "validate_constraints", "vocabulary_text"]

# Fields every kind accepts; left out of the per-kind lines to save tokens.
_COMMON = {"kind", "id", "tol", "severity", "description"}
_LABELS = ("id", "description", "severity")  # what may differ between two copies of one rule


def validate_constraint(item: Any, label: str, default_id: str) -> dict[str, Any]:
    """Validate one constraint with the checker's parser; give it ``default_id`` when it has no ``id``.

    Raises:
        ValueError: naming ``label`` and the checker's account of the problem.
    """
    from adsl.checks.schema import parse_constraint

    try:
        parse_constraint(item)
    except ValueError as exc:
        raise ValueError(
            f"{label}: {exc} (write a relation the vocabulary cannot express as plain text in 'relations')"
        ) from None
    checked = dict(item)
    checked.setdefault("id", default_id)
    return checked


def validate_constraints(items: list[Any], *, field: str = "constraints") -> list[dict[str, Any]]:
    """:func:`validate_constraint` on each entry, labelled ``field[index]``."""
    return [
        validate_constraint(
            item, f"{field}[{i}]", f"{field[0]}{i + 1}-{item.get('kind') if isinstance(item, dict) else 'x'}"
        )
        for i, item in enumerate(items)
    ]


def merge_duplicates(constraints: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The constraints with every rule once: entries equal in all but id, description and
    severity merge into the first, which becomes an error if any copy was one."""
    from adsl.checks.schema import parse_constraint

    kept: dict[str, dict[str, Any]] = {}
    for c in constraints:
        model = parse_constraint(c)
        key = model.model_dump_json(exclude=set(_LABELS))
        if key not in kept:
            kept[key] = dict(c)
        elif c.get("severity", "error") == "error":
            kept[key].pop("severity", None)
    return list(kept.values())


_SELECTOR = "path selector"  # how the checker's schema describes a part selector
_SIGNED = "signed axis"
_VOLUME_FIELDS = {"max_volume"}  # the other numbers are lengths, or joint values where a pose is named,
_TIME_FIELDS = {"seconds"}  # ... or angles (names ending in _deg) and times
_POSE_WORDS = {"upper", "lower", "rest"}


def _alternatives(prop: dict[str, Any]) -> list[dict[str, Any]]:
    """The non-null alternatives of a field, its fixed string values (enums, consts) as one enum."""
    alts = [p for p in prop.get("anyOf", [prop]) if p.get("type") != "null"]
    words = [v for p in alts for v in p.get("enum", [p["const"]] if "const" in p else [])]
    rest = [p for p in alts if "enum" not in p and "const" not in p]
    if not words:
        return rest
    first = next(p for p in alts if "enum" in p or "const" in p)
    return [{**{k: v for k, v in first.items() if k != "const"}, "enum": words}, *rest]


def _type_text(name: str, prop: dict[str, Any]) -> str:
    """A field's accepted values in a few words: enums listed, numbers with their unit."""
    out = []
    for p in _alternatives(prop):
        desc = p.get("description", "") or prop.get("description", "")
        if "enum" in p and desc.startswith(_SIGNED):
            out.append("signed axis")
        elif "enum" in p:
            out.append("|".join(f'"{v}"' for v in p["enum"]))
        elif p.get("type") == "array" and "prefixItems" in p:
            out.append("[x, y, z] vector" if len(p["prefixItems"]) == 3 else "[lower, upper] pair")
        elif p.get("type") == "array":
            items = p.get("items", {})
            out.append(f"list of {'|'.join(map(repr, items.get('enum', []))) or 'values'}".replace("'", '"'))
        elif p.get("type") == "string" and desc.startswith(_SELECTOR):
            out.append("selector")
        elif p.get("type") == "integer":
            lo, hi = p.get("minimum"), p.get("maximum")
            out.append("integer" + (f" {lo}..{hi}" if hi is not None else f" >= {lo}" if lo is not None else ""))
        elif p.get("type") == "number":
            words = {str(v) for a in _alternatives(prop) for v in a.get("enum", [])}
            unit = (
                prop.get("x-unit")
                or p.get("x-unit")
                or (
                    "m³"
                    if name in _VOLUME_FIELDS
                    else "degrees"
                    if name.endswith("_deg")
                    else "s"
                    if name in _TIME_FIELDS
                    else "joint value: rad (revolute) or m (prismatic)"
                    if words & _POSE_WORDS
                    else "m"
                )
            )
            out.append(f"number, {unit}")
        else:
            out.append(p.get("type", "value"))
    return " or ".join(out)


def _note(prop: dict[str, Any]) -> str:
    """The field's own description, unless it only restates the type."""
    desc = prop.get("description") or next(
        (p.get("description") for p in _alternatives(prop) if p.get("description")), ""
    )
    if desc.startswith((_SELECTOR, _SIGNED)):
        return ""
    return desc.removeprefix("extension: ")


def _field_text(name: str, prop: dict[str, Any], required: bool) -> str:
    bits = [_type_text(name, prop)]
    if not required and prop.get("default") is not None:
        bits.append(f"default {json.dumps(prop['default'], ensure_ascii=False)}")
    if note := _note(prop):
        bits.append(note)
    return f"{name} ({'; '.join(bits)})"


@lru_cache(maxsize=1)
def vocabulary_text() -> str:
    """Every constraint kind with its fields, accepted values, units and defaults, generated from
    the checker's own JSON schema (``adsl.checks.schema``), so the prompt cannot drift from it.

    One line per kind: ``- kind(required; optional): what it checks``, then the fields every kind
    takes and the legend of the value names used.
    """
    from adsl.checks.schema import constraint_schema

    schema = constraint_schema()
    defs = schema.get("$defs", {})
    variants = schema.get("oneOf") or schema.get("anyOf") or []
    lines, common, legend = [], {}, {}
    for variant in variants:
        model = defs.get(variant.get("$ref", "").rsplit("/", 1)[-1], variant)
        props = model.get("properties", {})
        kind = props.get("kind", {}).get("const") or (props.get("kind", {}).get("enum") or ["?"])[0]
        needed = set(model.get("required", []))
        required = [_field_text(f, props[f], True) for f in props if f in needed and f not in _COMMON]
        optional = [_field_text(f, props[f], False) for f in props if f not in needed and f not in _COMMON]
        for f in _COMMON - {"kind"}:
            common.setdefault(f, props.get(f))
        for p in (q for prop in props.values() for q in _alternatives(prop)):
            desc = p.get("description", "")
            if desc.startswith(_SELECTOR):
                legend.setdefault("selector", desc.split(":", 1)[-1].strip())
            elif desc.startswith(_SIGNED):
                values = "|".join(f'"{v}"' for v in p.get("enum", []))
                legend.setdefault("signed axis", f"{values}; {desc.split(';', 1)[-1].strip()}")
        fields = "; ".join(x for x in (", ".join(required), "optional " + ", ".join(optional) if optional else "") if x)
        doc = " ".join((model.get("description") or "").replace("``", "`").split())
        lines.append(f"- {kind}({fields})" + (f": {doc}" if doc else ""))
    shared = [_field_text(f, p, False) for f, p in common.items() if p]
    lines.append("Every kind also takes " + ", ".join(sorted(shared)) + ".")
    lines += [f"A {name} is {desc}." for name, desc in sorted(legend.items())]
    return "\n".join(lines)
