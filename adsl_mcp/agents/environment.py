"""What the loop needs from the rest of the product, as a small protocol.

The loop only ever executes a program, renders and checks the result (the
renders being the critics' :class:`~adsl_mcp.agents.memory.Looks`),
stores a version and saves its trace. :class:`AppEnvironment` provides that
over the server's ``App`` (sandbox, renderer, checker, store); any object
with the same five coroutines works.
"""

from __future__ import annotations

import io
import json
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import anyio

from adsl_mcp.agents.backends import ImagePart
from adsl_mcp.agents.critic_views import joint_poses, posed_composite, reference_pair
from adsl_mcp.agents.memory import CheckSummary, Looks
from adsl_mcp.requests import CheckRequest, RenderRequest, RunRequest

__all__ = ["Execution", "Environment", "AppEnvironment", "TRACE_FILE", "read_trace", "summarize_verdicts"]

TRACE_FILE = "trace.json"
log = logging.getLogger(__name__)


@dataclass
class Execution:
    """One program run, already stored as a version (failed runs too)."""

    ok: bool
    asset_id: str
    version: int
    scene: Any = None  # adsl.scene.Scene when ok
    error: str = ""  # full error text for the Debugger (type, message, line, hint, traceback)
    error_summary: str = ""  # one line for the Coder
    default_report: dict[str, Any] | None = None  # the default checks, as stored
    seconds: float = 0.0


class Environment(Protocol):
    async def execute(self, source: str, *, asset_id: str | None, name: str | None) -> Execution: ...

    async def check(self, run: Execution, constraints: list[dict[str, Any]]) -> CheckSummary: ...

    async def render(
        self,
        run: Execution,
        *,
        constraints: Sequence[dict[str, Any]] = (),
        reference: ImagePart | None = None,
        reference_view: int = 0,
    ) -> Looks: ...

    async def save_trace(self, asset_id: str, run: dict[str, Any]) -> None: ...


def error_texts(err: Any) -> tuple[str, str]:
    """(full, one-line) texts of a program error (``type``, ``message``, ``line``, ``hint``, ...)."""
    get = (lambda k: err.get(k)) if isinstance(err, dict) else (lambda k: getattr(err, k, None))
    where = f" at line {get('line')}" if get("line") else ""
    summary = f"{get('type') or 'Error'}{where}: {get('message') or ''}"
    full = [summary]
    if get("code"):
        full.append(f"code: {get('code')}")
    if get("hint"):
        full.append(f"hint: {get('hint')}")
        summary += f" (hint: {get('hint')})"
    if get("traceback"):
        full.append(f"traceback:\n{get('traceback')}")
    return "\n".join(full), summary


def summarize_verdicts(verdicts: list[dict[str, Any]], size: list[float] | None = None) -> CheckSummary:
    """Split checker verdicts into failing errors, warnings and passes, keeping what a model reads."""
    failing, warnings, passing = [], [], []
    for d in verdicts:
        if d.get("passed"):
            passing.append(
                {k: d[k] for k in ("id", "kind", "measured", "expected", "message") if d.get(k) not in (None, "", [])}
            )
            continue
        keep = {
            k: d[k]
            for k in ("id", "kind", "message", "hint", "parts", "measured", "expected")
            if d.get(k) not in (None, "", [])
        }
        (warnings if d.get("severity", "error") == "warning" else failing).append(keep)
    summary = f"{len(passing)}/{len(verdicts)} checks passed"
    return CheckSummary(
        passed=not failing,
        failing=failing,
        warnings=warnings,
        passed_count=len(passing),
        summary=summary,
        passing=passing,
        size=size,
    )


def overall_size(scene: Any) -> list[float] | None:
    """The scene's box extent (x, y, z) in metres, rounded to what a model needs."""
    try:
        lo, hi = scene.bounds
    except Exception:  # an empty scene has no box; the checks say so
        return None
    return [round(float(h - lo_), 4) for lo_, h in zip(lo, hi, strict=True)]


