"""Program tools: the DSL reference, run/edit a program, read the store."""

from __future__ import annotations

import logging
from typing import Annotated

from mcp.server.mcpserver import Context, MCPServer
from mcp.types import CallToolResult
from pydantic import Field

from adsl.choices import VIEW_COUNT, VIEW_ELEVATION, VIEW_SIZE, VIEW_SIZE_MIN
from adsl_mcp import docs
from adsl_mcp.app import RUN_STEPS, App, Execution
from adsl_mcp.edits import apply_edits
from adsl_mcp.errors import UserError, tool_errors
from adsl_mcp.image_budget import fit_images
from adsl_mcp.models import (
    MAX_EDITS,
    AssetList,
    AssetSummary,
    DslReference,
    Edit,
    ErrorInfo,
    ErrorRef,
    ProgramResult,
    ResourceLinks,
    RunResult,
    Verdict,
    VersionSummary,
)
from adsl_mcp.requests import RenderRequest, RunRequest
from adsl_mcp.store import ASSET_ID_PATTERN
from adsl_mcp.summaries import (
    box,
    checks_head,
    error_text,
    failures,
    fmt_vec,
    joint_infos,
    joint_lines,
    named,
    part_lines,
    picture_lines,
    tally,
    verdict_lines,
)
from adsl_mcp.tools._common import (
    APPENDS,
    READ_ONLY,
    Steps,
    asset_uri,
    in_thread,
    respond,
    session_of,
    version_uri,
    viewer_meta,
)

log = logging.getLogger("adsl_mcp")

AssetId = Annotated[str, Field(pattern=ASSET_ID_PATTERN, description="Asset id from run_program or list_assets.")]
Source = Annotated[
    str,
    Field(
        min_length=1,
        description=(
            "A complete aDSL program (Python): `from adsl import *`, build the asset, and end by assigning "
            "the root to `scene`. See get_dsl_reference."
        ),
    ),
]
Render = Annotated[bool, Field(description=f"Also return the {VIEW_COUNT}-view composite image of the result.")]
TEXT_PARTS = 25  # part lines in a run's text; past that, sibling parts are summed up as groups
STDOUT_CHARS = 4000  # of the program's own output, in the text (the only place it is sent)

# At most 1024 px: eight views of that are what a reply's image budget allows (render_views goes further).
ViewSize = Annotated[int, Field(ge=VIEW_SIZE_MIN, le=1024, description="Pixel size of each view in the composite.")]
Physics = Annotated[
    bool,
    Field(
        description=(
            "Also run the MuJoCo physics checks (sim_stands; sim_joint on every joint): slower, off by default."
        )
    ),
]


