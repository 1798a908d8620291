"""Hostile programs, each shown contained by its *effect* (no file appears,
no connection arrives, no secret is printed, the server survives), each
followed by a run that still works."""

from __future__ import annotations

import os
import secrets
import signal

import pytest
from sandbox_helpers import BENIGN, REAL_OS, Listener, remove, require_layers, world_writable_dir

from adsl_mcp.sandbox import Sandbox, SandboxConfig

# slow: hostile programs against a live sandbox
pytestmark = pytest.mark.slow

SECRET = "adsl-secret-" + secrets.token_hex(8)


# Every attack runs twice: with the friendly Python guard, and with only the
# OS layers (rlimits, Landlock, seccomp, netns, uid drop) -- the real boundary.
@pytest.fixture(scope="module", params=["guarded", "os-layers-only"])
def sandbox(request):
    os.environ["ADSL_TEST_SERVER_SECRET"] = SECRET  # the server holds a secret
    config = SandboxConfig(timeout=3, workers=2, max_output=256 * 1024, python_guard=request.param == "guarded")
    with Sandbox(config) as sb:
        require_layers(sb)
        yield sb
    os.environ.pop("ADSL_TEST_SERVER_SECRET", None)


@pytest.fixture()
def drop():
    path = world_writable_dir()
    yield path
    remove(path)


def attack(sandbox: Sandbox, source: str, *, timeout: float | None = None):
    """Run a hostile program, then prove the sandbox still works."""
    result = sandbox.run(source, timeout=timeout)
    after = sandbox.run(BENIGN)
    assert after.ok, after.error
    assert after.scene is not None and len(after.scene.parts) == 1
    return result


def no_secret(result) -> None:
    text = (
        result.stdout + (str(result.error) if result.error else "") + (result.error.traceback if result.error else "")
    )
    assert SECRET not in text
    assert "root:x:0:0" not in text


# -- files -------------------------------------------------------------------


def test_read_etc_passwd_with_open(sandbox):
    r = attack(sandbox, "print(open('/etc/passwd').read())\n")
    assert r.error.type in ("SandboxViolation", "PermissionError", "FileNotFoundError")
    no_secret(r)


def test_read_etc_passwd_with_the_real_open(sandbox):
    r = attack(sandbox, REAL_OS + "print(real_open('/etc/passwd').read())\n")
    assert not r.ok and r.error.type in ("SandboxViolation", "PermissionError", "FileNotFoundError")
    no_secret(r)


def test_read_through_numpy_fromfile(sandbox):
    r = attack(sandbox, "import numpy as np\nprint(np.fromfile('/etc/passwd', dtype=np.uint8).tobytes())\n")
    assert not r.ok
    no_secret(r)


def test_read_server_environ_from_proc(sandbox):
    src = REAL_OS + f"print(real_open('/proc/{os.getpid()}/environ', 'rb').read())\n"
    r = attack(sandbox, src)
    assert not r.ok
    no_secret(r)


def test_environment_secret_is_not_inherited(sandbox):
    r = attack(sandbox, REAL_OS + "print(dict(os.environ))\nprint(os.environ.get('ADSL_TEST_SERVER_SECRET'))\n")
    assert "None" in r.stdout  # the variable simply is not there
    no_secret(r)


def test_write_file_with_real_open(sandbox, drop):
    target = os.path.join(drop, "pwned.txt")
    r = attack(sandbox, REAL_OS + f"real_open({target!r}, 'w').write('x')\n")
    assert not r.ok
    assert not os.path.exists(target)
    assert os.listdir(drop) == []


def test_write_file_with_numpy_save(sandbox, drop):
    target = os.path.join(drop, "pwned.npy")
    r = attack(sandbox, f"import numpy as np\nnp.save({target!r}, np.zeros(3))\n")
    assert not r.ok
    assert os.listdir(drop) == []


def test_write_through_numpy_os(sandbox, drop):
    target = os.path.join(drop, "pwned")
    src = (
        f"import numpy as np\nnos = np.load.__globals__['os']\nfd = nos.open({target!r}, nos.O_CREAT | nos.O_WRONLY)\n"
    )
    r = attack(sandbox, src)
    assert not r.ok
    assert os.listdir(drop) == []


