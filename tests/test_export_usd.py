"""USD export: the stage passes USD's own validators and reads back, through
UsdPhysics, as the MJCF of the same asset does in MuJoCo."""

from __future__ import annotations

import glob
import math
import os
import runpy
import shutil
import subprocess
import sys
import warnings

import numpy as np
import pytest

from adsl import Asset, Cube, Cylinder
from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf, export_usd
from adsl.export.usd import axis_frame, principal_inertia

pxr = pytest.importorskip("pxr")
mujoco = pytest.importorskip("mujoco")
from pxr import Gf, Sdf, Usd, UsdGeom, UsdPhysics, UsdShade, UsdUtils, UsdValidation  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = sorted(os.path.basename(p)[:-3] for p in glob.glob(os.path.join(ROOT, "examples", "*.py")))
T = UsdPhysics.ObjectType

# A box whose lid hinges on a tilted axis, with a prismatic tray and a continuous knob on the lid:
# chained joints, an axis no principal axis matches, a negative axis, every joint type.
BOX = """
box = Asset("Box", material="wood")
box.attach_part("body", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1)))
lid = Asset("lid")
lid.attach_part("panel", Cube((0.4, 0.3, 0.02), center=(0, -0.15, 0.01)))
lid.attach_part("knob", Cylinder(0.02, height=0.03, center=(0, -0.25, 0.035), material="steel"))
lid.revolute("knob", axis="+z", origin=(0, -0.25, 0.02), limit=None)
box.attach_part("lid", lid)
box.revolute("lid", axis=(-1, 0, 0.2), origin=(0, 0.15, 0.2), limit=(0, 1.8), initial=0.4)
box.attach_part("tray", Cube((0.3, 0.25, 0.04), center=(0.0, 0.0, 0.05), color=(0.8, 0.1, 0.1)))
box.prismatic("tray", axis="-y", limit=(0, 0.2), initial=0.05)
"""


def _box():
    ns: dict = {"Asset": Asset, "Cube": Cube, "Cylinder": Cylinder}
    exec(BOX, ns)
    return ns["box"]


def _example(name: str):
    return evaluate(runpy.run_path(os.path.join(ROOT, "examples", f"{name}.py"))["scene"])


def _both(scene, out, **options) -> tuple[str, str]:
    return (export_usd(scene, out / "robot.usda", **options), export_mjcf(scene, out / "robot.xml", **options))


def urdf_velocities(scene, out, **options) -> dict[str, float]:
    """Each moving joint's velocity limit as the URDF writes it (MuJoCo has none)."""
    import xml.etree.ElementTree as ET

    options = {k: v for k, v in options.items() if k in ("collision", "units", "density")}
    root = ET.parse(export_urdf(scene, out / "urdf" / "robot.urdf", **options)).getroot()
    return {
        j.get("name"): float(j.find("limit").get("velocity")) for j in root.iter("joint") if j.find("limit") is not None
    }


def validation_errors(stage) -> list[str]:
    """What USD's validators find, as ``type name: message``: every validator of the
    UsdValidation framework (stage metadata, physics bodies, joints, articulations and
    colliders, shading, geometry), which replaces ``usdchecker``'s ComplianceChecker; that
    one runs too where the installed USD still has it (usd-core 26.11 has not)."""
    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    found = [
        f"{e.GetType()} {e.GetName()}: {e.GetMessage()}"
        for e in UsdValidation.ValidationContext(validators).Validate(stage)
    ]
    legacy = getattr(UsdUtils, "ComplianceChecker", None)
    if legacy is not None and stage.GetRootLayer().realPath:
        checker = legacy()
        checker.CheckCompliance(stage.GetRootLayer().realPath)
        found += [*checker.GetErrors(), *checker.GetFailedChecks()]
    return found


# -- reading both files back ------------------------------------------------
def _matrix(gf_matrix) -> np.ndarray:
    return np.array(gf_matrix).T  # Gf multiplies row vectors


def _quat(q) -> np.ndarray:
    # From the components, not through Gf.Rotation: its angle is acos(w), which turns a float32 w near 1
    # (a principal frame turned by 2 mrad) into an error of 5e-5 rad (the laptop's base link).
    w, (x, y, z) = q.GetReal(), q.GetImaginary()
    return np.array(Gf.Matrix3d().SetRotate(Gf.Quatd(w, x, y, z).GetNormalized())).T


