"""Jointed assets move in the simulator as they do in the program.

Every jointed example and two programs of our own (a hinged box, a cart) are
exported, and the files are driven as a simulator user would: in MuJoCo with
the exported servos, and passively by a hand-sized force (actuators=False);
in PyBullet from the URDF, its joint losses taken from ``<dynamics>``.
"""

from __future__ import annotations

import math
import os
import runpy
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf
from adsl.export.mjcf import root_is_free
from adsl.export.urdf import build_model

mujoco = pytest.importorskip("mujoco")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _sim_programs import cart, desk_fan, hinged_box, nightstand  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
JOINTED = ["cabinet", "desk", "laptop", "propeller_plane", "hinged_box", "cart", "nightstand", "desk_fan"]
HAND = 10.0  # N: a hand's pull on a drawer, or at a door's or lid's far edge
PUSH = 5.0  # N on the cart
ANGLE_TOL, SLIDE_TOL = 0.035, 0.005


PROGRAMS = {"hinged_box": hinged_box, "cart": cart, "nightstand": nightstand, "desk_fan": desk_fan}


def _scene(name: str):
    if name in PROGRAMS:
        return evaluate(PROGRAMS[name]())
    return evaluate(runpy.run_path(os.path.join(ROOT, "examples", f"{name}.py"))["scene"])


@pytest.fixture(scope="module", params=JOINTED)
def exported(request, tmp_path_factory):
    scene = _scene(request.param)
    out = tmp_path_factory.mktemp(request.param)
    return {
        "name": request.param,
        "scene": scene,
        "model": build_model(scene),
        "mjcf": export_mjcf(scene, out / "robot.xml"),
        "passive": export_mjcf(scene, out / "passive" / "robot.xml", actuators=False),
        "urdf": export_urdf(scene, out / "robot.urdf"),
    }


