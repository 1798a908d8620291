"""The Plan - Execute - Critic loop.

::

    plan -> code -> execute --fail--> debugger -> code (next round)
                       | ok
                       v
               render + checks -> image critic -> code critic
                       | approved and no error-severity check fails -> stop
                       v   (a plan constraint the Code Critic overrules no longer counts)
                     code (next round)

A *round* is one Coder answer, its execution and, when it runs, its
critique; ``max_rounds`` bounds the Coder answers and the last round is
critiqued too. The result is the best round (approved first, then the
fewest failing constraints). An answer of the wrong shape goes back to the
model with the reason: the other roles are re-asked at once (a bounded
number of times), while a Coder answer without a usable program uses up
its round and the next round starts with the reason, so there are never
more than ``max_rounds`` Coder calls. A model endpoint that stops
answering ends the loop with the best round so far.
"""

from __future__ import annotations

import logging
from collections.abc import Awaitable, Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import anyio
from pydantic import BaseModel

from adsl_mcp.agents.answers import AnswerError, extract_revision, parse_answer
from adsl_mcp.agents.backends import Backend, BackendError, ImagePart, Message
from adsl_mcp.agents.critic_views import camera_text
from adsl_mcp.agents.environment import AppEnvironment, Environment, Execution
from adsl_mcp.agents.memory import CheckSummary, Memory, RoleInput
from adsl_mcp.agents.roles import ROLES, CodeCritique, DebugDecision, ImageCritique, ObjectPlan, system_prompt
from adsl_mcp.agents.rulings import Ruling, demote, rule
from adsl_mcp.agents.trace import Trace
from adsl_mcp.app import UserError

__all__ = ["AgentLoop", "LoopResult", "RoundRecord", "Critique", "PlanningFailed"]

log = logging.getLogger(__name__)

Progress = Callable[[str], Awaitable[None]]


class PlanningFailed(RuntimeError):
    """The Planner gave no valid plan within its retries."""


@dataclass
class Critique:
    """One round's review: checker verdicts and both critics."""

    approved: bool  # the Code Critic approved and no error-severity check failed (overruled ones aside)
    checks: CheckSummary  # overruled constraints already moved to the warnings
    image_critic: ImageCritique | None
    code_critic: CodeCritique | None
    error: str | None = None  # why a stage could not run
    rulings: list[Ruling] = field(default_factory=list)  # this round's overrules, accepted or refused

    def to_json(self) -> dict[str, Any]:
        return {
            "approved": self.approved,
            "checks": asdict(self.checks),
            "image_critic": self.image_critic.model_dump() if self.image_critic else None,
            "code_critic": self.code_critic.model_dump() if self.code_critic else None,
            "rulings": [r.to_json() for r in self.rulings],
            "error": self.error,
        }


@dataclass
class RoundRecord:
    round: int
    asset_id: str | None = None
    version: int | None = None
    executed: bool = False
    joints: int = 0  # moving and fixed joints of the executed scene
    error: str | None = None  # execution error summary, or why no program came back
    debugger: DebugDecision | None = None
    critique: Critique | None = None

    @property
    def approved(self) -> bool:
        return bool(self.critique and self.critique.approved)

    @property
    def failing(self) -> list[dict[str, Any]]:
        return list(self.critique.checks.failing) if self.critique else []

    def to_json(self) -> dict[str, Any]:
        return {
            "round": self.round,
            "asset_id": self.asset_id,
            "version": self.version,
            "executed": self.executed,
            "error": self.error,
            "approved": self.approved,
            "debugger": self.debugger.model_dump() if self.debugger else None,
            "critique": self.critique.to_json() if self.critique else None,
        }


@dataclass
class LoopResult:
    asset_id: str | None
    version: int | None
    approved: bool
    rounds: int
    best_round: int | None
    failing: list[dict[str, Any]]
    stopped: str  # approved | max_rounds | model_error: ... | server_error: ...
    plan: ObjectPlan | None
    history: list[RoundRecord] = field(default_factory=list)
    trace: Trace | None = None
    overruled: list[Ruling] = field(default_factory=list)  # every accepted overrule of the run, in order


