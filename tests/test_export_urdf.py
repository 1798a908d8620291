"""URDF export checked by independent tools: check_urdf, MuJoCo and yourdfpy FK."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from dataclasses import replace

import _export_scenes as scenes
import numpy as np
import pytest
import trimesh
from external_tools import needs
from hypothesis import given, settings
from hypothesis import strategies as st

from adsl.export import URDFLintError, export_urdf, lint_urdf
from adsl.scene import Part

ARTICULATED = scenes.ARTICULATED


@pytest.fixture(scope="module")
def bundles(tmp_path_factory):
    """Every test scene exported once: name -> (scene, urdf path)."""
    out = {}
    for name, make in scenes.ALL.items():
        scene = make()
        out[name] = (scene, export_urdf(scene, tmp_path_factory.mktemp(name) / f"{name}.urdf"))
    return out


def _sidecar(urdf: str) -> dict:
    return json.load(open(urdf[: -len(".urdf")] + ".joint_states.json"))


@needs(shutil.which("check_urdf") is not None, "check_urdf missing (apt-get install liburdfdom-tools)")
@pytest.mark.parametrize("name", sorted(scenes.ALL))
def test_check_urdf_accepts(bundles, name):
    run = subprocess.run(["check_urdf", bundles[name][1]], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Successfully Parsed XML" in run.stdout


def test_structure_and_names(bundles):
    _scene, path = bundles["cabinet"]
    robot = ET.parse(path).getroot()
    links = [l.get("name") for l in robot.findall("link")]
    # The knob's fixed joint is merged into the drawer: 4 rigid bodies.
    assert links == ["Cabinet", "cabinet_door", "cabinet_door_handle", "cabinet_drawer"]
    joints = {j.get("name"): j for j in robot.findall("joint")}
    assert sorted(joints) == ["door", "drawer", "handle"]
    assert joints["drawer"].get("type") == "prismatic"
    assert joints["handle"].find("parent").get("link") == "cabinet_door"
    limit = joints["door"].find("limit")
    assert (float(limit.get("lower")), float(limit.get("upper"))) == (0.0, 1.6)
    assert float(limit.get("effort")) > 0 and float(limit.get("velocity")) > 0
    side = _sidecar(path)
    assert side["joints"] == {"door": 0.4, "handle": 0.2, "drawer": 0.15}
    assert side["links"]["cabinet/drawer/knob"] == "cabinet_drawer"
    for link in robot.findall("link"):
        meshes = [(link.find("visual/geometry/mesh"), ".obj")]
        meshes += [(m, ".stl") for m in link.findall("collision/geometry/mesh")]
        assert meshes[0][0] is not None and link.find("collision/geometry") is not None
        for mesh, suffix in meshes:
            filename = mesh.get("filename")
            assert not os.path.isabs(filename) and filename.endswith(suffix)
            assert os.path.isfile(os.path.join(os.path.dirname(path), filename))
    arm = ET.parse(bundles["rotated_arm"][1]).getroot()
    types = {j.get("name"): j.get("type") for j in arm.findall("joint")}
    assert types == {"arm": "revolute", "wheel": "continuous"}
    assert arm.get("name") == "Rotated_arm"


def test_inertials_follow_volume_and_density(tmp_path):
    scene = scenes.table()
    heavy = ET.parse(export_urdf(scene, tmp_path / "heavy.urdf", density=2500.0)).getroot()
    mass = float(heavy.find("link/inertial/mass").get("value"))
    volume = sum(p.volume() for p in scene.parts)
    assert mass == pytest.approx(2500.0 * volume, rel=1e-9)
    merged = trimesh.util.concatenate([p.trimesh() for p in scene.parts])
    com = [float(c) for c in heavy.find("link/inertial/origin").get("xyz").split()]
    assert np.allclose(com, merged.center_mass, atol=1e-9)
    inertia = heavy.find("link/inertial/inertia")
    merged.density = 2500.0
    assert float(inertia.get("izz")) == pytest.approx(merged.moment_inertia[2, 2], rel=1e-6)
    # Millimetre scenes are written in metres: 1000x smaller lengths, 1e9x smaller volume.
    mm = replace(
        scene, parts=tuple(replace(p, vertices=p.vertices * 1000, bounds=p.bounds * 1000) for p in scene.parts)
    )
    small = ET.parse(export_urdf(mm, tmp_path / "mm.urdf", density=2500.0, units="mm", collision="mesh")).getroot()
    assert float(small.find("link/inertial/mass").get("value")) == pytest.approx(mass, rel=1e-9)
    stl = small.find("link/collision/geometry/mesh").get("filename")
    assert np.allclose(trimesh.load(tmp_path / stl).bounds, scene.bounds, atol=1e-6)


@pytest.mark.parametrize("name", sorted(scenes.ALL))
def test_mujoco_loads_and_agrees_on_kinematics(bundles, name):
    mujoco = pytest.importorskip("mujoco")
    scene, path = bundles[name]
    model = mujoco.MjModel.from_xml_path(path)
    assert model.njnt == sum(j.joint_type != "fixed" for j in scene.joints)
    assert all(m > 0 for m in model.body_mass[1:])
    data = mujoco.MjData(model)
    values = _test_values(scene)
    names = _sidecar(path)["dsl_joint_names"]
    for i in range(model.njnt):
        data.qpos[model.jnt_qposadr[i]] = values[names[model.joint(i).name]]
    mujoco.mj_kinematics(model, data)
    frames = scene.link_frames(values)
    bodies = {model.body(i).name: i for i in range(model.nbody)}
    checked = 0
    for urdf_link, dsl_link in _sidecar(path)["link_frames"].items():
        if urdf_link not in bodies:  # the static root is fused into MuJoCo's world body
            continue
        i = bodies[urdf_link]
        assert np.allclose(data.xpos[i], frames[dsl_link][:3, 3], atol=1e-9), dsl_link
        assert np.allclose(data.xmat[i].reshape(3, 3), frames[dsl_link][:3, :3], atol=1e-9)
        checked += 1
    assert checked == model.nbody - 1


def _test_values(scene):
    """Joint values away from zero and from the initial pose, inside the limits."""
    values = {}
    for j in scene.joints:
        lo, hi = j.limit if j.limit else (-2.5, 2.5)
        values[j.name] = lo + 0.7 * (hi - lo)
    return values


def _urdf_link_boxes(path, cfg):
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = yourdfpy.URDF.load(path, load_meshes=False, build_collision_scene_graph=False)
    robot.update_cfg(cfg)
    base = robot.base_link
    boxes = {}
    for link in robot.robot.links:
        mesh_el = link.visuals[0].geometry.mesh if link.visuals else None
        if mesh_el is None:
            continue
        mesh = trimesh.load(os.path.join(os.path.dirname(path), mesh_el.filename), force="mesh")
        v = trimesh.transform_points(mesh.vertices, robot.get_transform(link.name, base))
        boxes[link.name] = np.stack([v.min(0), v.max(0)])
    return boxes


def _dsl_link_boxes(scene, links):
    grouped = {}
    for part in scene.parts:
        grouped.setdefault(links[part.link], []).append(part.vertices)
    return {name: np.stack([np.vstack(v).min(0), np.vstack(v).max(0)]) for name, v in grouped.items()}


@pytest.mark.parametrize("name", ARTICULATED)
@pytest.mark.parametrize("pose", ["zero", "initial", "other"])
def test_yourdfpy_forward_kinematics_matches_dsl(bundles, name, pose):
    scene, path = bundles[name]
    side = _sidecar(path)
    if pose == "zero":
        values = {j.name: 0.0 for j in scene.joints}
    elif pose == "initial":
        values = {j.name: j.initial for j in scene.joints}
    else:
        values = _test_values(scene)
    to_dsl = side["dsl_joint_names"]
    cfg = {urdf: values[dsl] for urdf, dsl in to_dsl.items()}
    if pose == "initial":
        assert cfg == pytest.approx(side["joints"])
    got = _urdf_link_boxes(path, cfg)
    want = _dsl_link_boxes(scene.posed(values), side["links"])
    assert sorted(got) == sorted(want)
    for link in want:
        assert np.allclose(got[link], want[link], atol=1e-6), (link, got[link], want[link])


def test_lint_names_the_faulty_link_and_joint(bundles, tmp_path):
    _, path = bundles["cabinet"]
    bundle = tmp_path / "b"
    shutil.copytree(os.path.dirname(path), bundle)
    target = bundle / os.path.basename(path)
    text = target.read_text()
    text = text.replace('lower="0" upper="1.6"', 'lower="1.6" upper="0"')
    text = text.replace('<axis xyz="0 -1 0" />', '<axis xyz="0 0 0" />', 1)
    text = text.replace('<mass value="', '<mass value="-', 1)
    target.write_text(text)
    os.remove(bundle / "meshes" / "cabinet" / "cabinet_door_handle.obj")
    with pytest.raises(URDFLintError) as err:
        lint_urdf(target)
    message = str(err.value)
    assert "joint 'door' limit lower 1.6 > upper 0" in message
    assert "joint 'drawer' has a zero axis" in message
    assert "link 'Cabinet' has non-positive mass" in message
    assert "cabinet_door_handle.obj' does not exist" in message
    assert len(err.value.problems) == 4


def test_lint_rejects_duplicates_orphans_and_open_meshes(tmp_path):
    path = export_urdf(scenes.ALL["laptop"](), tmp_path / "src" / "laptop.urdf", collision="mesh")
    bundle = tmp_path / "b"
    shutil.copytree(os.path.dirname(path), bundle)
    target = bundle / os.path.basename(path)
    text = target.read_text().replace("</robot>", '<link name="lid" /><link name="orphan" />\n</robot>')
    target.write_text(text)
    open_box = trimesh.creation.box()
    open_box.faces = open_box.faces[:-1]
    open_box.export(bundle / "meshes" / "laptop" / "lid.stl")
    with pytest.raises(URDFLintError) as err:
        lint_urdf(target)
    message = str(err.value)
    assert "link name 'lid' is used more than once" in message
    assert "single root" in message and "orphan" in message
    assert "lid.stl' is not watertight" in message


def test_lint_failure_publishes_nothing(tmp_path):
    scene = scenes.laptop()
    lid = scene.part("lid/screen")
    open_lid = replace(lid, faces=lid.faces[:-2])  # an open mesh: no valid collision mesh
    bad = replace(scene, parts=(scene.parts[0], open_lid))
    with pytest.raises(URDFLintError, match="lid.obj' is not watertight"):
        export_urdf(bad, tmp_path / "laptop.urdf")
    assert os.listdir(tmp_path) == []


@pytest.mark.slow
def test_bad_arguments(tmp_path):
    scene = scenes.table()
    with pytest.raises(ValueError, match="density must be a positive number.*-1"):
        export_urdf(scene, tmp_path / "t.urdf", density=-1)
    with pytest.raises(ValueError, match="units 'furlong' is not one of"):
        export_urdf(scene, tmp_path / "t.urdf", units="furlong")
    with pytest.raises(ValueError, match=r"suffix '\.xml'.*\.urdf"):
        export_urdf(scene, tmp_path / "t.xml")
    inverted = replace(scene, parts=tuple(replace(p, faces=p.faces[:, ::-1]) for p in scene.parts))
    with pytest.raises(ValueError, match="non-positive volume"):
        export_urdf(inverted, tmp_path / "t.urdf")
    assert os.listdir(tmp_path) == []


def test_fixed_joints_kept_when_not_merging(tmp_path):
    scene = scenes.cabinet()
    path = export_urdf(scene, tmp_path / "c.urdf", merge_fixed=False)
    robot = ET.parse(path).getroot()
    knob = next(j for j in robot.findall("joint") if j.get("name") == "knob")
    assert knob.get("type") == "fixed" and knob.find("axis") is None
    assert subprocess.run(["check_urdf", path], capture_output=True).returncode == 0
    values = _test_values(scene)
    side = _sidecar(path)
    cfg = {u: values[d] for u, d in side["dsl_joint_names"].items() if u in side["joints"]}
    got = _urdf_link_boxes(path, cfg)
    want = _dsl_link_boxes(scene.posed(values), side["links"])
    for link in want:
        assert np.allclose(got[link], want[link], atol=1e-6), link


def test_interpenetrating_parts_of_one_link_are_weighed_once(tmp_path):
    from adsl import Asset, Cube
    from adsl.evaluate import evaluate

    door = Asset("Door")
    door.attach_part("slab", Cube((1, 1, 1), center=(0, 0, 0.5)))
    door.attach_part("knob", Cube((1, 1, 1), center=(0.5, 0, 0.5)))  # half sunk into the slab
    link = ET.parse(export_urdf(evaluate(door), tmp_path / "door.urdf")).getroot().find("link")
    assert float(link.find("inertial/mass").get("value")) == pytest.approx(1500.0, rel=1e-6)  # not 2000
    com = [float(c) for c in link.find("inertial/origin").get("xyz").split()]
    assert np.allclose(com, (0.25, 0, 0.5), atol=1e-9)
    izz = float(link.find("inertial/inertia").get("izz"))
    union = trimesh.creation.box(extents=(1.5, 1, 1))
    union.density = 1000.0
    assert izz == pytest.approx(union.moment_inertia[2, 2], rel=1e-6)


def test_geometry_free_link_gets_a_tiny_positive_mass(tmp_path):
    scene = scenes.laptop()
    frameless = replace(scene, parts=(scene.parts[0],))  # the lid link keeps no geometry
    robot = ET.parse(export_urdf(frameless, tmp_path / "l.urdf")).getroot()
    lid = next(l for l in robot.findall("link") if l.get("name") == "lid")
    assert lid.find("visual") is None
    assert 0 < float(lid.find("inertial/mass").get("value")) < 1e-3
    assert math.isclose(
        float(robot.find("link/inertial/mass").get("value")), 1000 * scene.parts[0].volume(), rel_tol=1e-9
    )


_angle = st.floats(-math.pi, math.pi, allow_nan=False)
_coord = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=25, deadline=None)
@given(
    st.tuples(_angle, _angle, _angle),
    st.tuples(_coord, _coord, _coord),
    st.tuples(_coord, _coord, _coord).filter(lambda a: np.linalg.norm(a) > 0.1),
    st.sampled_from(["revolute", "prismatic", "continuous"]),
    st.floats(-0.9, 0.9),
)
@pytest.mark.slow
def test_random_joint_frames_match_in_mujoco(tmp_path_factory, euler, offset, axis, kind, q):
    mujoco = pytest.importorskip("mujoco")
    origin = trimesh.transformations.euler_matrix(*euler, "sxyz")
    origin[:3, 3] = offset
    arm = trimesh.creation.box(extents=(0.1, 0.2, 0.3))
    arm.apply_translation((0.05, 0, 0.15))
    arm.apply_transform(origin)
    scene = replace(
        scenes.table(),
        parts=scenes.table().parts + (Part("arm", "arm", arm.vertices, arm.faces),),
        links=(scenes.Link("base", ""), scenes.Link("arm", "arm", "arm")),
        joints=(scenes.joint("arm", kind, "base", "arm", origin, axis, None if kind == "continuous" else (-1.0, 1.0)),),
    )
    path = export_urdf(scene, tmp_path_factory.mktemp("prop") / "p.urdf")
    model = mujoco.MjModel.from_xml_path(path)
    data = mujoco.MjData(model)
    data.qpos[0] = q
    mujoco.mj_kinematics(model, data)
    want = scene.link_frames({"arm": q})["arm"]
    body = model.body("arm").id
    assert np.allclose(data.xpos[body], want[:3, 3], atol=1e-9)
    assert np.allclose(data.xmat[body].reshape(3, 3), want[:3, :3], atol=1e-9)


def test_unnamed_asset_gets_base_link_and_unique_names(tmp_path):
    scene = scenes.cabinet()
    # A label that sanitises to nothing, and a link whose name collides with the root's.
    renamed = replace(scene, label="***")
    robot = ET.parse(export_urdf(renamed, tmp_path / "c.urdf")).getroot()
    assert robot.get("name") == "robot"
    assert robot.find("link").get("name") == "base_link"
    clash = replace(scene, label="cabinet/door")
    names = [l.get("name") for l in ET.parse(export_urdf(clash, tmp_path / "d.urdf")).getroot().findall("link")]
    assert names[:2] == ["cabinet_door", "cabinet_door_1"] and len(set(names)) == len(names)


def test_odd_file_names_and_bad_rates(tmp_path):
    path = export_urdf(scenes.laptop(), tmp_path / "my laptop (v2).urdf")
    meshes = [m.get("filename") for m in ET.parse(path).getroot().iter("mesh")]
    assert meshes and all(m.startswith("meshes/my_laptop__v2/") for m in meshes)
    assert os.path.isfile(tmp_path / "my laptop (v2).joint_states.json")
    scene = scenes.laptop()
    bad = replace(scene, joints=(replace(scene.joints[0], effort=-3.0),))
    with pytest.raises(ValueError, match="joint 'lid' has effort -3.0"):
        export_urdf(bad, tmp_path / "bad.urdf")


def test_a_250_character_link_name_still_exports(tmp_path):
    """The link's mesh file was named after it in full: past 255 bytes, an OSError traceback."""
    long = "l" * 250
    base = scenes.laptop()
    parts = tuple(replace(p, link=long) if p.link == "lid" else p for p in base.parts)
    links = tuple(replace(link, name=long) if link.name == "lid" else link for link in base.links)
    joints = tuple(replace(j, child=long) for j in base.joints)
    scene = replace(base, parts=parts, links=links, joints=joints)
    out = export_urdf(scene, tmp_path / "bundle" / "robot.urdf")
    names = [p.name for p in (tmp_path / "bundle").rglob("*") if p.is_file()]
    assert max(len(n) for n in names) < 200 and str(out).endswith("robot.urdf")
    lint_urdf(tmp_path / "bundle" / "robot.urdf")
