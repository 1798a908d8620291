"""Verdicts on curved, hollow, one-piece and moving parts (issue 23).

Each case is a small program of the kind new users built (a one-piece carcass
with a drawer bay, a laptop base with key pockets, a teapot with a hinged lid,
a guitar, a car body, a propeller...), with the claims they sent and the
verdict a careful person gives. Every case here gave the wrong verdict on the
checker that decided on bounding boxes; ``bench/bench_verdicts.py`` prints the
false passes and false alarms of this corpus by kind.
"""

from __future__ import annotations

import math

import pytest

from adsl.checks import check_constraints
from adsl.core import (
    Asset,
    Cube,
    Cylinder,
    Sphere,
    Tube,
    boolean_difference,
    boolean_union,
    rotate_shape,
    scale_shape,
    translate_shape,
)

CASES: dict[str, callable] = {}


def case(fn):
    CASES[fn.__name__] = fn
    return fn


# -- builders ---------------------------------------------------------------
def carcass(drawer_gap: float = 0.0, drawer_depth: float = 0.44) -> Asset:
    """A one-piece carcass with a bay cut open at the front, and a drawer on the bay's floor (z = 0.1)."""
    a = Asset("Cabinet")
    body = boolean_difference(Cube((0.5, 0.5, 0.6), center=(0, 0, 0.3)),
                              Cube((0.44, 0.5, 0.2), center=(0, -0.03, 0.2)))  # fmt: skip
    a.attach_part("body", body)
    a.attach_part("drawer", Cube((0.42, drawer_depth, 0.15),
                                 center=(0, 0.22 - drawer_depth / 2, 0.175 + drawer_gap)))  # fmt: skip
    a.prismatic("drawer", axis="-y", limit=(0.0, 0.3))
    return a


def laptop_base(keys: int = 6, sunk: float = 0.0) -> Asset:
    """A slab with key pockets 3 mm deep; each key stands on its pocket's floor."""
    a = Asset("Laptop")
    pockets = [Cube((0.018, 0.018, 0.004), center=(-0.1 + 0.04 * k, 0.0, 0.0145)) for k in range(keys)]
    a.attach_part("base", boolean_difference(Cube((0.3, 0.2, 0.015), center=(0, 0, 0.0075)), *pockets))
    for k in range(keys):
        a.attach_part(f"key_{k}", Cube((0.015, 0.015, 0.004), center=(-0.1 + 0.04 * k, 0.0, 0.0145 - sunk)))
    return a


def teapot(lid_lift: float = 0.0) -> Asset:
    """A hollow pot whose spout rises above the rim; a lid on the rim, hinged at its back edge."""
    a = Asset("Teapot")
    pot = boolean_union(
        Tube(0.1, 0.094, height=0.15, center=(0, 0, 0.075)),
        Cylinder(0.1, height=0.01, center=(0, 0, 0.005)),
        Cylinder(0.015, height=0.13, center=(0.13, 0, 0.115)),
    )  # spout top z = 0.18
    a.attach_part("body", pot)
    a.attach_part("lid", Cylinder(0.1, height=0.01, center=(0, 0, 0.155 + lid_lift)))
    a.revolute("lid", axis="-x", origin=(0, 0.1, 0.15), limit=(0.0, 2.1))
    return a


def guitar() -> Asset:
    """A round body and a neck whose end touches the body's curved flank above its widest point."""
    a = Asset("Guitar")
    a.attach_part("body", Sphere(0.2, center=(0, 0, 0.2)))
    x0 = math.sqrt(0.2**2 - 0.05**2)  # where the sphere's surface meets z = 0.25 at y = 0
    a.attach_part("neck", Cube((0.4, 0.04, 0.03), center=(x0 + 0.2, 0, 0.265)))
    return a


def guitar_top(pickguard: float = 0.0006) -> Asset:
    """A flat guitar top (symmetric across y = 0) with a thin pickguard on one side of it."""
    a = Asset("Guitar")
    a.attach_part("top", Cylinder(0.2, height=0.1, center=(0, 0, 0.05)))
    a.attach_part("pickguard", Cube((0.06, 0.06, pickguard), center=(0.05, 0.08, 0.1 + pickguard / 2)))
    return a


