"""Role prompts, answer parsing and the memory policy (no model, no sandbox)."""

from __future__ import annotations

import json

import pytest

from adsl_mcp.agents.answers import AnswerError, extract_program, extract_revision, parse_answer
from adsl_mcp.agents.backends import ImagePart
from adsl_mcp.agents.memory import CheckSummary, Looks, Memory
from adsl_mcp.agents.roles import ROLES, CodeCritique, ImageCritique, ObjectPlan, system_prompt

# slow: a sandbox and renders for every role
pytestmark = pytest.mark.slow

PLAN = ObjectPlan(
    object_name="stool",
    components=[{"name": "seat", "description": "disc"}],
    relations=["the legs splay outwards", {"kind": "count", "part": "leg_*", "n": 3}],
    constraints=[{"kind": "grounded"}],
    critic_checklist=["three legs"],
)


@pytest.mark.parametrize("role", sorted(ROLES))
def test_system_prompts_come_from_the_shared_prompt_files(role):
    from adsl_mcp.roles import load_prompt

    text = system_prompt(role, {"request": "REQUEST-TEXT"})
    assert text.splitlines()[0] == f"role: {role}"
    first_line = load_prompt(role).body.splitlines()[0]
    assert first_line in text  # the server's MCP prompt for this role, not a copy
    assert "REQUEST-TEXT" in text or (role == "debugger" and "$request" not in text)
    assert "Answer format:" in text
    # Every rule and signature for the Coder, the API summary for the Planner, the Debugger
    # and the Code Critic, none for the Image Critic; never the notes on the paper.
    has_prose = "Children are reachable as" in text  # prose of the hierarchy section
    has_signatures = "Asset.attach_part(name, shape)" in text
    level = ROLES[role].reference
    assert (has_prose, has_signatures) == {
        "coder": (True, True),
        "summary": (False, True),
        "critic": (False, True),
        "none": (False, False),
    }[level]
    assert "Differences from the paper" not in text


def test_planner_prompt_lists_every_kind_with_its_fields_values_and_defaults():
    import re

    from adsl.checks.schema import KINDS

    text = system_prompt("planner", {"request": "a stool"})
    for kind in KINDS:
        assert f"- {kind}(" in text
    assert '- supported_by(a (selector), b (selector); optional axis (signed axis; default "+z"))' in text
    # the values the first capable-model run had to guess, generated from the checker's schema
    assert "- attached(name (string" in text and 'at ("rest"|"limits"|"range"; default "rest"' in text
    assert 'at ("upper"|"lower" or number, joint value: rad (revolute) or m (prismatic); default "upper"' in text
    assert re.search(r'start \("(rest|upper|lower)"\|"(rest|upper|lower)"\|"(rest|upper|lower)" or number', text)
    assert 'plane ("x"|"y"|"z"; normal of the mirror plane' in text
    assert 'axes (list of "x"|"y"|"z")' in text
    assert "tol (number, m; length tolerance (scene units); default 0.1% of the asset diagonal)" in text
    assert "'.' or the root's label is the whole asset" in text


def test_vocabulary_follows_the_schema_it_is_generated_from(monkeypatch):
    """A kind or value added to the checker's schema shows up in the prompt without editing it."""
    from adsl.checks import schema
    from adsl_mcp.agents import constraints

    real = schema.constraint_schema()
    fake = json.loads(json.dumps(real))
    attached = fake["$defs"]["Attached"]["properties"]["at"]
    attached["enum"] = [*attached["enum"], "wobble"]
    monkeypatch.setattr(schema, "constraint_schema", lambda: fake)
    constraints.vocabulary_text.cache_clear()
    try:
        assert '"rest"|"limits"|"range"|"wobble"' in constraints.vocabulary_text()
    finally:
        constraints.vocabulary_text.cache_clear()


def _prompt_json_examples(text: str) -> list:
    import re

    return [json.loads(body) for body in re.findall(r"```json\n(.*?)```", text, flags=re.DOTALL)]


def test_every_example_plan_in_the_planner_prompt_validates():
    from adsl_mcp.agents.roles import PlannerAnswer

    text = system_prompt("planner", {"request": "a chest"}, articulated=True)
    plans = [p for p in _prompt_json_examples(text) if isinstance(p, dict) and "components" in p]
    assert plans, "the planner prompt shows an example plan"
    for plan in plans:
        answer = PlannerAnswer.model_validate(plan)
        kinds = {c["kind"] for c in answer.checks()}
        assert {"joint_motion", "attached", "symmetric", "size"} <= kinds
    # Constraint examples elsewhere in the prompts (the workflow's) validate too.
    import re

    from adsl.checks.schema import parse_constraint
    from adsl_mcp.roles import load_prompt

    for role in ("workflow", "planner"):
        for found in re.findall(r"`(\{\"id\".*?\})`", load_prompt(role).body):
            parse_constraint(json.loads(found))


