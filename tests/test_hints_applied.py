"""Every hint of the failure corpus (tests/hint_corpus.py) is applied
blindly: its ``fix`` is appended to the program and the program runs again.
The check that produced it must pass, no check may fail that passed before,
and the parts and joints stay as they were (a mirrored partner adds the one
part its fix attaches). A failure without a fix must say it has no safe fix."""

from __future__ import annotations

import pytest
from hint_corpus import ISSUE_CASES, apply_every_hint, perturbed_case, perturbed_names, run


def _describe(outcomes) -> str:
    return "\n".join(
        f"{o.check}: fix={o.fix!r} passed={o.passed} new={o.new_failures} counts={o.counts} error={o.error}"
        for o in outcomes
        if not o.ok
    )


@pytest.mark.parametrize("name", sorted(ISSUE_CASES))
def test_issue_case_hints_apply_and_succeed(name):
    program, constraints = ISSUE_CASES[name]
    outcomes = apply_every_hint(name, program, constraints)
    assert outcomes, "the case must fail something"
    assert all(o.ok for o in outcomes), _describe(outcomes)


def test_no_hint_detaches_or_deletes():
    for name, (program, constraints) in ISSUE_CASES.items():
        for o in apply_every_hint(name, program, constraints):
            assert o.fix is None or (
                "detach" not in o.fix and "scale_shape(scene" not in o.fix.split("attach_part")[0]
            ), o


def test_move_part_keeps_the_propeller_joint():
    scene = run(ISSUE_CASES["propeller_overlap"][0] + "scene.move_part('propeller', (-0.01, 0, 0))\n")
    joint = scene.joints["propeller"]
    assert joint.child is scene["propeller"] and abs(joint.origin[0, 3] + 0.01) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("name", perturbed_names())
def test_perturbed_example_hints_apply_and_succeed(name):
    program, constraints = perturbed_case(name)
    outcomes = apply_every_hint(name, program, constraints)
    if name in KNOWN_BAD and not all(o.ok for o in outcomes):
        pytest.xfail(KNOWN_BAD[name])
    assert all(o.ok for o in outcomes), _describe(outcomes)


KNOWN_BAD = {  # found by this corpus, not fixed yet (notes/issue-24.md, notes/issue-u26model.md)
    "bookshelf:shifted": "a hardback's cover is a U round its page block: shifted 1.5 cm it overlaps its own pages, "
    "and the overlap hint shrinks the cover to 58 % of its width instead of moving it back, "
    "which disconnects it (default:connected)",
    "wine_glass:sunk": "the wine pulled out of the stem leaves a shallow overlap with the bowl (it was deep): "
    "the shallow warning, one verdict for every pair, still fails",
}


async def test_an_agent_applies_a_fix_with_one_edit_and_keeps_the_joint(server):
    """Through the MCP tools: the failed check carries ``fix``; appending it
    with edit_program clears the overlap and the propeller keeps its joint."""
    from mcp import Client

    async with Client(server) as c:
        first = await c.call_tool("run_program", {"source": ISSUE_CASES["propeller_overlap"][0], "render": False})
        failed = {f["id"]: f for f in first.structured_content["checks"]["failed"]}
        fix = failed["default:overlap:body|propeller/hub"]["fix"]
        assert fix == "scene.move_part('propeller', (-0.01, 0.0, 0.0))"
        second = await c.call_tool(
            "edit_program",
            {
                "asset_id": first.structured_content["asset_id"],
                "render": False,
                "edits": [{"old": "scene = plane\n", "new": f"scene = plane\n{fix}\n"}],
            },
        )
    checks = second.structured_content["checks"]
    assert "default:overlap:body|propeller/hub" not in {f["id"] for f in checks["failed"]}
    text = "\n".join(b.text for b in second.content if getattr(b, "text", None))
    assert "joint propeller: continuous base -> propeller at (-0.010, 0.000, 0.300)" in text
