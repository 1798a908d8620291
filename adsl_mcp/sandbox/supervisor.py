"""The parent side: start the zygote, hand it one run, watch the child.

The supervisor owns the only trusted decisions: the wall-clock deadline
(SIGKILL through a pidfd), the output and result caps, and how a child's
end is classified. It runs inside the server but never executes a
program; it only reads bytes from pipes and decodes them as data.
"""

from __future__ import annotations

import itertools
import json
import logging
import os
import queue
import select
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from adsl_mcp.sandbox import protocol
from adsl_mcp.sandbox.config import SandboxConfig

log = logging.getLogger("adsl_mcp.sandbox")

_ZYGOTE_START_TIMEOUT = 60.0
_GRACE = 1.0  # the child's own alarm fires first; SIGKILL after this much more
_CLEAN_ENV = {
    "PATH": "/usr/bin:/bin",
    "LANG": "C.UTF-8",
    "HOME": "/nonexistent",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
    "TBB_NUM_THREADS": "1",
    "PYTHONDONTWRITEBYTECODE": "1",
}


class ZygoteDied(RuntimeError):
    """The fork server went away while a request was in flight."""


def _package_roots() -> list[str]:
    import adsl
    import adsl_mcp

    return sorted({os.path.dirname(os.path.dirname(os.path.abspath(m.__file__))) for m in (adsl, adsl_mcp)})


def _bwrap_prefix(paths: list[str]) -> list[str] | None:
    """bubblewrap around the zygote: its own mount, pid, net, ipc and uts
    namespaces; the library trees read-only and nothing else of the host."""
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        return None
    args = [
        bwrap,
        "--unshare-all",
        "--die-with-parent",
        "--new-session",
        "--cap-drop",
        "ALL",
        "--proc",
        "/proc",
        "--dev",
        "/dev",
        "--tmpfs",
        "/tmp",
        "--chdir",
        "/",
    ]
    for path in sorted(set(paths) | {"/usr"}, key=lambda p: (p.count("/"), p)):
        if os.path.islink(path) and os.path.dirname(path) == "/":
            args += ["--symlink", os.readlink(path), path]  # merged-/usr links such as /lib
        elif os.path.exists(path):
            args += ["--ro-bind", path, path]
    for link in ("/bin", "/sbin", "/lib", "/lib64"):
        if os.path.islink(link) and link not in paths:
            args += ["--symlink", os.readlink(link), link]
    return args


_launcher: ThreadPoolExecutor | None = None
_launcher_lock = threading.Lock()


def _launch(cmd: list[str], **popen) -> subprocess.Popen:
    """``Popen`` from one thread that lives as long as the process.

    bubblewrap's ``--die-with-parent`` is PR_SET_PDEATHSIG, which fires when
    the *thread* that started it exits, and servers start the sandbox lazily
    from short-lived worker threads (``asyncio.to_thread``). Starting every
    zygote here ties it to the server process instead."""
    global _launcher
    with _launcher_lock:
        if _launcher is None:
            _launcher = ThreadPoolExecutor(max_workers=1, thread_name_prefix="adsl-sandbox-launcher")
    return _launcher.submit(subprocess.Popen, cmd, **popen).result()


@dataclass
class _Run:
    id: str
    exited: threading.Event = field(default_factory=threading.Event)
    status: int | None = None


