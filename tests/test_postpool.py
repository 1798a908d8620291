"""Post-processing workers: a crash, an overrun or a memory blow-up costs one
call a clear error; the worker is replaced and the next call is served."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

from adsl import Asset, Cube, Sphere
from adsl.evaluate import evaluate
from adsl_mcp.errors import UserError
from adsl_mcp.postpool import PostPool, PostProcessFailed

# slow: starts, crashes and replaces worker processes
pytestmark = pytest.mark.slow


def _bytes(scene) -> tuple[str, bytes]:
    import hashlib

    data = scene.to_bytes()
    return hashlib.sha256(data).hexdigest(), data


def _pile(n: int):
    a = Asset("pile")
    rng = np.random.default_rng(1)
    for i in range(n):
        a.attach_part(f"s{i}", Sphere(0.1, center=tuple(rng.uniform(0, 0.3, 3))))
    return evaluate(a)


def _box():
    a = Asset("box")
    a.attach_part("body", Cube((0.4, 0.2, 0.1), center=(0, 0, 0.05)))
    return evaluate(a)


@pytest.fixture(scope="module")
def pool():
    p = PostPool(2)
    yield p
    p.close()


def test_default_checks_run_in_a_worker(pool):
    digest, data = _bytes(_box())
    report = pool.call("default_checks", digest=digest, scene_bytes=data)
    assert report["passed"] is True and report["verdicts"]
    # The worker kept the scene: the second call sends no bytes and still works.
    again = pool.call("default_checks", digest=digest)
    assert again == report


def test_a_crashed_worker_is_replaced(pool):
    digest, data = _bytes(_pile(160))
    failures: list[Exception] = []

    def call() -> None:
        try:
            pool.call("default_checks", digest=digest, scene_bytes=data)
        except PostProcessFailed as exc:
            failures.append(exc)

    before = pool.replaced
    worker = threading.Thread(target=call)
    worker.start()
    busy = []
    for _ in range(200):  # wait until a worker is busy with it, then crash it as native code would
        busy = pool.busy_pids()
        if busy:
            break
        time.sleep(0.05)
    assert busy
    time.sleep(0.3)
    os.kill(busy[0], signal.SIGSEGV)
    worker.join(60)
    assert len(failures) == 1
    message = str(failures[0])
    assert "the default checks failed: the worker process crashed (SIGSEGV)" in message
    assert "fewer parts" in message and "The server is unaffected" in message
    assert pool.replaced == before + 1
    digest, data = _bytes(_box())
    assert pool.call("default_checks", digest=digest, scene_bytes=data)["passed"]


def test_a_worker_over_budget_is_stopped_and_replaced():
    pool = PostPool(1, budgets={"default_checks": 0.5})
    try:
        digest, data = _bytes(_pile(160))
        started = time.monotonic()
        with pytest.raises(PostProcessFailed, match=r"the default checks did not finish within the 0\.5 s budget"):
            pool.call("default_checks", digest=digest, scene_bytes=data)
        assert time.monotonic() - started < 30  # stopped, not waited out
        assert pool.replaced == 1
        pool.budgets["default_checks"] = 60.0  # a loaded machine may need more than 0.5 s even for a box
        digest, data = _bytes(_box())
        assert pool.call("default_checks", digest=digest, scene_bytes=data)["passed"]
    finally:
        pool.close()


def test_a_refusal_is_the_callers_error_and_keeps_the_worker(pool, tmp_path):
    digest, data = _bytes(_box())
    before = pool.replaced
    with pytest.raises(UserError) as info:
        pool.call(
            "render",
            digest=digest,
            scene_bytes=data,
            folder=str(tmp_path),
            composite=False,
            params=dict(views=1, size=32, highlight=["no_such_part"]),
        )
    assert not isinstance(info.value, PostProcessFailed)
    assert "no_such_part" in str(info.value)
    assert pool.replaced == before


def test_out_of_memory_is_a_clear_error():
    # 400 MiB of address space: enough to import and decode a small scene, not a large one.
    pool = PostPool(1, memory=400 << 20)
    try:
        digest, data = _bytes(_box())
        try:
            pool.call("default_checks", digest=digest, scene_bytes=data)
        except (PostProcessFailed, RuntimeError) as exc:
            pytest.skip(f"this interpreter needs more than 400 MiB to start a worker: {exc}")
        import trimesh

        from adsl.scene import Scene

        ball = trimesh.creation.icosphere(subdivisions=7)  # 328k triangles
        big = Scene.from_meshes({f"s{i}": ball.copy().apply_translation((i * 0.5, 0, 1)) for i in range(6)})
        digest, data = _bytes(big)
        with pytest.raises(PostProcessFailed, match=r"ran out of memory \(limit 400 MiB per worker\)|crashed"):
            pool.call("default_checks", digest=digest, scene_bytes=data)
        digest, data = _bytes(_box())
        assert pool.call("default_checks", digest=digest, scene_bytes=data)["passed"]
    finally:
        pool.close()


def test_two_calls_run_at_once_on_two_workers(pool):
    digest, data = _bytes(_box())  # far within the checks' own time budget: both reports agree
    results = []
    threads = [
        threading.Thread(target=lambda: results.append(pool.call("default_checks", digest=digest, scene_bytes=data)))
        for _ in range(2)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert len(results) == 2 and results[0] == results[1]


@pytest.mark.slow
def test_a_worker_that_dropped_a_scene_gets_it_again(monkeypatch, tmp_path):
    """Another client's large scenes push the victim's out of the worker's byte-bounded
    cache; the pool still believed the worker held it and sent neither bytes nor path."""
    monkeypatch.setenv("ADSL_MCP_POST_CACHE_MB", "1")
    victim_digest, victim = _bytes(_box())
    path = tmp_path / "scene.adsl"
    path.write_bytes(victim)
    p = PostPool(1)
    try:
        p.call("default_checks", digest=victim_digest, scene_bytes=victim)
        for n in (900, 901):  # over 1 MiB each: the worker keeps only the newest
            digest, data = _bytes(_pile(n))
            p.call("default_checks", digest=digest, scene_bytes=data)
        assert p.call("default_checks", digest=victim_digest, scene_bytes=victim)["verdicts"]
        for n in (902, 903):
            digest, data = _bytes(_pile(n))
            p.call("default_checks", digest=digest, scene_bytes=data)
        assert p.call("default_checks", digest=victim_digest, scene_path=path)["verdicts"]
    finally:
        p.close()


@pytest.mark.slow
def test_a_call_that_finds_every_worker_busy_fails_fast_and_one_is_kept_for_the_default_checks():
    """Two workers: a long check holds one, the other stays for the default checks,
    and a second check waits at most queue_wait for it, then says "busy"."""
    digest, data = _bytes(_pile(400))
    box_digest, box = _bytes(_box())
    p = PostPool(2, queue_wait=1.0, budgets={"check": 30.0})
    slow = [{"kind": "not_overlapping", "a": "**", "b": "**"}]
    try:
        p.call("default_checks", digest=box_digest, scene_bytes=box)  # one worker up
        holder = threading.Thread(
            target=lambda: p.call("check", digest=digest, scene_bytes=data, constraints=slow, defaults=True)
        )
        holder.start()
        time.sleep(0.5)  # the long check holds a worker
        started = time.monotonic()
        with pytest.raises(PostProcessFailed, match="busy"):
            p.call("check", digest=box_digest, scene_bytes=box, constraints=[], defaults=False)
        assert time.monotonic() - started < 10  # not the holder's whole run
        assert p.call("default_checks", digest=box_digest, scene_bytes=box)["verdicts"]  # the kept worker
        holder.join()
    finally:
        p.close()