def usd_readback(path: str) -> dict:
    """Links, joints and colliders as UsdPhysics's own parser reads the stage, in world terms."""
    stage = Usd.Stage.Open(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # its successor's binding fails in 26.11
        parsed = UsdPhysics.LoadUsdPhysicsFromRange(stage, ["/"])
    link_of = {}
    links = {}
    for prim_path, desc in zip(*parsed[T.RigidBody], strict=True):
        prim = stage.GetPrimAtPath(prim_path)
        name = prim.GetCustomDataByKey("adsl:link")
        link_of[str(prim_path)] = name
        pose = _matrix(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default()))
        mass = UsdPhysics.MassAPI(prim)
        rot = _quat(mass.GetPrincipalAxesAttr().Get())
        inertia = rot @ np.diag(mass.GetDiagonalInertiaAttr().Get()) @ rot.T
        links[name] = dict(
            pose=pose,
            mass=mass.GetMassAttr().Get(),
            com=pose[:3, :3] @ np.array(mass.GetCenterOfMassAttr().Get()) + pose[:3, 3],
            inertia=pose[:3, :3] @ inertia @ pose[:3, :3].T,
            colliders=[str(c) for c in desc.collisions],
            free=prim.HasAPI(UsdPhysics.ArticulationRootAPI),
        )
    joints, fixed_to_world = {}, []
    for kind in (T.RevoluteJoint, T.PrismaticJoint, T.FixedJoint):
        for prim_path, desc in zip(*parsed.get(kind, ([], [])), strict=True):
            prim = stage.GetPrimAtPath(prim_path)
            if not desc.body0:
                fixed_to_world.append(link_of[str(desc.body1)])
                continue
            parent, child = link_of[str(desc.body0)], link_of[str(desc.body1)]
            frame0 = links[parent]["pose"][:3, :3] @ _quat(desc.localPose0Orientation)
            frame1 = links[child]["pose"][:3, :3] @ _quat(desc.localPose1Orientation)
            pose0, pose1 = links[parent]["pose"], links[child]["pose"]
            entry = dict(
                kind=kind,
                parent=parent,
                child=child,
                drive=None,  # the joint's point on each body
                frame0=frame0,
                frame1=frame1,
                k=None if kind == T.FixedJoint else "XYZ".index(str(desc.axis)[-1]),
                anchor=pose0[:3, :3] @ np.array(desc.localPose0Position) + pose0[:3, 3],
                anchor1=pose1[:3, :3] @ np.array(desc.localPose1Position) + pose1[:3, 3],
            )
            if kind != T.FixedJoint:
                entry["axis"] = frame0[:, "XYZ".index(str(desc.axis)[-1])]
                scale = math.radians(1.0) if kind == T.RevoluteJoint else 1.0
                entry["limit"] = (desc.limit.lower * scale, desc.limit.upper * scale) if desc.limit.enabled else None
                if desc.drive.enabled:
                    entry["drive"] = dict(
                        kp=desc.drive.stiffness / scale, kd=desc.drive.damping / scale, effort=desc.drive.forceLimit
                    )
                entry["physx"] = physx_joint(prim, "angular" if kind == T.RevoluteJoint else "linear", scale)
            joints[prim.GetCustomDataByKey("adsl:name")] = entry
    shapes = {}
    for kind in (T.CubeShape, T.CylinderShape, T.SphereShape, T.MeshShape):
        for prim_path, desc in zip(*parsed.get(kind, ([], [])), strict=True):
            material = UsdPhysics.MaterialAPI(stage.GetPrimAtPath(desc.materials[0]))
            prim = stage.GetPrimAtPath(prim_path)
            shape = dict(
                kind=kind, friction=(material.GetStaticFrictionAttr().Get(), material.GetDynamicFrictionAttr().Get())
            )
            if kind == T.CubeShape:
                shape["half"] = np.array(desc.halfExtents)
            elif kind == T.CylinderShape:
                shape["half"] = np.array([desc.radius, desc.halfHeight])
            elif kind == T.SphereShape:
                shape["half"] = np.array([desc.radius])
            else:
                shape["points"] = np.array(UsdGeom.Mesh(prim).GetPointsAttr().Get())
                shape["approximation"] = UsdPhysics.MeshCollisionAPI(prim).GetApproximationAttr().Get()
            if kind != T.MeshShape:
                shape["pos"], shape["rot"] = np.array(desc.localPos), _quat(desc.localRot)
            shapes[str(prim_path)] = shape
    articulations = parsed.get(T.Articulation, ([], []))[1]
    return dict(
        stage=stage,
        links=links,
        joints=joints,
        fixed_to_world=fixed_to_world,
        shapes=shapes,
        articulations=articulations,
    )


