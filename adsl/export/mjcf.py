"""MJCF export: the URDF model as a MuJoCo scene description.

The bundle written for ``robot.xml``::

    robot.xml                       the MJCF model
    meshes/robot/<link>.obj         visual mesh per link (group 2, no contacts)
    meshes/robot/<link>_hull_<i>.stl  convex collision pieces

It is built from the same :func:`~adsl.export.urdf.build_model` as the URDF:
the same bodies, joint frames, masses, inertias and collision geoms, so both
files place every link alike at the same joint values. Joints get limits and
a small armature; each moving joint's damping is critical for a position
servo of natural frequency :data:`SERVO_HZ` on what it carries, and with
``actuators=True`` that servo is written as a ``<position>`` actuator. The
root body is fixed to the world (as MuJoCo does with a URDF) unless
``free_base=True``. A keyframe ``initial`` holds the DSL's initial joint values.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET

import numpy as np

from adsl.errors import ExportError
from adsl.export._frames import fmt, quaternion_xyzw
from adsl.export._io import output_path, write_bundle
from adsl.export.collision import Geom
from adsl.export.mesh import material_name
from adsl.export.urdf import UrdfModel, dominant_color, link_mesh_files, mesh_paths, model_for, sidecar_json
from adsl.scene import DEFAULT_DENSITY

__all__ = ["ARMATURE", "SERVO_HZ", "export_mjcf", "to_mjcf"]

SERVO_HZ = 2.0  # natural frequency of the default position servo
ARMATURE = 0.01  # kg*m^2 (or kg) of reflected rotor inertia: keeps light links stable
TIMESTEP = 0.002
DEFAULT_FRICTION = (1.0, 0.005, 0.0001)  # MuJoCo's own defaults: sliding, torsional, rolling
_JOINT_TYPES = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


def export_mjcf(
    obj, path, *, density: float = DEFAULT_DENSITY, units: str | None = None, collision: str = "auto",
    actuators: bool = True, free_base: bool = False,
) -> str:
    """Write ``obj`` (Asset or Scene) as an MJCF bundle at ``path`` (``.xml``).

    ``density``, ``units`` and ``collision`` mean what they do for
    :func:`~adsl.export.urdf.export_urdf`. ``actuators`` adds a position
    actuator per moving joint; ``free_base`` gives the root body a free
    joint instead of fixing it to the world. Returns the MJCF path.
    """
    path = output_path(path, (".xml",), "export_mjcf")
    model = model_for(obj, "export_mjcf", density, units, True, collision)
    stem = os.path.splitext(os.path.basename(path))[0]
    write_bundle(path, mjcf_files(model, stem, actuators=actuators, free_base=free_base))
    return path


def to_mjcf(
    obj, *, name: str = "robot", density: float = DEFAULT_DENSITY, units: str | None = None,
    collision: str = "auto", actuators: bool = True, free_base: bool = False,
) -> str:
    """The MJCF text :func:`export_mjcf` would write as ``<name>.xml`` (its mesh
    files resolve only once the bundle is written)."""
    if not isinstance(name, str) or not name.strip():
        raise ExportError(f"to_mjcf: name must be a non-empty file stem, got {name!r}")
    model = model_for(obj, "to_mjcf", density, units, True, collision)
    return mjcf_xml(model, mesh_paths(model, name), actuators=actuators, free_base=free_base).decode("utf-8")


def mjcf_files(model: UrdfModel, stem: str, *, actuators: bool = True, free_base: bool = False,
               servo_hz: float = SERVO_HZ) -> dict[str, bytes]:
    """``{relative path: bytes}`` of the bundle; the MJCF last (it names the others)."""
    paths = mesh_paths(model, stem)
    files = link_mesh_files(model, paths)
    files[stem + ".joint_states.json"] = sidecar_json(model)
    files[stem + ".xml"] = mjcf_xml(model, paths, actuators=actuators, free_base=free_base, servo_hz=servo_hz)
    return files


def mjcf_xml(model: UrdfModel, paths, *, actuators: bool = True, free_base: bool = False,
             servo_hz: float = SERVO_HZ) -> bytes:
    """The MJCF document for ``model``; ``paths`` is :func:`~adsl.export.urdf.mesh_paths`."""
    root = ET.Element("mujoco", model=model.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true", meshdir=".")
    ET.SubElement(root, "option", timestep=fmt(TIMESTEP), integrator="implicitfast")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "joint", armature=fmt(ARMATURE))
    ET.SubElement(default, "geom", friction=fmt(*DEFAULT_FRICTION))
    visual_class = ET.SubElement(default, "default", {"class": "visual"})
    ET.SubElement(visual_class, "geom", contype="0", conaffinity="0", group="2", density="0")
    collision_class = ET.SubElement(default, "default", {"class": "collision"})
    ET.SubElement(collision_class, "geom", group="3", rgba="0.5 0.6 0.7 1")
    asset = ET.SubElement(root, "asset")
    for link in model.links:
        if link.name not in paths:
            continue
        visual, collision = paths[link.name]
        ET.SubElement(asset, "mesh", name=f"{link.name}_visual", file=visual)
        color, alpha = dominant_color(link.pieces)
        if asset.find(f"material[@name='{material_name(color, alpha)}']") is None:
            ET.SubElement(asset, "material", name=material_name(color, alpha), rgba=fmt(*color, alpha))
        for i, rel in enumerate(collision):
            if rel is not None:
                ET.SubElement(asset, "mesh", name=f"{link.name}_hull_{i}", file=rel)
    world = ET.SubElement(root, "worldbody")
    children: dict[str, list] = {}
    for j in model.joints:
        children.setdefault(j.parent, []).append(j)
    links = {link.name: link for link in model.links}
    servo = servo_gains(model, servo_hz)
    base = model.links[0]
    base_el = _body(world, base, np.eye(4), paths)
    if free_base:
        ET.SubElement(base_el, "freejoint", name=f"{base.name}_free")

    def grow(parent_el, link_name: str) -> None:
        for j in children.get(link_name, []):
            el = _body(parent_el, links[j.child], j.origin, paths)
            if j.joint_type != "fixed":
                attrs = {"name": j.name, "type": _JOINT_TYPES[j.joint_type], "axis": fmt(*j.axis),
                         "damping": fmt(servo[j.name][1])}
                if j.limit is not None:
                    attrs["range"] = fmt(*j.limit)
                ET.SubElement(el, "joint", attrs)
            grow(el, j.child)

    grow(base_el, base.name)
    moving = [j for j in model.joints if j.joint_type != "fixed"]
    if actuators and moving:
        act = ET.SubElement(root, "actuator")
        for j in moving:
            attrs = {"name": j.name, "joint": j.name, "kp": fmt(servo[j.name][0])}
            if j.limit is not None:
                attrs["ctrlrange"] = fmt(*j.limit)
            ET.SubElement(act, "position", attrs)
    if moving:
        qpos = ([0.0] * 7 if free_base else []) + [j.initial for j in moving]
        if free_base:
            qpos[3] = 1.0  # identity quaternion w
        key = ET.SubElement(ET.SubElement(root, "keyframe"), "key", name="initial", qpos=fmt(*qpos))
        if actuators:
            key.set("ctrl", fmt(*[j.initial for j in moving]))
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8") + b"\n"


def _body(parent_el, link, pose: np.ndarray, paths) -> ET.Element:
    x, y, z, w = quaternion_xyzw(pose[:3, :3])
    el = ET.SubElement(parent_el, "body", name=link.name, pos=fmt(*pose[:3, 3]), quat=fmt(w, x, y, z))
    i = link.inertia
    ET.SubElement(el, "inertial", pos=fmt(*link.center), mass=fmt(link.mass),
                  fullinertia=fmt(i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]))
    if link.name not in paths:
        return el
    color, alpha = dominant_color(link.pieces)
    ET.SubElement(el, "geom", {"class": "visual", "type": "mesh", "mesh": f"{link.name}_visual",
                               "material": material_name(color, alpha)})
    for i, geom in enumerate(link.geoms):
        ET.SubElement(el, "geom", _geom_attrs(geom, f"{link.name}_hull_{i}", f"{link.name}_collision_{i}"))
    return el


def _geom_attrs(geom: Geom, mesh: str, name: str) -> dict[str, str]:
    attrs = {"name": name, "class": "collision"}
    if geom.friction is not None:
        attrs["friction"] = fmt(geom.friction, *DEFAULT_FRICTION[1:])
    if geom.kind in ("convex", "mesh"):
        return {**attrs, "type": "mesh", "mesh": mesh}
    x, y, z, w = quaternion_xyzw(geom.pose[:3, :3])
    attrs.update(pos=fmt(*geom.pose[:3, 3]), quat=fmt(w, x, y, z))
    if geom.kind == "box":
        return {**attrs, "type": "box", "size": fmt(*(0.5 * np.asarray(geom.size)))}
    if geom.kind == "cylinder":
        return {**attrs, "type": "cylinder", "size": fmt(geom.size[0], 0.5 * geom.size[1])}
    return {**attrs, "type": "sphere", "size": fmt(geom.size[0])}


def servo_gains(model: UrdfModel, hz: float = SERVO_HZ) -> dict[str, tuple[float, float]]:
    """Joint -> (kp, damping): a critically damped servo of ``hz`` on
    the mass (prismatic) or inertia about the axis (revolute) the joint moves."""
    frames = _zero_frames(model)
    links = {link.name: link for link in model.links}
    below: dict[str, list[str]] = {}
    for j in model.joints:
        below.setdefault(j.parent, []).append(j.child)

    def subtree(name: str) -> list[str]:
        return [name, *(n for child in below.get(name, []) for n in subtree(child))]

    omega = 2 * math.pi * hz
    gains = {}
    for j in model.joints:
        frame = frames[j.child]
        axis = frame[:3, :3] @ j.axis
        origin = frame[:3, 3]
        carried = 0.0
        for name in subtree(j.child):
            link = links[name]
            f = frames[name]
            if j.joint_type == "prismatic":
                carried += link.mass
                continue
            rot = f[:3, :3]
            r = f[:3, :3] @ link.center + f[:3, 3] - origin
            r_perp = r - np.dot(r, axis) * axis
            carried += float(axis @ (rot @ link.inertia @ rot.T) @ axis) + link.mass * float(r_perp @ r_perp)
        carried = max(carried, 1e-6) + ARMATURE
        gains[j.name] = (carried * omega**2, 2 * carried * omega)
    return gains


def _zero_frames(model: UrdfModel) -> dict[str, np.ndarray]:
    """Link -> 4x4 in the root frame at zero joint values."""
    frames = {model.links[0].name: np.eye(4)}
    pending = list(model.joints)
    while pending:
        rest = []
        for j in pending:
            if j.parent in frames:
                frames[j.child] = frames[j.parent] @ j.origin
            else:
                rest.append(j)
        if len(rest) == len(pending):
            break
        pending = rest
    return frames