def test_duplicate_checks_are_merged_before_they_run():
    plan = ObjectPlan(
        object_name="t",
        components=[{"name": "a", "description": "b"}],
        relations=[{"id": "legs", "kind": "count", "part": "leg_*", "n": 4}, "the legs splay"],
        constraints=[
            {"id": "four-legs", "kind": "count", "part": "leg_*", "n": 4, "severity": "warning"},
            {"kind": "supported_by", "a": "top", "b": "leg_*", "axis": "z"},
            {"kind": "supported_by", "a": "top", "b": "leg_*"},
        ],
    )
    checks = plan.checks()
    assert [c["kind"] for c in checks] == ["count", "supported_by"]  # "z" and the default "+z" are one rule
    assert checks[0]["id"] == "four-legs" and "severity" not in checks[0]  # an error copy keeps it an error
    assert Memory(request="r", max_rounds=1, plan=plan).plan_text().count('"kind":"count"') == 1


def test_articulation_docs_only_when_asked():
    rigid = system_prompt("coder", {"request": "r"})
    jointed = system_prompt("coder", {"request": "r"}, articulated=True)
    assert "rigid: add no joints" in rigid and "## Articulation" not in rigid
    assert "add no joints" not in jointed and "## Articulation" in jointed
    assert "Asset.revolute(" in system_prompt("code_critic", {}, articulated=True)
    assert "Asset.revolute(" not in system_prompt("code_critic", {})


def test_program_is_the_block_that_assigns_scene():
    text = "Use it like `x`:\n```python\nprint(1)\n```\nProgram:\n```python\nfrom adsl import *\nscene = Cube(1)\n```"
    assert extract_program(text) == "from adsl import *\nscene = Cube(1)\n"
    with pytest.raises(AnswerError, match="no fenced Python block"):
        extract_program("scene = Cube(1)")


def test_json_answers_in_fences_or_prose_are_found():
    spec = ROLES["image_critic"]
    answer = parse_answer(spec, 'Verdict:\n```json\n{"approved": false, "required_changes": ["x"]}\n```')
    assert isinstance(answer, ImageCritique) and answer.required_changes == ["x"]
    assert parse_answer(spec, 'I think {"approved": true} fits').approved
    with pytest.raises(AnswerError, match="approved: Field required"):
        parse_answer(spec, '{"observations": []}')
    with pytest.raises(AnswerError, match="no JSON object|does not parse"):
        parse_answer(spec, "looks fine to me")


def test_revision_may_be_exact_edits_of_the_latest_program():
    program = "from adsl import *\nscene = Cube(1.0)\n"
    edits = '```json\n[{"old": "Cube(1.0)", "new": "Cube(2.0)"}]\n```'
    assert extract_revision(edits, program) == "from adsl import *\nscene = Cube(2.0)\n"
    with pytest.raises(AnswerError, match="does not occur"):
        extract_revision('```json\n[{"old": "Sphere", "new": "Cube"}]\n```', program)
    assert extract_revision("```python\nscene = Sphere(1)\n```", program) == "scene = Sphere(1)\n"


def test_code_critic_cannot_approve_while_asking_for_changes():
    c = CodeCritique(approved=True, required_changes=["move the lid"])
    assert c.approved is False


def test_near_miss_answer_shapes_are_accepted():
    from adsl_mcp.agents.roles import DebugDecision

    c = CodeCritique(approved=False, required_changes="lower the lid", image_critic_corrections="the leg exists")
    assert c.required_changes == ["lower the lid"] and c.image_critic_corrections == ["the leg exists"]
    d = DebugDecision(bug_description="typo", suggested_fix=[{"old": "Cub(", "new": "Cube("}])
    assert '"old": "Cub("' in d.suggested_fix


def test_plan_relations_are_validated_by_the_checker():
    with pytest.raises(ValueError, match=r"relations\[1\].*did you mean 'contact'"):
        ObjectPlan(
            object_name="x",
            components=[{"name": "a", "description": "b"}],
            relations=["a sits on b", {"kind": "contakt", "a": "a", "b": "b"}],
        )
    with pytest.raises(ValueError, match=r"constraints\[0\].*count"):
        ObjectPlan(
            object_name="x",
            components=[{"name": "a", "description": "b"}],
            constraints=[{"kind": "count", "part": "a"}],
        )
    assert [c["id"] for c in PLAN.checks()] == ["c1-grounded", "r2-count"]