def physx_joint(prim, instance: str, scale: float) -> dict:
    """The PhysxSchema joint values by name (usd-core has no PhysxSchema), in SI units and radians."""
    schemas = list(prim.GetMetadata("apiSchemas").GetAddedOrExplicitItems())

    def value(name):  # nan where it is missing, so any comparison with it fails
        attr = prim.GetAttribute(name)
        return attr.Get() if attr and attr.HasAuthoredValue() else math.nan

    axis = f"physxJointAxis:{instance}:"
    return dict(
        applied="PhysxJointAPI" in schemas and f"PhysxJointAxisAPI:{instance}" in schemas,
        velocity=value("physxJoint:maxJointVelocity") * scale,
        armature=value("physxJoint:armature"),
        friction=(value(axis + "staticFrictionEffort"), value(axis + "dynamicFrictionEffort")),
        coefficient=value("physxJoint:jointFriction"),
    )


_MJ_KINDS = {int(mujoco.mjtJoint.mjJNT_HINGE): T.RevoluteJoint, int(mujoco.mjtJoint.mjJNT_SLIDE): T.PrismaticJoint}
_MJ_SHAPES = {
    int(mujoco.mjtGeom.mjGEOM_BOX): T.CubeShape,
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): T.CylinderShape,
    int(mujoco.mjtGeom.mjGEOM_SPHERE): T.SphereShape,
    int(mujoco.mjtGeom.mjGEOM_MESH): T.MeshShape,
}


