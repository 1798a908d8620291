"""MCP tools of the built-in agent loop: plan, critique, create, edit.

They need a model (see :mod:`adsl_mcp.agents.backends`); without one they
return a clear error and the rest of the server works as before.
"""

from __future__ import annotations

import logging
from typing import Annotated, Any

import anyio
from mcp.server.mcpserver import Context, MCPServer
from mcp.server.mcpserver.exceptions import ToolError
from mcp.types import CallToolResult, ToolAnnotations
from pydantic import BaseModel, Field

from adsl_mcp.agents.backends import Backend, BackendError, ImagePart, NotConfigured, backend_from_env
from adsl_mcp.agents.environment import TRACE_FILE, AppEnvironment, Execution, read_trace
from adsl_mcp.agents.images import ImageInputError, load_image
from adsl_mcp.agents.loop import AgentLoop, LoopResult, PlanningFailed
from adsl_mcp.agents.memory import Memory
from adsl_mcp.agents.roles import CodeCritique, ImageCritique, ObjectPlan
from adsl_mcp.agents.trace import Trace
from adsl_mcp.errors import resource_errors, tool_errors
from adsl_mcp.store import ASSET_ID_PATTERN
from adsl_mcp.tools._common import png_content, respond, version_uri, viewer_meta
from adsl_mcp.tools.exports import export_uri

__all__ = ["register", "AgentResult", "CritiqueResult", "RoundSummary", "plan_summary"]

log = logging.getLogger(__name__)

PLAN_FILE = "plan.json"
REFERENCE_PREFIX = "reference_"  # the create_asset run's reference images, kept beside the trace

# Calls an outside model and writes new versions: not read-only, not idempotent.
AGENT = ToolAnnotations(read_only_hint=False, destructive_hint=False, idempotent_hint=False, open_world_hint=True)
THINKS = ToolAnnotations(read_only_hint=True, destructive_hint=False, idempotent_hint=False, open_world_hint=True)

AssetId = Annotated[
    str, Field(pattern=ASSET_ID_PATTERN, description="Asset id from create_asset, run_program or list_assets.")
]
Request = Annotated[str, Field(min_length=1, max_length=20_000, description="What to model, in words.")]
MAX_ROUNDS = (
    "Most Coder answers to use, one per round: an answer without a usable program uses up its "
    "round too (the next round tells the Coder why), so the Coder is never called more often."
)
ImageArg = Annotated[
    str | None,
    Field(
        description=(
            "Optional reference image: base64 PNG/JPEG, a data: URL, or a resource URI such as "
            "adsl://assets/<id>/v/<n>/views/0.png."
        )
    ),
]


class RoundSummary(BaseModel):
    round: int
    version: int | None
    executed: bool
    approved: bool
    failing: int = Field(description="failing error-severity constraints")
    error: str | None = None
    required_changes: list[str] = Field(default_factory=list)


class AgentResult(BaseModel):
    asset_id: str | None = Field(description="the asset holding every round's version")
    version: int | None = Field(description="the best round's version (approved, else fewest failing constraints)")
    approved: bool
    rounds: int = Field(description="Coder answers used")
    max_rounds: int = Field(description="the most Coder answers the run could use")
    best_round: int | None
    stopped: str = Field(description="approved | max_rounds | model_error: ... | server_error: ...")
    program_uri: str | None = Field(description="the best version's program")
    exports: dict[str, str] = Field(default_factory=dict, description="format -> resource URI (made on first read)")
    size: list[float] | None = Field(None, description="the best version's overall size, x, y, z in metres")
    failing: list[dict[str, Any]] = Field(description="failing constraints of the best round, with hints")
    overruled: list[str] = Field(
        default_factory=list, description="plan constraints the Code Critic ruled mis-specified: id, reason, round"
    )
    plan: str | None = Field(description="the plan in one line; the whole plan is at plan_uri")
    plan_uri: str | None
    history: list[RoundSummary]
    input_tokens: dict[str, dict[str, int]] = Field(
        description="estimated model input tokens (text + images) per stage ('plan', 'round 1', ...) and role"
    )
    trace_uri: str | None


