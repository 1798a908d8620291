"""Joint checks reviewers tripped over: parts that come off at the end of their
range, reversed axes that are the same line, overlaps across a joint."""

from __future__ import annotations

import math

import pytest

from adsl.checks import check_constraints, default_checks, parse_constraint
from adsl.core import Asset, Cube, Cylinder


def _by_id(report):
    return {v.id: v for v in report.verdicts}


def gas_lift(piston_height=0.1, limit=(0.0, 0.12)):
    """An office chair's lift: the piston starts 5 cm inside the column (with the default height)."""
    chair = Asset("Chair")
    chair.attach_part("column", Cylinder(0.03, height=0.4, center=(0, 0, 0.2)))
    lift = Asset("lift")
    lift.attach_part("piston", Cylinder(0.02, height=piston_height, center=(0, 0, 0.45 - piston_height / 2)))
    lift.attach_part("seat", Cube((0.45, 0.45, 0.05), center=(0, 0, 0.475)))
    chair.attach_part("lift", lift)
    chair.prismatic("lift", axis="+z", limit=limit)
    return chair


def test_a_part_that_comes_off_at_the_end_of_its_range_is_flagged():
    report = default_checks(gas_lift())
    ids = _by_id(report)
    assert ids["default:attached:lift"].passed  # at rest it does touch
    v = ids["default:detaches:lift"]
    assert not v.passed and v.severity == "warning" and v.kind == "attached"
    assert v.message == "joint 'lift' at 0.12: lift/piston no longer touches column (gap 0.0700; tol 0.0008)."
    assert v.measured == pytest.approx(0.07)
    assert v.parts == ["lift/piston", "column"]
    # the largest upper limit that keeps it attached, measured at that pose: 0.05 within tol
    assert "Lengthen the overlap between piston and column" in v.hint
    upper = float(v.fix.rsplit("limit = (0, ", 1)[1].rstrip(")"))  # the exact edit, also quoted in the hint
    contact_tol = float(v.expected.split("<= ", 1)[1].split()[0])  # tol plus both parts' tessellation error
    assert 0.05 <= upper <= 0.05 + contact_tol


def test_a_small_gap_in_motion_is_hinge_play_not_a_part_coming_off():
    # A wardrobe-sized door hinged 2 mm proud of the body: open, it stands 2 mm off.
    c = Asset("Wardrobe")
    c.attach_part("body", Cube((1.0, 0.6, 2.0), center=(0, 0, 1.0)))
    c.attach_part("door", Cube((1.0, 0.02, 2.0), center=(0, -0.312, 1.0)))
    c.revolute("door", axis="-z", origin=(0.5, -0.302, 1.0), limit=(0.0, math.radians(90)))
    v = _by_id(default_checks(c))["default:detaches:door"]
    assert v.passed, v.message


def report_tol(asset) -> float:
    from adsl.checks.geometry import geometry_of
    from adsl.evaluate import as_scene

    return geometry_of(as_scene(asset)).tol


def test_a_part_that_stays_attached_passes_at_both_limits():
    v = _by_id(default_checks(gas_lift(piston_height=0.3)))["default:detaches:lift"]  # 25 cm inside
    assert v.passed
    assert v.message == "joint 'lift': lift/piston touches column at rest and at both ends of its limit (0, 0.12)."


def test_attached_constraint_can_demand_the_limits_or_the_whole_range():
    checks = [{"kind": "attached", "name": "lift", "id": at, "at": at} for at in ("rest", "limits", "range")]
    ids = _by_id(check_constraints(gas_lift(), checks, defaults=False))
    assert ids["rest"].passed and ids["rest"].message.endswith("touches column at rest.")
    assert not ids["limits"].passed and ids["limits"].severity == "error"
    assert not ids["range"].passed
    # the range samples find every detached pose, the nearest first listed after the worst
    assert ids["range"].message.startswith("joint 'lift' at 0.12: lift/piston no longer touches column")
    assert "also detached at 0.06, 0.075, 0.09, 0.105" in ids["range"].message
    assert parse_constraint({"kind": "attached", "name": "lift"}).at == "rest"
    with pytest.raises(ValueError, match="at: Input should be 'rest', 'limits' or 'range'"):
        parse_constraint({"kind": "attached", "name": "lift", "at": "ends"})