def mismatches(usd_path: str, mjcf_path: str, tol: float = 2e-5, velocities: dict | None = None) -> list[str]:
    """Every difference between the USD stage and the MJCF model at the ``initial`` keyframe
    (and the URDF's joint ``velocities``, where given: the MJCF has no velocity limit)."""
    usd = usd_readback(usd_path)
    model = mujoco.MjModel.from_xml_path(mjcf_path)
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    out = []

    def close(what, a, b, atol=tol, rtol=1e-5):
        if not np.allclose(a, b, atol=atol, rtol=rtol):
            out.append(f"{what}: usd {np.round(a, 7).tolist()} != mjcf {np.round(b, 7).tolist()}")

    bodies = {model.body(b).name: b for b in range(1, model.nbody)}
    if set(bodies) != set(usd["links"]):
        return [f"links: usd {sorted(usd['links'])} != mjcf {sorted(bodies)}"]
    if len(usd["articulations"]) != 1:
        out.append(f"{len(usd['articulations'])} articulations, expected 1")
    root = model.body(1).name
    free = model.njnt and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    if bool(free) != usd["links"][root]["free"] or (not free) != (usd["fixed_to_world"] == [root]):
        out.append(f"root {root}: mjcf free={bool(free)}, usd fixed to world={usd['fixed_to_world']}")
    for name, b in bodies.items():
        link = usd["links"][name]
        close(f"{name} position", link["pose"][:3, 3], data.xpos[b])
        close(f"{name} rotation", link["pose"][:3, :3], data.xmat[b].reshape(3, 3))
        close(f"{name} mass", link["mass"], model.body_mass[b], atol=1e-9)
        close(f"{name} centre of mass", link["com"], data.xipos[b])
        rot = data.ximat[b].reshape(3, 3)
        # float32 moments and axes: 1e-5 of the largest moment (a 0.1 % change still fails)
        close(
            f"{name} inertia",
            link["inertia"],
            rot @ np.diag(model.body_inertia[b]) @ rot.T,
            atol=1e-5 * float(model.body_inertia[b].max()),
            rtol=0.0,
        )
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b and model.geom_contype[g]]
        if len(geoms) != len(link["colliders"]):
            out.append(f"{name}: {len(link['colliders'])} usd colliders != {len(geoms)} mjcf collision geoms")
            continue
        for path in link["colliders"]:
            shape = usd["shapes"][path]
            g = model.geom(f"{name}_collision_{path.rsplit('_', 1)[-1]}").id
            kind = _MJ_SHAPES[int(model.geom_type[g])]
            if shape["kind"] != kind:
                out.append(f"{path}: {shape['kind']} != mjcf {kind}")
                continue
            close(f"{path} friction", shape["friction"], [model.geom_friction[g][0]] * 2, atol=1e-6)
            if kind == T.MeshShape:
                if shape["approximation"] != UsdPhysics.Tokens.convexHull:
                    out.append(f"{path}: approximation {shape['approximation']}")
                mesh = model.geom_dataid[g]
                vert = model.mesh_vert[model.mesh_vertadr[mesh] : model.mesh_vertadr[mesh] + model.mesh_vertnum[mesh]]
                rot = np.zeros(9)
                mujoco.mju_quat2Mat(rot, model.geom_quat[g])
                vert = vert @ rot.reshape(3, 3).T + model.geom_pos[g]  # MuJoCo recentres a mesh on its own frame
                close(f"{path} box", [shape["points"].min(0), shape["points"].max(0)], [vert.min(0), vert.max(0)])
            else:
                size = model.geom_size[g][: len(shape["half"])]
                close(f"{path} size", shape["half"], size)
                close(f"{path} centre", shape["pos"], model.geom_pos[g])
                rot = np.zeros(9)
                mujoco.mju_quat2Mat(rot, model.geom_quat[g])
                close(f"{path} orientation", shape["rot"], rot.reshape(3, 3), atol=1e-6)
    moving = [j for j in range(model.njnt) if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE]
    if sorted(model.joint(j).name for j in moving) != sorted(usd["joints"]):
        return out + [f"joints: usd {sorted(usd['joints'])} != mjcf {sorted(model.joint(j).name for j in moving)}"]
    for j in moving:
        name = model.joint(j).name
        joint = usd["joints"][name]
        child = model.jnt_bodyid[j]
        parent = model.body(model.body_parentid[child]).name
        if joint["kind"] != _MJ_KINDS[int(model.jnt_type[j])]:
            out.append(f"{name}: usd {joint['kind']} for mjcf type {model.jnt_type[j]}")
        if (joint["parent"], joint["child"]) != (parent, model.body(child).name):
            out.append(f"{name}: usd {joint['parent']} -> {joint['child']}, mjcf {parent} -> {model.body(child).name}")
        close(f"{name} axis", joint["axis"], data.xaxis[j], atol=1e-6)
        close(f"{name} anchor", joint["anchor"], data.xanchor[j])
        q = data.qpos[model.jnt_qposadr[j]]
        slide = data.xaxis[j] * q if joint["kind"] == T.PrismaticJoint else 0.0
        close(f"{name} anchor on the child", joint["anchor1"], data.xanchor[j] + slide)
        # the two joint frames agree with the authored poses (PhysX would snap the bodies otherwise)
        turn = np.eye(3)
        if joint["kind"] == T.RevoluteJoint:
            a, b = (joint["k"] + 1) % 3, (joint["k"] + 2) % 3  # right-handed about X, Y or Z
            turn[a, a], turn[a, b], turn[b, a], turn[b, b] = math.cos(q), -math.sin(q), math.sin(q), math.cos(q)
        close(f"{name} joint frames", joint["frame0"] @ turn, joint["frame1"], atol=1e-6)
        if model.jnt_limited[j]:
            if joint["limit"] is None:
                out.append(f"{name}: no usd limit, mjcf {model.jnt_range[j].tolist()}")
            else:
                close(f"{name} limit", joint["limit"], model.jnt_range[j], atol=1e-6)
        elif joint["limit"] is not None and np.isfinite(joint["limit"]).any():
            out.append(f"{name}: usd limit {joint['limit']}, mjcf none")
        actuator = next((a for a in range(model.nu) if model.actuator_trnid[a][0] == j), None)
        dof = model.jnt_dofadr[j]
        if joint["drive"] is None:  # PhysX damps only through a drive: a passive joint has one too
            out.append(f"{name}: no usd drive (mjcf damping {model.dof_damping[dof]}, actuator {actuator})")
        else:
            kp = kv = 0.0
            effort = math.inf  # a passive damper has no force bound, as MuJoCo's joint damping has none
            if actuator is not None:
                kp, kv = model.actuator_gainprm[actuator][0], -model.actuator_biasprm[actuator][2]
                effort = model.actuator_forcerange[actuator][1]
            close(f"{name} stiffness", joint["drive"]["kp"], kp, atol=1e-9)
            close(f"{name} damping", joint["drive"]["kd"], kv + model.dof_damping[dof], atol=1e-9)
            close(f"{name} max force", joint["drive"]["effort"], effort, atol=1e-9)
        physx = joint["physx"]
        if not physx["applied"] or not math.isnan(physx["coefficient"]):  # a coefficient, not N*m: unset
            out.append(f"{name}: PhysX joint schemas {physx}")
        close(f"{name} friction", physx["friction"], [model.dof_frictionloss[dof]] * 2, atol=1e-7)
        close(f"{name} armature", physx["armature"], model.dof_armature[dof], atol=1e-9)
        if velocities is not None:
            close(f"{name} velocity", physx["velocity"], velocities[name], atol=1e-6)
    return out