class CritiqueResult(BaseModel):
    asset_id: str
    version: int
    approved: bool = Field(description="the Code Critic approved and no error-severity constraint fails")
    checks_passed: bool
    failing: list[dict[str, Any]]
    warnings: list[dict[str, Any]]
    image_critic: ImageCritique | None
    code_critic: CodeCritique | None
    error: str | None = None


def _backend(ctx: Context) -> Backend:
    try:
        return backend_from_env(ctx)
    except NotConfigured as exc:
        raise ToolError(str(exc)) from None


class _Progress:
    """The loop's stage messages as MCP progress notifications."""

    def __init__(self, ctx: Context, total: int):
        self.ctx, self.total, self.done = ctx, total, 0

    async def __call__(self, message: str) -> None:
        self.done += 1
        self.total = max(self.total, self.done)
        await self.ctx.report_progress(self.done, self.total, message)


async def _images(image: str | None, ctx: Context) -> list:
    if image is None:
        return []
    try:
        return [await load_image(image, ctx, what="image")]
    except ImageInputError as exc:
        raise ToolError(str(exc)) from None


def plan_summary(plan: ObjectPlan) -> str:
    """One line: the object, its parts and how much is checked."""
    names = [c.name for c in plan.components]
    shown = ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
    return (
        f"{plan.object_name}: {len(names)} components ({shown}), {len(plan.checks())} constraints, "
        f"{len(plan.critic_checklist)} checklist item{'s' if len(plan.critic_checklist) != 1 else ''}"
    )


def _stage(round_no: int) -> str:
    return "plan" if round_no == 0 else f"round {round_no}"


def _summary(result: LoopResult, max_rounds: int) -> AgentResult:
    history = []
    for r in result.history:
        changes = []
        if r.critique and r.critique.code_critic:
            changes = list(r.critique.code_critic.required_changes)
        history.append(
            RoundSummary(
                round=r.round,
                version=r.version,
                executed=r.executed,
                approved=r.approved,
                failing=len(r.failing),
                error=r.error,
                required_changes=changes,
            )
        )
    tokens = {_stage(k): v for k, v in result.trace.input_by_round().items()} if result.trace else {}
    best = next((r for r in result.history if r.round == result.best_round), None)
    aid, version = result.asset_id, result.version
    ran = bool(best and best.executed and aid and version)
    exports = {}
    if ran:
        exports["glb"] = export_uri(aid, version, "glb", "scene.glb")
        if best.joints:
            exports["urdf"] = export_uri(aid, version, "urdf", "robot.urdf")
    return AgentResult(
        asset_id=aid,
        version=version,
        approved=result.approved,
        rounds=result.rounds,
        max_rounds=max_rounds,
        best_round=result.best_round,
        stopped=result.stopped,
        program_uri=version_uri(aid, version, "program.py") if aid and version else None,
        exports=exports,
        size=best.critique.checks.size if ran and best.critique else None,
        failing=result.failing,
        overruled=[r.text().removeprefix("overruled: ") for r in result.overruled],
        plan=plan_summary(result.plan) if result.plan else None,
        plan_uri=f"adsl://assets/{aid}/{PLAN_FILE}" if aid and result.plan else None,
        history=history,
        input_tokens=tokens,
        trace_uri=f"adsl://assets/{aid}/{TRACE_FILE}" if aid else None,
    )


def _tokens_text(tokens: dict[str, dict[str, int]]) -> str:
    def k(n: int) -> str:
        return f"{n / 1000:.1f}k"

    stages = [
        f"{stage}: "
        + ", ".join(f"{role} {k(n)}" for role, n in row.items() if role != "total")
        + (f" (total {k(row['total'])})" if len(row) > 2 else "")
        for stage, row in tokens.items()
    ]
    return "Input tokens (estimated, images included): " + "; ".join(stages) + "."


