"""The fork server: a clean, pre-loaded interpreter that forks one child per run.

Started once by the supervisor with a scrubbed environment, ``cwd=/`` and
a control socket as its only channel. It imports the heavy libraries so
that children start warm, then loops: receive a request (limits plus the
child's pipe descriptors), fork, reply with a pidfd, and report each
child's exit status. It never reads a program, its output or its result:
the descriptors go straight to the child, so no user data ever lives here
(every child is a copy of this process's memory).
"""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import sys

from adsl_mcp.sandbox import protocol, seal
from adsl_mcp.sandbox.guard import ALLOWED_MODULES

# Modules an aDSL program may import, loaded up front so a child never has
# to touch the disk for them (after dropping root it may not be able to).
# What a program may import (the guard's allowlist), plus what the worker,
# the seal and the diagnostics need: all imported once, before any fork.
PRELOAD = (
    "numpy.linalg",
    "numpy.random",
    "numpy.fft",
    "numpy.polynomial",
    "numpy.ma",
    "manifold3d",
    "adsl.core",
    "adsl.evaluate",
    "adsl.scene",
    "scipy.spatial",  # adsl.rounding: blends' distance queries, convex erosion
    "fontTools.ttLib",  # adsl.text: the bundled font, parsed in warm_up
    "fontTools.pens.basePen",
    *sorted(ALLOWED_MODULES),
    "collections.abc",
    "difflib",
    "inspect",
    "linecache",
    "traceback",
    "faulthandler",
    "json",
    "zipfile",
    "landlockpy",
    "pyseccomp",
    "adsl_mcp.sandbox.worker",
    "adsl.suggestions",
    "adsl_mcp.sandbox.tracebacks",
    "adsl_mcp.sandbox.call_hints",
    "adsl_mcp.sandbox.diagnostics",
    "adsl_mcp.sandbox.guard",
)


def preload() -> list[str]:
    """Import :data:`PRELOAD`; returns the modules that failed (optional ones)."""
    import importlib

    missing = []
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except Exception as exc:  # report, don't die: the probe decides what is fatal
            missing.append(f"{name} ({type(exc).__name__}: {exc})")
    return missing


def warm_up() -> str | None:
    """Evaluate a fixed little scene once, so that one-time lazy set-up in
    numpy, abc caches, zipfile and adsl is paid here instead of in every
    child. Only operations that start no threads (a fork must not inherit a
    half-copied thread pool); returns a problem description or None."""
    try:
        from adsl import Asset, align_anchors, cube, rotate_shape, translate_shape
        from adsl.evaluate import evaluate
        from adsl.scene import Scene

        root = Asset(label="warm-up")
        base = root.attach_part("base", translate_shape(cube((1.0, 0.5, 0.2)), (0.1, 0.0, 0.0)))
        top = rotate_shape(cube((0.2, 0.2, 0.2), color=(0.5, 0.5, 0.5)), axis="+z", angle=15.0)
        root.attach_part("top", align_anchors(top, base, anchor="bottom", target_anchor="top"))
        Scene.from_bytes(evaluate(root).to_bytes())
        from adsl.text import text_profile

        text_profile("Ag\u00e9", 1.0).cross_section()  # the font in memory; composite glyphs' modules imported
        import numpy as np

        np.random.default_rng(0).uniform(-1.0, 1.0, 3)
    except Exception as exc:  # a broken warm-up costs speed only
        return f"warm-up failed: {type(exc).__name__}: {exc}"
    threads = len(os.listdir("/proc/self/task"))
    return None if threads == 1 else f"warm-up left {threads} threads in the zygote"


