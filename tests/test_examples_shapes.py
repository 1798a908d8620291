"""The profile-solid examples keep their promises: what each one claims in
its docstring (resting on, sitting in, held by) holds by the checks, and
its hollow parts are hollow. (test_examples.py runs them all in the sandbox
with the default checks.)"""

from __future__ import annotations

import pytest
import trimesh

from adsl_mcp import docs

# slow: every example through the sandbox
pytestmark = pytest.mark.slow

PROMISES = {
    "vase": [
        {"kind": "contact", "a": "stem_*", "b": "body"},
        {"kind": "contact", "a": "flower_*", "b": "stem_*"},
        {"kind": "count", "part": "flower_*", "n": 3},
        {"kind": "no_overlap"},
    ],
    "wine_glass": [
        {"kind": "contact", "a": "bowl", "b": "stem"},
        {"kind": "contact", "a": "wine", "b": "bowl"},
        {"kind": "inside", "a": "wine", "b": "bowl"},
        {"kind": "aligned", "a": "bowl", "b": "stem", "axes": ["x", "y"]},
        {"kind": "no_overlap"},
    ],
    "floor_lamp": [
        {"kind": "contact", "a": "shade", "b": "spider"},
        {"kind": "contact", "a": "spoke_*", "b": "socket"},
        {"kind": "contact", "a": "spoke_*", "b": "spider"},
        {"kind": "supported_by", "a": "pole", "b": "base"},
        {"kind": "inside", "a": "bulb", "b": "shade"},
        {"kind": "no_overlap"},
    ],
    "mug": [
        {"kind": "contact", "a": "handle", "b": "body"},
        {"kind": "contact", "a": "coffee", "b": "body"},
        {"kind": "inside", "a": "coffee", "b": "body"},
        {"kind": "no_overlap"},
    ],
    "propeller_plane": [
        {"kind": "joint", "name": "propeller", "type": "continuous"},
        {"kind": "contact", "a": "propeller", "b": "airframe"},
        {"kind": "contact", "a": "wheel_*", "b": "airframe"},
        {"kind": "symmetric", "part": "wheel_*", "plane": "y"},
        {"kind": "no_overlap"},
    ],
    "teapot": [
        {"kind": "supported_by", "a": "lid", "b": "body"},
        {"kind": "aligned", "a": "lid", "b": "body", "axes": ["y"]},
        {"kind": "no_overlap"},
    ],
    "fruit_bowl": [
        {"kind": "supported_by", "a": "bowl", "b": "foot"},
        {"kind": "contact", "a": "orange_*", "b": "bowl"},
        {"kind": "count", "part": "orange_*", "n": 2},
        {"kind": "no_overlap"},
    ],
}


@pytest.fixture(scope="module")
def scenes():
    from adsl.evaluate import evaluate

    out = {}
    for name in PROMISES:
        namespace: dict = {}
        exec(docs.example_source(name), namespace)
        out[name] = evaluate(namespace["scene"])
    return out


def test_the_examples_are_bundled_and_use_the_profile_vocabulary():
    names = set(docs.example_names())
    assert set(PROMISES) <= names
    text = "\n".join(docs.example_source(n) for n in PROMISES)
    for word in (
        "revolve(",
        "wall=",
        "spline_points(",
        "sweep(",
        "loft(",
        "extrude(",
        "scale_top=",
        "hull(",
        "drop_onto(",
        "Torus(",
        "Tube(",
        "Capsule(",
    ):
        assert word in text, word


@pytest.mark.parametrize("name", sorted(PROMISES))
def test_example_keeps_its_promises(scenes, name):
    from adsl.checks import check_constraints

    report = check_constraints(scenes[name], PROMISES[name], defaults=True)
    failed = [f"{v.id or v.kind}: {v.message}" for v in report.verdicts if not v.passed and v.severity == "error"]
    assert not failed, failed


@pytest.mark.parametrize(
    "name, part",
    [("vase", "body"), ("wine_glass", "bowl"), ("mug", "body"), ("floor_lamp", "shade"), ("fruit_bowl", "bowl")],
)
def test_vessels_are_hollow_closed_solids(scenes, name, part):
    p = scenes[name].part(part)
    mesh = trimesh.Trimesh(p.vertices, p.faces)
    assert mesh.is_watertight and mesh.volume > 0
    lo, hi = p.bounds
    # a shell holds far less than its box: the wall is thin
    assert mesh.volume < 0.25 * float((hi - lo).prod())
