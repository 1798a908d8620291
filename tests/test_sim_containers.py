"""Containers hold what is dropped into them, with the default collision, in MuJoCo and PyBullet.

A ball dropped on the axis of each lathed vessel (the cabinet's open drawer is
tests/test_export_sim.py's) must come to rest on the inner floor, within 2 mm: the collision
pieces are the vessel's own walls, not hulls that close or thicken them.
"""

from __future__ import annotations

import os
import runpy
import sys
from dataclasses import replace

import numpy as np
import pytest

from adsl.evaluate import evaluate
from adsl.export import export_urdf

mujoco = pytest.importorskip("mujoco")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _sim_programs import salad_bowl  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VESSELS = [("fruit_bowl", "bowl"), ("mug", "body"), ("wine_glass", "bowl"), ("vase", "body"),
           ("salad_bowl", "bowl")]
BALL = 0.006  # m: fits the vase's neck


def _vessel(example: str, part: str):
    """The scene with only the vessel (and what it stands on), contents taken out."""
    asset = salad_bowl() if example == "salad_bowl" else runpy.run_path(
        os.path.join(ROOT, "examples", f"{example}.py"))["scene"]
    scene = evaluate(asset)
    keep = [p for p in scene.parts if p.path == part]
    assert keep, [p.path for p in scene.parts]
    return replace(scene, parts=tuple(keep), joints=()), keep[0]


def _inner_floor(part) -> tuple[np.ndarray, float]:
    """(axis x, y) and the height of the highest surface on the vertical through it: the inner floor."""
    xy = (part.bounds[0][:2] + part.bounds[1][:2]) / 2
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


@pytest.fixture(scope="module", params=VESSELS, ids=[v[0] for v in VESSELS])
def vessel(request, tmp_path_factory):
    scene, part = _vessel(*request.param)
    xy, floor = _inner_floor(part)
    out = tmp_path_factory.mktemp(request.param[0])
    # From 2 cm above the floor: a 1.5 m/s fall from above a tall rim outruns MuJoCo's default
    # soft contact (0.02 s time constant) on a 4 mm floor, whatever the collision pieces.
    drop = (*xy, floor + 0.02)
    return {"urdf": export_urdf(scene, out / "robot.urdf"), "drop": drop, "rest": floor + BALL}


def test_a_ball_rests_on_the_inner_floor_in_mujoco(vessel):
    spec = mujoco.MjSpec.from_file(str(vessel["urdf"]))
    body = spec.worldbody.add_body(name="probe", pos=list(vessel["drop"]))
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[BALL, 0, 0], density=1000)
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(int(2.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    at = data.xpos[model.body("probe").id]
    assert at[2] == pytest.approx(vessel["rest"], abs=2e-3), (at, vessel["rest"])
    assert np.hypot(*(at[:2] - vessel["drop"][:2])) < 0.02


def test_a_ball_rests_on_the_inner_floor_in_pybullet(vessel):
    pb = pytest.importorskip("pybullet")
    client = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=client)
        # 1 ms steps: at PyBullet's default 1/240 s a ball falling into a vase crosses a 5 mm floor in one step.
        pb.setPhysicsEngineParameter(fixedTimeStep=0.001, physicsClientId=client)
        pb.loadURDF(str(vessel["urdf"]), useFixedBase=True, physicsClientId=client)
        shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=BALL, physicsClientId=client)
        ball = pb.createMultiBody(0.01, shape, basePosition=vessel["drop"], physicsClientId=client)
        for _ in range(2000):
            pb.stepSimulation(physicsClientId=client)
        at = np.array(pb.getBasePositionAndOrientation(ball, physicsClientId=client)[0])
    finally:
        pb.disconnect(client)
    assert at[2] == pytest.approx(vessel["rest"], abs=2e-3), (at, vessel["rest"])


def test_a_ball_rests_in_the_open_drawer_in_pybullet(tmp_path):
    """The cabinet's upper drawer pulled 0.25 m open, held by its motor: a 2 cm ball lands on its floor."""
    pb = pytest.importorskip("pybullet")
    scene = evaluate(runpy.run_path(os.path.join(ROOT, "examples", "cabinet.py"))["scene"])
    urdf = export_urdf(scene, tmp_path / "robot.urdf")
    client = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=client)
        pb.setPhysicsEngineParameter(fixedTimeStep=0.001, physicsClientId=client)
        body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        names = {pb.getJointInfo(body, k, physicsClientId=client)[1].decode(): k
                 for k in range(pb.getNumJoints(body, physicsClientId=client))}
        k = names["drawer_upper"]
        pb.resetJointState(body, k, 0.25, physicsClientId=client)
        pb.setJointMotorControl2(body, k, pb.POSITION_CONTROL, targetPosition=0.25, force=1000,
                                 physicsClientId=client)
        shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.02, physicsClientId=client)
        ball = pb.createMultiBody(0.03, shape, basePosition=(0.0, -0.3, 0.4), physicsClientId=client)
        for _ in range(2000):
            pb.stepSimulation(physicsClientId=client)
        at = np.array(pb.getBasePositionAndOrientation(ball, physicsClientId=client)[0])
    finally:
        pb.disconnect(client)
    assert at[2] == pytest.approx(0.271 + 0.02, abs=2e-3), at  # the drawer floor's top, examples/cabinet.py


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
