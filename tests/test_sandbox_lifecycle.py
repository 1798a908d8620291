"""The sandbox as a service: restarts, no leaks, bounded concurrency, config."""

from __future__ import annotations

import asyncio
import logging
import os
import signal
import threading
import time

import psutil
import pytest
from sandbox_helpers import BENIGN, REAL_OS, require_layers, zygote_process

from adsl_mcp.sandbox import Sandbox, SandboxConfig
from adsl_mcp.sandbox.config import parse_bytes

# slow: starts, times out and restarts sandboxes
pytestmark = pytest.mark.slow

SPIN = "import math\nt = 0.0\nfor i in range(1_000_000):\n    t += math.sqrt(i)\n"


@pytest.fixture(scope="module")
def sandbox():
    with Sandbox(SandboxConfig(timeout=5, workers=2)) as sb:
        require_layers(sb)
        yield sb


def test_program_runs_in_a_separate_unprivileged_process(sandbox):
    r = sandbox.run(REAL_OS + "print(os.getpid(), os.getppid(), os.getuid(), os.getgid())\n" + BENIGN)
    assert r.ok, r.error
    pid, ppid, uid, gid = map(int, r.stdout.split())
    assert pid not in (os.getpid(), sandbox.zygote_pid, sandbox.info["pid"])
    assert ppid == sandbox.info["pid"]  # the zygote, as the child sees it
    assert uid != 0 and gid != 0
    if os.geteuid() == 0:
        assert (uid, gid) == (65534, 65534)
        assert "drop-root" in r.layers


def test_crashed_zygote_is_restarted(sandbox):
    old = sandbox.zygote_pid
    os.kill(old, signal.SIGKILL)
    deadline = time.monotonic() + 5
    while (
        psutil.pid_exists(old) and psutil.Process(old).status() != psutil.STATUS_ZOMBIE and time.monotonic() < deadline
    ):
        time.sleep(0.01)
    r = sandbox.run(BENIGN)
    assert r.ok, r.error
    assert sandbox.zygote_pid not in (None, old)
    assert not psutil.pid_exists(old) or psutil.Process(old).status() != psutil.STATUS_ZOMBIE


def test_a_killed_zygote_is_replaced_even_when_the_next_run_comes_at_once(sandbox):
    # No waiting for the reader thread to notice: the very next run must not
    # find the dead zygote "alive" twice and give up.
    old = sandbox.zygote_pid
    os.kill(old, signal.SIGKILL)
    psutil.Process(old).wait(timeout=5)
    r = sandbox.run(BENIGN)
    assert r.ok, r.error
    assert sandbox.zygote_pid not in (None, old)


def test_the_zygote_outlives_the_thread_that_started_it():
    # Servers start the sandbox lazily, often from a worker thread that then
    # exits (asyncio.to_thread). The zygote must not die with that thread.
    started = {}
    t = threading.Thread(target=lambda: started.setdefault("sb", Sandbox(SandboxConfig(timeout=5, workers=1))))
    t.start()
    t.join()
    with started["sb"] as sb:
        pid = sb.zygote_pid
        time.sleep(0.3)  # what a thread-bound parent-death signal would need to strike
        assert psutil.pid_exists(pid) and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        r = sb.run(BENIGN)
        assert r.ok, r.error
        assert sb.zygote_pid == pid


def test_the_zygote_goes_when_the_server_is_killed(tmp_path):
    import subprocess
    import sys

    server = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from adsl_mcp.sandbox import Sandbox, SandboxConfig\n"
            "sb = Sandbox(SandboxConfig(timeout=5, workers=1))\n"
            "print(sb.zygote_pid, flush=True)\n"
            "time.sleep(60)\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        zygote = psutil.Process(int(server.stdout.readline()))
        family = [zygote] + zygote.children(recursive=True)
        server.kill()
        server.wait(timeout=5)
        _gone, alive = psutil.wait_procs(family, timeout=10)
        assert alive == []
    finally:
        server.kill()


def test_no_zombies_and_no_descriptor_leaks(sandbox):
    sandbox.run(BENIGN)
    me = psutil.Process()
    fds_before = me.num_fds()
    for source in (BENIGN, "raise ValueError('x')\n", "while True: pass\n", REAL_OS + "os._exit(1)\n"):
        sandbox.run(source, timeout=1)
    time.sleep(0.1)
    assert me.num_fds() == fds_before
    zygote = zygote_process(sandbox)
    assert [c for c in zygote.children() if c.status() == psutil.STATUS_ZOMBIE] == []
    assert [c for c in me.children() if c.status() == psutil.STATUS_ZOMBIE] == []


