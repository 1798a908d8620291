"""Model input size per role and per round of the agent loop, images included.

Replays scripted ``create_asset`` runs through the real sandbox, checker,
renderer and store; only the model is scripted. Three scenarios:

* ``table``   rigid: a program that fails to run, one the critics send back, one they approve;
* ``cabinet`` articulated (two doors, two drawers): the critics also get the posed views;
* ``image``   image-conditioned: a 768 px reference goes to the Planner, both critics (beside
  the matching view) and every Coder call;
* ``box``     articulated like the relay's real requests: a lid hinged about y (its first program
  hinges it the wrong way) and a drawer on a prismatic joint, a 45-line program; the plan's
  height forgets the knob on the lid, and the Code Critic overrules it.

Input size is what the loop sends each call: system prompt plus messages,
text estimated at characters / 4 tokens, each image at width * height / 750
tokens (Anthropic's published rule for images within 1568 px; OpenAI's
high-detail rule, 85 + 170 per 512 px tile after scaling the short side to
at most 768 px, is printed beside it for the per-round totals). The paper
reports about 31k input tokens per round; our target is at most 12k with
posed views, and a ``create_asset`` reply (its text and its structured
content) of at most 4k characters. "cacheable" is the part of the input that
is the same prompt head (role line + DSL docs) in every call of a role.

    python bench/bench_agent_tokens.py [--scenario table|cabinet|image|box|all] [--view-size 224]
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import tempfile
from pathlib import Path

import anyio

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from adsl_mcp import docs
from adsl_mcp.agents.backends import Completion, ImagePart
from adsl_mcp.agents.environment import AppEnvironment
from adsl_mcp.agents.loop import AgentLoop
from adsl_mcp.agents.trace import estimate_tokens
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig

PAPER_TOKENS_PER_ROUND = 31_000
TARGET = 12_000
SCENARIOS = ("table", "cabinet", "image", "box")
REPLY_TARGET = 4_000
ROOT = Path(__file__).resolve().parents[1]

TABLE_REQUEST = (
    "A wooden table, 1.0 m by 0.6 m and 0.75 m tall, with four square legs at the corners and a pile "
    "of three hardcover books lying on the middle of the top, each slightly turned."
)
CABINET_REQUEST = (
    "A cabinet 0.8 m wide, 0.45 m deep and 0.9 m tall: two hinged doors on top that swing "
    "outwards, two drawers below that slide out to the front."
)
IMAGE_REQUEST = "Recreate the object in the reference image: a table with a pile of books on it."
BOX_REQUEST = (
    "A wooden sewing box 0.4 m wide, 0.28 m deep and 0.22 m tall: a lid hinged along its left edge that "
    "opens upward to about 100 degrees, with a small metal knob, and a shallow drawer at the bottom of "
    "the front that slides out about 0.2 m."
)


def example_program() -> str:
    """The worked example's program (a realistic ~70-line answer)."""
    return re.search(r"```python\n(.*?)```", docs.example(), re.DOTALL).group(1)


TABLE_PLAN = {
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
        "the legs stand under the corners of the top (align_anchors)",
        "the books are stacked on the middle of the top (stack_shapes), each turned a little",
    ],
    "constraints": [
        {"id": "legs", "kind": "count", "part": "table/leg_*", "n": 4},
        {"id": "top-on-legs", "kind": "supported_by", "a": "table/tabletop", "b": "table/leg_*"},
        {"id": "books-on-top", "kind": "supported_by", "a": "books/stack/part_0/cover", "b": "table/tabletop"},
        {"id": "three-books", "kind": "count", "part": "books/stack/*/cover", "n": 3},
        {"id": "top-height", "kind": "size", "part": "table", "axis": "z", "min": 0.74, "max": 0.76},
        {"id": "legs-symmetric", "kind": "symmetric", "part": "table/leg_*", "plane": "x"},
        {"id": "on-floor", "kind": "grounded"},
        {"id": "one-piece", "kind": "connected"},
        {"id": "legs-again", "kind": "count", "part": "table/leg_*", "n": 4},  # a duplicate: merged, run once
    ],
    "critic_checklist": [
        "four legs, one under each corner of the top",
        "the top is a thin slab at about 0.75 m",
        "three books lie flat on each other on the middle of the top",
        "each book is turned a little about the vertical axis",
        "nothing floats and nothing cuts through another part",
    ],
}