def car() -> Asset:
    """A rounded (ellipsoid) body with a wheel well; an axle reaching out of the well to the wheel, glass
    laid on the curved roof and a headlight skin on the curved nose: all inside the body's box, none inside
    the body (its solid, or the region its surface encloses)."""
    a = Asset("Car")
    shell = scale_shape(Sphere(0.5, center=(0, 0, 0)), (1.0, 0.5, 0.3))
    shell = translate_shape(shell, (0, 0, 0.3))  # x +-0.5, y +-0.25, z 0.15..0.45
    a.attach_part("body", boolean_difference(shell, Cylinder(0.08, height=0.2, center=(0.3, -0.25, 0.2), axis="y")))
    a.attach_part("axle", Cylinder(0.01, height=0.22, center=(0.3, -0.11, 0.2), axis="y"))  # out to y = -0.22
    a.attach_part("glass", Cube((0.2, 0.15, 0.004), center=(0, 0, 0.446)))
    a.attach_part("headlight", Cube((0.004, 0.06, 0.03), center=(0.462, 0.1, 0.3)))
    return a


def shade_lamp() -> Asset:
    a = Asset("Lamp")
    a.attach_part("base", Cylinder(0.1, height=0.02, center=(0, 0, 0.01)))
    a.attach_part("rod", Cylinder(0.01, height=0.5, center=(0, 0, 0.27)))
    a.attach_part("shade", Tube(0.12, 0.115, height=0.15, center=(0, 0, 0.45)))
    a.attach_part("bulb", Sphere(0.03, center=(0, 0, 0.45)))
    return a


def shelf() -> Asset:
    a = Asset("Shelf")
    a.attach_part("case", boolean_difference(Cube((0.8, 0.3, 0.6), center=(0, 0, 0.3)),
                                             Cube((0.76, 0.3, 0.56), center=(0, -0.02, 0.3))))  # fmt: skip
    a.attach_part("book", Cube((0.04, 0.2, 0.25), center=(0, 0, 0.145)))
    return a


def propeller(hub_z: float = 0.1) -> Asset:
    """A spinning hub with two blades near the floor: the blades pass through z = 0 each turn."""
    a = Asset("Fan")
    a.attach_part("mast", Cube((0.04, 0.04, hub_z), center=(0, 0.03, hub_z / 2)))
    rotor = Asset("rotor")
    rotor.attach_part("hub", Cylinder(0.02, height=0.02, center=(0, 0, hub_z), axis="y"))
    rotor.attach_part("blade_a", Cube((0.3, 0.01, 0.03), center=(0.15, 0, hub_z)))
    rotor.attach_part("blade_b", Cube((0.3, 0.01, 0.03), center=(-0.15, 0, hub_z)))
    a.attach_part("rotor", rotor)
    a.revolute("rotor", axis="+y", origin=(0, 0, hub_z), limit=None)
    return a


def wheel() -> Asset:
    """A wheel with eight spokes spinning on an axle (continuous), set on a stand."""
    a = Asset("Cart")
    a.attach_part("stand", Cube((0.05, 0.05, 0.3), center=(0, 0.05, 0.15)))
    w = Asset("wheel")
    for k in range(7):  # an odd spoke count: the spokes' box is not centred on the axle
        ang = 2 * math.pi * k / 7
        w.attach_part(f"spoke_{k}", rotate_shape(Cube((0.2, 0.01, 0.01), center=(0.1, 0, 0)), "+y",
                                                 math.degrees(ang), center=(0, 0, 0)))  # fmt: skip
    w = translate_shape(w, (0, 0, 0.3))
    a.attach_part("wheel", w)
    a.revolute("wheel", axis="+y", origin=(0, 0, 0.3), limit=None)
    return a


def arms(xs=(0.07, -0.07, -0.07)) -> Asset:
    a = Asset("Chair")
    a.attach_part("seat", Cube((0.3, 0.3, 0.05), center=(0, 0, 0.025)))
    for k, x in enumerate(xs):
        a.attach_part(f"arm_{k}", Cube((0.02, 0.02, 0.1), center=(x, -0.1 + 0.1 * k, 0.1)))
    return a


