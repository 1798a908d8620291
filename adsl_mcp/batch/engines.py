"""Where a batch's items run: a local process pool, or Ray tasks.

Both engines only schedule. Each item is done by the same function
(:mod:`adsl_mcp.batch.work`), so the files and records of a dataset are the
same whichever engine made them. An engine yields ``(item, record)`` as items
finish, and reports how many are running for the progress display.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.managers import BaseManager
from pathlib import Path
from typing import Any

from adsl_mcp.batch.items import Item
from adsl_mcp.batch.limits import Gate
from adsl_mcp.batch.work import Job, crash_record, pack_item, process_item, unpack_item

__all__ = ["ENGINES", "LocalEngine", "RayEngine", "default_workers"]

ENGINES = ("local", "ray")
PR_SET_PDEATHSIG = 1
CRASH_ATTEMPTS = 2  # an item in flight when its worker died this often is recorded as a crash


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


class _GateManager(BaseManager):
    pass


_GateManager.register("Gate", Gate)

_GATE: Any = None  # the gate proxy in a local worker process


def _init_local_worker(gate: Any) -> None:
    global _GATE
    _GATE = gate
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle: it stops us
    try:  # a killed batch takes its workers along, so none finishes an item after a resume began
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the pool's own pipes end them soon after
        pass


def _local_item(job: Job, item: Item) -> dict:
    return process_item(job, item, _GATE)


class LocalEngine:
    """A pool of worker processes on this machine, one App (sandbox, renderer) each."""

    name = "local"

    def __init__(self, workers: int, *, concurrency: int = 4, rpm: int = 0, rpm_window: float = 60.0):
        self.workers = workers
        self.gate_args = (concurrency, rpm, rpm_window)
        self.running = 0
        self._pool: ProcessPoolExecutor | None = None
        self._manager: _GateManager | None = None

    def run(self, job: Job, items: Sequence[Item]) -> Iterator[tuple[Item, dict]]:
        ctx = multiprocessing.get_context("spawn")  # no forked copies of this process's threads
        gate = None
        if job.mode == "create":
            self._manager = _GateManager(ctx=ctx)
            self._manager.start()
            gate = self._manager.Gate(*self.gate_args)
        crashes: dict[str, int] = {}
        todo = list(items)
        try:
            while todo:
                self._pool = ProcessPoolExecutor(
                    min(self.workers, len(todo)), mp_context=ctx, initializer=_init_local_worker, initargs=(gate,)
                )
                futures: dict[Future, Item] = {self._pool.submit(_local_item, job, item): item for item in todo}
                todo = []
                pending = set(futures)
                while pending:
                    self.running = sum(1 for f in pending if f.running())
                    done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                    for future in done:
                        item = futures[future]
                        try:
                            yield item, future.result()
                        except BrokenProcessPool:
                            # A worker died (a crash, the OOM killer): every item in flight fails with
                            # this. Retry them in a fresh pool; one that keeps dying is recorded.
                            crashes[item.id] = crashes.get(item.id, 0) + 1
                            if crashes[item.id] >= CRASH_ATTEMPTS:
                                yield (
                                    item,
                                    crash_record(
                                        job,
                                        item,
                                        "WorkerCrashed",
                                        f"the worker process died while doing this item ({crashes[item.id]} times)",
                                    ),
                                )
                            else:
                                todo.append(item)
                self._pool.shutdown(wait=True)
                self._pool = None
        finally:
            self.close()

    def close(self) -> None:
        """Stop at once: cancel what has not started and end the workers (their partial folders stay)."""
        pool, self._pool = self._pool, None
        if pool is not None:
            processes = list(getattr(pool, "_processes", {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for p in processes:
                if p.is_alive():
                    p.terminate()
            for p in processes:
                p.join(5)
        if self._manager is not None:
            self._manager.shutdown()
            self._manager = None
        self.running = 0


class _ActorGate:
    """The batch's gate as a Ray actor, with the Gate's calling convention."""

    def __init__(self, actor: Any):
        self.actor = actor

    def try_acquire(self) -> float:
        import ray

        return ray.get(self.actor.try_acquire.remote())

    def release(self) -> None:
        import ray

        ray.get(self.actor.release.remote())


def _ray_item(job: Job, item: Item, gate_actor: Any) -> tuple[dict, bytes]:
    return pack_item(job, item, _ActorGate(gate_actor) if gate_actor is not None else None)


class RayEngine:
    """Ray tasks on a cluster (``address``) or on a local Ray instance.

    Workers need ``adsl-mcp`` installed (on a cluster, on every node); each
    item's folder comes back to this machine as a zip, so the dataset needs
    no shared disk.
    """

    name = "ray"

    def __init__(
        self, workers: int, *, address: str | None = None, concurrency: int = 4, rpm: int = 0, rpm_window: float = 60.0
    ):
        self.workers = workers
        self.address = address
        self.gate_args = (concurrency, rpm, rpm_window)
        self.running = 0
        self._refs: list = []
        self._started = False  # this engine started Ray, so it stops it too

    def _init(self) -> Any:
        try:
            import ray
        except ImportError:
            raise RuntimeError("--engine ray needs Ray: pip install 'adsl-mcp[ray]'") from None
        if not ray.is_initialized():
            options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
            if self.address:
                options["address"] = self.address
            else:  # a private local instance, with this checkout importable by its workers
                root = str(Path(__file__).resolve().parents[2])
                path = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH", "")) if p)
                options.update(num_cpus=self.workers, runtime_env={"env_vars": {"PYTHONPATH": path}})
            ray.init(**options)
            self._started = True
        return ray

    def run(self, job: Job, items: Sequence[Item]) -> Iterator[tuple[Item, dict]]:
        ray = self._init()
        gate = None
        if job.mode == "create":
            # Threaded, so one worker's wait never blocks another's release.
            gate = ray.remote(Gate).options(max_concurrency=64).remote(*self.gate_args)
        # Model calls wait on the network, not the CPU: a create item takes a quarter of one.
        task = ray.remote(_ray_item).options(num_cpus=1 if job.mode == "run" else 0.25, max_retries=1)
        refs = {task.remote(job, item, gate): item for item in items}
        self._refs = list(refs)
        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1, timeout=0.5)
                self.running = min(len(pending), self.workers)
                for ref in done:
                    item = refs[ref]
                    try:
                        record, packed = ray.get(ref)
                    except ray.exceptions.RayError as exc:
                        yield item, crash_record(job, item, type(exc).__name__, str(exc))
                        continue
                    unpack_item(job.out, item.id, packed)
                    yield item, record
        finally:
            self.close()

    def close(self) -> None:
        try:
            import ray
        except ImportError:
            return
        for ref in self._refs:
            try:
                ray.cancel(ref, force=True)
            except Exception:  # already finished, or the cluster is gone
                pass
        self._refs = []
        self.running = 0
        if self._started:
            ray.shutdown()
            self._started = False
