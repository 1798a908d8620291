"""The public API: ``Sandbox(config).run(source) -> SandboxRun``."""

from __future__ import annotations

import asyncio
import logging
import os
import signal
import threading
import time
from collections.abc import Mapping
from typing import TYPE_CHECKING

from adsl.pictures import check_pictures
from adsl_mcp.sandbox import diagnostics, protocol, tracebacks
from adsl_mcp.sandbox.config import SandboxConfig
from adsl_mcp.sandbox.result import ProgramError, SandboxRun
from adsl_mcp.sandbox.supervisor import Outcome, Zygote, ZygoteDied, supervise

if TYPE_CHECKING:
    import numpy as np

log = logging.getLogger("adsl_mcp.sandbox")

MANDATORY_LAYERS = ("rlimits", "landlock", "seccomp")
MAX_SOURCE = 1 << 20


class Sandbox:
    """Runs untrusted aDSL programs, one fresh sealed process per run.

    Thread-safe; at most ``config.workers`` programs run at once (callers
    beyond that wait). Use as a context manager or call :meth:`close`.
    """

    def __init__(self, config: SandboxConfig | None = None):
        self.config = config or SandboxConfig.from_env()
        self._slots = threading.BoundedSemaphore(self.config.workers)
        self._lock = threading.Lock()
        self._zygote: Zygote | None = None
        self._closed = False
        if self.config.unsafe_no_sandbox:
            log.warning(
                "SANDBOX DISABLED (--unsafe-no-sandbox): programs run without Landlock, seccomp "
                "or dropped privileges and can read and write your files. Trusted use only."
            )
        self._start_error: str | None = None
        try:
            self._ensure_zygote()
        except (RuntimeError, OSError) as exc:  # reported by run(); retried on the next run
            self._start_error = str(exc)
            log.error("sandbox zygote failed to start: %s", exc)

    # -- state -------------------------------------------------------------
    def _ensure_zygote(self) -> Zygote:
        with self._lock:
            if self._closed:
                raise RuntimeError("the sandbox is closed")
            if self._zygote is None or not self._zygote.alive:
                if self._zygote is not None:
                    log.warning("sandbox zygote died; restarting it")
                    self._zygote.close()
                self._zygote = None
                self._zygote = Zygote(self.config)
                self._start_error = None
                info = self._zygote.info
                if self.problems:
                    log.error("sandbox unavailable: %s", "; ".join(self.problems))
                else:
                    log.info("sandbox ready, layers: %s; %s", ", ".join(self.layers), landlock_features(info))
                for warning in self.warnings:
                    log.warning("sandbox: %s", warning)
                for missing in info.get("missing", []):
                    log.debug("zygote could not preload %s", missing)
            return self._zygote

    @property
    def layers(self) -> list[str]:
        """Layers every child establishes on this machine (from the start-up probe)."""
        zygote = self._zygote
        if zygote is None:
            return []
        return ["supervisor", "zygote"] + [name for name in zygote.info.get("layers", []) if name != "process"]

    @property
    def warnings(self) -> list[str]:
        """What works less well than it should here (the sandbox still runs)."""
        out = []
        info = self._zygote.info if self._zygote is not None else {}
        layers = set(info.get("layers", []))
        if "drop-root" in layers and "bubblewrap" not in layers:
            from adsl_mcp.sandbox.seal import NOBODY, library_paths, unreadable_paths

            blocked = unreadable_paths(library_paths())
            if blocked:
                out.append(
                    f"the interpreter's files are not readable by uid {NOBODY}, which children run as: "
                    f"{blocked[0]}; a program that imports a module the zygote did not preload will fail. "
                    "Use a Python outside root's private home, or allow others to search that directory"
                )
        abi = int(info.get("landlock_abi") or 0)
        if 0 < abi < 6:
            out.append(
                f"Landlock ABI {abi} has no signal or abstract-socket scoping; seccomp still refuses "
                "signals, sockets and fcntl F_SETOWN towards other processes"
            )
        return out

    @property
    def problems(self) -> list[str]:
        """Why mandatory layers are missing (empty when the sandbox is whole)."""
        zygote = self._zygote
        if zygote is None or self.config.unsafe_no_sandbox:
            return [self._start_error] if getattr(self, "_start_error", None) else []
        problems = list(zygote.info.get("problems", []))
        have = set(zygote.info.get("layers", []))
        for layer in MANDATORY_LAYERS:
            if layer not in have and not problems:
                problems.append(f"the {layer} layer is not available")
        return problems

    @property
    def info(self) -> dict:
        """The zygote's start-up report: ``pid`` (as its children see it),
        ``uid``, ``landlock_abi``, ``layers``, ``problems``."""
        return dict(self._zygote.info) if self._zygote is not None else {}

    @property
    def zygote_pid(self) -> int | None:
        """Host pid of the zygote process (of bubblewrap, when it wraps the zygote)."""
        return self._zygote.proc.pid if self._zygote is not None and self._zygote.alive else None

    # -- running -------------------------------------------------------------
    def run(
        self, source: str, *, timeout: float | None = None, pictures: Mapping[str, np.ndarray] | None = None
    ) -> SandboxRun:
        """Execute ``source`` in a fresh sandboxed process and return its scene
        or a diagnosed error. Never raises for anything the program does.
        ``pictures`` (name -> image array) are what ``picture(name)`` returns in
        the program; a bad one raises ``DslArgumentError`` naming it."""
        if not isinstance(source, str):
            raise TypeError(f"run: source must be a str of Python code, got {type(source).__name__}")
        pictures = check_pictures(pictures or {})  # the child trusts what it gets
        timeout = self.config.timeout if timeout is None else float(timeout)
        if not 0 < timeout <= 3600:
            raise ValueError(f"run: timeout must be in (0, 3600] seconds, got {timeout}")
        started = time.monotonic()
        if len(source.encode("utf-8", errors="replace")) > MAX_SOURCE:
            return self._failed(
                "ProgramTooLarge",
                f"the program is larger than {MAX_SOURCE} bytes",
                started,
                hint="aDSL programs are a few hundred lines; generate repeated parts with loops",
            )
        with self._slots:
            started = time.monotonic()  # time in the sandbox, not in the queue
            problems = [] if self._zygote is None and not self._closed else self.problems
            if problems:
                return self._failed(
                    "SandboxUnavailable",
                    "refusing to run: the sandbox cannot be established on this machine: " + "; ".join(problems),
                    started,
                    hint="run on Linux >= 5.13 with Landlock and seccomp enabled, or start the server with "
                    "--unsafe-no-sandbox on a trusted single-user machine",
                )
            for attempt in range(2):
                try:
                    zygote = self._ensure_zygote()
                except (RuntimeError, OSError) as exc:
                    if self._closed:
                        raise
                    self._start_error = str(exc)
                    return self._failed(
                        "SandboxError",
                        f"the sandbox worker could not be started: {exc}",
                        started,
                        hint="this is a server problem, not a program error; try again shortly",
                    )
                try:
                    outcome = supervise(zygote, source, self.config, timeout, pictures)
                    break
                except ZygoteDied:
                    if attempt:
                        return self._failed("SandboxError", "the sandbox worker process died twice in a row", started)
        try:
            return self._result(outcome, source, timeout, started)
        except Exception as exc:  # whatever a child sends, run() answers
            log.exception("could not read a sandboxed run's result")
            return self._failed(
                "SandboxError", f"the sandboxed process's result could not be read: {type(exc).__name__}", started
            )

    async def arun(
        self, source: str, *, timeout: float | None = None, pictures: Mapping[str, np.ndarray] | None = None
    ) -> SandboxRun:
        """:meth:`run` without blocking the event loop."""
        return await asyncio.to_thread(self.run, source, timeout=timeout, pictures=pictures)

    def close(self) -> None:
        with self._lock:
            self._closed = True
            if self._zygote is not None:
                self._zygote.close()
                self._zygote = None

    def __enter__(self) -> Sandbox:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # best effort: the zygote also exits when its socket closes
        try:
            self.close()
        except Exception:
            pass

    # -- classification --------------------------------------------------------
    def _failed(self, kind: str, message: str, started: float, hint: str | None = None) -> SandboxRun:
        return SandboxRun(
            ok=False,
            error=ProgramError(type=kind, message=message, hint=hint),
            seconds=time.monotonic() - started,
            layers=self.layers,
        )

    def _result(self, outcome: Outcome, source: str, timeout: float, started: float) -> SandboxRun:
        stdout = outcome.stdout.decode("utf-8", errors="replace")
        if outcome.stdout_truncated:
            stdout += f"\n[output truncated: the program printed more than {self.config.max_output} bytes]"
        header = outcome.header or {}
        # What the start-up probe proved every child gets; a child's own report
        # (untrusted) can only narrow it, e.g. when an optional layer failed.
        layers = self.layers + (["python-guard"] if self.config.python_guard else [])
        reported = header.get("layers")
        if isinstance(reported, list) and reported:
            claimed = {str(name) for name in reported} | {"supervisor", "zygote", "bubblewrap", "drop-root"}
            layers = [name for name in layers if name in claimed]
        error = self._classify(outcome, header, source, timeout)
        scene = None
        if error is None:
            try:
                scene = protocol.decode_scene(
                    outcome.scene_bytes,
                    max_unpacked=self.config.max_result,
                    max_parts=self.config.max_parts,
                    max_triangles=self.config.max_triangles,
                )
            except protocol.InvalidScene as exc:
                error = ProgramError(
                    type="InvalidScene",
                    message=f"the program's scene was refused: {exc}",
                    hint="build the scene from aDSL shapes and assets; keep names and labels short and nesting shallow",
                )
            except Exception as exc:  # run() never raises for what a child sends
                error = ProgramError(
                    type="SandboxError", message=f"the sandboxed process returned an unreadable scene: {exc}"
                )
        return SandboxRun(
            ok=error is None,
            scene=scene,
            stdout=stdout,
            error=error,
            seconds=time.monotonic() - started,
            layers=layers,
        )

    def _classify(self, outcome: Outcome, header: dict, source: str, timeout: float) -> ProgramError | None:
        line, code = tracebacks.line_from_dump(outcome.diag, source)
        if outcome.killed_for == "timeout":
            return ProgramError(**diagnostics.timeout_error(timeout, line, code))
        if outcome.killed_for == "output":
            return ProgramError(**diagnostics.output_error(self.config.max_output))
        if outcome.killed_for == "result":
            return ProgramError(
                type="SandboxError", message="the sandboxed process sent more data than any allowed scene"
            )
        if header:
            if header.get("ok") is True and header.get("error") is None:
                return None
            return ProgramError.from_untrusted(header.get("error"))
        status = outcome.status
        if status is not None and os.WIFSIGNALED(status):
            number = os.WTERMSIG(status)
            name = signal.Signals(number).name if number in signal.Signals._value2member_map_ else f"signal {number}"
            if number == signal.SIGXCPU or (number == signal.SIGKILL and outcome.seconds >= timeout * 0.9):
                return ProgramError(**diagnostics.timeout_error(timeout, line, code, cpu=True))
            if number == signal.SIGKILL:
                return ProgramError(**diagnostics.killed_error(self.config.memory, line, code))
            return ProgramError(**diagnostics.crash_error(name, line, code))
        if status is not None and os.WIFEXITED(status):
            return ProgramError(**diagnostics.exited_error(os.WEXITSTATUS(status)))
        return ProgramError(
            type="Crash",
            message="the sandboxed process ended without a result (the sandbox worker restarted)",
            hint="run the program again; if this repeats, simplify it",
        )


