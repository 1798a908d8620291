"""Model input size per role and per round of the agent loop.

Runs one scripted ``create_asset`` loop (three rounds: a program that fails
to run, one the critics send back, one they approve) through the real
sandbox, checker, renderer and store; only the model is scripted. Input
size is what the loop sends each call: system prompt plus messages, text
estimated at characters / 4 tokens, images at width * height / 750 tokens
(the usual vision-API rate). The paper reports about 31k input tokens per
round; our target is at most 15k. "cacheable" is the part of the input that
is the same prompt head (role line + DSL docs) in every call of a role,
which providers bill at a fraction when cached.

    python bench/bench_agent_tokens.py [--view-size 256]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
from pathlib import Path

import anyio

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from adsl_mcp import docs
from adsl_mcp.agents.backends import Completion
from adsl_mcp.agents.environment import AppEnvironment
from adsl_mcp.agents.loop import AgentLoop
from adsl_mcp.agents.trace import estimate_tokens
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig

PAPER_TOKENS_PER_ROUND = 31_000
TARGET = 15_000

REQUEST = ("A wooden table, 1.0 m by 0.6 m and 0.75 m tall, with four square legs at the corners and a pile "
           "of three hardcover books lying on the middle of the top, each slightly turned.")


def example_program() -> str:
    """The worked example's program (a realistic ~70-line answer)."""
    text = docs.example()
    return re.search(r"```python\n(.*?)```", text, re.DOTALL).group(1)


PLAN = {
    "object_name": "table_with_books",
    "components": [
        {"name": "table", "description": "the table assembly, standing on the floor"},
        {"name": "tabletop", "description": "1.0 x 0.6 x 0.05 m slab whose top face is at 0.75 m"},
        {"name": "leg_1", "description": "0.08 x 0.08 x 0.7 m square leg under the left-front corner"},
        {"name": "leg_2", "description": "same leg under the right-front corner"},
        {"name": "leg_3", "description": "same leg under the right-back corner"},
        {"name": "leg_4", "description": "same leg under the left-back corner"},
        {"name": "books", "description": "pile of three 0.21 x 0.29 x 0.05 m books centred on the top"},
    ],
    "relations": [
        {"id": "legs", "kind": "count", "part": "table/leg_*", "n": 4},
        {"id": "top-on-legs", "kind": "supported_by", "a": "table/tabletop", "b": "table/leg_*"},
        {"id": "books-on-top", "kind": "supported_by", "a": "books/stack/part_0/cover", "b": "table/tabletop"},
        {"id": "three-books", "kind": "count", "part": "books/stack/*/cover", "n": 3},
        {"id": "top-height", "kind": "size", "part": "table", "axis": "z", "min": 0.74, "max": 0.76},
        {"id": "legs-symmetric", "kind": "symmetric", "part": "table/leg_*", "plane": "x"},
        {"id": "on-floor", "kind": "grounded"},
        {"id": "one-piece", "kind": "connected"},
    ],
    "critic_checklist": [
        "four legs, one under each corner of the top",
        "the top is a thin slab at about 0.75 m",
        "three books lie flat on each other on the middle of the top",
        "each book is turned a little about the vertical axis",
        "nothing floats and nothing cuts through another part",
    ],
    "notes": ["the books are hardcover: a single box each is enough"],
}


def answers() -> dict[str, list[str]]:
    good = example_program()
    broken = good.replace("align_anchors(leg, self.tabletop", "align_anchor(leg, self.tabletop", 1)
    three_legs = good.replace('("left_front", "right_front", "right_back", "left_back")',
                              '("left_front", "right_front", "right_back")').replace(
                                  "range(1, 5)", "range(1, 4)")
    fence = "Here is the program:\n\n```python\n{}```\n"
    revise_img = {"approved": False, "observations": ["the back-left corner of the top has no leg",
                                                      "the books are stacked and turned as asked"],
                  "required_changes": ["add the fourth leg under the left-back corner"]}
    revise_code = {"approved": False,
                   "observations": ["the corner loop lists three corners", "the pile is aligned to the top"],
                   "required_changes": ["add \"left_back\" to the corner tuple in Table.__init__"],
                   "image_critic_corrections": []}
    ok = {"approved": True, "observations": ["all checklist items hold"], "required_changes": []}
    return {
        "planner": [json.dumps(PLAN, indent=1)],
        "coder": [fence.format(broken), fence.format(three_legs), fence.format(good)],
        "debugger": [json.dumps({"bug_description": "line 23 calls align_anchor, which is not an aDSL function",
                                 "suggested_fix": "call align_anchors(leg, self.tabletop, ...) instead"})],
        "image_critic": [json.dumps(revise_img), json.dumps(ok)],
        "code_critic": [json.dumps(revise_code), json.dumps(dict(ok, image_critic_corrections=[]))],
    }


