"""The per-item function: one prompt through the agent loop, or one program through run/render/check/export.

Every engine calls :func:`process_item` the same way, so a dataset does not
depend on which engine made it. Each worker process keeps one ``App`` (its
own sandbox, renderer and scratch store) for all the items it is given.

An item's folder appears whole or not at all: it is built under a partial
name and renamed into place after its ``record.json`` is written, so a
killed batch leaves only partial folders, which ``--resume`` redoes.
"""

from __future__ import annotations

import atexit
import io
import json
import os
import shutil
import tempfile
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from adsl.choices import VIEW_SIZE
from adsl_mcp.batch.items import Item, Mode

__all__ = [
    "ITEMS_DIR",
    "PARTIAL_PREFIX",
    "RECORD_FILE",
    "Job",
    "build_item",
    "crash_record",
    "item_dir",
    "pack_item",
    "process_item",
    "read_record",
    "unpack_item",
]

ITEMS_DIR = "items"
RECORD_FILE = "record.json"
PARTIAL_PREFIX = ".partial-"


@dataclass(frozen=True)
class Job:
    """What every item of one batch shares. Plain data: it travels to other processes and machines."""

    mode: Mode
    out: str  # the dataset folder
    render: bool = False
    size: int = VIEW_SIZE
    formats: tuple[str, ...] = ()
    collision: str = "auto"  # URDF/MJCF collision shapes (see App.export)
    max_rounds: int = 4
    limits: dict[str, Any] = field(default_factory=dict)  # ServerConfig sandbox limits
    llm_env: dict[str, str] = field(default_factory=dict)  # ADSL_LLM_* for create
    price_in: float | None = None  # US dollars per million input tokens
    price_out: float | None = None
    retries: int = 4  # model-call retries on rate limits and server errors
    backoff: float = 1.0  # seconds before the first retry; doubles each time


def item_dir(out: str | Path, item_id: str) -> Path:
    return Path(out) / ITEMS_DIR / item_id


_COUNTS = ("checks_passed", "checks_failed", "warnings", "model_calls", "tokens_in", "tokens_out")


def read_record(out: str | Path, item_id: str) -> dict | None:
    """The finished item's record, or None when it has not finished, or its record is damaged,
    of the wrong shape or reached through a link (then the item is done again)."""
    folder = item_dir(out, item_id)
    path = folder / RECORD_FILE
    try:
        if folder.is_symlink() or path.is_symlink():
            return None
        record = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not (
        isinstance(record, dict)
        and record.get("id") == item_id
        and isinstance(record.get("status"), str)
        and all(type(record.get(k, 0)) is int for k in _COUNTS)
    ):
        return None
    return record


_APP: Any = None


def _app(job: Job) -> Any:
    """This process's App, made on first use and closed when the process exits."""
    global _APP
    if _APP is None:
        from adsl_mcp.app import App
        from adsl_mcp.config import ServerConfig

        scratch = tempfile.mkdtemp(prefix="adsl-batch-")
        _APP = App(ServerConfig(workspace=Path(scratch), workers=1, **job.limits))

        def close() -> None:
            _APP.close()
            shutil.rmtree(scratch, ignore_errors=True)

        atexit.register(close)
    return _APP


def process_item(job: Job, item: Item, gate: Any = None) -> dict:
    """Do ``item`` straight into the dataset folder (workers that share its disk); return its record."""
    final = item_dir(job.out, item.id)
    partial = final.parent / f"{PARTIAL_PREFIX}{item.id}-{os.getpid()}"
    record = build_item(job, item, partial, gate)
    _finish(partial, final)
    return record


