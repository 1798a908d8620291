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
_CLONE_NEWIPC = 0x08000000
_CLONE_THREAD = 0x00010000
_PROT_EXEC = 0x4
_PROT_WRITE_EXEC = 0x2 | 0x4
_TIOCSTI = 0x5412
# fcntl commands that aim signals or leases at other processes, or watch directories
_F_SETOWN, _F_SETSIG, _F_SETOWN_EX, _F_SETLEASE, _F_NOTIFY = 8, 10, 15, 1024, 1026
_IOPRIO_WHO_PROCESS = 1
THREADS_PER_RUN = max(64, 2 * (os.cpu_count() or 1) + 16)  # RLIMIT_NPROC inside the child's user namespace
# Syscalls newer than some libseccomp builds know by name: their (asm-generic, every
# architecture) numbers. statmount/listmount expose the host mount table.
_NEW_SYSCALLS = {"statmount": 457, "listmount": 458, "open_tree_attr": 467}

_libc = ctypes.CDLL(None, use_errno=True)

# Denied with EPERM. Default is allow: this is a denylist of everything an
# aDSL program has no business doing (processes, network, privileges, kernel
# interfaces with a history of exploits).
DENIED_SYSCALLS = (
    "execve",
    "execveat",
    "fork",
    "vfork",
    "socket",
    "socketpair",
    "connect",
    "bind",
    "listen",
    "accept",
    "accept4",
    "ptrace",
    "process_vm_readv",
    "process_vm_writev",
    "process_madvise",
    "pidfd_open",
    "pidfd_getfd",
    "pidfd_send_signal",
    "mount",
    "umount2",
    "pivot_root",
    "chroot",
    "unshare",
    "setns",
    "move_mount",
    "open_tree",
    "fsopen",
    "fsmount",
    "fsconfig",
    "fspick",
    "mount_setattr",
    "bpf",
    "perf_event_open",
    "userfaultfd",
    "io_uring_setup",
    "io_uring_enter",
    "io_uring_register",
    "keyctl",
    "add_key",
    "request_key",
    "open_by_handle_at",
    "name_to_handle_at",
    "personality",
    "mknod",
    "mknodat",
    "setuid",
    "setgid",
    "setreuid",
    "setregid",
    "setresuid",
    "setresgid",
    "setfsuid",
    "setfsgid",
    "setgroups",
    "capset",
    "init_module",
    "finit_module",
    "delete_module",
    "kexec_load",
    "kexec_file_load",
    "reboot",
    "swapon",
    "swapoff",
    "acct",
    "quotactl",
    "syslog",
    "vhangup",
    "lookup_dcookie",
    "iopl",
    "ioperm",
    "settimeofday",
    "clock_settime",
    "clock_adjtime",
    "adjtimex",
    "sethostname",
    "setdomainname",
    "fanotify_init",
    "seccomp",
    "setrlimit",
    "kcmp",
    "migrate_pages",
    "move_pages",
    "mbind",
    # SysV IPC: segments and queues outlive the run (a private IPC namespace is set up too)
    "shmget",
    "shmat",
    "shmdt",
    "shmctl",
    "semget",
    "semop",
    "semtimedop",
    "semctl",
    "msgget",
    "msgsnd",
    "msgrcv",
    "msgctl",
    "mq_open",
    "mq_unlink",
    "mq_timedsend",
    "mq_timedreceive",
    "mq_notify",
    "mq_getsetattr",
    # executable memory from written data, and other rarely needed kernel surface
    "memfd_create",
    "memfd_secret",
    "modify_ldt",
    "io_setup",
    "io_submit",
    "io_pgetevents",
    "remap_file_pages",
    "ioprio_get",
    "statmount",
    "listmount",
    "open_tree_attr",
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


def unreadable_paths(paths: list[str], uid: int = NOBODY, gid: int = NOBODY) -> list[str]:
    """Library paths that ``uid`` cannot reach through the file permissions
    (a directory on the way without search permission for it, e.g. a Python
    under root's 0700 home), each with the directory that blocks it."""

    def allows(path: str, bits: int) -> bool:
        st = os.stat(path)
        shift = 6 if st.st_uid == uid else 3 if st.st_gid == gid else 0
        return (st.st_mode >> shift) & bits == bits

    blocked = []
    for path in paths:
        parts = os.path.abspath(path).split(os.sep)
        for k in range(2, len(parts)):
            ancestor = os.sep.join(parts[:k]) or os.sep
            if not allows(ancestor, 0o1):
                blocked.append(f"{path} (blocked by {ancestor}, mode {os.stat(ancestor).st_mode & 0o777:o})")
                break
        else:
            if not allows(path, 0o5 if os.path.isdir(path) else 0o4):
                blocked.append(f"{path} (mode {os.stat(path).st_mode & 0o777:o})")
    return blocked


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


def isolate_namespaces() -> list[str]:
    """Private, empty network and IPC namespaces (needs a user namespace unless
    root); returns the layers set up ("netns", "ipcns")."""
    flags = _CLONE_NEWNET | _CLONE_NEWIPC
    if os.geteuid() != 0:
        flags |= _CLONE_NEWUSER
    if _libc.unshare(flags) == 0:
        return ["netns", "ipcns"]
    if _libc.unshare(flags & ~_CLONE_NEWNET) == 0:  # some hosts refuse network namespaces only
        return ["ipcns"]
    return ["netns"] if _libc.unshare(flags & ~_CLONE_NEWIPC) == 0 else []


def own_user_namespace() -> bool:
    """After dropping root: a user namespace of the child's own, so that
    RLIMIT_NPROC counts this run's threads only (rlimit counters are per user
    namespace), then every capability held in it dropped."""
    if _libc.unshare(_CLONE_NEWUSER) != 0:
        return False
    drop_capabilities()
    return True


class _CapHeader(ctypes.Structure):
    _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]


