"""adsl.asset: the tree, its internal edit API and the joints it owns."""

from __future__ import annotations

import numpy as np
import pytest

from adsl.core import Asset, Cube, Sphere, boolean_union, shape_center
from adsl.errors import DslArgumentError, DslLookupError


def test_a_parented_shape_is_copied_on_attach_and_a_cycle_is_refused():
    cube = Cube(1)
    a, b = Asset("a"), Asset("b")
    first = a.attach_part("c", cube)
    second = b.attach_part("c", cube)  # already parented (to a): copied
    assert first is cube and second is not cube and second.parent is b
    with pytest.raises(DslArgumentError, match="below itself"):
        first.attach_part("loop", a)


def test_detach_returns_the_child_unparented_and_frees_the_name():
    root = Asset("r")
    root.attach_part("box", Cube(1))
    root.attach_part("hinge_me", Cube(0.2, center=(1, 0, 0)))
    root.revolute("hinge_me", axis="z")
    assert root.detach_joint("hinge_me").parent is None
    assert "hinge_me" not in root
    with pytest.raises(DslLookupError, match="no child 'nope'"):
        root.detach_part("nope")


def test_revolute_on_a_part_moves_it_into_the_joints_and_renames_when_asked():
    root = Asset("r")
    arm = root.attach_part("arm", Cube(0.2, center=(1, 0, 0)))
    link = root.revolute("arm", axis="z", joint_name="elbow")
    assert link is arm and list(root.joints) == ["elbow"] and not root.parts
    assert root.joints["elbow"].child is arm and root.joints["elbow"].parent is root


def test_towards_flips_a_slider_to_head_for_the_target():
    root = Asset("r")
    root.attach_part("wall", Cube(0.1, center=(-2, 0, 0)))
    root.attach_part("drawer", Cube(0.2))
    root.prismatic("drawer", axis="+x", limit=(0, 1), towards="wall")
    np.testing.assert_allclose(root.joints["drawer"].axis, [-1, 0, 0])


def test_a_boolean_refuses_new_parts_and_its_kind_and_views_hold():
    u = boolean_union(Cube(1), Sphere(0.6))
    assert u.kind == "boolean" and u._boolean == "union" and u._primitive is None and u.is_solid
    assert Cube(1)._primitive.kind == "cube" and Asset("g").kind == "group"
    with pytest.raises(DslArgumentError, match="boolean result"):
        u.attach_part("x", Cube(1))


def test_copies_keep_user_attributes_remapped_to_the_new_nodes():
    class Lamp(Asset):
        def __init__(self):
            super().__init__(label="Lamp")
            self.shade = self.attach_part("shade", Cube(0.3, center=(0, 0, 1)))

    lamp = Lamp()
    twin = lamp.copy()
    assert type(twin) is Lamp and twin.shade is twin.parts["shade"] and twin.shade is not lamp.shade
    np.testing.assert_allclose(shape_center(twin.shade), shape_center(lamp.shade))
