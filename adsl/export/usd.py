"""USD export for Isaac Sim and Omniverse: the MJCF's model as a UsdPhysics stage.

The bundle written for ``robot.usdc`` (``.usdc``/``.usd``: binary crate; ``.usda``: text)::

    robot.usdc                  the stage: every mesh inline, nothing else to resolve
    robot.joint_states.json     the sidecar the URDF and MJCF have (names, initial values, counts)

The MCP tool and ``adsl run --export usd`` write the crate: 3 to 6 times smaller
than the text for every example (bookshelf 1.3 MB against 6.0 MB) and no slower.

It is built from the same :func:`~adsl.export.urdf.build_model` as the URDF
and MJCF: the same links, joint frames, masses, inertias, collision pieces,
friction and joint dynamics, so a simulator reading any of the three files
gets one object. The stage::

    /<asset>                    Xform, the default prim (a reference to the file brings the asset)
        Looks/                  UsdPreviewSurface materials, one per colour and preset; physics materials
        <link>                  Xform at its initial pose; RigidBodyAPI, MassAPI
            visuals/<part>      Mesh per part, indexed normals smooth across curves and sharp at creases,
                                bound to its look
            collisions/<k>      Cube / Cylinder / Sphere, or a Mesh with MeshCollisionAPI convexHull;
                                purpose "guide" (not rendered), bound to a physics material
        joints/<joint>          RevoluteJoint / PrismaticJoint / FixedJoint (+ DriveAPI)
    /PhysicsScene               gravity -z 9.81 m/s^2 (outside the default prim: a reference leaves it)

Z up, metres and kilograms (``metersPerUnit`` and ``kilogramsPerUnit`` 1).

* **Root.** ``base`` is the MJCF's choice (:func:`~adsl.export.mjcf.root_is_free`):
  ``"fixed"`` adds a ``FixedJoint`` from the world to the root link and puts
  ``ArticulationRootAPI`` on the asset prim (an ancestor of that joint, as
  the schema asks for a fixed articulation); ``"free"`` puts it on the root
  link's body.
* **Pose.** Links are authored at the program's ``initial`` joint values (the
  MJCF's ``initial`` keyframe), and each drive targets that value, so the
  stage opens and holds as designed.
* **Joints.** USD joints turn about or slide along an axis of their own
  frame (X, Y or Z), so each joint frame is the URDF origin rotated to bring
  the nearest principal axis onto the joint axis, in both bodies' frames
  (``localRot0``/``localRot1``). Revolute limits are in degrees, as USD asks;
  a continuous joint has none. ``collisionEnabled`` is false, which drops
  contacts between a body and its parent as the MJCF's ``<exclude>`` does.
* **Damping and drives.** PhysX damps an articulation joint only through
  its drive, so every moving joint has a ``force`` DriveAPI whose damping
  is the MJCF's total: ``actuators=False`` writes stiffness 0 and damping
  = the joint's damping (a viscous damper, no force bound);
  ``actuators=True`` writes the MJCF servo's ``kp`` as stiffness, its
  ``kv`` + the joint damping as damping, ``maxForce`` the effort and the
  initial value as target. Angular gains are per degree, as USD asks
  (``kp * pi / 180``).
* **PhysX joint attributes** (omni.physx's ``PhysxSchema``; usd-core has no
  such plugin, so they are authored by name, and UsdPhysics and USD's
  validators pass over them): ``PhysxJointAPI`` with
  ``physxJoint:maxJointVelocity`` (the joint's ``velocity``, deg/s or m/s)
  and ``physxJoint:armature`` (0, as in the MJCF; kg*m^2 or kg);
  ``PhysxJointAxisAPI:angular`` / ``:linear`` with ``staticFrictionEffort``
  = ``dynamicFrictionEffort`` = the MJCF's ``frictionloss`` (N*m or N,
  PhysX 5.6's Coulomb joint friction). ``physxJoint:jointFriction`` is not
  written: it is a unitless coefficient on the force the joint carries, not
  a friction torque. ``customData`` keeps ``adsl:initial``, ``adsl:name``.
* **Collision.** The MJCF's pieces: exact boxes, cylinders and spheres as
  ``Cube`` / ``Cylinder`` / ``Sphere`` prims, convex pieces as meshes with
  the ``convexHull`` approximation (``collision="mesh"``'s one link mesh too:
  a simulator collides a moving body with its hull, as MuJoCo does). Each
  carries its part's sliding friction (static = dynamic) through a physics
  material; parts without a material get MuJoCo's default, 1.0.

``pxr`` (usd-core) is imported here only, on first use: ``pip install
adsl-mcp[usd]``.
"""

