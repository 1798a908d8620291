"""Turn a failed run into a :class:`ProgramError` an agent can act on.

Every error names the line of the *program* (never our library), shows
the traceback trimmed to the program's own frames and adds a hint: the
closest DSL name for a typo, the real signature for a bad call, the fix
for a missing ``scene`` (frames: :mod:`.tracebacks`, call hints:
:mod:`.call_hints`). Functions return plain dicts (the child sends
them as JSON); the supervisor builds the pydantic model.
"""

from __future__ import annotations

import traceback

from adsl.suggestions import attribute_hint, name_hint
from adsl_mcp.sandbox.call_hints import dsl_call_hint, quoted_name, signature_hint
from adsl_mcp.sandbox.tracebacks import format_traceback, program_frames, program_line, user_frames

_GIB = 1 << 30


def _size(n: int) -> str:
    return f"{n / _GIB:.3g} GiB" if n >= _GIB else f"{n / (1 << 20):.0f} MiB"


def _error(kind: str, message: str, *, line=None, code=None, hint=None, tb="") -> dict:
    return {"type": kind, "message": message, "line": line, "code": code, "hint": hint, "traceback": tb}


# -- the entry points -----------------------------------------------------


def describe(exc: BaseException, source: str, namespace: dict, limits: dict) -> dict:
    """A :class:`ProgramError` dict for an exception the program raised."""
    from adsl_mcp.sandbox.guard import SandboxViolation, allowed_list

    if isinstance(exc, SyntaxError):
        line = exc.lineno
        code = (exc.text or "").strip() or None
        message = exc.msg or str(exc)
        where = f" (column {exc.offset})" if exc.offset else ""
        return _error(
            type(exc).__name__,
            message,
            line=line,
            code=code,
            hint=f"the program is not valid Python near line {line}{where}; "
            "check brackets, quotes, colons and indentation",
            tb="".join(traceback.format_exception_only(type(exc), exc)),
        )

    frames = program_frames(exc)
    line, code = program_line(frames)
    tb = format_traceback(exc, frames)
    kind = type(exc).__name__
    message = str(exc)
    hint = None

    if isinstance(exc, MemoryError):
        detail = f" ({message})" if message else ""
        return _error(
            "MemoryLimit",
            f"the program needed more memory than the {_size(limits['memory'])} limit{detail}",
            line=line,
            code=code,
            tb=tb,
            hint="build fewer or smaller arrays/parts; a mesh needs far fewer than millions of elements",
        )
    if isinstance(exc, RecursionError):
        func = user_frames(frames)[-1].name if user_frames(frames) else None
        return _error(
            "RecursionError",
            f"maximum recursion depth exceeded{f' in `{func}`' if func else ''}",
            line=line,
            code=code,
            tb=tb,
            hint="a function keeps calling itself; give it a stopping case or use a loop",
        )
    if isinstance(exc, SystemExit):
        return _error(
            "SystemExit",
            f"the program called exit({exc.code!r}) before it finished",
            line=line,
            code=code,
            tb=tb,
            hint="remove the exit call: the sandbox reads the module-level `scene` when the program ends",
        )
    if isinstance(exc, SandboxViolation):
        return _error(
            "SandboxViolation",
            message,
            line=line,
            code=code,
            tb=tb,
            hint="aDSL programs only build geometry: use the DSL, numpy and " + allowed_list(),
        )
    if isinstance(exc, ImportError) and "not allowed in aDSL programs" in message:
        hint = "remove this import; everything needed comes from `from adsl import *` and numpy"
    elif isinstance(exc, NameError):
        name = getattr(exc, "name", None) or quoted_name(message)
        hint = name_hint(name, namespace, code) if name else None
    elif isinstance(exc, AttributeError):
        hint = attribute_hint(exc)
    elif isinstance(exc, LookupError) and " has no child " in message:  # asset['name'] of a missing part
        hint = (
            "asset['leg_1'] (or asset.leg_1) reaches a direct child by the name given to attach_part; "
            "use one of the names the message lists, or index step by step for deeper parts "
            "(asset['table']['leg_1'])"
        )
    if hint is None and isinstance(exc, TypeError):
        hint = signature_hint(message, namespace)
    if hint is None and isinstance(exc, (ValueError, TypeError, LookupError)):
        hint = dsl_call_hint(frames)
    return _error(kind, message, line=line, code=code, hint=hint, tb=tb)


