"""Constraint validation, the JSON schema for the Planner, verdict and report shapes."""

from __future__ import annotations

import json

import jsonschema
import pytest
import trimesh
from pydantic import TypeAdapter

from adsl.checks import (
    KINDS,
    Constraint,
    ConstraintAdapter,
    Report,
    Verdict,
    check_constraints,
    constraint_schema,
    default_checks,
    parse_constraint,
)
from adsl.scene import Scene

CONTRACT_KINDS = {
    "exists", "count", "contact", "supported_by", "above", "below", "left_of", "right_of",
    "in_front_of", "behind", "aligned", "inside", "no_overlap", "connected", "grounded", "stable",
    "symmetric", "size", "evenly_spaced", "joint", "joint_motion", "joint_clearance", "attached",
}  # fmt: skip

# One valid example per kind (the shapes CONSTRAINTS.md documents).
EXAMPLES = [
    {"kind": "exists", "part": "top"},
    {"kind": "count", "part": "leg_*", "n": 4},
    {"kind": "count", "part": "leg_*", "min": 3, "max": 5},
    {"kind": "contact", "a": "leg_*", "b": "top", "id": "legs", "tol": 0.001},
    {"kind": "supported_by", "a": "top", "b": "leg_*", "axis": "z"},
    {"kind": "above", "a": "top", "b": "leg_0", "gap_min": 0, "gap_max": 0.1},
    {"kind": "below", "a": "leg_0", "b": "top"},
    {"kind": "left_of", "a": "leg_0", "b": "leg_1"},
    {"kind": "right_of", "a": "leg_1", "b": "leg_0"},
    {"kind": "in_front_of", "a": "leg_0", "b": "leg_2"},
    {"kind": "behind", "a": "leg_2", "b": "leg_0"},
    {"kind": "aligned", "a": "leg_0", "b": "top", "axes": ["x"], "anchor": "left"},
    {"kind": "inside", "a": "leg_0", "b": "**"},
    {"kind": "no_overlap", "a": "**", "b": "**", "max_volume": 0.0},
    {"kind": "connected"},
    {"kind": "grounded", "z": 0},
    {"kind": "stable", "part": "**"},
    {"kind": "symmetric", "part": "**", "plane": "x", "about": 0.0},
    {"kind": "size", "part": "top", "axis": "x", "min": 0.5},
    {"kind": "evenly_spaced", "part": "leg_*", "axis": "x"},
    {"kind": "joint", "name": "lid", "type": "revolute", "axis": "-x"},
    {"kind": "joint", "name": "lid", "axis": [0, 0, 1]},
    {"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z", "at": 1.2},
    {"kind": "joint_clearance", "name": "lid", "samples": 4},
    {"kind": "attached", "name": "lid"},
]


def _box_scene():
    top = trimesh.creation.box((1, 1, 0.1))
    top.apply_translation((0, 0, 0.75))
    leg = trimesh.creation.box((0.1, 0.1, 0.7))
    leg.apply_translation((0, 0, 0.35))
    return Scene.from_meshes({"top": top, "leg_0": leg}, label="Table")


def test_every_contract_kind_is_supported():
    assert CONTRACT_KINDS <= set(KINDS)


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: e["kind"])
def test_valid_examples_parse_and_roundtrip(example):
    model = parse_constraint(example)
    assert model.kind == example["kind"]
    again = parse_constraint(model.model_dump(exclude_none=True))
    assert again == model
    assert parse_constraint(json.dumps(example)) == model


@pytest.mark.slow
def test_constraint_schema_is_valid_json_schema_covering_every_kind():
    schema = constraint_schema()
    json.dumps(schema)  # plain JSON
    jsonschema.Draft202012Validator.check_schema(schema)
    tags = set(schema["discriminator"]["mapping"])
    assert tags == set(KINDS)
    validator = jsonschema.Draft202012Validator(schema)
    for example in EXAMPLES:
        validator.validate(example)
    with pytest.raises(jsonschema.ValidationError):
        validator.validate({"kind": "contact", "a": "x"})


def test_constraint_type_works_in_pydantic_models():
    items = TypeAdapter(list[Constraint]).validate_python(EXAMPLES[:3])
    assert [c.kind for c in items] == ["exists", "count", "count"]
    assert ConstraintAdapter.validate_python(EXAMPLES[3]).id == "legs"