CABINET_PLAN = {
    "object_name": "cabinet",
    "components": [
        {"name": "side_left", "description": "0.018 m board, full height, left side"},
        {"name": "side_right", "description": "same board, right side"},
        {"name": "back", "description": "back board between the sides"},
        {"name": "door_left", "description": "overlay door over the upper compartment, hinged on its left edge"},
        {"name": "door_right", "description": "overlay door, hinged on its right edge"},
        {"name": "drawer_lower", "description": "drawer box with a front and a bar handle, slides along -y"},
        {"name": "drawer_upper", "description": "same drawer above it"},
    ],
    "relations": [
        "doors hinge on their outer vertical edges at the front plane and open outwards",
        "drawers slide out towards the viewer (-y) by up to 0.3 m",
    ],
    "constraints": [
        {"id": "width", "kind": "size", "part": ".", "axis": "x", "min": 0.79, "max": 0.81},
        {"id": "height", "kind": "size", "part": ".", "axis": "z", "min": 0.89, "max": 0.91},
        {"id": "doors", "kind": "joint", "name": "door_*", "type": "revolute", "axis": "z"},
        {"id": "drawers", "kind": "joint", "name": "drawer_*", "type": "prismatic", "axis": "-y"},
        {"id": "left-door-out", "kind": "joint_motion", "name": "door_left", "part": "door_left", "direction": "-y"},
        {"id": "right-door-out", "kind": "joint_motion", "name": "door_right", "part": "door_right", "direction": "-y"},
        {"id": "drawers-out", "kind": "joint_motion", "name": "drawer_*", "part": "drawer_*", "direction": "-y"},
        {"id": "doors-clear", "kind": "joint_clearance", "name": "door_*"},
        {"id": "drawers-clear", "kind": "joint_clearance", "name": "drawer_*"},
        {"id": "stays-on", "kind": "attached", "name": "drawer_*", "at": "limits"},
        {"id": "on-floor", "kind": "grounded"},
    ],
    "critic_checklist": [
        "both doors swing outwards about their outer edges",
        "both drawers slide straight out to the front",
        "nothing floats",
    ],
}


BOX_PLAN = {
    "object_name": "sewing_box",
    "components": [
        {"name": "floor", "description": "0.4 x 0.28 x 0.012 m board on the ground, light wood"},
        {
            "name": "wall_left",
            "description": "0.012 m board standing on the floor's left edge; also wall_right, "
            "wall_back and a wall_front above the drawer bay",
        },
        {"name": "shelf", "description": "board over the drawer bay, 0.07 m above the floor"},
        {"name": "lid", "description": "0.4 x 0.28 x 0.012 m board on the walls, hinged along its left edge"},
        {"name": "knob", "parent": "lid", "description": "0.012 m metal sphere near the lid's right edge"},
        {"name": "drawer", "description": "open tray in the bay with a metal pull on its front"},
    ],
    "relations": [
        "the lid turns about a hinge line along y on the top of the left wall; positive values lift "
        "its right edge (revolute joint 'lid', 0 to 1.75 rad)",
        "the drawer slides out of the front along -y on the floor (prismatic joint 'drawer', 0 to 0.2 m)",
    ],
    "constraints": [
        {"id": "width", "kind": "size", "part": ".", "axis": "x", "min": 0.39, "max": 0.41},
        {"id": "height", "kind": "size", "part": ".", "axis": "z", "min": 0.21, "max": 0.23},
        {"id": "lid-hinge", "kind": "joint", "name": "lid", "type": "revolute", "axis": "y"},
        {"id": "lid-opens-up", "kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"},
        {"id": "lid-clear", "kind": "joint_clearance", "name": "lid"},
        {"id": "drawer-slide", "kind": "joint", "name": "drawer", "type": "prismatic", "axis": "-y"},
        {"id": "drawer-out", "kind": "joint_motion", "name": "drawer", "part": "drawer", "direction": "-y"},
        {"id": "drawer-clear", "kind": "joint_clearance", "name": "drawer"},
        {"id": "drawer-stays", "kind": "attached", "name": "drawer", "at": "limits"},
        {"id": "knob-on-lid", "kind": "contact", "a": "lid/knob", "b": "lid/board"},
        {"id": "on-floor", "kind": "grounded"},
    ],
    "critic_checklist": [
        "the lid opens upward about its left edge to about 100 degrees",
        "the drawer slides straight out of the front",
        "a small metal knob on the lid",
        "warm wood colours",
    ],
}