# -- tests --------------------------------------------------------------------
def test_a_hand_made_box_reads_back_as_its_mjcf(tmp_path):
    usd, mjcf = _both(_box(), tmp_path)
    assert validation_errors(Usd.Stage.Open(usd)) == []
    assert mismatches(usd, mjcf, velocities=urdf_velocities(_box(), tmp_path)) == []
    back = usd_readback(usd)
    assert {n: j["kind"] for n, j in back["joints"].items()} == {
        "lid": T.RevoluteJoint,
        "lid_knob": T.RevoluteJoint,
        "tray": T.PrismaticJoint,
    }
    assert back["joints"]["lid_knob"]["limit"] is None  # continuous: no limit at all
    assert back["fixed_to_world"] == ["Box"]  # a box is fixed to the world; only a wheeled asset goes free


LID = "/Box/joints/lid"
TAMPER = {  # what to change -> the words its mismatch must name
    "mass": ("mass", lambda st: _scale(UsdPhysics.MassAPI(st.GetPrimAtPath("/Box/lid")).GetMassAttr())),
    "limit": ("limit", lambda st: _scale(UsdPhysics.RevoluteJoint(st.GetPrimAtPath(LID)).GetUpperLimitAttr())),
    "axis": ("", lambda st: UsdPhysics.RevoluteJoint(st.GetPrimAtPath(LID)).GetAxisAttr().Set("Y")),
    "contact friction": (
        "friction",
        lambda st: _physics_material(st).GetAttribute("physics:dynamicFriction").Set(0.61),
    ),
    "stiffness": (
        "stiffness",
        lambda st: _scale(UsdPhysics.DriveAPI(st.GetPrimAtPath(LID), "angular").GetStiffnessAttr(), add=1e-4),
    ),  # a passive drive's 0 becomes 1e-4
    "damping": ("damping", lambda st: _scale(UsdPhysics.DriveAPI(st.GetPrimAtPath(LID), "angular").GetDampingAttr())),
    "joint friction": (
        "lid friction",
        lambda st: _scale(st.GetPrimAtPath(LID).GetAttribute("physxJointAxis:angular:dynamicFrictionEffort")),
    ),
    "velocity": ("velocity", lambda st: _scale(st.GetPrimAtPath(LID).GetAttribute("physxJoint:maxJointVelocity"))),
    "armature": ("armature", lambda st: st.GetPrimAtPath(LID).GetAttribute("physxJoint:armature").Set(0.001)),
    "friction coefficient": (
        "PhysX joint schemas",
        lambda st: st.GetPrimAtPath(LID).CreateAttribute("physxJoint:jointFriction", Sdf.ValueTypeNames.Float).Set(0.1),
    ),
}


def _scale(attr, by: float = 1.01, add: float = 0.0) -> None:
    attr.Set(attr.Get() * by + add)


def _physics_material(stage):
    knob = next(p for p in stage.Traverse() if p.GetName().startswith("cylinder_"))
    return UsdShade.MaterialBindingAPI(knob).GetDirectBinding("physics").GetMaterial().GetPrim()


@pytest.mark.parametrize("actuators", [True, False], ids=["servo", "passive"])
@pytest.mark.parametrize("what", list(TAMPER))
def test_a_wrong_value_in_the_stage_is_caught(tmp_path, what, actuators):
    """The read-back comparison is strict: one value changed by 1 % (or one axis flipped) fails it."""
    usd, mjcf = _both(_box(), tmp_path, actuators=actuators)
    velocities = urdf_velocities(_box(), tmp_path)
    assert mismatches(usd, mjcf, velocities=velocities) == []
    stage = Usd.Stage.Open(usd)
    words, change = TAMPER[what]
    change(stage)
    stage.GetRootLayer().Save()
    found = mismatches(usd, mjcf, velocities=velocities)
    assert found and all(words in f for f in found), found


@pytest.mark.parametrize("collision", ["mesh", "convex"])
def test_other_collision_modes_match_the_mjcf(tmp_path, collision):
    usd, mjcf = _both(_box(), tmp_path, collision=collision)
    assert validation_errors(Usd.Stage.Open(usd)) == []
    assert mismatches(usd, mjcf) == []


