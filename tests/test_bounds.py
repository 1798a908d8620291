"""adsl.bounds: exact boxes, anchors and supports, for primitives, booleans and posed joints."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from adsl.core import (
    Asset,
    Cube,
    Sphere,
    boolean_difference,
    rotate_shape,
    shape_aabb,
    shape_anchor,
    shape_bounds_along,
    shape_support,
)
from adsl.errors import DslArgumentError


@settings(max_examples=25, deadline=None)
@given(st.floats(-180, 180), st.floats(0.1, 2.0))
def test_a_rotated_sphere_box_is_exact(angle, radius):
    s = rotate_shape(Sphere(radius, center=(1, 2, 3)), axis="x", angle=angle, center=(0, 0, 0))
    lo, hi = shape_aabb(s)
    np.testing.assert_allclose(hi - lo, 2 * radius, atol=1e-9)


def test_a_jointed_child_counts_at_its_initial_value():
    root = Asset("r")
    root.attach_part("base", Cube(0.2))
    root.attach_part("arm", Cube((1, 0.1, 0.1), center=(0.5, 0, 0)))
    root.revolute("arm", axis="z", initial=np.pi / 2, limit=(0, np.pi))
    _, hi = shape_aabb(root)
    assert hi[1] == pytest.approx(1.0) and hi[0] == pytest.approx(0.1)


def test_a_boolean_box_is_its_evaluated_solid():
    cut = boolean_difference(Cube(1), Cube((2, 2, 0.5), center=(0, 0, 0.5)))
    lo, hi = shape_aabb(cut)
    assert hi[2] == pytest.approx(0.25) and lo[2] == pytest.approx(-0.5)


def test_anchors_supports_and_projections():
    c = Cube((2, 4, 6))
    np.testing.assert_allclose(shape_anchor(c, "left_front_top"), [-1, -2, 3])
    np.testing.assert_allclose(shape_support(c, "+z"), [0, 0, 3])
    assert shape_bounds_along(c, (1, 1, 0)) == pytest.approx((-3 / np.sqrt(2), 3 / np.sqrt(2)))
    with pytest.raises(DslArgumentError, match="no geometry"):
        shape_aabb(Asset("empty"))
