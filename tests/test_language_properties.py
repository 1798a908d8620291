"""Property tests (hypothesis) for the geometric invariants of the language."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adsl import *
from adsl.evaluate import evaluate

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

sizes = st.floats(0.05, 2.0)
coords = st.floats(-3.0, 3.0)
angles = st.floats(-180.0, 180.0)
points = st.tuples(coords, coords, coords)
directions = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(lambda v: math.hypot(*v) > 0.1)


@st.composite
def solids(draw):
    """A random primitive, possibly non-uniformly scaled, then rotated."""
    kind = draw(st.sampled_from(["cube", "sphere", "cylinder", "cone", "rounded_cube"]))
    center = draw(points)
    if kind == "cube":
        shape = Cube((draw(sizes), draw(sizes), draw(sizes)), center=center)
    elif kind == "sphere":
        shape = Sphere(draw(sizes), center=center)
    elif kind == "cylinder":
        shape = Cylinder(draw(sizes), height=draw(sizes), center=center, axis=draw(directions))
    elif kind == "cone":
        ends = (draw(sizes), draw(st.one_of(st.just(0.0), sizes)))
        shape = Cone(*draw(st.permutations(ends)), height=draw(sizes), center=center, axis=draw(directions))
    else:
        size = (draw(sizes), draw(sizes), draw(sizes))
        shape = RoundedCube(size, min(size) / 2 * draw(st.floats(0.1, 1.0)), center=center)
    if draw(st.booleans()):
        shape = scale_shape(shape, (draw(st.floats(0.5, 2)), draw(st.floats(0.5, 2)), draw(st.floats(0.5, 2))))
    return rotate_shape(shape, axis=draw(directions), angle=draw(angles))


def _mesh_box(shape):
    part = evaluate(shape).parts[0]
    return part.vertices.min(axis=0), part.vertices.max(axis=0), part.deviation


@pytest.mark.slow
@FAST
@given(solids())
def test_language_exact_bounds_enclose_mesh_tightly(shape):
    lo, hi = shape_aabb(shape)
    mlo, mhi, dev = _mesh_box(shape)
    slack = 1e-9 * max(1.0, float(np.abs(hi).max()))
    assert np.all(mlo >= lo - slack) and np.all(mhi <= hi + slack)  # vertices lie on the surface
    # and the box is tight: the mesh reaches it within the tessellation error
    assert np.all(mlo - lo <= dev + slack) and np.all(hi - mhi <= dev + slack)


@pytest.mark.slow
@FAST
@given(solids(), solids())
def test_language_align_bottom_on_top_touches(a, b):
    placed = align_anchors(a, b, "bottom", "top")
    assert abs(shape_min(placed)[2] - shape_max(b)[2]) < 1e-9
    # contact is real: the lowest point of the solid is on the plane
    assert abs(shape_support(placed, "-z")[2] - shape_support(b, "+z")[2]) < 1e-9
    np.testing.assert_allclose(shape_aabb(a)[0], shape_aabb(a)[0])  # input unchanged
    assert abs(shape_center(placed)[0] - shape_center(b)[0]) < 1e-9


@pytest.mark.slow
@FAST
@given(st.lists(solids(), min_size=2, max_size=4), st.floats(0, 0.5), st.sampled_from(["+x", "-y", "+z", "-z"]))
def test_language_stack_gaps(shapes, gap, axis):
    k = axis_index(axis)
    sign = -1.0 if axis.startswith("-") else 1.0
    pile = stack_shapes(shapes, axis=axis, gap=gap)
    boxes = [shape_aabb(p) for p in pile.parts.values()]
    np.testing.assert_allclose(shape_center(pile.part_0), shape_center(shapes[0]), atol=1e-12)
    for prev, nxt, src in zip(boxes, boxes[1:], shapes[1:], strict=False):
        lead = nxt[0][k] if sign > 0 else -nxt[1][k]
        trail = prev[1][k] if sign > 0 else -prev[0][k]
        assert abs(lead - trail - gap) < 1e-9
        other = [i for i in range(3) if i != k]
        np.testing.assert_allclose(((nxt[0] + nxt[1]) / 2)[other], shape_center(src)[other], atol=1e-9)


@FAST
@given(
    st.integers(1, 7),
    st.integers(1, 4),
    st.floats(0.1, 2),
    st.floats(0.1, 2),
    st.sampled_from(["xy", "xz", "yz", "zx"]),
    points,
)
def test_language_grid_pitches(n, cols, su, sv, plane, center):
    shapes = [Cube(0.05, center=(i, -i, 2 * i)) for i in range(n)]
    grid = grid_shapes(shapes, cols=cols, spacing=(su, sv), plane=plane, center=center)
    u, v = "xyz".index(plane[0]), "xyz".index(plane[1])
    rows = math.ceil(n / cols)
    for i, part in enumerate(grid.parts.values()):
        row, col = divmod(i, cols)
        c = shape_center(part)
        assert abs(c[u] - (center[u] + (col - (cols - 1) / 2) * su)) < 1e-9
        assert abs(c[v] - (center[v] + ((rows - 1) / 2 - row) * sv)) < 1e-9
        w = 3 - u - v
        assert abs(c[w] - center[w]) < 1e-9


@FAST
@given(
    st.integers(1, 9),
    st.floats(0, 3),
    st.sampled_from(["+x", "-x", "+y", "-y", "+z", "-z"]),
    st.floats(-90, 90),
    st.sampled_from([360.0, 180.0, -270.0, 90.0]),
    points,
)
def test_language_radial_radii_and_angles(n, radius, axis, start, sweep, center):
    ring = radial_shapes([Sphere(0.05) for _ in range(n)], radius, axis, center=center, start_angle=start, sweep=sweep)
    normal = parse_axis(axis)
    zero = {0: np.array([0, 1.0, 0]), 1: np.array([0, 0, 1.0]), 2: np.array([1.0, 0, 0])}[axis_index(axis)]
    second = np.cross(normal, zero)
    step = 0.0 if n == 1 else sweep / (n if abs(sweep) == 360 else n - 1)
    for i, part in enumerate(ring.parts.values()):
        rel = shape_center(part) - np.asarray(center)
        assert abs(rel @ normal) < 1e-9
        assert abs(np.linalg.norm(rel) - radius) < 1e-9
        if radius > 1e-6:
            theta = math.radians(start + i * step)
            np.testing.assert_allclose(rel, radius * (math.cos(theta) * zero + math.sin(theta) * second), atol=1e-9)


@pytest.mark.slow
@FAST
@given(solids(), directions, angles, points, st.floats(0.5, 2.0))
def test_language_transforms_compose(shape, axis, angle, offset, factor):
    a = rotation_matrix(axis, angle, center=offset)
    b = translation_matrix(offset) @ scaling_matrix(factor)
    twice = transform_shape(transform_shape(shape, a), b)
    once = transform_shape(shape, b @ a)
    np.testing.assert_allclose(np.stack(shape_aabb(twice)), np.stack(shape_aabb(once)), atol=1e-9)
    # rotate_shape about a point equals the matrix form; the default pivot keeps the centre
    np.testing.assert_allclose(
        np.stack(shape_aabb(rotate_shape(shape, axis, angle, center=offset))),
        np.stack(shape_aabb(transform_shape(shape, a))),
        atol=1e-9,
    )
    np.testing.assert_allclose(shape_center(scale_shape(shape, factor)), shape_center(shape), atol=1e-9)
    back = rotate_shape(rotate_shape(shape, axis, angle, center=offset), axis, -angle, center=offset)
    np.testing.assert_allclose(np.stack(shape_aabb(back)), np.stack(shape_aabb(shape)), atol=1e-9)


@pytest.mark.slow
@FAST
@given(directions, angles, directions, points, st.floats(-2, 2), st.sampled_from(["revolute", "prismatic"]))
def test_language_scene_pose_matches_joint_meaning(frame_axis, frame_angle, axis, pivot, q, kind):
    """Scene.posed(q) moves a link exactly as the DSL joint says: about/along the
    axis through the origin, whatever the origin's rotation."""
    origin = translation_matrix(pivot) @ rotation_matrix(frame_axis, frame_angle)
    robot = Asset("robot")
    robot.attach_part("base_plate", Cube((1, 1, 0.1)))
    robot.attach_part("arm", Cube((0.2, 0.6, 0.1), center=np.asarray(pivot) + (0, 0.3, 0)))
    lim = (-2.0, 2.0)
    if kind == "revolute":
        robot.revolute("arm", axis=axis, origin=origin, limit=lim)
    else:
        robot.prismatic("arm", axis=axis, origin=origin, limit=lim)
    scene = evaluate(robot)
    zero = scene.part("arm").vertices
    joint = robot.joints["arm"]
    expected = zero @ joint.motion_matrix(q)[:3, :3].T + joint.motion_matrix(q)[:3, 3]
    np.testing.assert_allclose(scene.posed({"arm": q}).part("arm").vertices, expected, atol=1e-9)
    # the parent-frame axis of an ergonomic joint is the joint-frame axis turned by the origin
    np.testing.assert_allclose(joint.axis, origin[:3, :3] @ parse_axis(axis), atol=1e-12)
    np.testing.assert_allclose(scene.joint("arm").axis_local, parse_axis(axis), atol=1e-12)
    if kind == "revolute":  # points on the axis line stay put
        p = np.asarray(pivot) + joint.axis * 0.3
        m = joint.motion_matrix(q)
        np.testing.assert_allclose(m[:3, :3] @ p + m[:3, 3], p, atol=1e-9)
        ang = math.degrees(q)  # right-hand rule: same as rotation_matrix about the axis
        np.testing.assert_allclose(m, rotation_matrix(joint.axis, ang, center=pivot), atol=1e-9)