def test_a_scene_in_centimetres_is_written_in_metres(tmp_path):
    metres = usd_readback(export_usd(_box(), tmp_path / "m" / "a.usda"))
    cm = usd_readback(export_usd(_box(), tmp_path / "cm" / "a.usda", units="cm"))
    assert UsdGeom.GetStageMetersPerUnit(cm["stage"]) == 1.0
    for name, link in metres["links"].items():
        assert cm["links"][name]["pose"][:3, 3] == pytest.approx(0.01 * link["pose"][:3, 3], abs=1e-9)
        assert cm["links"][name]["mass"] == pytest.approx(1e-6 * link["mass"], rel=1e-5)
    assert cm["joints"]["tray"]["limit"] == pytest.approx((0.0, 0.002), abs=1e-9)


def test_names_usd_does_not_allow_become_valid_prims(tmp_path):
    odd = Asset("3-Drawer chest")
    odd.attach_part("body", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1)))
    odd.attach_part("1st-drawer", Cube((0.3, 0.02, 0.1), center=(0, -0.16, 0.1)))
    odd.prismatic("1st-drawer", axis="-y", limit=(0, 0.2))
    odd.attach_part("Looks", Cube((0.05, 0.05, 0.05), center=(0, 0, 0.225)))  # the materials scope's name
    odd.revolute("Looks", axis="+z", origin=(0, 0, 0.2))
    usd, mjcf = _both(odd, tmp_path)
    stage = Usd.Stage.Open(usd)
    assert validation_errors(stage) == []
    assert mismatches(usd, mjcf) == []
    names = {p.GetName() for p in stage.GetDefaultPrim().GetChildren()}
    assert stage.GetDefaultPrim().GetName() == "_3_Drawer_chest" and {"Looks", "Looks_1", "_1st_drawer"} <= names


def test_passive_and_free_options_match_the_mjcf(tmp_path):
    usd, mjcf = _both(_box(), tmp_path, actuators=False, base="free")
    assert mismatches(usd, mjcf, velocities=urdf_velocities(_box(), tmp_path)) == []
    back = usd_readback(usd)
    assert back["links"]["Box"]["free"] and back["fixed_to_world"] == []
    model = mujoco.MjModel.from_xml_path(mjcf)
    assert model.nu == 0
    for name, joint in back["joints"].items():  # a passive joint: a zero-stiffness, unbounded damper
        damping = model.dof_damping[model.jnt_dofadr[model.joint(name).id]]
        assert damping > 0 and joint["drive"] == {"kp": 0.0, "kd": pytest.approx(damping, rel=1e-6), "effort": math.inf}


def test_the_stage_says_z_up_metres_kilograms_and_has_a_default_prim_and_scene(tmp_path):
    stage = Usd.Stage.Open(export_usd(_box(), tmp_path / "box.usd"))  # binary crate
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0 and UsdPhysics.GetStageKilogramsPerUnit(stage) == 1.0
    assert stage.GetDefaultPrim().GetPath() == "/Box"
    scene = UsdPhysics.Scene(stage.GetPrimAtPath("/PhysicsScene"))
    assert scene and scene.GetGravityDirectionAttr().Get() == Gf.Vec3f(0, 0, -1)
    assert (tmp_path / "box.joint_states.json").exists()


def test_looks_are_preview_surfaces_with_the_part_presets(tmp_path):
    stage = Usd.Stage.Open(export_usd(_box(), tmp_path / "box.usda"))
    knob = stage.GetPrimAtPath("/Box/lid_knob/visuals/lid_knob")
    material = UsdShade.MaterialBindingAPI(knob).ComputeBoundMaterial()[0]
    shader = UsdShade.Shader(material.GetSurfaceOutput().GetConnectedSource()[0].GetPrim())
    assert shader.GetIdAttr().Get() == "UsdPreviewSurface"
    assert shader.GetInput("metallic").Get() == 1.0 and shader.GetInput("roughness").Get() == pytest.approx(0.35)
    tray = UsdShade.MaterialBindingAPI(stage.GetPrimAtPath("/Box/tray/visuals/tray")).ComputeBoundMaterial()[0]
    colour = UsdShade.Shader(tray.GetSurfaceOutput().GetConnectedSource()[0].GetPrim()).GetInput("diffuseColor").Get()
    assert tuple(colour) == pytest.approx((0.8, 0.1, 0.1))
    assert UsdGeom.Imageable(stage.GetPrimAtPath("/Box/tray/collisions/box_0")).GetPurposeAttr().Get() == "guide"


