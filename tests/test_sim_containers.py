"""Containers hold what is dropped into them, with the default collision, in MuJoCo and PyBullet.

A 6 mm ball and an 8 mm cube dropped from 2 cm above the rim of each lathed vessel (on its axis,
contents taken out) and of the cabinet's and the desk's open drawers must come to rest on the inner
floor, within 2 mm: the collision pieces are the vessel's own walls, not hulls that close or thicken
them, and contacts are stiff enough that a fall of up to 0.35 m does not sink through a 4 mm floor.
MuJoCo loads the exported MJCF as it is (its timestep and contact settings); PyBullet loads the URDF,
stepped at 1 ms (a URDF cannot carry a timestep, and at PyBullet's default 1/240 s the cube falling
into the vase crosses its floor in one step).
"""

from __future__ import annotations

import os
import runpy
import sys
from dataclasses import replace

import numpy as np
import pytest

from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf

mujoco = pytest.importorskip("mujoco")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _sim_programs import salad_bowl  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VESSELS = [("fruit_bowl", "bowl"), ("mug", "body"), ("wine_glass", "bowl"), ("vase", "body"), ("salad_bowl", "bowl")]
DRAWERS = [("cabinet", "drawer_upper", 0.25), ("desk", "drawer_1", 0.3)]  # example, drawer, opened by (m)
BALL = 0.006  # m radius: fits the vase's neck
CUBE = 0.004  # m half side
PROBES = [("ball", BALL), ("cube", CUBE)]


def _program(example: str):
    return (
        salad_bowl()
        if example == "salad_bowl"
        else runpy.run_path(os.path.join(ROOT, "examples", f"{example}.py"))["scene"]
    )


def _vessel(example: str, part: str):
    """The scene with only the vessel (and what it stands on), contents taken out."""
    scene = evaluate(_program(example))
    keep = [p for p in scene.parts if p.path == part]
    assert keep, [p.path for p in scene.parts]
    return replace(scene, parts=tuple(keep), joints=()), keep[0]


def _inner_floor(part, xy=None) -> tuple[np.ndarray, float]:
    """(x, y: the box's centre unless given) and the height of the highest surface on the vertical
    through it: the inner floor."""
    xy = (part.bounds[0][:2] + part.bounds[1][:2]) / 2 if xy is None else np.asarray(xy)
    tri = part.vertices[part.faces]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    v0, v1, p = (b - a)[:, :2], (c - a)[:, :2], xy - a[:, :2]
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    ok = np.abs(det) > 1e-15
    s = np.where(ok, (p[:, 0] * v1[:, 1] - p[:, 1] * v1[:, 0]) / np.where(ok, det, 1), -1)
    t = np.where(ok, (v0[:, 0] * p[:, 1] - v0[:, 1] * p[:, 0]) / np.where(ok, det, 1), -1)
    hit = ok & (s >= -1e-9) & (t >= -1e-9) & (s + t <= 1 + 1e-9)
    z = (a[:, 2] + s * (b - a)[:, 2] + t * (c - a)[:, 2])[hit]
    return xy, float(z.max())


def _floor_reach(part, xy, floor: float) -> float:
    """How far from (x, y) a probe may end up, still on the floor: 3 cm, or farther to the edge
    of a flat floor (its farthest vertex at the floor's height), where a bouncing cube may slide."""
    at = part.vertices[np.abs(part.vertices[:, 2] - floor) < 1e-6]
    return max(0.03, float(np.hypot(*(at[:, :2] - xy).T).max(initial=0.0)))


def _container(name: str):
    """(scene, joint values, x, y of the drop, inner floor z, rim z, the floor's reach from x, y)."""
    drawer = next((d for d in DRAWERS if d[0] == name), None)
    if drawer is None:
        scene, part = _vessel(name, dict(VESSELS)[name])
        xy, floor = _inner_floor(part)
        return scene, {}, xy, floor, float(part.bounds[1][2]), _floor_reach(part, xy, floor)
    example, joint, opened = drawer
    scene = evaluate(_program(example))
    box = next(p for p in scene.parts if p.path == f"{joint}/box")
    (slide,) = [j for j in scene.joints if j.name == joint]
    axis = slide.axis / np.linalg.norm(slide.axis)
    assert abs(axis[2]) < 1e-9
    lo, hi = box.bounds
    # Over the drawer's floor, 12 cm behind its front wall once pulled out: clear of the carcass above.
    front = lo[:2] if axis[1] < 0 else hi[:2]
    xy = np.array([(lo[0] + hi[0]) / 2, front[1] - np.sign(axis[1]) * 0.12])
    _, floor = _inner_floor(box, xy)
    return scene, {joint: opened}, xy + opened * axis[:2], floor, float(hi[2]), _floor_reach(box, xy, floor)