def register(mcp: MCPServer, app: App) -> None:
    @mcp.tool(title="aDSL reference", annotations=READ_ONLY)
    async def get_dsl_reference() -> Annotated[CallToolResult, DslReference]:
        """The aDSL language reference and a worked example. Read this before writing a program
        (also available as resources adsl://docs/reference and adsl://docs/example)."""
        with tool_errors("get_dsl_reference"):
            ref, example = docs.reference(), docs.example()
            model = DslReference(
                examples=docs.example_names(),
                uris={"reference": docs.REFERENCE_URI, "example": docs.EXAMPLE_URI, "shapes": docs.SHAPES_URI},
            )
            listing = ", ".join(model.examples) or "none installed"
            return respond(
                model, f"{ref}\n\n---\n\n{example}\n\n---\n\nExample programs (read adsl://examples/<name>): {listing}"
            )

    @mcp.tool(title="Run an aDSL program", annotations=APPENDS, meta=viewer_meta())
    async def run_program(
        source: Source,
        ctx: Context,
        asset_id: Annotated[
            str | None,
            Field(
                pattern=ASSET_ID_PATTERN,
                description=("Store the result as a new version of this asset; omit to create a new asset."),
            ),
        ] = None,
        name: Annotated[str | None, Field(max_length=120, description="Human name for a new asset.")] = None,
        render: Render = True,
        view_size: ViewSize = VIEW_SIZE,
        physics: Physics = False,
        pictures: Annotated[
            dict[str, str] | None,
            Field(
                max_length=64,
                description=(
                    "Images the program reads by name with picture('name') (for decal / set_texture): "
                    "name -> base64 PNG, JPEG or WebP (a data: URL is fine), at most 1024 px a side. "
                    "Stored with the version; omitted, a new version of an asset keeps the ones it had."
                ),
            ),
        ] = None,
    ) -> Annotated[CallToolResult, RunResult]:
        """Execute an aDSL program in the sandbox and store it as a new version. Returns diagnostics
        (error type, line, hint) when it fails, else the part boxes, joints, the default checks
        (floating parts, interpenetration, grounding, joints) and, with render, the 8-view image.
        A failed run is stored too (status failed) and returned with isError, so edit_program can fix it."""
        with tool_errors("run_program"):
            request = RunRequest.of(
                source=source,
                asset_id=asset_id,
                name=name,
                physics=physics,
                session=session_of(ctx, app.principal),
                pictures=pictures,
            )
            return await _run(app, ctx, request, render=render, view_size=view_size)

    @mcp.tool(title="Edit and re-run a program", annotations=APPENDS, meta=viewer_meta())
    async def edit_program(
        asset_id: AssetId,
        edits: Annotated[
            list[Edit],
            Field(
                min_length=1,
                max_length=MAX_EDITS,
                description=(
                    "Exact replacements applied in order to the asset's latest program; each `old` must "
                    'occur exactly once, unless the edit sets "count" (n or "all") to replace every match.'
                ),
            ),
        ],
        ctx: Context,
        render: Render = True,
        view_size: ViewSize = VIEW_SIZE,
        from_version: Annotated[
            int | None,
            Field(
                ge=1,
                description=(
                    "Edit this version's program instead of the latest (e.g. to go back to the last working one)."
                ),
            ),
        ] = None,
    ) -> Annotated[CallToolResult, RunResult]:
        """Apply exact search/replace edits to the asset's latest program, then run it like
        run_program and store the result as a new version (its parent is the edited version).
        An edit with "count": "all" (or a number) replaces every match, e.g. a name used five times.
        If an edit does not match as often as required (once by default), nothing runs and nothing is stored."""
        with tool_errors("edit_program"):
            base = await in_thread(app.store.get_version, asset_id, from_version)
            source = await in_thread(app.store.read_program, asset_id, base.version)
            # off the event loop: matching and the near-miss search are bounded but not free
            new_source = await in_thread(
                apply_edits,
                source,
                [e.model_dump(exclude_none=True) for e in edits],
                max_chars=app.config.max_source_chars,
            )
            request = RunRequest.of(
                source=new_source, asset_id=asset_id, parent=base.version, session=session_of(ctx, app.principal)
            )
            return await _run(app, ctx, request, render=render, view_size=view_size)

    @mcp.tool(title="Get a stored program", annotations=READ_ONLY)
    async def get_program(
        asset_id: AssetId,
        version: Annotated[int | None, Field(ge=1, description="Version number; omit for the latest.")] = None,
    ) -> Annotated[CallToolResult, ProgramResult]:
        """The program text of a stored version (the latest by default) and the asset's history."""
        with tool_errors("get_program"):
            rec = await in_thread(app.store.get_version, asset_id, version)
            source = await in_thread(app.store.read_program, asset_id, rec.version)
            history = await in_thread(app.store.versions, asset_id)
            run = await in_thread(app.store.read_json, asset_id, rec.version, "run.json") or {}
            err = ErrorInfo(**run["error"]) if run.get("error") else None
            model = ProgramResult(
                asset_id=asset_id,
                version=rec.version,
                status=rec.status,
                error=_error_ref(err),
                uri=version_uri(asset_id, rec.version, "program.py"),
                versions=[
                    VersionSummary(
                        version=v.version,
                        parent=v.parent,
                        status=v.status,
                        created=v.created,
                        checks_passed=v.checks_passed,
                        error_type=v.error_type,
                    )
                    for v in history
                ],
            )
            head = f"# {asset_id} v{rec.version} ({rec.status}" + (f": {err.type} line {err.line}" if err else "") + ")"
            return respond(model, f"{head}\n# history: {_history(history)}\n{source}")

    @mcp.tool(title="List stored assets", annotations=READ_ONLY)
    async def list_assets(
        offset: Annotated[int, Field(ge=0, description="Skip this many (most recently updated first).")] = 0,
        limit: Annotated[int, Field(ge=1, le=500, description="Return at most this many.")] = 50,
        query: Annotated[
            str | None,
            Field(max_length=120, description=("Only assets whose id or name contains this text (case-insensitive).")),
        ] = None,
    ) -> Annotated[CallToolResult, AssetList]:
        """Stored assets, most recently updated first, with their latest version and status."""
        with tool_errors("list_assets"):
            assets, total = await in_thread(app.store.list_assets, limit=limit, offset=offset, query=query)
            rows = [
                AssetSummary(
                    asset_id=a.asset_id,
                    name=a.name,
                    latest=a.latest,
                    latest_status=a.latest_status,
                    versions=a.versions,
                    updated=a.updated,
                    uri=asset_uri(a.asset_id),
                )
                for a in assets
            ]
            nxt = offset + len(rows) if offset + len(rows) < total else None
            model = AssetList(assets=rows, total=total, next_offset=nxt)
            lines = [f"{total} asset(s)" + (f"; showing {offset + 1}-{offset + len(rows)}" if rows else "")]
            lines += [f"  {r.asset_id}  {r.name!r}  v{r.latest} {r.latest_status}" for r in rows]
            if nxt is not None:
                more = f", query={query!r}" if query else ""
                lines.append(f"more: list_assets(offset={nxt}{more})")
            return respond(model, "\n".join(lines))


