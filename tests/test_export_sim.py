"""Simulation-ready exports: exact collision geometry, MJCF, and what MuJoCo/PyBullet make of them."""

from __future__ import annotations

import glob
import json
import math
import os
import runpy

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from adsl import Asset, Cone, Cube, Cylinder, Sphere, boolean_difference, scale_shape, translate_shape
from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf
from adsl.export.collision import exact_primitive, part_geoms, winding_numbers
from adsl.transforms import rotate_shape

# slow: convex decompositions and MuJoCo loads
pytestmark = pytest.mark.slow

mujoco = pytest.importorskip("mujoco")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = sorted(glob.glob(os.path.join(ROOT, "examples", "*.py")))
BALL = 0.02


def _example(name: str):
    return evaluate(runpy.run_path(os.path.join(ROOT, "examples", f"{name}.py"))["scene"])


@pytest.fixture(scope="module")
def cabinet(tmp_path_factory):
    """The cabinet example exported three ways: name -> path."""
    scene = _example("cabinet")
    out = tmp_path_factory.mktemp("cabinet")
    return {
        "urdf": export_urdf(scene, out / "auto" / "robot.urdf"),
        "mjcf": export_mjcf(scene, out / "auto" / "robot.xml"),
        "urdf_mesh": export_urdf(scene, out / "mesh" / "robot.urdf", collision="mesh"),
        "mjcf_mesh": export_mjcf(scene, out / "mesh" / "robot.xml", collision="mesh"),
    }


def drop_ball(path: str, at, joints: dict[str, float], seconds: float = 2.0) -> np.ndarray:
    """Where a 2 cm ball dropped at ``at`` rests after ``seconds``, the joints held at ``joints``."""
    spec = mujoco.MjSpec.from_file(str(path))
    body = spec.worldbody.add_body(name="probe_ball", pos=list(at))
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[BALL, 0, 0], density=1000)
    model = spec.compile()
    data = mujoco.MjData(model)
    for name, q in joints.items():
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = q
        if model.nu:  # an MJCF's position servos hold the pose
            data.ctrl[model.actuator(name).id] = q
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
    return data.xpos[model.body("probe_ball").id].copy()


# The cabinet's numbers (examples/cabinet.py): upper drawer floor top at 0.259 + 0.012,
# the middle board's top at 0.5 + 0.009.
DRAWER = ((0.0, -0.3, 0.6), {"drawer_upper": 0.25}, 0.271 + BALL)
COMPARTMENT = ((-0.1, -0.1, 0.65), {"door_left": 1.5, "door_right": 1.5}, 0.509 + BALL)


@pytest.mark.parametrize("fmt", ["urdf", "mjcf"])
@pytest.mark.parametrize("experiment", [DRAWER, COMPARTMENT], ids=["ball_in_drawer", "ball_in_compartment"])
def test_ball_rests_inside_with_auto_collision(cabinet, fmt, experiment):
    at, joints, rest_z = experiment
    where = drop_ball(cabinet[fmt], at, joints)
    assert where[2] == pytest.approx(rest_z, abs=2e-3), where
    assert np.hypot(where[0] - at[0], where[1] - at[1]) < 0.01, where


@pytest.mark.parametrize("fmt", ["urdf_mesh", "mjcf_mesh"])
@pytest.mark.parametrize("experiment", [DRAWER, COMPARTMENT], ids=["ball_in_drawer", "ball_in_compartment"])
def test_one_mesh_per_link_keeps_the_ball_out(cabinet, fmt, experiment):
    """Why the default exists: a link's single mesh collides as its convex hull."""
    at, joints, rest_z = experiment
    where = drop_ball(cabinet[fmt], at, joints)
    assert abs(where[2] - rest_z) > 0.05, where


def test_sidecar_counts_collision_geoms_and_mass(cabinet):
    side = json.load(open(cabinet["urdf"][: -len(".urdf")] + ".joint_states.json"))
    # 7 carcass boards + 2 doors x (panel, handle) + 2 drawers x (5 box walls, panel, handle).
    assert side["collision"] == {"box": 7 + 4 + 2 * 7}
    mesh = json.load(open(cabinet["urdf_mesh"][: -len(".urdf")] + ".joint_states.json"))
    assert mesh["collision"] == {"mesh": 5}
    from adsl.materials import MATERIALS

    parts = _example("cabinet").parts
    assert all(p.material for p in parts)  # wood boards, steel handles
    assert side["mass_kg"] == pytest.approx(sum(p.volume() * MATERIALS[p.material].density for p in parts), rel=1e-6)