def landlock_features(info: dict) -> str:
    """What the running kernel's Landlock enforces, by ABI version."""
    abi = int(info.get("landlock_abi") or 0)
    if abi <= 0:
        return "Landlock unavailable"
    features = (
        ["filesystem"]
        + (["TCP bind/connect"] if abi >= 4 else [])
        + (["signal and abstract-socket scoping"] if abi >= 6 else [])
    )
    return f"Landlock ABI {abi}: {', '.join(features)}"


def check_report(sandbox: Sandbox) -> tuple[bool, str]:
    """``adsl-mcp --check-sandbox``: the layers every run gets here, and a trial run."""
    from adsl_mcp.sandbox.seal import THREADS_PER_RUN

    lines = [f"layers: {', '.join(sandbox.layers) or 'none'}", landlock_features(sandbox.info)]
    if "thread-limit" in sandbox.layers:
        lines.append(f"threads per run: at most {THREADS_PER_RUN} (RLIMIT_NPROC in the run's own user namespace)")
    lines += [f"problem: {p}" for p in sandbox.problems] + [f"warning: {w}" for w in sandbox.warnings]
    result = sandbox.run("from adsl import *\nscene = cube((1, 1, 1))\n", timeout=30)
    lines.append("trial run: ok" if result.ok else f"trial run failed: {result.error}")
    return result.ok and not sandbox.problems, "\n".join(lines)
