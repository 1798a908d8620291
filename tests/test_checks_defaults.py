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
                                   "default:overlap", "default:grounded", "default:near_floor"}  # fmt: skip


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
    assert contact.message == "leg is 0.0500 below top (gap; tol 0.0014)."
    assert (
        contact.hint.endswith("scene.move_part('leg', (0.0, 0.0, 0.05))")
        and contact.fix == "scene.move_part('leg', (0.0, 0.0, 0.05))"
    )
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
    assert deep.fix == "scene.move_part('deep', (0.0, 0.0, 0.099999))" and deep.hint.endswith(deep.fix)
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


def test_defaults_sweep_each_joint_and_fail_when_it_runs_deep_into_the_body():
    # The rest pose is clean; only opening the lid shows the wrong axis. The lid
    # swings almost wholly into the base: far beyond 10% of it, so an error.
    report = default_checks(_jointed())
    v = _by_id(report)["default:clearance:lid"]
    assert not v.passed and v.severity == "error" and v.kind == "joint_clearance"
    assert v.parts == ["lid", "base"] and "axis='-x'" in v.hint
    assert "% of the smaller part)" in v.message
    assert not report.passed


def test_a_sweep_that_only_grazes_the_body_is_a_warning():
    # The laptop lid opened past its stop dips its back edge 1% into the base.
    laptop = Asset("Laptop")
    laptop.attach_part("base", Cube((0.3, 0.2, 0.02), center=(0, 0, 0.01)))
    laptop.attach_part("lid", Cube((0.3, 0.2, 0.01), center=(0, -0.1, 0.025)))
    laptop.revolute("lid", axis="-x", origin=(0, 0, 0.02), limit=(0.0, 2.18), initial=1.83)
    report = default_checks(laptop)
    v = _by_id(report)["default:clearance:lid"]
    assert not v.passed and v.severity == "warning" and "1% of the smaller part" in v.message
    assert report.passed


def test_defaults_pass_a_joint_that_moves_freely():
    # The same hinge, opened the right way round.
    v = _by_id(default_checks(_jointed(axis=(-1, 0, 0))))["default:clearance:lid"]
    assert v.passed and "without hitting anything new (5 poses)" in v.message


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
    assert report.summary.startswith("5/7 checks passed; 2 errors:")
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


def _connected(asset, ground=True):
    return check_constraints(asset, [{"kind": "connected", "ground": ground}], defaults=False).verdicts[0]


def test_a_book_above_its_shelf_is_dropped_onto_it_not_pushed_to_the_wall():
    case = Asset("Bookcase")
    case.attach_part("side_left", Cube((0.02, 0.3, 1.0), center=(-0.41, 0, 0.5)))
    case.attach_part("side_right", Cube((0.02, 0.3, 1.0), center=(0.41, 0, 0.5)))
    case.attach_part("shelf", Cube((0.8, 0.3, 0.02), center=(0, 0, 0.3)))
    case.attach_part("book", Cube((0.03, 0.2, 0.2), center=(-0.375, 0, 0.446)))  # 0.036 up, 0.010 off the wall
    v = _connected(case)
    assert not v.passed
    # the wall is nearer, but the book hangs over the shelf: rest it there (exactly 0.036 down)
    assert v.hint == (
        "book floats 0.0360 above shelf (the nearest part, side_left, is 0.0100 away at its side): "
        "rest it on shelf's surface (in a program, drop_onto(book, shelf, axis='-z')): "
        "scene.move_part('book', (0.0, 0.0, -0.036))"
    )


def test_a_floating_part_is_sent_to_its_nearest_neighbour_and_to_the_floor_only_when_nearer():
    s = Asset("S")
    s.attach_part("b", Cube(0.4, center=(0, 0, 0.2)))
    s.attach_part("c", Cube(0.2, center=(0.35, 0, 0.5)))  # 0.4 above the floor, 0.05 beside b
    v = _connected(s)
    assert v.hint == (
        "c is 0.0500 from b, the nearest part of the main piece: move it against b: "
        "scene.move_part('c', (-0.05, 0.0, 0.0))"
    )
    low = Asset("S")
    low.attach_part("b", Cube(0.4, center=(0, 0, 0.2)))
    low.attach_part("c", Cube(0.2, center=(0.6, 0, 0.13)))  # 0.03 above the floor, 0.3 from b
    assert _connected(low).hint.startswith("c is nearest the floor (0.0300 above it; the nearest part, b, is")
    # without the floor in the contact graph, only the neighbour can hold it
    assert "floor" not in _connected(low, ground=False).hint


