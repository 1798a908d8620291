"""drop_onto: a shape slid along a direction rests on the real surface of a
target (rotated, sloped, curved, concave), touching without overlapping;
clear errors when it never would; the checks' hints offer it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from manifold3d import Manifold, OpType

import adsl
from adsl import *
from adsl.checks import check_constraints
from adsl.evaluate import evaluate
from adsl.meshes import manifold_from_mesh

FAST = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def solid(shape) -> Manifold:
    pieces = [manifold_from_mesh(p.vertices, p.faces) for p in evaluate(shape).parts]
    return Manifold.batch_boolean(pieces, OpType.Add) if len(pieces) > 1 else pieces[0]


def overlap(a, b, shift=(0, 0, 0)) -> float:
    return (solid(a).translate(tuple(shift)) ^ solid(b)).volume()


def board(angle=20.0):
    return rotate_shape(Cube((1.0, 0.5, 0.05), center=(0, 0, 1)), "y", angle)


def test_a_ball_rests_on_a_sloped_board_at_its_real_surface():
    slope = board()
    ball = drop_onto(Sphere(0.1, center=(0.2, 0, 2)), slope)
    n = np.array([math.sin(math.radians(20)), 0, math.cos(math.radians(20))])
    top = np.array([0, 0, 1.0]) + 0.025 * n  # a point of the board's top face
    part = evaluate(ball).parts[0]
    # the mesh touches the plane exactly; the true sphere is within its tessellation of it
    assert abs(((part.vertices - top) @ n).min()) < 1e-12
    assert abs((shape_center(ball) - top) @ n - 0.1) <= part.deviation
    assert shape_center(ball)[:2] == pytest.approx([0.2, 0.0], abs=1e-15)  # moved along z only
    # place_on_axis, box-based, leaves it hovering far above the slope
    boxed = place_on_axis(Sphere(0.1, center=(0.2, 0, 2)), slope, axis="+z")
    assert (shape_center(boxed) - top) @ n > 0.2


def test_crossed_edges_touch_where_no_vertex_does():
    # two square bars turned onto their edges, crossing: the first contact is edge on edge
    upper = rotate_shape(Cube((1, 0.1, 0.1), center=(0, 0, 2)), "x", 45)
    lower = rotate_shape(Cube((0.1, 1, 0.1), center=(0, 0, 0)), "y", 45)
    rest = drop_onto(upper, lower)
    assert shape_min(rest)[2] == pytest.approx(0.05 * math.sqrt(2), abs=1e-12)
    assert overlap(rest, lower) < 1e-12 and overlap(rest, lower, (0, 0, -1e-4)) > 0


def test_a_ring_settles_on_a_cone_and_a_ball_falls_into_a_cup():
    ring = drop_onto(Torus(0.2, 0.03, (0, 0, 2)), Cone(0.5, 0.0, height=0.5))
    # the tube's circle (radius 0.03 about r = 0.2) touches the slant z = 0.25 - r
    assert shape_center(ring)[2] == pytest.approx(0.05 + 0.03 * math.sqrt(2), abs=2e-4)
    cup = boolean_union(
        Tube(0.3, 0.25, height=0.4, center=(0, 0, 0.2)), Cylinder(0.3, height=0.05, center=(0, 0, 0.025))
    )
    ball = drop_onto(Sphere(0.1, center=(0, 0, 1)), cup)
    assert shape_min(ball)[2] == pytest.approx(0.05, abs=1e-12)  # the floor, not the rim
    wide = drop_onto(Sphere(0.4, center=(0, 0, 1)), cup)
    assert shape_min(wide)[2] > 0.3  # too wide for the opening: it sits on the rim


def test_upward_sideways_offsets_and_backing_out():
    slope = board()
    strut = drop_onto(Cube(0.1, center=(0.3, 0, 0)), slope, axis="+z")
    # the strut's top corner at x = 0.35 meets the underside, which descends with x
    n = np.array([math.sin(math.radians(20)), 0, math.cos(math.radians(20))])
    under = np.array([0, 0, 1.0]) - 0.025 * n
    corner = np.array([0.35, 0.0, shape_max(strut)[2]])
    assert abs((corner - under) @ n) < 1e-12
    wall = Cube((0.1, 2, 2), center=(2, 0, 0))
    pushed = drop_onto(Capsule(0.1, height=0.5, center=(0, 0, 0.3)), wall, axis=(1, 0, 0))
    assert shape_max(pushed)[0] == pytest.approx(1.95, abs=1e-12)
    gap = drop_onto(Cube(0.2, center=(0, 0, 1)), Cube((1, 1, 0.1)), offset=0.01)
    assert shape_min(gap)[2] == pytest.approx(0.06, abs=1e-12)
    sunk = drop_onto(Cube(0.2, center=(0, 0, 1)), Cube((1, 1, 0.1)), offset=-0.01)
    assert shape_min(sunk)[2] == pytest.approx(0.04, abs=1e-12)
    # started half inside the slab: it backs out to rest on top, not below it
    out = drop_onto(Cube(0.2, center=(0, 0, 0.05)), Cube((1, 1, 0.1)))
    assert shape_min(out)[2] == pytest.approx(0.05, abs=1e-12)
    original = Sphere(0.1, center=(0.2, 0, 2))
    drop_onto(original, slope)
    assert shape_center(original)[2] == 2  # a copy moved; the input stays


@st.composite
def rotated_boxes(draw, z):
    size = tuple(draw(st.floats(0.1, 0.6)) for _ in range(3))
    axis = tuple(draw(st.floats(-1, 1)) for _ in range(3))
    if math.hypot(*axis) < 0.1:
        axis = (0, 0, 1)
    xy = (draw(st.floats(-0.1, 0.1)), draw(st.floats(-0.1, 0.1)))
    return rotate_shape(Cube(size, center=(*xy, z)), axis, draw(st.floats(-180, 180)))


@FAST
@given(rotated_boxes(2.0), rotated_boxes(0.0), st.sampled_from(["-z", (0.3, 0.2, -1.0)]))
def test_dropped_rotated_boxes_touch_without_overlapping(shape, target, axis):
    d = parse_axis(axis)
    shape = translate_shape(shape, (2 * d[0] / d[2], 2 * d[1] / d[2], 0))  # on course for the target
    rest = drop_onto(shape, target, axis=axis)
    moved = shape_center(rest) - shape_center(shape)
    assert np.linalg.norm(np.cross(moved, d)) < 1e-12  # along the axis only
    scale = min(np.prod(shape_size(shape)), np.prod(shape_size(target)))
    assert overlap(rest, target) <= 1e-9 * scale
    assert overlap(rest, target, 1e-5 * d) > 0  # a hair further and they overlap: in contact
    assert solid(rest).min_gap(solid(target), 1.0) < 1e-9


def test_a_strip_dropped_onto_a_lying_cylinder_touches_its_ridge():
    """Issue 24: the strip's corners meet the curve late; its face meets the ridge first."""
    cylinder = Cylinder(0.1, height=0.4, axis="x", center=(0, 0, 0.1))
    rest = drop_onto(Cube((0.3, 0.01, 0.18), center=(0, 0.5, 0.1)), cylinder, axis="-y")
    assert abs(shape_min(rest)[1] - 0.1) < 1e-9
    assert overlap(rest, cylinder) == 0.0
    assert overlap(rest, cylinder, (0, -1e-5, 0)) > 0