def limit_error(kind: str, exc: BaseException, source: str, limits: dict) -> dict:
    """The program was interrupted by its time (or CPU) budget."""
    frames = program_frames(exc)
    line, code = program_line(frames)
    return timeout_error(limits["timeout"], line, code, cpu=kind == "CpuLimit", tb=format_traceback(exc, frames))


def timeout_error(seconds: float, line=None, code=None, *, cpu=False, tb="") -> dict:
    budget = "CPU-time" if cpu else "time"
    where = f"; it was at line {line} when stopped" if line else ""
    return _error(
        "Timeout",
        f"the program ran longer than its {seconds:g} s {budget} limit and was stopped{where}",
        line=line,
        code=code,
        tb=tb,
        hint="look for a loop that never ends, or do less work (fewer parts, fewer segments, smaller arrays)",
    )


def missing_scene(namespace: dict) -> dict:
    assets, built = [], []
    try:
        from adsl import Asset

        assets = [
            k
            for k, v in namespace.items()
            if isinstance(v, type) and issubclass(v, Asset) and v.__module__ == "__main__"
        ]  # only the program's own classes, not the DSL's shapes
        # an Asset the program built under another name is the likeliest root
        built = [k for k, v in namespace.items() if isinstance(v, Asset) and not k.startswith("_")]
    except Exception:
        pass
    if built:
        example = f"scene = {built[-1]}"
    else:
        example = f"scene = {assets[-1]}()" if assets else "scene = MyAsset()"
    return _error(
        "MissingScene",
        "the program finished without setting a module-level variable `scene`",
        hint=f"end the program with a top-level assignment such as `{example}` "
        "(not inside a function or an `if __name__ == ...` block)",
    )


def not_an_asset(value) -> dict:
    kind = type(value).__name__
    hint = "assign an Asset: an instance of your Asset subclass or a DSL shape such as `cube(...)`"
    if isinstance(value, type):
        hint = f"`scene` is the class `{value.__name__}` itself; instantiate it: `scene = {value.__name__}()`"
    elif isinstance(value, (list, tuple)):
        hint = "`scene` is a list; attach the parts to one Asset (attach_part) and assign that Asset"
    elif value is None:
        hint = "`scene` is None; did a function forget to `return` its asset?"
    return _error("NotAnAsset", f"`scene` must be an aDSL Asset, but it is a {kind}", hint=hint)


def too_big(kind: str, count: int, limit: int, what: str) -> dict:
    return _error(
        kind,
        f"the scene has {count} {what}, more than the limit of {limit}",
        hint=f"reduce the number of {what}: merge repeated parts into fewer, larger ones or lower segment counts",
    )


# -- supervisor-side (no exception object, only what the parent saw) -------


def crash_error(signal_name: str, line=None, code=None) -> dict:
    where = f" at line {line}" if line else ""
    memory = " (an abort often means a native library ran out of memory)" if signal_name == "SIGABRT" else ""
    return _error(
        "Crash",
        f"the program crashed the interpreter with {signal_name}{where}{memory}",
        line=line,
        code=code,
        hint="avoid raw-memory numpy tricks and extreme recursion; if this came from a DSL call with valid "
        "arguments, simplify that part and report it",
    )


def killed_error(memory: int, line=None, code=None) -> dict:
    return _error(
        "MemoryLimit",
        f"the program was killed by the kernel, most likely for using more than its {_size(memory)} memory limit",
        line=line,
        code=code,
        hint="build fewer or smaller arrays/parts",
    )


def output_error(limit: int) -> dict:
    return _error(
        "OutputLimit",
        f"the program printed more than {limit} bytes and was stopped",
        hint="print summaries (counts, bounds) instead of whole arrays or long loops of prints",
    )


def exited_error(code: int) -> dict:
    return _error(
        "Crash",
        f"the program's process ended (exit status {code}) before producing a result",
        hint="do not end the process yourself; let the program finish and assign `scene`",
    )