def _load(path: str):
    spec = mujoco.MjSpec.from_file(str(path))
    spec.worldbody.add_geom(name="test_floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    model = spec.compile()
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    return model, data


def _run(model, data, seconds: float, each=None) -> None:
    for _ in range(int(seconds / model.opt.timestep)):
        if each is not None:
            each()
        mujoco.mj_step(model, data)


def _moving(model):
    return [j for j in model.joints if j.joint_type != "fixed"]


def _reach(exported, joint) -> float:
    """How far the joint's child link reaches from its axis (m): where a hand pushes a door or lid."""
    model = exported["model"]
    link = next(link for link in model.links if link.name == joint.child)
    points = np.concatenate([p.vertices for p in link.pieces])
    r = points - joint.origin[:3, 3]
    return float(np.linalg.norm(r - np.outer(r @ joint.axis, joint.axis), axis=1).max())


def _lifted(exported, model, data):
    """For the cart: lift it 5 cm and return a step hook that holds its deck there, so a
    wheel turns in the air (what is measured is the wheel, not the cart rolling)."""
    if exported["name"] != "cart":
        return None
    data.qpos[2] += 0.05
    pose = data.qpos[:7].copy()

    def hold():  # pinned: the deck's pose and speed put back before every step
        data.qpos[:7], data.qvel[:6] = pose, 0.0

    return hold


def test_the_root_is_free_only_on_wheels(exported):
    assert root_is_free(exported["model"]) == (exported["name"] == "cart")


def test_the_passive_file_is_the_actuated_one_without_its_actuators(exported):
    """export_asset serves only the actuated MJCF and tells a user to delete <actuator> (and the
    keyframe's ctrl) for passive joints: that must give the actuators=False export exactly."""
    actuated, passive = ET.parse(exported["mjcf"]).getroot(), ET.parse(exported["passive"]).getroot()
    actuated.remove(actuated.find("actuator"))
    for key in [*actuated.iter("key"), *passive.iter("key")]:
        key.attrib.pop("ctrl", None)
    assert ET.tostring(actuated) == ET.tostring(passive)


def test_exported_servos_drive_every_joint_to_its_limits(exported):
    model, data = _load(exported["mjcf"])
    hold = _lifted(exported, model, data)
    for j in _moving(exported["model"]):
        jid, act = model.joint(j.name).id, model.actuator(j.name).id
        adr = model.jnt_qposadr[jid]
        tol = SLIDE_TOL if j.joint_type == "prismatic" else ANGLE_TOL
        ends = j.limit if j.limit is not None else (j.initial - math.pi, j.initial + 2 * math.pi)
        for target in (ends[1], ends[0]):
            data.ctrl[act] = target
            _run(model, data, 3.0, hold)
            assert abs(data.qpos[adr] - target) < tol, (j.name, target, data.qpos[adr])
        mujoco.mj_resetDataKeyframe(model, data, 0)
        hold = _lifted(exported, model, data)


def test_a_hand_moves_every_passive_joint_to_its_limits(exported):
    model, data = _load(exported["passive"])
    assert model.nu == 0
    for j in _moving(exported["model"]):
        if j.limit is None:
            continue
        jid = model.joint(j.name).id
        adr, dof = model.jnt_qposadr[jid], model.jnt_dofadr[jid]
        force = HAND if j.joint_type == "prismatic" else HAND * _reach(exported, j)
        tol = SLIDE_TOL if j.joint_type == "prismatic" else ANGLE_TOL
        for sign, end in ((1, j.limit[1]), (-1, j.limit[0])):
            start = float(data.qpos[adr])
            data.qfrc_applied[:] = 0
            data.qfrc_applied[dof] = sign * force
            _run(model, data, 2.0)
            assert abs(data.qpos[adr] - end) < tol, (j.name, end, data.qpos[adr])
            if j.joint_type == "prismatic" and sign > 0:  # 10 N opens a drawer 0.25 m within 2 s
                assert data.qpos[adr] - start >= 0.25 - 1e-9
        data.qfrc_applied[:] = 0
        mujoco.mj_resetDataKeyframe(model, data, 0)


def test_a_spun_wheel_or_propeller_keeps_turning(exported):
    spinning = [j for j in _moving(exported["model"]) if j.limit is None]
    if not spinning:
        pytest.skip("no continuous joint")
    model, data = _load(exported["passive"])
    for j in spinning:
        mujoco.mj_resetDataKeyframe(model, data, 0)
        jid = model.joint(j.name).id
        adr, dof = model.jnt_qposadr[jid], model.jnt_dofadr[jid]
        hold = _lifted(exported, model, data)
        data.qvel[dof] = 10.0
        start = float(data.qpos[adr])
        _run(model, data, 2.0, hold)
        assert abs(data.qvel[dof]) > 1.0, (j.name, data.qvel[dof])
        assert abs(data.qpos[adr] - start) > 2 * math.pi


def test_a_push_rolls_the_cart(exported):
    if exported["name"] != "cart":
        pytest.skip("only the cart rolls")
    model, data = _load(exported["passive"])
    base = model.body(exported["model"].links[0].name).id
    _run(model, data, 0.5)  # settle on the wheels
    start = data.xpos[base].copy()

    def push():  # along y: the wheels' axles are along x
        data.xfrc_applied[base, :3] = (0, PUSH, 0)

    _run(model, data, 2.0, push)
    moved = data.xpos[base] - start
    assert moved[1] >= 0.10, moved
    assert abs(moved[2]) < 0.005, moved  # rolling, not tipping or bouncing


# -- PyBullet from the URDF --------------------------------------------------
@pytest.fixture
def bullet():
    pybullet = pytest.importorskip("pybullet")
    client = pybullet.connect(pybullet.DIRECT)
    pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
    yield pybullet, client
    pybullet.disconnect(client)


def _bullet_load(bullet, exported):
    pb, client = bullet
    import pybullet_data

    pb.loadURDF(os.path.join(pybullet_data.getDataPath(), "plane.urdf"), physicsClientId=client)
    free = exported["name"] == "cart"
    body = pb.loadURDF(
        str(exported["urdf"]), useFixedBase=not free, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
    )
    joints = {}
    urdf = ET.parse(exported["urdf"]).getroot()
    friction = {
        el.get("name"): float(el.find("dynamics").get("friction"))
        for el in urdf.iter("joint")
        if el.find("dynamics") is not None
    }
    for k in range(pb.getNumJoints(body, physicsClientId=client)):
        name = pb.getJointInfo(body, k, physicsClientId=client)[1].decode()
        joints[name] = k
        if name in friction:  # PyBullet's default motor off; the URDF's dry friction in its place
            pb.setJointMotorControl2(body, k, pb.VELOCITY_CONTROL, force=friction[name], physicsClientId=client)
    for j in exported["model"].joints:
        if j.joint_type != "fixed":
            pb.resetJointState(body, joints[j.name], j.initial, physicsClientId=client)
    return body, joints


def _bullet_run(bullet, seconds: float, each=None) -> None:
    pb, client = bullet
    for _ in range(int(seconds * 240)):
        if each is not None:
            each()
        pb.stepSimulation(physicsClientId=client)


def test_pybullet_servos_and_hands_move_every_joint_to_its_limits(exported, bullet):
    pb, client = bullet
    body, index = _bullet_load(bullet, exported)
    for j in _moving(exported["model"]):
        if j.limit is None:
            continue
        k = index[j.name]
        tol = SLIDE_TOL if j.joint_type == "prismatic" else ANGLE_TOL
        for end in (j.limit[1], j.limit[0]):
            pb.setJointMotorControl2(
                body,
                k,
                pb.POSITION_CONTROL,
                targetPosition=end,
                force=j.effort,
                maxVelocity=j.velocity,
                physicsClientId=client,
            )
            _bullet_run(bullet, 3.0)
            assert abs(pb.getJointState(body, k, physicsClientId=client)[0] - end) < tol, (j.name, end)
        pb.setJointMotorControl2(body, k, pb.VELOCITY_CONTROL, force=0, physicsClientId=client)
        force = HAND if j.joint_type == "prismatic" else HAND * _reach(exported, j)
        start = pb.getJointState(body, k, physicsClientId=client)[0]
        _bullet_run(
            bullet,
            2.0,
            lambda k=k, f=force: pb.setJointMotorControl2(body, k, pb.TORQUE_CONTROL, force=f, physicsClientId=client),
        )
        q = pb.getJointState(body, k, physicsClientId=client)[0]
        assert q >= j.limit[1] - tol, (j.name, q)  # PyBullet's limits are soft: a push may go a little past
        if j.joint_type == "prismatic":
            assert q - start >= 0.25 - 1e-9


def test_pybullet_spun_joints_keep_turning_and_the_cart_rolls(exported, bullet):
    pb, client = bullet
    spinning = [j for j in _moving(exported["model"]) if j.limit is None]
    if not spinning:
        pytest.skip("no continuous joint")
    body, index = _bullet_load(bullet, exported)
    if exported["name"] == "cart":
        _bullet_run(bullet, 0.5)
        start = np.array(pb.getBasePositionAndOrientation(body, physicsClientId=client)[0])
        _bullet_run(
            bullet,
            2.0,
            lambda: pb.applyExternalForce(
                body, -1, (0, PUSH, 0), start.tolist(), pb.WORLD_FRAME, physicsClientId=client
            ),
        )
        moved = np.array(pb.getBasePositionAndOrientation(body, physicsClientId=client)[0]) - start
        assert moved[1] >= 0.10, moved
        return
    for j in spinning:
        k = index[j.name]
        pb.resetJointState(body, k, 0.0, targetVelocity=10.0, physicsClientId=client)
        _bullet_run(bullet, 2.0)
        q, qd = pb.getJointState(body, k, physicsClientId=client)[:2]
        assert abs(qd) > 1.0 and abs(q) > 2 * math.pi, (j.name, q, qd)