def fence(program: str) -> str:
    return f"Here is the program:\n\n```python\n{program}```\n"


OK = {"approved": True, "observations": ["all checklist items hold"], "required_changes": []}
OK_CODE = dict(OK, image_critic_corrections=[])


def table_answers() -> dict[str, list[str]]:
    good = example_program()
    broken = good.replace("align_anchors(leg, self.tabletop", "align_anchor(leg, self.tabletop", 1)
    three_legs = good.replace(
        '("left_front", "right_front", "right_back", "left_back")', '("left_front", "right_front", "right_back")'
    ).replace("range(1, 5)", "range(1, 4)")
    revise_img = {
        "approved": False,
        "observations": ["the back-left corner of the top has no leg", "the books are stacked and turned as asked"],
        "required_changes": ["add the fourth leg under the left-back corner"],
    }
    revise_code = {
        "approved": False,
        "observations": ["the corner loop lists three corners", "the pile is aligned to the top"],
        "required_changes": ['add "left_back" to the corner tuple in Table.__init__ (line 16)'],
        "image_critic_corrections": [],
    }
    return {
        "planner": [json.dumps(TABLE_PLAN, indent=1)],
        "coder": [fence(broken), fence(three_legs), fence(good)],
        "debugger": [
            json.dumps(
                {
                    "bug_description": "line 23 calls align_anchor, which is not an aDSL function",
                    "suggested_fix": "call align_anchors(leg, self.tabletop, ...) instead",
                }
            )
        ],
        "image_critic": [json.dumps(revise_img), json.dumps(OK)],
        "code_critic": [json.dumps(revise_code), json.dumps(OK_CODE)],
    }


def cabinet_answers() -> dict[str, list[str]]:
    good = (ROOT / "examples" / "cabinet.py").read_text()
    wrong = good.replace('cabinet.revolute("door_right", axis="+z"', 'cabinet.revolute("door_right", axis="-z"')
    revise_img = {
        "approved": False,
        "observations": [
            "the left door and both drawers open outwards",
            "at 1.9 rad the right door swings into the cabinet",
        ],
        "required_changes": ["flip the right door's hinge axis so it opens outwards"],
    }
    revise_code = {
        "approved": False,
        "observations": ["door_right uses axis '-z' at the right edge"],
        "required_changes": ['line 46: use axis="+z" for door_right'],
        "image_critic_corrections": [],
    }
    return {
        "planner": [json.dumps(CABINET_PLAN, indent=1)],
        "coder": [fence(wrong), fence(good)],
        "image_critic": [json.dumps(revise_img), json.dumps(OK)],
        "code_critic": [json.dumps(revise_code), json.dumps(OK_CODE)],
    }


