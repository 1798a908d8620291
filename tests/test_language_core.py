"""Asset tree, primitives, booleans, transforms, joints and evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import adsl
import adsl.core
from adsl import *
from adsl.evaluate import evaluate
from adsl.scene import Scene


def test_language_public_surface_matches():
    assert set(adsl.core.__all__) <= set(adsl.__all__)
    for name in adsl.core.__all__:
        assert getattr(adsl, name) is getattr(adsl.core, name)
    assert cube is Cube and sphere is Sphere and cylinder is Cylinder and rounded_cube is RoundedCube


PAPER_TABLE = """P T Asset attach_part detach_part copy concat_shapes Cube cube Sphere sphere Cylinder
cylinder boolean_union boolean_intersection boolean_difference boolean_xor translation_matrix
scaling_matrix rotation_matrix transform_shape translate_shape scale_shape rotate_shape shape_aabb
shape_min shape_max shape_size shape_center shape_anchor shape_support shape_bounds_along
shape_extent_along align_centers align_anchors place_on_axis offset_from distribute_along_axis
stack_shapes grid_shapes radial_shapes revolute prismatic fixed attach_joint""".split()


def test_language_every_paper_name_exists():
    for name in PAPER_TABLE:
        assert name in adsl.core.__all__ or hasattr(Asset, name), name


def test_language_import_is_light():
    import subprocess
    import sys

    code = "import sys, adsl; print(any(m in sys.modules for m in ('trimesh', 'pyrender', 'mcp')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=".")
    assert out.stdout.strip() == "False", out.stderr


# -- tree -----------------------------------------------------------------------
def test_language_attach_returns_part_and_exposes_children():
    a = Asset("root")
    top = a.attach_part("top", Cube(1))
    assert a.top is top and a["top"] is top and list(a.parts) == ["top"] and top.parent is a
    with pytest.raises(ValueError, match="already has a part named 'top'"):
        a.attach_part("top", Sphere(1))
    with pytest.raises(AttributeError, match="children are"):
        _ = a.tpo
    with pytest.raises(KeyError, match="did you mean 'top'"):
        _ = a["tpo"]
    with pytest.raises(TypeError, match="must be an Asset"):
        a.attach_part("x", 3)
    with pytest.raises(ValueError, match="must not contain '/'"):
        a.attach_part("a/b", Cube(1))
    with pytest.raises(TypeError):
        a.parts["x"] = Cube(1)  # read-only mapping


def test_language_attach_parented_shape_copies_and_detach():
    a, b = Asset("a"), Asset("b")
    c = a.attach_part("c", Cube(1))
    c2 = b.attach_part("c", c)
    assert c2 is not c and c2.parent is b and c.parent is a
    removed = a.detach_part("c")
    assert removed is c and c.parent is None and "c" not in a
    with pytest.raises(KeyError, match="no child 'c'"):
        a.detach_part("c")
    with pytest.raises(ValueError, match="cycle"):
        c.attach_part("self", c)


def test_language_copy_preserves_subclass_and_remaps_attributes():
    class Thing(Asset):
        def __init__(self, size):
            super().__init__(label="Thing")
            self.body = self.attach_part("body", Cube(size))
            self.note = "kept"

    t = Thing(2)
    c = t.copy()
    assert type(c) is Thing and c.note == "kept"
    assert c.body is c["body"] and c.body is not t.body
    moved = translate_shape(t, (1, 0, 0))
    assert moved.body is moved["body"]
    np.testing.assert_allclose(shape_center(moved.body), [1, 0, 0])
    np.testing.assert_allclose(shape_center(t.body), [0, 0, 0])


def test_language_concat_shapes_names_parts():
    group = concat_shapes([Cube(1), Sphere(1)], label="pair")
    assert group.label == "pair" and list(group.parts) == ["part_0", "part_1"]
    assert concat_shapes([]).label == "Concatenated"


# -- primitives -------------------------------------------------------------------
def test_language_primitive_validation():
    with pytest.raises(ValueError, match="Cube: every scale entry must be > 0"):
        Cube((1, 0, 1))
    with pytest.raises(ValueError, match="Sphere: radius must be > 0, got -1"):
        Sphere(-1)
    with pytest.raises(ValueError, match="must be finite"):
        Cube(1, center=(0, float("nan"), 0))
    with pytest.raises(ValueError, match="zero-length"):
        Cylinder(0.1, (0, 0, 0), (0, 0, 0))
    with pytest.raises(TypeError, match="together"):
        Cylinder(0.1, p0=(0, 0, 0))
    with pytest.raises(TypeError, match="either p0/p1 or height"):
        Cylinder(0.1, (0, 0, 0), (0, 0, 1), height=1)
    with pytest.raises(TypeError, match="give the cap centres"):
        Cylinder(0.1)
    with pytest.raises(ValueError, match="axis must be one of"):
        Cylinder(0.1, height=1, axis="up")
    with pytest.raises(ValueError, match="channels must be in"):
        Cube(1, color=(200, 10, 10))
    with pytest.raises(ValueError, match="alpha must be in"):
        Cube(1, alpha=1.5)
    with pytest.raises(ValueError, match="radius must be <="):
        RoundedCube((1, 1, 1), 0.6)


def test_language_primitive_bounds_and_forms():
    np.testing.assert_allclose(shape_aabb(Cube((1, 2, 3), center=(1, 1, 1))), [[0.5, 0, -0.5], [1.5, 2, 2.5]])
    np.testing.assert_allclose(shape_aabb(Sphere(2, center=(1, 0, 0))), [[-1, -2, -2], [3, 2, 2]])
    a = Cylinder(0.5, (0, 0, 0), (0, 0, 2))
    b = Cylinder(0.5, p0=(0, 0, 0), p1=(0, 0, 2))
    c = Cylinder(0.5, height=2, center=(0, 0, 1), axis="-z")
    for shape in (a, b, c):
        np.testing.assert_allclose(shape_aabb(shape), [[-0.5, -0.5, 0], [0.5, 0.5, 2]])
    tilted = Cylinder(0.1, (0, 0, 0), (1, 1, 1))
    r = 0.1 * math.sqrt(2 / 3)  # radial reach per axis of a diagonal cylinder
    np.testing.assert_allclose(shape_aabb(tilted), [[-r] * 3, [1 + r] * 3])
    np.testing.assert_allclose(shape_aabb(RoundedCube((1, 0.5, 0.2), 0.1)), [[-0.5, -0.25, -0.1], [0.5, 0.25, 0.1]])
    assert RoundedCube((1, 1, 1), 0.5).kind == "rounded_cube"  # the maximum radius is allowed


def test_language_sphere_mesh_tolerance():
    for tol in (0.005, 0.02):
        part = evaluate(Sphere(2.0), tolerance=tol).parts[0]
        radii = np.linalg.norm(part.vertices, axis=1)
        np.testing.assert_allclose(radii, 2.0, atol=1e-12)
        assert part.deviation <= tol * 2.0
        tri = part.vertices[part.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.linalg.norm(n, axis=1)[:, None]
        assert 2.0 - np.einsum("ij,ij->i", n, tri[:, 0]).min() <= part.deviation + 1e-12
        assert part.volume() > 0  # outward winding
    with pytest.raises(ValueError, match="tolerance"):
        evaluate(Sphere(1), tolerance=0)


# -- booleans ---------------------------------------------------------------------
def test_language_booleans_volumes_and_bounds():
    a, b = Cube(1), Cube(1, center=(0.5, 0, 0))
    assert evaluate(boolean_union(a, b)).parts[0].volume() == pytest.approx(1.5)
    assert evaluate(boolean_intersection(a, b)).parts[0].volume() == pytest.approx(0.5)
    diff = boolean_difference(a, b)
    assert evaluate(diff).parts[0].volume() == pytest.approx(0.5)
    np.testing.assert_allclose(shape_aabb(diff), [[-0.5, -0.5, -0.5], [0, 0.5, 0.5]])  # exact, not the base box
    assert evaluate(boolean_xor(a, b)).parts[0].volume() == pytest.approx(1.0)
    three = boolean_xor(Cube(1), Cube(1, center=(0.5, 0, 0)), Cube(1, center=(1.0, 0, 0)))
    assert evaluate(three).parts[0].volume() == pytest.approx(1.0)  # odd-coverage: two outer halves
    assert list(diff.parts) == ["base", "op_0"] and diff.kind == "boolean"
    s = evaluate(diff)
    assert s.paths == ["BooleanDifference"] and s.parts[0].kind == "boolean"
    with pytest.raises(ValueError, match="boolean result"):
        diff.attach_part("extra", Cube(1))
    with pytest.raises(TypeError, match="at least 1"):
        boolean_union()


def test_language_boolean_cache_and_transform():
    holes = [Cylinder(0.05, height=1, center=(x, 0, 0)) for x in (-0.3, 0, 0.3)]
    plate = boolean_difference(Cube((1, 0.4, 0.1)), *holes)
    s1 = evaluate(plate)
    assert evaluate(plate) is s1
    moved = translate_shape(plate, (0, 0, 1))
    np.testing.assert_allclose(shape_aabb(moved)[0], [-0.5, -0.2, 0.95])
    assert evaluate(moved).parts[0].volume() == pytest.approx(s1.parts[0].volume())
    assert shape_aabb(plate)[0][2] == pytest.approx(-0.05)  # input unmoved


# -- transforms -------------------------------------------------------------------
def test_language_rotation_signs():
    rx = rotation_matrix("+x", 90)
    np.testing.assert_allclose(rx[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(rotation_matrix("+y", 90)[:3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(rotation_matrix("+z", 90)[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rotation_matrix("-z", 90)[:3, :3] @ [1, 0, 0], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(scaling_matrix(2, center=(1, 1, 1)) @ [1, 1, 1, 1], [1, 1, 1, 1])
    np.testing.assert_allclose(scaling_matrix(s=2)[:3, :3], 2 * np.eye(3))
    np.testing.assert_allclose(translation_matrix((1, 2, 3))[:3, 3], [1, 2, 3])


def test_language_transform_shapes_return_new_trees():
    box = Cube((2, 1, 1), center=(1, 0, 0))
    turned = rotate_shape(box, "+z", 90)
    np.testing.assert_allclose(shape_aabb(turned), [[0.5, -1, -0.5], [1.5, 1, 0.5]], atol=1e-12)
    np.testing.assert_allclose(shape_aabb(box), [[0, -0.5, -0.5], [2, 0.5, 0.5]])
    same = rotate_shape(box, euler=(0, 0, 0))
    assert same is not box
    e = rotate_shape(Cube((1, 2, 3)), euler=(90, 0, 90))  # x first, then z
    np.testing.assert_allclose(shape_size(e), [3, 1, 2], atol=1e-12)
    np.testing.assert_allclose(shape_aabb(scale_shape(Cube(1, center=(1, 1, 1)), 2)), [[0, 0, 0], [2, 2, 2]])
    np.testing.assert_allclose(shape_aabb(scale_shape(Cube(1), s=(1, 2, 3))), [[-0.5, -1, -1.5], [0.5, 1, 1.5]])
    ellipsoid = rotate_shape(scale_shape(Sphere(1), (2, 1, 1)), "+z", 90)
    np.testing.assert_allclose(shape_aabb(ellipsoid), [[-1, -2, -1], [1, 2, 1]], atol=1e-12)
    with pytest.raises(TypeError, match="axis= and angle="):
        rotate_shape(box, "+z")
    with pytest.raises(TypeError, match="not both"):
        rotate_shape(box, "+z", 10, euler=(0, 0, 1))
    with pytest.raises(ValueError, match="singular"):
        transform_shape(box, np.diag([1, 1, 0, 1]))
    with pytest.raises(ValueError, match="non-zero"):
        scale_shape(box, 0)
    mirrored = evaluate(scale_shape(Sphere(1), (-1, 1, 1))).parts[0]
    assert mirrored.volume() > 0


# -- joints -----------------------------------------------------------------------
def test_language_joint_validation():
    a = Asset("a")
    a.attach_part("door", Cube(1))
    with pytest.raises(KeyError, match="no part 'dor'"):
        a.revolute("dor")
    with pytest.raises(ValueError, match="both be finite"):
        a.revolute("door", limit=(0, float("inf")))
    with pytest.raises(ValueError, match="above upper"):
        a.revolute("door", limit=(1, 0))
    with pytest.raises(ValueError, match="outside limit"):
        a.revolute("door", limit=(0, 1), initial=2)
    with pytest.raises(ValueError, match="joint_type must be one of"):
        a.attach_joint("j", Cube(1), joint_type="ball")
    with pytest.raises(ValueError, match="non-zero"):
        a.revolute("door", axis=(0, 0, 0))
    with pytest.raises(TypeError, match="joint_name= is required"):
        a.revolute(Cube(1))
    with pytest.raises(ValueError, match="rigid frame"):
        a.revolute("door", origin=np.diag([2, 1, 1, 1]))
    assert "door" in a.parts  # failed calls changed nothing
    j = a.revolute("door", limit=None)
    assert a.joints["door"].limit is None and j is a.door
    assert evaluate(a).joint("door").joint_type == "continuous"


def test_language_nested_joint_order_independent():
    def cabinet(inner_first: bool):
        root = Asset("cabinet")
        root.attach_part("box", Cube((1, 0.5, 1), center=(0, 0.25, 0.5)))
        door = Asset("door")
        door.attach_part("panel", Cube((1, 0.02, 1), center=(0, -0.01, 0.5)))
        door.attach_part("knob", Sphere(0.03, center=(0.4, -0.05, 0.5)))
        root.attach_part("door", door)
        hinge = dict(axis="-z", origin=(-0.5, 0, 0), limit=(0, 2), initial=1.0)
        knob = dict(axis=(0, 1, 0), origin=(0.4, -0.05, 0.5), limit=None, initial=0.5)
        if inner_first:
            door.revolute("knob", **knob)
            root.revolute("door", **hinge)
        else:
            root.revolute("door", **hinge)
            root.door.revolute("knob", **knob)
        return evaluate(root)

    a, b = cabinet(True), cabinet(False)
    assert [j.name for j in a.joints] == ["door", "door/knob"]
    for pa, pb in zip(a.parts, b.parts, strict=False):
        assert pa.path == pb.path and pa.link == pb.link
        np.testing.assert_allclose(pa.vertices, pb.vertices, atol=1e-12)
    for values in ({}, {"door": 0.3, "door/knob": 2.0}):
        fa, fb = a.link_frames(values), b.link_frames(values)
        for name in fa:
            np.testing.assert_allclose(fa[name], fb[name], atol=1e-12)
    # the posed knob stays at the door's edge: rotating the door by q about the hinge
    q = 0.7
    posed = a.posed({"door": q}).part("door/knob")
    c = posed.bounds.mean(axis=0)
    hinge = np.array([-0.5, 0, 0])
    r = np.array([[np.cos(-q), -np.sin(-q)], [np.sin(-q), np.cos(-q)]])
    expected = hinge[:2] + r @ (np.array([0.4, -0.05]) - hinge[:2])
    np.testing.assert_allclose(c[:2], expected, atol=1e-9)


def test_language_prismatic_towards_and_attach_joint_frame():
    drawer = Asset("dresser")
    drawer.attach_part("frame", Cube((1, 1, 1), center=(0, 0.5, 0.5)))
    drawer.attach_part("drawer", Cube((0.8, 0.9, 0.2), center=(0, 0.5, 0.5)))
    drawer.prismatic("drawer", axis="+y", limit=(0, 0.4), towards=(0, -5, 0.5), initial=0.2)
    np.testing.assert_allclose(drawer.joints["drawer"].axis, [0, -1, 0])
    np.testing.assert_allclose(shape_min(drawer)[1], -0.15)  # drawer pulled out 0.2 toward -y
    # attach_joint reads the axis in the parent frame; revolute in the joint frame
    turned = rotation_matrix("+z", 90)
    a = Asset("a")
    a.attach_joint("j1", Cube(1), axis=(1, 0, 0), origin=turned, limit=(-1, 1))
    a.attach_part("k", Cube(1))
    a.revolute("k", axis=(1, 0, 0), origin=turned, limit=(-1, 1))
    np.testing.assert_allclose(a.joints["j1"].axis, [1, 0, 0])
    np.testing.assert_allclose(a.joints["k"].axis, [0, 1, 0], atol=1e-12)


def test_language_evaluate_cache_invalidation_and_roundtrip():
    a = Asset("group")
    a.attach_part("s", Sphere(0.5, color=(1, 0, 0)))
    s1 = evaluate(a)
    assert evaluate(a) is s1
    a.attach_part("c", Cube(1, center=(2, 0, 0)))
    s2 = evaluate(a)
    assert s2 is not s1 and s2.paths == ["s", "c"]
    np.testing.assert_allclose(shape_max(a), [2.5, 0.5, 0.5])
    a["s"].attach_part("inner", Cube(0.1))  # mutating a descendant invalidates the root
    assert evaluate(a).paths == ["s", "s/inner", "c"]
    back = Scene.from_bytes(s2.to_bytes())
    assert back.paths == s2.paths
    for p, q in zip(back.parts, s2.parts, strict=False):
        np.testing.assert_array_equal(p.vertices, q.vertices)
        np.testing.assert_array_equal(p.faces, q.faces)
        assert p.color == q.color and p.kind == q.kind
    solo = evaluate(Cube(1))
    assert solo.paths == ["Cube"] and solo.label == "Cube"


def test_language_joint_objects_and_low_level_attach(tmp_path):
    j = Joint("hinge", "revolute", axis="+y", origin=(1, 0, 0), limit=(-1, 1), initial=0.5, effort=2, velocity=1)
    assert j.joint_type == "revolute" and j.limit == (-1.0, 1.0) and j.effort == 2.0
    np.testing.assert_allclose(j.origin[:3, 3], [1, 0, 0])
    assert Joint("spin", "continuous").limit is None
    with pytest.raises(ValueError, match="continuous joint takes no limit"):
        Joint("spin", "continuous", limit=(0, 1))
    with pytest.raises(ValueError, match="prismatic joint needs a finite limit"):
        Joint("slide", "prismatic")
    with pytest.raises(ValueError, match="initial must be 0"):
        Joint("weld", "fixed", initial=0.3)
    with pytest.raises(ValueError, match="effort must be >= 0"):
        Joint("hinge", effort=-1)
    with pytest.raises(TypeError, match="velocity must be a number"):
        Joint("hinge", velocity="fast")
    with pytest.raises(ValueError, match="initial must be finite"):
        Joint("hinge", initial=float("nan"))
    with pytest.raises(TypeError, match="limit must be"):
        Joint("hinge", limit=1.0)
    # attach_joint with one of the parent's own parts moves it instead of copying it
    a = Asset("a")
    wheel = a.attach_part("wheel", Cylinder(0.3, height=0.1, axis="y"))
    got = a.attach_joint("axle", wheel, joint_type="continuous", axis="+y")
    assert got is wheel and "wheel" not in a.parts and a.axle is wheel
    assert a.joints["axle"].child is wheel and a.joints["axle"].parent is a
    s = evaluate(a)
    assert s.joint("axle").joint_type == "continuous" and s.part("axle").link == "axle"
    a.fixed("axle", origin=(0, 0, 0))  # re-specifying replaces the joint, same child
    assert a.joints["axle"].joint_type == "fixed" and a.axle is wheel
    assert a.detach_joint("axle") is wheel and not a.joints
    with pytest.raises(KeyError, match="no joint 'axle'"):
        a.detach_joint("axle")
    # a joint named 'base' at the root still gets a distinct link name
    b = Asset("turntable")
    b.attach_part("base", Cylinder(0.5, height=0.05))
    b.revolute("base", limit=None)
    assert [l.name for l in evaluate(b).links] == ["base", "base_link"]


def test_language_export_wrappers_write_files(tmp_path):
    box = Asset("box")
    box.attach_part("body", Cube(0.5))
    glb = export_glb(box, tmp_path / "box.glb")
    assert open(glb, "rb").read(4) == b"glTF"
    urdf = export_urdf(box, tmp_path / "box.urdf")
    assert "<robot" in open(urdf).read()


def test_language_subclass_attributes_may_shadow_views():
    class Rack(Asset):
        def __init__(self):
            super().__init__(label="Rack")
            self.parts = []  # a user list named like the read-only view
            for i in range(2):
                self.parts.append(self.attach_part(f"shelf_{i}", Cube((1, 0.3, 0.02), center=(0, 0, i))))
            self.kind = "furniture"

    rack = Rack()
    assert len(rack.parts) == 2 and rack.kind == "furniture"
    assert evaluate(rack).paths == ["shelf_0", "shelf_1"]
    moved = translate_shape(rack, (0, 0, 1))
    assert moved.parts[1] is moved["shelf_1"]  # the list was remapped to the copies
    assert shape_min(moved)[2] == pytest.approx(0.99)
    with pytest.raises(TypeError, match="not iterable"):
        list(Asset("x"))


def test_language_boolean_solid_cached_once_and_invalidated():
    from adsl.csg import boolean_solid
    from adsl.tessellation import DEFAULT_TOLERANCE

    cutter = Cube(0.5, center=(0.5, 0, 0))
    block = boolean_difference(Cube(1), cutter)
    first = boolean_solid(block, DEFAULT_TOLERANCE)
    assert boolean_solid(block, DEFAULT_TOLERANCE) is first  # asked twice, evaluated once
    assert shape_max(block)[0] == pytest.approx(0.5)
    block["base"].attach_part("knob", Sphere(0.2, center=(0.7, 0, 0)))  # an operand changes
    assert boolean_solid(block, DEFAULT_TOLERANCE) is not first
    assert shape_max(block)[0] == pytest.approx(0.9)  # no stale bounds


def test_editing_an_attached_joint_validates_and_reaches_the_next_evaluation():
    box = Asset("Box")
    box.attach_part("base", Cube(1, center=(0, 0, 0.5)))
    box.attach_part("lid", Cube((1, 1, 0.1), center=(0, 0, 1.05)))
    box.revolute("lid", axis="-x", origin=(0, 0.5, 1.0), limit=(0, 2), initial=0.3)
    before = evaluate(box)
    joint = box.joints["lid"]
    joint.initial = 1.0
    after = evaluate(box)
    assert (before.joints[0].initial, after.joints[0].initial) == (0.3, 1.0)
    assert after.part("lid").bounds[1, 2] > before.part("lid").bounds[1, 2]  # opened further
    with pytest.raises(ValueError, match=r"joint 'lid': initial 5 is outside limit \(0.0, 2.0\)"):
        joint.initial = 5.0
    with pytest.raises(ValueError, match="name cannot be changed"):
        joint.name = "top"
    assert joint.initial == 1.0 and joint.name == "lid"  # a refused edit changes nothing


def test_attach_joint_explains_a_part_name_and_accepts_the_attached_part_itself():
    arm = Asset("Arm")
    arm.attach_part("base", Cube((0.3, 0.3, 0.05), center=(0, 0, 0.025)))
    arm.attach_part("turntable", Cylinder(0.1, height=0.04, center=(0, 0, 0.07)))
    with pytest.raises(
        TypeError,
        match=r"child_link must be the Asset to attach .* got the name 'turntable'; "
        r"to put a joint on a part that is already attached, call "
        r"asset.revolute\('turntable', ...\)",
    ):
        arm.attach_joint("turntable", "turntable")
    arm.attach_joint("turntable", arm["turntable"], axis="+z")  # the part becomes the joint's link
    assert list(arm.parts) == ["base"] and list(arm.joints) == ["turntable"]
    assert [j.name for j in evaluate(arm).joints] == ["turntable"]