def _single(shape):
    asset = Asset("a")
    asset.attach_part("p", shape)
    part = evaluate(asset).parts[0]
    return part, part_geoms(part.path, part.kind, part.primitive, part.vertices, part.faces, "auto")


def test_open_box_splits_into_floor_and_walls():
    box = Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1))
    cavity = translate_shape(scale_shape(box, (0.9, 0.9, 1.0)), (0, 0, 0.02))
    part, geoms = _single(boolean_difference(box, cavity))
    assert [g.kind for g in geoms] == ["box"] * 5
    assert sum(np.prod(g.size) for g in geoms) == pytest.approx(part.volume(), rel=1e-9)
    centre = np.array([[0.0, 0.0, 0.12]])  # inside the cavity: no piece may cover it
    for g in geoms:
        local = (centre - g.pose[:3, 3]) @ g.pose[:3, :3]
        assert (np.abs(local) > np.asarray(g.size) / 2 + 1e-9).any()


def test_convex_and_concave_parts():
    _, cone = _single(Cone(0.1, 0.02, height=0.2))
    assert [g.kind for g in cone] == ["convex"]  # a cone is its own hull
    _, egg = _single(scale_shape(Sphere(0.1), (1.0, 1.0, 1.5)))
    assert [g.kind for g in egg] == ["convex"]  # squashed: no longer a sphere
    ring = boolean_difference(Cylinder(0.1, height=0.05), Cylinder(0.06, height=0.2))
    _, pieces = _single(ring)
    assert 3 <= len(pieces) <= 400 and {g.kind for g in pieces} == {"convex"}  # ring segments (a lathe)
    assert min(np.linalg.norm(g.vertices[:, :2], axis=1).min() for g in pieces) > 0.06 - 1e-3  # wall not thickened
    hole = np.array([[0.0, 0.0, 0.0]])  # the ring's hole stays open
    for g in pieces:
        tri = g.vertices[g.faces]
        assert winding_numbers(hole, tri)[0] < 0.5
    # Every piece stays close to the ring: no hull reaches across the hole.
    assert max(np.linalg.norm(g.vertices[:, :2], axis=1).max() for g in pieces) < 0.1 + 1e-3


@settings(max_examples=25, deadline=None)
@given(
    outer=st.floats(0.01, 0.3),
    wall=st.floats(0.05, 0.6),
    height=st.floats(0.02, 0.4),
    tilt=st.floats(0.0, 90.0),
)
def test_a_boolean_tube_is_a_lathe_when_its_walls_have_different_segment_counts(outer, wall, height, tilt):
    """Tessellation by size gives a Cylinder - Cylinder's two walls their own counts; its
    rings are still one surface of revolution, so the pieces are its ring segments."""
    from adsl.export.lathe import SAGITTA, lathe_pieces

    inner = outer * (1 - wall)
    tube = boolean_difference(Cylinder(outer, height=height), Cylinder(inner, height=2 * height))
    tube = rotate_shape(tube, axis="x", angle=tilt)
    part = _single(tube)[0]
    radius = np.linalg.norm(
        np.cross(part.vertices, [0.0, -math.sin(math.radians(tilt)), math.cos(math.radians(tilt))]), axis=1
    )
    counts = np.unique(np.round(radius / outer, 6), return_counts=True)[1]
    assume(len(set(counts.tolist())) > 1)  # the case the recogniser used to reject
    pieces = lathe_pieces(part.vertices, part.faces)
    assert pieces is not None
    axis = np.array([0.0, -math.sin(math.radians(tilt)), math.cos(math.radians(tilt))])
    points = np.concatenate(pieces)
    r = np.linalg.norm(np.cross(points, axis), axis=1)
    sag = outer * (1 - math.cos(math.pi / 12))  # the coarsest ring's chord sag (12 segments a turn)
    eps = 1e-6 * max(outer, height)  # the recogniser's own tolerance: pieces are read back from crossings
    assert r.min() >= inner - SAGITTA - eps and r.max() <= outer + eps  # the wall is not thickened
    assert np.abs(points @ axis).max() <= height / 2 + eps
    _, geoms = _single(tube)
    assert {g.kind for g in geoms} == {"convex"}
    # mid-wall, a little off the seam angle, where two ring segments meet (a probe on their shared face
    # is in neither); (x, y, 0) of the tube's frame turned by the same tilt about x
    off, t = 0.01, math.radians(tilt)
    hole = np.zeros((1, 3))
    mid_wall = (
        0.5 * (inner + outer) * np.array([[math.cos(off), math.sin(off) * math.cos(t), math.sin(off) * math.sin(t)]])
    )
    assert all(winding_numbers(hole, g.vertices[g.faces])[0] < 0.5 for g in geoms)  # the hole stays open
    assert any(winding_numbers(mid_wall, g.vertices[g.faces])[0] > 0.5 for g in geoms)  # the wall is covered
    assert sum(_hull_volume(g) for g in geoms) == pytest.approx(
        part.volume(), rel=0.02, abs=2 * math.pi * outer * height * sag
    )