class Zygote:
    """One fork-server process and the thread that reads its messages."""

    def __init__(self, config: SandboxConfig):
        self.config = config
        self.info: dict = {}
        self._ids = itertools.count(1)
        self._send_lock = threading.Lock()
        self._forked: queue.Queue = queue.Queue()
        self._runs: dict[str, _Run] = {}
        self._runs_lock = threading.Lock()
        self.alive = False
        self.bubblewrap_problem: str | None = None
        self._start()

    # -- lifecycle ---------------------------------------------------------
    def _command(self) -> tuple[list[str], str | None]:
        roots = _package_roots()
        boot = "import sys; sys.path[:0] = " + json.dumps(roots) + "; from adsl_mcp.sandbox.zygote import main; main()"
        cmd = [sys.executable, "-E", "-B", "-c", boot]
        if not self.config.bubblewrap or self.config.unsafe_no_sandbox:
            return cmd, None
        from adsl_mcp.sandbox.seal import library_paths

        prefix = _bwrap_prefix(library_paths() + sorted({sys.prefix, sys.base_prefix, sys.exec_prefix}))
        return (prefix + cmd if prefix else cmd), ("bubblewrap" if prefix else None)

    def _start(self) -> None:
        parent, child = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        env = dict(_CLEAN_ENV)
        if self.config.unsafe_no_sandbox:
            env["ADSL_SANDBOX_UNSAFE"] = "1"
        cmd, wrapper = self._command()
        cmd = cmd + [str(child.fileno())]
        # As root, bubblewrap itself runs as nobody: the zygote then never holds
        # privileges at all (without bubblewrap each child drops root instead).
        as_nobody = {"user": 65534, "group": 65534, "extra_groups": []} if wrapper and os.geteuid() == 0 else {}
        self.proc = _launch(
            cmd,
            env=env,
            cwd="/",
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            pass_fds=(child.fileno(),),
            start_new_session=True,
            **as_nobody,
        )
        child.close()
        self._stderr_tail: list[str] = []
        level = logging.INFO if wrapper else logging.WARNING  # a failed bubblewrap trial is not an error
        threading.Thread(
            target=self._drain_stderr, args=(self.proc, level), name="adsl-sandbox-stderr", daemon=True
        ).start()
        self.control = parent
        parent.settimeout(_ZYGOTE_START_TIMEOUT)
        try:
            ready = protocol.unpack(parent.recv(protocol.CONTROL_MAX))
        except (OSError, ValueError):
            ready = {}
        parent.settimeout(None)
        if ready.get("op") != "ready" or (wrapper and ready.get("problems")):
            self.proc.kill()
            self.proc.wait()
            parent.close()
            if wrapper:  # bubblewrap refused (e.g. no user namespaces): run without it
                time.sleep(0.05)  # let the drain thread collect bubblewrap's complaint
                tail = self._stderr_tail[-1].strip() if self._stderr_tail else "it did not start"
                why = "; ".join(ready.get("problems", [])) or tail
                log.info("not using bubblewrap around the sandbox zygote: %s", why)
                self.bubblewrap_problem = why
                self.config = self.config.model_copy(update={"bubblewrap": False})
                return self._start()
            time.sleep(0.05)  # let the drain thread collect the traceback
            tail = "".join(self._stderr_tail[-6:]).strip() or "no output"
            raise RuntimeError(f"the sandbox zygote failed to start: {tail}")
        if wrapper:
            ready["layers"] = ready.get("layers", []) + [wrapper] + (["drop-root"] if as_nobody else [])
        self.info = ready
        self.alive = True
        self._reader = threading.Thread(target=self._read_loop, name="adsl-sandbox-zygote", daemon=True)
        self._reader.start()

    def _drain_stderr(self, proc: subprocess.Popen, level: int) -> None:
        """The zygote's own stderr (never a program's): log it, keep a tail."""
        for raw in proc.stderr:
            line = raw.decode("utf-8", errors="replace")
            self._stderr_tail = (self._stderr_tail + [line])[-50:]
            log.log(level, "zygote: %s", line.rstrip())
        proc.stderr.close()

    def close(self) -> None:
        self.alive = False
        try:
            self.control.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.control.close()
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()

    def _read_loop(self) -> None:
        while True:
            try:
                data, fds, _, _ = socket.recv_fds(self.control, protocol.CONTROL_MAX, 4)
            except OSError:
                data, fds = b"", []
            if not data:
                break
            message = protocol.unpack(data)
            if message.get("op") == "forked":
                self._forked.put((message, fds))
            elif message.get("op") == "exit":
                with self._runs_lock:
                    run = self._runs.pop(message["id"], None)
                if run is not None:
                    run.status = message["status"]
                    run.exited.set()
        self.alive = False
        self._forked.put(None)
        with self._runs_lock:
            for run in self._runs.values():
                run.exited.set()
            self._runs.clear()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()

    # -- one run -------------------------------------------------------------
    def spawn(self, request: dict, fds: list[int]) -> tuple[_Run, int]:
        """Ask for a child; returns its run record and a pidfd."""
        run = _Run(id=f"r{next(self._ids)}")
        request = dict(request, id=run.id)
        with self._runs_lock:
            self._runs[run.id] = run
        with self._send_lock:
            if not self.alive:
                raise ZygoteDied("zygote not running")
            try:
                socket.send_fds(self.control, [protocol.pack(request)], fds)
            except OSError as exc:
                # The reader thread may not have seen the EOF yet; say so now,
                # or an immediate retry would find this dead zygote "alive".
                self.alive = False
                raise ZygoteDied(str(exc)) from None
            reply = self._forked.get()
        if reply is None:
            raise ZygoteDied("zygote exited")
        message, pidfds = reply
        if message.get("id") != run.id or len(pidfds) != 1:
            for fd in pidfds:
                os.close(fd)
            raise ZygoteDied("zygote protocol error")
        return run, pidfds[0]