def test_a_short_leg_under_its_top_is_still_sent_to_the_top():
    t = Asset("Table")
    t.attach_part("top", Cube((1, 0.6, 0.05), center=(0, 0, 0.725)))
    t.attach_part("leg", Cube((0.05, 0.05, 0.6), center=(0, 0, 0.35)))  # 0.05 short of both
    v = _connected(t)
    assert "floor" not in v.hint and v.hint.endswith("scene.move_part('leg', (0.0, 0.0, 0.05))")


def test_connected_says_when_only_the_floor_joins_the_parts():
    s = Asset("S")
    s.attach_part("a", Cube(0.4, center=(0, 0, 0.2)))
    s.attach_part("b", Cube(0.4, center=(1, 0, 0.2)))
    assert _connected(s).message == "all parts connect, through contact or the floor."
    s.attach_part("c", Cube((1.4, 0.4, 0.1), center=(0.5, 0, 0.45)))  # a bridge across both
    assert _connected(s).message == "every part touches the rest (one connected piece)."


def _wall_cabinet():
    w = Asset("WallCabinet")
    for name, x in (("side_left", -0.391), ("side_right", 0.391)):
        w.attach_part(name, Cube((0.018, 0.3, 0.7), center=(x, 0, 1.5)))
    w.attach_part("top", Cube((0.764, 0.3, 0.018), center=(0, 0, 1.841)))
    w.attach_part("bottom", Cube((0.764, 0.3, 0.018), center=(0, 0, 1.159)))
    return w


@pytest.mark.parametrize("selector", [".", "WallCabinet", "wallcabinet", "./"])
def test_the_root_label_or_a_dot_is_the_whole_asset(selector):
    report = check_constraints(_wall_cabinet(), [
        {"kind": "size", "part": selector, "axis": "x", "min": 0.79, "max": 0.81},
        {"kind": "count", "part": selector, "n": 1},
    ], defaults=False)  # fmt: skip
    assert report.passed, report.summary
    assert report.verdicts[0].parts == ["WallCabinet"]


def test_a_size_over_many_parts_points_at_the_whole_asset_not_a_40x_rescale():
    (v,) = check_constraints(_wall_cabinet(), [{"kind": "size", "part": "**", "axis": "x", "min": 0.79}],
                             defaults=False).verdicts  # fmt: skip
    assert not v.passed and "(4 of the 4 matched parts are out of range; tol " in v.message
    assert "scale_shape" not in v.hint
    assert v.hint == ("'**' matched 4 parts, each measured on its own; together they span 0.8000 along x, in "
                      "range. To check the asset as one node, write part '.' (or 'WallCabinet').")  # fmt: skip
    (v,) = check_constraints(_wall_cabinet(), [{"kind": "size", "part": "**", "axis": "x", "min": 0.9}],
                             defaults=False).verdicts  # fmt: skip
    assert "scale_shape" not in v.hint and "would need 50 times its size" in v.hint and "part '.'" in v.hint
    # one part a little short still gets its exact rescale
    (v,) = check_constraints(_wall_cabinet(), [{"kind": "size", "part": "top", "axis": "x", "min": 0.79}],
                             defaults=False).verdicts  # fmt: skip
    assert v.hint.startswith("Resize it in place to 0.7900 (x1.034 along x, its bottom kept)")
    assert v.fix.startswith("scene.resize_part('top', (1.034031, 1.0, 1.0)")


def test_an_empty_selector_names_the_whole_asset_spelling():
    (v,) = check_constraints(_wall_cabinet(), [{"kind": "size", "part": "", "axis": "x", "min": 1}],
                             defaults=False).verdicts  # fmt: skip
    assert v.kind == "invalid" and "(write '.' for the whole asset, '**' for every part)" in v.message