from __future__ import annotations

import math
import os
import re
from types import SimpleNamespace

import numpy as np

from adsl.errors import ExportError
from adsl.export._frames import quaternion_xyzw
from adsl.export._io import output_path, write_bundle
from adsl.export._prepare import scene_for_export
from adsl.export.dynamics import joint_dynamics, posed_frames
from adsl.export.mjcf import DEFAULT_FRICTION, _check_base, root_is_free
from adsl.export.urdf import UrdfModel, model_for, sidecar_json
from adsl.materials import MATERIALS
from adsl.scene import DEFAULT_DENSITY
from adsl.shading import split_by_normals

__all__ = ["USD_SUFFIXES", "export_usd", "usd_stage"]

USD_SUFFIXES = (".usda", ".usd", ".usdc")
GRAVITY = 9.81
DEFAULT_ROUGHNESS = 0.6  # the GLB's, for a part without a material preset
_AXES = "XYZ"


def _pxr():
    """The pxr modules (``px.Gf``, ``px.Usd``, ...), or an error that says how to get them.

    The first call imports usd-core: do it while no other thread imports an extension
    module (its initialisers take the GIL inside dlopen, and both threads would wait
    forever); the post-processing worker waits for its GL warm-up first."""
    try:
        from pxr import Gf, Sdf, Usd, UsdGeom, UsdPhysics, UsdShade, Vt
    except ImportError as exc:
        raise ExportError(
            "export_usd: USD export needs usd-core (the pxr module), which is not installed; pip install adsl-mcp[usd]"
        ) from exc
    return SimpleNamespace(Gf=Gf, Sdf=Sdf, Usd=Usd, UsdGeom=UsdGeom, UsdPhysics=UsdPhysics, UsdShade=UsdShade, Vt=Vt)


def export_usd(
    obj,
    path,
    *,
    density: float = DEFAULT_DENSITY,
    units: str | None = None,
    collision: str = "auto",
    actuators: bool = True,
    base: str = "auto",
) -> str:
    """Write ``obj`` (Asset or Scene) as a USD stage at ``path`` (``.usda`` text,
    ``.usd``/``.usdc`` binary) with its joint-states sidecar beside it.

    The arguments mean what they do for :func:`~adsl.export.mjcf.export_mjcf`.
    Returns the stage's path.
    """
    path = output_path(path, USD_SUFFIXES, "export_usd")
    _check_base(base, "export_usd")
    _pxr()
    scene = scene_for_export(obj, "export_usd")
    model = model_for(scene, "export_usd", density, units, True, collision)
    looks = {p.path: p.material for p in scene.parts}
    stage = usd_stage(model, looks, actuators=actuators, base=base)
    name = os.path.basename(path)
    stem, suffix = os.path.splitext(name)
    fmt = "usda" if suffix.lower() == ".usda" else "usdc"
    data = _layer_bytes(stage, fmt)
    write_bundle(path, {stem + ".joint_states.json": sidecar_json(model), name: data})
    return path


def _layer_bytes(stage, fmt: str) -> bytes:
    """The stage's root layer as ``usda`` text or ``usdc`` (crate) bytes."""
    if fmt == "usda":
        return stage.GetRootLayer().ExportToString().encode("utf-8")
    import tempfile

    with tempfile.TemporaryDirectory(prefix="adsl-usd-") as tmp:
        out = os.path.join(tmp, "stage.usdc")
        if not stage.GetRootLayer().Export(out):
            raise ExportError("export_usd: usd-core could not write the binary stage")
        with open(out, "rb") as fh:
            return fh.read()


