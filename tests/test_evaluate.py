"""adsl.evaluate: Asset -> Scene, links and joints in parent-link frames, cached per version."""

from __future__ import annotations

import numpy as np
import pytest

from adsl.core import Asset, Cube, boolean_difference, set_density
from adsl.errors import DslTypeError
from adsl.evaluate import as_scene, evaluate


def _robot() -> Asset:
    root = Asset("robot")
    root.attach_part("base", Cube((1, 1, 0.1)))
    arm = Asset("arm")
    arm.attach_part("upper", Cube((0.1, 0.1, 1), center=(0, 0, 0.55)))
    arm.attach_part("fore", Cube((0.1, 0.1, 1), center=(0, 0, 1.55)))
    arm.revolute("fore", axis="x", origin=(0, 0, 1.05), limit=(-1, 1))
    root.attach_part("arm", arm)
    root.revolute("arm", axis="z", origin=(0, 0, 0.05), limit=None)
    return root


def test_links_joints_and_frames():
    scene = evaluate(_robot())
    assert [link.name for link in scene.links] == ["base", "arm", "arm/fore"]
    elbow = scene.joint("arm/fore")
    assert elbow.parent == "arm" and elbow.joint_type == "revolute"
    # origin in the parent link's frame (the arm link starts at z=0.05)
    np.testing.assert_allclose(elbow.origin[:3, 3], [0, 0, 1.0])
    assert scene.joint("arm").joint_type == "continuous"
    assert [p.path for p in scene.parts] == ["base", "arm/upper", "arm/fore"]


def test_cached_until_the_tree_changes():
    robot = _robot()
    first = evaluate(robot)
    assert evaluate(robot) is first
    robot.arm.fore.set_link_color((1, 0, 0))
    assert evaluate(robot) is not first


def test_an_emptied_boolean_is_reported_and_densities_are_inherited():
    root = Asset("r")
    root.attach_part("gone", boolean_difference(Cube(1), Cube(2)))
    root.attach_part("kept", set_density(Cube(0.5, center=(3, 0, 0)), 600))
    scene = evaluate(root)
    assert scene.emptied == ("gone",) and [p.path for p in scene.parts] == ["kept"]
    assert scene.parts[0].density == pytest.approx(600)
    assert not scene.parts[0].vertices.flags.writeable


def test_only_assets_and_scenes():
    scene = evaluate(_robot())
    assert as_scene(scene) is scene
    with pytest.raises(DslTypeError, match="expected an Asset"):
        as_scene("robot")
