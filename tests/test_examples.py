"""Every bundled example runs in the sandbox and passes the default checks."""

from __future__ import annotations

import pytest

from adsl_mcp import docs
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig

# slow: every example through the sandbox
pytestmark = pytest.mark.slow

NAMES = docs.example_names()
FAMILIES = {  # operator families the examples must cover between them
    "stack_shapes",
    "distribute_along_axis",
    "grid_shapes",
    "radial_shapes",
    "align_anchors",
    "place_on_axis",
    "boolean_difference",
    "boolean_union",
    "boolean_intersection",
    "rotate_shape",
    ".revolute(",
    ".prismatic(",
}


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("examples")))
    yield app
    app.close()


def test_there_are_enough_examples_covering_every_family():
    assert len(NAMES) >= 10
    text = "\n".join(docs.example_source(n) for n in NAMES)
    assert {f for f in FAMILIES if f not in text} == set()


@pytest.mark.parametrize("name", NAMES)
def test_example_runs_and_passes_default_checks(app, name):
    ex = app.run(docs.example_source(name), name=name)
    assert ex.ok, ex.error
    errors = [v for v in ex.report["verdicts"] if not v["passed"] and v.get("severity") == "error"]
    assert not errors, errors
    assert ex.scene.bounds[0][2] == pytest.approx(0.0, abs=1e-3)  # stands on the floor


# What each example promises beyond the default checks (the default checks cannot see a
# book hovering beside a touching neighbour, for instance).
PROMISES = {
    "bookshelf": [{"kind": "supported_by", "a": "books/**/cover", "b": "boards/*"}],  # titles sit on the spines
    "table_with_books": [
        {"kind": "supported_by", "a": "books", "b": "table/tabletop"},
        {"kind": "count", "part": "table/leg_*", "n": 4},
    ],
    "laptop": [
        {"kind": "joint", "name": "lid", "type": "revolute"},
        {"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z", "start": "lower", "at": 1.5},
    ],
}


@pytest.mark.parametrize("name", sorted(PROMISES))
def test_example_keeps_its_promises(app, name):
    from adsl.checks import check_constraints

    ex = app.run(docs.example_source(name), name=name)
    report = check_constraints(ex.scene, PROMISES[name], defaults=False)
    assert report.passed, [v.message for v in report.verdicts if not v.passed]