class AgentLoop:
    """Runs the roles against one backend and one environment."""

    def __init__(
        self, backend: Backend, env: Environment, *, progress: Progress | None = None, answer_retries: int = 2
    ):
        self.backend = backend
        self.env = env
        self.progress = progress
        self.answer_retries = answer_retries

    # -- plumbing ------------------------------------------------------------
    async def _note(self, message: str) -> None:
        log.info(message)
        if self.progress is not None:
            await self.progress(message)

    async def _ask(
        self,
        trace: Trace,
        role: str,
        round_no: int,
        given: RoleInput,
        articulated: bool,
        *,
        program: str | None = None,
        retries: int | None = None,
    ) -> BaseModel | str:
        """One role call, re-asked with the reason when the answer has the wrong shape.

        Returns the validated answer; for the Coder the new program (a Python
        block, or its edits applied to ``program``).

        Raises:
            AnswerError: still malformed after ``retries`` (default ``answer_retries``) re-asks.
            BackendError: the endpoint failed.
        """
        spec = ROLES[role]
        retries = self.answer_retries if retries is None else retries
        system = system_prompt(
            role, given.values, articulated=articulated, revising=role == "coder" and program is not None
        )
        convo = list(given.messages)
        for attempt in range(1, retries + 2):
            completion = await self.backend.complete(system, convo, spec.max_tokens)
            record = trace.record(role, round_no, attempt, system, convo, completion, values=given.values)
            try:
                if spec.schema is None:
                    return extract_revision(completion.text, program)
                return parse_answer(spec, completion.text)
            except AnswerError as exc:
                record.error = str(exc)
                if attempt > retries:
                    raise
                await self._note(f"round {round_no}: {role} answer rejected ({exc}); asking again")
                convo = convo + [
                    Message("assistant", [completion.text or "(empty answer)"]),
                    Message("user", [f"Your answer could not be used: {exc}"]),
                ]
        raise AssertionError("unreachable")

    # -- stages ----------------------------------------------------------------
    async def make_plan(self, memory: Memory, trace: Trace) -> ObjectPlan:
        await self._note("planning")
        try:
            camera = camera_text(view_size=getattr(self.env, "view_size", AppEnvironment.VIEW_SIZE))
            plan = await self._ask(trace, "planner", 0, memory.planner_input(camera), memory.articulated)
        except AnswerError as exc:
            raise PlanningFailed(f"the Planner gave no valid plan: {exc}") from None
        assert isinstance(plan, ObjectPlan)
        memory.plan = plan
        trace.plan = plan.model_dump()
        return plan

    async def critique(self, memory: Memory, trace: Trace, round_no: int, run: Execution) -> Critique:
        """Check and render a successful run, then ask the Image Critic and the Code Critic."""
        constraints = memory.plan.checks() if memory.plan else []
        await self._note(f"round {round_no}: checking {len(constraints)} constraints and rendering")
        try:
            checks = await self.env.check(run, constraints)
        except Exception as exc:  # a checker bug must not end the loop; the model hears of it
            log.exception("checker failed")
            checks = CheckSummary(passed=False, failing=[{"id": "checker", "message": f"the checker failed: {exc}"}])
        checks = demote(checks, memory.overruled)  # earlier rounds' rulings stand
        try:
            memory.looks = await self.env.render(
                run,
                constraints=constraints,
                reference=memory.reference_images[0] if memory.reference_images else None,
                reference_view=memory.reference_view,
            )
        except Exception as exc:
            log.exception("render failed")
            return Critique(False, checks, None, None, error=f"rendering failed: {exc}")
        image: ImageCritique | None = None
        code: CodeCritique | None = None
        errors = []
        await self._note(f"round {round_no}: image critic")
        try:
            image = await self._ask(
                trace, "image_critic", round_no, memory.image_critic_input(round_no, checks), memory.articulated
            )
        except AnswerError as exc:
            errors.append(f"image critic: {exc}")
        await self._note(f"round {round_no}: code critic")
        try:
            code = await self._ask(
                trace, "code_critic", round_no, memory.code_critic_input(round_no, checks, image), memory.articulated
            )
        except AnswerError as exc:
            errors.append(f"code critic: {exc}")
        rulings = rule(code.overrule, checks, round_no) if code is not None else []
        for r in rulings:
            trace.rulings.append(r.to_json())
            if r.accepted:
                memory.overruled[r.id] = r.reason
            await self._note(f"round {round_no}: {r.text()}")
        checks = demote(checks, memory.overruled)
        approved = bool(code is not None and code.approved and checks.passed)
        if approved and memory.overruled and image is not None and not image.approved:
            approved = False  # passing only by an overrule needs both critics' approval
        return Critique(approved, checks, image, code, error="; ".join(errors) or None, rulings=rulings)

    async def _debug(self, memory: Memory, trace: Trace, round_no: int, run: Execution) -> DebugDecision | None:
        await self._note(f"round {round_no}: debugger")
        try:
            decision = await self._ask(
                trace, "debugger", round_no, memory.debugger_input(run.error), memory.articulated
            )
        except AnswerError:
            decision = None  # the Coder still gets the raw error
        memory.after_debug(run.error_summary or run.error, decision)
        return decision

    # -- the loop --------------------------------------------------------------
    async def run_rounds(self, memory: Memory, trace: Trace, *, asset_id: str | None, name: str | None) -> LoopResult:
        """Coder rounds until approval or ``memory.max_rounds`` Coder answers."""
        history: list[RoundRecord] = []
        stopped = "max_rounds"
        try:
            for round_no in range(1, memory.max_rounds + 1):
                record = RoundRecord(round_no)
                history.append(record)
                await self._note(f"round {round_no}/{memory.max_rounds}: coder")
                try:  # no re-ask inside the round: every Coder call is a round
                    program = await self._ask(
                        trace,
                        "coder",
                        round_no,
                        memory.coder_input(round_no),
                        memory.articulated,
                        program=memory.program,
                        retries=0,
                    )
                except AnswerError as exc:
                    record.error = f"no usable program: {exc}"
                    memory.unusable_answer(str(exc))
                    continue
                memory.set_program(program)
                await self._note(f"round {round_no}: executing")
                try:
                    run = await self.env.execute(program, asset_id=asset_id, name=name)
                except UserError as exc:  # e.g. an over-long program: the Coder can fix that
                    record.error = f"the program was refused: {exc}"
                    memory.feedback = record.error
                    continue
                except Exception as exc:  # our failure, not the program's: stop, keep what we have
                    log.exception("round %d: the environment failed", round_no)
                    record.error = f"server error while running the program: {type(exc).__name__}: {exc}"
                    stopped = f"server_error: {exc}"
                    break
                asset_id = record.asset_id = trace.asset_id = run.asset_id
                record.version, record.executed = run.version, run.ok
                record.joints = len(getattr(run.scene, "joints", ()) or ())
                if not run.ok:
                    record.error = run.error_summary or run.error
                    await self._note(f"round {round_no}: execution failed: {record.error}")
                    if round_no < memory.max_rounds:
                        record.debugger = await self._debug(memory, trace, round_no, run)
                    continue
                record.critique = await self.critique(memory, trace, round_no, run)
                checks = record.critique.checks
                memory.after_critique(
                    round_no, checks, record.critique.image_critic, record.critique.code_critic, record.critique.rulings
                )
                if record.critique.error:
                    memory.feedback = (memory.feedback or "") + f"\n({record.critique.error})"
                memory.end_round()
                if record.approved:
                    stopped = "approved"
                    await self._note(f"round {round_no}: approved")
                    break
                await self._note(f"round {round_no}: revision requested, {len(checks.failing)} failing constraints")
        except BackendError as exc:
            stopped = f"model_error: {exc}"
            await self._note(f"stopping: {exc}")
        finally:
            trace.rounds = [r.to_json() for r in history]
        return self._result(memory, trace, history, stopped)

    @staticmethod
    def _result(memory: Memory, trace: Trace, history: list[RoundRecord], stopped: str) -> LoopResult:
        executed = [r for r in history if r.executed and r.version is not None]
        stored = [r for r in history if r.version is not None]
        if executed:
            best = max(executed, key=lambda r: (r.approved, -len(r.failing), r.round))
        else:
            best = stored[-1] if stored else None
        result = LoopResult(
            asset_id=best.asset_id if best else None,
            version=best.version if best else None,
            approved=bool(best and best.approved),
            rounds=len(history),
            best_round=best.round if best else None,
            failing=best.failing if best else [],
            stopped=stopped,
            plan=memory.plan,
            history=history,
            trace=trace,
            overruled=[r for h in history if h.critique for r in h.critique.rulings if r.accepted],
        )
        trace.result = {
            "asset_id": result.asset_id,
            "version": result.version,
            "approved": result.approved,
            "rounds": result.rounds,
            "best_round": result.best_round,
            "stopped": stopped,
            "overruled": [r.text() for r in result.overruled],
        }
        return result

    async def _finish(self, trace: Trace, result: LoopResult | None, asset_id: str | None) -> None:
        target = (result.asset_id if result else None) or trace.asset_id or asset_id
        if target is None:
            return
        with anyio.CancelScope(shield=True):  # a cancelled run still leaves its trace
            try:
                await self.env.save_trace(target, trace.to_json())
            except Exception:
                log.exception("could not save the trace of %s", target)

    async def create(
        self, request: str, *, images: list[ImagePart] | None = None, max_rounds: int = 10, articulated: bool = False
    ) -> LoopResult:
        """Plan, then run rounds from an empty program."""
        memory = Memory(
            request=request, max_rounds=max_rounds, reference_images=list(images or []), articulated=articulated
        )
        trace = Trace("create", request, self.backend.name, articulated=articulated)
        result: LoopResult | None = None
        try:
            plan = await self.make_plan(memory, trace)
            result = await self.run_rounds(memory, trace, asset_id=None, name=plan.object_name)
            return result
        finally:
            await self._finish(trace, result, None)

    async def edit(
        self,
        asset_id: str,
        program: str,
        instruction: str,
        *,
        max_rounds: int = 3,
        plan: ObjectPlan | None = None,
        request: str | None = None,
        articulated: bool = False,
        images: list[ImagePart] | None = None,
    ) -> LoopResult:
        """Rewrite ``program`` for ``instruction``, keeping the rest; store new versions of ``asset_id``."""
        full_request = f"{request}\n\nEdit: {instruction}" if request else instruction
        done = f"the edit is done: {instruction}"
        keep = "everything the edits do not mention is unchanged"
        if plan is not None:  # earlier edits stay on the checklist; the catch-all comes once, last
            earlier = [c for c in plan.critic_checklist if c != keep]
            plan = plan.model_copy(update={"critic_checklist": [done, *earlier, keep]})
        else:
            plan = ObjectPlan(
                object_name=asset_id,
                components=[{"name": asset_id, "description": "as in the program"}],
                critic_checklist=[done, keep],
            )
        memory = Memory(
            request=full_request,
            max_rounds=max_rounds,
            plan=plan,
            articulated=articulated,
            reference_images=list(images or []),
        )
        memory.program = program
        memory.feedback = (
            f"Edit request: {instruction}\nChange only what this needs; keep every other "
            f"part, name and placement as it is."
        )
        trace = Trace("edit", full_request, self.backend.name, plan=plan.model_dump(), articulated=articulated)
        result: LoopResult | None = None
        try:
            result = await self.run_rounds(memory, trace, asset_id=asset_id, name=None)
            return result
        finally:
            await self._finish(trace, result, asset_id)
