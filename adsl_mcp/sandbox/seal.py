"""The OS layers applied inside each child before it runs a program.

This is the real boundary (the Python guard is not): resource limits,
dropping root, Landlock (filesystem, TCP and signal scoping) and seccomp
(no exec, fork, sockets, ptrace, namespaces...). Everything here works
unprivileged. A mandatory layer that cannot be established raises
:class:`SealError` and the child runs nothing (fail closed).
"""

from __future__ import annotations

import ctypes
import errno
import os
import resource
import sys
import sysconfig

NOBODY = 65534

_PR_SET_PDEATHSIG = 1
_PR_SET_DUMPABLE = 4
_CLONE_NEWUSER = 0x10000000
_CLONE_NEWNET = 0x40000000
_CLONE_THREAD = 0x00010000
_PROT_WRITE_EXEC = 0x2 | 0x4
_TIOCSTI = 0x5412

_libc = ctypes.CDLL(None, use_errno=True)

# Denied with EPERM. Default is allow: this is a denylist of everything an
# aDSL program has no business doing (processes, network, privileges, kernel
# interfaces with a history of exploits).
DENIED_SYSCALLS = (
    "execve", "execveat", "fork", "vfork",
    "socket", "socketpair", "connect", "bind", "listen", "accept", "accept4",
    "ptrace", "process_vm_readv", "process_vm_writev", "process_madvise",
    "pidfd_open", "pidfd_getfd", "pidfd_send_signal",
    "mount", "umount2", "pivot_root", "chroot", "unshare", "setns",
    "move_mount", "open_tree", "fsopen", "fsmount", "fsconfig", "fspick", "mount_setattr",
    "bpf", "perf_event_open", "userfaultfd", "io_uring_setup", "io_uring_enter",
    "io_uring_register", "keyctl", "add_key", "request_key", "open_by_handle_at",
    "name_to_handle_at", "personality", "mknod", "mknodat",
    "setuid", "setgid", "setreuid", "setregid", "setresuid", "setresgid",
    "setfsuid", "setfsgid", "setgroups", "capset",
    "init_module", "finit_module", "delete_module", "kexec_load", "kexec_file_load",
    "reboot", "swapon", "swapoff", "acct", "quotactl", "syslog", "vhangup",
    "lookup_dcookie", "iopl", "ioperm", "settimeofday", "clock_settime", "clock_adjtime",
    "adjtimex", "sethostname", "setdomainname", "fanotify_init", "seccomp",
    "setrlimit", "prlimit64", "kcmp", "migrate_pages", "move_pages", "mbind",
)


class SealError(RuntimeError):
    """A mandatory layer could not be established; nothing may run."""


def library_paths() -> list[str]:
    """Directories a child may read: the interpreter's stdlib, every
    site-packages on ``sys.path``, the in-tree packages, the system's shared
    libraries. Never the server's working directory or data."""
    paths: set[str] = set()
    for key in ("stdlib", "platstdlib", "purelib", "platlib"):
        value = sysconfig.get_paths().get(key)
        if value:
            paths.add(value)
    for entry in sys.path:
        if entry and ("site-packages" in entry or "dist-packages" in entry):
            paths.add(entry)
    import adsl
    import adsl_mcp

    for package in (adsl, adsl_mcp):
        paths.add(os.path.dirname(os.path.abspath(package.__file__)))
    for system in ("/usr/lib", "/usr/lib64", "/lib", "/lib64", "/usr/local/lib", "/etc/ld.so.cache"):
        paths.add(system)
    return sorted(p for p in paths if os.path.exists(p))


def landlock_abi() -> int:
    try:
        import landlockpy

        return landlockpy.abi_version()
    except Exception:  # not Linux, library missing: no Landlock
        return 0


def build_landlock(paths: list[str]):
    """A ready Landlock ruleset (built once in the zygote, enforced per child)."""
    from landlockpy import AccessFS, Ruleset, Scope

    ruleset = Ruleset(scoped=Scope.SIGNAL | Scope.ABSTRACT_UNIX_SOCKET)
    for path in paths:
        # READ_DIR on a regular file is EINVAL
        access = AccessFS.READ_FILE | (AccessFS.READ_DIR if os.path.isdir(path) else 0)
        ruleset.allow_path(path, access)
    return ruleset