CONTAINERS = [v[0] for v in VESSELS] + [d[0] for d in DRAWERS]


@pytest.fixture(scope="module", params=CONTAINERS)
def container(request, tmp_path_factory):
    scene, joints, xy, floor, rim, reach = _container(request.param)
    out = tmp_path_factory.mktemp(request.param)
    return {
        "mjcf": export_mjcf(scene, out / "mjcf" / "robot.xml"),
        "urdf": export_urdf(scene, out / "urdf" / "robot.urdf"),
        "joints": joints,
        "xy": xy,
        "floor": floor,
        "rim": rim,
        "reach": reach,
    }


def _drop_at(container, size: float) -> tuple[float, float, float]:
    return (*container["xy"], container["rim"] + 0.02 + size)


@pytest.mark.parametrize(("probe", "size"), PROBES, ids=[p[0] for p in PROBES])
def test_a_ball_and_a_cube_dropped_over_the_rim_rest_on_the_inner_floor_in_mujoco(container, probe, size):
    spec = mujoco.MjSpec.from_file(str(container["mjcf"]))
    body = spec.worldbody.add_body(name="probe", pos=list(_drop_at(container, size)))
    body.add_freejoint()
    kind = mujoco.mjtGeom.mjGEOM_SPHERE if probe == "ball" else mujoco.mjtGeom.mjGEOM_BOX
    body.add_geom(type=kind, size=[size, 0, 0] if probe == "ball" else [size] * 3, density=1000)
    model = spec.compile()
    data = mujoco.MjData(model)
    for name, q in container["joints"].items():  # the exported servo holds the drawer open
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = q
        data.ctrl[model.actuator(name).id] = q
    for _ in range(int(3.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    at = data.xpos[model.body("probe").id]
    assert at[2] == pytest.approx(container["floor"] + size, abs=2e-3), (at, container["floor"])
    assert np.hypot(*(at[:2] - container["xy"])) < container["reach"]  # over the floor, not out


@pytest.mark.parametrize(("probe", "size"), PROBES, ids=[p[0] for p in PROBES])
def test_a_ball_and_a_cube_dropped_over_the_rim_rest_on_the_inner_floor_in_pybullet(container, probe, size):
    pb = pytest.importorskip("pybullet")
    client = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=client)
        pb.setPhysicsEngineParameter(fixedTimeStep=0.001, physicsClientId=client)
        body = pb.loadURDF(str(container["urdf"]), useFixedBase=True, physicsClientId=client)
        names = {
            pb.getJointInfo(body, k, physicsClientId=client)[1].decode(): k
            for k in range(pb.getNumJoints(body, physicsClientId=client))
        }
        for name, q in container["joints"].items():
            pb.resetJointState(body, names[name], q, physicsClientId=client)
            pb.setJointMotorControl2(
                body, names[name], pb.POSITION_CONTROL, targetPosition=q, force=1000, physicsClientId=client
            )
        if probe == "ball":
            shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=size, physicsClientId=client)
        else:
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[size] * 3, physicsClientId=client)
        mass = 1000 * (4 / 3 * np.pi * size**3 if probe == "ball" else 8 * size**3)
        thing = pb.createMultiBody(mass, shape, basePosition=_drop_at(container, size), physicsClientId=client)
        for _ in range(3000):
            pb.stepSimulation(physicsClientId=client)
        at = np.array(pb.getBasePositionAndOrientation(thing, physicsClientId=client)[0])
    finally:
        pb.disconnect(client)
    assert at[2] == pytest.approx(container["floor"] + size, abs=2e-3), (at, container["floor"])
    assert np.hypot(*(at[:2] - container["xy"])) < container["reach"]  # over the floor, not out


@pytest.mark.parametrize(("example", "part"), VESSELS, ids=[v[0] for v in VESSELS])
def test_lathed_collision_pieces_fit_the_wall_within_a_millimetre(example, part):
    from adsl.export.collision import _volume, part_geoms

    _, leaf = _vessel(example, part)
    geoms = part_geoms(leaf.path, leaf.kind, None, leaf.vertices, leaf.faces, "auto")
    assert all(g.kind == "convex" and g.complete for g in geoms)
    tri = leaf.vertices[leaf.faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    added = sum(_volume(g.vertices, g.faces) for g in geoms) - _volume(leaf.vertices, leaf.faces)
    assert added / (area / 2) < 1e-3  # mean thickness the pieces add to each side of the wall
    points = np.concatenate([g.vertices for g in geoms])
    assert (points >= leaf.bounds[0] - 1e-3).all() and (points <= leaf.bounds[1] + 1e-3).all()