def test_visual_normals_are_sharp_on_a_box_and_smooth_on_a_sphere(tmp_path):
    from adsl import Sphere

    thing = Asset("Thing")
    thing.attach_part("block", Cube((0.2, 0.2, 0.2), center=(0, 0, 0.1)))
    thing.attach_part("ball", Sphere(0.1, center=(0, 0, 0.3)))
    stage = Usd.Stage.Open(export_usd(thing, tmp_path / "t.usda"))

    def corners(name):
        mesh = UsdGeom.Mesh(stage.GetPrimAtPath(f"/Thing/Thing/visuals/{name}"))
        normals = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("normals")
        assert normals.GetInterpolation() == UsdGeom.Tokens.faceVarying
        points = np.array(mesh.GetPointsAttr().Get())
        faces = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
        return points, faces, np.array(normals.ComputeFlattened()).reshape(-1, 3, 3)

    points, faces, normals = corners("block")
    tri = points[faces]
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    face /= np.linalg.norm(face, axis=1, keepdims=True)
    assert np.abs(normals - face[:, None, :]).max() < 1e-6  # every corner of a box face points out of it
    points, faces, normals = corners("ball")
    radial = points[faces] - np.array([0, 0, 0.3])
    radial /= np.linalg.norm(radial, axis=2, keepdims=True)
    assert np.einsum("ijk,ijk->ij", normals, radial).min() > 0.98  # a sphere shades as one smooth surface


def test_glass_is_see_through():
    from adsl.export.urdf import build_model
    from adsl.export.usd import usd_stage

    glass = Asset("Pane")
    glass.attach_part("pane", Cube((0.5, 0.01, 0.5), material="glass"))
    scene = evaluate(glass)
    stage = usd_stage(build_model(scene), {p.path: p.material for p in scene.parts})
    material = UsdShade.MaterialBindingAPI(stage.GetPrimAtPath("/Pane/Pane/visuals/pane")).ComputeBoundMaterial()[0]
    shader = UsdShade.Shader(material.GetSurfaceOutput().GetConnectedSource()[0].GetPrim())
    assert shader.GetInput("opacity").Get() == pytest.approx(0.3)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, -1, 0), (0, 0, -1), (0.3, -0.2, 0.9), (-1, 1e-9, 0)])
def test_the_joint_frame_turns_a_principal_axis_onto_the_joint_axis(axis):
    token, rot = axis_frame(np.array(axis, dtype=float))
    unit = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    assert rot[:, "XYZ".index(token)] == pytest.approx(unit, abs=1e-8)  # 1e-9 off -x: a half turn
    assert rot.T @ rot == pytest.approx(np.eye(3), abs=1e-12) and np.linalg.det(rot) == pytest.approx(1.0)


def test_principal_inertia_rebuilds_the_tensor():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(3, 3))
    tensor = a @ a.T
    moments, rot = principal_inertia(tensor)
    assert rot @ np.diag(moments) @ rot.T == pytest.approx(tensor, abs=1e-12)
    assert np.linalg.det(rot) == pytest.approx(1.0)


def test_bad_input_gets_a_clear_error(tmp_path):
    from adsl.errors import ExportError

    with pytest.raises(ExportError, match=r"base must be one of 'auto', 'fixed', 'free', got 'floating'"):
        export_usd(_box(), tmp_path / "a.usda", base="floating")
    with pytest.raises(ExportError, match=r"has no geometry"):
        export_usd(Asset("Nothing"), tmp_path / "b.usda")
    with pytest.raises(ExportError, match=r"suffix '.xml'.*\.usda, \.usd, \.usdc"):
        export_usd(_box(), tmp_path / "c.xml")
    with pytest.raises(ExportError, match=r"collision must be one of"):
        export_usd(_box(), tmp_path / "d.usda", collision="hull")
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_usd_core_loads_only_with_the_usd_export():
    code = (
        "import sys, adsl, adsl.export; from adsl.export import export_mjcf, export_urdf\nprint('pxr' in sys.modules)"
    )
    run = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": ROOT},
    )
    assert run.stdout.strip() == "False", run.stdout + run.stderr


def test_without_usd_core_the_error_says_what_to_install(tmp_path):
    code = (
        "import sys; sys.modules['pxr'] = None\n"  # as if usd-core were not installed
        "from adsl import Asset, Cube; from adsl.export import export_usd\n"
        "a = Asset('A'); a.attach_part('c', Cube(1))\n"
        f"export_usd(a, {str(tmp_path / 'a.usda')!r})"
    )
    run = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": ROOT},
    )
    assert run.returncode != 0 and "pip install adsl-mcp[usd]" in run.stderr, run.stderr