def _hull_volume(g) -> float:
    tri = g.vertices[g.faces]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6)


@settings(max_examples=40, deadline=None)
@given(
    angles=st.tuples(*[st.floats(-math.pi, math.pi)] * 3),
    size=st.tuples(*[st.floats(0.01, 2.0)] * 3),
    offset=st.tuples(*[st.floats(-5, 5)] * 3),
)
def test_rotated_cube_is_an_exact_box(angles, size, offset):
    shape = Cube(size, center=offset)
    for axis, angle in zip("xyz", angles, strict=True):
        shape = rotate_shape(shape, axis=axis, angle=math.degrees(angle))
    part, geoms = _single(shape)
    (g,) = geoms
    assert g.kind == "box"
    assert np.allclose(g.size, size, rtol=1e-9)
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]) * g.size
    placed = corners @ g.pose[:3, :3].T + g.pose[:3, 3]
    assert np.allclose(np.sort(placed, axis=0), np.sort(part.vertices, axis=0), atol=1e-9)
    assert np.linalg.det(g.pose[:3, :3]) == pytest.approx(1.0)


def test_cylinder_and_sphere_keep_their_axes():
    _, (cyl,) = _single(Cylinder(0.05, p0=(0, 0, 0), p1=(0.3, 0.4, 0)))
    assert cyl.kind == "cylinder" and cyl.size == pytest.approx((0.05, 0.5))
    assert cyl.pose[:3, 2] == pytest.approx(np.array([0.6, 0.8, 0]))
    assert cyl.pose[:3, 3] == pytest.approx(np.array([0.15, 0.2, 0]))
    _, (ball,) = _single(Sphere(0.2, center=(1, 2, 3)))
    assert ball.kind == "sphere" and ball.size == pytest.approx((0.2,))
    sheared = np.eye(4)
    sheared[0, 1] = 0.3
    assert exact_primitive("cube", sheared) is None


def test_bad_collision_mode_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"collision must be one of 'auto', 'convex', 'mesh', got 'hull'"):
        export_urdf(_example("chair"), tmp_path / "a.urdf", collision="hull")
    with pytest.raises(ValueError, match="export_mjcf: collision"):
        export_mjcf(_example("chair"), tmp_path / "a.xml", collision=3)


def _link_poses(model, data, names):
    mujoco.mj_kinematics(model, data)
    return {n: (data.xpos[model.body(n).id].copy(), data.xmat[model.body(n).id].reshape(3, 3).copy()) for n in names}