def _text(out: AgentResult) -> str:
    """A short account of the run for hosts that read only text."""
    verdict = "approved" if out.approved else f"not approved ({out.stopped})"
    where = f"round {out.best_round} (of at most {out.max_rounds})" if out.best_round else "no round ran"
    lines = [f"{verdict}: asset {out.asset_id} version {out.version}, {where}; {out.rounds} rounds used."]
    if out.program_uri:
        lines.append(f"Program: {out.program_uri}")
    if out.exports:
        lines.append("Exports: " + ", ".join(f"{fmt} {uri}" for fmt, uri in out.exports.items()))
    if out.size:
        lines.append("Size: " + " x ".join(f"{v:.3g}" for v in out.size) + " m (x, y, z)")
    for h in out.history:
        state = "ran" if h.executed else f"failed: {h.error}"
        extra = f", {h.failing} failing constraints" if h.executed else ""
        lines.append(f"- round {h.round}: v{h.version} {state}{extra}" + (", approved" if h.approved else ""))
    for f in out.failing:
        lines.append(f"  failing [{f.get('id') or f.get('kind')}] {f.get('message', '')}")
    for o in out.overruled:
        lines.append(f"overruled: {o}")
    if out.plan:
        lines.append(f"Plan: {out.plan}" + (f" ({out.plan_uri})" if out.plan_uri else ""))
    if out.input_tokens:
        lines.append(_tokens_text(out.input_tokens))
    if out.trace_uri:
        lines.append(f"Trace of every model call: {out.trace_uri}")
    return "\n".join(lines)


def _opened(app: Any, asset_id: str, version: int) -> bytes | None:
    """Four views of the asset with every moving joint at its upper limit, or None when nothing moves."""
    from adsl_mcp.agents.critic_views import upper_pose

    values = upper_pose(app.scene(asset_id, version))
    if not values:
        return None
    rendered = app.render(asset_id, version, views=4, size=AppEnvironment.VIEW_SIZE, joint_values=values)
    return rendered.composite.read_bytes()


async def _respond(app: Any, result: LoopResult, max_rounds: int) -> CallToolResult:
    """Structured result, its text account and the best version's 8-view grid (already rendered);
    for an articulated asset also four views of it opened (every joint at its upper limit)."""
    out = _summary(result, max_rounds)
    extra = []
    best = next((r for r in result.history if r.version == out.version and r.executed), None)
    if best is not None:
        try:
            rendered = await anyio.to_thread.run_sync(
                lambda: app.render(out.asset_id, out.version, size=AppEnvironment.VIEW_SIZE)
            )
            extra.append(png_content(rendered.composite.read_bytes()))
            if best.joints:
                opened = await anyio.to_thread.run_sync(lambda: _opened(app, out.asset_id, out.version))
                if opened is not None:
                    extra.append(png_content(opened))
        except Exception:  # the images are a courtesy; the result stands without them
            log.exception("reply images of %s v%s failed", out.asset_id, out.version)
    return respond(out, _text(out), extra)


def _save_references(app: Any, asset_id: str | None, images: list[ImagePart]) -> None:
    """Keep a create_asset run's reference images with the asset, for later edits and critiques."""
    if not asset_id or not images:
        return
    files = {f"{REFERENCE_PREFIX}{i}.{img.mime_type.rsplit('/', 1)[-1]}": img.data for i, img in enumerate(images)}
    app.store.write_files(asset_id, files, replacing=f"{REFERENCE_PREFIX}*")


def _stored_references(app: Any, asset_id: str) -> list[ImagePart]:
    """The reference images the asset was created from (none when it had none)."""
    from adsl_mcp.agents.images import decode_image

    folder = app.store.asset_dir(asset_id)
    out = []
    for path in sorted(folder.glob(f"{REFERENCE_PREFIX}*")):
        try:
            out.append(decode_image(path.read_bytes(), what=path.name))
        except (OSError, ImageInputError):
            continue  # a damaged file is no reference; the run goes on without it
    return out


def _stored_context(app: Any, asset_id: str) -> tuple[ObjectPlan | None, str | None, bool]:
    """The latest plan, request and articulation flag recorded in the asset's trace."""
    trace = read_trace(app.store, asset_id) or {}
    for run in reversed(trace.get("runs", [])):
        if run.get("plan"):
            try:
                plan = ObjectPlan.model_validate(run["plan"])
            except ValueError:
                continue
            return plan, run.get("request"), bool(run.get("articulated"))
    return None, None, False


