"""Physics checks in MuJoCo: sim_stands, sim_joint, sim_contains."""

from __future__ import annotations

import glob
import os
import re
import runpy
import sys

import pytest

from adsl import Asset, Cube, Cylinder, Sphere
from adsl.checks import check_constraints
from adsl.evaluate import evaluate

# slow: MuJoCo settles every example: 7-45 s a test
pytestmark = pytest.mark.slow

pytest.importorskip("mujoco")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = sorted(glob.glob(os.path.join(ROOT, "examples", "*.py")))
CABINET = os.path.join(ROOT, "examples", "cabinet.py")


def _verdict(scene, constraint):
    (verdict,) = check_constraints(scene, [constraint], defaults=False).verdicts
    return verdict


@pytest.fixture(scope="module")
def cabinet():
    return evaluate(runpy.run_path(CABINET)["scene"])


def test_cabinet_stands_and_every_joint_moves(cabinet):
    stands = _verdict(cabinet, {"kind": "sim_stands"})
    assert stands.passed, stands.message
    assert stands.measured[0] < 1.0
    joints = _verdict(cabinet, {"kind": "sim_joint"})
    assert joints.passed, joints.message
    assert "all 4 joints" in joints.message


def test_ball_rests_in_the_open_drawer_and_the_compartment(cabinet):
    drawer = _verdict(cabinet, {"kind": "sim_contains", "part": "drawer_upper/box", "at": {"drawer_upper": 0.25}})
    assert drawer.passed, drawer.message
    assert drawer.measured[2] == pytest.approx(0.271 + 0.02, abs=2e-3)  # on the drawer's floor
    shelf = _verdict(
        cabinet, {"kind": "sim_contains", "part": "middle", "mode": "on", "at": {"door_left": 1.5, "door_right": 1.5}}
    )
    assert shelf.passed, shelf.message


def test_a_closed_drawer_keeps_the_ball_out(cabinet):
    """Closed, the drawer sits under the board: the ball lands on the board above, not in the drawer."""
    closed = _verdict(cabinet, {"kind": "sim_contains", "part": "drawer_upper/box", "drop": (0.0, -0.05, 0.6)})
    assert not closed.passed
    assert "middle" in closed.message and closed.hint


def _wrong_hinge_cabinet():
    source = open(CABINET).read()
    right = 'cabinet.revolute("door_left", axis="-z", origin=(-W / 2 + GAP, FRONT_Y, 0)'
    assert right in source
    ns: dict = {}
    exec(
        compile(
            source.replace(right, 'cabinet.revolute("door_left", axis="-z", origin=(-GAP, FRONT_Y, 0)'),
            "cabinet_wrong_hinge.py",
            "exec",
        ),
        ns,
    )
    return evaluate(ns["scene"])


def test_door_hinged_on_the_wrong_edge_jams_against_the_carcass():
    verdict = _verdict(_wrong_hinge_cabinet(), {"kind": "sim_joint", "name": "door_left"})
    assert not verdict.passed
    assert "jams" in verdict.message and "door_left/panel against " in verdict.message
    carcass = {"side_left", "top", "middle", "back"}
    assert carcass & set(verdict.parts), verdict.parts
    assert "hinge" in verdict.hint