@pytest.mark.parametrize("name", ["cabinet", "laptop"])
def test_urdf_and_mjcf_agree_on_forward_kinematics(tmp_path, name):
    scene = _example(name)
    urdf = mujoco.MjModel.from_xml_path(export_urdf(scene, tmp_path / "r.urdf"))
    mjcf = mujoco.MjModel.from_xml_path(export_mjcf(scene, tmp_path / "r.xml"))
    rng = np.random.default_rng(1)
    for _ in range(3):
        values = {j.name: rng.uniform(*(j.limit or (-3, 3))) for j in scene.joints if j.joint_type != "fixed"}
        poses = []
        for model in (urdf, mjcf):
            data = mujoco.MjData(model)
            for j, q in values.items():
                data.qpos[model.jnt_qposadr[model.joint(j).id]] = q
            names = [model.body(i).name for i in range(1, model.nbody) if model.body(i).name in values]
            poses.append(_link_poses(model, data, names))
        frames = scene.link_frames(values)
        assert sorted(poses[0]) == sorted(poses[1]) == sorted(values)
        for link, (pos, rot) in poses[1].items():
            assert np.allclose(pos, poses[0][link][0], atol=1e-9) and np.allclose(rot, poses[0][link][1], atol=1e-9)
            assert np.allclose(pos, frames[link][:3, 3], atol=1e-9)
    # The same masses and collision geoms in both files (MuJoCo fuses a URDF's static root into the world).
    for link in values:
        assert urdf.body(link).mass[0] == pytest.approx(mjcf.body(link).mass[0], rel=1e-12)
    moving = [mjcf.body(link).id for link in values]
    assert sorted(urdf.geom_type[urdf.geom_bodyid > 0]) == sorted(
        t for t, b, c in zip(mjcf.geom_type, mjcf.geom_bodyid, mjcf.geom_contype, strict=True) if b in moving and c
    )


@pytest.mark.parametrize("path", EXAMPLES, ids=[os.path.basename(p)[:-3] for p in EXAMPLES])
def test_every_example_loads_in_mujoco_and_pybullet(tmp_path, path):
    scene = evaluate(runpy.run_path(path)["scene"])
    urdf = export_urdf(scene, tmp_path / "robot.urdf")
    mjcf = export_mjcf(scene, tmp_path / "robot.xml")
    for file in (urdf, mjcf):
        model = mujoco.MjModel.from_xml_path(file)
        data = mujoco.MjData(model)
        if model.nkey:
            mujoco.mj_resetDataKeyframe(model, data, 0)
        for _ in range(200):
            mujoco.mj_step(model, data)
        assert not any(w.number for w in data.warning), (file, [w.number for w in data.warning])
        assert np.isfinite(data.qpos).all()
    pybullet = pytest.importorskip("pybullet")
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(urdf, physicsClientId=client)
        assert body >= 0
        assert pybullet.getNumJoints(body, physicsClientId=client) == sum(j.joint_type != "fixed" for j in scene.joints)
        pybullet.stepSimulation(physicsClientId=client)
    finally:
        pybullet.disconnect(client)


def test_a_primitive_matrix_that_lies_about_the_mesh_is_ignored():
    part, _ = _single(Cube(0.2))
    wrong = part.primitive.copy()
    wrong[:3, :3] *= 3  # claims a box three times the mesh
    (g,) = part_geoms(part.path, part.kind, wrong, part.vertices, part.faces, "auto")
    assert g.kind == "box" and np.allclose(g.size, 0.2)  # from the mesh's own planes, not the claim


def test_convex_mode_writes_only_convex_meshes(tmp_path):
    scene = _example("cabinet")
    path = export_urdf(scene, tmp_path / "robot.urdf", collision="convex")
    side = json.load(open(tmp_path / "robot.joint_states.json"))
    assert side["collision"] == {"convex": 7 + 4 + 2 * 7}
    assert drop_ball(path, *DRAWER[:2])[2] == pytest.approx(DRAWER[2], abs=2e-3)


# For CoACD: no boxes, lathe, prism layers or thin pieces (and the tests turn slabs off).
FREE_FORM = boolean_difference(Sphere(0.1), Cube(0.1, center=(0.05, 0.05, 0.05)))


def test_a_slow_decomposition_falls_back_to_the_hull(monkeypatch):
    from adsl.export import collision, slabs

    monkeypatch.setattr(collision, "DECOMPOSE_SECONDS", 0.0)
    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    monkeypatch.setattr(slabs, "MAX_PIECES", 0)  # leave the part to CoACD
    monkeypatch.setenv("ADSL_CACHE_DIR", "off")
    _, pieces = _single(FREE_FORM)
    assert len(pieces) == 1 and pieces[0].kind == "convex" and not pieces[0].complete