def in_forked_child(child) -> bytes:
    """Run ``child() -> dict`` in a forked child and return its JSON report
    (b"" if the child died before reporting). The child never returns here."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the child
        os.close(r)
        try:
            report = child()
        except BaseException as exc:  # report, never return into the caller's stack
            report = {"error": repr(exc)}
        os.write(w, json.dumps(report).encode())
        os._exit(0)
    os.close(w)
    data = b""
    while chunk := os.read(r, 65536):
        data += chunk
    os.close(r)
    os.waitpid(pid, 0)
    return data


def probe(ruleset, bpf, *, unsafe: bool) -> dict:
    """Seal a throw-away child with every layer and report what held."""

    def child() -> dict:
        report: dict = {"layers": [], "problems": []}
        try:
            report["layers"] += _establish(ruleset, bpf, memory=1 << 31, cpu_seconds=5, unsafe=unsafe)
        except seal.SealError as exc:
            report["problems"].append(str(exc))
        return report

    try:
        return json.loads(in_forked_child(child))
    except json.JSONDecodeError:
        return {"layers": [], "problems": ["the layer probe crashed"]}


_LANDLOCK_MISSING = (
    "Landlock is not available on this kernel (needs Linux >= 5.13 with 'landlock' in the boot-time LSM list)"
)


def _establish(ruleset, bpf, *, memory: int, cpu_seconds: int, unsafe: bool) -> list[str]:
    """Apply the OS layers in order; returns their names. Raises SealError."""
    layers = ["process"]
    if unsafe:
        seal.set_rlimits(memory=memory, cpu_seconds=cpu_seconds)
        return layers + ["rlimits"]
    in_user_ns = os.geteuid() != 0
    layers += seal.isolate_namespaces()
    if os.geteuid() == 0:
        seal.drop_root()
        layers.append("drop-root")
        in_user_ns = seal.own_user_namespace()
    elif "netns" in layers or "ipcns" in layers:  # created with a user namespace: drop what it granted
        seal.drop_capabilities()
    else:
        in_user_ns = False
    seal.set_rlimits(memory=memory, cpu_seconds=cpu_seconds)
    layers.append("rlimits")
    if in_user_ns and seal.limit_threads():
        layers.append("thread-limit")
    if ruleset is None:
        raise seal.SealError(
            _LANDLOCK_MISSING if seal.landlock_abi() == 0 else "the Landlock ruleset could not be built"
        )
    seal.enforce_landlock(ruleset)
    layers.append("landlock")
    if bpf is None:
        raise seal.SealError("seccomp is not available (libseccomp could not be loaded)")
    seal.load_seccomp(bpf)
    layers.append("seccomp")
    return layers


def serve(control: socket.socket) -> None:
    """The request loop; returns when the supervisor closes the socket."""
    missing = preload()
    warm = warm_up()
    if warm:
        missing.append(warm)
    paths = seal.library_paths()
    ruleset = None
    problems = []
    if seal.landlock_abi() > 0:
        try:
            ruleset = seal.build_landlock(paths)
        except Exception as exc:
            problems.append(f"cannot build the Landlock ruleset: {exc}")
    bpf = None
    try:
        bpf = seal.compile_seccomp()
    except Exception as exc:
        problems.append(f"cannot compile the seccomp filter: {exc}")
    unsafe = os.environ.get("ADSL_SANDBOX_UNSAFE") == "1"
    report = probe(ruleset, bpf, unsafe=unsafe)
    problems += report["problems"]
    control.send(
        protocol.pack(
            {
                "op": "ready",
                "pid": os.getpid(),
                "layers": report["layers"],
                "problems": problems,
                "missing": missing,
                "landlock_abi": seal.landlock_abi(),
                "uid": os.geteuid(),
            }
        )
    )

    from adsl_mcp.sandbox import worker

    wake_r, wake_w = os.pipe2(os.O_NONBLOCK | os.O_CLOEXEC)
    signal.set_wakeup_fd(wake_w)
    signal.signal(signal.SIGCHLD, lambda *_: None)
    runs: dict[int, str] = {}  # child pid -> request id

    while True:
        try:
            ready, _, _ = select.select([control, wake_r], [], [])
        except InterruptedError:
            continue
        if wake_r in ready:
            while True:
                try:
                    os.read(wake_r, 4096)
                except BlockingIOError:
                    break
            _reap(control, runs)
        if control not in ready:
            continue
        try:
            data, fds, _, _ = socket.recv_fds(control, protocol.CONTROL_MAX, 8)
        except ConnectionError:
            data, fds = b"", []
        if not data:
            return  # the supervisor is gone; children die with us (PDEATHSIG)
        request = protocol.unpack(data)
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child never returns
            signal.set_wakeup_fd(-1)
            signal.signal(signal.SIGCHLD, signal.SIG_DFL)
            keep = set(fds) | {0, 1, 2}
            if ruleset is not None:
                keep.add(ruleset.fileno())
            _close_all_except(keep)
            worker.run_child(
                request,
                fds,
                ruleset=ruleset,
                paths=paths,
                establish=lambda **kw: _establish(ruleset, bpf, unsafe=unsafe, **kw),
            )
            os._exit(70)
        for fd in fds:
            os.close(fd)
        runs[pid] = request["id"]
        try:
            pidfd = os.pidfd_open(pid)
            socket.send_fds(control, [protocol.pack({"op": "forked", "id": request["id"], "pid": pid})], [pidfd])
            os.close(pidfd)
        except OSError:
            return


def _reap(control: socket.socket, runs: dict[int, str]) -> None:
    while True:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        run_id = runs.pop(pid, None)
        if run_id is not None:
            try:
                control.send(protocol.pack({"op": "exit", "id": run_id, "status": status}))
            except OSError:
                pass


def _close_all_except(keep: set[int]) -> None:
    low = 0
    for fd in sorted(keep) + [None]:
        high = 1 << 20 if fd is None else fd
        if high > low:
            os.closerange(low, high)
        if fd is not None:
            low = fd + 1


def main(fd: int | None = None) -> None:
    fd = int(sys.argv[1]) if fd is None else fd
    control = socket.socket(fileno=fd)
    serve(control)
    os._exit(0)


if __name__ == "__main__":
    main()
