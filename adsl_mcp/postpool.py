"""Post-processing of untrusted scenes in worker processes, with budgets.

The server hands every default check, ``check_constraints``, render and
export of a program's scene to a :class:`PostPool`: up to ``size`` worker
processes (one per CPU by default), each running :mod:`adsl_mcp.postwork`
under an address-space limit. Each call has a wall-clock budget. A worker
that crashes (a segfault in native code), overruns its budget or runs out of
memory is killed and replaced; only that call fails, with a
:class:`PostProcessFailed` naming the step, the budget and what to simplify,
and the server and every other session carry on.

Workers start lazily (the first calls pay the imports, ~1-2 s) and keep the
last scenes they decoded, so a render right after a run goes to the worker
that already holds its scene.
"""

from __future__ import annotations

import logging
import os
import select
import signal
import subprocess
import sys
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

from adsl_mcp.errors import UserError
from adsl_mcp.postwork import OUT_OF_MEMORY_STATUS, WARM_KINDS, read_frame, write_frame

log = logging.getLogger("adsl_mcp.postpool")

__all__ = ["BUDGETS", "PostPool", "PostProcessFailed"]

GiB = 1 << 30
# Wall-clock budget per step, seconds (the default checks also stop themselves
# after adsl.checks.budget.CHECK_SECONDS and report what they left).
BUDGETS = {"default_checks": 30.0, "check": 60.0, "render": 60.0, "export": 60.0}
STEP_NAMES = {"default_checks": "the default checks", "check": "check_constraints", "render": "rendering",
              "export": "the export"}  # fmt: skip
SIMPLER = ("simplify the scene: fewer parts, fewer triangles (fewer segments on round shapes), "
           "fewer parts overlapping one another")  # fmt: skip
MAX_REPLY_JSON = 64 << 20  # a report or render meta; generous
_START_TIMEOUT = 120.0
_REMEMBERED = 8  # digests per worker tracked for routing
# A call that finds every worker taken waits at most this long, then fails
# with "busy" instead of queueing behind other sessions' 60 s steps.
QUEUE_WAIT = float(os.environ.get("ADSL_MCP_POST_QUEUE_WAIT", "15"))


class PostProcessFailed(UserError):
    """A post-processing step was stopped: crashed, over budget or out of memory."""

    def __init__(self, step: str, message: str):
        super().__init__(message)
        self.step = step


@dataclass(eq=False)
class _Worker:
    proc: subprocess.Popen
    recent: OrderedDict  # digests whose scenes it holds, newest last
    warm: frozenset = frozenset(WARM_KINDS)  # what it loaded before its first call

    @property
    def render_only(self) -> bool:
        """Started to render alone: its trimesh lacks SciPy (adsl.render._gl.declare_render_only)."""
        return self.warm == frozenset({"gl"})

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None


def pool_size() -> int | None:
    """Workers per pool from ``ADSL_MCP_POST_WORKERS`` (None: one per CPU, at most 8)."""
    return int(os.environ.get("ADSL_MCP_POST_WORKERS", "0")) or None