@pytest.mark.parametrize(
    "bad, words",
    [
        ({"kind": "contakt", "a": "x", "b": "y"}, ["'contakt'", "did you mean 'contact'"]),
        ({"a": "x", "b": "y"}, ["missing field 'kind'"]),
        ({"kind": "contact", "a": "x"}, ["b: Field required"]),
        ({"kind": "contact", "a": "x", "b": "y", "parts": ["x"]}, ["parts: unknown field"]),
        ({"kind": "count", "part": "x"}, ["needs 'n' or 'min'/'max'"]),
        ({"kind": "count", "part": "x", "n": 2, "min": 1}, ["either 'n' or 'min'/'max'"]),
        ({"kind": "size", "part": "x", "axis": "w", "min": 1}, ["axis", "'w'"]),
        ({"kind": "size", "part": "x", "axis": "x"}, ["needs 'min' and/or 'max'"]),
        ({"kind": "above", "a": "x", "b": "y", "gap_min": 2, "gap_max": 1}, ["gap_min (2.0) is greater"]),
        ({"kind": "aligned", "a": "x", "b": "y", "axes": ["x"], "anchor": "up"}, ["unknown token 'up'"]),
        ({"kind": "aligned", "a": "x", "b": "y", "axes": []}, ["axes"]),
        ({"kind": "contact", "a": "", "b": "y"}, ["a:"]),
        ({"kind": "contact", "a": "x", "b": "y", "tol": -1}, ["tol"]),
        ({"kind": "joint", "name": "j", "axis": [0, 0, 0]}, ["non-zero"]),
        ({"kind": "joint_motion", "name": "j", "part": "p", "direction": "up"}, ["direction"]),
        ({"kind": "joint_clearance", "name": "j", "samples": 1}, ["samples"]),
    ],
)
def test_malformed_constraints_name_the_field(bad, words):
    with pytest.raises(ValueError) as exc:
        parse_constraint(bad)
    for w in words:
        assert w in str(exc.value)


def test_invalid_constraint_becomes_a_failed_verdict_and_others_still_run():
    report = check_constraints(
        _box_scene(),
        [{"kind": "contact", "a": "leg_0", "id": "broken"}, {"kind": "contact", "a": "leg_0", "b": "top"}],
        defaults=False,
    )
    bad, good = report.verdicts
    assert bad.kind == "invalid" and not bad.passed and bad.id == "broken"
    assert "b: Field required" in bad.message and bad.hint
    assert good.passed
    assert not report.passed


def test_axis_spellings_are_normalised():
    assert parse_constraint({"kind": "supported_by", "a": "x", "b": "y", "axis": "Z"}).axis == "+z"
    assert parse_constraint({"kind": "size", "part": "x", "axis": "-y", "max": 1}).axis == "y"


def test_constraints_accept_json_text_and_a_single_object():
    scene = _box_scene()
    one = check_constraints(scene, {"kind": "exists", "part": "top"}, defaults=False)
    text = check_constraints(scene, '[{"kind": "exists", "part": "top"}]', defaults=False)
    assert one.passed and text.passed and len(one.verdicts) == len(text.verdicts) == 1
    with pytest.raises(ValueError, match="not valid JSON"):
        check_constraints(scene, "[{", defaults=False)
    with pytest.raises(ValueError, match="list of constraint objects"):
        check_constraints(scene, 5, defaults=False)


def test_report_shape_and_severity():
    scene = _box_scene()
    report = check_constraints(scene, [{"kind": "exists", "part": "nope", "severity": "warning"}])
    assert report.passed  # only a warning failed
    v = report.verdicts[-1]
    assert v.severity == "warning" and not v.passed
    data = json.loads(report.model_dump_json())
    assert set(data) == {"passed", "verdicts", "summary"}
    fields = {"id", "kind", "passed", "measured", "expected", "parts", "message", "hint", "severity"}
    assert set(data["verdicts"][0]) >= fields
    assert "warning" in report.summary
    assert Report.model_validate(data) == report


def test_default_checks_have_severities():
    report = default_checks(_box_scene())
    assert report.passed
    assert {v.severity for v in report.verdicts} == {"error", "warning"}
    assert all(isinstance(v, Verdict) and v.id.startswith("default:") for v in report.verdicts)


def test_non_scene_input_is_a_clear_error():
    with pytest.raises(TypeError, match="an Asset or a Scene"):
        check_constraints(42, [])
