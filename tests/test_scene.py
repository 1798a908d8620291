"""The Scene data contract: kinematics, posing and the pickle-free file format."""

import math

import numpy as np
import pytest
import trimesh

from adsl.scene import JointSpec, Link, Part, Scene


def _box_part(path, link, center, extents=(1, 1, 1), color=(1, 0, 0)):
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(center)
    return Part(path=path, link=link, vertices=mesh.vertices, faces=mesh.faces, color=color)


def _hinged_scene(initial=0.0):
    """A base slab and a lid hinged about +x at the top back edge of the base."""
    origin = np.eye(4)
    origin[:3, 3] = (0.0, 0.5, 0.5)
    return Scene(
        label="Box",
        parts=(
            _box_part("base", "base", (0, 0, 0.25), (1, 1, 0.5)),
            _box_part("lid", "lid", (0, 0, 0.55), (1, 1, 0.1), color=(0, 0, 1)),
        ),
        links=(Link("base", ""), Link("lid", "lid", "lid")),
        joints=(
            JointSpec(
                name="lid",
                joint_type="revolute",
                parent="base",
                child="lid",
                origin=origin,
                axis=(1, 0, 0),
                limit=(0.0, 2.0),
                initial=initial,
            ),
        ),
    )


def test_posed_rotates_child_link_about_the_joint_axis():
    scene = _hinged_scene()
    opened = scene.posed({"lid": math.pi / 2})
    lid = opened.part("lid")
    # Right-hand rule about +x takes +y toward +z, so a lid that extends from
    # the hinge toward -y swings down toward -z (an opening lid needs -x).
    assert np.allclose(lid.bounds, [[-0.5, 0.4, -0.5], [0.5, 0.5, 0.5]], atol=1e-9)
    assert opened.part("base") is scene.part("base")
    assert opened.joint("lid").initial == pytest.approx(math.pi / 2)


def test_posed_is_relative_to_the_initial_pose():
    at_rest = _hinged_scene(initial=0.0).posed({"lid": 1.0})
    # A scene whose meshes were produced at initial=1.0 must pose to the same place.
    started_open = _hinged_scene(initial=0.0).posed({"lid": 1.0})
    rebuilt = Scene(
        label="Box",
        parts=started_open.parts,
        links=started_open.links,
        joints=tuple(JointSpec(**{**j.__dict__, "initial": 1.0}) for j in _hinged_scene().joints),
    )
    back = rebuilt.posed({"lid": 0.0})
    assert np.allclose(back.part("lid").vertices, _hinged_scene().part("lid").vertices)
    assert np.allclose(at_rest.part("lid").vertices, started_open.part("lid").vertices)


def test_prismatic_motion_translates_along_the_local_axis():
    origin = np.eye(4)
    origin[:3, :3] = trimesh.transformations.rotation_matrix(math.pi / 2, (0, 0, 1))[:3, :3]
    joint = JointSpec("slide", "prismatic", "base", "drawer", origin, axis=(0, 1, 0), limit=(0, 1))
    # The axis is stored in the parent frame: +y; in the joint frame it is +x rotated back.
    assert np.allclose(origin[:3, :3] @ joint.axis_local, (0, 1, 0))
    assert np.allclose(joint.motion(0.3)[:3, 3], 0.3 * joint.axis_local)


def test_unknown_joint_values_are_named():
    with pytest.raises(KeyError, match="unknown joint 'door'.*lid"):
        _hinged_scene().posed({"door": 1.0})


def test_bad_joint_type_is_rejected():
    with pytest.raises(ValueError, match="joint_type 'ball'"):
        JointSpec("j", "ball", "base", "x", np.eye(4), (0, 0, 1))


def test_bytes_round_trip_is_lossless(tmp_path):
    scene = _hinged_scene(initial=0.7)
    path = scene.save(tmp_path / "s.adsl")
    back = Scene.load(path)
    assert back.label == scene.label
    assert [l for l in back.links] == list(scene.links)
    for a, b in zip(scene.parts, back.parts, strict=False):
        assert a.path == b.path and a.link == b.link and a.color == b.color
        assert np.array_equal(a.vertices, b.vertices)
        assert np.array_equal(a.faces, b.faces)
        assert np.array_equal(a.bounds, b.bounds)
    ja, jb = scene.joints[0], back.joints[0]
    assert np.array_equal(ja.origin, jb.origin) and ja.limit == jb.limit
    assert jb.initial == 0.7
    assert [p.name for p in tmp_path.iterdir()] == ["s.adsl"]  # no temporary left behind


@pytest.mark.parametrize("payload", [b"", b"not a zip", b"PK\x03\x04garbage"])
def test_garbage_is_a_clear_value_error(payload):
    with pytest.raises(ValueError, match="not an adsl scene"):
        Scene.from_bytes(payload)


def test_node_paths_include_containers():
    scene = Scene.from_meshes({"table/leg_1": trimesh.creation.box(), "table/top": trimesh.creation.box()})
    assert scene.node_paths == ["table", "table/leg_1", "table/top"]
    assert scene.triangle_count == 24
    assert Part("x", "base", np.zeros((0, 3)), np.zeros((0, 3))).volume() == 0.0
    assert scene.part("table/top").volume() == pytest.approx(1.0)


def test_encoding_is_deterministic(monkeypatch):
    import time

    first = _hinged_scene(initial=0.3).to_bytes()
    later = time.time() + 3600
    monkeypatch.setattr(time, "time", lambda: later)
    monkeypatch.setattr(time, "localtime", lambda *a: __import__("time").gmtime(later))
    assert _hinged_scene(initial=0.3).to_bytes() == first