class PostPool:
    """A bounded set of post-processing worker processes (thread-safe)."""

    def __init__(
        self,
        size: int | None = None,
        *,
        memory: int = 3 * GiB,
        budgets: dict | None = None,
        queue_wait: float = QUEUE_WAIT,
    ):
        self.size = max(1, int(size or min(os.cpu_count() or 1, 8)))
        self.queue_wait = float(queue_wait)
        self._others = 0  # calls other than default_checks holding a worker: they may not take the last one
        self.memory = int(memory)
        self.budgets = dict(BUDGETS, **(budgets or {}))
        self._idle: list[_Worker] = []
        self._count = 0  # workers alive or starting
        self._cond = threading.Condition()
        self._closed = False
        self._busy: set[_Worker] = set()
        self._starting: list[frozenset] = []  # what the workers that warm_up is starting are for
        self.replaced = 0  # workers killed or lost and replaced (for tests and logs)

    # -- lifecycle -------------------------------------------------------------
    def _spawn(self, warm: tuple[str, ...] = WARM_KINDS) -> _Worker:
        root = str(Path(__file__).resolve().parents[1])
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])),
                   OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")  # fmt: skip
        proc = subprocess.Popen(
            [sys.executable, "-m", "adsl_mcp.postwork", str(self.memory), ",".join(warm)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, cwd="/", start_new_session=True,
        )  # fmt: skip
        worker = _Worker(proc, OrderedDict(), frozenset(warm))
        try:
            hello, _ = self._receive(worker, time.monotonic() + _START_TIMEOUT)
        except (TimeoutError, EOFError, ValueError, OSError) as exc:
            self._kill(worker)
            raise RuntimeError(f"a post-processing worker did not start: {exc}") from exc
        log.info("post-processing worker %s ready", hello.get("pid"))
        return worker

    def warm_up(self, warm: tuple[str, ...] = WARM_KINDS, *, always: bool = False) -> None:
        """Start a worker that loads ``warm`` now (in the caller's thread) if
        none is running, or with ``always`` if the pool has room.

        ``adsl run --render`` starts one for ``("gl",)`` and one for
        ``("checks",)`` side by side with the sandbox: the render then waits
        for neither the checkers' imports nor the other way round."""
        with self._cond:
            if self._closed or (self._count and not always) or self._count >= self.size:
                return
            self._count += 1
            self._starting.append(frozenset(warm))
        try:
            worker = self._spawn(warm)
        except RuntimeError:
            with self._cond:
                self._count -= 1
                self._starting.remove(frozenset(warm))
                self._cond.notify_all()
            raise
        with self._cond:
            self._starting.remove(frozenset(warm))
        self._release(worker)

    def start_workers(self, *warms: tuple[str, ...]) -> None:
        """:meth:`warm_up` for each of ``warms`` at once, each in a thread of its own."""

        def start(warm: tuple[str, ...]) -> None:
            try:
                self.warm_up(warm, always=True)
            except Exception:  # reported again, with context, on first use
                log.exception("post-processing worker start-up failed")

        for warm in warms:
            threading.Thread(target=start, args=(warm,), name=f"adsl-post-start-{warm[0]}", daemon=True).start()

    def close(self) -> None:
        with self._cond:
            self._closed = True
            idle, self._idle = self._idle, []
            self._cond.notify_all()
        for worker in idle:
            self._kill(worker)

    @staticmethod
    def _kill(worker: _Worker) -> None:
        try:
            os.killpg(worker.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        for pipe in (worker.proc.stdin, worker.proc.stdout):
            try:
                pipe.close()
            except OSError:
                pass
        worker.proc.wait()

    # -- checkout --------------------------------------------------------------
    def _acquire(self, digest: str | None, need: str, op: str = "default_checks") -> _Worker | None:
        """An idle worker, or None when the caller should start a new one.

        With more than one worker, calls other than the default checks leave
        one free, so a run's checks never queue behind renders and exports.
        Waiting past ``queue_wait`` raises :class:`PostProcessFailed` ("busy").

        Preferred: one warmed for ``need`` that holds ``digest``, then one
        warmed for it, then one holding the scene, then any (a render right
        after the checks goes to the worker whose GL context is up); never a
        render-only worker for anything but a render. While
        no idle worker is warmed for ``need`` but one for it is starting,
        wait for that one rather than warm another from cold."""
        deadline = time.monotonic() + self.queue_wait
        reserved = op != "default_checks" and self.size > 1

        def wait() -> None:
            left = deadline - time.monotonic()
            if left > 0:
                self._cond.wait(left)  # the caller's loop looks again, and comes back here once time is up
                return
            raise PostProcessFailed(
                op,
                f"busy: every post-processing worker ({self.size}) has been in use "
                f"by other calls for {self.queue_wait:g} s; retry in a moment",
            )

        with self._cond:
            while True:
                if self._closed:
                    raise RuntimeError("the post-processing pool is closed")
                if reserved and self._others >= self.size - 1:
                    wait()
                    continue
                alive = [w for w in self._idle if w.alive]
                self._count -= len(self._idle) - len(alive)  # died while idle
                self._idle = alive
                fit = [w for w in self._idle if need == "gl" or not w.render_only]
                pick = max(reversed(fit), key=lambda w: (need in w.warm, digest in w.recent), default=None)
                awaited = any(need in warm for warm in self._starting)
                if pick is not None and (need in pick.warm or not awaited):
                    self._idle.remove(pick)
                    self._others += reserved
                    return pick
                if awaited:  # a worker is starting (imports): not "busy", however long it takes
                    self._cond.wait()
                    continue
                if self._count < self.size:
                    self._count += 1
                    self._others += reserved
                    return None
                wait()

    def _release(self, worker: _Worker | None) -> None:
        with self._cond:
            if worker is None or self._closed:
                self._count -= 1
                if worker is not None:
                    self._kill(worker)
            else:
                self._idle.append(worker)
            self._cond.notify_all()

    def busy_pids(self) -> list[int]:
        """Pids of the workers running a call now."""
        return [w.proc.pid for w in list(self._busy)]

    # -- calls -----------------------------------------------------------------
    def call(
        self, op: str, *, digest: str, scene_path: Path | None = None, scene_bytes: bytes = b"", **params
    ) -> object:
        """Run ``op`` on the scene in a worker and return its value.

        Raises :class:`UserError` for what the caller can fix (the worker's
        own refusal) and :class:`PostProcessFailed` when the step was stopped.
        """
        worker = self._acquire(digest, "gl" if op == "render" else "checks", op)
        try:
            return self._call(worker, op, digest, scene_path, scene_bytes, params)
        finally:
            if op != "default_checks" and self.size > 1:
                with self._cond:
                    self._others -= 1
                    self._cond.notify_all()

    def _call(
        self, worker: _Worker | None, op: str, digest: str, scene_path: Path | None, scene_bytes: bytes, params: dict
    ) -> object:
        if worker is None:
            try:
                worker = self._spawn()
            except RuntimeError:
                self._release(None)
                raise
        request = dict(params, op=op, digest=digest)
        if scene_path is not None:
            request["scene_path"] = str(scene_path)  # always: read only if the worker has dropped the scene
        try:
            reply = self._exchange(worker, op, request, b"" if digest in worker.recent or scene_path else scene_bytes)
            if reply.get("kind") == "missing":  # the worker evicted it by bytes since it was sent
                worker.recent.pop(digest, None)
                reply = self._exchange(worker, op, request, scene_bytes)
        finally:
            self._busy.discard(worker)
        if reply.get("ok"):
            worker.recent[digest] = None
            worker.recent.move_to_end(digest)
            while len(worker.recent) > _REMEMBERED:
                worker.recent.popitem(last=False)
            self._release(worker)
            return reply.get("value")
        kind = reply.get("kind")
        message = str(reply.get("message", ""))[:4000]
        if kind == "memory":
            self._replace(worker, "ran out of memory")
            raise PostProcessFailed(op, self._memory_message(op))
        self._release(worker)
        if kind == "user":
            raise UserError(message)
        # A bug in a checker, renderer or exporter: an internal error, not the caller's to fix.
        raise RuntimeError(f"{STEP_NAMES[op]} failed inside the post-processing worker: {message}")

    def _exchange(self, worker: _Worker, op: str, request: dict, payload: bytes) -> dict:
        """Send one request and wait for its reply within the step's budget; a
        worker that overruns it, dies or garbles its reply is replaced."""
        budget = self.budgets[op]
        started = time.monotonic()
        self._busy.add(worker)
        try:
            write_frame(worker.proc.stdin.fileno(), request, payload)
            reply, _ = self._receive(worker, started + budget)
        except TimeoutError:
            self._replace(worker, f"it ran over its {budget:g} s budget")
            raise PostProcessFailed(
                op, f"{STEP_NAMES[op]} did not finish within the {budget:g} s budget, so it was stopped; {SIMPLER}."
            ) from None
        except (EOFError, OSError, ValueError):
            why = self._death(worker)
            self._replace(worker, why)
            if why == f"exited with status {OUT_OF_MEMORY_STATUS}":
                raise PostProcessFailed(op, self._memory_message(op)) from None
            raise PostProcessFailed(
                op, f"{STEP_NAMES[op]} failed: the worker process {why}; {SIMPLER}. The server is unaffected."
            ) from None
        return reply

    def _memory_message(self, op: str) -> str:
        return f"{STEP_NAMES[op]} ran out of memory (limit {self.memory >> 20} MiB per worker); {SIMPLER}."

    def _replace(self, worker: _Worker, why: str) -> None:
        log.warning("post-processing worker %s %s; replacing it", worker.proc.pid, why)
        self._kill(worker)
        self.replaced += 1
        self._release(None)  # a new one starts on the next call that needs it

    @staticmethod
    def _death(worker: _Worker) -> str:
        try:
            status = worker.proc.wait(timeout=2)
        except subprocess.TimeoutExpired:
            return "stopped answering"
        if status < 0:
            name = signal.Signals(-status).name if -status in signal.Signals._value2member_map_ else -status
            return f"crashed ({name})"
        return f"exited with status {status}"

    @staticmethod
    def _receive(worker: _Worker, deadline: float) -> tuple[dict, bytes]:
        fd = worker.proc.stdout.fileno()
        left = deadline - time.monotonic()
        if left <= 0 or not select.select([fd], [], [], left)[0]:
            raise TimeoutError
        # The first byte is here; a well-behaved worker sends the rest at once.
        return read_frame(fd, MAX_REPLY_JSON)
