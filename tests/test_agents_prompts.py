"""The loop's prompts are complete in themselves: the models behind it have no tools, so no
prompt may send them to a resource; no lead-in may dangle; units are right; the Planner's
worked example is unlike the requests it is judged on and does not teach one relation for
every contact; and what the shapes section says is what the DSL does."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from adsl_mcp.agents.constraints import vocabulary_text
from adsl_mcp.agents.memory import CheckSummary, Looks, Memory
from adsl_mcp.agents.roles import ROLES, CodeCritique, ImageCritique, ObjectPlan, system_prompt

PLAN = ObjectPlan(
    object_name="stool",
    components=[{"name": "seat", "description": "round seat"}],
    constraints=[{"id": "legs", "kind": "count", "part": "leg_*", "n": 3}],
    critic_checklist=["three legs"],
)
# What a model without tools cannot follow.
UNREADABLE = re.compile(
    r"adsl://|get_dsl_reference|read_resource|edit_program|call the \w+ tool|"
    r"\b(?:read|see|open|fetch)\b[^.\n]*\bresource",
    re.IGNORECASE,
)


def _prompts() -> list[tuple[str, str]]:
    """Every role's system prompt and user turn, in a first and a revision round, rigid and articulated."""
    from adsl_mcp.agents.backends import ImagePart

    out = []
    for articulated in (False, True):
        m = Memory(request="a stool", max_rounds=3, plan=PLAN, articulated=articulated)
        inputs = {"planner": [(m.planner_input("camera"), False)], "coder": [(m.coder_input(1), False)]}
        m.set_program("from adsl import *\nscene = Cube(1.0)\n")
        m.looks = Looks(ImagePart(b"\x89PNG", width=10, height=10))
        checks = CheckSummary(passed=False, failing=[{"id": "legs", "message": "2 legs"}], passed_count=3)
        review = ImageCritique(approved=False, observations=["two legs"], required_changes=["add a leg"])
        inputs["image_critic"] = [(m.image_critic_input(1, checks), False)]
        inputs["code_critic"] = [(m.code_critic_input(1, checks, review), False)]
        inputs["debugger"] = [(m.debugger_input("NameError: Cub"), False)]
        m.after_critique(1, checks, review, CodeCritique(approved=False, required_changes=["add leg_3"]))
        m.end_round()
        inputs["coder"].append((m.coder_input(2), True))
        for role, calls in inputs.items():
            for given, revising in calls:
                system = system_prompt(role, given.values, articulated=articulated, revising=revising)
                turn = "\n".join(p if isinstance(p, str) else "[image]" for msg in given.messages for p in msg.parts)
                out.append(
                    (
                        f"{role}{' revising' if revising else ''}{' articulated' if articulated else ''}",
                        system + "\n" + turn,
                    )
                )
    return out


PROMPTS = _prompts()


@pytest.mark.parametrize(("name", "text"), PROMPTS, ids=[n for n, _ in PROMPTS])
def test_no_prompt_sends_the_model_to_a_resource_it_cannot_read(name, text):
    found = [m.group(0) for m in UNREADABLE.finditer(text)]
    assert not found, (name, found)


@pytest.mark.parametrize(("name", "text"), PROMPTS, ids=[n for n, _ in PROMPTS])
def test_no_section_ends_in_a_colon_with_nothing_after_it(name, text):
    lines = text.splitlines()
    in_code = False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            in_code = not in_code
        if in_code or not line.rstrip().endswith(":"):
            continue
        following = next((nxt.strip() for nxt in lines[i + 1 :] if nxt.strip()), "")
        assert following and not following.startswith(("#", "---")), (name, line, following)
        # After a blank line only what a lead-in introduces may follow (a block, a list, an
        # image); prose there means the thing it introduced was cut away.
        if i + 1 < len(lines) and not lines[i + 1].strip():
            assert following.startswith(("```", "- ", "[image]", "{", "1.")), (name, line, following)


def test_every_role_is_covered():
    assert {n.split()[0] for n, _ in PROMPTS} == set(ROLES)