def test_only_the_planner_must_state_a_checkable_constraint():
    from adsl_mcp.agents.roles import PlannerAnswer

    words = dict(object_name="x", components=[{"name": "a", "description": "b"}], relations=["a sits on b"])
    assert ObjectPlan(**words).checks() == []  # a plan given to critique_asset, or an edit's stand-in
    with pytest.raises(ValueError, match="nothing to check.*constraint objects.*supported_by"):
        PlannerAnswer(**words)
    assert ROLES["planner"].schema is PlannerAnswer
    both = PlannerAnswer(**{**words, "relations": ["a sits on b", {"kind": "contact", "a": "a", "b": "b"}]})
    assert both.relations[0] == "a sits on b" and [c["kind"] for c in both.checks()] == ["contact"]


def test_memory_keeps_only_the_latest_program_and_drops_renders():
    m = Memory(request="a stool", max_rounds=3, plan=PLAN)
    checks = CheckSummary(
        passed=False, failing=[{"id": "r1-count", "message": "2 legs, expected 3", "hint": "add a leg"}]
    )
    for n in range(1, 4):
        m.set_program(f"from adsl import *\nscene = Cube({n})  # round {n}\n")
        m.looks = Looks(ImagePart(b"\x89PNG", width=10, height=10))
        m.image_critic_input(n, checks)
        m.after_critique(
            n,
            checks,
            ImageCritique(approved=False, required_changes=[f"fix {n}"]),
            CodeCritique(approved=False, required_changes=[f"change {n}"]),
        )
        m.end_round()
        assert m.looks is None
    given = m.coder_input(4)
    text = "\n".join(given.values.values()) + given.messages[0].text
    assert "round 3" in text and "round 2" not in text and "round 1" not in text
    assert "change 3" in text and "change 2" not in text and "add a leg" in text
    # The critics keep the textual record of every earlier verdict.
    m.looks = Looks(ImagePart(b"\x89PNG", width=10, height=10))
    critic = "\n".join(m.image_critic_input(4, checks).values.values())
    assert all(f"fix {n}" in critic for n in (1, 2, 3))
    assert "a stool" in critic and "three legs" in critic  # persistent: request + checklist


def test_check_summary_text_carries_ids_messages_and_hints():
    s = CheckSummary(
        passed=False,
        failing=[{"id": "legs", "message": "leg_3 floats", "hint": "align_anchors(...)"}],
        warnings=[{"kind": "grounded", "message": "lowest point at z=0.1"}],
        passed_count=4,
    )
    text = s.text()
    assert "4 passed, 1 failed, 1 warnings" in text
    assert "FAILED [legs] leg_3 floats Hint: align_anchors(...)" in text and "warning [grounded]" in text
    assert json.loads(json.dumps(s.failing)) == s.failing


def test_memory_fills_every_placeholder_of_every_role_prompt():
    import re

    m = Memory(request="a stool", max_rounds=2, plan=PLAN)
    m.set_program("from adsl import *\nscene = Cube(1.0)\n")
    m.looks = Looks(ImagePart(b"\x89PNG", width=10, height=10))
    checks = CheckSummary(passed=True, passed_count=3)
    inputs = {
        "planner": m.planner_input(),
        "coder": m.coder_input(1),
        "debugger": m.debugger_input("NameError"),
        "image_critic": m.image_critic_input(1, checks),
        "code_critic": m.code_critic_input(1, checks, ImageCritique(approved=True)),
    }
    for role, given in inputs.items():
        text = system_prompt(role, given.values)
        left = re.findall(r"\$(?!defs\b|ref\b)[a-z_]+\b", text)  # $defs/$ref belong to the JSON schema
        assert not left, (role, left)


def test_the_docs_head_is_identical_across_calls_so_providers_can_cache_it():
    first = system_prompt("coder", {"request": "a stool", "plan": "p1", "feedback": "f1"})
    second = system_prompt("coder", {"request": "a stool", "plan": "p2", "feedback": "f2"})
    assert first.stable == second.stable > 10_000
    assert first[: first.stable] == second[: second.stable]
    assert "a stool" not in first[: first.stable] and "# aDSL reference" in first[: first.stable]
    assert system_prompt("image_critic", {}).stable < 100  # no docs, nothing worth caching