def box_answers() -> dict[str, list[str]]:
    good = (ROOT / "bench" / "programs" / "sewing_box.py").read_text()
    wrong = good.replace('box.revolute("lid", axis="-y"', 'box.revolute("lid", axis="+y"')
    revise_img = {
        "approved": False,
        "observations": [
            "the drawer slides out to the front",
            "seen from the front at 1.75 rad the lid swings down into the box",
        ],
        "required_changes": ["make the lid open upward about its left edge"],
    }
    revise_code = {
        "approved": False,
        "observations": ["line 28 hinges the lid about +y, which lowers its right edge"],
        "required_changes": ['line 28: use axis="-y" for the lid so positive values lift it'],
        "image_critic_corrections": [],
    }
    # The plan's height includes the knob the request puts on the lid: a wrong constraint, overruled.
    overrule = dict(
        OK_CODE,
        overrule=[
            {
                "id": "height",
                "reason": (
                    "the box is 0.22 m tall as asked (H = 0.22, line 5); the measured 0.244 m adds the 0.024 m knob "
                    "the request puts on the lid"
                ),
            }
        ],
    )
    return {
        "planner": [json.dumps(BOX_PLAN, indent=1)],
        "coder": [fence(wrong), fence(good)],
        "image_critic": [json.dumps(revise_img), json.dumps(OK)],
        "code_critic": [json.dumps(revise_code), json.dumps(overrule)],
    }


def image_answers() -> dict[str, list[str]]:
    answers = table_answers()
    plan = dict(TABLE_PLAN, reference_view=1)
    return {**answers, "planner": [json.dumps(plan, indent=1)], "coder": answers["coder"][1:]}


class ScriptedBackend:
    """Answers by role (the first line of the system prompt), in order."""

    name = "scripted"

    def __init__(self, script: dict[str, list[str]]):
        self.script = {k: list(v) for k, v in script.items()}

    async def complete(self, system, messages, max_tokens) -> Completion:
        role = system.splitlines()[0].removeprefix("role: ")
        queue = self.script[role]
        return Completion(queue.pop(0) if len(queue) > 1 else queue[0], model="scripted")


def openai_image_tokens(width: int, height: int) -> int:
    """OpenAI's high-detail count: fit in 2048, short side to at most 768, 85 + 170 per 512 px tile."""
    scale = min(1.0, 2048 / max(width, height))
    w, h = width * scale, height * scale
    scale = min(1.0, 768 / min(w, h))
    w, h = w * scale, h * scale
    return 85 + 170 * math.ceil(w / 512) * math.ceil(h / 512)


def reference_image(app: App) -> ImagePart:
    """A 768 px 'photo' of the finished table from view 1, as an image request would bring."""
    from adsl_mcp.agents.images import decode_image

    rec = app.run(example_program(), name="reference").record
    rendered = app.render(rec.asset_id, rec.version, views=8, size=768, composite=False)
    return decode_image(rendered.files[1].read_bytes(), what="reference")