class AppEnvironment:
    """The loop's environment over the server's ``App``: real sandbox, store, checker and renderer."""

    # Pixels per view: the 8-view grid is then 908 x 452 (~550 image tokens at w*h/750), which keeps a
    # round with posed views of four joints within 15k input tokens; parts stay legible.
    VIEW_SIZE = 224

    def __init__(self, app: Any, *, view_size: int = VIEW_SIZE):
        self.app = app
        self.view_size = view_size

    async def execute(self, source: str, *, asset_id: str | None, name: str | None) -> Execution:
        ex = await self.app.arun(RunRequest.of(source=source, asset_id=asset_id, name=name))
        rec = ex.record
        if ex.ok:
            return Execution(
                True, rec.asset_id, rec.version, scene=ex.scene, default_report=ex.report, seconds=ex.seconds
            )
        # The sandbox's error carries the traceback; the stored ErrorInfo does not. A
        # program that ran but assigned no `scene` has only the stored one.
        full, summary = error_texts(ex.sandbox_error if ex.sandbox_error is not None else ex.error)
        return Execution(False, rec.asset_id, rec.version, error=full, error_summary=summary, seconds=ex.seconds)

    async def check(self, run: Execution, constraints: list[dict[str, Any]]) -> CheckSummary:
        """The stored default checks plus ``constraints``, checked in a post-processing worker
        (a crash or an overrun there is an exception here, and the server goes on)."""
        verdicts = list((run.default_report or {}).get("verdicts", []))
        if constraints:
            request = CheckRequest.of(asset_id=run.asset_id, version=run.version, constraints=list(constraints))
            report = await anyio.to_thread.run_sync(self.app.check, request)
            verdicts += report["verdicts"]
        summary = summarize_verdicts(verdicts, overall_size(run.scene))
        data = json.dumps(
            {"passed": summary.passed, "summary": summary.summary, "size": summary.size, "verdicts": verdicts}, indent=1
        )
        await anyio.to_thread.run_sync(
            lambda: self.app.store.write_artifact(run.asset_id, run.version, "plan_report.json", data)
        )
        return summary

    async def render(
        self,
        run: Execution,
        *,
        constraints: Sequence[dict[str, Any]] = (),
        reference: ImagePart | None = None,
        reference_view: int = 0,
    ) -> Looks:
        """The 8-view grid at rest; with moving joints, their posed views (limits and the values
        ``constraints`` name); with a ``reference``, the reference beside view ``reference_view``."""
        app, asset_id, version = self.app, run.asset_id, run.version

        def work() -> Looks:
            from PIL import Image

            out = app.render(RenderRequest(asset_id=asset_id, version=version, size=self.view_size))
            data = out.composite.read_bytes()
            with Image.open(io.BytesIO(data)) as img:  # the bytes in hand, not a second read
                width, height = img.size
            looks = Looks(ImagePart(data, "image/png", width=width, height=height))
            try:  # the extra views help the critics; a failure leaves them with the grid
                poses = joint_poses(run.scene, constraints)
                looks.posed = posed_composite(app, asset_id, version, poses)
                looks.poses = [p.label for p in poses]
            except Exception:
                log.exception("posed views of %s v%s failed", asset_id, version)
            if reference is not None:
                try:
                    mask = app.render(
                        RenderRequest(
                            asset_id=asset_id, version=version, size=self.view_size, mode="parts", composite=False
                        )
                    )
                    looks.pair = reference_pair(
                        reference, out.files[reference_view], mask.files[reference_view], reference_view
                    )
                except Exception:
                    log.exception("reference view of %s v%s failed", asset_id, version)
            return looks

        return await anyio.to_thread.run_sync(work)

    async def save_trace(self, asset_id: str, run: dict[str, Any]) -> None:
        def append(current: bytes | None) -> str:
            runs = []
            if current:
                try:
                    runs = json.loads(current).get("runs", [])
                except (ValueError, AttributeError):
                    runs = []  # a damaged trace must not block the next run
            runs.append(run)
            return json.dumps({"asset_id": asset_id, "runs": runs}, indent=1, default=str)

        await anyio.to_thread.run_sync(self.app.store.update_file, asset_id, TRACE_FILE, append)


def read_trace(store: Any, asset_id: str) -> dict[str, Any] | None:
    """The asset's stored trace (``{"asset_id", "runs": [...]}``), or None."""
    path = store.asset_dir(asset_id) / TRACE_FILE
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except ValueError:
        return None
