"""adsl.tessellation and adsl.csg: templates within tolerance, boolean solids, the leaf protocol."""

from __future__ import annotations

import numpy as np
import pytest

from adsl.core import Cube, Cylinder, Sphere, boolean_difference, boolean_intersection, rotate_shape
from adsl.csg import BooleanLeaf, boolean_solid
from adsl.errors import DslArgumentError
from adsl.tessellation import DEFAULT_TOLERANCE, Template, check_tolerance, segments_for


@pytest.mark.parametrize("tolerance", [0.05, 0.01, 0.002])
def test_a_sphere_template_stays_within_its_relative_tolerance(tolerance):
    t = Sphere(1.0)._primitive.template(tolerance)
    assert isinstance(t, Template) and t.deviation <= tolerance
    r = np.linalg.norm(t.vertices, axis=1)
    np.testing.assert_allclose(r, 1.0, atol=1e-9)  # vertices sit on the surface (inscribed)
    assert segments_for("sphere", tolerance) % 4 == 0


def test_boolean_difference_volume_is_the_box_minus_the_hole():
    plate = boolean_difference(Cube((1, 1, 0.1)), Cylinder(0.2, height=0.3))
    solid = boolean_solid(plate, DEFAULT_TOLERANCE)
    expected = 0.1 - np.pi * 0.2**2 * 0.1
    assert solid.manifold.volume() == pytest.approx(expected, rel=0.02)
    assert boolean_solid(plate, DEFAULT_TOLERANCE) is solid  # cached


def test_a_rotated_boolean_is_the_same_solid_rotated():
    a = boolean_intersection(Cube(1), Sphere(0.7))
    turned = rotate_shape(a, axis="z", angle=30, center=(0, 0, 0))
    v0 = boolean_solid(a, DEFAULT_TOLERANCE).manifold.volume()
    v1 = boolean_solid(turned, DEFAULT_TOLERANCE).manifold.volume()
    assert v1 == pytest.approx(v0, rel=1e-9)


def test_leaf_kinds_answer_the_protocol():
    cube = Cube(2)
    part = cube._leaf.leaf_part(cube, None, DEFAULT_TOLERANCE)
    np.testing.assert_allclose(part.bounds, [[-1, -1, -1], [1, 1, 1]])
    assert part.kind == "cube" and part.unit_frame is not None
    with pytest.raises(DslArgumentError, match="unknown boolean mode"):
        BooleanLeaf("merge")
    with pytest.raises(DslArgumentError, match="tolerance"):
        check_tolerance(0.5)