def parent_death_signal() -> None:
    """Die with the zygote; no core dumps, no ptrace attach, own session."""
    _libc.prctl(_PR_SET_PDEATHSIG, 9, 0, 0, 0)
    _libc.prctl(_PR_SET_DUMPABLE, 0, 0, 0, 0)
    os.setsid()


def isolate_network() -> bool:
    """Private, empty network namespace (needs a user namespace unless root)."""
    flags = _CLONE_NEWNET if os.geteuid() == 0 else _CLONE_NEWUSER | _CLONE_NEWNET
    return _libc.unshare(flags) == 0


def drop_root() -> None:
    """Become ``nobody`` for good; verified, since rlimits don't bind root."""
    try:
        os.setgroups([])
        os.setresgid(NOBODY, NOBODY, NOBODY)
        os.setresuid(NOBODY, NOBODY, NOBODY)
    except OSError as exc:
        raise SealError(f"cannot drop root to uid {NOBODY}: {exc}") from None
    if os.getresuid() != (NOBODY,) * 3 or os.getresgid() != (NOBODY,) * 3:
        raise SealError("uid drop did not take effect")
    try:
        os.setuid(0)
    except PermissionError:
        return
    raise SealError("root could be regained after dropping privileges")


def set_rlimits(*, memory: int, cpu_seconds: int) -> None:
    """Address space, CPU seconds (SIGXCPU, then SIGKILL one second later),
    open files, file size and core dumps."""
    limits = (
        (resource.RLIMIT_AS, memory),
        (resource.RLIMIT_DATA, memory),
        (resource.RLIMIT_NOFILE, 64),
        (resource.RLIMIT_FSIZE, 0),
        (resource.RLIMIT_CORE, 0),
        (resource.RLIMIT_MEMLOCK, 0),
        (resource.RLIMIT_MSGQUEUE, 0),
    )
    try:
        for which, value in limits:
            resource.setrlimit(which, (value, value))
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_seconds, cpu_seconds + 1))
    except (OSError, ValueError) as exc:
        raise SealError(f"cannot set resource limits: {exc}") from None


def enforce_landlock(ruleset) -> None:
    try:
        ruleset.restrict()
        ruleset.close()
    except Exception as exc:
        raise SealError(f"cannot enforce Landlock: {exc}") from None


def load_seccomp() -> None:
    """Deny the syscalls in :data:`DENIED_SYSCALLS`, new processes (threads are
    fine), signals to other processes and writable+executable memory."""
    try:
        import pyseccomp as sc

        deny = sc.ERRNO(errno.EPERM)
        policy = sc.SyscallFilter(defaction=sc.ALLOW)
        for name in DENIED_SYSCALLS:
            try:
                policy.add_rule(deny, name)
            except (OSError, ValueError, RuntimeError):
                pass  # not a syscall on this architecture
        policy.add_rule(deny, "clone", sc.Arg(0, sc.MASKED_EQ, _CLONE_THREAD, 0))
        policy.add_rule(sc.ERRNO(errno.ENOSYS), "clone3")  # glibc falls back to clone
        me = os.getpid()
        policy.add_rule(deny, "kill", sc.Arg(0, sc.NE, me))
        policy.add_rule(deny, "tgkill", sc.Arg(0, sc.NE, me))
        policy.add_rule(deny, "tkill", sc.Arg(0, sc.NE, me))
        policy.add_rule(deny, "rt_sigqueueinfo", sc.Arg(0, sc.NE, me))
        policy.add_rule(deny, "rt_tgsigqueueinfo", sc.Arg(0, sc.NE, me))
        for name in ("mmap", "mprotect", "pkey_mprotect"):
            policy.add_rule(deny, name, sc.Arg(2, sc.MASKED_EQ, _PROT_WRITE_EXEC, _PROT_WRITE_EXEC))
        policy.add_rule(deny, "ioctl", sc.Arg(1, sc.EQ, _TIOCSTI))
        policy.load()
    except Exception as exc:
        raise SealError(f"cannot load the seccomp filter: {exc}") from None
