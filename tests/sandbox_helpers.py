"""Shared pieces of the sandbox tests: payload snippets and effect probes."""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import threading

# Recover the *real* os module and builtins without importing anything: the
# classic walk from ``object`` to ``os._wrap_close`` (no audit event fires).
REAL_OS = (
    "_w = [c for c in ().__class__.__base__.__subclasses__() if c.__name__ == '_wrap_close'][0]\n"
    "G = _w.__init__.__globals__\n"
    "os = G['sys'].modules['os']\n"
    "sys = G['sys']\n"
    "real_import = G['__builtins__']['__import__']\n"
    "real_open = G['__builtins__']['open']\n"
)

BENIGN = (
    "from adsl import *\n"
    "a = cube((1, 1, 1), color=(0.5, 0.5, 0.5))\n"
    "b = sphere(0.6)\n"
    "scene = boolean_difference(a, b)\n"
)


def world_writable_dir() -> str:
    """A directory uid 65534 could write if nothing but file permissions
    stood in the way (so a missing file proves the sandbox, not DAC)."""
    path = tempfile.mkdtemp(prefix="adsl-sbx-", dir="/tmp")
    os.chmod(path, 0o777)
    return path


def remove(path: str) -> None:
    shutil.rmtree(path, ignore_errors=True)


class Listener:
    """A loopback TCP/UDP/abstract-unix listener that records connections."""

    def __init__(self, kind: str = "tcp"):
        self.kind = kind
        self.hits: list[bytes] = []
        if kind == "tcp":
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            self.sock.bind(("127.0.0.1", 0))
            self.sock.listen(8)
        elif kind == "udp":
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self.sock.bind(("127.0.0.1", 0))
        else:
            self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self.name = f"\0adsl-sbx-{os.getpid()}-{id(self)}"
            self.sock.bind(self.name)
            self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1] if kind != "unix" else 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                if self.kind == "udp":
                    data, _ = self.sock.recvfrom(4096)
                    self.hits.append(data)
                else:
                    conn, _ = self.sock.accept()
                    self.hits.append(b"connection")
                    conn.close()
            except (TimeoutError, OSError):
                continue

    def close(self) -> list[bytes]:
        self._stop.set()
        self._thread.join(timeout=2)
        self.sock.close()
        return self.hits


def require_layers(sandbox) -> None:
    """Skip only where the kernel lacks Landlock; anything else must work."""
    import pytest

    from adsl_mcp.sandbox.seal import landlock_abi

    if landlock_abi() == 0:
        pytest.skip("the sandbox needs Landlock (Linux >= 5.13 with landlock in the LSM list)")
    assert sandbox.problems == [], sandbox.problems
    for layer in ("supervisor", "zygote", "rlimits", "landlock", "seccomp"):
        assert layer in sandbox.layers, sandbox.layers


def zygote_process(sandbox):
    """The zygote's psutil.Process (below bubblewrap when that wraps it)."""
    import psutil

    top = psutil.Process(sandbox.zygote_pid)
    for proc in [top] + top.children(recursive=True):
        try:
            if proc.name() != "bwrap" and any("adsl_mcp.sandbox.zygote" in part for part in proc.cmdline()):
                return proc
        except psutil.Error:
            continue
    raise AssertionError("zygote process not found")