def build_item(job: Job, item: Item, folder: Path, gate: Any = None) -> dict:
    """Do ``item``, writing its files and ``record.json`` into ``folder``; return the record.

    ``status`` is ``ok``, ``unapproved`` (create: a program ran, the critics
    never approved) or ``failed``. Failures of the item (the program, the
    model, the sandbox) are recorded, never raised. ``gate`` is the batch's
    model-call gate (create mode).
    """
    start = time.perf_counter()
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    record: dict[str, Any] = {
        "id": item.id,
        "mode": job.mode,
        "status": "ok",
        "error": None,
        "error_type": None,
        "rounds": None,
        "approved": None,
        "stopped": None,
        "checks_passed": 0,
        "checks_failed": 0,
        "warnings": 0,
        "parts": None,
        "size": None,
        "model_calls": 0,
        "tokens_in": 0,
        "tokens_out": 0,
        "cost_usd": None,
    }
    try:
        if job.mode == "run":
            _run_program(job, item, folder, record)
        else:
            _create(job, item, folder, record, gate)
    except Exception as exc:  # an item's failure is data, never the end of the batch
        _fail(record, type(exc).__name__, str(exc))
    record["seconds"] = round(time.perf_counter() - start, 3)
    record["files"] = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())
    (folder / RECORD_FILE).write_text(json.dumps(record, indent=1))
    return record


def pack_item(job: Job, item: Item, gate: Any = None) -> tuple[dict, bytes]:
    """Do ``item`` in a scratch folder and return (record, its folder as a zip), for workers on other machines."""
    with tempfile.TemporaryDirectory(prefix="adsl-item-") as scratch:
        folder = Path(scratch) / item.id
        record = build_item(job, item, folder, gate)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for path in sorted(folder.rglob("*")):
                if path.is_file():
                    zf.write(path, path.relative_to(folder).as_posix())
        return record, buf.getvalue()


def unpack_item(out: str | Path, item_id: str, packed: bytes) -> None:
    """Install a packed item folder into the dataset, atomically."""
    final = item_dir(out, item_id)
    partial = final.parent / f"{PARTIAL_PREFIX}{item_id}-{os.getpid()}"
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    with zipfile.ZipFile(io.BytesIO(packed)) as zf:
        for name in zf.namelist():  # our own worker's zip, but never write outside the folder
            target = (partial / name).resolve()
            if not target.is_relative_to(partial.resolve()):
                raise ValueError(f"packed item {item_id!r} holds a path outside its folder: {name!r}")
        zf.extractall(partial)
    _finish(partial, final)


def _finish(partial: Path, final: Path) -> None:
    if final.is_symlink():  # planted: replace the link, never what it points at
        final.unlink()
    elif final.exists():  # a forced re-run replaces the old folder
        shutil.rmtree(final)
    os.replace(partial, final)


def crash_record(job: Job, item: Item, error_type: str, message: str) -> dict:
    """Record an item whose worker died (a crash, a kill) from outside it."""
    final = item_dir(job.out, item.id)
    final.mkdir(parents=True, exist_ok=True)
    record = {
        "id": item.id,
        "mode": job.mode,
        "status": "failed",
        "error": message[:2000],
        "error_type": error_type,
        "rounds": None,
        "approved": None,
        "stopped": None,
        "checks_passed": 0,
        "checks_failed": 0,
        "warnings": 0,
        "parts": None,
        "size": None,
        "model_calls": 0,
        "tokens_in": 0,
        "tokens_out": 0,
        "cost_usd": None,
        "seconds": None,
        "files": [],
    }
    (final / RECORD_FILE).write_text(json.dumps(record, indent=1))
    return record


def _fail(record: dict, error_type: str, message: str) -> None:
    record.update(status="failed", error_type=error_type, error=message[:2000])


def _count_checks(record: dict, report: dict | None) -> None:
    if not report:  # no report is not a pass: nothing was checked
        record["checks_failed"] += 1
        _fail(record, "ChecksUnavailable", "the default checks produced no report, so the item is unchecked")
        return
    for v in report.get("verdicts", []):
        if v.get("passed"):
            record["checks_passed"] += 1
        elif v.get("severity", "error") == "warning":
            record["warnings"] += 1
        else:
            record["checks_failed"] += 1


