"""The server tells the agent's mistakes from its own bugs by type alone (AdslError).

Through the SDK's in-memory MCP client: a bug inside a checker (here a
ZeroDivisionError, or a bare ValueError that is not an AdslError) reaches the
client as an internal error with an incident id, never as "your constraints
are invalid"; an AdslError raised for the same call keeps its message.
"""

from __future__ import annotations

import re

import pytest
from mcp import Client

from adsl.checks import run as checks_run
from adsl.errors import AdslError, DslArgumentError, JointError, RenderUnavailable, SelectorError
from adsl_mcp.errors import UserError

# slow: a real App and server
pytestmark = pytest.mark.slow

BOX = "from adsl import *\nscene = Cube((1, 1, 1), center=(0, 0, 0.5))\n"
INCIDENT = re.compile(r"internal error [0-9a-f]{8} in check_constraints \(")


@pytest.fixture(scope="module")
def box(app):
    ex = app.run(BOX, name="box")
    assert ex.ok, ex.error
    return ex.record.asset_id


async def _check(server, asset_id: str) -> tuple[bool, str]:
    async with Client(server) as c:
        r = await c.call_tool(
            "check_constraints", {"asset_id": asset_id, "constraints": [{"kind": "exists", "part": "."}]}
        )
    return r.is_error, "\n".join(block.text for block in r.content if block.type == "text")


def _raising(exc: BaseException):
    def checker(ctx):
        raise exc

    return checker


def _worker_reporting(app, monkeypatch, exc: BaseException) -> None:
    """Checks run in a post-processing worker (adsl_mcp.postpool): make the
    pool answer as it does when a checker raises ``exc`` there."""
    from adsl_mcp.postwork import UserFacing

    def call(op, **kwargs):
        if isinstance(exc, AdslError):
            raise UserError(str(UserFacing(f"constraints are invalid: {exc}")))
        raise RuntimeError(f"check_constraints failed inside the post-processing worker: {type(exc).__name__}: {exc}")

    monkeypatch.setattr(app.post, "call", call)


@pytest.mark.parametrize(
    "bug",
    [
        ZeroDivisionError("division by zero"),
        ValueError("a numpy shape bug"),
        KeyError("verdict"),
        TypeError("unsupported operand"),
    ],
    ids=["ZeroDivisionError", "ValueError", "KeyError", "TypeError"],
)
async def test_a_checker_bug_reaches_the_client_as_an_internal_error_with_an_incident_id(
    server, app, box, monkeypatch, bug
):
    monkeypatch.setitem(checks_run.CHECKERS, "exists", _raising(bug))
    _worker_reporting(app, monkeypatch, bug)
    is_error, text = await _check(server, box)
    assert is_error
    assert INCIDENT.search(text), text
    assert type(bug).__name__ in text and "server bug" in text
    assert "constraints are invalid" not in text


async def test_an_adsl_error_from_a_checker_is_the_callers_to_fix(server, app, box, monkeypatch):
    monkeypatch.setitem(checks_run.CHECKERS, "exists", _raising(DslArgumentError("exists: part must be a path")))
    _worker_reporting(app, monkeypatch, DslArgumentError("exists: part must be a path"))
    is_error, text = await _check(server, box)
    assert is_error
    assert "constraints are invalid: exists: part must be a path" in text
    assert "internal error" not in text


async def test_without_a_bug_the_same_call_passes(server, box):
    is_error, text = await _check(server, box)
    assert not is_error and "PASSED" in text


def test_every_error_a_caller_can_cause_is_an_adsl_error():
    from adsl.errors import ConstraintError, ExportError, URDFLintError
    from adsl_mcp.errors import UserError
    from adsl_mcp.store import UnknownAssetError, UnknownVersionError

    for cls in (
        SelectorError,
        JointError,
        URDFLintError,
        RenderUnavailable,
        ConstraintError,
        ExportError,
        UserError,
        UnknownAssetError,
        UnknownVersionError,
    ):
        assert issubclass(cls, AdslError), cls
    # the old import paths still name the same classes
    from adsl.checks.joints import JointError as old_joint
    from adsl.checks.select import SelectorError as old_selector
    from adsl.export.lint import URDFLintError as old_lint
    from adsl.render import RenderUnavailable as old_render

    assert (old_joint, old_selector, old_lint, old_render) == (
        JointError,
        SelectorError,
        URDFLintError,
        RenderUnavailable,
    )


def test_exporters_refuse_with_an_export_error():
    from adsl.core import Asset
    from adsl.errors import ExportError
    from adsl.export import to_urdf

    with pytest.raises(ExportError, match="no geometry|empty"):
        to_urdf(Asset("nothing"))