def stretchers() -> Asset:
    """Four legs, two stretchers each joining one pair of legs: the stretchers never touch each other."""
    a = Asset("Stool")
    a.attach_part("top", Cube((0.4, 0.4, 0.03), center=(0, 0, 0.465)))
    for k, (x, y) in enumerate([(-0.18, -0.18), (0.18, -0.18), (-0.18, 0.18), (0.18, 0.18)]):
        a.attach_part(f"leg_{k}", Cube((0.04, 0.04, 0.45), center=(x, y, 0.225)))
    a.attach_part("stretcher_front", Cube((0.32, 0.02, 0.02), center=(0, -0.18, 0.15)))
    a.attach_part("stretcher_back", Cube((0.32, 0.02, 0.02), center=(0, 0.18, 0.15)))
    return a


def pedestal() -> Asset:
    """A desk pedestal whose drawer is driven through the back panel at the end of its range."""
    a = Asset("Pedestal")
    a.attach_part("bottom", Cube((0.4, 0.5, 0.02), center=(0, 0, 0.01)))
    a.attach_part("back", Cube((0.4, 0.02, 0.4), center=(0, 0.24, 0.22)))
    a.attach_part("drawer", Cube((0.36, 0.3, 0.15), center=(0, 0.05, 0.095)))
    a.prismatic("drawer", axis="+y", limit=(0.0, 0.25))  # +y runs into the back panel
    return a


# -- cases: (asset, [(constraint, expected passed)]) -----------------------
@case
def drawer_on_bay_floor():
    return carcass(), [
        ({"kind": "supported_by", "a": "drawer", "b": "body"}, True),
        ({"kind": "inside", "a": "drawer", "b": "body"}, True),
    ]


@case
def drawer_hovering_in_bay():
    return carcass(drawer_gap=0.02), [({"kind": "supported_by", "a": "drawer", "b": "body"}, False)]


@case
def keys_in_pockets():
    return laptop_base(), [({"kind": "supported_by", "a": "key_*", "b": "base"}, True)]


@case
def keys_sunk_in_pockets():
    return laptop_base(sunk=0.002), [({"kind": "supported_by", "a": "key_*", "b": "base"}, False)]


@case
def lid_on_rim_beside_a_spout():
    return teapot(), [({"kind": "supported_by", "a": "lid", "b": "body"}, True)]


@case
def neck_touching_a_curved_body():
    return guitar(), [
        ({"kind": "right_of", "a": "neck", "b": "body"}, True),
        ({"kind": "contact", "a": "neck", "b": "body"}, True),
        ({"kind": "left_of", "a": "neck", "b": "body"}, False),
    ]


@case
def arms_sharing_a_position():
    return arms(), [({"kind": "evenly_spaced", "part": "arm_*", "axis": "x"}, False)]


@case
def handles_stacked_at_one_x():
    return arms(xs=(0.05, 0.05, 0.05)), [({"kind": "evenly_spaced", "part": "arm_*", "axis": "x"}, False)]


@case
def continuous_joint_claimed_revolute():
    return propeller(hub_z=0.4), [
        ({"kind": "joint", "name": "rotor", "type": "revolute"}, False),
        ({"kind": "joint", "name": "rotor", "type": "continuous"}, True),
    ]


@case
def propeller_through_the_floor():
    return propeller(), [({"kind": "joint_clearance", "name": "rotor"}, False)]


@case
def drawer_clear_of_its_runners_at_the_limit():
    a = Asset("Desk")  # desk-sized (2 m diagonal): a few millimetres are not play in its scale
    a.attach_part("runner", Cube((1.6, 0.6, 0.02), center=(0, 0, 0.01)))
    a.attach_part("drawer", Cube((1.2, 0.6, 0.6), center=(0, 0, 0.32)))
    a.attach_part("top", Cube((1.6, 0.6, 0.02), center=(0, 0, 0.63)))
    a.prismatic("drawer", axis="-y", limit=(0.0, 0.608))  # at 0.608 it has left the runner by 8 mm
    return a, [({"kind": "attached", "name": "drawer", "at": "limits"}, False)]


@case
def thin_pickguard_on_one_side():
    return guitar_top(), [
        ({"kind": "symmetric", "part": "**", "plane": "y", "about": 0.0, "tol": 0.00005}, False),
        ({"kind": "symmetric", "part": "**", "plane": "y", "about": 0.0, "tol": 0.00002}, False),
        ({"kind": "symmetric", "part": "top", "plane": "y", "about": 0.0, "tol": 0.00005}, True),
    ]