def test_the_wheels_of_a_cart_turn_through_their_range_on_a_stand():
    """Driving one wheel of a cart standing on the floor rolls and turns the cart against its other
    wheels; it used to stall short of a target and blame the floor."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from _sim_programs import cart

    verdict = _verdict(evaluate(cart()), {"kind": "sim_joint", "name": "wheel_*"})
    assert verdict.passed, verdict.message
    assert "on a stand" in verdict.message and "floor (deepest" not in verdict.message


def test_a_too_weak_lid_servo_gets_the_effort_that_lifts_it():
    """The hint names an effort; applied, the check passes. (It used to be replaced by a note blaming
    the collision mode, since the exact sweep finds no collision: nothing was touching.)"""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from _sim_programs import hinged_box

    weak = _verdict(evaluate(hinged_box(effort=0.2)), {"kind": "sim_joint", "name": "lid"})
    assert not weak.passed and "too weak" in weak.message, weak.message
    assert "collision" not in weak.message + weak.hint, weak.hint
    effort = float(re.search(r"effort=([0-9.]+)", weak.hint).group(1))
    assert 0.2 < effort < 3, weak.hint  # the lid's weight on its 0.1 m lever is about 0.5 N*m
    fixed = _verdict(evaluate(hinged_box(effort=effort)), {"kind": "sim_joint", "name": "lid"})
    assert fixed.passed, fixed.message


def _bay_with_drawer(width: float):
    """A 0.4 m wide bay between two side panels and a drawer box ``width`` wide sliding out -y."""
    bay = Asset("bay", material="wood")
    bay.attach_part("bottom", Cube((0.44, 0.4, 0.02), center=(0, 0, 0.01)))
    for name, x in (("side_left", -0.21), ("side_right", 0.21)):
        bay.attach_part(name, Cube((0.02, 0.4, 0.2), center=(x, 0, 0.12)))
    drawer = Asset("drawer", material="wood")
    drawer.attach_part("floor", Cube((width, 0.36, 0.01), center=(0, 0, 0.025)))
    for name, x in (("left", -width / 2 + 0.005), ("right", width / 2 - 0.005)):
        drawer.attach_part(name, Cube((0.01, 0.36, 0.1), center=(x, 0, 0.08)))
    drawer.attach_part("front", Cube((0.44, 0.02, 0.2), center=(0, -0.21, 0.12)))
    bay.attach_part("drawer", drawer)
    bay.prismatic("drawer", axis="-y", limit=(0.0, 0.25))
    return evaluate(bay)


def test_joint_clearance_says_a_drawer_is_built_into_its_bay():
    """joint_clearance judges only new overlap, so it passes a drawer wider than its bay: its message
    said "without hitting anything" and nothing more."""
    wide = _verdict(_bay_with_drawer(0.404), {"kind": "joint_clearance", "name": "drawer"})
    assert wide.passed and "already overlap at rest" in wide.message and "side_" in wide.message, wide.message
    fits = _verdict(_bay_with_drawer(0.4), {"kind": "joint_clearance", "name": "drawer"})
    assert fits.passed and "already overlap" not in fits.message, fits.message


def test_a_drawer_built_into_its_bay_jams_and_the_hint_clears_it():
    """The file excludes a drawer's contacts with its carcass, so a simulator slides it through the
    side panels; sim_joint passed a drawer 2 mm into each (it counted only contacts deeper than 3 mm)."""
    wide = _verdict(_bay_with_drawer(0.404), {"kind": "sim_joint", "name": "drawer"})
    assert not wide.passed and "already presses" in wide.message, wide.message
    assert {"side_left", "side_right"} <= set(wide.parts), wide.parts
    assert "collision" not in wide.message + wide.hint, wide.message  # real solids overlap: not the shapes
    depth = float(re.search(r"built ([0-9.]+) into", wide.hint).group(1))
    assert depth == pytest.approx(0.002, abs=2e-4)
    fixed = _verdict(_bay_with_drawer(0.404 - 2 * depth), {"kind": "sim_joint", "name": "drawer"})
    assert fixed.passed, fixed.message


def test_a_ball_on_the_floor_board_says_why_inside_fails_and_the_hint_passes():
    """Named by its floor board alone, an open box holds the ball above that board's top: the verdict
    said only where the ball was, resting on that very board, and failed."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from _sim_programs import hinged_box

    box = evaluate(hinged_box())
    board = _verdict(box, {"kind": "sim_contains", "part": "floor"})
    assert not board.passed and "not below the top of floor" in board.message, board.message
    assert "name the whole container" in board.hint and "mode='on'" in board.hint
    assert _verdict(box, {"kind": "sim_contains", "part": ".", "at": {"lid": 1.8}}).passed
    assert _verdict(box, {"kind": "sim_contains", "part": "floor", "mode": "on"}).passed
    closed = _verdict(box, {"kind": "sim_contains", "part": "."})
    assert not closed.passed and "resting on lid" in closed.message and "pass at=" in closed.hint


def test_a_lid_hinged_on_the_wrong_edge_jams_with_the_exact_repair():
    """The jam's hint was prose ('check the hinge edge and axis sign'); the exact sweep knows the fix."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from _sim_programs import hinged_box

    box = hinged_box(hinge="front")
    wrong = _verdict(evaluate(box), {"kind": "sim_joint", "name": "lid"})
    assert not wrong.passed and "jams" in wrong.message and "lid against front" in wrong.message
    assert "axis='+x'" in wrong.hint and wrong.fix, wrong.hint
    exec(wrong.fix, {"scene": box})  # the fix edits the program's scene in place
    assert _verdict(evaluate(box), {"kind": "sim_joint", "name": "lid"}).passed


def test_a_wheel_turning_about_the_wrong_axis_gets_its_axle_as_the_fix():
    """A wheel turning about y sweeps into the deck; the hint said to move the hinge line (no fix)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from _sim_programs import cart

    wrong = cart(axis="+y")
    for kind in ("joint_clearance", "sim_joint"):
        v = _verdict(evaluate(wrong), {"kind": kind, "name": "wheel_0"})
        assert not v.passed and "axis='+x'" in v.hint and v.fix, (kind, v.hint)
    every = _verdict(evaluate(wrong), {"kind": "sim_joint", "name": "wheel_*"})
    assert every.fix.count(".axis = (1.0, 0.0, 0.0)") == 4, every.fix  # one statement per wheel
    exec(every.fix, {"scene": wrong})
    fixed = evaluate(wrong)
    assert _verdict(fixed, {"kind": "sim_joint", "name": "wheel_*"}).passed
    assert _verdict(fixed, {"kind": "joint_clearance", "name": "wheel_0"}).passed