def register(mcp: MCPServer, app: Any) -> None:
    """Add ``plan_asset``, ``critique_asset``, ``create_asset``, ``edit_asset`` and the trace resource."""

    @mcp.tool(title="Plan an asset (agent)", annotations=THINKS)
    async def plan_asset(request: Request, ctx: Context, image: ImageArg = None) -> ObjectPlan:
        """Ask the built-in Planner for a checkable modelling plan: components, relations and
        constraints in the check_constraints vocabulary (at least one; a plan of text alone goes
        back to the Planner; pass them to check_constraints or critique_asset) and a critic
        checklist. Needs a model (ADSL_LLM_PROVIDER, or a client with MCP sampling)."""
        with tool_errors("plan_asset"):
            backend = _backend(ctx)
            memory = Memory(request=request, max_rounds=1, reference_images=await _images(image, ctx))
            loop = AgentLoop(backend, AppEnvironment(app), progress=_Progress(ctx, 1))
            try:
                return await loop.make_plan(memory, Trace("plan", request, backend.name))
            except (PlanningFailed, BackendError) as exc:
                raise ToolError(str(exc)) from None

    @mcp.tool(title="Critique an asset (agent)", annotations=AGENT)
    async def critique_asset(
        asset_id: AssetId,
        ctx: Context,
        plan: Annotated[
            ObjectPlan | None,
            Field(
                description=(
                    "Plan to judge against (from plan_asset); default: the plan stored with the asset, if any."
                )
            ),
        ] = None,
        version: Annotated[int | None, Field(ge=1, description="Version to critique; default the latest.")] = None,
    ) -> CritiqueResult:
        """Render a stored version, check the plan's constraints and the default checks, then ask the
        Image Critic and the Code Critic (which always has the last word). Returns the verdict,
        the required changes and every failing check with its repair hint."""
        with tool_errors("critique_asset"):
            backend = _backend(ctx)
            rec = await anyio.to_thread.run_sync(lambda: app.ok_version(asset_id, version))
            program = await anyio.to_thread.run_sync(lambda: app.store.read_program(rec.asset_id, rec.version))
            scene = await anyio.to_thread.run_sync(lambda: app.scene(rec.asset_id, rec.version))
            report = await anyio.to_thread.run_sync(lambda: app.report(rec.asset_id, rec.version))
            stored_plan, request, articulated = _stored_context(app, asset_id)
            plan = plan or stored_plan
            memory = Memory(
                request=request
                or (f"Model a {plan.object_name}." if plan else "Judge the asset as a well-formed, plausible object."),
                max_rounds=1,
                plan=plan,
                articulated=articulated or bool(scene.joints),
                reference_images=await anyio.to_thread.run_sync(lambda: _stored_references(app, rec.asset_id)),
            )
            memory.program = program
            env = AppEnvironment(app)
            loop = AgentLoop(backend, env, progress=_Progress(ctx, 3))
            trace = Trace("critique", memory.request, backend.name, plan=plan.model_dump() if plan else None)
            run = Execution(True, rec.asset_id, rec.version, scene=scene, default_report=report)
            try:
                verdict = await loop.critique(memory, trace, 1, run)
            except BackendError as exc:
                raise ToolError(str(exc)) from None
            finally:
                await env.save_trace(rec.asset_id, trace.to_json())
            return CritiqueResult(
                asset_id=rec.asset_id,
                version=rec.version,
                approved=verdict.approved,
                checks_passed=verdict.checks.passed,
                failing=verdict.checks.failing,
                warnings=verdict.checks.warnings,
                image_critic=verdict.image_critic,
                code_critic=verdict.code_critic,
                error=verdict.error,
            )

    @mcp.tool(title="Create an asset (agent loop)", annotations=AGENT, meta=viewer_meta())
    async def create_asset(
        request: Request,
        ctx: Context,
        image: ImageArg = None,
        max_rounds: Annotated[int, Field(ge=1, le=30, description=MAX_ROUNDS)] = 10,
        articulated: Annotated[bool, Field(description="Model moving parts with joints.")] = False,
    ) -> Annotated[CallToolResult, AgentResult]:
        """Run the whole Plan-Execute-Critic loop: plan, write the program, run it in the sandbox
        (debugging failures), render and check it, have the critics review it, revise; stop when
        the critics approve and no error-severity constraint fails, or after max_rounds Coder
        answers (each Coder call is a round, even one that brings no usable program). Each
        round's program is stored as a version; returns the best one and the per-round history.
        The trace of every model call is at adsl://assets/<id>/trace.json."""
        with tool_errors("create_asset"):
            backend = _backend(ctx)
            loop = AgentLoop(backend, AppEnvironment(app), progress=_Progress(ctx, 1 + 6 * max_rounds))
            images = await _images(image, ctx)
            try:
                result = await loop.create(request, images=images, max_rounds=max_rounds, articulated=articulated)
            except (PlanningFailed, BackendError) as exc:
                raise ToolError(str(exc)) from None
            await anyio.to_thread.run_sync(lambda: _save_references(app, result.asset_id, images))
            return await _respond(app, result, max_rounds)

    @mcp.tool(title="Edit an asset (agent loop)", annotations=AGENT, meta=viewer_meta())
    async def edit_asset(
        asset_id: AssetId,
        instruction: Annotated[str, Field(min_length=1, max_length=20_000, description="The change, in words.")],
        ctx: Context,
        max_rounds: Annotated[int, Field(ge=1, le=30, description=MAX_ROUNDS)] = 3,
    ) -> Annotated[CallToolResult, AgentResult]:
        """Have the Coder revise the asset's latest program for one instruction, changing only what
        it needs, then run, check and critique it like create_asset (against the reference image the
        asset was created from, if any). New versions go on the same asset."""
        with tool_errors("edit_asset"):
            backend = _backend(ctx)
            latest = await anyio.to_thread.run_sync(lambda: app.store.get_version(asset_id))
            program = await anyio.to_thread.run_sync(lambda: app.store.read_program(asset_id, latest.version))
            plan, request, articulated = _stored_context(app, asset_id)
            loop = AgentLoop(backend, AppEnvironment(app), progress=_Progress(ctx, 6 * max_rounds))
            images = await anyio.to_thread.run_sync(lambda: _stored_references(app, asset_id))
            result = await loop.edit(
                asset_id,
                program,
                instruction,
                max_rounds=max_rounds,
                plan=plan,
                request=request,
                articulated=articulated,
                images=images,
            )
            return await _respond(app, result, max_rounds)

    @mcp.resource(
        f"adsl://assets/{{asset_id}}/{PLAN_FILE}",
        name="asset_plan",
        mime_type="application/json",
        description="The latest agent plan of the asset: components, relations, constraints, checklist.",
    )
    def asset_plan(asset_id: str) -> str:
        from mcp.server.mcpserver.exceptions import ResourceNotFoundError

        with resource_errors(f"adsl://assets/{asset_id}/{PLAN_FILE}"):
            app.store.get_asset(asset_id)
            plan, _, _ = _stored_context(app, asset_id)
            if plan is None:
                raise ResourceNotFoundError(f"asset {asset_id!r} has no agent plan: it was not made by create_asset")
            return plan.model_dump_json(indent=1, exclude_none=True)

    @mcp.resource(
        f"adsl://assets/{{asset_id}}/{TRACE_FILE}",
        name="asset_trace",
        mime_type="application/json",
        description="Every agent run on the asset: each model call (role, prompt size, answer, tokens) and round.",
    )
    def asset_trace(asset_id: str) -> str:
        from mcp.server.mcpserver.exceptions import ResourceNotFoundError

        with resource_errors(f"adsl://assets/{asset_id}/{TRACE_FILE}"):
            app.store.get_asset(asset_id)
            path = app.store.asset_dir(asset_id) / TRACE_FILE
            if not path.is_file():
                raise ResourceNotFoundError(
                    f"asset {asset_id!r} has no agent trace: it was not made by create_asset/edit_asset/critique_asset"
                )
            return path.read_text(encoding="utf-8")
