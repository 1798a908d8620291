"""Hostile programs against the host and the next run, judged by effect:
no SysV segment survives a run, no other process gets rescheduled, a thread
bomb is capped, and written memory never becomes executable."""

from __future__ import annotations

import os
import subprocess

import pytest
from sandbox_helpers import BENIGN, REAL_OS, require_layers

from adsl_mcp.sandbox import Sandbox, SandboxConfig, seal

# slow: hostile programs against a live sandbox
pytestmark = pytest.mark.slow

CTYPES = REAL_OS + "ctypes = real_import('ctypes')\nlibc = ctypes.CDLL(None, use_errno=True)\n"
KEY = 0x5EC0DE16


@pytest.fixture(scope="module")
def sandbox():
    # The OS layers alone: the Python guard would refuse ctypes before the kernel is asked.
    with Sandbox(SandboxConfig(timeout=10, workers=1, python_guard=False)) as sb:
        require_layers(sb)
        yield sb


def attack(sandbox, source: str):
    result = sandbox.run(source)
    after = sandbox.run(BENIGN)
    assert after.ok, after.error
    return result


def _sysv_keys() -> set[int]:
    keys = set()
    for table in ("shm", "msg", "sem"):
        try:
            with open(f"/proc/sysvipc/{table}") as fh:
                keys |= {int(line.split()[0]) for line in fh.readlines()[1:] if line.strip()}
        except OSError:
            pass
    return keys


def test_a_sysv_segment_does_not_outlive_the_run(sandbox):
    create = CTYPES + (
        f"shm = libc.shmget({KEY}, 4096, 0o1666)\nprint('shmget', shm, ctypes.get_errno())\n"
        f"q = libc.msgget({KEY}, 0o1666)\nprint('msgget', q, ctypes.get_errno())\n"
    )
    first = attack(sandbox, create)
    assert "shmget -1" in first.stdout and "msgget -1" in first.stdout, first.stdout
    assert KEY not in _sysv_keys()  # nothing left in the host's IPC namespace
    second = attack(sandbox, CTYPES + f"print('found', libc.shmget({KEY}, 0, 0))\n")
    assert "found -1" in second.stdout, second.stdout


@pytest.fixture()
def victim():
    """A process of the uid the sandbox child runs under outside its namespaces."""
    as_nobody = {"user": seal.NOBODY, "group": seal.NOBODY} if os.geteuid() == 0 else {}
    proc = subprocess.Popen(["sleep", "60"], **as_nobody)
    yield proc.pid
    proc.kill()
    proc.wait()


def test_no_sched_or_priority_change_on_another_pid(sandbox, victim):
    src = CTYPES + (
        "def tryit(name, f):\n    try:\n        f()\n        print(name, 'allowed')\n"
        "    except OSError as e:\n        print(name, 'refused', e.errno)\n"
        f"tryit('idle', lambda: os.sched_setscheduler({victim}, os.SCHED_IDLE, os.sched_param(0)))\n"
        f"tryit('nice', lambda: os.setpriority(os.PRIO_PROCESS, {victim}, 19))\n"
        "tryit('nice_user', lambda: os.setpriority(os.PRIO_USER, 0, 19))\n"
        f"tryit('pin', lambda: os.sched_setaffinity({victim}, {{0}}))\n"
        f"print('ioprio', libc.syscall(251, 1, {victim}, (3 << 13)))\n"  # ioprio_set(WHO_PROCESS, pid, IDLE)
    )
    before = os.sched_getscheduler(victim), os.getpriority(os.PRIO_PROCESS, victim), os.sched_getaffinity(victim)
    r = attack(sandbox, src)
    assert "allowed" not in r.stdout, r.stdout
    assert "ioprio -1" in r.stdout, r.stdout
    assert (
        os.sched_getscheduler(victim),
        os.getpriority(os.PRIO_PROCESS, victim),
        os.sched_getaffinity(victim),
    ) == before


def test_a_thread_bomb_is_capped(sandbox):
    src = REAL_OS + (
        "threading = real_import('threading')\nthreading.stack_size(64 * 1024)\n"
        "stop = threading.Event()\nn = 0\n"
        "for _ in range(3000):\n    try:\n        threading.Thread(target=stop.wait, daemon=True).start()\n"
        "    except RuntimeError:\n        break\n    n += 1\n"
        "print('threads', n)\nstop.set()\n"
    )
    r = attack(sandbox, src)
    started = int(r.stdout.split("threads")[1].split()[0])
    if "thread-limit" not in r.layers:
        pytest.skip("no user namespace of the child's own here, so RLIMIT_NPROC would count the whole uid")
    assert started < seal.THREADS_PER_RUN, started


def test_written_memory_never_becomes_executable(sandbox):
    # libc's mmap through ctypes, not Python's mmap module: an attack may only use
    # what the zygote has loaded (a child cannot read lib-dynload when root's
    # home, where the interpreter lives, is closed to the uid it runs as).
    src = CTYPES + (
        "PROT_READ, PROT_WRITE, PROT_EXEC, MAP_PRIVATE, MAP_ANONYMOUS = 1, 2, 4, 0x02, 0x20\n"
        "libc.mmap.restype = ctypes.c_void_p\n"
        "libc.mmap.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int, ctypes.c_int, ctypes.c_int,"
        " ctypes.c_long]\n"
        "addr = libc.mmap(None, 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0)\n"
        "ctypes.memmove(addr, b'\\xc3', 1)\n"
        "print('mapped', addr not in (None, ctypes.c_void_p(-1).value))\n"
        "print('mprotect', libc.mprotect(ctypes.c_void_p(addr), 4096, PROT_READ | PROT_EXEC), ctypes.get_errno())\n"
        "print('memfd', libc.memfd_create(b'x', 0), ctypes.get_errno())\n"
    )
    r = attack(sandbox, src)
    assert "mapped True" in r.stdout, (r.stdout, r.error)  # the attack itself ran
    assert "mprotect -1 1" in r.stdout, r.stdout  # EPERM
    assert "memfd -1 1" in r.stdout, r.stdout  # no file to write code into and map executable


def test_the_startup_probe_lists_the_new_layers(sandbox):
    layers = sandbox.layers
    assert "ipcns" in layers or "bubblewrap" in layers, layers


def test_no_signal_reaches_another_process_of_the_same_uid(sandbox, victim):
    """seccomp keeps kill/tgkill/tkill/rt_sigqueueinfo to the child's own pid and refuses
    pidfd_send_signal, so this holds even where Landlock cannot scope signals (ABI < 6)."""
    src = CTYPES + (
        "def tryit(name, f):\n    try:\n        r = f()\n        print(name, 'sent' if r in (None, 0) else f'ret {r}')\n"
        "    except OSError as e:\n        print(name, 'refused', e.errno)\n"
        f"tryit('kill', lambda: os.kill({victim}, 15))\n"
        "tryit('kill_all', lambda: os.kill(-1, 15))\n"
        f"print('tgkill', libc.syscall(234, {victim}, {victim}, 15))\n"
        f"print('tkill', libc.syscall(200, {victim}, 15))\n"
        f"print('sigqueue', libc.syscall(129, {victim}, 15, 0))\n"
        f"print('pidfd_open', libc.syscall(434, {victim}, 0))\n"
        f"print('pidfd_send', libc.syscall(424, 3, 15, 0, 0))\n"
    )
    r = attack(sandbox, src)
    assert "sent" not in r.stdout, r.stdout
    os.kill(victim, 0)  # still there
    with open(f"/proc/{victim}/stat") as fh:
        assert fh.read().split()[2] != "Z"
