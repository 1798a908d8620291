"""The OS layers on their own, applied in a forked child of the test."""

from __future__ import annotations

import json
import mmap
import os
import resource
import socket
import subprocess
import sys
import threading

import pytest
from sandbox_helpers import BENIGN, require_layers

from adsl_mcp.sandbox import Sandbox, SandboxConfig, seal, zygote

# slow: the OS layers in fresh processes
pytestmark = [pytest.mark.slow, pytest.mark.skipif(seal.landlock_abi() == 0, reason="needs Landlock (Linux >= 5.13)")]


LIMITS = (
    resource.RLIMIT_AS,
    resource.RLIMIT_DATA,
    resource.RLIMIT_CPU,
    resource.RLIMIT_NOFILE,
    resource.RLIMIT_FSIZE,
    resource.RLIMIT_CORE,
)


def in_sealed_child(checks) -> dict:
    """Fork, seal with every layer by hand, run ``checks()`` -> dict, return it."""
    paths = seal.library_paths()
    ruleset = seal.build_landlock(paths)
    bpf = seal.compile_seccomp()

    def child() -> dict:
        seal.parent_death_signal()
        layers = zygote._establish(ruleset, bpf, memory=1 << 30, cpu_seconds=5, unsafe=False)  # the real order
        return dict(checks(), layers=layers)

    data = zygote.in_forked_child(child)
    ruleset.close()
    return json.loads(data)