async def _run(app: App, ctx: Context, request: RunRequest, *, render: bool, view_size: int) -> CallToolResult:
    steps = Steps(ctx, RUN_STEPS + render)
    ex = await app.arun(request, progress=steps.threaded())
    return await finish_run(app, ex, steps, render=render, view_size=view_size)


async def finish_run(app: App, ex: Execution, steps: Steps, *, render: bool, view_size: int) -> CallToolResult:
    """The run_program result for a stored execution (shared with the agent tools)."""
    if not ex.ok:
        return _failed_result(ex)
    model, lines = _ok_result(app, ex)
    images = []
    if render:
        await steps(RUN_STEPS, f"rendering {VIEW_COUNT} views")
        try:
            request = RenderRequest(
                asset_id=model.asset_id,
                version=model.version,
                size=view_size,
                session=session_of(steps.ctx, app.principal),
            )
            rendered = await in_thread(app.render, request)
        except Exception as exc:  # the run itself succeeded; say why there is no picture
            log.warning("render after run failed: %s", exc, exc_info=not isinstance(exc, UserError))
            lines.append(f"render failed ({type(exc).__name__}: {exc}); call render_views to retry.")
        else:
            fitted = await in_thread(fit_images, [rendered.composite.read_bytes()])
            images.extend(fitted.contents)
            model.rendered = True
            lines.append(
                f"image: {len(rendered.files)} views (azimuths "
                f"{', '.join(f'{a:g}' for a in rendered.azimuths)} deg, elevation {VIEW_ELEVATION:g} deg), "
                "left to right, top to bottom."
            )
            if fitted.note:
                lines.append(fitted.note)
    if ex.stdout.strip():
        lines.append(f"stdout:\n{_clip(ex.stdout, STDOUT_CHARS)}")
    if not model.checks.passed:
        lines.append("Next: fix the failed checks with edit_program, then re-check.")
    return respond(model, "\n".join(lines), images)