async def run(scenario: str, view_size: int, trace_path: str | None) -> dict:
    from adsl_mcp.agents.tools import _summary, _text

    with tempfile.TemporaryDirectory() as tmp:
        app = App(ServerConfig(workspace=Path(tmp)))
        try:
            env = AppEnvironment(app, view_size=view_size)
            if scenario == "table":
                loop = AgentLoop(ScriptedBackend(table_answers()), env)
                result = await loop.create(TABLE_REQUEST, max_rounds=5)
            elif scenario == "cabinet":
                loop = AgentLoop(ScriptedBackend(cabinet_answers()), env)
                result = await loop.create(CABINET_REQUEST, max_rounds=4, articulated=True)
            elif scenario == "box":
                loop = AgentLoop(ScriptedBackend(box_answers()), env)
                result = await loop.create(BOX_REQUEST, max_rounds=4, articulated=True)
            else:
                ref = await anyio.to_thread.run_sync(reference_image, app)
                loop = AgentLoop(ScriptedBackend(image_answers()), env)
                result = await loop.create(IMAGE_REQUEST, images=[ref], max_rounds=4)
            max_rounds = {"table": 5, "cabinet": 4, "image": 4, "box": 4}[scenario]
            out = _summary(result, max_rounds)
        finally:
            app.close()
    trace = result.trace
    if trace_path:
        trace.save(trace_path.replace(".json", f".{scenario}.json"))
    print(
        f"== {scenario}: approved={result.approved} rounds={result.rounds} best_round={result.best_round} "
        f"stopped={result.stopped}; views {view_size}px each\n"
    )
    print(f"{'round':>5} {'role':<13} {'system':>7} {'messages':>8} {'images':>6} {'img tok':>7} {'input tok':>9}")
    for c in trace.calls:
        print(
            f"{c.round:>5} {c.role:<13} {c.system_chars:>7} {c.message_chars:>8} {c.images:>6} "
            f"{c.image_tokens_est:>7} {c.input_tokens_est:>9}"
        )
    openai_images = {}
    for record, call_images in zip(trace.calls, _images_per_call(trace), strict=True):
        openai_images[record.round] = openai_images.get(record.round, 0) + sum(
            openai_image_tokens(w, h) for w, h in call_images
        )
    print("\nper round, estimated input tokens (images by w*h/750; OpenAI's tile rule for comparison):")
    print(f"{'round':>5} {'text':>7} {'images':>7} {'total':>7} {'openai':>7} {'cacheable':>9}  per role")
    totals = {}
    for r in sorted({c.round for c in trace.calls}):
        calls = [c for c in trace.calls if c.round == r]
        text = sum(c.text_tokens_est for c in calls)
        img = sum(c.image_tokens_est for c in calls)
        head = sum(estimate_tokens(c.stable_chars) for c in calls)
        roles = {}
        for c in calls:
            roles[c.role] = roles.get(c.role, 0) + c.input_tokens_est
        flag = "" if r == 0 else ("  ok" if text + img <= TARGET else "  OVER")
        if r:
            totals[r] = text + img
        per_role = ", ".join(f"{k} {v}" for k, v in roles.items())
        print(f"{r:>5} {text:>7} {img:>7} {text + img:>7} {text + openai_images[r]:>7} {head:>9}  ({per_role}){flag}")
    mean = sum(totals.values()) / max(1, len(totals))
    reply_text = _text(out)
    reply_json = out.model_dump_json()
    print(
        f"\nmean per round: {mean:.0f} tokens, max {max(totals.values(), default=0)} "
        f"({mean / PAPER_TOKENS_PER_ROUND:.0%} of the paper's ~31k; target {TARGET})"
    )
    print(
        f"create_asset reply: text {len(reply_text)} chars, structured {len(reply_json)} chars "
        f"(target {REPLY_TARGET} each)\n"
    )
    return {
        "scenario": scenario,
        "mean": mean,
        "max": max(totals.values(), default=0),
        "reply_text": len(reply_text),
        "reply_json": len(reply_json),
    }


def _images_per_call(trace) -> list[list[tuple[int, int]]]:
    """(width, height) of every image of every call, read back from the prompt record."""
    return [[(int(w), int(h)) for w, h in re.findall(r"\[image (\d+)x(\d+)\]", c.prompt)] for c in trace.calls]


async def run_all(scenarios: list[str], view_size: int, trace_path: str | None) -> None:
    rows = [await run(s, view_size, trace_path) for s in scenarios]
    print("| scenario | mean tokens/round | max tokens/round | reply text chars | reply JSON chars |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(f"| {r['scenario']} | {r['mean']:.0f} | {r['max']} | {r['reply_text']} | {r['reply_json']} |")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", choices=(*SCENARIOS, "all"), default="all")
    p.add_argument(
        "--view-size", type=int, default=AppEnvironment.VIEW_SIZE, help="pixels per view in the critics' grid"
    )
    p.add_argument("--trace", default=None, help="also write each run's trace JSON here (.<scenario> added)")
    args = p.parse_args()
    scenarios = list(SCENARIOS) if args.scenario == "all" else [args.scenario]
    anyio.run(run_all, scenarios, args.view_size, args.trace)


if __name__ == "__main__":
    main()