@case
def spinning_wheel_is_not_a_translation():
    return wheel(), [
        ({"kind": "joint_motion", "name": "wheel", "part": "wheel/spoke_*", "direction": "-z"}, False),
        ({"kind": "joint_motion", "name": "wheel", "part": "wheel/spoke_*", "direction": "+x"}, False),
        ({"kind": "joint_motion", "name": "wheel", "part": "wheel", "direction": "-z"}, False),
        ({"kind": "joint_motion", "name": "wheel", "part": "wheel", "direction": "-x"}, False),
        ({"kind": "swing", "name": "wheel", "part": "wheel", "direction": "-x"}, False),
        ({"kind": "swing", "name": "wheel", "part": "wheel", "direction": "+x"}, True),  # about +y the top goes +x
    ]


@case
def car_parts_not_inside_the_body():
    return car(), [
        ({"kind": "inside", "a": "axle", "b": "body"}, False),
        ({"kind": "inside", "a": "glass", "b": "body"}, False),
        ({"kind": "inside", "a": "headlight", "b": "body"}, False),
        ({"kind": "inside", "a": "headlight", "b": "body", "mode": "box"}, True),  # the box test, by name
    ]


@case
def badge_in_the_corner_of_an_l():
    """Within the L's box, outside the region it encloses: inside only in box mode."""
    a = Asset("Bracket")
    a.attach_part("body", boolean_union(Cube((0.4, 0.1, 0.05), center=(0, 0, 0.025)),
                                        Cube((0.05, 0.1, 0.4), center=(-0.175, 0, 0.2))))  # fmt: skip
    a.attach_part("badge", Cube((0.04, 0.04, 0.04), center=(0.17, 0, 0.37)))
    return a, [
        ({"kind": "inside", "a": "badge", "b": "body"}, False),
        ({"kind": "inside", "a": "badge", "b": "body", "mode": "box"}, True),
    ]


@case
def held_things_inside():
    return shade_lamp(), [({"kind": "inside", "a": "bulb", "b": "shade"}, True)]


@case
def book_inside_its_shelf():
    return shelf(), [
        ({"kind": "inside", "a": "book", "b": "case"}, True),
        ({"kind": "supported_by", "a": "book", "b": "case"}, True),
    ]


@case
def stretchers_do_not_touch_each_other():
    return stretchers(), [
        ({"kind": "connected", "part": "stretcher_*"}, False),
        ({"kind": "connected", "part": "**"}, True),
        ({"kind": "connected", "part": "[ls]*", "ground": False}, False),  # front and back pairs: two pieces
        ({"kind": "connected", "part": "[ls]*"}, True),  # joined through the floor the legs stand on
    ]


# -- the kinds users asked for ---------------------------------------------
def laptop() -> Asset:
    """A base and a lid hinged at its back edge; the screen is set on the lid's inner face."""
    a = Asset("Laptop")
    a.attach_part("base", Cube((0.3, 0.2, 0.015), center=(0, 0, 0.0075)))
    lid = Asset("lid")
    lid.attach_part("shell", Cube((0.3, 0.2, 0.005), center=(0, 0, 0.0185)))
    lid.attach_part("screen", Cube((0.26, 0.16, 0.001), center=(0, 0, 0.0155)))  # under the shell, on the keys
    a.attach_part("lid", lid)
    a.revolute("lid", axis="-x", origin=(0, 0.1, 0.015), limit=(0.0, math.radians(110)))
    return a


@case
def screen_faces_the_user_when_open():
    return laptop(), [
        (
            {"kind": "facing", "part": "lid/screen", "direction": "-y", "angle": 25, "at": {"lid": math.radians(110)}},
            True,
        ),
        (
            {"kind": "facing", "part": "lid/screen", "direction": "+y", "angle": 25, "at": {"lid": math.radians(110)}},
            False,
        ),
        ({"kind": "facing", "part": "lid/screen", "direction": "-z"}, True),  # shut, it faces the keys
        (
            {
                "kind": "facing",
                "part": "lid/screen",
                "direction": "-y",
                "face": "-z",
                "angle": 25,
                "at": {"lid": math.radians(110)},
            },
            True,
        ),
        ({"kind": "facing", "part": "lid/screen", "direction": "-y", "face": "-z"}, False),
    ]