def usd_stage(
    model: UrdfModel, looks: dict[str, str | None] | None = None, *, actuators: bool = True, base: str = "auto"
):
    """An in-memory ``px.Usd.Stage`` of ``model``; ``looks`` maps a part path to its material preset."""
    px = _pxr()
    looks = looks or {}
    stage = px.Usd.Stage.CreateInMemory()
    px.UsdGeom.SetStageUpAxis(stage, px.UsdGeom.Tokens.z)
    px.UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    px.UsdPhysics.SetStageKilogramsPerUnit(stage, 1.0)
    root_path = px.Sdf.Path("/" + _Names().take(model.name, "asset"))
    names = _Names(reserved=("Looks", "joints"))  # the asset prim's children
    asset = px.UsdGeom.Xform.Define(stage, root_path)
    stage.SetDefaultPrim(asset.GetPrim())
    asset.GetPrim().SetCustomDataByKey("adsl:sidecar", sidecar_json(model).decode("utf-8"))
    scene = px.UsdPhysics.Scene.Define(stage, "/PhysicsScene")
    scene.CreateGravityDirectionAttr(px.Gf.Vec3f(0.0, 0.0, -1.0))
    scene.CreateGravityMagnitudeAttr(GRAVITY)

    writer = _Writer(stage, root_path, looks)
    free_base = root_is_free(model, base)
    moving = [j for j in model.joints if j.joint_type != "fixed"]
    frames = posed_frames(model, {j.name: j.initial for j in moving})
    link_paths = {}
    for link in model.links:
        link_paths[link.name] = writer.link(link, frames[link.name], names.take(link.name, "link"))
    root_link = stage.GetPrimAtPath(link_paths[model.links[0].name])
    joints = px.UsdGeom.Scope.Define(stage, root_path.AppendChild("joints")).GetPath()
    joint_names = _Names()
    if free_base:
        px.UsdPhysics.ArticulationRootAPI.Apply(root_link)
    else:
        px.UsdPhysics.ArticulationRootAPI.Apply(asset.GetPrim())
        fixed = px.UsdPhysics.FixedJoint.Define(stage, joints.AppendChild(joint_names.take("world_fixed", "world")))
        fixed.CreateBody1Rel().SetTargets([root_link.GetPath()])
        fixed.CreateLocalPos0Attr(px.Gf.Vec3f(0.0, 0.0, 0.0))
        fixed.CreateLocalRot0Attr(px.Gf.Quatf(1.0))
        fixed.CreateLocalPos1Attr(px.Gf.Vec3f(0.0, 0.0, 0.0))
        fixed.CreateLocalRot1Attr(px.Gf.Quatf(1.0))
    dynamics = joint_dynamics(model)
    for j in model.joints:
        path = joints.AppendChild(joint_names.take(j.name, "joint"))
        token, align = axis_frame(j.axis)
        if j.joint_type == "prismatic":
            joint = px.UsdPhysics.PrismaticJoint.Define(stage, path)
        elif j.joint_type == "fixed":
            joint = px.UsdPhysics.FixedJoint.Define(stage, path)
        else:
            joint = px.UsdPhysics.RevoluteJoint.Define(stage, path)
        joint.CreateBody0Rel().SetTargets([link_paths[j.parent]])
        joint.CreateBody1Rel().SetTargets([link_paths[j.child]])
        joint.CreateLocalPos0Attr(px.Gf.Vec3f(*map(float, j.origin[:3, 3])))
        joint.CreateLocalRot0Attr(_quatf(px.Gf, j.origin[:3, :3] @ align))
        joint.CreateLocalPos1Attr(px.Gf.Vec3f(0.0, 0.0, 0.0))
        joint.CreateLocalRot1Attr(_quatf(px.Gf, align))
        joint.CreateCollisionEnabledAttr(False)
        prim = joint.GetPrim()
        prim.SetCustomDataByKey("adsl:name", j.name)
        prim.SetCustomDataByKey("adsl:dsl_name", j.dsl_name)
        if j.joint_type == "fixed":
            continue
        joint.CreateAxisAttr(token)
        angular = j.joint_type != "prismatic"
        to_usd = math.degrees(1.0) if angular else 1.0  # USD angles are degrees: a value per radian * 180/pi
        if j.limit is not None:
            joint.CreateLowerLimitAttr(float(j.limit[0] * to_usd))
            joint.CreateUpperLimitAttr(float(j.limit[1] * to_usd))
        dyn = dynamics[j.name]
        prim.SetCustomDataByKey("adsl:initial", float(j.initial))
        # PhysX damps an articulation joint only through a drive: a passive joint gets a
        # zero-stiffness drive (a viscous damper), a servo adds its kv to the same damping
        drive = px.UsdPhysics.DriveAPI.Apply(prim, "angular" if angular else "linear")
        drive.CreateTypeAttr("force")
        drive.CreateDampingAttr(float((dyn.damping + (dyn.kv if actuators else 0.0)) / to_usd))
        drive.CreateTargetVelocityAttr(0.0)
        if actuators:
            drive.CreateStiffnessAttr(float(dyn.kp / to_usd))
            drive.CreateMaxForceAttr(float(j.effort))
            drive.CreateTargetPositionAttr(float(j.initial * to_usd))
        else:
            drive.CreateStiffnessAttr(0.0)  # no maxForce: a damper, unbounded as the MJCF's joint damping is
        _physx_joint(px, prim, angular, dyn.friction, j.velocity * to_usd)
    return stage