def _describe(record: dict, app: Any, asset_id: str, version: int) -> None:
    scene = app.scene(asset_id, version)
    lo, hi = scene.bounds
    record["parts"] = len(scene.parts)
    record["size"] = [round(float(v), 4) for v in hi - lo]


def _write(job: Job, app: Any, asset_id: str, version: int, folder: Path, report: dict) -> None:
    from adsl_mcp.pipeline import write_version

    write_version(
        app,
        asset_id,
        version,
        folder,
        report=report,
        render=job.render,
        size=job.size,
        each_view=False,
        formats=job.formats,
        collision=job.collision,
    )
    (folder / "scene.adsl").unlink(missing_ok=True)  # the store's format; the exports are the dataset


def _run_program(job: Job, item: Item, folder: Path, record: dict) -> None:
    from adsl_mcp.requests import RunRequest

    app = _app(job)
    (folder / "program.py").write_text(item.source or "", "utf-8")
    ex = app.run(RunRequest.of(source=item.source or "", name=item.id))
    if not ex.ok:
        err = ex.error
        _fail(record, getattr(err, "type", None) or "ProgramError", _error_line(err))
        return
    rid, ver = ex.record.asset_id, ex.record.version
    _count_checks(record, ex.report)
    _describe(record, app, rid, ver)
    _write(job, app, rid, ver, folder, ex.report)


def _error_line(err: Any) -> str:
    from adsl_mcp.agents.environment import error_texts

    return error_texts(err)[1] if err is not None else "the program failed"


def _create(job: Job, item: Item, folder: Path, record: dict, gate: Any) -> None:
    import anyio

    from adsl_mcp.agents.backends import backend_from_env
    from adsl_mcp.agents.environment import AppEnvironment, read_trace
    from adsl_mcp.agents.loop import AgentLoop
    from adsl_mcp.batch.limits import Gate, LimitedBackend

    app = _app(job)
    backend = LimitedBackend(
        backend_from_env(env=job.llm_env), gate or Gate(1), retries=job.retries, backoff=job.backoff
    )

    async def create():
        images = [await _reference(item.image)] if item.image else []
        loop = AgentLoop(backend, AppEnvironment(app))
        return await loop.create(
            item.request or "", images=images, max_rounds=job.max_rounds, articulated=item.articulated
        )

    try:
        result = anyio.run(create)
    finally:
        usage = backend.usage
        record.update(
            model_calls=usage.calls,
            tokens_in=usage.input_tokens,
            tokens_out=usage.output_tokens,
            retries=usage.retries,
            cost_usd=usage.cost(job.price_in, job.price_out),
        )
    record.update(rounds=result.rounds, approved=result.approved, stopped=result.stopped)
    if result.asset_id is None or result.version is None:
        _fail(record, "NoProgram", f"no round produced a program that ran ({result.stopped})")
    else:
        rid, ver = result.asset_id, result.version
        trace = read_trace(app.store, rid)
        if trace is not None:
            (folder / "trace.json").write_text(json.dumps(trace, indent=1, default=str))
        (folder / "program.py").write_bytes(app.store.artifact_path(rid, ver, "program.py").read_bytes())
        if not app.store.get_version(rid, ver).ok:
            _fail(record, "ProgramError", f"no round's program ran ({result.stopped})")
            return
        plan_report = app.store.artifact_path(rid, ver, "plan_report.json")
        report = json.loads(plan_report.read_text("utf-8")) if plan_report.is_file() else app.report(rid, ver)
        _count_checks(record, report)
        _describe(record, app, rid, ver)
        _write(job, app, rid, ver, folder, report)
        if not result.approved:  # a kept asset, but not one the critics accepted
            record["status"] = "unapproved"


async def _reference(image: str):
    """A create item's reference image: a data: URL, or a PNG/JPEG file."""
    from adsl_mcp.agents.images import decode_image, load_image

    if image.startswith("data:"):
        return await load_image(image, what="image")
    return decode_image(Path(image).read_bytes(), what=f"image {image!r}")