def test_vocabulary_units_follow_the_field():
    text = vocabulary_text()
    assert "max_tilt_deg (number, degrees" in text and "seconds (number, s;" in text
    for field, unit in re.findall(r"(\w+) \(number, ([^;)]+)", text):
        if unit == "m":
            assert not field.endswith(("_deg", "seconds")), field


def test_the_planners_worked_example_is_another_object_and_mixes_its_relations():
    from adsl_mcp.roles import load_prompt

    body = load_prompt("planner").body
    block = re.search(r"```json\n(.*?)```", body, flags=re.DOTALL).group(1)
    example = json.loads(block)
    # Unlike the requests the loop was measured on (a toy chest, a desk lamp, cabinets, tables).
    for word in ("chest", "lamp", "cabinet", "table", "drawer", "lid"):
        assert not re.search(rf"\b{word}", json.dumps(example).lower()), word
    kinds = [c["kind"] for c in example["constraints"]]
    assert "supported_by" in kinds and kinds.count("contact") >= kinds.count("supported_by")
    # No lead-in refers to an example that is not there.
    assert "example answer for" in body and body.count("```json") == 1


def test_the_coders_edit_instructions_name_no_tool():
    coder = system_prompt("coder", {"request": "r"}, revising=True)
    assert "no tools" in coder and "edit_program" not in coder


def test_what_the_shapes_section_says_is_what_the_dsl_does():
    """Each claim of reference.SHAPES_BRIEF, applied."""
    from adsl import Circle, extrude, revolve, shape_max, shape_min, shape_size, spline_points, sweep

    ctrl = [(0.0, 0.0), (0.05, 0.0), (0.08, 0.06), (0.06, 0.15)]
    curve = spline_points(ctrl)
    assert isinstance(curve, np.ndarray) and curve.shape[1] == 2 and np.allclose(curve[0], ctrl[0])
    # revolve: z measured up from `center`, not centred on it; wall= lies inside the curve
    cup = revolve(ctrl, wall=0.004, center=(0, 0, 0.5))
    assert abs(shape_min(cup)[2] - 0.5) < 1e-9 and abs(shape_max(cup)[2] - 0.65) < 1e-9
    assert abs(shape_size(cup)[0] - 0.16) < 1e-6  # the outer size is the curve's
    # extrude is centred on `center`
    slab = extrude(Circle(0.1), 0.2, center=(0, 0, 1.0))
    assert abs(shape_min(slab)[2] - 0.9) < 1e-9 and abs(shape_max(slab)[2] - 1.1) < 1e-9
    # sweep: the profile's origin rides on the path, perpendicular to it
    rod = sweep(Circle(0.01), [(0.3, 0.2, 0.0), (0.3, 0.2, 0.5)])
    assert np.allclose(shape_min(rod), (0.29, 0.19, 0.0), atol=1e-6)
    assert np.allclose(shape_max(rod), (0.31, 0.21, 0.5), atol=1e-6)


def test_each_role_gets_a_reference_cut_to_its_job():
    from adsl_mcp.agents.reference import api_summary, coder_reference, critic_reference, full_reference

    for articulated in (False, True):
        full = full_reference(articulated)
        for cut in (coder_reference(articulated), api_summary(articulated), critic_reference(articulated)):
            assert "```python" not in cut and len(cut) < 0.75 * len(full)
        assert (
            len(critic_reference(articulated, False))
            < len(critic_reference(articulated))
            <= len(api_summary(articulated))
        )
    joint_examples = coder_reference(True, joint_examples=True)
    assert joint_examples.count("```python") >= 2 and "## Profiles" in joint_examples
    # The Code Critic judges joints: it keeps the pivot and direction rules, not the bookkeeping.
    critic = critic_reference(True)
    assert "Positive revolute values turn right-handed" in critic and "`origin` is the hinge" in critic
    assert "joint_name=` **renames" not in critic
    # Every cut keeps the shapes section (the critic's when the program makes a profile solid).
    for cut in (coder_reference(False), api_summary(False), critic_reference(False)):
        assert "z the height along it measured from `center`" in cut
    assert "Profile solids: placement" not in critic_reference(False, False)