def _error_ref(err: ErrorInfo | None) -> ErrorRef | None:
    return None if err is None else ErrorRef(type=err.type, line=err.line)


def _history(versions) -> str:
    """``v1 failed (NameError), v2 ok, v3 ok (checks failed)``: the last 10 versions."""

    def one(v) -> str:
        note = v.error_type or ("checks failed" if v.checks_passed is False else "")
        return f"v{v.version} {v.status}" + (f" ({note})" if note else "")

    shown = versions[-10:]
    return ("... " if len(versions) > len(shown) else "") + ", ".join(one(v) for v in shown)


def _failed_result(ex: Execution) -> CallToolResult:
    rec = ex.record
    model = RunResult(
        ok=False,
        asset_id=rec.asset_id,
        version=rec.version,
        parent=rec.parent,
        status="failed",
        error=_error_ref(ex.error),
        seconds=round(ex.seconds, 3),
        resources=ResourceLinks(program=version_uri(rec.asset_id, rec.version, "program.py")),
    )
    text = (
        f"FAILED: the program did not produce a scene; stored as {rec.asset_id} v{rec.version} "
        f"(status failed).\n{error_text(ex.error)}\n"
        f"Fix it with edit_program(asset_id={rec.asset_id!r}, edits=[{{old, new}}]) "
        "or run_program with the corrected source."
    )
    if ex.stdout.strip():
        text += f"\nstdout:\n{_clip(ex.stdout, STDOUT_CHARS)}"
    return respond(model, text, is_error=True)


def _ok_result(app: App, ex: Execution) -> tuple[RunResult, list[str]]:
    """Structured result and text lines for a run that produced a scene."""
    rec, scene = ex.record, ex.scene
    report = ex.report or {
        "passed": False,
        "verdicts": [],
        "summary": "default checks unavailable (server error, see its log)",
    }
    verdicts = named([Verdict(**v) for v in report.get("verdicts", [])])
    checks = tally(verdicts)
    if not ex.report:
        checks.passed = False

    def uri(rel: str) -> str:
        return version_uri(rec.asset_id, rec.version, rel)

    links = ResourceLinks(
        program=uri("program.py"),
        report=uri("report.json"),
        scene_glb=uri("scene.glb"),
        robot_urdf=uri("robot.urdf") if scene.joints else None,
        views=[uri(f"views/{i}.png") for i in range(VIEW_COUNT)],
    )
    b = scene.bounds
    model = RunResult(
        ok=True,
        asset_id=rec.asset_id,
        version=rec.version,
        parent=rec.parent,
        status="ok",
        seconds=round(ex.seconds, 3),
        part_count=len(scene.parts),
        joint_count=len(scene.joints),
        triangle_count=scene.triangle_count,
        bounds=box(b),
        checks=checks,
        resources=links,
    )
    lines = [
        f"OK: stored {rec.asset_id} v{rec.version}"
        + (f" (parent v{rec.parent})" if rec.parent else "")
        + f": {len(scene.parts)} parts, {scene.triangle_count} triangles, {ex.seconds:.2f} s.",
        f"overall size (x, y, z) = {fmt_vec(b[1] - b[0])}, min corner {fmt_vec(b[0])}, max corner {fmt_vec(b[1])}",
        "parts:",
    ]
    lines += part_lines(scene, min(app.config.max_parts_listed, TEXT_PARTS))
    lines += picture_lines(scene)
    lines += joint_lines(joint_infos(scene))
    if not ex.report:
        lines.append(f"default checks: FAILED: {report['summary']}")
    else:
        lines.append(f"default checks: {'PASSED' if checks.passed else 'FAILED'}: {checks_head(checks)}")
    lines += verdict_lines(failures(verdicts))
    return model, lines


def _clip(text: str, limit: int = 8000) -> str:
    return text if len(text) <= limit else text[:limit] + f"\n... ({len(text) - limit} more characters)"