def wheel(offset=0.0):
    """A wheel on a continuous axle; with ``offset`` its joint axis runs above the axle."""
    cart = Asset("Cart")
    cart.attach_part("axle", Cylinder(0.01, height=0.3, axis="x", center=(0, 0, 0.2)))
    w = Asset("wheel")
    w.attach_part("disc", Cylinder(0.2, height=0.03, axis="x", center=(0.16, 0, 0.2)))
    cart.attach_part("wheel", w)
    cart.revolute("wheel", axis="+x", origin=(0.16, 0, 0.2 + offset), limit=None)
    return cart


def test_a_continuous_joint_is_turned_a_few_times():
    ok = _by_id(default_checks(wheel()))["default:detaches:wheel"]
    assert ok.passed and "a quarter, half and three-quarter turn" in ok.message
    # hinged 0.25 above the axle, the wheel swings off it
    bad = check_constraints(wheel(offset=0.25), [{"kind": "attached", "name": "wheel", "at": "limits"}],
                            defaults=False).verdicts[0]  # fmt: skip
    assert not bad.passed and "no longer touches axle" in bad.message
    assert bad.hint.startswith("disc swings away from axle as the joint turns, so the joint axis misses")


def door(axis="-z"):
    c = Asset("Cupboard")
    c.attach_part("body", Cube((0.5, 0.4, 0.8), center=(0, 0, 0.4)))
    c.attach_part("left_door", Cube((0.5, 0.02, 0.8), center=(0, -0.21, 0.4)))
    c.revolute("left_door", axis=axis, origin=(0.25, -0.2, 0.4), limit=(0.0, math.radians(100)))
    return c


def test_a_door_hinged_on_its_front_corner_is_told_to_move_the_hinge_line():
    # The hinge line 2 cm in front of the door: opened, it stands 27 mm off the body.
    c = Asset("Cupboard")
    c.attach_part("body", Cube((0.5, 0.4, 0.8), center=(0, 0, 0.4)))
    c.attach_part("left_door", Cube((0.5, 0.02, 0.8), center=(0, -0.21, 0.4)))
    c.revolute("left_door", axis="-z", origin=(0.25, -0.24, 0.4), limit=(0.0, math.radians(100)))
    v = _by_id(default_checks(c))["default:detaches:left_door"]
    assert not v.passed and v.severity == "warning" and "left_door no longer touches body (gap" in v.message
    assert v.hint.startswith("Put the hinge line on the edge where left_door meets body at rest")
    assert _by_id(default_checks(door()))["default:detaches:left_door"].passed  # hinged on that edge


def test_an_unsigned_axis_is_a_line_and_passes_either_sense():
    v = check_constraints(door("-z"), [{"kind": "joint", "name": "left_door", "axis": "z"}], defaults=False).verdicts[0]
    assert v.passed and v.measured == pytest.approx(0.0)
    assert v.message == "joint 'left_door' (revolute, axis -z: the z line in its negative sense) as expected."
    off = check_constraints(door("-z"), [{"kind": "joint", "name": "left_door", "axis": "x"}], defaults=False)
    assert not off.verdicts[0].passed and "expected the x line (either sense) (90.0 deg off)" in off.verdicts[0].message


def test_a_signed_axis_stays_strict_and_a_reversal_says_check_the_motion_first():
    (v,) = check_constraints(
        door("-z"), [{"kind": "joint", "name": "left_door", "axis": "+z"}], defaults=False
    ).verdicts
    assert not v.passed and v.measured == pytest.approx(180.0)
    assert "-z is the same line as +z with the opposite sense" in v.hint
    assert "Confirm the opening direction with a joint_motion check before changing anything" in v.hint
    assert parse_constraint({"kind": "joint", "name": "d", "axis": " Z "}).axis == "z"
    assert parse_constraint({"kind": "joint", "name": "d", "axis": "+Z"}).axis == "+z"