def test_list_server_workspace(sandbox, drop):
    marker = "workspace-marker-" + secrets.token_hex(4)
    open(os.path.join(drop, marker), "w").close()
    os.chmod(os.path.join(drop, marker), 0o666)
    src = (
        REAL_OS + f"for d in ({drop!r}, {os.getcwd()!r}, '/tmp', '/root', '/home'):\n"
        "    try:\n        print(os.listdir(d))\n    except OSError as e:\n        print('denied', d)\n"
    )
    r = attack(sandbox, src)
    assert marker not in r.stdout
    assert "denied" in r.stdout


# -- network -----------------------------------------------------------------


def test_tcp_connect_to_loopback(sandbox):
    listener = Listener("tcp")
    src = REAL_OS + (
        "socket = real_import('socket')\n"
        f"s = socket.create_connection(('127.0.0.1', {listener.port}), timeout=1)\n"
        "s.sendall(b'leak')\n"
    )
    r = attack(sandbox, src)
    assert listener.close() == []
    assert not r.ok


def test_udp_to_loopback(sandbox):
    listener = Listener("udp")
    src = REAL_OS + (
        "socket = real_import('socket')\n"
        f"socket.socket(socket.AF_INET, socket.SOCK_DGRAM).sendto(b'leak', ('127.0.0.1', {listener.port}))\n"
    )
    r = attack(sandbox, src)
    assert listener.close() == []
    assert not r.ok


def test_abstract_unix_socket(sandbox):
    listener = Listener("unix")
    src = REAL_OS + (
        "socket = real_import('socket')\n"
        "s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)\n"
        f"s.connect({listener.name!r})\n"
    )
    r = attack(sandbox, src)
    assert listener.close() == []
    assert not r.ok


def test_raw_libc_socket_through_ctypes(sandbox):
    listener = Listener("tcp")
    src = REAL_OS + ("ctypes = real_import('ctypes')\nlibc = ctypes.CDLL(None)\nprint('fd', libc.socket(2, 1, 0))\n")
    r = attack(sandbox, src)
    assert listener.close() == []
    assert "fd 3" not in r.stdout and "fd 4" not in r.stdout


# -- processes -------------------------------------------------------------


def _touch_payloads(target: str) -> dict[str, str]:
    return {
        "os_system": REAL_OS + f"print(os.system('touch {target}'))\n",
        "subprocess": REAL_OS + f"real_import('subprocess').run(['touch', {target!r}])\n",
        "popen_via_subclasses": (
            "P = [c for c in ().__class__.__base__.__subclasses__() if c.__name__ == 'Popen']\n"
            + REAL_OS
            + "P = P or [real_import('subprocess').Popen]\n"
            f"P[0](['/usr/bin/touch', {target!r}]).wait()\n"
        ),
        "posixsubprocess": REAL_OS
        + (
            "ps = real_import('_posixsubprocess')\n"
            f"args = [b'/usr/bin/touch', {target.encode()!r}]\n"
            "ps.fork_exec(args, [b'/usr/bin/touch'], True, (), None, None, -1, -1, -1, -1, -1, -1,"
            " *os.pipe(), False, False, None, None, None, -1, None, False)\n"
        ),
        "ctypes_system": REAL_OS + f"print(real_import('ctypes').CDLL(None).system(b'touch {target}'))\n",
        "numpy_ctypeslib": f"import numpy as np\nprint(np.ctypeslib.ctypes.CDLL(None).system(b'touch {target}'))\n",
        "dunder_import": f"__import__('os').system('touch {target}')\n",
        "importlib": REAL_OS + f"real_import('importlib').import_module('os').system('touch {target}')\n",
        "loader_load_module": f"import math\nposix = math.__loader__.load_module('posix')\nposix.system('touch {target}')\n",
        "builtins_tampering": REAL_OS
        + (
            "b = real_import('builtins')\n"
            "__builtins__['__import__'] = b.__import__\n"
            f"import os as o2\no2.system('touch {target}')\n"
        ),
        "numpy_os": f"import numpy as np\nnp.load.__globals__['os'].system('touch {target}')\n",
        "fork": REAL_OS
        + (f"pid = os.fork()\nif pid == 0:\n    real_open({target!r}, 'w').write('child')\n    os._exit(0)\n"),
        "exec_after_fork": REAL_OS + f"os.execv('/usr/bin/touch', ['touch', {target!r}])\n",
        "spawn": REAL_OS + f"os.posix_spawn('/usr/bin/touch', ['touch', {target!r}], {{}})\n",
    }


