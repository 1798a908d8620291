"""Default checks and the wording agents act on: measured values, parts, hints."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from adsl.checks import check_constraints, default_checks
from adsl.core import Asset, Cube, Cylinder
from adsl.evaluate import evaluate
from adsl.scene import JointSpec, Link, Part, Scene


def _box(path, center, extents, link="base"):
    m = trimesh.creation.box(extents=extents)
    m.apply_translation(center)
    return Part(path, link, m.vertices, m.faces)


def _by_id(report):
    return {v.id: v for v in report.verdicts}


def test_clean_asset_passes_every_default():
    t = Asset("Table")
    t.attach_part("top", Cube((1, 0.6, 0.05), center=(0, 0, 0.725)))
    for i, x in enumerate((-0.45, 0.45)):
        t.attach_part(f"leg_{i}", Cube((0.05, 0.6, 0.7), center=(x, 0, 0.35)))
    report = default_checks(t)
    assert report.passed and all(v.passed for v in report.verdicts), report.summary
    assert set(_by_id(report)) == {"default:not_empty", "default:degenerate", "default:connected",
                                   "default:overlap", "default:grounded"}  # fmt: skip


def test_floating_part_is_named_with_the_gap_and_an_operator_hint():
    t = Asset("Table")
    t.attach_part("top", Cube((1, 0.6, 0.05), center=(0, 0, 0.725)))
    t.attach_part("leg", Cube((0.05, 0.05, 0.6), center=(0, 0, 0.35)))  # 0.05 short on both ends
    report = check_constraints(t, [{"kind": "contact", "a": "table/leg", "b": "table/top", "id": "c"}])
    floating = _by_id(report)["default:connected"]
    assert not floating.passed and floating.parts == ["leg"]
    assert floating.measured == 2 and "[leg]" in floating.message
    contact = _by_id(report)["c"]
    assert contact.measured == pytest.approx(0.05)
    assert contact.message == "leg is 0.050 below top (gap)."
    assert "place_on_axis(leg, top, axis='-z')" in contact.hint
    assert "align_anchors(leg, top, anchor='top', target_anchor='bottom')" in contact.hint
    assert not report.passed


def test_deep_overlap_is_an_error_and_shallow_a_warning():
    scene = Scene("S", (
        _box("slab", (0, 0, 0.05), (2, 2, 0.1)),
        _box("deep", (0, 0, 0.1), (0.2, 0.2, 0.2)),       # half inside the slab
        _box("shallow", (0.8, 0.8, 0.19), (0.2, 0.2, 0.2)),  # 0.01 of 0.2 inside
    ))  # fmt: skip
    report = default_checks(scene)
    ids = _by_id(report)
    deep = ids["default:overlap:deep|slab"]
    assert not deep.passed and deep.severity == "error"
    assert deep.parts == ["deep", "slab"] and deep.measured == pytest.approx(0.004)
    assert "50% of the smaller part" in deep.message
    assert "place_on_axis(deep, slab, axis='+z')" in deep.hint
    shallow = ids["default:overlap:shallow"]
    assert not shallow.passed and shallow.severity == "warning"
    assert "shallow / slab" in shallow.message or "slab / shallow" in shallow.message
    assert not report.passed


def test_lifted_asset_only_warns():
    scene = Scene("S", (_box("crate", (0, 0, 0.6), (1, 1, 1)),))
    report = default_checks(scene)
    v = _by_id(report)["default:grounded"]
    assert not v.passed and v.severity == "warning" and v.measured == pytest.approx(0.1)
    assert "place_on_axis(asset, 0.0, axis='+z')" in v.hint
    assert report.passed  # a warning never fails the report


def test_degenerate_parts_are_listed_by_path():
    flat = trimesh.creation.box((1, 1, 1))
    flat.vertices[:, 2] = 0.0
    nan = trimesh.creation.box((1, 1, 1))
    nan.vertices[0, 0] = np.nan
    cube = trimesh.creation.box((1, 1, 1))
    cube.apply_translation((3, 0, 0.5))
    scene = Scene("S", (
        _box("ok", (0, 0, 0.5), (1, 1, 1)),
        Part("flat", "base", flat.vertices, flat.faces),
        Part("nan", "base", nan.vertices, nan.faces),
        Part("open", "base", cube.vertices, cube.faces[2:]),  # two triangles missing
    ))  # fmt: skip
    v = _by_id(default_checks(scene))["default:degenerate"]
    assert not v.passed and v.parts == ["flat", "nan", "open"]
    assert "flat (zero volume" in v.message and "nan (non-finite vertices)" in v.message
    assert "open (not a closed surface" in v.message


def test_a_boolean_that_removed_everything_is_a_degenerate_part():
    from adsl.core import boolean_difference, boolean_intersection

    a = Asset("Shelf")
    a.attach_part("board", Cube((1, 0.3, 0.02), center=(0, 0, 0.01)))
    a.attach_part("ghost", boolean_difference(Cube(0.2, center=(0, 0, 0.12)), Cube(0.5, center=(0, 0, 0.12))))
    scene = evaluate(a)
    assert scene.paths == ["board"] and scene.emptied == ("ghost",)
    assert Scene.from_bytes(scene.to_bytes()).emptied == ("ghost",)
    report = default_checks(scene)
    v = _by_id(report)["default:degenerate"]
    assert not report.passed and not v.passed and v.parts == ["ghost"]
    assert "ghost (an empty boolean result: it removed everything)" in v.message
    alone = Asset("Nothing")
    alone.attach_part("ghost", boolean_intersection(Cube(0.2), Cube(0.2, center=(5, 0, 0))))
    v = default_checks(alone).verdicts[0]
    assert v.id == "default:not_empty" and "(ghost: boolean results that removed everything)" in v.message


def test_empty_asset():
    report = default_checks(Asset("Nothing"))
    assert not report.passed
    assert [v.id for v in report.verdicts] == ["default:not_empty"]


def _jointed(axis=(1, 0, 0), limit=(0.0, 1.0), initial=0.0, joint_type="revolute", lid_z=0.55):
    origin = np.eye(4)
    origin[:3, 3] = (0, 0.5, 0.5)
    return Scene(
        "Box",
        (_box("base", (0, 0, 0.25), (1, 1, 0.5)), _box("lid", (0, 0, lid_z), (1, 1, 0.1), link="lid")),
        links=(Link("base", ""), Link("lid", "lid", "lid")),
        joints=(JointSpec("lid", joint_type, "base", "lid", origin, axis, limit, initial),),
    )


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"axis": (0, 0, 0)}, "axis (0.0, 0.0, 0.0) is zero"),
        ({"limit": (1.0, -1.0)}, "limit lower 1 > upper -1"),
        ({"limit": (0.0, 1.0), "initial": 2.0}, "initial 2 is outside limit (0, 1)"),
        ({"joint_type": "prismatic", "limit": None, "axis": (0, 0, 1)}, "needs a limit"),
    ],
)
def test_malformed_joints(kwargs, words):
    v = _by_id(default_checks(_jointed(**kwargs)))["default:joint:lid"]
    assert not v.passed and words in v.message and "axis='+x'" in v.hint


def test_detached_joint_child():
    report = default_checks(_jointed(lid_z=0.6))
    v = _by_id(report)["default:attached:lid"]
    assert not v.passed and v.measured == pytest.approx(0.05)
    assert v.parts == ["lid", "base"] and "joint origin" in v.hint


def test_revolute_into_the_body_gets_axis_advice():
    # About +x at the back top edge, positive angles swing the lid into the base.
    report = check_constraints(_jointed(), [
        {"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z", "id": "m"},
        {"kind": "joint_clearance", "name": "lid", "id": "c"},
    ], defaults=False)  # fmt: skip
    motion, clearance = _by_id(report)["m"], _by_id(report)["c"]
    assert not motion.passed and motion.measured < 0
    assert "axis='-x'" in motion.hint and "limit=(-1, 0)" in motion.hint
    assert not clearance.passed and clearance.parts == ["lid", "base"]
    assert "axis='-x'" in clearance.hint


def test_defaults_sweep_each_joint_and_warn_when_it_runs_into_the_body():
    # The rest pose is clean; only opening the lid shows the wrong axis.
    report = default_checks(_jointed())
    v = _by_id(report)["default:clearance:lid"]
    assert not v.passed and v.severity == "warning" and v.kind == "joint_clearance"
    assert v.parts == ["lid", "base"] and "axis='-x'" in v.hint
    assert report.passed and "1 warning" in report.summary  # a warning never fails the report


def test_defaults_pass_a_joint_that_moves_freely():
    # The same hinge, opened the right way round.
    v = _by_id(default_checks(_jointed(axis=(-1, 0, 0))))["default:clearance:lid"]
    assert v.passed and "without hitting anything (5 poses)" in v.message


def test_clearance_without_a_free_direction_suggests_the_origin():
    # A lid hinged in the middle of the base collides whichever way it turns.
    origin = np.eye(4)
    origin[:3, 3] = (0, 0, 0.5)
    scene = Scene(
        "Box",
        (_box("base", (0, 0, 0.25), (1, 1, 0.5)), _box("lid", (0, 0, 0.55), (1, 1, 0.1), link="lid")),
        links=(Link("base", ""), Link("lid", "lid", "lid")),
        joints=(JointSpec("lid", "revolute", "base", "lid", origin, (1, 0, 0), (0.0, 1.0)),),
    )
    v = check_constraints(scene, [{"kind": "joint_clearance", "name": "lid"}], defaults=False).verdicts[0]
    assert not v.passed and "both directions" in v.hint


def test_nested_joint_found_by_last_segment():
    c = Asset("Cabinet")
    c.attach_part("bottom", Cube((0.5, 0.5, 0.02), center=(0, 0, 0.01)))
    c.attach_part("drawer", Cube((0.4, 0.4, 0.1), center=(0, 0, 0.07)))
    c.prismatic("drawer", axis="-y", limit=(0, 0.3))
    room = Asset("Room")
    room.attach_part("cabinet", c)
    report = check_constraints(room, [
        {"kind": "joint_motion", "name": "drawer", "part": "**/drawer", "direction": "-y"},
        {"kind": "joint", "name": "cabinet/drawer", "type": "prismatic", "axis": "-y"},
    ], defaults=False)  # fmt: skip
    assert report.passed, report.summary


def test_summary_names_errors():
    scene = Scene("S", (_box("a", (0, 0, 0.5), (1, 1, 1)), _box("b", (3, 0, 3), (1, 1, 1))))
    report = check_constraints(scene, [{"kind": "count", "part": "*", "n": 3}])
    assert not report.passed
    assert report.summary.startswith("4/6 checks passed; 2 errors:")
    assert "* matches 2 parts" in report.summary
    assert [v.severity for v in report.failures][:2] == ["error", "error"]


def test_cylinder_legs_touch_a_top_within_deviation():
    t = Asset("Stool")
    t.attach_part("top", Cylinder(0.2, height=0.03, center=(0, 0, 0.465)))
    t.attach_part("leg", Cylinder(0.02, height=0.45, center=(0.1, 0.1, 0.225)))
    report = check_constraints(t, [{"kind": "supported_by", "a": "top", "b": "leg"}])
    assert report.passed, report.summary


def test_many_deep_overlaps_are_capped():
    parts = [_box("slab", (0, 0, 0.05), (30, 1, 0.1))]
    parts += [_box(f"peg_{i}", (i - 14.5, 0, 0.1), (0.2, 0.2, 0.2)) for i in range(30)]
    report = default_checks(Scene("S", tuple(parts)))
    deep = [v for v in report.verdicts if v.id.startswith("default:overlap:") and v.id != "default:overlap:more"]
    more = _by_id(report)["default:overlap:more"]
    assert len(deep) == 20 and more.measured == 10 and not more.passed
    assert len(more.parts) == 11  # ten pegs and the slab


def test_no_overlap_catches_small_parts_in_a_large_scene():
    scene = Scene("S", (_box("slab", (0, 0, 0.05), (30, 1, 0.1)), _box("peg", (0, 0, 0.1), (0.2, 0.2, 0.2))))
    (v,) = check_constraints(scene, [{"kind": "no_overlap"}], defaults=False).verdicts
    assert not v.passed and v.measured == pytest.approx(0.004)
    (v,) = check_constraints(scene, [{"kind": "no_overlap", "max_volume": 0.01}], defaults=False).verdicts
    assert v.passed