def _target(kind: str, size: float, tilt: float):
    """Curved (lying cylinder, sphere, torus), tilted (a board) and concave (a bowl, a U-channel) targets."""
    shape = {
        "lying_cylinder": lambda: Cylinder(size, height=1.0, axis="x"),
        "sphere": lambda: Sphere(size),
        "torus": lambda: Torus(size, size / 3, axis="z"),
        "board": lambda: Cube((1.0, 0.6, 0.05)),
        "bowl": lambda: boolean_difference(
            Sphere(size),
            Sphere(0.8 * size, center=(0, 0, 0.3 * size)),
            Cube((3 * size,) * 3, center=(0, 0, 1.5 * size)),
        ),
        "channel": lambda: boolean_difference(
            Cube((1.0, 3 * size, size)), Cylinder(size, height=1.2, axis="x", center=(0, 0, size / 2))
        ),
    }[kind]()
    return rotate_shape(shape, "x", tilt, center=(0, 0, 0))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(["lying_cylinder", "sphere", "torus", "board", "bowl", "channel"]),
    st.floats(0.1, 0.3),
    st.floats(-35, 35),
    st.tuples(st.floats(0.05, 0.5), st.floats(0.005, 0.05), st.floats(0.05, 0.4)),
    st.floats(-0.08, 0.08),
    st.floats(-60, 60),
    st.sampled_from(["-z", "-y", (0.2, -0.1, -1.0)]),
)
def test_drop_onto_curved_tilted_and_concave_targets_touches_with_zero_overlap(kind, size, tilt, strip, x, turn, axis):
    """Flat strips and slabs (their corners or edges reach the target before
    any of its vertices is under them) end touching: no overlap volume, and a
    hair further along the axis they would overlap."""
    target = _target(kind, size, tilt)
    d = parse_axis(axis)
    slab = rotate_shape(Cube(strip), "z", turn)
    start = translate_shape(slab, tuple(np.array([x, 0.0, 0.0]) - 2.0 * d))  # 2 m back along the axis
    try:
        rest = drop_onto(start, target, axis=axis)
    except ValueError as exc:  # it may pass beside or through the target: then it must say so
        assert "never touches" in str(exc)
        return
    scale = min(np.prod(shape_size(start)), np.prod(shape_size(target)))
    assert overlap(rest, target) <= 1e-9 * scale
    assert overlap(rest, target, 1e-5 * d) > 0
    assert solid(rest).min_gap(solid(target), 1.0) < 1e-9


