"""Hints for a failed DSL call: the real signature, the closest keyword, the call on the program's line."""

from __future__ import annotations

import builtins
import re
import traceback

from adsl.suggestions import closest, dsl_namespace, signature_of
from adsl_mcp.sandbox.tracebacks import PROGRAM_FILE, library_of, user_frames

__all__ = ["dsl_call_hint", "quoted_name", "signature_hint"]

_SIGNATURE_MESSAGES = (
    re.compile(r"^(?P<func>[\w.<>]+)\(\) got an unexpected keyword argument '(?P<kw>\w+)'"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) missing \d+ required"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) takes .* positional argument"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) got multiple values for argument"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) got some positional-only arguments"),
)


# -- names and signatures ---------------------------------------------------


def _resolve(dotted: str, namespace: dict):
    """``Book.__init__`` / ``cube`` / ``Asset.attach_part`` -> the object."""
    parts = dotted.split(".")
    for scope in (namespace, dsl_namespace(), builtins.__dict__):
        obj = scope.get(parts[0])
        if obj is None:
            continue
        try:
            for attr in parts[1:]:
                obj = getattr(obj, attr)
        except AttributeError:
            continue
        if isinstance(obj, type):
            obj = obj.__init__
        return obj
    return None


def signature_hint(message: str, namespace: dict) -> str | None:
    for pattern in _SIGNATURE_MESSAGES:
        match = pattern.match(message)
        if match is None:
            continue
        called = match.group("func")
        func = _resolve(called, namespace)
        sig = signature_of(func, called.removesuffix(".__init__")) if func is not None else None
        if sig is None:
            return None
        hint = f"The signature is {sig}."
        keyword = match.groupdict().get("kw")
        if keyword:
            import inspect

            names = list(inspect.signature(func).parameters)
            close = closest(keyword, names)
            if close:
                hint = f"Did you mean `{close[0]}=`? " + hint
        return hint
    return None


def dsl_call_hint(frames: list[traceback.FrameSummary]) -> str | None:
    """For an error raised inside adsl: name the DSL function the program
    called and show its signature."""
    user = user_frames(frames)
    if not user or frames[-1].filename == PROGRAM_FILE:
        return None
    entry = frames[frames.index(user[-1]) + 1]
    if library_of(entry) != "adsl":
        return None
    dsl = dsl_namespace()
    name = entry.name
    asset = dsl.get("Asset")
    method = getattr(asset, name, None) if name not in dsl and not name.startswith("_") else None
    if method is not None:  # an Asset method such as attach_part
        dsl = {**dsl, name: method}
    elif name not in dsl:  # e.g. a class's __init__: take the DSL call on the program's line
        on_line = [n for n in dsl if re.search(rf"\b{re.escape(n)}\s*\(", user[-1].line or "")]
        name = on_line[0] if on_line else name
    func = dsl.get(name)
    sig = signature_of(func, name) if func is not None else None
    called = f"`{name}`" if func is not None else "an aDSL function"
    hint = (
        f"the arguments passed to {called} at line {user[-1].lineno} were rejected; "
        "change the argument the message names to a value in the range it gives"
    )
    if sig:
        hint += f". Signature: {sig}"
    return hint


def quoted_name(message: str) -> str | None:
    match = re.search(r"'([^']+)'", message)
    return match.group(1) if match else None
