"""The Python layer: an import allowlist, trimmed builtins and an audit hook.

This is *not* a security boundary (memory-unsafe numpy tricks and a few
event-less paths get past it; the OS layers in :mod:`seal` stop those). It
exists so that an agent's ordinary mistakes -- ``import os``, ``open(...)``
-- fail at once with a message that says what is allowed.
"""

from __future__ import annotations

import builtins
import sys

ALLOWED_MODULES = frozenset(
    {
        "adsl",
        "numpy",
        "math",
        "cmath",
        "random",
        "itertools",
        "functools",
        "dataclasses",
        "typing",
        "collections",
        "copy",
        "enum",
        "__future__",
        "abc",
        "operator",
        "numbers",
        "statistics",
        "fractions",
        "string",
        "re",
        "colorsys",
        "bisect",
        "heapq",
        "warnings",
        "decimal",
        "textwrap",
        "pprint",
    }
)
DENIED_SUBMODULES = ("numpy.ctypeslib", "numpy.f2py", "numpy.distutils", "numpy.testing")
REMOVED_BUILTINS = ("open", "input", "breakpoint", "help", "compile", "exec", "eval")

# audit event -> what the program tried, in words an agent understands
_BLOCKED_EVENTS = {
    "os.system": "run shell commands",
    "subprocess.Popen": "start processes",
    "os.exec": "start processes",
    "os.spawn": "start processes",
    "os.posix_spawn": "start processes",
    "os.fork": "fork processes",
    "os.forkpty": "fork processes",
    "pty.spawn": "start processes",
    "os.kill": "send signals",
    "os.killpg": "send signals",
    "signal.pthread_kill": "send signals",
    "ctypes.dlopen": "load native libraries",
    "ctypes.dlsym": "call native code",
    "ctypes.call_function": "call native code",
    "ctypes.cdata": "access raw memory",
    "ctypes.addressof": "access raw memory",
    "resource.setrlimit": "change resource limits",
    "resource.prlimit": "change resource limits",
    "code.__new__": "build code objects",
    "marshal.loads": "load code objects",
    "marshal.load": "load code objects",
    "gc.get_objects": "inspect the interpreter's objects",
    "gc.get_referrers": "inspect the interpreter's objects",
    "gc.get_referents": "inspect the interpreter's objects",
    "sys.addaudithook": "change the sandbox",
    "sys.setprofile": "change the sandbox",
    "sys.settrace": "change the sandbox",
    "os.remove": "delete files",
    "os.rmdir": "delete files",
    "os.rename": "rename files",
    "os.mkdir": "create directories",
    "os.chmod": "change files",
    "os.chown": "change files",
    "os.truncate": "change files",
    "os.utime": "change files",
    "os.link": "create files",
    "os.symlink": "create files",
    "os.putenv": "change the environment",
    "os.unsetenv": "change the environment",
    "webbrowser.open": "open a browser",
    "sqlite3.connect": "open databases",
}
_BLOCKED_ATTRIBUTES = frozenset(
    {"tb_frame", "gi_frame", "cr_frame", "ag_frame", "f_back", "f_globals", "f_builtins", "f_locals"}
)
_FILES = "aDSL programs cannot read or write files: build the geometry in code and assign it to `scene`."


class SandboxViolation(PermissionError):
    """The program tried something aDSL programs may not do."""


def _allowed_name(name: str) -> bool:
    if name.split(".", 1)[0] not in ALLOWED_MODULES:
        return False
    return not any(name == d or name.startswith(d + ".") for d in DENIED_SUBMODULES)


def allowed_list() -> str:
    return ", ".join(sorted(ALLOWED_MODULES - {"__future__"}))


def safe_builtins(user_globals: dict) -> dict:
    """A copy of builtins for the program's namespace with a checked
    ``__import__`` and without file/eval/exec entry points."""
    real_import = builtins.__import__
    allowed = _allowed_name
    getframe = sys._getframe

    def checked_import(name, globals=None, locals=None, fromlist=(), level=0):
        # Only the program's own frames are checked: numpy/adsl importing their
        # internals on demand goes through unchanged.
        if level == 0 and getframe(1).f_globals is user_globals and not allowed(name):
            raise ImportError(
                f"import of {name!r} is not allowed in aDSL programs; allowed modules: {allowed_list()}",
                name=name,
            )
        return real_import(name, globals, locals, fromlist, level)

    table = dict(builtins.__dict__)
    for name in REMOVED_BUILTINS:
        table.pop(name, None)

    def no_files(*args, **kwargs):
        raise SandboxViolation(_FILES)

    table["open"] = no_files
    table["__import__"] = checked_import
    return table


def install_audit_hook(read_prefixes: tuple[str, ...]):
    """Refuse the events in ``_BLOCKED_EVENTS``, sockets, frame walking, and
    any ``open`` that writes or reads outside ``read_prefixes``.

    Returns ``disarm()``, which the worker calls once the program is done so
    that its own error reporting may walk tracebacks. (Hooks cannot be
    removed; disarming only makes this one permissive.)
    """
    armed = [True]
    blocked = dict(_BLOCKED_EVENTS)
    attributes = _BLOCKED_ATTRIBUTES
    prefixes = tuple(read_prefixes)
    violation = SandboxViolation
    files_message = _FILES
    str_type = str

    def hook(event, args):
        if not armed[0]:
            return
        what = blocked.get(event)
        if what is None:
            if event.startswith("socket."):
                what = "open network connections"
            elif event == "object.__getattr__" and len(args) > 1 and args[1] in attributes:
                what = "inspect interpreter frames"
            elif event == "open":
                path, mode, flags = args
                writes = (type(mode) is str_type and any(c in mode for c in "wax+")) or (
                    type(flags) is int and flags & 0o3 != 0  # O_WRONLY / O_RDWR
                )
                if type(path) is int and not writes:
                    return  # an already-open descriptor
                if writes or type(path) is not str_type or not path.startswith(prefixes):
                    raise violation(files_message)
                return
            elif event in ("os.listdir", "os.scandir"):
                path = args[0]
                if type(path) is str_type and path.startswith(prefixes):
                    return
                raise violation(files_message)
            else:
                return
        raise violation(f"aDSL programs cannot {what} ({event} is blocked by the sandbox).")

    sys.addaudithook(hook)

    def disarm() -> None:
        armed[0] = False

    return disarm