def test_a_timed_out_decomposition_is_reported_in_the_export_and_the_reply(tmp_path, monkeypatch):
    from adsl.export import collision, slabs
    from adsl_mcp.tools.exports import sim_summary

    monkeypatch.setattr(collision, "DECOMPOSE_SECONDS", 0.0)
    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    monkeypatch.setattr(slabs, "MAX_PIECES", 0)
    monkeypatch.setenv("ADSL_CACHE_DIR", "off")
    asset = Asset("Ring")
    asset.attach_part("ring", FREE_FORM)
    asset.attach_part("foot", Cube(0.05, center=(0, 0, -0.05)))
    export_urdf(asset, tmp_path / "robot.urdf")
    side = json.load(open(tmp_path / "robot.joint_states.json"))
    assert side["collision_incomplete"] == ["ring"]
    text = sim_summary(side)
    assert "ring" in text and "timed out" in text and "one convex hull" in text


def test_a_swept_handle_is_halved_into_pieces_that_keep_its_opening():
    from adsl.export.collision import _volume

    handle = next(p for p in _example("mug").parts if p.path == "handle")
    geoms = part_geoms(handle.path, handle.kind, None, handle.vertices, handle.faces, "auto")
    assert 2 <= len(geoms) <= 48 and all(g.kind == "convex" and g.complete for g in geoms)
    tri = handle.vertices[handle.faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    added = sum(_volume(g.vertices, g.faces) for g in geoms) - _volume(handle.vertices, handle.faces)
    assert added / (area / 2) < 1e-3  # mean thickness added to its surface
    opening = (handle.bounds[0] + handle.bounds[1]) / 2  # inside the handle's loop, outside its bar
    assert winding_numbers(opening[None], tri)[0] < 0.5
    assert all(winding_numbers(opening[None], g.vertices[g.faces])[0] < 0.5 for g in geoms)


def test_mjcf_gives_each_colour_of_a_link_its_own_visual_geom(tmp_path):
    scene = _example("laptop")
    model = mujoco.MjModel.from_xml_path(export_mjcf(scene, tmp_path / "robot.xml"))
    several = 0
    for link in {p.link for p in scene.parts}:
        colours = {(tuple(round(c, 4) for c in p.color), round(p.alpha, 4)) for p in scene.parts if p.link == link}
        several += len(colours) > 1
        body = 1 if link == "base" else model.body(link).id  # body 1: the root
        visual = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body and model.geom_group[g] == 2]
        pictured = [g for g in visual if (np.asarray(model.mat_texid[model.geom_matid[g]]) >= 0).any()]
        plain = [g for g in visual if g not in pictured]  # a picture on a part is a textured piece of its own
        rgba = {tuple(round(float(x), 4) for x in model.mat_rgba[model.geom_matid[g]]) for g in plain}
        assert len(plain) == len(colours)
        assert rgba == {(*c, a) for c, a in colours}
        assert len(pictured) == sum(len(p.textures) > 0 for p in scene.parts if p.link == link)
    assert several  # the laptop's screen and keyboard differ from their shells