class ScriptedBackend:
    """Answers by role (the first line of the system prompt), in order."""

    name = "scripted"

    def __init__(self, script: dict[str, list[str]]):
        self.script = {k: list(v) for k, v in script.items()}

    async def complete(self, system, messages, max_tokens) -> Completion:
        role = system.splitlines()[0].removeprefix("role: ")
        queue = self.script[role]
        return Completion(queue.pop(0) if len(queue) > 1 else queue[0], model="scripted")


async def run(view_size: int, trace_path: str | None) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        app = App(ServerConfig(workspace=Path(tmp)))
        try:
            loop = AgentLoop(ScriptedBackend(answers()), AppEnvironment(app, view_size=view_size))
            result = await loop.create(REQUEST, max_rounds=5)
        finally:
            app.close()
    trace = result.trace
    if trace_path:
        trace.save(trace_path)
    print(f"loop: approved={result.approved} rounds={result.rounds} best_round={result.best_round} "
          f"stopped={result.stopped}; views {view_size}px each, one 8-view grid image per critic\n")
    print(f"{'round':>5} {'role':<13} {'system':>7} {'messages':>8} {'images':>6} {'img tok':>7} {'input tok':>9}")
    for c in trace.calls:
        print(f"{c.round:>5} {c.role:<13} {c.system_chars:>7} {c.message_chars:>8} {c.images:>6} "
              f"{c.image_tokens_est:>7} {c.input_tokens_est:>9}")
    print("\nper round (0 = plan), estimated input tokens:")
    print(f"{'round':>5} {'text':>7} {'images':>7} {'total':>7} {'cacheable':>9}  "
          f"vs paper {PAPER_TOKENS_PER_ROUND} / target {TARGET}")
    for r in sorted({c.round for c in trace.calls}):
        calls = [c for c in trace.calls if c.round == r]
        text = sum(c.text_tokens_est for c in calls)
        img = sum(c.image_tokens_est for c in calls)
        head = sum(estimate_tokens(c.stable_chars) for c in calls)
        kind = ", ".join(dict.fromkeys(c.role for c in calls))
        flag = "" if r == 0 else ("  ok" if text + img <= TARGET else "  OVER")
        print(f"{r:>5} {text:>7} {img:>7} {text + img:>7} {head:>9}  ({kind}){flag}")
    totals = [sum(c.input_tokens_est for c in trace.calls if c.round == r)
              for r in sorted({c.round for c in trace.calls}) if r > 0]
    mean = sum(totals) / max(1, len(totals))
    print(f"\nmean per round: {mean:.0f} tokens, max {max(totals, default=0)} "
          f"({mean / PAPER_TOKENS_PER_ROUND:.0%} of the paper's ~31k)")
    print("\nper role, mean estimated input tokens per call:")
    for role in dict.fromkeys(c.role for c in trace.calls):
        calls = [c for c in trace.calls if c.role == role]
        print(f"  {role:<13} {sum(c.input_tokens_est for c in calls) / len(calls):>7.0f}  ({len(calls)} calls)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--view-size", type=int, default=256, help="pixels per view in the critics' grid")
    p.add_argument("--trace", default=None, help="also write the run's trace JSON here")
    args = p.parse_args()
    anyio.run(run, args.view_size, args.trace)


if __name__ == "__main__":
    main()
