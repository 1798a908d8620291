"""Inside the child: seal, run the program once, send the scene back, exit.

The child reads the program from a memfd, applies the OS layers, arms the
Python guard, executes the program as ``__main__`` (filename
``program.py``), evaluates its ``scene`` and writes one result frame.
Anything that goes wrong becomes a :class:`ProgramError` dict; the child
always leaves through ``os._exit``.
"""

from __future__ import annotations

import faulthandler
import linecache
import math
import os
import signal
import sys
import time
import types

from adsl_mcp.sandbox import diagnostics, guard, protocol, seal, tracebacks

PROGRAM_FILE = tracebacks.PROGRAM_FILE


class TimeLimit(BaseException):
    """Raised in the program when its wall-clock budget is spent.

    A ``BaseException`` so that ``except Exception`` in the program cannot
    swallow it (a bare ``except:`` can; the supervisor's SIGKILL follows).
    """


class CpuLimit(BaseException):
    """Raised in the program when RLIMIT_CPU's soft limit fires."""


def _raise(kind):
    def handler(signum, frame):
        raise kind()

    return handler


def run_child(request: dict, fds: list[int], *, ruleset, paths: list[str], establish) -> None:
    """Entry point after ``fork()``; never returns."""
    code_fd, out_fd, res_fd, diag_fd = fds
    started = time.perf_counter()
    seal.parent_death_signal()
    os.dup2(out_fd, 1)
    os.dup2(out_fd, 2)
    os.close(out_fd)
    raw = _read_all(code_fd)
    os.close(code_fd)
    cut = int(request.get("source_bytes", len(raw)))
    source, picture_bytes = raw[:cut].decode("utf-8", errors="replace"), raw[cut:]
    timeout = float(request["timeout"])
    header: dict = {"ok": False, "layers": [], "error": None}
    scene_bytes = b""
    try:
        header["layers"] = establish(memory=int(request["memory"]), cpu_seconds=math.ceil(timeout) + 1)
    except seal.SealError as exc:
        header["error"] = {
            "type": "SandboxUnavailable",
            "message": f"the sandbox could not be established, so the program was not run: {exc}",
            "hint": "fix the host (see the sandbox section of the README) or start the server "
            "with --unsafe-no-sandbox on a trusted single-user machine",
        }
        _finish(res_fd, header, b"")
    if request.get("python_guard", True):
        header["layers"].append("python-guard")
    try:
        _provide_pictures(request.get("pictures") or [], picture_bytes)
        header["error"], scene_bytes = _execute(source, request, started, diag_fd, paths)
    except BaseException as exc:  # a failure of ours, not the program's
        header["error"] = {
            "type": "SandboxError",
            "message": f"internal sandbox error: {type(exc).__name__}: {exc}",
        }
    header["ok"] = header["error"] is None
    header["seconds"] = time.perf_counter() - started
    _finish(res_fd, header, scene_bytes)