def test_a_bad_field_of_a_kind_without_required_fields_reads_right():
    block = Asset("block")
    block.attach_part("cube", Cube(0.1, center=(0, 0, 0.05)))
    v = _verdict(evaluate(block), {"kind": "sim_stands", "max_tilt_deg": 0})  # it said "needs ; optional: ..."
    assert "sim_stands has only optional fields: max_tilt_deg, max_shift, seconds" in v.hint, v.hint


def _lamp(base_radius: float, head: float):
    lamp = Asset("lamp")
    lamp.attach_part("base", Cylinder(base_radius, height=0.02, center=(0, 0, 0.01), material="plastic"))
    lamp.attach_part("post", Cylinder(0.01, height=0.5, center=(0, 0, 0.27), material="aluminium"))
    lamp.attach_part("arm", Cube((head, 0.02, 0.02), center=(head / 2, 0, 0.53), material="steel"))
    lamp.attach_part("shade", Sphere(0.06, center=(head, 0, 0.48), material="steel"))
    return evaluate(lamp)


def test_top_heavy_lamp_fails_sim_stands_and_stable():
    heavy = _lamp(0.06, 0.35)
    stands = _verdict(heavy, {"kind": "sim_stands"})
    assert not stands.passed and "tips over" in stands.message and "+x" in stands.message
    assert not _verdict(heavy, {"kind": "stable"}).passed
    fine = _lamp(0.2, 0.1)
    assert _verdict(fine, {"kind": "sim_stands"}).passed
    assert _verdict(fine, {"kind": "stable"}).passed


@pytest.mark.parametrize("path", EXAMPLES, ids=[os.path.basename(p)[:-3] for p in EXAMPLES])
def test_every_example_that_is_stable_stands_in_mujoco(path):
    scene = evaluate(runpy.run_path(path)["scene"])
    if not _verdict(scene, {"kind": "stable"}).passed:
        pytest.skip("its stable check fails")
    stands = _verdict(scene, {"kind": "sim_stands"})
    assert stands.passed, stands.message


def test_bad_physics_constraints_are_named(cabinet):
    report = check_constraints(
        cabinet,
        [{"kind": "sim_contains"}, {"kind": "sim_joint", "name": "drawr"}, {"kind": "sim_stands", "max_tilt_deg": -1}],
        defaults=False,
    )
    invalid, missing, negative = report.verdicts
    assert invalid.kind == "invalid" and "part" in invalid.message
    assert not missing.passed and "drawer" in missing.message
    assert negative.kind == "invalid" and "max_tilt_deg" in negative.message


def test_a_jammed_door_with_nan_limits_does_not_pass():
    """NaN limits made every |q - target| > tol comparison false: a jammed door passed."""
    import dataclasses
    import math

    scene = _wrong_hinge_cabinet()
    forged = dataclasses.replace(
        scene,
        joints=tuple(
            dataclasses.replace(j, limit=(math.nan, math.nan)) if j.name == "door_left" else j for j in scene.joints
        ),
    )
    verdict = _verdict(forged, {"kind": "sim_joint", "name": "door_left"})
    assert not verdict.passed, verdict.message
    assert "limit" in verdict.message


def _old_export(xml: bytes) -> bytes:
    """What the MJCF exporter wrote before joint dynamics and contact excludes: no
    parent excludes, joint damping critical for a 2 Hz servo (armature 0.01 added
    to the load), no joint friction, servo gains without kv or a force limit."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    root.remove(root.find("contact"))
    ET.SubElement(root.find("default"), "joint", armature="0.01")
    omega = 2 * 3.141592653589793 * 2.0
    load = {}
    for act in root.iter("position"):  # the exported kp is the load times the new servo's omega^2
        load[act.get("joint")] = float(act.get("kp")) / (2 * 3.141592653589793 * 10.0) ** 2 + 0.01
        act.set("kp", repr(load[act.get("joint")] * omega**2))
        del act.attrib["kv"], act.attrib["forcerange"]
    for joint in root.iter("joint"):
        if joint.get("name") in load:
            joint.set("damping", repr(2 * load[joint.get("name")] * omega))
            del joint.attrib["frictionloss"]
    return ET.tostring(root)


@pytest.mark.slow
@pytest.mark.parametrize("example", ["cabinet", "propeller_plane"])
def test_the_joint_check_fails_the_old_export_and_passes_the_new(example, monkeypatch):
    """The check loads the file the exporter writes: under the old export settings the
    drawers and the propeller lock on friction against their carcass, as in a user's MuJoCo."""
    from adsl.export import mjcf

    scene = evaluate(runpy.run_path(os.path.join(ROOT, "examples", f"{example}.py"))["scene"])
    new = _verdict(scene, {"kind": "sim_joint"})
    assert new.passed, new.message
    writer = mjcf.mjcf_xml
    monkeypatch.setattr(mjcf, "mjcf_xml", lambda *a, **k: _old_export(writer(*a, **k)))
    old = _verdict(scene, {"kind": "sim_joint"})
    assert not old.passed, old.message
    assert "jams" in old.message or "too weak" in old.message