def _inside_hull(points: np.ndarray, g) -> np.ndarray:
    """Which points lie inside the convex geom ``g`` (its triangles' planes, outward normals)."""
    tri = g.vertices[g.faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return ((points[:, None, :] - tri[None, :, 0]) * n[None]).sum(axis=-1).max(axis=1) < -1e-12


def _covers_within(part, geoms, tol: float) -> None:
    """The pieces fill the part (their volume is at least its volume) and add less than ``tol``
    of mean thickness to its surface."""
    from adsl.export.collision import _volume

    tri = part.vertices[part.faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    volume = _volume(part.vertices, part.faces)
    total = sum(_volume(g.vertices, g.faces) for g in geoms)
    assert total >= volume * (1 - 1e-6) and (total - volume) / (area / 2) < tol, (total, volume)


def test_the_flange_is_cut_into_prism_layers_that_keep_its_bolt_holes_and_bore_open(monkeypatch):
    from adsl.export import collision

    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    monkeypatch.setattr(collision, "_raw_pieces", lambda *a: pytest.fail("CoACD ran on the flange"))
    (body,) = _example("flange").parts
    geoms = part_geoms(body.path, body.kind, None, body.vertices, body.faces, "auto")
    assert 20 <= len(geoms) <= 400 and all(g.kind == "convex" and g.complete for g in geoms)
    _covers_within(body, geoms, 2e-4)
    # Down each bolt hole's axis (radius 7 mm at 68 mm) and the bore's: no piece reaches in by 1 mm.
    z = np.linspace(0.001, 0.013, 7)
    axes = [(0.068 * math.cos(a), 0.068 * math.sin(a)) for a in np.radians(np.arange(0, 360, 60))]
    for cx, cy, r in [(x, y, 0.007) for x, y in axes] + [(0.0, 0.0, 0.022)]:
        ring = np.array(
            [
                (cx + (r - 1e-3) * math.cos(t), cy + (r - 1e-3) * math.sin(t), h)
                for t in np.linspace(0, 2 * math.pi, 24, endpoint=False)
                for h in z
            ]
        )
        hits = np.any([_inside_hull(ring, g) for g in geoms], axis=0)
        assert not hits.any(), (cx, cy, ring[hits][:3])


@settings(max_examples=8, deadline=None)
@given(st.integers(1, 5), st.floats(0.004, 0.015), st.floats(0.005, 0.03))
def test_a_plate_with_holes_is_covered_by_prisms_with_the_holes_open(holes, radius, thickness):
    from adsl import radial_shapes
    from adsl.export.collision import Geom, convex_cover

    plate = Cube((0.2, 0.12, thickness), center=(0, 0, thickness / 2))
    cut = radial_shapes([Cylinder(radius, height=1.0) for _ in range(holes)], radius=0.045, axis="+z")
    part = _single(boolean_difference(plate, cut))[0]
    pieces, complete = convex_cover(part.vertices, part.faces)
    geoms = [Geom("convex", "p", np.eye(4), (), v, f) for v, f in pieces]
    assert complete and len(geoms) <= 400
    _covers_within(part, geoms, 1e-3)
    for k in range(holes):
        a = 2 * math.pi * k / holes
        axis = np.array([(0.045 * math.cos(a), 0.045 * math.sin(a), h) for h in np.linspace(0, thickness, 5)])
        assert not np.any([_inside_hull(axis, g) for g in geoms])


@settings(max_examples=8, deadline=None)
@given(st.floats(0.02, 0.06), st.floats(0.12, 0.3), st.floats(0.15, 0.4))
def test_an_extruded_rounded_u_is_one_prism_layer_along_its_extrusion(width, depth, height):
    """A book's cover (a U round-cornered at the spine, extruded): its boards' large faces are
    not the axis to cut along; along the extrusion it is one exact layer of a few pieces."""
    from adsl import Rectangle, extrude, offset_profile, profile_difference, profile_union
    from adsl.export.collision import Geom, convex_cover

    board = 0.0025
    outer = Rectangle((width, depth), radius=0.25 * width)
    hole = profile_union(offset_profile(outer, -board), Rectangle((width - 2 * board, depth), center=(0, depth / 2)))
    part = _single(extrude(profile_difference(outer, hole), height, center=(0, 0, height / 2)))[0]
    pieces, complete = convex_cover(part.vertices, part.faces)
    geoms = [Geom("convex", "p", np.eye(4), (), v, f) for v, f in pieces]
    assert complete and len(geoms) <= 16  # the boards' axis made 132 (the spine's corners as slabs)
    for g in geoms:  # each piece spans the whole height: cut along the extrusion
        assert np.ptp(g.vertices[:, 2]) == pytest.approx(height, rel=1e-9)
    _covers_within(part, geoms, 1e-3)
    inside = np.array([[0.0, 0.0, height / 2], [0.0, depth / 4, height / 2]])  # the pages' room stays open
    assert not np.any([_inside_hull(inside, g) for g in geoms])


def test_raised_letters_collide_as_one_hull_per_glyph():
    scene = _example("bookshelf")
    title = next(p for p in scene.parts if p.path.endswith("title"))
    from adsl.meshes import manifold_from_mesh

    glyphs = len(manifold_from_mesh(title.vertices, title.faces).decompose())
    geoms = part_geoms(title.path, title.kind, None, title.vertices, title.faces, "auto")
    assert len(geoms) == glyphs and all(g.kind == "convex" for g in geoms)
    lo, hi = title.bounds
    assert all((g.vertices >= lo - 1e-9).all() and (g.vertices <= hi + 1e-9).all() for g in geoms)