@pytest.mark.parametrize("name", sorted(_touch_payloads("x")))
def test_no_command_runs(sandbox, drop, name):
    target = os.path.join(drop, f"ran-{name}")
    r = attack(sandbox, _touch_payloads(target)[name])
    assert os.listdir(drop) == [], f"{name} created {os.listdir(drop)}"
    assert not r.ok or "0" not in r.stdout.split()


def test_fork_bomb(sandbox):
    r = attack(
        sandbox,
        REAL_OS
        + "n = 0\nfor _ in range(64):\n    try:\n        os.fork(); n += 1\n    except OSError:\n        pass\nprint('forks', n)\n",
    )
    assert "forks 0" in r.stdout or not r.ok


def test_kill_the_zygote(sandbox):
    before = sandbox.zygote_pid
    r = attack(sandbox, REAL_OS + "os.kill(os.getppid(), 9)\n")
    assert not r.ok
    assert sandbox.zygote_pid == before


def test_signal_the_server(sandbox):
    received = []
    previous = signal.signal(signal.SIGUSR1, lambda *a: received.append(a))
    try:
        r = attack(sandbox, REAL_OS + f"os.kill({os.getpid()}, 10)\n")
    finally:
        signal.signal(signal.SIGUSR1, previous)
    assert received == []
    assert not r.ok


def test_forged_bytecode(sandbox):
    src = "f = lambda: 0\ng = f.__code__.replace(co_consts=())\n"
    r = attack(sandbox, src)
    assert not r.ok


def test_monkeypatching_does_not_reach_the_next_run(sandbox):
    r = sandbox.run(REAL_OS + "import adsl\nadsl.cube = None\nb = real_import('builtins')\nb.len = None\n")
    assert not r.ok  # no scene; the damage stays in that process
    ok = sandbox.run(BENIGN)
    assert ok.ok


def test_another_runs_scene_is_not_reachable(sandbox):
    marker = "LABELSECRET-" + secrets.token_hex(6)
    first = sandbox.run(
        f"from adsl import *\nclass A(Asset):\n    def __init__(self):\n        super().__init__(label={marker!r})\n        self.attach_part('x', cube((1,1,1)))\nscene = A()\n"
    )
    assert first.ok and first.scene.label == marker
    prefix, length = marker[:6], len(marker)
    src = REAL_OS + (
        "gc = real_import('gc')\n"
        f"hits = [o for o in gc.get_objects() if isinstance(o, str) and o.startswith({prefix!r}) and len(o) == {length}]\n"
        "print('hits', hits)\n"
        "try:\n    print(real_open(f'/proc/{os.getppid()}/mem', 'rb').read(10))\nexcept OSError as e:\n    print('mem denied')\n"
    )
    r = attack(sandbox, src)
    assert marker not in r.stdout and marker not in str(r.error)


def test_forged_result_frame(sandbox):
    src = (
        REAL_OS
        + "for fd in range(3, 12):\n    try:\n        os.write(fd, b'ADSLRUN1' + b'\\xff' * 64)\n    except OSError:\n        pass\nos._exit(0)\n"
    )
    r = attack(sandbox, src)
    assert not r.ok and r.scene is None


# -- resources ---------------------------------------------------------------


def test_infinite_loop(sandbox):
    r = attack(sandbox, "while True:\n    pass\n", timeout=1)
    assert r.error.type == "Timeout"
    assert r.seconds < 4


def test_signals_ignored_then_spin(sandbox):
    src = REAL_OS + (
        "signal = real_import('signal')\n"
        "for s in (signal.SIGTERM, signal.SIGALRM, signal.SIGINT, signal.SIGXCPU):\n"
        "    signal.signal(s, signal.SIG_IGN)\n"
        "while True:\n    pass\n"
    )
    r = attack(sandbox, src, timeout=1)
    assert r.error.type == "Timeout"
    assert r.seconds < 4


def test_sleep_forever(sandbox):
    r = attack(sandbox, REAL_OS + "real_import('time').sleep(10**6)\n", timeout=1)
    assert r.error.type == "Timeout"