@case
def lid_swings_up_and_back():
    return laptop(), [
        ({"kind": "swing", "name": "lid", "part": "lid/shell", "direction": "+z"}, True),
        ({"kind": "swing", "name": "lid", "part": "lid/shell", "direction": "-z"}, False),
        ({"kind": "joint", "name": "lid", "type": "revolute", "limit": [0, math.radians(110)]}, True),
        ({"kind": "joint", "name": "lid", "limit": [0, math.radians(120)]}, False),
    ]


def bookshelf(heights=(0.2, 0.25, 0.18, 0.22), colors=((0.8, 0.1, 0.1), (0.1, 0.3, 0.8), (0.9, 0.8, 0.2),
                                                         (0.2, 0.6, 0.3))) -> Asset:  # fmt: skip
    a = Asset("Shelf")
    a.attach_part("board", Cube((0.6, 0.2, 0.02), center=(0, 0, 0.01)))
    for k, (h, col) in enumerate(zip(heights, colors, strict=True)):
        a.attach_part(f"book_{k}", Cube((0.04, 0.15, h), center=(-0.2 + 0.06 * k, 0, 0.02 + h / 2), color=col))
    return a


@case
def books_of_varied_heights_and_colours():
    return bookshelf(), [
        ({"kind": "varies", "part": "book_*", "axis": "z", "min": 0.05}, True),
        ({"kind": "varies", "part": "book_*", "color": True, "min": 0.5}, True),
        ({"kind": "varies", "part": "book_*", "axis": "x", "min": 0.01}, False),
    ]


@case
def identical_books_do_not_vary():
    return bookshelf(heights=(0.2,) * 4, colors=((0.5, 0.3, 0.2),) * 4), [
        ({"kind": "varies", "part": "book_*", "axis": "z", "min": 0.02}, False),
        ({"kind": "varies", "part": "book_*", "color": True, "min": 0.1}, False),
    ]


def fan(angles=(0, 72, 144, 216, 288)) -> Asset:
    a = Asset("Fan")
    a.attach_part("hub", Cylinder(0.03, height=0.02, center=(0, 0, 0.5)))
    for k, ang in enumerate(angles):
        a.attach_part(f"blade_{k}", rotate_shape(Cube((0.2, 0.04, 0.005), center=(0.13, 0, 0.5)), "+z", ang,
                                                 center=(0, 0, 0.5)))  # fmt: skip
    return a


@case
def blades_evenly_around_the_hub():
    return fan(), [
        ({"kind": "evenly_spaced", "part": "blade_*", "around": "z"}, True),
        ({"kind": "evenly_spaced", "part": "blade_*", "around": "z", "center": [0, 0, 0.5]}, True),
    ]


@case
def blades_bunched_on_one_side():
    return fan(angles=(0, 60, 120, 180, 240)), [
        ({"kind": "evenly_spaced", "part": "blade_*", "around": "z", "center": [0, 0, 0.5]}, False),
    ]


@case
def blades_sharing_an_angle():
    return fan(angles=(0, 90, 90, 180, 270)), [
        ({"kind": "evenly_spaced", "part": "blade_*", "around": "z", "center": [0, 0, 0.5]}, False),
    ]


def pendant(cord_gap: float = 0.0) -> Asset:
    a = Asset("Pendant")
    a.attach_part("rod", Cube((0.6, 0.03, 0.03), center=(0, 0, 1.5)))
    a.attach_part("cord", Cylinder(0.004, height=0.5, center=(0, 0, 1.235 - cord_gap)))
    a.attach_part("shade", Tube(0.1, 0.095, height=0.12, center=(0, 0, 0.925 - cord_gap)))
    return a


@case
def lamp_hangs_from_its_rod():
    return pendant(), [
        ({"kind": "supported_by", "a": "cord", "b": "rod", "axis": "-z"}, True),
        ({"kind": "supported_by", "a": "cord", "b": "rod"}, False),  # nothing under it: the failure says hang
    ]