def test_curved_on_curved_touches_where_smooth_edges_cross():
    rest = drop_onto(Capsule(0.05, height=0.4, axis="x", center=(0.1, 0.05, 1)), Torus(0.3, 0.1, axis="y"))
    ring = Torus(0.3, 0.1, axis="y")
    assert overlap(rest, ring) < 5e-12  # the meshes touch without overlapping (kernel noise: ~1e-12 m^3)...
    assert overlap(rest, ring, (0, 0, -1e-5)) > 0  # ...and a hair lower they would


@pytest.mark.parametrize("call, error, text", [
    ("drop_onto(Sphere(0.1, center=(3, 0, 1)), board())", ValueError,
     r"drop_onto: 'Sphere' moving along '-z' never touches 'Cube': seen along the axis their outlines do not "
     r"overlap \(shape vs target: x \[2\.9, 3\.1\] vs \[-0\.4784, 0\.4784\]; y .*align_centers"),
    ("drop_onto(Sphere(0.1, center=(0, 0, -1)), board())", ValueError,
     r"never touches 'Cube': the target is behind it \(it would touch moving the other way, axis='\+z'\)"),
    ("drop_onto(Sphere(0.1), board(), axis='down')", ValueError, r"drop_onto: axis .*did you mean '-z'"),
    ("drop_onto(Sphere(0.1), board(), axis=(0, 0, 0))", ValueError, r"drop_onto: axis must be a non-zero direction"),
    ("drop_onto(Sphere(0.1), board(), offset='1cm')", TypeError, r"drop_onto: offset must be a number, got '1cm'"),
    ("drop_onto(Sphere(0.1), Asset('Empty'))", ValueError, r"drop_onto: target 'Empty' has no geometry"),
    ("drop_onto(Sphere(0.1), (0, 0, 0))", TypeError, r"drop_onto"),
    ("drop_onto(room['ball'], room)", ValueError, r"drop_onto: the target 'Room' contains the shape 'Sphere' itself"),
])  # fmt: skip
def test_bad_calls_say_what_is_wrong(call, error, text):
    with pytest.raises(error, match=text):
        room = Asset("Room")
        room.attach_part("floor", Cube((2, 2, 0.1)))
        room.attach_part("ball", Sphere(0.1, center=(0, 0, 1)))
        eval(call, {**vars(adsl), "board": board, "room": room})


def test_the_checks_offer_drop_onto_for_a_part_over_a_slope():
    scene = Asset("Scene")
    scene.attach_part("ramp", board())
    scene.attach_part("ball", place_on_axis(Sphere(0.1, center=(0.2, 0, 2)), scene["ramp"], axis="+z"))
    report = check_constraints(
        scene,
        [{"kind": "contact", "a": "ball", "b": "ramp"}, {"kind": "supported_by", "a": "ball", "b": "ramp"}],
        defaults=False,
    )
    hints = [v.hint for v in report.verdicts if not v.passed]
    assert len(hints) == 2 and all("drop_onto(ball, ramp, axis='-z')" in h for h in hints), hints
    fixed = Asset("Scene")
    fixed.attach_part("ramp", board())
    fixed.attach_part("ball", drop_onto(Sphere(0.1, center=(0.2, 0, 2)), fixed["ramp"]))
    report = check_constraints(fixed, [{"kind": "contact", "a": "ball", "b": "ramp"}], defaults=False)
    assert all(v.passed for v in report.verdicts), report