def _execute(source: str, request: dict, started: float, diag_fd: int, paths: list[str]):
    import random

    import numpy as np

    random.seed()  # children share the zygote's RNG state otherwise
    np.random.seed()
    sys.stdout = os.fdopen(1, "w", buffering=1, encoding="utf-8", errors="replace", closefd=False)
    sys.stderr = os.fdopen(2, "w", buffering=1, encoding="utf-8", errors="replace", closefd=False)
    faulthandler.enable(file=diag_fd, all_threads=False)
    timeout = float(request["timeout"])
    faulthandler.dump_traceback_later(timeout + 0.4, file=diag_fd, exit=False)
    signal.signal(signal.SIGALRM, _raise(TimeLimit))
    signal.signal(signal.SIGXCPU, _raise(CpuLimit))

    module = types.ModuleType("__main__")
    module.__file__ = PROGRAM_FILE
    namespace = module.__dict__
    guarded = request.get("python_guard", True)
    namespace["__builtins__"] = guard.safe_builtins(namespace) if guarded else __builtins__
    sys.modules["__main__"] = module
    linecache.cache[PROGRAM_FILE] = (len(source), None, source.splitlines(True), PROGRAM_FILE)
    limits = {k: request[k] for k in ("timeout", "memory", "max_parts", "max_triangles")}

    try:
        code = compile(source, PROGRAM_FILE, "exec", dont_inherit=True)
    except (SyntaxError, ValueError) as exc:
        return diagnostics.describe(exc, source, namespace, limits), b""

    disarm = guard.install_audit_hook(tuple(paths)) if guarded else (lambda: None)
    remaining = timeout - (time.perf_counter() - started)
    signal.setitimer(signal.ITIMER_REAL, max(remaining, 0.01))
    try:
        exec(code, namespace)
        scene = _evaluate(namespace, limits)
        if isinstance(scene, dict):
            return scene, b""
        data = scene.to_bytes()
        signal.setitimer(signal.ITIMER_REAL, 0)
        return None, data
    except BaseException as exc:
        signal.setitimer(signal.ITIMER_REAL, 0)
        disarm()
        if isinstance(exc, TimeLimit):
            return diagnostics.limit_error("Timeout", exc, source, limits), b""
        if isinstance(exc, CpuLimit):
            return diagnostics.limit_error("CpuLimit", exc, source, limits), b""
        return diagnostics.describe(exc, source, namespace, limits), b""
    finally:
        disarm()
        faulthandler.cancel_dump_traceback_later()
        sys.stdout.flush()
        sys.stderr.flush()


def _evaluate(namespace: dict, limits: dict):
    """The program's ``scene`` as a :class:`Scene`, or an error dict."""
    from adsl.scene import Scene

    if "scene" not in namespace:
        return diagnostics.missing_scene(namespace)
    value = namespace["scene"]
    if isinstance(value, Scene):
        scene = value
    else:
        asset_type = _asset_type()
        if asset_type is None or not isinstance(value, asset_type):
            return diagnostics.not_an_asset(value)
        solids = _count_solids(value)
        if solids > limits["max_parts"]:  # refuse before spending time on geometry
            # Counted before evaluation, boolean operands included: each one costs
            # evaluation time even though a boolean becomes a single part.
            return diagnostics.too_big(
                "PartLimit", solids, limits["max_parts"], "solids (primitives and boolean operands)"
            )
        from adsl.evaluate import evaluate

        scene = evaluate(value)
    if len(scene.parts) > limits["max_parts"]:
        return diagnostics.too_big("PartLimit", len(scene.parts), limits["max_parts"], "parts")
    if scene.triangle_count > limits["max_triangles"]:
        return diagnostics.too_big("TriangleLimit", scene.triangle_count, limits["max_triangles"], "triangles")
    return scene


def _count_solids(asset) -> int:
    from adsl.asset import iter_nodes

    return sum(1 for node in iter_nodes(asset) if node.is_solid)


def _asset_type():
    try:
        from adsl import Asset
    except ImportError:
        return None
    return Asset


def _read_all(fd: int) -> bytes:
    chunks = []
    offset = 0
    while chunk := os.pread(fd, 1 << 20, offset):
        chunks.append(chunk)
        offset += len(chunk)
    return b"".join(chunks)


def _provide_pictures(shapes: list, data: bytes) -> None:
    """The host's pictures (checked by the supervisor, RGBA rows after the program)
    as arrays that ``picture(name)`` returns."""
    if not shapes:
        return
    import numpy as np

    from adsl.pictures import provide_pictures

    pictures, offset = {}, 0
    for name, h, w in shapes:
        size = int(h) * int(w) * 4
        pictures[str(name)] = np.frombuffer(data, dtype=np.uint8, count=size, offset=offset).reshape(h, w, 4)
        offset += size
    provide_pictures(pictures)


def _finish(res_fd: int, header: dict, scene_bytes: bytes) -> None:
    try:
        protocol.write_all(res_fd, protocol.encode_result(header, scene_bytes))
    except OSError:
        pass
    try:
        sys.stdout.flush()
    except Exception:
        pass
    os._exit(0)
