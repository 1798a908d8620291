"""Verdicts that cannot be fooled: the probes from issue 14 that passed what
was wrong (a glob tested as one lump, a lid tested from its open rest pose, a
symmetric-by-box desk), each as a model a user built and the check it needs."""

from __future__ import annotations

import math

import pytest

from adsl.checks import check_constraints, default_checks
from adsl.core import Asset, Cube, Cylinder


def _one(asset, constraint, defaults=False):
    report = check_constraints(asset, [dict(constraint, id="c")], defaults=defaults)
    return {v.id: v for v in report.verdicts}["c"]


def short_leg_table(short=0.01):
    t = Asset("Table")
    t.attach_part("top", Cube((1.0, 0.6, 0.05), center=(0, 0, 0.725)))
    for i, (sx, sy) in enumerate([(-1, -1), (1, -1), (-1, 1), (1, 1)]):
        h = 0.7 - (short if i == 2 else 0.0)
        t.attach_part(f"leg_{i}", Cylinder(0.03, height=h, center=(sx * 0.45, sy * 0.25, 0.7 - h / 2)))
    return t


def toy_plane(tail_gap=0.012):
    """Main wheels on the floor; the tail wheel hangs ``tail_gap`` above it on its strut."""
    p = Asset("Plane")
    p.attach_part("fuselage", Cube((0.6, 0.1, 0.1), center=(0, 0, 0.16)))
    p.attach_part("wing", Cube((0.12, 0.7, 0.02), center=(0.05, 0, 0.22)))  # a high wing
    p.attach_part("fin", Cube((0.08, 0.01, 0.12), center=(-0.26, 0, 0.27)))
    gear = Asset("gear")
    for name, y in (("wheel_l", -0.12), ("wheel_r", 0.12)):
        side = 0.135 if y > 0 else -0.135  # beside the wheel, up to the wing
        p.attach_part(f"strut_{name[-1]}", Cube((0.01, 0.01, 0.17), center=(0.08, side, 0.125)))
        gear.attach_part(name, Cylinder(0.04, height=0.02, center=(0.08, y, 0.04), axis="y"))
    p.attach_part(
        "tail_strut", Cube((0.01, 0.01, 0.11 - 0.02 - tail_gap), center=(-0.27, 0, (0.11 + 0.02 + tail_gap) / 2))
    )
    gear.attach_part("tail_wheel", Cylinder(0.01, height=0.01, center=(-0.27, 0, 0.01 + tail_gap), axis="y"))
    p.attach_part("gear", gear)
    return p


@pytest.mark.parametrize("make, selector, culprit, passing", [
    (short_leg_table, "leg_*", "leg_2", "leg_0"),
    (toy_plane, "gear/*", "gear/tail_wheel", "gear"),  # the container as one node: its lowest point
])  # fmt: skip
def test_a_glob_grounded_needs_every_match_on_the_floor(make, selector, culprit, passing):
    v = _one(make(), {"kind": "grounded", "part": selector})
    assert not v.passed
    assert v.parts == [culprit]
    assert v.message.startswith(f"{culprit}'s lowest point is z = ")
    assert "tol 0.0" in v.message and "other" in v.message
    # the asset as a whole does stand on the floor
    assert _one(make(), {"kind": "grounded"}).passed
    assert _one(make(), {"kind": "grounded", "part": passing}).passed


@pytest.mark.parametrize("make, culprit", [(short_leg_table, "leg_2"), (toy_plane, "gear/tail_wheel")])
def test_the_defaults_warn_about_a_part_that_stops_just_short_of_the_floor(make, culprit):
    report = default_checks(make())
    v = {v.id: v for v in report.verdicts}["default:near_floor"]
    assert not v.passed and v.severity == "warning"
    assert v.parts == [culprit]
    assert report.passed  # a warning only
    fixed = default_checks(make(0.0))
    assert {v.id: v for v in fixed.verdicts}["default:near_floor"].passed


def test_a_part_hanging_well_clear_of_the_floor_is_deliberate():
    # 4.1 cm on a 33 cm plane (12 % of its height): visibly clear, so no "almost reaches" warning
    assert {v.id: v for v in default_checks(toy_plane(0.041)).verdicts}["default:near_floor"].passed