class _CapData(ctypes.Structure):
    _fields_ = [("effective", ctypes.c_uint32), ("permitted", ctypes.c_uint32), ("inheritable", ctypes.c_uint32)]


def drop_capabilities() -> None:
    """Empty effective, permitted and inheritable sets (the ones a new user
    namespace grants its creator)."""
    header = _CapHeader(0x20080522, 0)  # _LINUX_CAPABILITY_VERSION_3
    data = (_CapData * 2)()
    if _libc.capset(ctypes.byref(header), data) != 0:
        raise SealError(f"cannot drop capabilities: {os.strerror(ctypes.get_errno())}")


def limit_threads() -> bool:
    """Bound the threads of this run (RLIMIT_NPROC); meaningful only in a user
    namespace of its own, since the count is per user and namespace."""
    try:
        resource.setrlimit(resource.RLIMIT_NPROC, (THREADS_PER_RUN, THREADS_PER_RUN))
    except (OSError, ValueError):
        return False
    return True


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


# A stand-in for the child's pid in the compiled filter; patched per child.
_PID_PLACEHOLDER = 0x7EADBEEF
_PR_SET_NO_NEW_PRIVS = 38
_PR_SET_SECCOMP = 22
_SECCOMP_MODE_FILTER = 2


class _SockFprog(ctypes.Structure):
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.c_void_p)]