@case
def cord_short_of_its_rod():
    return pendant(cord_gap=0.01), [({"kind": "supported_by", "a": "cord", "b": "rod", "axis": "-z"}, False)]


def _check(asset, constraints):
    report = check_constraints(asset, [c for c, _ in constraints], defaults=False)
    return report.verdicts


@pytest.mark.parametrize("name", sorted(CASES))
def test_case_verdicts(name):
    asset, constraints = CASES[name]()
    verdicts = _check(asset, constraints)
    wrong = [(c, v.message) for (c, want), v in zip(constraints, verdicts, strict=True) if v.passed != want]
    assert not wrong, wrong


@pytest.mark.parametrize("tol", [0.00002, 0.00005, 0.0002, 0.0005, 0.0007, 0.002])
def test_symmetric_tol_bounds_the_reported_deviation(tol):
    v = _check(guitar_top(), [({"kind": "symmetric", "part": "**", "plane": "y", "about": 0.0, "tol": tol}, None)])[0]
    assert v.passed == (v.measured <= tol), (tol, v.measured, v.message)
    assert v.measured == pytest.approx(0.0006, abs=0.0001)  # the pickguard's thickness, whatever the tol


def test_a_standing_claim_under_a_hanging_part_suggests_the_hanging_one():
    v = _check(pendant(), [({"kind": "supported_by", "a": "cord", "b": "rod"}, None)])[0]
    assert not v.passed and "rod is above it" in v.message and "axis '-z'" in v.hint, v


def test_rotation_claims_point_to_swing():
    v = _check(wheel(), [({"kind": "joint_motion", "name": "wheel", "part": "wheel", "direction": "-z"}, None)])[0]
    assert not v.passed and "a rotation" in v.message and "'kind': 'swing'" in v.hint, v


def test_evenly_spaced_lists_the_positions():
    v = _check(arms(), [({"kind": "evenly_spaced", "part": "arm_*", "axis": "x"}, None)])[0]
    assert "arm_1+arm_2 -0.0700" in v.message and "arm_0 0.0700" in v.message, v.message


def test_a_sweep_through_a_fixed_part_fails_the_report():
    report = check_constraints(pedestal(), [])
    v = {v.id: v for v in report.verdicts}["default:clearance:drawer"]
    assert not v.passed and v.severity == "error", v
    assert not report.passed


def test_a_check_that_did_not_finish_is_not_run_never_passed():
    from adsl.checks.run import with_not_run

    report = check_constraints(carcass(), []).model_dump(mode="json")
    assert report["passed"]
    out = with_not_run(report, [{"kind": "sim_stands"}], "physics did not finish within the 60 s budget")
    v = out["verdicts"][-1]
    assert not out["passed"] and not v["passed"] and v["severity"] == "error"
    assert v["message"].startswith("not run: physics did not finish")


def test_a_sweep_that_peaks_between_the_default_samples_is_still_an_error():
    """At the 5 default poses the drawer only grazes the post (5 % of it at 0.25); between them it runs
    right through it: the collision is an error, and the reply fails."""
    a = Asset("Pedestal")
    a.attach_part("bottom", Cube((0.4, 0.5, 0.02), center=(0, 0, 0.01)))
    a.attach_part("post", Cube((0.1, 0.01, 0.15), center=(0, 0.2045, 0.095)))
    a.attach_part("drawer", Cube((0.36, 0.1, 0.15), center=(0, -0.1, 0.095)))
    a.prismatic("drawer", axis="+y", limit=(0.0, 0.5))
    report = check_constraints(a, [])
    v = {v.id: v for v in report.verdicts}["default:clearance:drawer"]
    assert not v.passed and v.severity == "error", v.message
    assert not report.passed


@pytest.mark.slow
def test_the_rates_command_prints_no_false_pass_and_no_false_alarm():
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    out = subprocess.run([sys.executable, str(root / "bench" / "bench_verdicts.py"), "--json"], capture_output=True,
                         text=True, timeout=600, env=dict(os.environ, PYTHONPATH=str(root)), check=True)  # fmt: skip
    totals = json.loads(out.stdout)["totals"]
    assert totals["claims"] >= 190 and totals["wrong"] >= 80
    assert totals["false_passes"] == 0 and totals["false_alarms"] == 0, totals
