"""Replies say each thing once and stay within the issue-14 budgets (bench/bench_reply_size.py
prints the same figures with render on; images are not counted there either)."""

from __future__ import annotations

import json

import _reply_programs as programs
import pytest
from mcp import Client

from adsl_mcp import docs

# slow: a real App and server
pytestmark = pytest.mark.slow


def chars(result) -> int:
    text = sum(len(b.text) for b in result.content if b.type == "text")
    return text + len(json.dumps(result.structured_content))


def whole(result) -> str:
    return "\n".join(b.text for b in result.content if b.type == "text") + json.dumps(result.structured_content)


@pytest.fixture(scope="module")
def desk(app):
    ex = app.run(programs.desk_13())
    assert ex.ok and len(ex.scene.parts) == 13, ex.error
    return ex.record.asset_id


async def test_run_program_replies_fit_their_budgets(server):
    budgets = [
        (programs.table_with_books(), 9, 5000),
        (programs.desk_13(), 13, 8000),
        (programs.STOCKED_BOOKSHELF, 60, 10000),
    ]
    async with Client(server) as c:  # validates every structured result against its outputSchema
        for source, parts, budget in budgets:
            r = await c.call_tool("run_program", {"source": source, "render": False})
            assert not r.is_error and r.structured_content["part_count"] == parts
            assert chars(r) <= budget, (parts, chars(r))


async def test_the_reference_is_sent_once_as_text(server):
    async with Client(server) as c:
        r = await c.call_tool("get_dsl_reference", {})
    docs_chars = len(docs.reference()) + len(docs.example())
    assert chars(r) <= 1.05 * docs_chars
    assert whole(r).count("align_anchors(") == r.content[0].text.count("align_anchors(")


async def test_check_constraints_says_each_message_once(app, server, desk):
    async with Client(server) as c:
        r = await c.call_tool("check_constraints", {"asset_id": desk, "constraints": programs.DESK_CONSTRAINTS})
    assert chars(r) <= 6000
    report = app.check(desk, programs.DESK_CONSTRAINTS)
    failed = [v for v in report["verdicts"] if not v["passed"]]
    assert len(failed) == 4 and len(r.structured_content["failed"]) == 4
    for v in failed:  # each failure's message and fix reach the agent exactly once
        assert whole(r).count(v["message"]) == 1, v["message"]
        assert whole(r).count(v["hint"]) == 1, v["hint"]
    passed = [v["id"] for v in report["verdicts"] if v["passed"]]
    assert r.structured_content["passed_ids"] == passed  # passed checks: ids only
    assert r.content[0].text.endswith(f"  passed ({len(passed)}): " + ", ".join(passed))


async def test_a_long_part_list_is_summed_up_by_group(server):
    async with Client(server) as c:
        r = await c.call_tool("run_program", {"source": programs.STOCKED_BOOKSHELF, "render": False})
    text = r.content[0].text
    assert "  left_side [cube]: min (-0.500, -0.150, 0.000) max (-0.480, 0.150, 1.600)" in text
    assert "  boards/part_3 [cube]: " in text  # small groups stay one line a part
    for row in range(1, 5):
        assert f"  books/row_{row}/* [13 parts, cube]: min (-0.480, -0.120, " in text
    assert "books/row_1/part_0" not in text and "inspect_asset(part='path/*')" in text


async def test_a_check_that_cannot_fail_says_so_in_the_reply(server, desk):
    # a passed check is only named, unless the checker has something to add: then its note is shown
    async with Client(server) as c:
        r = await c.call_tool(
            "check_constraints",
            {
                "asset_id": desk,
                "constraints": [
                    {"id": "tray-inside", "kind": "inside", "a": "keyboard_tray", "b": "."},
                    {"id": "top", "kind": "exists", "part": "desktop"},
                ],
            },
        )
    text = r.content[0].text
    assert r.structured_content["passed_ids"] == ["tray-inside", "top"]
    assert (
        "  PASS inside [tray-inside]: keyboard_tray is part of ., so inside its hull: this check cannot fail." in text
    )
    assert "      note: Name the part that should hold them as b (a cavity, a shelf)." in text
    assert "PASS exists" not in text and text.endswith("  passed (2): tray-inside, top")