# PhysX's own joint attributes (omni.physx's PhysxSchema; usd-core has no such plugin, so they
# are authored by name: a PhysX reader resolves them, UsdPhysics and the validators ignore them)
PHYSX_JOINT_API = "PhysxJointAPI"
PHYSX_AXIS_API = "PhysxJointAxisAPI"
ARMATURE = 0.0  # the MJCF adds none (see adsl.export.dynamics)


def _physx_joint(px, prim, angular: bool, friction: float, max_velocity: float) -> None:
    """Velocity limit, armature and dry friction of one moving joint, in PhysX's terms.

    ``physxJoint:maxJointVelocity`` is deg/s (m/s sliding); ``physxJoint:armature`` is
    kg*m^2 (kg sliding), the MJCF's ``armature``. PhysX's ``physxJoint:jointFriction`` is a
    unitless coefficient on the force the joint transmits, not the MJCF's constant
    ``frictionloss``; that one is PhysX 5.6's per-axis Coulomb effort
    (``physxJointAxis:<axis>:staticFrictionEffort`` / ``dynamicFrictionEffort``, N*m or N),
    so ``jointFriction`` stays unauthored (0)."""
    float_t = px.Sdf.ValueTypeNames.Float
    instance = "angular" if angular else "linear"
    prim.AddAppliedSchema(PHYSX_JOINT_API)
    prim.AddAppliedSchema(f"{PHYSX_AXIS_API}:{instance}")
    prim.CreateAttribute("physxJoint:maxJointVelocity", float_t, custom=False).Set(float(max_velocity))
    prim.CreateAttribute("physxJoint:armature", float_t, custom=False).Set(ARMATURE)
    for effort in ("staticFrictionEffort", "dynamicFrictionEffort"):
        prim.CreateAttribute(f"physxJointAxis:{instance}:{effort}", float_t, custom=False).Set(float(friction))


