"""adsl.transforms: degrees and the right-hand rule, copies never move their input."""

from __future__ import annotations

import numpy as np
import pytest

from adsl.core import (
    Asset,
    Cube,
    rotate_shape,
    rotation_matrix,
    scale_shape,
    shape_aabb,
    transform_shape,
    translate_shape,
)
from adsl.errors import DslArgumentError


def test_plus_90_about_x_maps_y_to_z():
    m = rotation_matrix("+x", 90)
    np.testing.assert_allclose(m[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-12)


def test_transforms_return_copies_and_leave_the_input():
    box = Cube(1)
    before = shape_aabb(box)
    moved = translate_shape(box, (1, 2, 3))
    np.testing.assert_allclose(shape_aabb(moved)[0], before[0] + [1, 2, 3])
    np.testing.assert_allclose(shape_aabb(box)[0], before[0])
    assert moved is not box


def test_scale_and_rotate_about_the_box_centre_by_default():
    box = Cube((2, 1, 1), center=(5, 0, 0))
    np.testing.assert_allclose(np.mean(shape_aabb(scale_shape(box, 2)), axis=0), [5, 0, 0])
    turned = rotate_shape(box, axis="z", angle=90)
    lo, hi = shape_aabb(turned)
    np.testing.assert_allclose(hi - lo, [1, 2, 1], atol=1e-12)


def test_joint_frames_follow_the_transform():
    root = Asset("r")
    root.attach_part("lid", Cube(0.2, center=(1, 0, 0)))
    root.revolute("lid", axis="z", origin=(1, 0, 0))
    moved = translate_shape(root, (0, 0, 2))
    np.testing.assert_allclose(moved.joints["lid"].origin[:3, 3], [1, 0, 2])


def test_a_singular_matrix_is_refused():
    with pytest.raises(DslArgumentError, match="singular"):
        transform_shape(Cube(1), np.diag([1.0, 1.0, 0.0, 1.0]))