@pytest.mark.slow
@pytest.mark.parametrize("name", EXAMPLES)
def test_every_example_validates_and_reads_back_as_its_mjcf(tmp_path, name):
    scene = _example(name)
    usd, mjcf = _both(scene, tmp_path)
    assert validation_errors(Usd.Stage.Open(usd)) == []
    checker = shutil.which("usdchecker")
    if checker:  # not shipped with usd-core's wheel; run it where a full USD build provides it
        run = subprocess.run([checker, usd], capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stdout + run.stderr
    assert mismatches(usd, mjcf, velocities=urdf_velocities(scene, tmp_path)) == []


@pytest.mark.slow
@pytest.mark.parametrize("name", ["cabinet", "desk", "propeller_plane"])
def test_passive_examples_damp_their_joints_as_the_mjcf(tmp_path, name):
    """Without servos each moving joint still has its drive: stiffness 0, the MJCF's joint damping."""
    scene = _example(name)
    usd, mjcf = _both(scene, tmp_path, actuators=False)
    assert validation_errors(Usd.Stage.Open(usd)) == []
    assert mismatches(usd, mjcf, velocities=urdf_velocities(scene, tmp_path)) == []
    drives = [j["drive"] for j in usd_readback(usd)["joints"].values()]
    assert drives and all(d["kp"] == 0.0 and d["kd"] > 0 and d["effort"] == math.inf for d in drives)


# -- through the MCP server ------------------------------------------------
PROGRAM = "from adsl import *\n" + BOX + "scene = box\n"


@pytest.mark.slow
async def test_export_asset_usd_returns_a_stage_that_opens(server, app, tmp_path):
    import base64

    from mcp import Client

    ex = app.run(PROGRAM)
    assert ex.ok, ex.error
    async with Client(server) as c:
        r = await c.call_tool("export_asset", {"asset_id": ex.record.asset_id, "format": "usd"})
        text = "\n".join(part.text for part in r.content if part.type == "text")
        assert not r.is_error, text
        files = r.structured_content["files"]
        assert [f["name"] for f in files] == ["robot.usdc", "robot.joint_states.json"], files
        assert files[0]["mime_type"] == "application/octet-stream"  # the binary crate (IANA has only usda)
        assert r.structured_content["mass_kg"] > 0 and "total mass" in text
        body = base64.b64decode((await c.read_resource(files[0]["uri"])).contents[0].blob)
        again = await c.call_tool("export_asset", {"asset_id": ex.record.asset_id, "format": "usd"})
        assert again.structured_content["files"] == files  # written once, then reused from the store
        bad = await c.call_tool("export_asset", {"asset_id": ex.record.asset_id, "format": "usdz"})
        assert bad.is_error and "'usd'" in bad.content[0].text
    assert body[:8] == b"PXR-USDC"
    (tmp_path / "robot.usdc").write_bytes(body)
    stage = Usd.Stage.Open(str(tmp_path / "robot.usdc"))
    assert validation_errors(stage) == []
    joints = {p.GetName(): p.GetTypeName() for p in stage.Traverse() if p.IsA(UsdPhysics.Joint)}
    assert joints == {
        "world_fixed": "PhysicsFixedJoint",
        "lid": "PhysicsRevoluteJoint",
        "lid_knob": "PhysicsRevoluteJoint",
        "tray": "PhysicsPrismaticJoint",
    }
    mjcf = export_mjcf(_box(), tmp_path / "mjcf" / "robot.xml")  # the served stage against the MJCF
    assert mismatches(str(tmp_path / "robot.usdc"), mjcf, velocities=urdf_velocities(_box(), tmp_path)) == []


@pytest.mark.slow
async def test_export_asset_usd_of_a_scene_without_solids_says_why(server, app):
    from mcp import Client

    ex = app.run("from adsl import *\nscene = Asset('Empty')\n")
    assert ex.ok, ex.error  # an empty asset runs; only its export is refused
    async with Client(server) as c:
        r = await c.call_tool("export_asset", {"asset_id": ex.record.asset_id, "format": "usd"})
    assert r.is_error and "export usd: export_usd: asset 'Empty' has no geometry; attach at least one part" in (
        r.content[0].text
    ), r.content[0].text


def test_only_the_usd_exporter_imports_pxr():
    import re
    from pathlib import Path

    importers = [
        str(p.relative_to(ROOT))
        for package in ("adsl", "adsl_mcp")
        for p in sorted(Path(ROOT, package).rglob("*.py"))
        if re.search(r"^\s*(from pxr\b|import pxr\b)", p.read_text(encoding="utf-8"), re.M)
    ]
    assert importers == ["adsl/export/usd.py"], importers