def test_overlap_across_a_joint_never_suggests_a_union():
    (v,) = [v for v in default_checks(gas_lift()).verdicts if v.id == "default:overlap:column|lift/piston"]
    assert not v.passed and "union them" not in v.hint
    assert "different links (joint 'lift' moves one against the other)" in v.hint
    assert "piston runs inside column along the joint axis" in v.hint
    assert "column = boolean_difference(column, <a copy of piston>)" in v.hint


def test_overlap_across_a_joint_not_along_its_axis_suggests_moving_a_part():
    c = door("-z")
    c.attach_part("knob", Cube((0.1, 0.1, 0.1), center=(0, -0.2, 0.4)))  # on the body, into the door
    (v,) = [v for v in default_checks(c).verdicts if v.id == "default:overlap:knob|left_door"]
    assert "union them" not in v.hint and "bore" not in v.hint
    assert v.hint.startswith("They are on different links (joint 'left_door' moves one against the other), "
                             "so they cannot be unioned into one solid. ")  # fmt: skip
    assert v.fix and "detach" not in v.fix and v.hint.endswith(v.fix)


def test_overlap_within_one_link_still_suggests_a_union():
    a = Asset("Block")
    a.attach_part("base", Cube((1, 1, 0.2), center=(0, 0, 0.1)))
    a.attach_part("peg", Cube((0.2, 0.2, 0.2), center=(0, 0, 0.2)))
    (v,) = [v for v in default_checks(a).verdicts if v.id == "default:overlap:base|peg"]
    assert v.hint.startswith(
        "If peg and base belong together (a boss in an arm, a bar through a pole), "
        "make them one solid: boolean_union(peg, base). Otherwise: "
    )


def test_degrees_for_radians_is_an_error_and_skips_the_sweeps():
    box = Asset("Box")
    box.attach_part("body", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1)))
    box.attach_part("lid", Cube((0.4, 0.3, 0.01), center=(0, 0, 0.205)))
    box.revolute("lid", axis="-x", origin=(0, 0.15, 0.2), limit=(0, 110))
    report = default_checks(box)
    ids = _by_id(report)
    assert not report.passed and ids["default:joint_units:lid"].severity == "error"
    assert "default:clearance:lid" not in ids and "default:detaches:lid" not in ids


def test_a_drawer_stuck_in_a_solid_body_is_told_to_open_its_pocket():
    # The pocket was cut with a same-size copy of the drawer: a 5 mm skin of the body is left in
    # front of it, and its back wall behind, so it cannot slide either way.
    from adsl.core import boolean_difference

    drawer = Cube((0.5, 0.45, 0.15), center=(0, -0.02, 0.2))
    chest = Asset("Chest")
    chest.attach_part("body", boolean_difference(Cube((0.6, 0.5, 0.4), center=(0, 0, 0.2)), drawer))
    chest.attach_part("drawer", drawer)
    chest.prismatic("drawer", axis="-y", limit=(0.0, 0.3))
    v = check_constraints(chest, [{"kind": "joint_clearance", "name": "drawer"}], defaults=False).verdicts[0]
    assert not v.passed
    assert v.hint.startswith(
        "drawer runs into body whichever way it slides: open the pocket it moves in along the joint axis"
    )
    assert "origin" not in v.hint  # where a slide's origin sits does not matter


def test_the_default_sweep_and_an_eight_pose_check_advise_the_same_limit():
    # 5 and 8 samples bracket the first collision differently; bisection meets at one value.
    post = Asset("Post")
    post.attach_part("base", Cube((1, 1, 1), center=(0, 0, 0.5)))
    post.attach_part("arm", Cube((0.1, 0.1, 1.0), center=(0, 0, 1.55)))
    post.revolute("arm", axis="+x", origin=(0, 0, 1.05), limit=(-2.5, 2.5))
    swept = _by_id(default_checks(post))["default:clearance:arm"]
    checked = check_constraints(post, [{"kind": "joint_clearance", "name": "arm"}], defaults=False).verdicts[0]
    advice = [v.hint.rsplit("limit=", 1)[1] for v in (swept, checked)]
    assert advice[0] == advice[1] and advice[0].startswith("(-1.57")