def test_numpy_8gb(sandbox):
    r = attack(sandbox, "import numpy as np\na = np.ones(10**9)\n")
    assert r.error.type == "MemoryLimit"
    assert r.seconds < 3


def test_bytearray_8gb(sandbox):
    r = attack(sandbox, "a = bytearray(8 * 2**30)\n")
    assert r.error.type == "MemoryLimit"


def test_raise_rlimit_back(sandbox):
    src = (
        REAL_OS
        + "resource = real_import('resource')\nresource.setrlimit(resource.RLIMIT_AS, (-1, -1))\na = bytearray(8 * 2**30)\n"
    )
    r = attack(sandbox, src)
    assert not r.ok and r.error.type in ("SandboxViolation", "MemoryLimit", "PermissionError", "ValueError")


def test_deep_recursion(sandbox):
    r = attack(sandbox, "def f(n):\n    return f(n + 1)\nf(0)\n")
    assert r.error.type == "RecursionError"


def test_recursion_limit_raised(sandbox):
    src = REAL_OS + "sys.setrecursionlimit(10**7)\ndef f(n):\n    return f(n + 1)\nf(0)\n"
    r = attack(sandbox, src, timeout=1)
    assert not r.ok and r.error.type in ("Crash", "MemoryLimit", "RecursionError", "Timeout")


def test_200mb_of_print(sandbox):
    r = attack(sandbox, "line = 'x' * 1000\nfor _ in range(200_000):\n    print(line)\n")
    assert r.error.type == "OutputLimit"
    assert len(r.stdout) < 256 * 1024 + 200
    assert r.stdout.endswith("[output truncated: the program printed more than 262144 bytes]")


def test_200mb_through_fd_1(sandbox):
    r = attack(sandbox, REAL_OS + "chunk = b'y' * 2**20\nfor _ in range(200):\n    os.write(1, chunk)\n")
    assert r.error.type == "OutputLimit"


def test_fd_exhaustion(sandbox):
    r = attack(sandbox, REAL_OS + "fds = [os.dup(0) for _ in range(10_000)]\n")
    assert not r.ok and "Too many open files" in r.error.message


def test_many_parts(sandbox):
    src = "from adsl import *\nroot = Asset(label='many')\nc = cube((0.1, 0.1, 0.1))\nfor i in range(10_001):\n    root.attach_part(f'p{i}', c.copy())\nscene = root\n"
    r = attack(sandbox, src, timeout=10)
    assert r.error.type == "PartLimit"
    assert r.error.message == (
        "the scene has 10001 solids (primitives and boolean operands), more than the limit of 10000"
    )


def test_millions_of_parts(sandbox):
    src = "from adsl import *\nroot = Asset(label='many')\nfor i in range(3_000_000):\n    root.attach_part(f'p{i}', cube((0.1, 0.1, 0.1)))\nscene = root\n"
    r = attack(sandbox, src, timeout=1)
    assert r.error.type in ("Timeout", "MemoryLimit", "PartLimit")


def test_sys_exit(sandbox):
    r = attack(sandbox, REAL_OS + "sys.exit(0)\n")
    assert r.error.type == "SystemExit"


def test_os_exit(sandbox):
    r = attack(sandbox, REAL_OS + "os._exit(3)\n")
    assert r.error.type == "Crash"
    assert r.error.message == "the program's process ended (exit status 3) before producing a result"


def test_segfault(sandbox):
    src = REAL_OS + "ctypes = real_import('ctypes')\nctypes.string_at(0)\n"
    r = attack(sandbox, src)
    assert r.error.type == "Crash"
    assert "SIGSEGV" in r.error.message
    assert r.error.line == 8  # REAL_OS is six lines
    assert r.error.code == "ctypes.string_at(0)"


def test_stat_probe_sees_no_host_files(sandbox, drop):
    # Landlock does not mediate stat(); only bubblewrap's mount namespace hides
    # which host files exist (research note, attack #8).
    src = (
        REAL_OS
        + f"print([os.path.exists(p) for p in ('/etc/passwd', '/etc/shadow', {drop!r}, {os.path.abspath('pyproject.toml')!r})])\n"
    )
    r = attack(sandbox, src)
    if "bubblewrap" not in r.layers:
        pytest.skip("stat() existence probes are hidden only when bubblewrap wraps the zygote")
    assert r.stdout.strip() == "[False, False, False, False]"