def compile_seccomp() -> bytes:
    """The seccomp program as raw BPF, compiled once in the zygote (libseccomp
    takes ~10 ms per compile; a child only patches in its pid and loads it).

    Denies :data:`DENIED_SYSCALLS`, new processes (threads are fine), signals
    to other processes, writable+executable memory and making memory
    executable later, scheduling or limits of other processes, and fcntl
    commands that direct signals at others."""
    import pyseccomp as sc

    deny = sc.ERRNO(errno.EPERM)
    policy = sc.SyscallFilter(defaction=sc.ALLOW)
    for name in DENIED_SYSCALLS:
        try:
            policy.add_rule(deny, name)
        except (OSError, ValueError, RuntimeError):
            if name in _NEW_SYSCALLS:  # unknown to this libseccomp by name
                policy.add_rule(deny, _NEW_SYSCALLS[name])
            # else: not a syscall on this architecture
    policy.add_rule(deny, "clone", sc.Arg(0, sc.MASKED_EQ, _CLONE_THREAD, 0))
    policy.add_rule(sc.ERRNO(errno.ENOSYS), "clone3")  # glibc falls back to clone
    for name in ("kill", "tgkill", "tkill", "rt_sigqueueinfo", "rt_tgsigqueueinfo"):
        policy.add_rule(deny, name, sc.Arg(0, sc.NE, _PID_PLACEHOLDER))
    policy.add_rule(deny, "mmap", sc.Arg(2, sc.MASKED_EQ, _PROT_WRITE_EXEC, _PROT_WRITE_EXEC))
    for name in ("mprotect", "pkey_mprotect"):  # no W->X flip: nothing becomes executable after loading
        policy.add_rule(deny, name, sc.Arg(2, sc.MASKED_EQ, _PROT_EXEC, _PROT_EXEC))
    # scheduling, priority and I/O priority of this process only (pid 0 = the caller)
    for name in ("sched_setscheduler", "sched_setparam", "sched_setattr", "sched_setaffinity", "prlimit64"):
        policy.add_rule(deny, name, sc.Arg(0, sc.NE, 0))
    for name, self_which in (("setpriority", 0), ("ioprio_set", _IOPRIO_WHO_PROCESS)):
        policy.add_rule(deny, name, sc.Arg(0, sc.NE, self_which))  # not a process group or user
        policy.add_rule(deny, name, sc.Arg(1, sc.NE, 0))
    for command in (_F_SETOWN, _F_SETSIG, _F_SETOWN_EX, _F_SETLEASE, _F_NOTIFY):
        policy.add_rule(deny, "fcntl", sc.Arg(1, sc.EQ, command))
    policy.add_rule(deny, "ioctl", sc.Arg(1, sc.EQ, _TIOCSTI))
    policy.add_rule(deny, "prlimit64", sc.Arg(2, sc.NE, 0))  # reading limits is fine, setting is not
    # keep dying with the zygote and staying undumpable (no ptrace / /proc/pid/mem by our uid)
    policy.add_rule(deny, "prctl", sc.Arg(0, sc.EQ, _PR_SET_PDEATHSIG))
    policy.add_rule(deny, "prctl", sc.Arg(0, sc.EQ, _PR_SET_DUMPABLE))
    fd = os.memfd_create("seccomp-bpf")
    with os.fdopen(fd, "w+b") as fh:
        policy.export_bpf(fh)
        fh.seek(0)
        program = fh.read()
    if len(program) % 8 or program.count(_PID_PLACEHOLDER.to_bytes(4, "little")) == 0:
        raise SealError("unexpected seccomp program layout")
    return program


def load_seccomp(program: bytes) -> None:
    """Load :func:`compile_seccomp`'s program with this process's pid patched in."""
    try:
        code = bytearray(program)
        old, new = _PID_PLACEHOLDER.to_bytes(4, "little"), os.getpid().to_bytes(4, "little")
        for offset in range(4, len(code), 8):  # struct sock_filter {u16 code; u8 jt, jf; u32 k}
            if code[offset : offset + 4] == old:
                code[offset : offset + 4] = new
        buffer = (ctypes.c_char * len(code)).from_buffer(code)
        fprog = _SockFprog(len(code) // 8, ctypes.addressof(buffer))
        if _libc.prctl(_PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "PR_SET_NO_NEW_PRIVS failed")
        if _libc.prctl(_PR_SET_SECCOMP, _SECCOMP_MODE_FILTER, ctypes.byref(fprog), 0, 0) != 0:
            raise OSError(ctypes.get_errno(), os.strerror(ctypes.get_errno()))
    except Exception as exc:
        raise SealError(f"cannot load the seccomp filter: {exc}") from None