def test_no_files_are_left_behind(sandbox):
    def owned_by_nobody():
        found = set()
        for root in ("/tmp", "/dev/shm"):
            for name in os.listdir(root):
                try:
                    if os.lstat(os.path.join(root, name)).st_uid == 65534:
                        found.add(os.path.join(root, name))
                except FileNotFoundError:
                    pass
        return found

    before = owned_by_nobody()
    for _ in range(3):
        assert sandbox.run(BENIGN).ok
    sandbox.run("import numpy as np\nnp.save('/tmp/x.npy', np.zeros(2))\n")
    assert owned_by_nobody() == before


def test_concurrency_is_bounded_by_workers(sandbox):
    zygote = zygote_process(sandbox)
    seen = []
    stop = threading.Event()

    def sample():
        while not stop.is_set():
            try:
                seen.append(len(zygote.children()))
            except psutil.Error:
                pass
            time.sleep(0.005)

    poller = threading.Thread(target=sample)
    poller.start()
    results = []
    threads = [threading.Thread(target=lambda: results.append(sandbox.run(SPIN + BENIGN))) for _ in range(5)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stop.set()
    poller.join()
    assert all(r.ok for r in results), [r.error for r in results]
    assert max(seen) == 2


async def test_arun(sandbox):
    results = await asyncio.gather(sandbox.arun(BENIGN), sandbox.arun("x = 1\n"))
    assert results[0].ok
    assert results[1].error.type == "MissingScene"


def test_close_stops_the_zygote():
    sb = Sandbox(SandboxConfig(timeout=2, workers=1))
    pid = sb.zygote_pid
    assert sb.run(BENIGN).ok
    sb.close()
    deadline = time.monotonic() + 5
    while psutil.pid_exists(pid) and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not psutil.pid_exists(pid)
    with pytest.raises(RuntimeError, match="the sandbox is closed"):
        sb.run(BENIGN)


def test_unsafe_mode_is_loud_and_really_unconfined(caplog):
    with caplog.at_level(logging.WARNING, logger="adsl_mcp.sandbox"):
        sb = Sandbox(SandboxConfig(timeout=3, workers=1, unsafe_no_sandbox=True, python_guard=False))
    with sb:
        assert "SANDBOX DISABLED (--unsafe-no-sandbox)" in caplog.text
        assert "landlock" not in sb.layers and "seccomp" not in sb.layers
        r = sb.run(REAL_OS + "print(real_open('/etc/hostname').read().strip() != '')\n" + BENIGN)
        assert r.ok and r.stdout.strip() == "True"
        assert "rlimits" in r.layers
        assert sb.run("while True: pass\n", timeout=1).error.type == "Timeout"


def test_run_rejects_bad_arguments(sandbox):
    with pytest.raises(TypeError, match="run: source must be a str of Python code, got bytes"):
        sandbox.run(b"x = 1")
    with pytest.raises(ValueError, match=r"run: timeout must be in \(0, 3600\] seconds, got -1.0"):
        sandbox.run("x = 1", timeout=-1)
    r = sandbox.run("x = 1\n" * 300_000)
    assert r.error.type == "ProgramTooLarge"


def test_config_from_env():
    cfg = SandboxConfig.from_env({"ADSL_MCP_TIMEOUT": "12.5", "ADSL_MCP_MEMORY": "1G"}, workers=3)
    assert (cfg.timeout, cfg.memory, cfg.workers) == (12.5, 1 << 30, 3)
    assert SandboxConfig.from_env({}).timeout == 30.0
    assert SandboxConfig.from_env({}).memory == 2 << 30
    assert SandboxConfig().workers == (os.cpu_count() or 1)
    with pytest.raises(ValueError, match="memory size must be a number of bytes or like '2G' / '512M', got 'lots'"):
        SandboxConfig(memory="lots")
    assert parse_bytes("512M") == 512 << 20 and parse_bytes("1.5GiB") == int(1.5 * (1 << 30))
    assert parse_bytes("300", bare=1 << 20) == 300 << 20 and parse_bytes("300B", bare=1 << 20) == 300


@pytest.mark.parametrize(
    "variable, text, field, expected",
    [
        ("ADSL_MCP_MEMORY", "1024", "memory", 1 << 30),  # a bare number is MiB, like --memory
        ("ADSL_MCP_MEMORY", "512M", "memory", 512 << 20),
        ("ADSL_MCP_MEMORY", "1073741824B", "memory", 1 << 30),
        ("ADSL_MCP_MAX_OUTPUT", "64K", "max_output", 64 << 10),
        ("ADSL_MCP_MAX_OUTPUT", "1M", "max_output", 1 << 20),
        ("ADSL_MCP_MAX_OUTPUT", "5000", "max_output", 5000),  # a bare number is bytes
        ("ADSL_MCP_MAX_PARTS", "25", "max_parts", 25),
        ("ADSL_MCP_MAX_TRIANGLES", " 4000 ", "max_triangles", 4000),
    ],
)
def test_each_limit_variable_is_read(variable, text, field, expected):
    cfg = SandboxConfig.from_env({variable: text})
    assert getattr(cfg, field) == expected
    assert getattr(SandboxConfig.from_env({variable: text}, **{field: 7_777_777_777}), field) == 7_777_777_777


@pytest.mark.parametrize(
    "variable, text, message",
    [
        (
            "ADSL_MCP_TIMEOUT",
            "soon",
            "ADSL_MCP_TIMEOUT='soon' is not a number: give a number of seconds, more than 0 and at most 3600",
        ),
        (
            "ADSL_MCP_TIMEOUT",
            "7200",
            "ADSL_MCP_TIMEOUT='7200' is out of range: give a number of seconds, more than 0 and at most 3600",
        ),
        (
            "ADSL_MCP_MEMORY",
            "100",
            "ADSL_MCP_MEMORY='100' is out of range: give MiB, or a size like '512M' or '2G', at least 256 MiB",
        ),
        (
            "ADSL_MCP_MEMORY",
            "lots",
            "ADSL_MCP_MEMORY='lots' is not a size: give MiB, or a size like '512M' or '2G', at least 256 MiB",
        ),
        (
            "ADSL_MCP_MAX_OUTPUT",
            "1000",
            "ADSL_MCP_MAX_OUTPUT='1000' is out of range: give bytes, or a size like '64K' or '1M', at least 1024 bytes",
        ),
        ("ADSL_MCP_MAX_PARTS", "0", "ADSL_MCP_MAX_PARTS='0' is out of range: give a whole number of parts, at least 1"),
        (
            "ADSL_MCP_MAX_PARTS",
            "ten",
            "ADSL_MCP_MAX_PARTS='ten' is not a whole number: give a whole number of parts, at least 1",
        ),
        (
            "ADSL_MCP_MAX_TRIANGLES",
            "-5",
            "ADSL_MCP_MAX_TRIANGLES='-5' is out of range: give a whole number of triangles, at least 1",
        ),
    ],
)
def test_a_bad_limit_variable_names_itself_its_value_and_the_range(variable, text, message):
    with pytest.raises(ValueError) as exc:
        SandboxConfig.from_env({variable: text})
    assert str(exc.value) == message


def test_refuses_to_run_when_a_mandatory_layer_is_missing():
    with Sandbox(SandboxConfig(timeout=2, workers=1)) as sb:
        # as the zygote reports it on a kernel without Landlock
        sb._zygote.info["problems"] = ["Landlock is not available on this kernel"]
        sb._zygote.info["layers"] = [x for x in sb._zygote.info["layers"] if x != "landlock"]
        r = sb.run(BENIGN)
    assert not r.ok and r.scene is None
    assert r.error.type == "SandboxUnavailable"
    assert r.error.message == (
        "refusing to run: the sandbox cannot be established on this machine: Landlock is not available on this kernel"
    )
    assert r.error.hint == (
        "run on Linux >= 5.13 with Landlock and seccomp enabled, or start the server with "
        "--unsafe-no-sandbox on a trusted single-user machine"
    )


def test_works_when_the_server_holds_many_descriptors(sandbox):
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard != resource.RLIM_INFINITY and hard < 1300:
        pytest.skip(f"RLIMIT_NOFILE hard limit {hard} is too low for this check")
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, 1300), hard))
    fds = [os.open("/dev/null", os.O_RDONLY) for _ in range(1100)]  # pushes pipe fds past 1024
    try:
        r = sandbox.run(BENIGN)
        assert r.ok, r.error
    finally:
        for fd in fds:
            os.close(fd)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