def laptop(initial):
    lap = Asset("Laptop")
    lap.attach_part("base", Cube((0.3, 0.2, 0.02), center=(0, 0, 0.01)))
    lap.attach_part("lid", Cube((0.3, 0.2, 0.008), center=(0, 0, 0.024)))
    lap.revolute("lid", axis="-x", origin=(0, 0.1, 0.02), limit=(0.0, 2.0), initial=initial)
    return lap


@pytest.mark.parametrize("initial", [0.0, 0.5, math.radians(110), 1.85, 2.0])
def test_joint_motion_verdicts_do_not_depend_on_the_rest_pose(initial):
    up = _one(laptop(initial), {"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"})
    down = _one(laptop(initial), {"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "-z"})
    assert up.passed, up.message
    assert not down.passed
    assert "from 0 (lower limit" in up.message and "to 2 (upper limit" in up.message
    assert "from 0 (lower limit" in down.message


def test_joint_motion_start_is_in_the_schema():
    from adsl.checks import constraint_schema

    text = str(constraint_schema())
    assert "where the motion starts" in text


def wheeled_cart(bad_wheel=None):
    c = Asset("Cart")
    c.attach_part("body", Cube((0.6, 0.3, 0.1), center=(0, 0, 0.15)))
    for name, (x, y) in {
        "wheel_fl": (0.2, -0.17),
        "wheel_fr": (0.2, 0.17),
        "wheel_bl": (-0.2, -0.17),
        "wheel_br": (-0.2, 0.17),
    }.items():
        c.attach_part(name, Cylinder(0.05, height=0.04, center=(x, y, 0.05), axis="y"))
        axis = "+x" if name == bad_wheel else "+y"
        c.revolute(name, axis=axis, origin=(x, y, 0.05), limit=None)
    return c


def test_joint_selectors_take_globs():
    ok = _one(wheeled_cart(), {"kind": "joint", "name": "wheel_*", "axis": "y"})
    assert ok.passed and "all 4 joints" in ok.message
    bad = _one(wheeled_cart("wheel_br"), {"kind": "joint", "name": "wheel_*", "axis": "y"})
    assert not bad.passed and bad.message.startswith("joint 'wheel_br'")
    assert _one(wheeled_cart(), {"kind": "joint_clearance", "name": "wheel_*"}).passed
    none = _one(wheeled_cart(), {"kind": "joint", "name": "door_*"})
    assert not none.passed and "matches no joint" in none.message


def lopsided_desk():
    """A 5 cm leg on the left and a 45 cm drawer pedestal on the right: the
    desk's box is symmetric across x, its geometry is not."""
    d = Asset("Desk")
    d.attach_part("top", Cube((1.2, 0.6, 0.03), center=(0, 0, 0.735)))
    d.attach_part("leg", Cube((0.05, 0.6, 0.72), center=(-0.575, 0, 0.36)))
    d.attach_part("pedestal", Cube((0.45, 0.6, 0.72), center=(0.375, 0, 0.36)))
    return d


def chair_with_back():
    c = Asset("Chair")
    c.attach_part("seat", Cube((0.45, 0.45, 0.04), center=(0, 0, 0.47)))
    c.attach_part("back", Cube((0.45, 0.04, 0.5), center=(0, 0.205, 0.74)))
    for i, (sx, sy) in enumerate([(-1, -1), (1, -1), (-1, 1), (1, 1)]):
        c.attach_part(f"leg_{i}", Cube((0.04, 0.04, 0.45), center=(sx * 0.2, sy * 0.2, 0.225)))
    return c


@pytest.mark.parametrize("make, plane, low, high", [
    (lopsided_desk, "x", 0.15, 0.45),  # the missing pedestal: up to ~0.2 from any surface
    (chair_with_back, "y", 0.2, 0.6),  # the backrest mirrored to the front hangs in the air
    (lopsided_desk, "y", None, None),  # front/back it is symmetric
])  # fmt: skip
def test_symmetric_measures_the_geometry_not_the_box(make, plane, low, high):
    v = _one(make(), {"kind": "symmetric", "part": ".", "plane": plane})
    if low is None:
        assert v.passed, v.message
        return
    assert not v.passed
    assert low <= v.measured <= high, v.message
    assert "e-1" not in v.hint, v.hint  # no float noise
    # the whole asset: the parts without a partner, and no edit (which side is right is a design choice)
    assert v.fix is None and "no safe automatic fix" in v.hint and "detach" not in v.hint, v.hint


def test_one_box_is_trivially_symmetric_and_says_so():
    v = _one(lopsided_desk(), {"kind": "symmetric", "part": "top", "plane": "x"})
    assert v.passed and "cannot fail" in v.message


def car_and_shelf():
    s = Asset("Scene")
    s.attach_part("cabin", Cube((1.0, 0.6, 0.5), center=(0, 0, 0.75)))
    s.attach_part("wheel", Cylinder(0.25, height=0.1, center=(0.3, -0.35, 0.25), axis="y"))
    s.attach_part("board_a", Cube((0.6, 0.3, 0.02), center=(2.0, 0, 0.3)))
    s.attach_part("board_b", Cube((0.6, 0.3, 0.02), center=(2.0, 0.64, 0.31)))  # side by side, 0.34 apart
    s.attach_part("peg", Cube((0.1, 0.1, 0.3), center=(0, 0, 0.55)))  # poking up into the cabin
    return s


@pytest.mark.parametrize("constraint, words", [
    ({"kind": "above", "a": "wheel", "b": "cabin"}, "wheel is below cabin, not above it: 0.0000 apart along z"),
    ({"kind": "above", "a": "board_b", "b": "board_a"}, "they are 0.3400 apart, side by side"),
    ({"kind": "below", "a": "peg", "b": "cabin"}, "they interpenetrate by 0.1000 (overlap volume"),
])  # fmt: skip
def test_directional_verdicts_never_call_a_separation_an_overlap(constraint, words):
    v = _one(car_and_shelf(), constraint)
    assert not v.passed and words in v.message, v.message


def test_size_reports_what_it_measured_and_prints_digits_that_compare_with_the_tolerance():
    v = _one(short_leg_table(), {"kind": "size", "part": "top", "axis": "x", "min": 0.9})
    assert v.passed and v.measured == pytest.approx(1.0) and "is 1.0000 along x" in v.message
    many = _one(short_leg_table(), {"kind": "size", "part": "leg_*", "axis": "z", "min": 0.6})
    assert many.passed and many.measured == pytest.approx([0.69, 0.7])
    # a 1.4 mm gap against a 1 mm tolerance is not printed as 0.001
    from adsl.checks.hints import fmt

    assert fmt(0.0014, 0.001) == "0.0014" and fmt(0.0009, 0.001) == "0.0009" and fmt(0.02, 0.001) == "0.020"


def test_a_part_inside_the_whole_asset_passes_but_says_it_cannot_fail():
    v = _one(short_leg_table(), {"kind": "inside", "a": "leg_*", "b": "."})
    assert v.passed and "cannot fail" in v.message
    assert not _one(short_leg_table(), {"kind": "inside", "a": "leg_*", "b": "top"}).passed


def test_a_selector_that_matches_nothing_never_passes():
    for c in (
        {"kind": "grounded", "part": "legs_*"},
        {"kind": "inside", "a": "book_*", "b": "."},
        {"kind": "symmetric", "part": "nothing", "plane": "x"},
        {"kind": "size", "part": "x*", "axis": "x", "max": 1},
    ):
        assert not _one(short_leg_table(), c).passed


def test_penetration_depth_agrees_with_the_overlap_volume():
    # a 6 x 6 mm spoke 0.8 mm into a curved lampshade wall, tilted so its overlap's box is mostly empty
    from adsl.core import boolean_difference, rotate_shape

    lamp = Asset("Lamp")
    lamp.attach_part("shade", boolean_difference(Cylinder(0.15, height=0.2, center=(0, 0, 0.5)),
                                                 Cylinder(0.145, height=0.3, center=(0, 0, 0.5))))  # fmt: skip
    spoke = Cube((0.1358, 0.006, 0.006), center=(0.01 + 0.1358 / 2, 0, 0.5))
    lamp.attach_part("spoke", rotate_shape(spoke, euler=(0, 0, 30), center=(0, 0, 0.5)))
    v = _one(lamp, {"kind": "contact", "a": "spoke", "b": "shade", "tol": 1e-4})
    assert not v.passed
    depth = v.measured
    volume = float(v.message.split("overlap volume ")[1].split(";")[0].rstrip(")"))
    # the tip is 0.8 mm past the true wall, a little more past the tessellated one; the
    # overlap's bounding box is about 5 mm across, which the old depth reported
    assert 0.0005 <= depth <= 0.002, v.message
    assert volume / 0.006**2 == pytest.approx(depth, rel=0.2)
