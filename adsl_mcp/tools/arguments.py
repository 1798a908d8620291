"""Rejected tool and prompt arguments, explained so an agent can fix its call.

The SDK reports a schema mismatch as pydantic's own text (a generated model
name, error codes, a link to pydantic's docs). These functions rewrite it
from the tool's input schema: which argument, what was sent, what it
accepts, and which given name was probably meant instead.
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable, Mapping
from typing import Any

from pydantic import ValidationError

__all__ = ["explain_tool_arguments", "explain_prompt_arguments", "explain_unknown"]

_TYPE_WORDS = {
    "string": "a string",
    "integer": "an integer",
    "number": "a number",
    "boolean": "true or false",
    "array": "a list",
    "object": "an object",
    "null": "null",
}


def explain_tool_arguments(
    tool: str, schema: Mapping[str, Any], arguments: Mapping[str, Any], error: ValidationError
) -> str:
    """One line per rejected argument, then the names the tool does not know."""
    properties = schema.get("properties", {})
    unknown = [name for name in arguments if name not in properties]
    missing = _missing(error)
    lines = [f"{tool} was called with invalid arguments:"]
    for problem in error.errors():
        loc = [str(part) for part in problem["loc"]]
        name = loc[0] if loc else "?"
        where = _path(loc)
        accepted = describe(_resolve(schema, properties.get(name, {}))) if len(loc) == 1 else None
        takes = f" It takes {accepted}." if accepted else ""
        if problem["type"] == "missing":
            guess = _closest(name, unknown) or (unknown[0] if len(unknown) == len(missing) == 1 else None)
            meant = f" (you passed `{guess}`: rename it to `{name}`)" if guess else ""
            lines.append(f"- `{where}` is required but missing{meant}.{takes}")
        else:
            message = problem["msg"][0].lower() + problem["msg"][1:]
            lines.append(f"- `{where}` = {_show(problem.get('input'))}: {message}.{takes}")
    renamed = len(unknown) == len(missing) == 1
    stray = [] if renamed else [name for name in unknown if _closest(name, missing) is None]
    if stray:
        lines.append(
            f"- not arguments of {tool}: {', '.join(f'`{n}`' for n in stray)}; "
            f"it takes {', '.join(f'`{n}`' for n in properties) or 'no arguments'}."
        )
    lines.append(f"Call {tool} again with these fixed; nothing was run or stored.")
    return "\n".join(lines)


def explain_prompt_arguments(prompt: str, arguments: Iterable[Any], given: Mapping[str, Any]) -> str | None:
    """Why a prompt cannot be rendered with ``given``, or None when it can.

    ``arguments`` are the prompt's declared arguments (``name``,
    ``description``, ``required``)."""
    declared = {arg.name: arg for arg in arguments}
    missing = [arg for arg in declared.values() if arg.required and arg.name not in given]
    if not missing:
        return None
    lines = [f"The `{prompt}` prompt needs more arguments:"]
    unknown = [n for n in given if n not in declared]
    for arg in missing:
        guess = _closest(arg.name, unknown) or (unknown[0] if len(unknown) == len(missing) == 1 else None)
        meant = f" (you passed `{guess}`: rename it)" if guess else ""
        about = f": {arg.description}" if arg.description else ""
        lines.append(f"- `{arg.name}` is required{meant}{about}")
    optional = [n for n, arg in declared.items() if not arg.required]
    if optional:
        lines.append(f"Optional: {', '.join(f'`{n}`' for n in optional)}.")
    return "\n".join(lines)


def explain_unknown(kind: str, name: str, known: Iterable[str]) -> str:
    """``Unknown tool 'x'``, the nearest real name, and the full list."""
    known = sorted(known)
    guess = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    meant = f" Did you mean `{guess[0]}`?" if guess else ""
    return f"Unknown {kind} {name!r}.{meant} The {kind}s are: {', '.join(known)}."


def describe(prop: Mapping[str, Any]) -> str | None:
    """A property schema in words: type or choices, range, default, meaning."""
    if not prop:
        return None
    words = _kind(prop)
    low, high = prop.get("minimum"), prop.get("maximum")
    if low is not None and high is not None:
        words += f" from {low} to {high}"
    elif low is not None:
        words += f" of at least {low}"
    elif high is not None:
        words += f" of at most {high}"
    if "default" in prop:
        words += f" (default {json.dumps(prop['default'])})"
    if prop.get("description"):
        words += f": {prop['description'].rstrip('.')}"
    return words


def _kind(prop: Mapping[str, Any]) -> str:
    if "enum" in prop:
        return "one of " + ", ".join(json.dumps(v) for v in prop["enum"])
    if "const" in prop:
        return json.dumps(prop["const"])
    options = prop.get("anyOf") or prop.get("oneOf")
    if options:
        return " or ".join(dict.fromkeys(_kind(option) for option in options))
    kind = prop.get("type")
    if isinstance(kind, list):
        return " or ".join(_TYPE_WORDS.get(k, k) for k in kind)
    if kind == "array" and isinstance(prop.get("items"), Mapping) and prop["items"]:
        return f"a list of {_plural(_kind(prop['items']))}"
    return _TYPE_WORDS.get(kind, "a value") if kind else "a value"


def _plural(words: str) -> str:
    for article in ("an ", "a "):
        if words.startswith(article):
            return words[len(article) :] + "s"
    return words


def _resolve(schema: Mapping[str, Any], prop: Mapping[str, Any]) -> Mapping[str, Any]:
    """Follow one local ``$ref`` (pydantic puts enums and models in ``$defs``)."""
    ref = prop.get("$ref")
    if isinstance(ref, str) and ref.startswith("#/$defs/"):
        target = schema.get("$defs", {}).get(ref.rsplit("/", 1)[-1], {})
        return {**target, **{k: v for k, v in prop.items() if k != "$ref"}}
    return prop


def _missing(error: ValidationError) -> list[str]:
    return [str(p["loc"][0]) for p in error.errors() if p["type"] == "missing" and p["loc"]]


def _closest(name: str, candidates: list[str]) -> str | None:
    found = difflib.get_close_matches(name, candidates, n=1, cutoff=0.5)
    if found:
        return found[0]
    return next((c for c in candidates if name in c or c in name), None)


def _path(loc: list[str]) -> str:
    out = loc[0] if loc else "?"
    for part in loc[1:]:
        out += f"[{part}]" if part.isdigit() else f".{part}"
    return out


def _show(value: Any, limit: int = 80) -> str:
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
