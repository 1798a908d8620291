"""Geometric invariants of the checker on random DSL assets (hypothesis)."""

from __future__ import annotations

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from adsl.checks import check_constraints
from adsl.checks.geometry import geometry_of
from adsl.core import Asset, Cube, Sphere, place_on_axis, rotate_shape, stack_shapes
from adsl.evaluate import evaluate

sizes = st.tuples(st.floats(0.05, 0.6), st.floats(0.05, 0.6), st.floats(0.02, 0.3))


def _pile(dims, gap=0.0):
    pile = Asset("Pile")
    pile.attach_part("floor", Cube((2, 2, 0.05), center=(0, 0, 0.025)))
    stack = stack_shapes([Cube(d) for d in dims], axis="+z", gap=gap)
    pile.attach_part("stack", place_on_axis(stack, pile["floor"], axis="+z"))
    return pile


@settings(max_examples=15, deadline=None)
@given(st.lists(sizes, min_size=2, max_size=5))
def test_stacked_boxes_rest_on_each_other(dims):
    checks = [
        {"kind": "supported_by", "a": f"stack/part_{i + 1}", "b": f"stack/part_{i}"} for i in range(len(dims) - 1)
    ]
    checks.append({"kind": "supported_by", "a": "stack/part_0", "b": "floor"})
    report = check_constraints(_pile(dims), checks)
    assert report.passed, report.summary
    assert all(v.passed for v in report.verdicts)


@settings(max_examples=15, deadline=None)
@given(st.lists(sizes, min_size=2, max_size=4), st.floats(0.01, 0.2))
def test_a_gap_in_the_stack_is_measured(dims, gap):
    report = check_constraints(
        _pile(dims, gap=gap), [{"kind": "supported_by", "a": "stack/part_1", "b": "stack/part_0"}]
    )
    v = report.verdicts[-1]
    assert not v.passed and v.measured == pytest.approx(gap, abs=1e-9)
    # the exact drop onto the box below, reachable from the program's scene
    offset = float(v.hint.rsplit("(0.0, 0.0, ", 1)[1].split(")")[0])
    assert v.fix.startswith("scene.move_part('stack/part_1', (0.0, 0.0, ") and v.hint.endswith(v.fix)
    assert offset == pytest.approx(-gap, abs=1e-6)
    assert not report.passed  # the floating boxes also fail the default connected check


@settings(max_examples=15, deadline=None)
@given(st.floats(0.05, 0.5), st.tuples(st.floats(0, 360), st.floats(0, 360), st.floats(0, 360)))
def test_any_rotated_sphere_placed_on_a_slab_rests_on_it(radius, euler):
    scene = Asset("S")
    scene.attach_part("slab", Cube((2, 2, 0.1), center=(0, 0, 0.05)))
    ball = place_on_axis(rotate_shape(Sphere(radius), euler=euler), scene["slab"], axis="+z")
    scene.attach_part("ball", ball)
    report = check_constraints(scene, [{"kind": "supported_by", "a": "ball", "b": "slab"},
                                       {"kind": "contact", "a": "ball", "b": "slab"}])  # fmt: skip
    assert report.passed and all(v.passed for v in report.verdicts), report.summary


@settings(max_examples=25, deadline=None)
@given(st.floats(-0.2, 0.2), st.floats(0.01, 0.5))
def test_symmetry_breaks_exactly_when_a_part_moves_beyond_tol(shift, size):
    pair = Asset("Pair")
    pair.attach_part("left", Cube(size, center=(-1, 0, size / 2)))
    pair.attach_part("right", Cube(size, center=(1 + shift, 0, size / 2)))
    scene = evaluate(pair)
    tol = geometry_of(scene).tol
    assume(abs(abs(shift) - tol) > 1e-9)
    (v,) = check_constraints(scene, [{"kind": "symmetric", "part": "*", "plane": "x", "about": 0.0}],
                             defaults=False).verdicts  # fmt: skip
    assert v.passed == (abs(shift) < tol)
    if not v.passed:
        assert v.measured == pytest.approx(abs(shift), rel=1e-6)