def _role_inputs() -> dict:
    """Every role's prompt values in a revision round (a program, feedback, renders, earlier reviews)."""
    m = Memory(request="a stool", max_rounds=3, plan=PLAN)
    m.set_program("from adsl import *\nscene = Cube(1.0)\n")
    m.looks = Looks(ImagePart(b"\x89PNG", width=10, height=10))
    checks = CheckSummary(passed=False, failing=[{"id": "legs", "message": "2 legs"}], passed_count=3)
    review = ImageCritique(approved=False, observations=["two legs"], required_changes=["add a leg"])
    m.image_critic_input(1, checks)
    m.after_critique(1, checks, review, CodeCritique(approved=False, required_changes=["add leg_3"]))
    m.end_round()
    coder = m.coder_input(2)
    m.set_program("from adsl import *\nscene = Cube(2.0)\n")
    m.looks = Looks(ImagePart(b"\x89PNG", width=10, height=10))
    return {
        "planner": m.planner_input("camera"),
        "coder": coder,
        "debugger": m.debugger_input("NameError"),
        "image_critic": m.image_critic_input(2, checks),
        "code_critic": m.code_critic_input(2, checks, review),
    }


@pytest.mark.parametrize("role", sorted(ROLES))
def test_every_role_prompt_renders_without_duplicated_headings(role):
    import re

    given = _role_inputs()[role]
    text = system_prompt(role, given.values)
    tail = text[text.stable :]  # the per-call part; the docs head is the reference's own
    headings = [line for line in tail.splitlines() if re.fullmatch(r"[A-Z][^:\n]{0,70}:", line.strip())]
    assert len(headings) == len(set(headings)), headings
    if role == "coder":  # the program is its own section, never under the feedback heading
        assert tail.index("Your latest program:") < tail.index("Feedback to address:")
        assert tail.count("Your latest program") == 1
    from adsl_mcp.roles import load_prompt

    served = load_prompt(role).render(request="r", plan="p", program="x = 1", checks="c", feedback="f")
    served_headings = [line for line in served.splitlines() if re.fullmatch(r"[A-Z][^:\n]{0,70}:", line.strip())]
    assert len(served_headings) == len(set(served_headings)), served_headings


def test_no_prompt_rule_forbids_what_the_reference_does():
    """Every import in the reference's and the worked example's programs runs in the sandbox,
    and the Coder's rules allow it."""
    import re

    from adsl_mcp import docs
    from adsl_mcp.sandbox.guard import ALLOWED_MODULES

    code = "\n".join(re.findall(r"```python\n(.*?)```", docs.reference() + docs.example(), flags=re.DOTALL))
    imported = set(re.findall(r"^\s*(?:from|import)\s+([A-Za-z_][\w.]*)", code, flags=re.MULTILINE))
    assert "adsl.evaluate" in imported and "numpy" in imported
    coder = system_prompt("coder", {"request": "r"})
    rules = coder[coder.stable :]
    for module in imported:
        assert module.split(".")[0] in ALLOWED_MODULES, module
        assert module.split(".")[0] in rules or (module.startswith("adsl.") and "adsl's own modules" in rules), module
    assert "nothing else is importable" not in rules and "only what `from adsl import *` provides" not in rules


def test_check_summary_says_each_thing_once():
    hint = "Reverse the motion of joint 'door': revolute(..., axis='+z')"
    s = CheckSummary(
        passed=False,
        size=[0.8, 0.45, 0.9],
        passed_count=4,
        failing=[
            {"id": "default:clearance:door", "message": "door hits the side", "hint": hint},
            {"id": "door-clear", "message": "door hits the side at 1.2", "hint": hint},
        ],
        passing=[
            {"id": "width", "measured": 0.8, "expected": ">= 0.79 and <= 0.81"},
            {"id": "doors", "message": "all 2 joints pass"},
            {"id": "default:joint:door"},
            {"id": "default:joint:drawer"},
            {"id": "default:grounded", "measured": -0.0},
        ],
    )
    text = s.text()
    assert "Overall size: 0.8 x 0.45 x 0.9 m (x, y, z)." in text
    assert text.count(hint) == 1 and "Hint: as for [default:clearance:door]." in text
    assert "Passed: width 0.8 (>= 0.79 and <= 0.81); doors." in text
    assert "Default checks passed: joint (door, drawer), grounded." in text
    assert "Default checks passed" not in s.text(default_passes=False)
    assert "Passed" not in s.text(passes=False)


def test_planner_and_coder_prompts_name_the_curved_shape_vocabulary():
    from adsl_mcp.roles import load_prompt

    for role in ("planner", "coder"):
        body = load_prompt(role).body
        for name in ("revolve", "extrude", "loft", "sweep", "hull", "Torus", "Capsule", "Tube", "drop_onto"):
            assert f"`{name}" in body, (role, name)