def axis_frame(axis: np.ndarray) -> tuple[str, np.ndarray]:
    """``(token, R)``: the principal axis nearest the unit ``axis`` and the
    smallest rotation taking it onto ``axis`` (a USD joint moves along X, Y or Z
    of its own frame, so the frame is rotated by ``R`` instead)."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    k = int(np.argmax(np.abs(a)))
    e = np.eye(3)[k]
    c = float(e @ a)
    if c < -1.0 + 1e-12:  # opposite: half a turn about another principal axis
        p = np.eye(3)[(k + 1) % 3]
        return _AXES[k], 2.0 * np.outer(p, p) - np.eye(3)
    v = np.cross(e, a)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return _AXES[k], np.eye(3) + vx + vx @ vx / (1.0 + c)


def _quatf(Gf, rot: np.ndarray):
    x, y, z, w = quaternion_xyzw(rot)
    return Gf.Quatf(w, Gf.Vec3f(x, y, z))


def _quatd(Gf, rot: np.ndarray):
    x, y, z, w = quaternion_xyzw(rot)
    return Gf.Quatd(w, Gf.Vec3d(x, y, z))


class _Names:
    """Valid, unique USD prim names (letters, digits, ``_``; no leading digit)."""

    def __init__(self, reserved: tuple[str, ...] = ()):
        self.used: set[str] = set(reserved)

    def take(self, raw: str, fallback: str) -> str:
        base = re.sub(r"[^A-Za-z0-9_]", "_", raw) or fallback
        if base[0].isdigit():  # "1st_drawer" -> "_1st_drawer", keeping the digit
            base = "_" + base
        name, i = base, 1
        while name in self.used:
            name, i = f"{base}_{i}", i + 1
        self.used.add(name)
        return name


class _Writer:
    """Links, their meshes and the shared materials of one stage."""

    def __init__(self, stage, root_path, looks: dict[str, str | None]):
        self.px = px = _pxr()
        self.stage, self.looks = stage, looks
        self.looks_path = px.UsdGeom.Scope.Define(stage, root_path.AppendChild("Looks")).GetPath()
        self.materials: dict[tuple, object] = {}
        self.root_path = root_path

    def link(self, link, frame: np.ndarray, name: str):
        px = self.px
        xform = px.UsdGeom.Xform.Define(self.stage, self.root_path.AppendChild(name))
        xform.AddTranslateOp(px.UsdGeom.XformOp.PrecisionDouble).Set(px.Gf.Vec3d(*map(float, frame[:3, 3])))
        xform.AddOrientOp(px.UsdGeom.XformOp.PrecisionDouble).Set(_quatd(px.Gf, frame[:3, :3]))
        prim = xform.GetPrim()
        prim.SetCustomDataByKey("adsl:link", link.name)
        px.UsdPhysics.RigidBodyAPI.Apply(prim)
        mass = px.UsdPhysics.MassAPI.Apply(prim)
        mass.CreateMassAttr(float(link.mass))
        mass.CreateCenterOfMassAttr(px.Gf.Vec3f(*map(float, link.center)))
        moments, axes = principal_inertia(link.inertia)
        mass.CreateDiagonalInertiaAttr(px.Gf.Vec3f(*map(float, moments)))
        mass.CreatePrincipalAxesAttr(_quatf(px.Gf, axes))
        if link.pieces:
            names = _Names()
            visuals = px.UsdGeom.Scope.Define(self.stage, xform.GetPath().AppendChild("visuals")).GetPath()
            for piece in link.pieces:
                mesh = self._mesh(visuals.AppendChild(names.take(piece.name, "part")), piece.vertices, piece.faces)
                mesh.GetPrim().SetCustomDataByKey("adsl:part", piece.name)
                # one normal per (vertex, smoothing group), indexed per corner: smooth curves, sharp
                # creases, and each distinct normal stored once
                _, corners, normals = split_by_normals(piece.vertices, piece.faces)
                primvar = px.UsdGeom.PrimvarsAPI(mesh).CreatePrimvar(
                    "normals", px.Sdf.ValueTypeNames.Normal3fArray, px.UsdGeom.Tokens.faceVarying
                )
                primvar.Set(px.Vt.Vec3fArray.FromNumpy(normals.astype(np.float32)))
                primvar.SetIndices(px.Vt.IntArray.FromNumpy(corners.astype(np.int32).ravel()))
                mesh.CreateDisplayColorAttr([px.Gf.Vec3f(*map(float, piece.color))])
                if piece.alpha < 1.0:
                    mesh.CreateDisplayOpacityAttr([float(piece.alpha)])
                self._bind(mesh.GetPrim(), self._look(piece.color, piece.alpha, self.looks.get(piece.name)))
        if link.geoms:
            collisions = px.UsdGeom.Scope.Define(self.stage, xform.GetPath().AppendChild("collisions")).GetPath()
            for i, geom in enumerate(link.geoms):
                self._collider(collisions.AppendChild(f"{geom.kind}_{i}"), geom)
        return xform.GetPath()

    def _mesh(self, path, vertices: np.ndarray, faces: np.ndarray):
        px = self.px
        mesh = px.UsdGeom.Mesh.Define(self.stage, path)
        points = np.asarray(vertices, dtype=np.float32)
        mesh.CreatePointsAttr(px.Vt.Vec3fArray.FromNumpy(points))
        mesh.CreateFaceVertexCountsAttr(px.Vt.IntArray.FromNumpy(np.full(len(faces), 3, dtype=np.int32)))
        mesh.CreateFaceVertexIndicesAttr(px.Vt.IntArray.FromNumpy(np.asarray(faces, dtype=np.int32).ravel()))
        mesh.CreateSubdivisionSchemeAttr(px.UsdGeom.Tokens.none)
        mesh.CreateExtentAttr(px.Vt.Vec3fArray.FromNumpy(np.stack([points.min(axis=0), points.max(axis=0)])))
        return mesh

    def _collider(self, path, geom) -> None:
        px = self.px
        if geom.kind in ("convex", "mesh"):
            shape = self._mesh(path, geom.vertices, geom.faces)
            px.UsdPhysics.MeshCollisionAPI.Apply(shape.GetPrim()).CreateApproximationAttr(
                px.UsdPhysics.Tokens.convexHull
            )
        else:
            if geom.kind == "box":
                shape = px.UsdGeom.Cube.Define(self.stage, path)
                shape.CreateSizeAttr(1.0)
                extent = 0.5
            elif geom.kind == "cylinder":
                shape = px.UsdGeom.Cylinder.Define(self.stage, path)
                shape.CreateRadiusAttr(float(geom.size[0]))
                shape.CreateHeightAttr(float(geom.size[1]))
                shape.CreateAxisAttr(px.UsdGeom.Tokens.z)
                extent = (float(geom.size[0]), float(geom.size[0]), 0.5 * float(geom.size[1]))
            else:
                shape = px.UsdGeom.Sphere.Define(self.stage, path)
                shape.CreateRadiusAttr(float(geom.size[0]))
                extent = float(geom.size[0])
            e = np.broadcast_to(np.asarray(extent, dtype=np.float32), 3)
            shape.CreateExtentAttr(px.Vt.Vec3fArray.FromNumpy(np.stack([-e, e])))
            shape.AddTranslateOp(px.UsdGeom.XformOp.PrecisionDouble).Set(px.Gf.Vec3d(*map(float, geom.pose[:3, 3])))
            shape.AddOrientOp(px.UsdGeom.XformOp.PrecisionDouble).Set(_quatd(px.Gf, geom.pose[:3, :3]))
            if geom.kind == "box":  # a unit cube scaled to the box's full extents
                shape.AddScaleOp(px.UsdGeom.XformOp.PrecisionDouble).Set(px.Gf.Vec3d(*map(float, geom.size)))
        prim = shape.GetPrim()
        px.UsdGeom.Imageable(prim).CreatePurposeAttr(px.UsdGeom.Tokens.guide)  # collision shapes are not drawn
        px.UsdPhysics.CollisionAPI.Apply(prim)
        prim.SetCustomDataByKey("adsl:part", geom.part)
        friction = DEFAULT_FRICTION[0] if geom.friction is None else geom.friction
        self._bind(prim, self._physics_material(float(friction)), physics=True)

    def _bind(self, prim, material, physics: bool = False) -> None:
        px = self.px
        binding = px.UsdShade.MaterialBindingAPI.Apply(prim)
        if physics:
            binding.Bind(material, px.UsdShade.Tokens.weakerThanDescendants, "physics")
        else:
            binding.Bind(material)

    def _look(self, color, alpha: float, preset: str | None):
        """The UsdPreviewSurface of one colour and preset, made once."""
        key = ("look", tuple(map(float, color)), float(alpha), preset)
        if key in self.materials:
            return self.materials[key]
        px = self.px
        from adsl.export._prepare import material_name

        name = material_name(color, alpha) + (f"_{preset}" if preset else "")
        material = px.UsdShade.Material.Define(self.stage, self.looks_path.AppendChild(name))
        shader = px.UsdShade.Shader.Define(self.stage, material.GetPath().AppendChild("PreviewSurface"))
        shader.CreateIdAttr("UsdPreviewSurface")
        look = MATERIALS[preset] if preset is not None else None
        shader.CreateInput("diffuseColor", px.Sdf.ValueTypeNames.Color3f).Set(px.Gf.Vec3f(*map(float, color)))
        shader.CreateInput("metallic", px.Sdf.ValueTypeNames.Float).Set(float(look.metalness if look else 0.0))
        shader.CreateInput("roughness", px.Sdf.ValueTypeNames.Float).Set(
            float(look.roughness if look else DEFAULT_ROUGHNESS)
        )
        shader.CreateInput("opacity", px.Sdf.ValueTypeNames.Float).Set(float(alpha))
        if look is not None and any(look.emissive):
            shader.CreateInput("emissiveColor", px.Sdf.ValueTypeNames.Color3f).Set(px.Gf.Vec3f(*look.emissive))
        material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
        self.materials[key] = material
        return material

    def _physics_material(self, friction: float):
        """A physics material of one sliding friction (static = dynamic), made once."""
        key = ("physics", friction)
        if key in self.materials:
            return self.materials[key]
        px = self.px
        name = "physics_friction_" + f"{friction:.4g}".replace(".", "_").replace("-", "m")
        material = px.UsdShade.Material.Define(self.stage, self.looks_path.AppendChild(name))
        api = px.UsdPhysics.MaterialAPI.Apply(material.GetPrim())
        api.CreateStaticFrictionAttr(friction)
        api.CreateDynamicFrictionAttr(friction)
        api.CreateRestitutionAttr(0.0)
        self.materials[key] = material
        return material


def principal_inertia(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(moments, R)`` with ``inertia = R @ diag(moments) @ R.T`` and ``R`` a rotation
    (its columns are the principal axes in the link frame)."""
    moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    return np.maximum(moments, 0.0), axes