def _prctl(option: int, value: int) -> None:
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(option, value, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl")


def attempt(fn) -> str:
    try:
        fn()
        return "allowed"
    except OSError as exc:
        return os.strerror(exc.errno) if exc.errno else type(exc).__name__
    except ValueError as exc:
        return f"ValueError: {exc}"


def _layer_checks() -> dict:
    """What the sealed child may and may not do (runs inside the child)."""
    parent = os.getppid()
    t = threading.Thread(target=lambda: None)
    t.start()
    t.join()
    return {
        "thread": "allowed",
        "read_etc": attempt(lambda: open("/etc/hostname").read()),
        "read_stdlib": attempt(lambda: open(os.__file__).read(10)),
        "write_tmp": attempt(lambda: open("/tmp/adsl-seal-test", "w")),
        "socket": attempt(lambda: socket.socket()),
        "fork": attempt(os.fork),
        "exec": attempt(lambda: os.execv("/bin/true", ["true"])),
        "signal_parent": attempt(lambda: os.kill(parent, 0)),
        "signal_self": attempt(lambda: os.kill(os.getpid(), 0)),
        "wx_memory": attempt(lambda: mmap.mmap(-1, 4096, prot=mmap.PROT_READ | mmap.PROT_WRITE | mmap.PROT_EXEC)),
        "raise_limit": attempt(lambda: resource.setrlimit(resource.RLIMIT_AS, (-1, -1))),
        "undo_pdeathsig": attempt(lambda: _prctl(1, 0)),
        "make_dumpable": attempt(lambda: _prctl(4, 1)),
        "wx_flip": attempt(_flip_to_executable),
        "sysv_shm": attempt(lambda: _libc_call("shmget", 0, 4096, 0o1600)),
        "sched_parent": attempt(lambda: os.sched_setscheduler(parent, os.SCHED_IDLE, os.sched_param(0))),
        "renice_parent": attempt(lambda: os.setpriority(os.PRIO_PROCESS, parent, 19)),
        "renice_my_user": attempt(lambda: os.setpriority(os.PRIO_USER, 0, 19)),
        "pin_parent": attempt(lambda: os.sched_setaffinity(parent, {0})),
        "signal_owner": attempt(lambda: __import__("fcntl").fcntl(0, 8, parent)),  # F_SETOWN
        "threads_started": _thread_bomb(seal.THREADS_PER_RUN + 50),
        "uid": os.getuid(),
        "limits": [list(resource.getrlimit(k)) for k in LIMITS],
    }


def _libc_call(name: str, *args) -> int:
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    result = getattr(libc, name)(*args)
    if result == -1:
        raise OSError(ctypes.get_errno(), name)
    return result


def _flip_to_executable() -> None:
    """Write into fresh memory, then ask for it to become executable."""
    import ctypes

    buf = mmap.mmap(-1, 4096, prot=mmap.PROT_READ | mmap.PROT_WRITE)
    buf.write(b"\xc3")  # ret
    address = ctypes.addressof(ctypes.c_char.from_buffer(buf))
    _libc_call("mprotect", ctypes.c_void_p(address), 4096, mmap.PROT_READ | mmap.PROT_EXEC)


def _thread_bomb(n: int) -> int:
    threading.stack_size(64 * 1024)  # small stacks: the address-space limit alone would stop few of them
    stop = threading.Event()
    started = 0
    threads = []
    for _ in range(n):
        t = threading.Thread(target=stop.wait, daemon=True)
        try:
            t.start()
        except RuntimeError:  # "can't start new thread"
            break
        threads.append(t)
        started += 1
    stop.set()
    for t in threads:
        t.join()
    return started


def _unreadable_reason() -> str | None:
    """Why children that drop to nobody cannot read the interpreter here (root only)."""
    if os.geteuid() != 0:
        return None
    blocked = seal.unreadable_paths(seal.library_paths())
    if not blocked:
        return None
    return (
        f"the interpreter's files are not readable by uid {seal.NOBODY}, which sandboxed children run as: "
        f"{blocked[0]}; the server warns at start-up. Use a Python outside root's private home, or let "
        "others search the blocking directory (chmod o+x)"
    )


def test_unreadable_trees_are_named_with_what_blocks_them():
    import shutil
    import tempfile
    from pathlib import Path

    base = Path(tempfile.mkdtemp(prefix="adsl-perm-", dir="/tmp"))  # /tmp: searchable by everyone
    try:
        base.chmod(0o755)
        private = base / "home"
        (private / "lib").mkdir(parents=True)
        private.chmod(0o700)
        blocked = seal.unreadable_paths([str(private / "lib")], uid=12345, gid=12345)
        private.chmod(0o755)
        assert blocked == [f"{private / 'lib'} (blocked by {private}, mode 700)"]
        assert seal.unreadable_paths([str(private / "lib")], uid=12345, gid=12345) == []
    finally:
        shutil.rmtree(base, ignore_errors=True)


def test_each_layer_denies_what_it_should():
    if (reason := _unreadable_reason()) is not None:
        pytest.skip(reason)
    # Fork from a fresh interpreter: this pytest process may already own
    # threads (the renderer's GL thread) whose locks a forked child inherits.
    here = os.path.dirname(os.path.abspath(__file__))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([here, os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run(
        [sys.executable, os.path.abspath(__file__)], capture_output=True, text=True, env=env, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert "error" not in got, got["error"] if "error" in got else ""
    assert got == {
        "thread": "allowed",
        "read_etc": "Permission denied",
        "read_stdlib": "allowed",
        "write_tmp": "Permission denied",
        "socket": "Operation not permitted",
        "fork": "Operation not permitted",
        "exec": "Operation not permitted",
        "signal_parent": "Operation not permitted",
        "signal_self": "allowed",
        "wx_memory": "Operation not permitted",
        "raise_limit": "ValueError: not allowed to raise maximum limit",  # how Python reports EPERM
        "undo_pdeathsig": "Operation not permitted",
        "make_dumpable": "Operation not permitted",
        "wx_flip": "Operation not permitted",
        "sysv_shm": "Operation not permitted",
        "sched_parent": "Operation not permitted",
        "renice_parent": "Operation not permitted",
        "renice_my_user": "Operation not permitted",
        "pin_parent": "Operation not permitted",
        "signal_owner": "Operation not permitted",
        "threads_started": got["threads_started"],
        "layers": got["layers"],
        "uid": got["uid"],
        # address space, data, CPU seconds (SIGXCPU at 5, SIGKILL at 6), files, file size, core
        "limits": [[1 << 30] * 2, [1 << 30] * 2, [5, 6], [64, 64], [0, 0], [0, 0]],
    }
    assert got["uid"] != 0
    assert not os.path.exists("/tmp/adsl-seal-test")
    assert "ipcns" in got["layers"], got["layers"]
    if "thread-limit" in got["layers"]:  # a user namespace of its own counts only this run's threads
        assert got["threads_started"] < seal.THREADS_PER_RUN, got["threads_started"]


def test_without_bubblewrap_every_child_drops_root_itself():
    with Sandbox(SandboxConfig(timeout=3, workers=1, bubblewrap=False)) as sb:
        require_layers(sb)
        r = sb.run(BENIGN)
    assert r.ok, r.error
    assert "bubblewrap" not in r.layers
    assert ("drop-root" in r.layers) == (os.geteuid() == 0)


if __name__ == "__main__":
    print(json.dumps(in_sealed_child(_layer_checks)))