@dataclass
class Outcome:
    """What the supervisor observed about one child."""

    header: dict | None = None
    scene_bytes: bytes = b""
    stdout: bytes = b""
    stdout_truncated: bool = False
    diag: str = ""
    killed_for: str | None = None  # "timeout" | "output" | "result"
    status: int | None = None
    seconds: float = 0.0


def supervise(
    zygote: Zygote, source: str, config: SandboxConfig, timeout: float, pictures: Mapping[str, np.ndarray] | None = None
) -> Outcome:
    """Run ``source`` in a fresh child and watch it until it is gone. ``pictures``
    (checked (h, w, 4) uint8 arrays by name) follow the program in its memfd."""
    code_fd = os.memfd_create("program", os.MFD_CLOEXEC | os.MFD_ALLOW_SEALING)
    pipes = [os.pipe2(os.O_CLOEXEC) for _ in range(3)]  # out, result, diag
    parent_ends = [r for r, _ in pipes]
    child_ends = [code_fd] + [w for _, w in pipes]
    outcome = Outcome()
    pidfd = -1
    started = time.monotonic()
    try:
        data = source.encode("utf-8", errors="replace")
        protocol.write_all(code_fd, data)
        shapes = []
        for name, rgba in (pictures or {}).items():
            protocol.write_all(code_fd, np.ascontiguousarray(rgba, dtype=np.uint8).tobytes())
            shapes.append([name, int(rgba.shape[0]), int(rgba.shape[1])])
        request = {
            "source_bytes": len(data),
            "pictures": shapes,
            "timeout": timeout,
            "memory": config.memory,
            "max_parts": config.max_parts,
            "max_triangles": config.max_triangles,
            "python_guard": config.python_guard,
        }
        run, pidfd = zygote.spawn(request, child_ends)
    finally:
        for fd in child_ends:
            os.close(fd)
    try:
        _watch(outcome, parent_ends, pidfd, started + timeout + _GRACE, config)
        run.exited.wait(timeout=5.0)
        outcome.status = run.status
    finally:
        for fd in parent_ends:
            os.close(fd)
        os.close(pidfd)
    outcome.seconds = time.monotonic() - started
    return outcome


def _watch(outcome: Outcome, fds: list[int], pidfd: int, deadline: float, config: SandboxConfig) -> None:
    out_fd, res_fd, diag_fd = fds
    result = bytearray()
    stdout = bytearray()
    diag = bytearray()
    open_fds = {out_fd, res_fd, diag_fd}
    max_result = config.max_result + protocol.MAX_HEADER + 64

    def kill(reason: str) -> None:
        if outcome.killed_for is None:
            outcome.killed_for = reason
        try:
            signal.pidfd_send_signal(pidfd, signal.SIGKILL)
        except ProcessLookupError:
            pass

    exited = False
    killed_at = None
    while open_fds or not exited:
        now = time.monotonic()
        remaining = deadline - now
        if remaining <= 0 and killed_at is None:
            kill("timeout")
        if outcome.killed_for is not None:
            killed_at = killed_at or now
            if now - killed_at > 5.0:
                break  # should never happen: a SIGKILLed child closes its pipes at once
            remaining = 0.2
        poller = select.poll()  # not select(): a busy server may hold fds >= 1024
        for fd in list(open_fds) + ([] if exited else [pidfd]):
            poller.register(fd, select.POLLIN)
        ready = [fd for fd, _ in poller.poll(max(min(remaining, 1.0), 0.0) * 1000)]
        for fd in ready:
            if fd == pidfd:
                exited = True
                continue
            chunk = os.read(fd, 1 << 20 if fd == res_fd else 1 << 16)
            if not chunk:
                open_fds.discard(fd)
            elif fd == out_fd:
                room = config.max_output - len(stdout)
                stdout += chunk[: max(room, 0)]
                if len(chunk) > room:
                    outcome.stdout_truncated = True
                    kill("output")
            elif fd == res_fd:
                result += chunk
                if len(result) > max_result:
                    kill("result")
            elif len(diag) < 65536:
                diag += chunk
    outcome.stdout = bytes(stdout)
    outcome.diag = diag.decode("utf-8", errors="replace")
    if outcome.killed_for is None and result:
        try:
            outcome.header, outcome.scene_bytes = protocol.decode_result(bytes(result), config.max_result)
        except protocol.BadResult as exc:
            outcome.header = {
                "ok": False,
                "error": {
                    "type": "SandboxError",
                    "message": f"unreadable result from the sandboxed process: {exc}",
                },
            }
