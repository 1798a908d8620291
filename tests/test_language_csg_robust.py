"""Property tests (hypothesis): booleans whose operands share faces stay exact
when rotated, whether the boolean or its operands are rotated, and whether or
not the boolean was evaluated before the rotation.

The expected answers are computed without the geometry kernel: boxes on a
0.25 grid split space into grid cells, every cell is wholly in or out of the
true result, so the result's corners, bounds and surface area are exact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from adsl import *
from adsl.evaluate import evaluate
from adsl.transforms import rotation_matrix

FAST = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)
OPS = {
    "difference": boolean_difference,
    "intersection": boolean_intersection,
    "union": boolean_union,
    "xor": boolean_xor,
}

quarter = st.integers(-4, 3).map(lambda i: i * 0.25)
extent = st.integers(1, 4).map(lambda i: i * 0.25)
angles = st.floats(-180.0, 180.0) | st.sampled_from([30.0, 45.0, 60.0, 90.0, 120.0, 180.0])
axes = st.sampled_from(["+x", "+y", "+z", "-x", "-y", "-z"]) | st.tuples(
    st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)
).filter(lambda v: math.hypot(*v) > 0.1)
centers = st.tuples(quarter, quarter, quarter)


@st.composite
def boxes(draw):
    lo = np.array(draw(st.tuples(quarter, quarter, quarter)))
    return ("box", lo, lo + np.array(draw(st.tuples(extent, extent, extent))))


@st.composite
def expressions(draw):
    """A boolean of 2-3 grid boxes, sometimes inside a second boolean with one more box.

    The outer boolean is never an intersection: intersecting a union of face-touching
    boxes with a box that touches their inner faces leaves a fold in the kernel's result
    even without any rotation (a manifold3d limitation this module does not claim to fix).
    """
    tree = (draw(st.sampled_from(sorted(OPS))), draw(st.lists(boxes(), min_size=2, max_size=3)))
    if draw(st.booleans()):
        outer = [tree, draw(boxes())]
        op = draw(st.sampled_from(sorted(set(OPS) - {"intersection"})))
        tree = (op, outer if draw(st.booleans()) else outer[::-1])
    return tree


def _leaves(tree):
    return [tree] if tree[0] == "box" else [b for child in tree[1] for b in _leaves(child)]


def _inside(tree, points: np.ndarray) -> np.ndarray:
    """Which points (cell centres: never on a face) the true solid contains."""
    if tree[0] == "box":
        return np.all((points > tree[1]) & (points < tree[2]), axis=-1)
    kids = [_inside(child, points) for child in tree[1]]
    if tree[0] == "union":
        return np.any(kids, axis=0)
    if tree[0] == "intersection":
        return np.all(kids, axis=0)
    if tree[0] == "xor":
        return np.sum(kids, axis=0) % 2 == 1
    return kids[0] & ~np.any(kids[1:], axis=0)


def _cells(tree):
    """Grid lines along each axis and the in/out flag of every cell between them."""
    lines = [np.unique([c for b in _leaves(tree) for c in (b[1][k], b[2][k])]) for k in range(3)]
    mids = np.meshgrid(*[(x[1:] + x[:-1]) / 2 for x in lines], indexing="ij")
    return lines, _inside(tree, np.stack(mids, axis=-1))


def _exact_corners(lines, inside) -> np.ndarray:
    """Every corner of every cell of the true solid (its vertices among them)."""
    idx = np.argwhere(inside)
    return np.array([[lines[k][i[k] + o[k]] for k in range(3)]
                     for i in idx for o in np.ndindex(2, 2, 2)])  # fmt: skip


def _exact_area(lines, inside) -> float:
    """Surface area of the true solid: the cell faces between in and out."""
    padded = np.pad(inside, 1).astype(int)
    steps = [np.diff(x) for x in lines]
    total = 0.0
    for k in range(3):
        flips = np.diff(padded, axis=k) != 0
        flips = flips[tuple(slice(None) if j == k else slice(1, -1) for j in range(3))].sum(axis=k)
        a, b = (j for j in range(3) if j != k)
        total += float((flips * np.multiply.outer(steps[a], steps[b])).sum())
    return total


def _build(tree, place):
    if tree[0] == "box":
        return place(Cube(tuple(tree[2] - tree[1]), center=tuple((tree[1] + tree[2]) / 2)))
    return OPS[tree[0]](*[_build(child, place) for child in tree[1]])


def _mesh_area(shape) -> float:
    part = evaluate(shape).parts[0]
    tri = part.vertices[part.faces]
    return float(np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum() / 2)


def _rotated(tree, axis, angle, center, where: str):
    def turn(shape):
        return rotate_shape(shape, axis, angle, center=center)

    return turn(_build(tree, lambda s: s)) if where == "boolean" else _build(tree, turn)


@pytest.mark.slow
@FAST
@given(expressions(), axes, angles, centers, st.sampled_from(["boolean", "operands"]))
def test_rotated_coplanar_boolean_has_the_exact_bounds_and_surface(tree, axis, angle, center, where):
    lines, inside = _cells(tree)
    assume(inside.any())
    m = np.asarray(rotation_matrix(axis, angle, center))
    corners = _exact_corners(lines, inside) @ m[:3, :3].T + m[:3, 3]
    shape = _rotated(tree, axis, angle, center, where)
    lo, hi = shape_aabb(shape)
    # a zero-thickness fin left by the kernel sticks out of the true box
    np.testing.assert_allclose(lo, corners.min(axis=0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(hi, corners.max(axis=0), rtol=0, atol=1e-9)
    # and adds its area twice, even where it stays inside the box
    assert math.isclose(_mesh_area(shape), _exact_area(lines, inside), rel_tol=1e-9)


@pytest.mark.slow
@FAST
@given(expressions(), axes, angles, centers)
def test_rotating_before_or_after_the_first_evaluation_gives_the_same_solid(tree, axis, angle, center):
    assume(_cells(tree)[1].any())
    evaluated_first = _build(tree, lambda s: s)
    shape_aabb(evaluated_first)  # caches the solid, so the rotation maps it
    after = rotate_shape(evaluated_first, axis, angle, center=center)
    before = _rotated(tree, axis, angle, center, "boolean")
    assert np.array_equal(shape_aabb(after), shape_aabb(before))
    assert math.isclose(_mesh_area(after), _mesh_area(before), rel_tol=1e-12)


def _half_cylinder_support(d: np.ndarray) -> float:
    """Support value of {x <= 0} of Cylinder(0.5, height=1) along local ``d``."""
    a, b, c = d
    disc = 0.5 * math.hypot(a, b) if a <= 0 else 0.5 * abs(b)
    return disc + 0.5 * abs(c)


@pytest.mark.slow
@FAST
@given(axes, angles, st.sampled_from(["boolean", "operands"]))
def test_rotated_half_cylinder_is_within_its_tessellation_of_the_true_box(axis, angle, where):
    # the cutting box shares both cap planes with the cylinder
    def build(turn):
        return boolean_difference(turn(Cylinder(0.5, height=1)), turn(Cube((1, 1.2, 1), center=(0.5, 0, 0))))

    def turn(shape):
        return rotate_shape(shape, axis, angle, center=(0, 0, 0))

    shape = turn(build(lambda s: s)) if where == "boolean" else build(turn)
    r = np.asarray(rotation_matrix(axis, angle))[:3, :3]
    hi = np.array([_half_cylinder_support(r.T @ e) for e in np.eye(3)])
    lo = -np.array([_half_cylinder_support(-r.T @ e) for e in np.eye(3)])
    box_lo, box_hi = shape_aabb(shape)
    deviation = evaluate(shape).parts[0].deviation
    # the mesh is inscribed: never outside the true box, short of it by at most the deviation
    assert np.all(box_hi <= hi + 1e-9) and np.all(box_lo >= lo - 1e-9)
    assert np.all(hi - box_hi <= deviation + 1e-9) and np.all(box_lo - lo <= deviation + 1e-9)


def test_audit_examples_have_no_fin():
    cut = boolean_difference(Cube(1), Cube(1, center=(0.5, 0, 0)))
    lo, hi = shape_aabb(rotate_shape(cut, "+z", 90, center=(0, 0, 0)))
    np.testing.assert_allclose([lo, hi], [[-0.5, -0.5, -0.5], [0.5, 0.0, 0.5]], atol=1e-12)
    turned = [rotate_shape(c, "+z", 30, center=(0, 0, 0)) for c in (Cube(1), Cube(1, center=(0.5, 0, 0)))]
    hi_y = shape_aabb(boolean_difference(*turned))[1][1]
    assert math.isclose(hi_y, 0.5 * math.cos(math.radians(30)), rel_tol=1e-12)  # corner (0, 0.5) turned
